"""Command line: jcfpm pack, simulate, inspect, export-vtk, calibrate, infer (also ``python -m jcfpm``).

Exit codes: 0 success, 2 bad input (nothing written), 3 the run failed or diverged
(a run file with its status is written so that nothing computed is lost), or the calibration
did not meet its targets within ``--max-evaluations`` (its best evaluation is written).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from . import __version__
from .io import FINISHED, InputError

PSI_PER_PA = 1.0 / 6894.757293168


def _fmt_mpa(pa):
    return f"{pa / 1e6:.3f} MPa ({pa * PSI_PER_PA:.0f} psi)" if math.isfinite(pa) else "n/a"


# ----------------------------------------------------------------------------- pack
def cmd_pack(a):
    from .api import pack

    grading = None
    if a.grading and a.fuller is not None:
        raise InputError("--grading and --fuller: give one")
    if a.grading or a.fuller is not None:
        from .specimen.grading import fuller, read_grading

        if a.radius is not None:
            raise InputError("--radius and a grading (--grading, --fuller): give one; a graded packing's radii "
                             "come from its curve")
        if a.fuller is not None:
            if a.d_max is None or a.d_min is None:
                raise InputError("--fuller Q needs --d-max and --d-min, the largest and smallest diameters [m]")
            grading = fuller(a.fuller, a.d_max, a.d_min)
        else:
            grading = read_grading(a.grading)
    elif a.radius is None:
        raise InputError("--radius [m] is required (or a grading: --grading FILE, --fuller Q --d-max D --d-min d)")
    elif a.d_max is not None or a.d_min is not None:
        raise InputError("--d-max/--d-min belong to --fuller")
    attrs = pack(a.out, a.method, a.radius, fuzz=a.fuzz, seed=a.seed, shape=a.shape, diameter=a.diameter,
                 height=a.height, box=a.box, export_yade=a.export_yade, clump=a.clump,
                 clump_discretization=a.clump_discretization, grading=grading)
    what = (f"{attrs['n_clumps']} clumps ({attrs['clump_template']}, {attrs['n_particles']} spheres)"
            if a.clump else f"{attrs['n_particles']} spheres")
    print(f"{a.out}: {what}, solid fraction {100 * attrs['solid_fraction']:.2f} %")
    return 0


# ----------------------------------------------------------------------------- simulate
def cmd_simulate(a):
    from .api import simulate
    from .params import load_params_file, parse_assignments, validate_params
    from .reporting.progress import ProgressPrinter, setup_logging
    from .reporting.vtk import xdmf_paths

    on_sample = None
    if a.vtk_every < 0:
        raise InputError(f"--vtk-every {a.vtk_every}: must be >= 0 steps (0: no VTK output)")
    if a.vtk_every:
        from .reporting.vtk import VtkWriter

        out = Path(a.out)
        vtk_dir = Path(a.vtk_dir) if a.vtk_dir else out.with_name(out.stem + "_vtk")
        on_sample = VtkWriter(vtk_dir, prefix=out.stem, every=a.vtk_every)
    params = parse_assignments(a.param)
    if a.scene is not None:
        if "scene" in params and params["scene"] != a.scene:
            raise InputError(f"--scene {a.scene} and --param scene={params['scene']}: give one")
        params["scene"] = a.scene
    if a.params:  # the file's values under the command line's (--param, --scene win)
        params = {**load_params_file(a.params), **params}
    if not a.quiet:
        setup_logging()
    limits = validate_params(params)
    progress = None if a.quiet else ProgressPrinter(max_strain=limits["max_strain"], max_steps=limits["max_steps"])
    at = simulate(a.packing, params, a.out, progress=progress, overwrite=a.force or a.resume,
                  resume=a.resume, checkpoint_every_s=a.checkpoint_every, on_sample=on_sample,
                  params_file=a.params, specimen=specimen_options(a))
    if on_sample is not None:
        print(f"ParaView: {on_sample.pvd('particles')}, {on_sample.pvd('cracks')} and {on_sample.pvd('discs')} "
              f"({len(on_sample.frames['particles'])} frames)")
    scene = _scene_class(at)
    modulus = f"E {at['young_modulus'] / 1e9:.2f} GPa, " if scene.MODULUS_LABEL else ""
    print(f"{a.out}: {at['scene']} test, status {at['status']}, {peak_label(at)} {_fmt_mpa(at['peak_stress'])} "
          f"at {scene.STRAIN_LABEL} {at['strain_at_peak']:.5f}, "
          f"{modulus}{at['steps']} steps in {at['wall_time_s']:.1f} s "
          f"({at['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s)")
    spheres, cracks = xdmf_paths(a.out)
    print(f"ParaView: open {spheres} (spheres) and {cracks} (cracks), or jcfpm export-vtk {a.out}")
    return 0 if at["status"] in FINISHED else 3


def specimen_options(a):
    """The specimen options of ``jcfpm simulate`` (those given) as :func:`jcfpm.api.simulate`'s ``specimen``."""
    given = dict(shape=a.shape, diameter=a.diameter, height=a.height, box=a.box,
                 clump_discretization=getattr(a, "clump_discretization", None))
    return {k: v for k, v in given.items() if v is not None}


