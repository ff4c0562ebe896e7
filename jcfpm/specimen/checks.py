"""Checks: the arguments of a packing before it is generated, and a packing before it is tested.

:func:`check_arguments` validates what :func:`jcfpm.specimen.make_packing` is given (the workflow
calls it for every packing before any job starts): the method against the registry
(:data:`jcfpm.specimen.methods.METHODS`), the specimen (:func:`jcfpm.specimen.geometry.specimen_bounds`),
radius, fuzz and seed.  :func:`check_packing` refuses a packing (read from a file) with overlapping
spheres or spheres outside the specimen of its attributes.  :func:`specimen_attrs` gives a packing the
specimen shape and size a test scene reads (``jcfpm simulate --shape/--diameter/--height/--box``), and
refuses one that has no shape (a Yade text packing) or options that contradict its attributes.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from ..errors import InputError
from .geometry import SHAPES, specimen_bounds
from .methods import METHODS

#: largest overlap a packing may have, as a fraction of the smaller radius (Yade's random
#: packings reach about 1 %; bonds are stress-free at creation, so small overlaps are harmless)
MAX_OVERLAP = 0.05


def check_arguments(method, radius, fuzz=0.0, seed=1, shape="cylinder", diameter=0.05, height=0.1, box=None):
    """Validate :func:`jcfpm.specimen.make_packing` arguments without generating anything (the workflow
    calls this for every packing before any job starts).  Returns ``(radius, fuzz, seed, specimen)``
    with ``specimen = (lo, hi, volume, size attrs)``."""
    if method not in METHODS:
        raise InputError(f"method = {method!r}: must be one of {', '.join(METHODS)}")
    lo, hi, vol, size_attrs, scale, scale_name = specimen_bounds(shape, diameter, height, box)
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
    one_radius = METHODS[method].one_radius
    if one_radius and f != 0.0:
        raise InputError(f"fuzz = {fuzz!r}: must be 0 for method {method!r} ({one_radius})")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(f"seed = {seed!r}: must be an integer >= 0")
    return r, f, int(seed), (lo, hi, vol, size_attrs)


def check_packing(positions, radii, attrs, source, clump_id=None):
    """Refuse packings with overlapping spheres (more than :data:`MAX_OVERLAP`; two members of one clump may
    overlap: ``clump_id`` (n,), -1 for a sphere on its own) or spheres outside their specimen (from ``attrs``:
    ``shape`` and its size); ``source`` names the packing."""
    if len(radii) < 10:
        raise InputError(f"packing {source}: {len(radii)} spheres; a test needs at least 10")
    if clump_id is not None and len(clump_id) != len(radii):
        raise InputError(f"packing {source}: {len(clump_id)} clump ids for {len(radii)} spheres")
    pairs = cKDTree(positions).query_pairs(r=2.0 * float(radii.max()), output_type="ndarray")
    if len(pairs) and clump_id is not None:
        ca, cb = clump_id[pairs[:, 0]], clump_id[pairs[:, 1]]
        pairs = pairs[(ca < 0) | (ca != cb)]
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        dist = np.linalg.norm(positions[j] - positions[i], axis=1)
        rel = (radii[i] + radii[j] - dist) / np.minimum(radii[i], radii[j])
        k = int(np.argmax(rel))
        if rel[k] > MAX_OVERLAP:
            raise InputError(f"packing {source}: spheres {i[k]} and {j[k]} overlap by {100 * rel[k]:.1f} % of the "
                             f"smaller radius (at most {100 * MAX_OVERLAP:g} % allowed)")
    shape = str(attrs.get("shape", ""))
    tol = 1e-6 * float(radii.max())
    if shape == "cylinder" and "diameter" in attrs and "height" in attrs:
        out = ((np.hypot(positions[:, 0], positions[:, 1]) + radii > 0.5 * float(attrs["diameter"]) + tol)
               | (positions[:, 2] - radii < -tol) | (positions[:, 2] + radii > float(attrs["height"]) + tol))
    elif shape == "box" and "box_lx" in attrs:
        hi = np.array([float(attrs["box_lx"]), float(attrs["box_ly"]), float(attrs["box_lz"])])
        out = np.any((positions - radii[:, None] < -tol) | (positions + radii[:, None] > hi + tol), axis=1)
    else:
        return
    if out.any():
        k = int(np.flatnonzero(out)[0])
        raise InputError(f"packing {source}: sphere {k} at {positions[k].tolist()} (R {radii[k]:g} m) lies outside "
                         f"the {shape} specimen given in its attributes ({int(out.sum())} spheres outside)")


#: where a specimen's shape or size came from (the run file's ``stress_area_method`` names it)
FROM_PACKING = "the packing attributes"
FROM_EXTENT = "the sphere extent"
#: the size attributes of each shape, and the options that set them
SIZE_OPTIONS = {"cylinder": {"diameter": "diameter", "height": "height"},
                "box": {"box_lx": "box", "box_ly": "box", "box_lz": "box"}}


def _given_shape(attrs, source):
    shape = attrs.get("shape")
    if shape is None or str(shape).strip().lower() in ("", "none"):
        return None
    shape = str(shape).strip().lower()
    if shape not in SHAPES:
        raise InputError(f"packing {source}: attribute shape = {shape!r}: must be one of {', '.join(SHAPES)}")
    return shape


def specimen_attrs(positions, radii, attrs, shape=None, diameter=None, box=None, height=None, source="packing",
                   prefix="--"):
    """The packing attributes a test scene reads: ``shape`` and its size (``diameter``, ``height`` [m] of a
    cylinder; ``box_lx``, ``box_ly``, ``box_lz`` [m] of a box), from the packing's own attributes and the
    options ``shape`` ("cylinder" | "box"), ``diameter``, ``height``, ``box`` = (lx, ly, lz) [m]
    (``jcfpm simulate --shape --diameter --height --box``).  Returns ``(attrs, note)``: a copy of ``attrs``
    with the shape, the sizes given and, for the stress area's record, where each came from
    (``shape_from``, ``diameter_from``, ``height_from`` or ``box_from``: an option's name,
    :data:`FROM_PACKING`, or :data:`FROM_EXTENT` for a size the scene takes from the sphere extent);
    ``note`` says the same in one line.

    Refused (:class:`InputError`, ``source`` names the packing): a packing with no shape and no ``shape``
    option (a Yade text packing carries none); a ``shape`` that disagrees with the packing's; a size of
    the other shape; a size that disagrees with the packing's attributes or that the spheres do not fit
    in (the sphere extent, not the position, is compared: a text packing may lie anywhere).  The
    options are named ``prefix`` + key (``--shape``; the workflow's ``studies.NAME.packing.shape``).
    """
    attrs = dict(attrs or {})
    given = _given_shape(attrs, source)
    if shape is not None:
        shape = str(shape).strip().lower()
        if shape not in SHAPES:
            raise InputError(f"{prefix}shape {shape}: must be one of {', '.join(SHAPES)}")
    if shape is not None and given is not None and shape != given:
        raise InputError(f"{prefix}shape {shape}: packing {source} is a {given} specimen (its attribute shape = "
                         f"{given!r}); give {prefix}shape {given} or leave {prefix}shape out")
    if shape is None and given is None:
        raise InputError(f"packing {source}: it carries no specimen shape (a Yade text packing never does): give "
                         f"{prefix}shape cylinder [{prefix}diameter D] [{prefix}height H] or {prefix}shape box "
                         f"[{prefix}box LX LY LZ] [m]; a size not given is taken from the sphere extent")
    final = given or shape
    if final == "box" and (diameter is not None or height is not None):
        name = prefix + ("diameter" if diameter is not None else "height")
        raise InputError(f"{name}: an option of a cylinder; the specimen is a box (its size: {prefix}box LX LY LZ)")
    if final == "cylinder" and box is not None:
        raise InputError(f"{prefix}box: an option of a box; the specimen is a cylinder (its size: {prefix}diameter D, "
                         f"{prefix}height H)")
    sizes = {}
    if final == "cylinder":
        for key, v in (("diameter", diameter), ("height", height)):
            if v is not None:
                sizes[key] = _check_option(prefix + key, v)
    elif box is not None:
        try:
            b = [float(v) for v in box]
        except (TypeError, ValueError):
            b = []
        if len(b) != 3:
            raise InputError(f"{prefix}box {box!r}: must be three numbers LX LY LZ > 0 [m]")
        sizes.update(zip(("box_lx", "box_ly", "box_lz"), (_check_option(prefix + "box", v) for v in b)))
    for key, v in sizes.items():
        if key in attrs and not math.isclose(float(attrs[key]), v, rel_tol=1e-9):
            option = prefix + SIZE_OPTIONS[final][key]
            shown = " ".join(f"{sizes[k]:g}" for k in SIZE_OPTIONS["box"]) if final == "box" else f"{v:g}"
            raise InputError(f"{option} {shown}: packing {source} gives {key} = {float(attrs[key]):g} m in its "
                             f"attributes; give the same or leave {option} out")
    _check_fit(positions, radii, final, sizes, source, prefix)
    attrs.update(sizes)
    attrs["shape"] = final
    attrs["shape_from"] = prefix + "shape" if given is None else FROM_PACKING
    if final == "cylinder":
        for key in ("diameter", "height"):
            attrs[key + "_from"] = prefix + key if key in sizes else FROM_PACKING if key in attrs else FROM_EXTENT
        size = ", ".join((f"{n} {float(attrs[k]):g} m" if k in attrs else n) + " from " + attrs[k + "_from"]
                         for n, k in (("D", "diameter"), ("H", "height")))
    else:
        have = all(k in attrs for k in SIZE_OPTIONS["box"])
        attrs["box_from"] = prefix + "box" if sizes else FROM_PACKING if have else FROM_EXTENT
        size = (" x ".join(f"{float(attrs[k]):g}" for k in SIZE_OPTIONS["box"]) + " m" if have else "size")
        size += " from " + attrs["box_from"]
    return attrs, f"{final} (shape from {attrs['shape_from']}), {size}"


def _check_option(option, value):
    """``value`` as a finite float > 0, or :class:`InputError` naming the option."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        v = math.nan
    if not (math.isfinite(v) and v > 0):
        raise InputError(f"{option} {value!r}: must be a finite number > 0 [m]")
    return v


def _check_fit(positions, radii, shape, sizes, source, prefix):
    """Refuse sizes (given as options) that the packing's sphere extent does not fit in."""
    if not sizes:
        return
    pos, rad = np.asarray(positions, dtype=float), np.asarray(radii, dtype=float)
    lo, hi = np.min(pos - rad[:, None], axis=0), np.max(pos + rad[:, None], axis=0)
    tol = 1e-6 * float(rad.max())
    # a cylinder's widths along x and y are at most D (the extent's, not the position's, test)
    extent = {"height": hi[2] - lo[2], "box_lx": hi[0] - lo[0], "box_ly": hi[1] - lo[1], "box_lz": hi[2] - lo[2],
              "diameter": max(hi[0] - lo[0], hi[1] - lo[1])}
    for key, v in sizes.items():
        if extent[key] > v + tol:
            option = prefix + SIZE_OPTIONS[shape][key]
            raise InputError(f"{option}: {key} = {v:g} m, but the spheres of packing {source} span "
                             f"{float(extent[key]):g} m: they do not fit in that specimen")
