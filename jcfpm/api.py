"""High-level entry points shared by the command line and the workflow scripts."""
from __future__ import annotations

from pathlib import Path

from . import io
from .io import InputError


def pack(out, method, radius, fuzz=0.0, seed=1, shape="cylinder", diameter=0.05, height=0.1, box=None,
         export_yade=None):
    """Generate a packing and write it to ``out`` (HDF5); returns its attributes."""
    from .packing import make_packing

    pos, rad, attrs = make_packing(method, radius, fuzz=fuzz, seed=seed, shape=shape, diameter=diameter,
                                   height=height, box=tuple(box) if box is not None else None)
    io.write_packing(out, pos, rad, attrs)
    if export_yade:
        io.write_yade_text(export_yade, pos, rad)
    return attrs


def simulate(packing, params, out, progress=None, overwrite=True):
    """Validate ``params``, read ``packing``, run the uniaxial test and write the run file ``out``.

    Everything is checked before the run starts.  Returns the run's attributes.
    """
    from .loading import run_uniaxial
    from .params import validate_params

    params = validate_params(params)
    out = Path(out)
    if out.exists() and not overwrite:
        raise InputError(f"--out {out}: file exists (use --force to overwrite)")
    if not out.parent.exists():
        raise InputError(f"--out {out}: folder {out.parent} does not exist")
    pos, rad, pattrs = io.read_packing(packing)
    if len(rad) < 10:
        raise InputError(f"packing {packing}: {len(rad)} spheres; a uniaxial test needs at least 10")
    res = run_uniaxial(pos, rad, params, pattrs, progress=progress)
    extra = {"packing": str(packing)}
    for k in ("generator", "shape", "diameter", "height", "solid_fraction", "seed", "fuzz", "radius"):
        if k in pattrs:
            extra["packing_" + k] = pattrs[k]
    io.write_run(out, res, extra)
    return res["attrs"]