def _scene_class(at):
    """The registered scene class of a run (its labels); the base class for an unknown name."""
    from .scenes import SCENES
    from .scenes.base import LoadTest

    return SCENES.get(str(at.get("scene", "uniaxial")), LoadTest)


def peak_label(at):
    """The scene's name for its peak (``UCS``, ``UTS``, ...) for a run that failed (status ``ok``:
    stopped after the post-peak drop); ``no failure reached (STATUS): peak so far`` for one that
    stopped at max_strain / max_steps first, whose peak is not a strength."""
    if at.get("status") != "ok":
        return f"no failure reached ({at.get('status')}): peak so far"
    return _scene_class(at).PEAK_LABEL


# ----------------------------------------------------------------------------- inspect
def describe_run(run):
    at = run["attrs"]
    peak = at.get("peak_stress", at.get("ucs"))
    bt, bs = int(at.get("broken_tensile", 0)), int(at.get("broken_shear", 0))
    nb = int(at.get("n_bonds_initial", 0))
    scene = _scene_class(at)
    lines = [
        f"status               {at.get('status')}",
        f"scene                {at.get('scene', 'uniaxial')}",
        f"{peak_label(at) + ' ':<21s}{_fmt_mpa(peak)}",
        f"{scene.STRAIN_LABEL + ' at peak ':<21s}{at['strain_at_peak']:.5f}",
    ] + ([f"{scene.MODULUS_LABEL + ' ':<21s}{at['young_modulus'] / 1e9:.3f} GPa (secant 10-50 % of peak)"]
         if scene.MODULUS_LABEL else []) + [
        f"spheres              {int(at['n_particles'])}",
        f"bonds                {nb} (coordination {at['coordination']:.2f}, gamma {at.get('gamma')})",
        f"broken bonds         {bt + bs} ({100 * (bt + bs) / max(nb, 1):.1f} %): {bt} tensile, {bs} shear",
        f"steps                {int(at['steps'])} x dt {at['dt']:.4g} s",
        f"run time             {at['wall_time_s']:.1f} s ({at['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s, "
        f"{int(at.get('threads', 1))} thread{'s' if int(at.get('threads', 1)) != 1 else ''})",
        f"stress area          {at['stress_area'] * 1e6:.1f} mm^2 ({at.get('stress_area_method')})",
        f"gauge length         {at['gauge_length'] * 1e3:.3f} mm",
    ]
    return "\n".join(lines)


