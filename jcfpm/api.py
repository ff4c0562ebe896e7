"""High-level entry points shared by the command line and the workflow scripts."""
from __future__ import annotations

import logging
from pathlib import Path

from . import io
from .io import InputError, fingerprint
from .params import param_units, validate_params
from .reporting.vtk import export_final, write_xdmf
from .scenes import get_scene
from .specimen import check_packing, make_clump_packing, make_packing, specimen_attrs


def pack(out, method, radius, fuzz=0.0, seed=1, shape="cylinder", diameter=0.05, height=0.1, box=None,
         export_yade=None, clump=None, clump_discretization=15, grading=None):
    """Generate a packing and write it to ``out`` (HDF5); returns its attributes.  ``clump``: a clump template
    (:func:`jcfpm.specimen.clumps.read_template`: a name or a file): every sphere replaced by a clump of its
    volume, the overlaps then relaxed (:func:`jcfpm.specimen.make_clump_packing`); ``clump_discretization``:
    the grid on which each clump's mass and inertia are integrated at simulation time; ``grading``: ``(sizes
    [m], passing [-])`` of a grading curve (:mod:`jcfpm.specimen.grading`), ``radius`` then None."""
    box = tuple(box) if box is not None else None
    if clump is not None:
        pos, rad, clump_id, attrs = make_clump_packing(method, radius, clump, clump_discretization, fuzz=fuzz,
                                                       seed=seed, shape=shape, diameter=diameter, height=height,
                                                       box=box, grading=grading)
    else:
        pos, rad, attrs = make_packing(method, radius, fuzz=fuzz, seed=seed, shape=shape, diameter=diameter,
                                       height=height, box=box, grading=grading)
        clump_id = None
    io.write_packing(out, pos, rad, attrs, clump_id=clump_id)
    if export_yade:
        io.write_yade_text(export_yade, pos, rad, clump_id)
    return attrs


#: the packing attributes that make the specimen (a resume must find them as the checkpoint has them)
SPECIMEN_KEYS = ("shape", "diameter", "height", "box_lx", "box_ly", "box_lz")


