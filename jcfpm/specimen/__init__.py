"""Specimens: sphere packings of a cylinder or a box, by name, and the checks of a packing.

Numpy arrays in, numpy arrays out; no files.  All lengths in [m].

Specimens
    ``cylinder``: axis z, centred at x = y = 0, base at z = 0, top at z = ``height``
    (Yade's ``inCylinder((0,0,0), (0,0,h), D/2)``); ``box``: ``(lx, ly, lz)`` with its
    corner at the origin.  A sphere is kept only when it lies entirely inside.

Methods (thesis section 2.1.1.1), one module each, registered in :data:`METHODS` (:mod:`.methods`)
    ``random`` (:mod:`.random`): Yade's ``randomDensePack``, the generator of the thesis: a periodic
    cell of 2 000 spheres compacted by ``PeriIsoCompressor``, tiled over the specimen and clipped.
    ``relaxed`` (:mod:`.relaxed`): one untiled periodic cell over the whole specimen, overlaps
    removed by steepest descent (nothing repeats along the specimen).
    ``hexagonal`` (:mod:`.hexagonal`): Yade's ``regularHexa`` lattice (gap 0), one radius.
    ``rsa`` (:mod:`.rsa`): random sequential addition.

Fuzz (thesis eq. 5.4)
    radius = r (1 +/- fuzz): as Yade's ``makeCloud`` with ``rRelFuzz``, the radii are evenly spaced
    (uniform in number) over ``[r (1 - fuzz), r (1 + fuzz)]`` (:func:`fuzz_radii`), inserted largest
    first (``random``) or assigned in random order (``relaxed``); ``rsa`` draws each candidate
    radius uniformly from that range.  ``hexagonal`` is mono-disperse (fuzz must be 0).

Everything is seeded with ``numpy.random.default_rng(seed)`` and the kernels (:mod:`.kernels`) are
serial or write one output per sphere, so the same arguments give bit-identical arrays.

The other modules: :mod:`.methods` (the registry :data:`METHODS`), :mod:`.checks` (arguments,
packing checks), :mod:`.geometry` (the specimen's bounding box, and what the generators share: inside
mask, spatial order, fuzzed radii), :mod:`.statistics` (solid fraction, coordination, overlaps,
radius histogram).

Adding a method: one module with a ``generate`` function and one line in :data:`METHODS`
(:mod:`jcfpm.specimen.methods` states the contract).
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from .checks import MAX_OVERLAP, check_arguments, check_packing, specimen_attrs
from .geometry import MAX_SPHERES, SHAPES, fuzz_radii
from .hexagonal import hexagonal_lattice
from .methods import METHODS, Method, get_method
from .random import PERI_SPHERES_IN_CELL, periodic_cell, random_dense_pack, tile_cell
from .statistics import coordination, max_overlap, max_overlap_periodic, radius_histogram, solid_fraction


def make_packing(method, radius, fuzz=0.0, seed=1, shape="cylinder", diameter=0.05, height=0.1,
                 box=None, grading=None):
    """Generate a packing of the specimen.

    method : a name in :data:`METHODS` ("random" | "relaxed" | "hexagonal" | "rsa"); radius : mean
    radius r [m]; fuzz : relative radius spread [-], radii in r (1 +/- fuzz), 0 <= fuzz < 1;
    seed : integer >= 0; shape : "cylinder" (diameter, height [m]) | "box" (box = (lx, ly, lz) [m]).

    Returns (positions (n, 3) float64 [m], radii (n,) float64 [m], attrs dict) where attrs
    holds every argument, the specimen size, ``solid_fraction`` [-], ``n_particles`` and
    method-specific entries.  Raises :class:`jcfpm.errors.InputError` on bad arguments.

    grading : ``(sizes [m], passing [-])``, a grading curve (:mod:`jcfpm.specimen.grading`: a sieve table or
    Fuller's curve) for a method that takes one (``random``): the cell's radii at its quantiles, ``radius``
    ignored (give None) and recorded as the grading's number-mean radius, ``fuzz`` 0; the curve goes into
    the attributes (``grading_sizes``, ``grading_passing``, ``d_min``, ``d_max``).
    """
    unit_radii = None
    grading_attrs = {}
    if grading is not None:
        from .grading import check_grading, grading_radii, mean_radius

        if not METHODS.get(method, METHODS["random"]).graded:
            graded = [k for k, m in METHODS.items() if m.graded]
            raise InputError(f"method = {method!r}: takes no grading (methods that do: {', '.join(graded)})")
        if radius is not None:
            raise InputError("radius and a grading: give one (a graded packing's radii come from its curve)")
        if fuzz:
            raise InputError(f"fuzz = {fuzz!r}: must be 0 with a grading (the curve sets the radii)")
        sizes, passing = check_grading(*grading)
        radius = mean_radius(sizes, passing)
        from .random import PERI_SPHERES_IN_CELL as n_cell

        unit_radii = grading_radii(sizes, passing, n_cell) / radius
        grading_attrs = dict(grading_sizes=sizes.tolist(), grading_passing=passing.tolist(), d_min=float(sizes[0]),
                             d_max=float(sizes[-1]), radius_max=float(sizes[-1] / 2))
        check_arguments(method, float(sizes[-1] / 2), 0.0, seed, shape, diameter, height, box)  # the largest fits
    r, f, seed, (lo, hi, vol, size_attrs) = check_arguments(method, radius, fuzz, seed, shape, diameter,
                                                            height, box)
    rng = np.random.default_rng(seed)
    if unit_radii is None:
        pos, rad, extra = METHODS[method].generate(r, f, rng, shape, lo, hi, vol)
    else:
        pos, rad, extra = METHODS[method].generate(r, f, rng, shape, lo, hi, vol, unit_radii=unit_radii)
    pos = np.ascontiguousarray(pos, dtype=np.float64)
    rad = np.ascontiguousarray(rad, dtype=np.float64)
    attrs = dict(generator=method, radius=r, fuzz=f, seed=seed, shape=shape, **size_attrs,
                 specimen_volume=vol, solid_fraction=float(np.sum(4.0 / 3.0 * math.pi * rad ** 3) / vol),
                 n_particles=int(len(rad)))
    attrs.update(extra)
    attrs.update(grading_attrs)
    return pos, rad, attrs


def make_clump_packing(method, radius, template, discretization=15, fuzz=0.0, seed=1, shape="cylinder",
                       diameter=0.05, height=0.1, box=None, grading=None):
    """:func:`make_packing`, then every sphere replaced by a clump of ``template`` of its volume and the
    overlaps relaxed (:mod:`jcfpm.specimen.clumps`; the rotations drawn from ``seed``).  Returns (member
    positions (m, 3) [m], member radii (m,) [m], clump_id (m,), attrs): the sphere packing's attributes
    (``n_particles`` now the members, ``n_clumps`` the clumps; the solid fraction that of the clumps'
    volume, the spheres' they replaced) with ``clump_template``, ``clump_members``, ``clump_discretization``
    and the relaxation's record."""
    from .clumps import relax_clumps, replace_by_clumps

    if isinstance(discretization, bool) or not isinstance(discretization, (int, np.integer)) or discretization < 1:
        raise InputError(f"clump_discretization = {discretization!r}: must be an integer >= 1")
    pos, rad, attrs = make_packing(method, radius, fuzz=fuzz, seed=seed, shape=shape, diameter=diameter,
                                   height=height, box=box, grading=grading)
    _, _, _, (lo, hi, _vol, _size) = check_arguments(method, attrs["radius"], fuzz, seed, shape, diameter, height,
                                                     box)
    rng = np.random.default_rng([int(seed), 1])  # a stream of its own: the sphere packing stays the same
    mpos, mrad, clump_id, info = replace_by_clumps(pos, rad, template, rng)
    if info["clump_members"] > 1:
        mpos, relax = relax_clumps(mpos, mrad, clump_id, shape, lo, hi)
        info.update(relax)
    attrs.update(info, n_clumps=int(len(rad)), n_particles=int(len(mrad)), clump_discretization=int(discretization))
    return np.ascontiguousarray(mpos), np.ascontiguousarray(mrad), clump_id, attrs


__all__ = ["METHODS", "make_clump_packing", "Method", "get_method", "make_packing",
           "SHAPES", "MAX_SPHERES", "MAX_OVERLAP", "check_arguments", "check_packing", "specimen_attrs",
           "fuzz_radii",
           "hexagonal_lattice", "PERI_SPHERES_IN_CELL", "periodic_cell", "random_dense_pack", "tile_cell",
           "coordination", "max_overlap", "max_overlap_periodic", "radius_histogram", "solid_fraction"]