def describe_packing(pos, rad, attrs, gamma, clump_id=None):
    import numpy as np

    from .core.clumps import exclude_pairs
    from .core.neighbours import pairs_within

    n = len(rad)
    pairs = pairs_within(pos, rad, gamma)
    nb = len(pairs if clump_id is None else exclude_pairs(pairs, np.asarray(clump_id)))  # none inside a clump
    lines = [f"spheres              {n}"]
    if clump_id is not None:
        nc = len(np.unique(clump_id[clump_id >= 0]))
        lines.append(f"clumps               {nc} ({attrs.get('clump_template', 'clumps')}; "
                     f"{int(np.sum(clump_id < 0))} spheres on their own)")
    if "solid_fraction" in attrs:
        lines.append(f"solid fraction       {100 * float(attrs['solid_fraction']):.2f} % ({attrs.get('shape')})")
    lines += [
        f"radius               min {rad.min() * 1e3:.4f} mm, mean {rad.mean() * 1e3:.4f} mm, max {rad.max() * 1e3:.4f} mm",
        f"extent               x {np.ptp(pos[:, 0]) * 1e3:.2f} mm, y {np.ptp(pos[:, 1]) * 1e3:.2f} mm, "
        f"z {(pos[:, 2] + rad).max() * 1e3 - (pos[:, 2] - rad).min() * 1e3:.2f} mm",
        f"coordination         {2 * nb / max(n, 1):.2f} at gamma {gamma} ({nb} bonds)",
    ]
    if rad.max() > rad.min():
        h, e = np.histogram(rad, bins=8)
        lines.append("radius histogram [mm]")
        lines += [f"  {e[i] * 1e3:.4f}-{e[i + 1] * 1e3:.4f}  {h[i]}" for i in range(len(h))]
    return "\n".join(lines)


def cmd_inspect(a):
    from . import io

    path = Path(a.file)
    if not path.exists():
        raise InputError(f"{path}: not found")
    kind = io.file_kind(path)
    if kind == "jcfpm-run":
        run = io.read_run(path)
        print(describe_run(run))
        if a.plot is not None:
            png = Path(a.plot) if a.plot else path.with_suffix(".png")
            from .reporting.figures import plot_curves
            plot_curves([(run["history"]["strain"], run["history"]["stress"], path.stem)], png)
            print(f"figure: {png}")
        if a.cracks is not None:
            from .reporting.cracks import crack_figures
            for png in crack_figures(path, Path(a.cracks) if a.cracks else path.parent, f"{path.stem}_cracks"):
                print(f"figure: {png}")
        if a.snapshot is not None:
            from .reporting.cracks import snapshot
            full = io.read_run(path, final=True)
            if "cracks" not in full:
                raise InputError(f"{path}: no 'cracks' group (written before cracks were recorded): re-run it for "
                                 "a snapshot")
            png = Path(a.snapshot) if a.snapshot else path.with_name(f"{path.stem}_snapshot.png")
            print(f"figure: {snapshot(full, png, color=a.snapshot_color)}")
        return 0
    pos, rad, attrs = io.read_packing(path)
    print(describe_packing(pos, rad, attrs, a.gamma, io.read_clumps(path)))
    return 0


# ----------------------------------------------------------------------------- export-vtk
def cmd_export_vtk(a):
    from .api import export_vtk

    written = export_vtk(a.run, a.out_dir, prefix=a.prefix)
    for kind, files in written.items():
        print(f"{kind:10s} {files[0]}  ({files[1].name})")
    if "cracks" not in written:
        print(f"{a.run}: no 'cracks' group (written before cracks were recorded): the spheres only")
    return 0


# ----------------------------------------------------------------------------- infer
def cmd_infer(a):
    from .api import pack, simulate
    from .studies.infer import run_inference

    s = run_inference(a.config, a.out, simulate=simulate, pack=pack)
    print(f"{a.out}: posterior of {s['samples']} samples, ESS {s['ess']:.1f}; MAP "
          + ", ".join(f"{k} {v:.4g}" for k, v in s["map"]["parameters"].items()) + "; "
          + ", ".join(f"{k} {100 * t['error_map']:+.2f} %" for k, t in s["targets"].items()))
    return 0


