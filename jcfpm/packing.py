"""Sphere packings for the JCFPM specimen: random dense, hexagonal and RSA.

Numpy arrays in, numpy arrays out; no files.  All lengths in [m].

Specimens
    ``cylinder``: axis z, centred at x = y = 0, base at z = 0, top at z = ``height``
    (Yade's ``inCylinder((0,0,0), (0,0,h), D/2)``); ``box``: ``(lx, ly, lz)`` with its
    corner at the origin.  A sphere is kept only when it lies entirely inside.

Methods (thesis section 2.1.1.1)
    ``random``
        Collective rearrangement (class 2), the statistics of Yade's ``randomDensePack``
        that the thesis used (Table 4.2): ``n`` spheres are dropped at random into *one*
        periodic cell covering the whole specimen bounding box, at the cell solid
        fraction :data:`RANDOM_CELL_FRACTION` (Yade's compacted cell reaches about 0.55;
        the cell exceeds the box by 2 max(r) on every side, so its seam lies outside);
        the overlaps are then removed by Jacobi steepest descent on the harmonic overlap
        energy ``E = 1/2 sum (ri + rj - dij)^2`` (each sphere moves by half of every
        overlap it has, along the centre line) with heavy-ball momentum
        :data:`RANDOM_MOMENTUM`, on a periodic Verlet list (skin :data:`RANDOM_SKIN` r).  Spheres
        entirely inside the specimen are kept: this boundary loss turns 0.548 in the
        cell into 48-53 % in the 50 x 100 mm cylinder, falling with radius as in Table
        4.2.  Unlike Yade no small cell is tiled, so nothing repeats along the specimen.
        The relaxation uses radii inflated by ``1 + RANDOM_OVERLAP_TOL`` and stops when
        no inflated overlap exceeds ``RANDOM_OVERLAP_TOL * min(ri, rj)``, so the returned
        spheres do not overlap at all (up to rounding, |overlap| < 1e-9 r).
    ``hexagonal``
        Yade's ``regularHexa(predicate, r, gap=0)``: a = 2r, centres
        ``mn + (a/2) (2i + ((j + k) mod 2), sqrt(3) (j + (k mod 2)/3), 2 sqrt(6)/3 k)``
        with ``mn`` the specimen's bounding-box minimum, kept when entirely inside
        (Table 5.2).  Spheres touch their 12 lattice neighbours exactly.
    ``rsa``
        Random sequential addition (class 1): candidate spheres uniform in the specimen,
        rejected when they overlap an accepted one, until ``RSA_TRIES_PER_VOLUME``
        tries per sphere volume that fits in the specimen.  No overlap at all.

Fuzz (thesis eq. 5.4)
    radius = r (1 +/- fuzz): as Yade's ``makeCloud`` with ``rRelFuzz``, the radii are
    evenly spaced (uniform in number) over ``[r (1 - fuzz), r (1 + fuzz)]``, assigned in
    random order (``random``); ``rsa`` draws each candidate radius uniformly from that
    range.  ``hexagonal`` is mono-disperse (fuzz must be 0).

Everything is seeded with ``numpy.random.default_rng(seed)`` and the kernels are serial
or write one output per sphere, so the same arguments give bit-identical arrays.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from scipy.spatial import cKDTree

from ._jit import JIT_FLAGS, PAR_FLAGS
from .io import InputError

METHODS = ("random", "hexagonal", "rsa")
SHAPES = ("cylinder", "box")

RANDOM_CELL_FRACTION = 0.548
"""Solid fraction [-] of the periodic cell before clipping (Yade's compacted cell: ~0.55;
0.548 reproduces the thesis Table 4.2 counts at every radius)."""
RANDOM_OVERLAP_TOL = 1e-3
"""Relative radius inflation and stopping tolerance [-] of the random relaxation."""
RANDOM_MOMENTUM = 0.5
"""Heavy-ball factor [-] of the relaxation (0: plain steepest descent, ~2.3x more steps;
the coordination at gamma 1.4 changes by < 0.5 %)."""
RANDOM_SKIN = 0.3
"""Verlet-list skin over the mean radius [-]."""
RANDOM_MAX_ITER = 20000
"""Relaxation iterations before giving up (never reached at the cell fraction above)."""
RSA_TRIES_PER_VOLUME = 20.0
"""RSA try budget [-]: tries per sphere volume that fits in the specimen (V / v_mean)."""
MAX_SPHERES = 30_000_000
"""Refuse arguments that would need more spheres than this in the generation cell."""


# ----------------------------------------------------------------------------- validation
def _check_positive(key, value):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{key} = {value!r}: must be a number > 0 [m]") from None
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"{key} = {value!r}: must be a finite number > 0 [m]")
    return v


def _specimen(shape, diameter, height, box):
    """Validated specimen: (shape, lo (3,), hi (3,), volume [m^3], size attrs, scale [m])."""
    if shape not in SHAPES:
        raise InputError(f"shape = {shape!r}: must be one of {', '.join(SHAPES)}")
    if shape == "cylinder":
        d = _check_positive("diameter", diameter)
        h = _check_positive("height", height)
        lo = np.array([-d / 2, -d / 2, 0.0])
        hi = np.array([d / 2, d / 2, h])
        vol = math.pi * d * d / 4 * h
        attrs = dict(diameter=d, height=h)
        scale, scale_name = min(d, h), "specimen diameter" if d <= h else "specimen height"
    else:
        if box is None:
            raise InputError("box = None: shape 'box' needs box = (lx, ly, lz) [m]")
        try:
            b = [float(v) for v in box]
        except (TypeError, ValueError):
            raise InputError(f"box = {box!r}: must be three numbers (lx, ly, lz) > 0 [m]") from None
        if len(b) != 3:
            raise InputError(f"box = {box!r}: must be three numbers (lx, ly, lz) > 0 [m]")
        for k, v in zip(("box_lx", "box_ly", "box_lz"), b):
            _check_positive(k, v)
        lo = np.zeros(3)
        hi = np.array(b)
        vol = b[0] * b[1] * b[2]
        attrs = dict(box_lx=b[0], box_ly=b[1], box_lz=b[2])
        scale, scale_name = min(b), "smallest box side"
    return lo, hi, vol, attrs, scale, scale_name


def _inside(pos, rad, shape, lo, hi):
    """Mask of spheres entirely inside the specimen (touching the surface counts)."""
    x, y, z = pos[:, 0], pos[:, 1], pos[:, 2]
    ok = (z - rad >= lo[2]) & (z + rad <= hi[2])
    if shape == "cylinder":
        ok &= np.sqrt(x * x + y * y) <= hi[0] - rad
    else:
        ok &= (x - rad >= lo[0]) & (x + rad <= hi[0]) & (y - rad >= lo[1]) & (y + rad <= hi[1])
    return ok


def solid_fraction(radii, shape="cylinder", diameter=0.05, height=0.1, box=None):
    """Sphere volume over specimen volume [-].  radii : (n,) [m]."""
    _, _, vol, _, _, _ = _specimen(shape, diameter, height, box)
    r = np.asarray(radii, dtype=np.float64)
    return float(np.sum(4.0 / 3.0 * math.pi * r ** 3) / vol)


def coordination(positions, radii, gamma=1.0):
    """Bond coordination [-]: 2 x (pairs with |xi - xj| <= gamma (ri + rj)) / n.

    positions : (n, 3) [m]; radii : (n,) [m]; gamma : interaction range factor [-]
    (Yade's ``aabbEnlargeFactor`` / ``interactionDetectionFactor``).
    """
    pos = np.asarray(positions, dtype=np.float64)
    r = np.asarray(radii, dtype=np.float64)
    if len(r) < 2:
        return 0.0
    pairs = cKDTree(pos).query_pairs(2.0 * gamma * float(r.max()), output_type="ndarray")
    d = np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1)
    nb = int(np.count_nonzero(d <= gamma * (r[pairs[:, 0]] + r[pairs[:, 1]])))
    return 2.0 * nb / len(r)


def max_overlap(positions, radii):
    """Largest overlap ``ri + rj - dij`` relative to ``min(ri, rj)`` [-] (0 if none)."""
    pos = np.asarray(positions, dtype=np.float64)
    r = np.asarray(radii, dtype=np.float64)
    if len(r) < 2:
        return 0.0
    pairs = cKDTree(pos).query_pairs(2.0 * float(r.max()), output_type="ndarray")
    if len(pairs) == 0:
        return 0.0
    i, j = pairs[:, 0], pairs[:, 1]
    ov = (r[i] + r[j] - np.linalg.norm(pos[i] - pos[j], axis=1)) / np.minimum(r[i], r[j])
    return float(max(ov.max(), 0.0))


def radius_histogram(radii, bins=10):
    """Histogram of radii: (counts (nbins,) int, edges (nbins+1,) [m]).  bins: int or edges."""
    r = np.asarray(radii, dtype=np.float64)
    if isinstance(bins, (int, np.integer)) and len(r) and r.max() == r.min():
        # one radius: centre a single-width bin on it so the histogram is not degenerate
        w = 0.05 * r[0]
        return np.histogram(r, bins=bins, range=(r[0] - w, r[0] + w))
    return np.histogram(r, bins=bins)


# ----------------------------------------------------------------------------- kernels
@numba.njit(**JIT_FLAGS)
def _build_cells(pos, length, nc):
    """Counting sort of spheres into a periodic grid of nc[0] x nc[1] x nc[2] cells.

    Returns (start (ncell+1,), order (n,)): the spheres of cell c are
    order[start[c]:start[c+1]], in increasing index (deterministic).
    """
    n = pos.shape[0]
    ncell = nc[0] * nc[1] * nc[2]
    cell = np.empty(n, dtype=np.int64)
    count = np.zeros(ncell + 1, dtype=np.int64)
    for i in range(n):
        cx = min(int(pos[i, 0] / length[0] * nc[0]), nc[0] - 1)
        cy = min(int(pos[i, 1] / length[1] * nc[1]), nc[1] - 1)
        cz = min(int(pos[i, 2] / length[2] * nc[2]), nc[2] - 1)
        c = (cz * nc[1] + cy) * nc[0] + cx
        cell[i] = c
        count[c + 1] += 1
    for c in range(ncell):
        count[c + 1] += count[c]
    fill = count[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1
    return count, order


@numba.njit(**JIT_FLAGS)
def _cell_of(pos, i, length, nc):
    cx = min(int(pos[i, 0] / length[0] * nc[0]), nc[0] - 1)
    cy = min(int(pos[i, 1] / length[1] * nc[1]), nc[1] - 1)
    cz = min(int(pos[i, 2] / length[2] * nc[2]), nc[2] - 1)
    return cx, cy, cz


@numba.njit(**JIT_FLAGS)
def _min_image(d, l):
    if d > 0.5 * l:
        return d - l
    if d < -0.5 * l:
        return d + l
    return d


@numba.njit(**JIT_FLAGS)
def _scan_neighbours(pos, rad, length, nc, start, order, skin, i, nbr, at):
    """Count (nbr is None-like: at < 0) or store the j != i within ri + rj + skin of i.

    Cells are visited in a fixed order, so the list is deterministic.  With fewer than
    3 cells along an axis the -1/+1 neighbour cells coincide: each is visited once.
    """
    cx, cy, cz = _cell_of(pos, i, length, nc)
    kx0 = -1 if nc[0] >= 3 else 0
    ky0 = -1 if nc[1] >= 3 else 0
    kz0 = -1 if nc[2] >= 3 else 0
    kx1 = 1 if nc[0] >= 2 else 0
    ky1 = 1 if nc[1] >= 2 else 0
    kz1 = 1 if nc[2] >= 2 else 0
    m = 0
    for kz in range(kz0, kz1 + 1):
        jz = (cz + kz + nc[2]) % nc[2]
        for ky in range(ky0, ky1 + 1):
            jy = (cy + ky + nc[1]) % nc[1]
            for kx in range(kx0, kx1 + 1):
                jx = (cx + kx + nc[0]) % nc[0]
                c = (jz * nc[1] + jy) * nc[0] + jx
                for p in range(start[c], start[c + 1]):
                    j = order[p]
                    if j == i:
                        continue
                    dx = _min_image(pos[i, 0] - pos[j, 0], length[0])
                    dy = _min_image(pos[i, 1] - pos[j, 1], length[1])
                    dz = _min_image(pos[i, 2] - pos[j, 2], length[2])
                    s = rad[i] + rad[j] + skin
                    if dx * dx + dy * dy + dz * dz < s * s:
                        if at >= 0:
                            nbr[at + m] = j
                        m += 1
    return m


@numba.njit(**PAR_FLAGS)
def _verlet_list(pos, rad, length, nc, start, order, skin):
    """Periodic Verlet list in CSR form: (offs (n+1,), nbr (offs[n],) int32).

    Needs cell sides >= 2 max(r) + skin and length >= 2 (2 max(r) + skin).
    """
    n = pos.shape[0]
    count = np.zeros(n + 1, dtype=np.int64)
    dummy = np.empty(0, dtype=np.int32)
    for i in numba.prange(n):
        count[i + 1] = _scan_neighbours(pos, rad, length, nc, start, order, skin, i, dummy, -1)
    for i in range(n):
        count[i + 1] += count[i]
    nbr = np.empty(count[n], dtype=np.int32)
    for i in numba.prange(n):
        _scan_neighbours(pos, rad, length, nc, start, order, skin, i, nbr, count[i])
    return count, nbr


@numba.njit(**PAR_FLAGS)
def _overlap_step(pos, rad, length, offs, nbr, disp, worst):
    """One Jacobi step of overlap removal in the periodic cell.

    For every sphere i (own output only, fixed neighbour order: thread-independent),
    disp[i] = sum over overlapping j of 1/2 (ri + rj - dij) n_ji, the steepest-descent
    step of E = 1/2 sum (ri + rj - dij)^2, and worst[i] = max overlap / min(ri, rj).
    """
    n = pos.shape[0]
    for i in numba.prange(n):
        dxs = 0.0
        dys = 0.0
        dzs = 0.0
        wmax = 0.0
        ri = rad[i]
        for p in range(offs[i], offs[i + 1]):
            j = nbr[p]
            dx = _min_image(pos[i, 0] - pos[j, 0], length[0])
            dy = _min_image(pos[i, 1] - pos[j, 1], length[1])
            dz = _min_image(pos[i, 2] - pos[j, 2], length[2])
            s = ri + rad[j]
            d2 = dx * dx + dy * dy + dz * dz
            if d2 >= s * s:
                continue
            d = math.sqrt(d2)
            ov = s - d
            if d > 0.0:
                f = 0.5 * ov / d
                dxs += f * dx
                dys += f * dy
                dzs += f * dz
            else:
                # coincident centres: split along x, the lower index going down
                dxs += 0.5 * ov if i > j else -0.5 * ov
            w = ov / min(ri, rad[j])
            if w > wmax:
                wmax = w
        disp[i, 0] = dxs
        disp[i, 1] = dys
        disp[i, 2] = dzs
        worst[i] = wmax


@numba.njit(**JIT_FLAGS)
def _move_wrap(pos, vel, length, ref):
    """pos += vel wrapped into [0, length); returns max |pos - ref|^2 (minimum image)."""
    dmax = 0.0
    for i in range(pos.shape[0]):
        d2 = 0.0
        for k in range(3):
            x = pos[i, k] + vel[i, k]
            x -= length[k] * math.floor(x / length[k])
            if x >= length[k]:
                x = 0.0
            pos[i, k] = x
            e = _min_image(x - ref[i, k], length[k])
            d2 += e * e
        if d2 > dmax:
            dmax = d2
    return dmax


@numba.njit(**JIT_FLAGS)
def _rsa_insert(cand, crad, lo, cs, nc, head, nxt, pos, rad, n):
    """Try candidates in order; accept those overlapping no accepted sphere.

    cand : (m, 3) centres [m]; crad : (m,) radii [m]; lo : grid origin; cs : cell sides
    (>= 2 max r); head (ncell,) / nxt (capacity,): per-cell linked lists; pos, rad: the
    accepted spheres, n of them.  Returns the new n.
    """
    for t in range(cand.shape[0]):
        x = cand[t, 0]
        y = cand[t, 1]
        z = cand[t, 2]
        r = crad[t]
        cx = min(max(int((x - lo[0]) / cs[0]), 0), nc[0] - 1)
        cy = min(max(int((y - lo[1]) / cs[1]), 0), nc[1] - 1)
        cz = min(max(int((z - lo[2]) / cs[2]), 0), nc[2] - 1)
        ok = True
        for jz in range(max(cz - 1, 0), min(cz + 2, nc[2])):
            for jy in range(max(cy - 1, 0), min(cy + 2, nc[1])):
                for jx in range(max(cx - 1, 0), min(cx + 2, nc[0])):
                    j = head[(jz * nc[1] + jy) * nc[0] + jx]
                    while j >= 0:
                        dx = x - pos[j, 0]
                        dy = y - pos[j, 1]
                        dz = z - pos[j, 2]
                        s = r + rad[j]
                        if dx * dx + dy * dy + dz * dz < s * s:
                            ok = False
                            break
                        j = nxt[j]
                    if not ok:
                        break
                if not ok:
                    break
            if not ok:
                break
        if ok:
            if n >= rad.shape[0]:
                return -1  # capacity exhausted: the caller grows the arrays and retries
            c = (cz * nc[1] + cy) * nc[0] + cx
            pos[n, 0] = x
            pos[n, 1] = y
            pos[n, 2] = z
            rad[n] = r
            nxt[n] = head[c]
            head[c] = n
            n += 1
    return n


# ----------------------------------------------------------------------------- generators
def _fuzz_radii(radius, fuzz, n):
    """n radii evenly spaced over r (1 +/- fuzz), largest first (Yade's makeCloud)."""
    if fuzz == 0.0 or n == 1:
        return np.full(n, radius)
    return radius * (1.0 + fuzz * np.linspace(1.0, -1.0, n))


def _spatial_order(pos, rad, lo, hi):
    """Permutation sorting spheres by a coarse z-y-x cell grid (cache locality)."""
    cs = 2.0 * float(rad.max())
    c = np.floor((pos - lo) / cs).astype(np.int64)
    return np.lexsort((c[:, 0], c[:, 1], c[:, 2]))


def random_dense(radius, fuzz, rng, lo, hi, cell_fraction=RANDOM_CELL_FRACTION,
                 tol=RANDOM_OVERLAP_TOL, max_iter=RANDOM_MAX_ITER):
    """Relaxed random packing of one periodic cell around the box [lo, hi] (see module doc).

    The cell is the box grown by 2 max(r) on every side.  Returns (positions (n, 3) [m],
    radii (n,) [m], info dict), positions in the coordinates of lo / hi.
    """
    mean_v3 = 1.0 + fuzz * fuzz  # E[(1 + f u)^3] for u uniform on [-1, 1]
    rmax = radius * (1.0 + fuzz) * (1.0 + tol)
    skin = RANDOM_SKIN * radius
    # a margin of 2 rmax on every side keeps the periodic seam out of the specimen, so no
    # kept sphere touches one that wraps around (no top-bottom / side-side correlation);
    # a unique minimum image for every listed pair needs sides >= 2 (2 rmax + skin)
    margin = 2.0 * rmax
    length = np.maximum(hi - lo + 2.0 * margin, 2.05 * (2.0 * rmax + skin))
    origin = 0.5 * (lo + hi) - 0.5 * length
    vcell = float(np.prod(length))
    n = int(round(cell_fraction * vcell / (4.0 / 3.0 * math.pi * radius ** 3 * mean_v3)))
    if n > MAX_SPHERES:
        raise InputError(
            f"radius = {radius}: the generation cell would hold about {n} spheres "
            f"(limit {MAX_SPHERES}); use a larger radius or a smaller specimen")
    n = max(n, 1)
    rad = _fuzz_radii(radius, fuzz, n)[rng.permutation(n)]
    pos = rng.random((n, 3)) * length
    rin = rad * (1.0 + tol)
    nc = np.maximum((length / (2.0 * rmax + skin)).astype(np.int64), 1)
    disp = np.empty_like(pos)
    vel = np.zeros_like(pos)
    worst = np.empty(n)
    ref = pos.copy()
    moved2 = np.inf
    it, builds = 0, 0
    for it in range(1, max_iter + 1):
        if 4.0 * moved2 >= skin * skin:
            # rebuild the Verlet list; reorder by cell first so neighbours sit close in memory
            start, order = _build_cells(pos, length, nc)
            pos, rad, rin, vel = pos[order], rad[order], rin[order], vel[order]
            start, order = _build_cells(pos, length, nc)
            offs, nbr = _verlet_list(pos, rin, length, nc, start, order, skin)
            ref = pos.copy()
            builds += 1
        _overlap_step(pos, rin, length, offs, nbr, disp, worst)
        wmax = float(worst.max())
        if wmax < tol:
            break
        # heavy-ball steepest descent: vel = beta vel + step
        vel *= RANDOM_MOMENTUM
        vel += disp
        moved2 = _move_wrap(pos, vel, length, ref)
    else:
        raise RuntimeError(f"random packing: overlaps not removed after {max_iter} iterations "
                           f"(largest {wmax:.3g} of the radius)")
    info = dict(cell_solid_fraction=float(np.sum(4.0 / 3.0 * math.pi * rad ** 3) / vcell),
                cell_n_particles=n, cell_lx=float(length[0]), cell_ly=float(length[1]),
                cell_lz=float(length[2]), relax_iterations=it, relax_list_builds=builds,
                relax_momentum=RANDOM_MOMENTUM, overlap_tol=tol)
    return pos + origin, rad, info


def hexagonal_lattice(radius, lo, hi):
    """Yade ``regularHexa`` lattice candidates (gap 0) over the box [lo, hi]: (m, 3) [m]."""
    a = 2.0 * radius
    hy, hz = a * math.sqrt(3.0) / 2.0, a * math.sqrt(6.0) / 3.0
    dim = hi - lo
    i = np.arange(0, int(dim[0] / a) + 1)
    j = np.arange(0, int(dim[1] / hy) + 1)
    k = np.arange(0, int(dim[2] / hz) + 1)
    # k slowest, i fastest: layers along the axis, rows inside a layer
    K, J, I = np.meshgrid(k, j, i, indexing="ij")
    x = lo[0] + (a / 2) * (2 * I + ((J + K) % 2))
    y = lo[1] + (a / 2) * math.sqrt(3.0) * (J + (K % 2) / 3.0)
    z = lo[2] + (a / 2) * (2.0 * math.sqrt(6.0) / 3.0) * K
    return np.column_stack([x.ravel(), y.ravel(), z.ravel()])


def rsa(radius, fuzz, rng, shape, lo, hi, vol, tries_per_volume=RSA_TRIES_PER_VOLUME,
        batch=1 << 16):
    """Random sequential addition inside the specimen (see module doc).

    Returns (positions (n, 3) [m], radii (n,) [m], info dict).
    """
    rmin, rmax = radius * (1.0 - fuzz), radius * (1.0 + fuzz)
    mean_v = 4.0 / 3.0 * math.pi * radius ** 3 * (1.0 + fuzz * fuzz)
    tries = int(math.ceil(tries_per_volume * vol / mean_v))
    if vol / mean_v > MAX_SPHERES:
        raise InputError(f"radius = {radius}: the specimen would hold about {int(vol / mean_v)} "
                         f"sphere volumes (limit {MAX_SPHERES}); use a larger radius")
    span = hi - lo
    nc = np.maximum((span / (2.0 * rmax)).astype(np.int64), 1)
    cs = span / nc
    head = np.full(int(np.prod(nc)), -1, dtype=np.int64)
    cap = int(0.5 * vol / (4.0 / 3.0 * math.pi * rmin ** 3)) + 16
    pos = np.empty((cap, 3))
    rad = np.empty(cap)
    nxt = np.empty(cap, dtype=np.int64)
    n, done = 0, 0
    while done < tries:
        m = min(batch, tries - done)
        u = rng.random((m, 4))
        r = rmin + (rmax - rmin) * u[:, 3] if fuzz > 0 else np.full(m, radius)
        cand = np.empty((m, 3))
        cand[:, 2] = lo[2] + r + (span[2] - 2 * r) * u[:, 2]
        if shape == "cylinder":
            rho = (hi[0] - r) * np.sqrt(u[:, 0])
            th = 2.0 * math.pi * u[:, 1]
            cand[:, 0] = rho * np.cos(th)
            cand[:, 1] = rho * np.sin(th)
        else:
            cand[:, 0] = lo[0] + r + (span[0] - 2 * r) * u[:, 0]
            cand[:, 1] = lo[1] + r + (span[1] - 2 * r) * u[:, 1]
        n_new = _rsa_insert(cand, r, lo, cs, nc, head, nxt, pos, rad, n)
        if n_new < 0:  # cannot happen below phi 0.5 of the smallest spheres; kept for safety
            raise RuntimeError("rsa: sphere capacity exhausted")
        n = n_new
        done += m
    info = dict(rsa_tries=tries, rsa_tries_per_volume=float(tries_per_volume))
    return pos[:n].copy(), rad[:n].copy(), info


def check_arguments(method, radius, fuzz=0.0, seed=1, shape="cylinder", diameter=0.05, height=0.1, box=None):
    """Validate :func:`make_packing` arguments without generating anything (the workflow calls this
    for every packing before any job starts).  Returns ``(radius, fuzz, seed, specimen)``."""
    if method not in METHODS:
        raise InputError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    lo, hi, vol, size_attrs, scale, scale_name = _specimen(shape, diameter, height, box)
    try:
        r = float(radius)
    except (TypeError, ValueError):
        raise InputError(f"radius = {radius!r}: must be a number > 0 [m]") from None
    if not (math.isfinite(r) and 0 < r < scale / 4):
        raise InputError(f"radius = {radius!r}: must be > 0 and below a quarter of the "
                         f"{scale_name} ({scale / 4:g} m)")
    try:
        f = float(fuzz)
    except (TypeError, ValueError):
        raise InputError(f"fuzz = {fuzz!r}: must be a number in [0, 1)") from None
    if not (0.0 <= f < 1.0):
        raise InputError(f"fuzz = {fuzz!r}: must be in [0, 1)")
    if method == "hexagonal" and f != 0.0:
        raise InputError(f"fuzz = {fuzz!r}: must be 0 for method 'hexagonal' "
                         "(a regular lattice has one radius)")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed = {seed!r}: must be an integer >= 0")
    return r, f, int(seed), (lo, hi, vol, size_attrs)


def make_packing(method, radius, fuzz=0.0, seed=1, shape="cylinder", diameter=0.05, height=0.1,
                 box=None):
    """Generate a packing of the specimen.

    method : "random" | "hexagonal" | "rsa"; radius : mean radius r [m]; fuzz : relative
    radius spread [-], radii in r (1 +/- fuzz), 0 <= fuzz < 1; seed : integer >= 0;
    shape : "cylinder" (diameter, height [m]) | "box" (box = (lx, ly, lz) [m]).

    Returns (positions (n, 3) float64 [m], radii (n,) float64 [m], attrs dict) where attrs
    holds every argument, the specimen size, ``solid_fraction`` [-], ``n_particles`` and
    method-specific entries.  Raises :class:`jcfpm.io.InputError` on bad arguments.
    """
    r, f, seed, (lo, hi, vol, size_attrs) = check_arguments(method, radius, fuzz, seed, shape, diameter,
                                                            height, box)

    extra = {}
    if method == "hexagonal":
        sites = np.prod((hi - lo) / (2 * r * np.array([1.0, math.sqrt(3) / 2, math.sqrt(6) / 3])) + 1)
        if sites > MAX_SPHERES:
            raise InputError(f"radius = {radius!r}: the lattice would have about {int(sites)} sites "
                             f"(limit {MAX_SPHERES}); use a larger radius")
        cand = hexagonal_lattice(r, lo, hi)
        crad = np.full(len(cand), r)
        keep = _inside(cand, crad, shape, lo, hi)
        pos, rad = cand[keep], crad[keep]
        extra = dict(gap=0.0, lattice="hcp (Yade regularHexa)")
    else:
        rng = np.random.default_rng(seed)
        if method == "random":
            cpos, crad, extra = random_dense(r, f, rng, lo, hi)
        else:
            cpos, crad, extra = rsa(r, f, rng, shape, lo, hi, vol)
        keep = _inside(cpos, crad, shape, lo, hi)
        pos, rad = cpos[keep], crad[keep]
        if len(rad):
            o = _spatial_order(pos, rad, lo, hi)
            pos, rad = pos[o], rad[o]
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    rad = np.ascontiguousarray(rad, dtype=np.float64)
    attrs = dict(generator=method, radius=r, fuzz=f, seed=seed, shape=shape, **size_attrs,
                 specimen_volume=vol, solid_fraction=float(np.sum(4.0 / 3.0 * math.pi * rad ** 3) / vol),
                 n_particles=int(len(rad)))
    attrs.update(extra)
    return pos, rad, attrs
