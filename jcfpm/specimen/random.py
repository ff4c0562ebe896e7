"""Method ``random``: Yade 2023.02a ``randomDensePack(predicate, r, rRelFuzz, spheresInCell=2000)``,
the generator of the thesis (section 4.1, Table 4.2), re-implemented (:func:`periodic_cell`,
:func:`tile_cell`):

1. ``makeCloud``: :data:`PERI_SPHERES_IN_CELL` spheres dropped one by one at random
   without overlap into a periodic cell of the specimen's proportions at solid
   fraction :data:`PERI_CLOUD_FRACTION` (each side at least :data:`PERI_MIN_CELL` max r).
2. ``PeriIsoCompressor``: dynamic isotropic compression of frictional spheres
   (linear contacts, E 30 GPa, ks/kn 0.3, friction 0.5 rad, density 1000, damping
   0.6, dt = min r sqrt(rho/E)), cell driven towards Yade's crude stress goals -100 GPa
   then -0.1 GPa (:func:`jcfpm.specimen.kernels.peri_compress` states the control law).  The
   -100 GPa stage squeezes the cloud to about 1.0 "solid fraction" (mean overlap ~25 % of r) in
   ~1 000 steps; the -0.1 GPa stage lets it spring back.  Like Yade, the second stage ends
   as soon as the stress is within 0.5 % of its goal and the *last computed* unbalanced
   force is below 1e-2: that value is only refreshed every 5th step, so in about 4 seeds
   out of 5 the stale value from the first stage ends it at once (~1 460 steps, cell
   solid fraction ~0.547), and otherwise the cell creeps on for ~10 000 steps until it
   really is balanced (~0.564).  Yade's own seeds do the same (measured: 1 447-1 469
   steps and 0.5455-0.5474, or 12 957 steps and 0.5648; docs/packing_vs_yade.md).
3. ``cellFill`` + ``filterSpherePack``: the cell is repeated ceil(size / side) times
   along each axis, the copies' bounding box (radii included) is centred on the
   specimen, and spheres entirely inside are kept.

Overlaps: as in Yade the compacted spheres are kept as they are, neither moved nor
shrunk: the residual overlaps of the final -0.1 GPa state are at most ~0.5-1 % of r
(mean ~0.1 %; :data:`jcfpm.specimen.checks.MAX_OVERLAP` accepts them, bonds are stress-free at
creation).  The cell is computed in units of the mean radius, so a seed gives the
same (scaled) cell at every radius; the specimen repeats every cell side (~20 r
across, ~39 r along the axis of the 50 x 100 mm cylinder).  Fuzz: the radii of the cloud are
evenly spaced over r (1 +/- fuzz), inserted largest first.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from .geometry import MAX_SPHERES, fuzz_radii, inside, spatial_order
from .kernels import cloud_insert, peri_compress
from .statistics import max_overlap_periodic

# Yade 2023.02a randomDensePack(..., spheresInCell=2000) (yade/pack.py)
PERI_SPHERES_IN_CELL = 2000
"""Spheres in the periodic cell (Yade's ``spheresInCell`` as the thesis used it)."""
PERI_CLOUD_FRACTION = 0.25
"""Solid fraction of the initial cloud (Yade: ``cloudPorosity = 0.25``, really a solid fraction)."""
PERI_MIN_CELL = 8.0
"""Smallest cell side over the largest radius (Yade: ``max(x1, 8 maxR)``)."""
PERI_YOUNG = 30e9
"""Young's modulus [Pa] of the compaction spheres (Yade: ``FrictMat(young=30e9, ...)``)."""
PERI_POISSON = 0.3
"""ks / kn of the compaction contacts (Yade: ``poisson=.3``)."""
PERI_FRICTION = 0.5
"""Friction angle [rad] of the compaction contacts (Yade: ``frictionAngle=.5``)."""
PERI_DENSITY = 1000.0
"""Density [kg/m^3] of the compaction spheres (Yade: ``density=1e3``)."""
PERI_DAMPING = 0.6
"""Cundall non-viscous damping of the compaction (Yade: ``NewtonIntegrator(damping=.6)``)."""
PERI_STRESSES = (-100e9, -1e8)
"""Stress goals [Pa] of ``PeriIsoCompressor`` (Yade's crude measure: sum of |force components| over the
cell face area, see :func:`jcfpm.specimen.kernels.peri_compress`)."""
PERI_MAX_UNBALANCED = 1e-2
"""Unbalanced-force ratio that ends a stress stage (Yade: ``maxUnbalanced=1e-2``)."""
PERI_UPDATE_INTERVAL = 5
"""Steps between unbalanced-force evaluations (Yade: ``globalUpdateInt=5``)."""
PERI_MAX_ITER = 200_000
"""Compaction steps before giving up (Yade's cell finishes in about 1 500)."""
PERI_SKIN = 0.3
"""Verlet-list reach of the compaction over the mean radius [-] (speed only: exact contacts)."""
PERI_MAX_TRY = 1000
"""makeCloud tries per sphere before the cloud is declared full (Yade: ``maxTry = 1000``)."""


def periodic_cell(radius, fuzz, rng, dims, spheres_in_cell=PERI_SPHERES_IN_CELL,
                  max_iter=PERI_MAX_ITER, trace_rows=None, unit_radii=None):
    """Yade ``randomDensePack``'s periodic cell, compacted (see module doc).

    dims : (3,) size of the specimen's bounding box [m]: the cell takes its proportions.
    Returns (positions (n, 3) in [0, L) [m], radii (n,) [m], L (3,) [m], info dict).  The cell
    is computed in units of the mean radius and scaled, so for a given seed, fuzz and
    specimen proportions it is the same cell at every radius.  ``unit_radii``: the cell's radii over
    ``radius``, largest first (a graded packing, :func:`jcfpm.specimen.grading.grading_radii`; ``fuzz`` is then
    0): the cloud's cell from their volume, its smallest side 8 of the largest radius.
    """
    dims = np.asarray(dims, dtype=np.float64)
    n = int(spheres_in_cell) if unit_radii is None else len(unit_radii)
    if n < 2:
        raise InputError(f"spheres_in_cell = {spheres_in_cell!r}: must be an integer >= 2")
    beta, gam = dims[1] / dims[0], dims[2] / dims[0]
    if unit_radii is None:
        x1 = (n / PERI_CLOUD_FRACTION * 4.0 / 3.0 * math.pi / (beta * gam)) ** (1.0 / 3.0)
        length = np.maximum(np.array([x1, beta * x1, gam * x1]), PERI_MIN_CELL * (1.0 + fuzz))
        rad = fuzz_radii(1.0, fuzz, n)
    else:
        rad = np.ascontiguousarray(unit_radii, dtype=np.float64)
        x1 = (float(np.sum(rad ** 3)) / PERI_CLOUD_FRACTION * 4.0 / 3.0 * math.pi / (beta * gam)) ** (1.0 / 3.0)
        length = np.maximum(np.array([x1, beta * x1, gam * x1]), PERI_MIN_CELL * float(rad.max()))
    pos = np.zeros((n, 3))
    k, t, full, drawn = 0, 0, False, 0
    cand = np.empty((0, 3))
    while k < n and not full:
        cand = np.concatenate([cand[t:], rng.random((4 * n, 3))])
        drawn += 4 * n
        k, t, full = cloud_insert(cand, 0, rad, k, length, pos, PERI_MAX_TRY)
    if k < n:  # Yade's makeCloud keeps the spheres it could place
        pos, rad = pos[:k].copy(), rad[:k].copy()
    cloud_fraction = float(np.sum(4.0 / 3.0 * math.pi * rad ** 3) / np.prod(length))
    dt = float(rad.min()) * math.sqrt(PERI_DENSITY / PERI_YOUNG)  # Yade's PWaveTimeStep()
    trace = np.full((0 if trace_rows is None else int(trace_rows), 6), np.nan)
    status, steps, stage_steps = peri_compress(
        pos, rad, length, PERI_YOUNG, PERI_POISSON, math.tan(PERI_FRICTION), PERI_DENSITY,
        PERI_DAMPING, np.array(PERI_STRESSES, dtype=np.float64), PERI_MAX_UNBALANCED,
        PERI_UPDATE_INTERVAL, 2.0, 2.1 * float(rad.max()), dt, max_iter, PERI_SKIN, trace)
    if status != 0:
        why = {1: f"not finished after {max_iter} steps",
               2: "too many contacts (contact list capacity exceeded)",
               3: "the cell would shrink below 2.1 sphere spans"}[status]
        raise RuntimeError(f"random packing: periodic compaction failed: {why}")
    info = dict(cell_n_particles=int(len(rad)),
                cell_solid_fraction=float(np.sum(4.0 / 3.0 * math.pi * rad ** 3) / np.prod(length)),
                cell_lx=float(length[0] * radius), cell_ly=float(length[1] * radius),
                cell_lz=float(length[2] * radius), cloud_solid_fraction=cloud_fraction,
                compaction_steps=int(steps), compaction_stage_steps=[int(s) for s in stage_steps],
                max_cell_overlap=float(max_overlap_periodic(pos, rad, length)))
    if trace_rows is not None:
        info["trace"] = trace[~np.isnan(trace[:, 0])]
    return pos * radius, rad * radius, length * radius, info


def tile_cell(cell_pos, cell_rad, cell_length, lo, hi):
    """Yade ``SpherePack.cellFill`` + ``filterSpherePack`` centring: copies of the cell, ceil(size /
    side) along each axis, shifted so that the centre of the copies' bounding box (radii
    included) is the centre of the box [lo, hi].  Returns (positions (m, 3) [m], radii (m,) [m],
    counts (3,)); the caller keeps the spheres inside the specimen."""
    dims = hi - lo
    count = np.maximum(np.ceil(dims / cell_length).astype(np.int64), 1)
    I, J, K = np.meshgrid(*(np.arange(c) for c in count), indexing="ij")
    off = np.column_stack([I.ravel(), J.ravel(), K.ravel()]) * cell_length
    pos = (off[:, None, :] + cell_pos[None, :, :]).reshape(-1, 3)
    rad = np.tile(cell_rad, len(off))
    mn = (pos - rad[:, None]).min(axis=0)
    mx = (pos + rad[:, None]).max(axis=0)
    pos += 0.5 * (lo + hi) - 0.5 * (mn + mx)
    return pos, rad, count


def random_dense_pack(radius, fuzz, rng, shape, lo, hi, spheres_in_cell=PERI_SPHERES_IN_CELL, unit_radii=None):
    """Yade's ``randomDensePack``: periodic cell, tiled, clipped (module doc); ``unit_radii``: a graded
    cell's radii over ``radius`` (:func:`periodic_cell`).

    Returns (positions (n, 3) [m], radii (n,) [m], info dict) of the spheres inside the specimen,
    in tiling order.
    """
    mean_r3 = (1.0 + fuzz * fuzz) if unit_radii is None else float(np.mean(np.asarray(unit_radii) ** 3))
    est = 0.55 * float(np.prod(hi - lo)) / (4.0 / 3.0 * math.pi * radius ** 3 * mean_r3)
    if est > MAX_SPHERES:
        raise InputError(
            f"radius = {radius}: the tiled cells would hold about {int(est)} spheres "
            f"(limit {MAX_SPHERES}); use a larger radius or a smaller specimen")
    cpos, crad, clen, info = periodic_cell(radius, fuzz, rng, hi - lo, spheres_in_cell, unit_radii=unit_radii)
    n_tiles = int(np.prod(np.maximum(np.ceil((hi - lo) / clen), 1)))
    if n_tiles * len(crad) > MAX_SPHERES:
        raise InputError(
            f"radius = {radius}: the tiled cells would hold about {n_tiles * len(crad)} spheres "
            f"(limit {MAX_SPHERES}); use a larger radius or a smaller specimen")
    pos, rad, count = tile_cell(cpos, crad, clen, lo, hi)
    keep = inside(pos, rad, shape, lo, hi)
    info.update(cell_repeat=[int(c) for c in count])
    return pos[keep], rad[keep], info


def generate(radius, fuzz, rng, shape, lo, hi, vol, unit_radii=None):
    """The registry's entry (:data:`jcfpm.specimen.METHODS`): :func:`random_dense_pack` with
    :data:`PERI_SPHERES_IN_CELL` spheres in the cell (or the graded cell's ``unit_radii``), in spatial order.
    Returns (positions, radii, method attrs)."""
    pos, rad, info = random_dense_pack(radius, fuzz, rng, shape, lo, hi, PERI_SPHERES_IN_CELL, unit_radii)
    if len(rad):
        o = spatial_order(pos, rad, lo, hi)
        pos, rad = pos[o], rad[o]
    return pos, rad, info