def simulate(packing, params, out, progress=None, overwrite=True, resume=False, checkpoint_every_s=300.0,
             on_sample=None, log=print, params_file=None, specimen=None):
    """Validate ``params``, read ``packing``, run the test scene ``params['scene']`` and write the
    run file ``out``.

    ``specimen``: the specimen of a packing that carries none (a Yade text packing), a dict of
    :func:`jcfpm.specimen.specimen_attrs`' keywords ``shape`` ("cylinder" | "box"), ``diameter``,
    ``height``, ``box`` = (lx, ly, lz) [m] (``jcfpm simulate --shape --diameter --height --box``); a
    size not given is taken from the sphere extent.  A packing without a shape and without
    ``specimen['shape']`` is refused, as is a shape or size that disagrees with the packing's.  The
    stress area and how it was obtained go to ``log`` before the run starts (and to the run file:
    ``stress_area``, ``stress_area_method``).

    Everything is checked before the run starts.  Every ``checkpoint_every_s`` seconds
    the full state goes to ``out.checkpoint``; with ``resume`` a run continues from
    it (bit for bit) if it belongs to the same packing and parameters.  Once the run file is
    written, the XDMF files through which ParaView opens it go beside it, ``OUT.xdmf`` (the spheres) and
    ``OUT.cracks.xdmf`` (:func:`jcfpm.reporting.vtk.write_xdmf`; also after a resume); then the checkpoint is
    removed, so a run killed between the two keeps it.  ``params_file``: the parameter file the values came
    from (:func:`jcfpm.params.load_params_file`), recorded as the run's attribute ``params_file``.
    Returns the run's attributes.
    """
    params = validate_params(params)
    test_cls = get_scene(params["scene"])
    out = Path(out)
    if out.exists() and not overwrite:
        raise InputError(f"--out {out}: file exists (use --force to overwrite)")
    if not out.parent.exists():
        raise InputError(f"--out {out}: folder {out.parent} does not exist")
    pos, rad, pattrs = io.read_packing(packing)
    clump_id = io.read_clumps(packing)
    spec = dict(specimen or {})
    unknown = sorted(set(spec) - {"shape", "diameter", "height", "box", "clump_discretization"})
    if unknown:
        raise InputError(f"specimen: unknown key {unknown[0]!r}; allowed: shape, diameter, height, box, "
                         "clump_discretization")
    disc = spec.pop("clump_discretization", None)
    if clump_id is not None:
        if disc is not None and "clump_discretization" in pattrs and int(disc) != int(pattrs["clump_discretization"]):
            raise InputError(f"clump_discretization = {disc}: the packing {packing} was made with "
                             f"{pattrs['clump_discretization']}")
        if disc is None and "clump_discretization" not in pattrs:
            raise InputError(f"{packing}: a packing with clumps but no clump_discretization (the grid cells across a "
                             "clump on which its mass and inertia are integrated, Yade's `discretization`): give it "
                             "(jcfpm simulate --clump-discretization N, N >= 1)")
        pattrs["clump_discretization"] = int(pattrs.get("clump_discretization", disc))
        if pattrs["clump_discretization"] < 1:
            raise InputError(f"clump_discretization = {pattrs['clump_discretization']}: must be >= 1")
    elif disc is not None:
        raise InputError(f"clump_discretization = {disc}: the packing {packing} has no clumps")
    check_packing(pos, rad, pattrs, packing, clump_id)  # overlaps; positions against the packing's own attributes
    pattrs, _ = specimen_attrs(pos, rad, pattrs, source=packing, **spec)  # sizes given: against the extent
    fp = fingerprint(pos, rad, params, clump_id)
    ck = io.checkpoint_path(out)
    test = None
    if resume and ck.exists():
        arrays, scalars, ck_params, ck_attrs, ck_fp = io.read_checkpoint(ck)
        if ck_fp != fp:
            raise InputError(f"{ck}: checkpoint of another packing or other parameters; "
                             "delete it or run without --resume")
        for k in SPECIMEN_KEYS:
            if k in ck_attrs and k in pattrs and ck_attrs[k] != pattrs[k]:
                raise InputError(f"{ck}: checkpoint of a specimen with {k} = {ck_attrs[k]!r}, not {pattrs[k]!r}; "
                                 "delete it or run without --resume")
        # a checkpoint written before text packings needed a shape: the specimen as given now
        test = test_cls.from_checkpoint_state(arrays, scalars, params, {**pattrs, **ck_attrs})
        log(f"resuming {out} from {ck} at step {test.sc.step}")
    elif resume:
        log(f"no checkpoint {ck}: starting from step 0")
    if test is None:
        log_ = logging.getLogger("jcfpm")
        log_.info("%s: setting up %d spheres and compiling the kernels (numba: about 20 s the first time in an "
                  "environment, then loaded from its cache)", out, len(rad))
        test = test_cls(pos, rad, params, pattrs, clump_id=clump_id)
    log(f"stress area {test.area * 1e6:.1f} mm² ({test.area_note})")

    def save(t):
        arrays, scalars = t.checkpoint_state()
        io.write_checkpoint(ck, arrays, scalars, t.params, t.attrs, fp)

    res = test.run(progress=progress, on_sample=on_sample, checkpoint=save if checkpoint_every_s else None,
                   checkpoint_every_s=checkpoint_every_s or 0.0)
    extra = {"packing": str(packing)}
    if params_file is not None:
        extra["params_file"] = str(params_file)
    for k in ("generator", "shape", "diameter", "height", "box_lx", "box_ly", "box_lz", "solid_fraction", "seed",
              "fuzz", "radius", "clump_template", "d_min", "d_max"):
        if k in pattrs:
            extra["packing_" + k] = pattrs[k]
    io.write_run(out, res, extra, param_units=param_units(params))
    write_xdmf(out, res)  # beside the run file, referencing its datasets (shapes from res: nothing read back)
    if ck.exists():
        ck.unlink()
    at = res["attrs"]
    logging.getLogger("jcfpm").info("%s written: status %s, %d steps in %.1f s (set-up %.1f s, kernels %.1f s)",
                                    out, at["status"], at["steps"], at["wall_time_s"], at.get("setup_time_s", 0.0),
                                    at.get("jit_load_time_s", 0.0))
    return at


def export_vtk(run_file, outdir=None, prefix=None):
    """Write the final state of the run file ``run_file`` as ParaView files (``jcfpm export-vtk``): the
    spheres, the cracks and the crack discs, one ``.vtu`` each, and a one-frame ``.pvd`` per kind
    (:func:`jcfpm.reporting.vtk.export_final`, the fields of the ``--vtk-every`` series).

    ``outdir``: the folder (created), unset: ``RUN_vtk`` beside ``RUN.h5`` (the folder of ``jcfpm simulate
    --vtk-every``); ``prefix``: the file names' prefix, unset: ``RUN_final`` (so that the series of a run in
    the same folder is kept).  A file that is not a jcfpm run file, a prefix with a folder in it and an
    ``outdir`` that is a file are refused (:class:`InputError`, naming it) before anything is written.
    Returns ``{kind: [vtu, pvd]}`` (``cracks`` and ``discs`` absent for a run file written before cracks
    were recorded).
    """
    run_file = Path(run_file)
    if not run_file.exists():
        raise InputError(f"{run_file}: not found")
    kind = io.file_kind(run_file)
    if kind != "jcfpm-run":
        what = {"yade-text": "not an HDF5 file", "jcfpm-packing": "a packing"}.get(kind, f"kind = {kind!r}")
        raise InputError(f"{run_file}: not a jcfpm run file ({what}); export-vtk reads the run files of "
                         "jcfpm simulate")
    outdir = Path(outdir) if outdir is not None else run_file.with_name(run_file.stem + "_vtk")
    if outdir.exists() and not outdir.is_dir():
        raise InputError(f"-o {outdir}: a file, not a folder")
    prefix = f"{run_file.stem}_final" if prefix is None else str(prefix)
    if not prefix or Path(prefix).name != prefix or prefix in (".", ".."):
        raise InputError(f"--prefix {prefix!r}: a file-name prefix, without a folder (the folder is -o)")
    return export_final(io.read_run(run_file, final=True), outdir, prefix)
