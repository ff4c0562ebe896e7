"""Clump templates and clump packings: spheres of a packing replaced by rigid clumps of the same volume.

Templates (:data:`TEMPLATES`, or a file): members' relative positions and radii, as Yade's ``clumpTemplate``
(``relRadii``, ``relPositions``): ``sphere`` (one sphere: a clump that moves as the sphere), ``dimer`` (two
equal spheres one radius apart: aspect ratio 1.5), ``trimer`` (three in an equilateral triangle of side one
radius), ``tetrahedron`` (four at the corners of a regular tetrahedron of edge one radius).  A template file
holds one member per line, ``x y z r`` (any unit: only ratios count; ``#`` starts a comment).

:func:`replace_by_clumps` is Yade's ``O.bodies.replaceByClumps`` made reproducible: every sphere becomes a
clump of the template scaled to the sphere's volume (the union's volume, integrated on a fine grid), centred
on the sphere's centre (the union's centroid there), turned by a uniform random rotation drawn from the
seeded generator.  A clump of the sphere's volume reaches beyond the sphere (a dimer by a quarter of its
radius), so :func:`relax_clumps` then removes the overlaps between clumps and with the specimen's surface by
Jacobi steepest descent of rigid clumps (each member pushed by half of every overlap it has, the push
averaged over the clump into a translation and a small rotation, with heavy-ball momentum) and reports how far
each clump moved.  Members of one clump overlap by design and are never compared.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from ..core.clumps import grid_mass
from ..errors import InputError

_TET = np.array([[1, 1, 1], [1, -1, -1], [-1, 1, -1], [-1, -1, 1]], dtype=np.float64) / (2.0 * math.sqrt(2.0))

#: name -> (relative positions (k, 3), relative radii (k,))
TEMPLATES = {
    "sphere": (np.zeros((1, 3)), np.ones(1)),
    "dimer": (np.array([[-0.5, 0.0, 0.0], [0.5, 0.0, 0.0]]), np.ones(2)),
    "trimer": (np.array([[1.0, 0.0, 0.0], [-0.5, math.sqrt(3) / 2, 0.0], [-0.5, -math.sqrt(3) / 2, 0.0]])
               / math.sqrt(3.0), np.ones(3)),
    "tetrahedron": (_TET, np.ones(4)),  # edge |_TET[0] - _TET[1]| = 1
}

#: grid cells across the smallest edge of a template's bounding box for its volume and centroid
TEMPLATE_DISCRETIZATION = 80
#: the relaxation stops once no overlap exceeds this share of the smaller radius
RELAX_TOL = 1e-3
RELAX_MOMENTUM = 0.5
RELAX_MAX_ITER = 5000


def read_template(spec):
    """``(relative positions (k, 3), relative radii (k,), name)`` of a template: a name of :data:`TEMPLATES` or
    a file of ``x y z r`` lines.  Raises InputError naming the template and what is wrong."""
    if str(spec) in TEMPLATES:
        p, r = TEMPLATES[str(spec)]
        return p.copy(), r.copy(), str(spec)
    path = Path(spec)
    if not path.exists():
        raise InputError(f"--clump {spec!r}: neither a template ({', '.join(TEMPLATES)}) nor a file")
    rows = []
    for lineno, line in enumerate(path.read_text().splitlines(), start=1):
        s = line.split("#", 1)[0].split()
        if not s:
            continue
        if len(s) != 4:
            raise InputError(f"{path}:{lineno}: a clump member is 4 numbers, x y z r; got {len(s)}")
        try:
            rows.append([float(v) for v in s])
        except ValueError:
            raise InputError(f"{path}:{lineno}: not numeric: {line.strip()!r}") from None
    if not rows:
        raise InputError(f"{path}: no clump member found")
    a = np.asarray(rows)
    if not np.all(np.isfinite(a)) or np.any(a[:, 3] <= 0):
        raise InputError(f"{path}: every member needs finite x y z and a radius > 0")
    pos, rad = a[:, :3], a[:, 3]
    if len(rad) > 1:  # a clump is one body: its members must overlap or touch in one connected piece
        d = np.linalg.norm(pos[:, None] - pos[None], axis=2)
        link = d <= (rad[:, None] + rad[None]) * (1 + 1e-9)
        seen = {0}
        front = [0]
        while front:
            i = front.pop()
            for j in np.flatnonzero(link[i]):
                if j not in seen:
                    seen.add(int(j))
                    front.append(int(j))
        if len(seen) != len(rad):
            raise InputError(f"{path}: the members do not form one connected body (member {min(set(range(len(rad))) - seen)} "
                             "touches none of the others)")
    return pos, rad, path.stem


def template_volume(rel_pos, rel_rad, discretization=TEMPLATE_DISCRETIZATION):
    """``(volume, centroid (3,))`` of the union of a template's spheres (its own units)."""
    if len(rel_rad) == 1:
        return 4.0 / 3.0 * math.pi * rel_rad[0] ** 3, rel_pos[0].copy()
    M, S, _ = grid_mass(np.ascontiguousarray(rel_pos, dtype=np.float64),
                         np.ascontiguousarray(rel_rad, dtype=np.float64), 1.0, int(discretization))
    return M, S / M


