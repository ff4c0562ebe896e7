"""Neighbour search: pairs within a distance, and the spatial (cell) order of spheres."""
import numpy as np
from scipy.spatial import cKDTree


def pairs_within(pos, radius, factor, margin=0.0, chunk=1 << 20):
    """Pairs (p, 2) int64, i < j, sorted, with |xj-xi| <= factor (Ri+Rj) + margin.

    Memory-lean: the distance filter runs in chunks (it is skipped when every pair that
    scipy returns qualifies: equal radii and no margin), and the sort uses one int64 key.
    """
    n = len(radius)
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    rmax = float(radius.max())
    tree = cKDTree(pos)
    pairs = np.asarray(tree.query_pairs(r=factor * 2.0 * rmax + margin, output_type="ndarray"), dtype=np.int64)
    del tree
    if len(pairs) == 0:
        return pairs.reshape(0, 2)
    if margin != 0.0 or float(radius.min()) != rmax:
        keep = np.empty(len(pairs), dtype=bool)
        for s in range(0, len(pairs), chunk):
            a, b = pairs[s:s + chunk, 0], pairs[s:s + chunk, 1]
            d2 = np.sum((pos[b] - pos[a]) ** 2, axis=1)
            lim = factor * (radius[a] + radius[b]) + margin
            keep[s:s + chunk] = d2 <= lim * lim
        pairs = pairs[keep]
    pairs.sort(axis=1)
    key = pairs[:, 0] * n + pairs[:, 1]
    return np.ascontiguousarray(pairs[np.argsort(key, kind="stable")])


def spatial_order(pos, cell):
    """Permutation that sorts spheres by cell (z, then y, then x) for memory locality."""
    c = np.floor((pos - pos.min(axis=0)) / cell).astype(np.int64)
    return np.lexsort((c[:, 0], c[:, 1], c[:, 2]))