# ----------------------------------------------------------------------------- calibrate
def _bounds(items):
    """``NAME`` or ``NAME=LO:HI`` (--free) into ``{name: (lo, hi) or None}``."""
    out = {}
    for it in items:
        name, _, rng = it.partition("=")
        name = name.strip()
        if not rng:
            out[name] = None
            continue
        lo, sep, hi = rng.partition(":")
        try:
            out[name] = (float(lo), float(hi))
        except ValueError:
            raise InputError(f"--free {it!r}: expected NAME or NAME=LO:HI (numbers, in the parameter's unit)") from None
        if not sep:
            raise InputError(f"--free {it!r}: expected NAME or NAME=LO:HI")
    return out


def cmd_calibrate(a):
    from .studies.calibrate import calibrate
    from .params import parse_assignments

    def numbers(items, what):
        out = {}
        for k, v in parse_assignments(items).items():
            try:
                out[k] = float(v)
            except ValueError:
                raise InputError(f"--{what} {k}={v!r}: not a number") from None
        return out

    res = calibrate(a.packing, parse_assignments(a.param), _bounds(a.free or ["cohesion", "tensile_strength", "young"]),
                    numbers(a.target, "target"), a.out_dir, tolerance=numbers(a.tolerance, "tolerance"),
                    max_evaluations=a.max_evaluations, secant_steps=a.secant_steps,
                    tie_strengths=not a.untie_strengths, target_curve=a.target_curve,
                    curve_keys=tuple(k.strip() for k in a.curve_targets.split(",") if k.strip()),
                    curve_post_peak=a.curve_post_peak, curve_sign=a.curve_sign)
    state = "converged" if res["converged"] else "NOT converged (best evaluation kept)"
    print(f"{a.out_dir}: {state} after {res['evaluations']} evaluations ({res['runs']} runs, "
          f"{res['wall_time_s']:.0f} s of runs): UCS {_fmt_mpa(res['ucs_mean'])} ± {res['ucs_std'] / 1e6:.3f} MPa, "
          f"strain at peak {res['strain_at_peak_mean']:.5f} ± {res['strain_at_peak_std']:.5f}"
          + (f", UTS {_fmt_mpa(res['uts_mean'])} ± {res['uts_std'] / 1e6:.3f} MPa" if "tension" in res["scenes"] else ""))
    c = res.get("curve")
    if c:
        print(f"  curve misfit {c['misfit']:.4f} (tolerance {c['tolerance']:g}, {'met' if c['met'] else 'NOT met'}): "
              f"RMS stress difference / lab peak on {c['grid_points']} strains 0-{c['grid_end']:.5f} "
              + (f"(to {c['post_peak']:g} of the lab peak after it)" if c["post_peak"] is not None else "(pre-peak)")
              + f"; report {Path(a.out_dir) / 'report.md'}, figure {Path(a.out_dir) / 'calibration.png'}")
    for k, v in res["parameters"].items():
        print(f"  {k} = {v:.6g}")
    return 0 if res["converged"] else 3