def replace_by_clumps(pos, rad, template, rng):
    """Every sphere ``pos`` (n, 3), ``rad`` (n,) [m] replaced by a clump of ``template`` (a name or a file) of
    the same volume, centred on it, turned at random.  Returns ``(member positions (m, 3), member radii (m,),
    clump_id (m,), info)``, the members of sphere i being clump i."""
    rel_pos, rel_rad, name = read_template(template)
    vol, centroid = template_volume(rel_pos, rel_rad)
    rel_pos = rel_pos - centroid
    k = len(rel_rad)
    n = len(rad)
    scale = np.cbrt(4.0 / 3.0 * math.pi * np.asarray(rad) ** 3 / vol)  # length scale of each clump
    rot = Rotation.random(n, random_state=rng) if k > 1 else None
    out_pos = np.empty((n * k, 3))
    for j in range(k):
        off = np.tile(rel_pos[j], (n, 1)) if rot is None else rot.apply(rel_pos[j])
        out_pos[j::k] = pos + scale[:, None] * off
    out_rad = np.repeat(scale, k) * np.tile(rel_rad, n)
    clump_id = np.repeat(np.arange(n, dtype=np.int64), k)
    reach = float(np.max(np.linalg.norm(rel_pos, axis=1) + rel_rad) / np.cbrt(vol / (4.0 / 3.0 * math.pi)))
    info = dict(clump_template=name, clump_members=k, clump_reach=reach)
    return out_pos, out_rad, clump_id, info


def _surface_push(pos, rad, shape, lo, hi):
    """Each member's push (m, 3) [m] back inside the specimen (zero where it lies inside)."""
    push = np.zeros_like(pos)
    if shape == "cylinder":
        R = 0.5 * (hi[0] - lo[0])
        rr = np.hypot(pos[:, 0], pos[:, 1])
        out = rr + rad - R
        k = out > 0
        push[k, 0] -= out[k] * pos[k, 0] / np.maximum(rr[k], 1e-300)
        push[k, 1] -= out[k] * pos[k, 1] / np.maximum(rr[k], 1e-300)
        axes = (2,)
    else:
        axes = (0, 1, 2)
    for a in axes:
        low = lo[a] - (pos[:, a] - rad)
        push[:, a] += np.where(low > 0, low, 0.0)
        high = pos[:, a] + rad - hi[a]
        push[:, a] -= np.where(high > 0, high, 0.0)
    return push


def relax_clumps(pos, rad, clump_id, shape, lo, hi, tol=RELAX_TOL, max_iter=RELAX_MAX_ITER):
    """Remove the overlaps between clumps and with the specimen surface (module docstring), moving each clump
    rigidly.  Returns ``(positions, info)``; raises InputError when the overlaps do not go within
    ``max_iter`` iterations (the clumps do not fit: too dense a packing for the shape)."""
    pos = np.array(pos, dtype=np.float64)
    rad = np.asarray(rad, dtype=np.float64)
    cid = np.asarray(clump_id)
    nc = int(cid.max()) + 1
    counts = np.bincount(cid, minlength=nc).astype(np.float64)
    lo, hi = np.asarray(lo, dtype=np.float64), np.asarray(hi, dtype=np.float64)
    vel_t = np.zeros((nc, 3))
    vel_r = np.zeros((nc, 3))
    start = pos.copy()
    rmax = float(rad.max())
    worst = math.inf
    it = 0
    for it in range(1, max_iter + 1):
        tree = cKDTree(pos)
        pairs = tree.query_pairs(r=2.0 * rmax, output_type="ndarray")
        if len(pairs):
            pairs = pairs[cid[pairs[:, 0]] != cid[pairs[:, 1]]]
        push = _surface_push(pos, rad * (1.0 + 2.0 * tol), shape, lo, hi)  # inflated: done, every member is inside
        worst = float(np.max(np.linalg.norm(push, axis=1) / rad)) if len(push) else 0.0
        if len(pairs):
            i, j = pairs[:, 0], pairs[:, 1]
            d = pos[j] - pos[i]
            dist = np.linalg.norm(d, axis=1)
            ov = rad[i] + rad[j] - dist
            k = ov > 0
            if k.any():
                i, j, d, dist, ov = i[k], j[k], d[k], dist[k], ov[k]
                worst = max(worst, float(np.max(ov / np.minimum(rad[i], rad[j]))))
                u = d / dist[:, None] * (0.5 * ov * (1.0 + tol))[:, None]
                np.add.at(push, i, -u)
                np.add.at(push, j, u)
        if worst < tol:
            break
        # rigid motion of each clump from its members' pushes: mean translation, small rotation
        centre = np.zeros((nc, 3))
        np.add.at(centre, cid, pos)
        centre /= counts[:, None]
        r = pos - centre[cid]
        t = np.zeros((nc, 3))
        np.add.at(t, cid, push)
        t /= counts[:, None]
        tq = np.zeros((nc, 3))
        np.add.at(tq, cid, np.cross(r, push - t[cid]))
        r2 = np.zeros(nc)
        np.add.at(r2, cid, np.sum(r * r, axis=1))
        w = np.where(r2[:, None] > 0, tq / np.maximum(r2, 1e-300)[:, None], 0.0)
        vel_t = RELAX_MOMENTUM * vel_t + t
        vel_r = RELAX_MOMENTUM * vel_r + w
        rotv = Rotation.from_rotvec(vel_r[cid])
        new_c = centre + vel_t
        pos = new_c[cid] + rotv.apply(r)
    else:
        raise InputError(f"clump packing: overlaps not removed after {max_iter} iterations (largest {worst:.3g} of "
                         "the radius): the clumps do not fit the specimen at this density")
    moved = np.linalg.norm(pos - start, axis=1) / rad
    return pos, dict(clump_relax_iterations=it, clump_relax_max_move=float(moved.max()),
                     clump_relax_mean_move=float(moved.mean()))
