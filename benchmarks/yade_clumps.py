"""Clump packings side by side: jcfpm against Yade 2023.02a on the same clumps, and the price of clumps.

For each template (``--templates``) and seed, ``jcfpm pack --clump T`` makes the clump packing of a small
cylinder (``--diameter``, ``--height``, ``--radius``: the sphere packing the clumps replace, each clump the
volume of its sphere) and exports it as a Yade text file (fifth column: the clump); the uniaxial scene then
runs in jcfpm (``yade_compat=true``, one thread) and in Yade (``benchmarks/yade_clump_scene.py``: the clumps
made by ``appendClumped(..., discretization)``, the same grid for mass and inertia, the loaded layers driven
through their clumps, the stress area jcfpm reports), thesis Table 4.4 parameters at gamma 1.45.  The sphere
packing itself also runs in jcfpm, for the shape's effect and for the cost per member-step.

Yade's strain is the strainer's (the first layer clumps' centres, length L0); jcfpm's gauge is the first
layer member's, so its strains are put on Yade's gauge (times h0 / L0) before the curves are compared.  Per
run: E (secant 10-50 % of the peak), UCS, the strain at peak and at the first reach of 95 % of it, bonds,
mass and inertia of the clumps, wall time.  Both codes run at every time-step factor of ``--dt`` (Yade's
``O.dt = f PWaveTimeStep()``, jcfpm's ``dt_safety``): a change of the time step moves only the crack sequence,
so each code's spread over them is its own noise, against which their difference is read.  Writes ``benchmarks/results/yade_clumps.json`` and ``.md``.  Runs
are kept in ``--work`` and skipped when their output is there.  Skips with one line where ``yade`` is not on
PATH.

    python benchmarks/yade_clumps.py [--templates dimer trimer tetrahedron] [--seeds 1 2] [--dt 0.8 0.79 0.78]
           [--jobs 2] [--work DIR]
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT))

from _measure import machine  # noqa: E402

SCENE = HERE / "yade_clump_scene.py"
RESULTS = HERE / "results"


def metrics(strain, stress):
    from jcfpm.scenes.analysis import curve_summary

    s = curve_summary(strain, stress)
    i = next(i for i in range(len(stress)) if stress[i] >= 0.95 * s["ucs"])
    return dict(young_modulus=s["young_modulus"], ucs=s["ucs"], strain_at_peak=s["strain_at_peak"],
                strain_at_95pct=float(strain[i]))


def make_packing(work, template, seed, a):
    h5, txt = work / f"{template}_s{seed}.h5", work / f"{template}_s{seed}.txt"
    if not h5.exists():
        cmd = [sys.executable, "-m", "jcfpm", "pack", "--radius", str(a.radius), "--diameter", str(a.diameter),
               "--height", str(a.height), "--seed", str(seed), "--out", str(h5)]
        if template != "none":
            cmd += ["--clump", template, "--clump-discretization", str(a.discretization), "--export-yade", str(txt)]
        subprocess.run(cmd, check=True, capture_output=True)
    return h5, txt


def run_jcfpm(h5, out, dt=0.8):
    if not out.exists():
        subprocess.run([sys.executable, "-m", "jcfpm", "simulate", "--packing", str(h5), "--out", str(out),
                        "--param", "yade_compat=true", "--param", "threads=1", "--param", "record_every=100",
                        "--param", f"dt_safety={dt}", "--quiet"], check=True, capture_output=True)
    from jcfpm.io import read_run

    r = read_run(out)
    return r["attrs"], r["history"]


def run_yade(txt, area, out, a, dt=0.8):
    if not out.exists():
        log = out.with_suffix(".log")
        with open(log, "w") as fh:
            subprocess.run(["yade", "-n", "-j1", "-x", str(SCENE), f"pack={txt}", f"area={area!r}",
                            f"disc={a.discretization}", f"out={out}", "recper=100", f"dts={dt}"], check=True,
                           stdout=fh, stderr=subprocess.STDOUT)
    return json.loads(out.read_text())


def _tag(dt):
    return "" if dt == 0.8 else f"_dt{dt:g}"


def one(work, template, seed, a):
    """Both codes at every time-step factor of ``--dt`` on one packing: their metrics per dt, each code's mean
    and spread over the dt (its own noise), the difference of the means."""
    import numpy as np

    from jcfpm.io import read_clumps, read_packing
    from jcfpm.params import validate_params
    from jcfpm.scenes import get_scene

    h5, txt = make_packing(work, template, seed, a)
    runs = {}
    for dt in a.dt:
        ja, jh = run_jcfpm(h5, work / f"{template}_s{seed}_jcfpm{_tag(dt)}.h5", dt)
        runs[dt] = (ja, jh)
    ja = runs[a.dt[0]][0]
    row = dict(template=template, seed=seed, n_spheres=int(ja["n_particles"]), n_clumps=int(ja["n_clumps"]),
               bonds=int(ja["n_bonds_initial"]), jcfpm_steps=int(ja["steps"]), jcfpm_wall_s=float(ja["wall_time_s"]),
               jcfpm_member_steps_per_s=float(ja["particle_steps_per_s"]))
    if template == "none":
        row["jcfpm"] = metrics(np.asarray(runs[a.dt[0]][1]["strain"]), np.asarray(runs[a.dt[0]][1]["stress"]))
        return row
    per = {"jcfpm": {}, "yade": {}}
    for dt in a.dt:
        jat, jht = runs[dt]
        y = run_yade(txt, float(ja["stress_area"]), work / f"{template}_s{seed}_yade{_tag(dt)}.json", a, dt)
        eps = np.asarray(jht["strain"]) * float(jat["gauge_length"]) / float(y["L0_m"])  # on Yade's gauge
        per["jcfpm"][dt] = metrics(eps, np.asarray(jht["stress"]))
        per["yade"][dt] = metrics(np.asarray(y["history"]["strain"]), np.asarray(y["history"]["stress"]))
    row["per_dt"] = {code: {f"{dt:g}": m for dt, m in d.items()} for code, d in per.items()}
    for code in ("jcfpm", "yade"):
        keys = per[code][a.dt[0]]
        row[code] = {k: float(np.mean([per[code][dt][k] for dt in a.dt])) for k in keys}
        row[code + "_spread"] = {k: float(np.ptp([per[code][dt][k] for dt in a.dt]) / row[code][k]) for k in keys}
    row["diff"] = {k: row["jcfpm"][k] / row["yade"][k] - 1.0 for k in row["yade"]}
    pos, rad, attrs = read_packing(h5)
    t = get_scene("uniaxial")(pos, rad, validate_params({"yade_compat": True}), attrs, clump_id=read_clumps(h5))
    y = json.loads((work / f"{template}_s{seed}_yade.json").read_text()) if 0.8 in a.dt else None
    row.update(yade_bonds=int(y["bonds_initial"]) if y else None, yade_steps=int(y["steps"]) if y else None,
               yade_wall_s=float(y["wall_s"]) if y else None,
               clump_mass_rel_diff=float(t.sc.clump_mass.sum() / y["clump_mass_kg"] - 1.0) if y else None,
               clump_inertia_rel_diff=float(t.sc.clump_inertia.sum() / y["clump_inertia_sum"] - 1.0) if y else None)
    return row


def table(rows, dts):
    n = len(dts)
    out = [f"Each code's mean over the {n} time-step factors {', '.join(f'{d:g}' for d in dts)} (its spread over them, "
           "max - min over the mean, in brackets); the difference is jcfpm's mean over Yade's.", "",
           "| packing | seed | clumps (members) | bonds jcfpm / Yade | E jcfpm / Yade [GPa] | diff | UCS jcfpm / Yade [MPa] | "
           "diff | strain at peak jcfpm / Yade | diff | strain at 95 % of the peak | diff | mass, inertia diff |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "yade" not in r:
            j = r["jcfpm"]
            out.append(f"| spheres | {r['seed']} | {r['n_spheres']} spheres | {r['bonds']} / - | "
                       f"{j['young_modulus'] / 1e9:.2f} | - | {j['ucs'] / 1e6:.2f} | - | {j['strain_at_peak']:.5f} | - | "
                       f"{j['strain_at_95pct']:.5f} | - | - |")
            continue
        j, y, d, js, ys = r["jcfpm"], r["yade"], r["diff"], r["jcfpm_spread"], r["yade_spread"]

        def cell(k, scale, fmt):
            return (f"{j[k] / scale:{fmt}} ({100 * js[k]:.1f} %) / {y[k] / scale:{fmt}} ({100 * ys[k]:.1f} %) | "
                    f"{100 * d[k]:+.2f} %")
        out.append(f"| {r['template']} | {r['seed']} | {r['n_clumps']} ({r['n_spheres']}) | {r['bonds']} / {r['yade_bonds']} | "
                   f"{cell('young_modulus', 1e9, '.2f')} | {cell('ucs', 1e6, '.2f')} | {cell('strain_at_peak', 1, '.5f')} | "
                   f"{cell('strain_at_95pct', 1, '.5f')} | {r['clump_mass_rel_diff']:.1e}, {r['clump_inertia_rel_diff']:.1e} |")
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--templates", nargs="+", default=["dimer", "trimer", "tetrahedron"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--radius", type=float, default=1.25e-3, help="radius of the spheres the clumps replace [m]")
    ap.add_argument("--diameter", type=float, default=0.025, help="cylinder diameter [m]")
    ap.add_argument("--height", type=float, default=0.05, help="cylinder height [m]")
    ap.add_argument("--discretization", type=int, default=15, help="grid cells across a clump [-]")
    ap.add_argument("--dt", nargs="+", type=float, default=[0.8, 0.79, 0.78],
                    help="time-step safety factors, both codes (the first must be 0.8: the mass check reads its run)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--work", default="/tmp/jcfpm_yade_clumps")
    ap.add_argument("--out", default=str(RESULTS / "yade_clumps"))
    a = ap.parse_args(argv)
    if shutil.which("yade") is None:
        print("yade not on PATH: skipped (apt-get install -y yade)")
        return 0
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    cases = [("none", s) for s in a.seeds] + [(t, s) for t in a.templates for s in a.seeds]
    with ThreadPoolExecutor(a.jobs) as ex:
        rows = list(ex.map(lambda c: one(work, c[0], c[1], a), cases))
    res = dict(machine=machine(), command=" ".join(["python", "benchmarks/yade_clumps.py"] + (argv or sys.argv[1:])),
               specimen=dict(diameter=a.diameter, height=a.height, radius=a.radius, discretization=a.discretization),
               rows=rows)
    Path(a.out + ".json").write_text(json.dumps(res, indent=1))
    Path(a.out + ".md").write_text(table(rows, a.dt) + "\n")
    print(table(rows, a.dt))
    return 0


if __name__ == "__main__":
    sys.exit(main())