# ----------------------------------------------------------------------------- main
class _Help(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """The default after every option's help that has one (not after flags, required or unset
    options); the epilogs (examples, parameter list) as written."""

    def _get_help_string(self, action):
        d = action.default
        if action.required or d is None or d is False or d == [] or d == argparse.SUPPRESS or action.nargs == 0:
            return action.help
        return super()._get_help_string(action)


EXAMPLES = {
    "pack": """examples:
  jcfpm pack --radius 1.25e-3 --out pack.h5                      # the thesis cylinder, 50 x 100 mm
  jcfpm pack --method hexagonal --radius 1e-3 --shape box --box 0.01 0.01 0.02 --out hex.h5
  jcfpm pack --radius 1.25e-3 --fuzz 0.2 --seed 2 --out fuzz.h5 --export-yade fuzz.txt
  jcfpm pack --radius 1.25e-3 --clump dimer --out dimers.h5          # every sphere a dimer of its volume
  jcfpm pack --fuller 0.5 --d-max 4e-3 --d-min 1e-3 --out fuller.h5   # graded: Fuller's curve, 1-4 mm
  jcfpm pack --grading sieve.csv --out graded.h5                      # graded: a sieve table""",
    "simulate": """examples:
  jcfpm simulate --packing pack.h5 --out run.h5                   # uniaxial compression, thesis parameters
  jcfpm simulate --packing pack.h5 --scene tension --out uts.h5   # direct tension
  jcfpm simulate --packing yade.txt --shape cylinder --param gamma=1.4 --param yade_compat=true --out run.h5
  jcfpm simulate --packing prism.txt --shape box --box 0.01 0.01 0.02 --out run.h5   # a text packing's specimen
  jcfpm simulate --packing pack.h5 --params cal/params.yaml --param gamma=1.4 --out run.h5   # calibrated values
  jcfpm simulate --packing pack.h5 --out run.h5 --resume          # continue from run.h5.checkpoint""",
    "inspect": """examples:
  jcfpm inspect run.h5 --plot                                     # summary and run.png
  jcfpm inspect run.h5 --cracks figs/                             # crack figures
  jcfpm inspect run.h5 --snapshot out.png                         # 3D picture of the broken specimen
  jcfpm inspect pack.h5 --gamma 1.4                               # packing: count, solid fraction, coordination""",
    "export-vtk": """examples:
  jcfpm export-vtk run.h5                                         # run_vtk/run_final_{particles,cracks,discs}_NNNNNN.vtu, .pvd
  jcfpm export-vtk run.h5 -o vtk/ --prefix end                    # vtk/end_particles_NNNNNN.vtu, vtk/end_particles.pvd, ...
(ParaView opens the run file itself through run.xdmf and run.cracks.xdmf, which jcfpm simulate writes beside it)""",
    "calibrate": """examples:
  jcfpm calibrate --packing p1.h5 --packing p2.h5 --target ucs=13.72e6 --target strain_at_peak=0.00197 --out-dir cal
  jcfpm calibrate --packing p1.h5 --packing p2.h5 --curve config/curves/fib_mc2010_fcm13.72MPa.csv --out-dir cal
    (a lab curve, header with units 'strain [-],stress [MPa]'; its peak and strain at peak are targets, and
     so is its misfit: RMS stress difference to the lab curve up to its peak / lab peak <= --tolerance curve=0.05)
  jcfpm calibrate --packing p.h5 --curve lab.csv --curve-targets ucs --curve-post-peak 0.85 --tolerance curve=0.1 --out-dir cal
  jcfpm calibrate --packing p1.h5 --packing p2.h5 --target ucs=13.72e6 --target strain_at_peak=0.00197 --target uts=1.72e6 --out-dir cal2
    (uts: direct tension; every evaluation runs both tests on each packing, c and t move apart)""",
    "infer": """examples:
  jcfpm infer config/quick.yaml --out results/inference    # the quick profile's infer section (about 1 min)
  jcfpm infer config/config.yaml                           # the thesis case: 4 x 24 samples x 3 seeds (hours)
(the file alone: its infer section, params and specimen; re-running it keeps every finished file)""",
}


def build_parser():
    from .params import PARAMS
    from .scenes import SCENES
    from .specimen import METHODS

    p = argparse.ArgumentParser(
        prog="jcfpm", formatter_class=_Help,
        description="JCFPM discrete-element solver: packings; uniaxial compression, direct tension, confined "
                    "compression and Brazilian splitting tests; calibration; ParaView files of a run. 'jcfpm SUBCOMMAND --help' shows each subcommand's options and examples.",
        epilog="exit codes: 0 done, 2 bad input (nothing written), 3 the run diverged or a calibration missed "
               "its targets.\ndocumentation: README.md and docs/ in the repository")
    p.add_argument("--version", action="version", version=f"jcfpm {__version__}")
    sub = p.add_subparsers(dest="cmd", required=True, metavar="SUBCOMMAND")

    s = sub.add_parser("pack", help="generate a packing (HDF5)", formatter_class=_Help, epilog=EXAMPLES["pack"],
                       description="Generate a sphere packing of a cylinder or box specimen (jcfpm.specimen).")
    s.add_argument("--method", choices=list(METHODS), default="random",
                   help="generator: " + ", ".join(f"{k} = {v.summary}" for k, v in METHODS.items()))
    s.add_argument("--radius", type=float, default=None, help="sphere radius [m] (mean radius with --fuzz)")
    s.add_argument("--fuzz", type=float, default=0.0, help="relative radius spread: R (1 ± fuzz) [-]")
    s.add_argument("--seed", type=int, default=1, help="random seed")
    s.add_argument("--shape", choices=["cylinder", "box"], default="cylinder", help="specimen shape")
    s.add_argument("--diameter", type=float, default=0.05, help="cylinder diameter [m]")
    s.add_argument("--height", type=float, default=0.1, help="cylinder height [m]")
    s.add_argument("--box", type=float, nargs=3, metavar=("LX", "LY", "LZ"), help="box size [m] (--shape box)")
    s.add_argument("--out", required=True, help="output packing file (HDF5)")
    s.add_argument("--export-yade", metavar="FILE", help="also write a Yade SpherePack text file")
    s.add_argument("--grading", metavar="FILE", default=None,
                   help="a graded packing (method random): a sieve table, CSV 'size [m],passing [-]' (diameters, "
                        "cumulative fraction by mass from 0 at d_min to 1 at d_max), instead of --radius")
    s.add_argument("--fuller", type=float, default=None, metavar="Q",
                   help="a graded packing on Fuller's curve P = (d/d_max)^Q, cut at --d-min (Q about 0.5)")
    s.add_argument("--d-max", type=float, default=None, metavar="D", help="--fuller: largest diameter [m]")
    s.add_argument("--d-min", type=float, default=None, metavar="d", help="--fuller: smallest diameter [m]")
    s.add_argument("--clump", metavar="TEMPLATE", default=None,
                   help="replace every sphere by a rigid clump of the same volume (Yade's replaceByClumps): "
                        "sphere, dimer, trimer, tetrahedron, or a file of 'x y z r' member lines")
    s.add_argument("--clump-discretization", type=int, default=15, metavar="N",
                   help="grid cells across a clump on which its mass and inertia are integrated (Yade's "
                        "discretization) [-]")
    s.set_defaults(func=cmd_pack)

    plist = "\n".join(f"  {k} [{v.unit}] (default: {v.default}): {v.description}" for k, v in PARAMS.items())
    s = sub.add_parser("simulate", help=f"run a test scene ({', '.join(SCENES)})", formatter_class=_Help,
                       description="Run a test scene on a packing and write the run file (HDF5). A progress bar "
                                   "on a terminal; a timestamped line every minute in a log.",
                       epilog=EXAMPLES["simulate"] + "\n\nparameters (--param NAME=VALUE):\n" + plist)
    s.add_argument("--packing", required=True, help="packing: jcfpm HDF5 or Yade text (x y z r [clumpId])")
    s.add_argument("--scene", choices=list(SCENES), default=None,
                   help="test scene; unset: uniaxial, or --param scene=NAME")
    s.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="set a parameter (repeatable; list below)")
    s.add_argument("--params", metavar="FILE",
                   help="parameter file, YAML or JSON: NAME: VALUE lines or a params: section (the params.yaml "
                        "of jcfpm calibrate); --param and --scene win over it")
    s.add_argument("--shape", choices=["cylinder", "box"], default=None,
                   help="specimen shape of a packing that carries none (a Yade text packing: required); "
                        "a jcfpm packing's own shape must agree")
    s.add_argument("--diameter", type=float, default=None, metavar="D",
                   help="cylinder diameter [m] (--shape cylinder); unset: the packing's, else the sphere extent")
    s.add_argument("--height", type=float, default=None, metavar="H",
                   help="cylinder height [m] (--shape cylinder); unset: the packing's, else the sphere extent")
    s.add_argument("--box", type=float, nargs=3, default=None, metavar=("LX", "LY", "LZ"),
                   help="box size [m] (--shape box); unset: the packing's, else the sphere extent")
    s.add_argument("--clump-discretization", type=int, default=None, metavar="N",
                   help="a text packing with clumps (fifth column): grid cells across a clump for its mass and "
                        "inertia [-]; a jcfpm packing carries its own")
    s.add_argument("--out", required=True, help="run file (HDF5)")
    s.add_argument("--force", action="store_true", help="overwrite an existing run file")
    s.add_argument("--quiet", action="store_true", help="no progress bar or progress lines")
    s.add_argument("--resume", action="store_true", help="continue from OUT.checkpoint if there is one")
    s.add_argument("--checkpoint-every", type=float, default=300.0, metavar="SECONDS",
                   help="write OUT.checkpoint every SECONDS of wall time (0: never)")
    s.add_argument("--vtk-every", type=int, default=0, metavar="N",
                   help="write ParaView files (spheres, cracks, .pvd series) every N steps (0: off)")
    s.add_argument("--vtk-dir", metavar="DIR", help="folder of the ParaView files; unset: OUT without .h5 + _vtk")
    s.set_defaults(func=cmd_simulate)

    s = sub.add_parser("inspect", help="summarise a run file or a packing", formatter_class=_Help,
                       epilog=EXAMPLES["inspect"],
                       description="Summarise a run file (strength or peak so far, strain at peak, modulus, bonds, "
                                   "cracks) or a packing (count, solid fraction, radii, coordination).")
    s.add_argument("file", help="run file, packing file (HDF5) or Yade text packing")
    s.add_argument("--plot", nargs="?", const="", default=None, metavar="PNG",
                   help="save the stress-strain curve (PNG given without a name: RUN.png)")
    s.add_argument("--cracks", nargs="?", const="", default=None, metavar="DIR",
                   help="save the crack figures of a run, RUN_cracks_{map,curve,slice}.png and .pdf, in DIR "
                        "(without a name: beside RUN)")
    s.add_argument("--snapshot", nargs="?", const="", default=None, metavar="PNG",
                   help="save a 3D picture of the broken specimen (off-screen, matplotlib): spheres coloured by "
                        "--snapshot-color, cracks as discs by mode (without a name: RUN_snapshot.png)")
    s.add_argument("--snapshot-color", choices=("damage", "displacement"), default="damage",
                   help="sphere colour of --snapshot")
    s.add_argument("--gamma", type=float, default=1.45, help="interaction range for the packing coordination [-]")
    s.set_defaults(func=cmd_inspect)

    s = sub.add_parser("export-vtk", help="write the final state of a run file as ParaView (VTK) files",
                       formatter_class=_Help, epilog=EXAMPLES["export-vtk"],
                       description="Write the final state of a finished run, from its run file alone, as VTK XML "
                                   "files: the spheres (radius, displacement, velocity, broken bonds, damage), the "
                                   "cracks (one point per rupture: mode, normal, energy, disc radius, ...) and the "
                                   "cracks as discs (polygons), each with a one-frame .pvd collection "
                                   "(docs/visualisation.md).")
    s.add_argument("run", metavar="RUN", help="run file (HDF5, from jcfpm simulate)")
    s.add_argument("-o", "--out-dir", default=None, metavar="FOLDER",
                   help="folder of the files (created); unset: RUN_vtk beside RUN.h5")
    s.add_argument("--prefix", default=None, metavar="NAME",
                   help="file-name prefix: NAME_particles_NNNNNN.vtu (NNNNNN the last step), NAME_particles.pvd, ...; "
                        "unset: RUN_final")
    s.set_defaults(func=cmd_export_vtk)

    s = sub.add_parser("calibrate", help="calibrate parameters to a UCS, strain at peak, slope, UTS or curve",
                       formatter_class=_Help, epilog=EXAMPLES["calibrate"],
                       description="Find parameters whose seed-mean response meets the targets: a scaling step, "
                                   "secant steps, then a Nelder-Mead search (jcfpm.studies.calibrate).")
    s.add_argument("--packing", action="append", required=True, help="packing file; repeat for several seeds")
    s.add_argument("--target", action="append", default=[], metavar="NAME=VALUE",
                   help="ucs [Pa], strain_at_peak [-] or young_modulus [Pa] (secant 10-50 %% of the peak) from "
                        "uniaxial compression; uts [Pa] from direct tension (both tests then run on every packing)")
    s.add_argument("--curve", "--target-curve", dest="target_curve", metavar="CSV",
                   help="lab stress-strain curve, compression positive: CSV with the units in the header, e.g. "
                        "'strain [-],stress [MPa]' (strain [-], [1], [%%], [permille] or [‰], [µε] or [microstrain]; "
                        "stress [Pa], [kPa], [MPa], [GPa], [psi]; '#' lines are comments); a header without units is "
                        "refused. Its misfit (RMS stress difference between the seed-mean model curve and the lab "
                        "curve on 101 strains from 0 to the lab peak, over the lab peak; a model curve is 0 beyond "
                        "the end of its run) is a target: --tolerance curve=REL")
    s.add_argument("--curve-targets", default="ucs,strain_at_peak", metavar="KEYS",
                   help="point targets the curve sets besides its misfit (ucs, strain_at_peak, young_modulus; "
                        "'' for none)")
    s.add_argument("--curve-post-peak", type=float, metavar="F",
                   help="extend the misfit's strain grid past the lab peak to where the lab stress has fallen to F "
                        "of its peak (0 < F < 1, above the runs' stop_fraction; e.g. 0.85); unset: pre-peak only")
    s.add_argument("--curve-sign", type=int, choices=(1, -1), default=1,
                   help="-1: flip a curve given with compression negative (both columns negative; refused otherwise)")
    s.add_argument("--free", action="append", metavar="NAME[=LO:HI]",
                   help="parameter to calibrate, with bounds in its unit (cohesion, tensile_strength, young, gamma); "
                        "unset: cohesion, tensile_strength, young")
    s.add_argument("--untie-strengths", action="store_true",
                   help="move cohesion and tensile strength independently (unset: one factor, ratio kept)")
    s.add_argument("--param", action="append", default=[], metavar="NAME=VALUE", help="run parameters (start values)")
    s.add_argument("--tolerance", action="append", default=[], metavar="NAME=REL",
                   help="relative tolerance per target (unset: ucs=0.005, strain_at_peak=0.025, young_modulus=0.02, "
                        "uts=0.02; curve=0.05: the curve misfit [-])")
    s.add_argument("--max-evaluations", type=int, default=12, help="evaluations at most (each one run per packing)")
    s.add_argument("--secant-steps", type=int, default=4, help="secant steps after the scaling step")
    s.add_argument("--out-dir", required=True,
                   help="folder for summary.json, report.md, params.yaml, curves.csv, calibration.png")
    s.set_defaults(func=cmd_calibrate)

    s = sub.add_parser("infer", help="the posterior of the free parameters given targets (Bayesian calibration)",
                       formatter_class=_Help, epilog=EXAMPLES["infer"],
                       description="Sequential Monte Carlo over the prior box of the config's infer section "
                                   "(jcfpm.studies.infer, docs/calibration.md): iterations of samples, their runs, "
                                   "the posterior of all samples (posterior.csv, summary.json, report.md, "
                                   "corner.png, outputs.png).")
    s.add_argument("config", metavar="CONFIG.yaml", help="workflow config with an infer section (read alone)")
    s.add_argument("--out", default="results/inference", help="folder of the packings, runs and posterior")
    s.set_defaults(func=cmd_infer)
    return p


def main(argv=None):
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except InputError as e:
        print(f"jcfpm {args.cmd}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:  # a file that cannot be read or written: one line, no traceback
        name = f"{e.filename}: " if getattr(e, "filename", None) else ""
        print(f"jcfpm {args.cmd}: error: {name}{e.strerror or e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"jcfpm {args.cmd}: interrupted; no output written", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
