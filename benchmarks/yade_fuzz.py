"""Poly-disperse packings side by side: jcfpm against Yade 2023.02a on Yade's own fuzz packings.

For each radius fuzz (``rRelFuzz``) and seed, makes the packing with Yade's ``randomDensePack``
(``benchmarks/yade_fuzz_pack.py``: the thesis cylinder 50 x 100 mm, 1.25 mm, 2000 spheres per
cell), runs the uniaxial scene in Yade (``benchmarks/yade_uniax_scene.py``) and in jcfpm
(``yade_compat=true``, one thread) at each time-step safety factor of ``--dt`` (Yade's
``O.dt = f * PWaveTimeStep()``, jcfpm's ``dt_safety``), thesis Table 4.4 parameters at γ 1.45.
A change of the time step moves only the crack sequence, so the spread of each code over
``--dt`` is its own noise; the jcfpm-Yade difference is compared with it.

Per run: E (secant 10-50 % of the peak) [Pa], UCS [Pa], the strain at peak and where the stress
first reaches 90 % and 95 % of the peak [-], and the tensile and shear crack counts at those
strains.  Writes ``benchmarks/results/yade_fuzz.json`` (every run, the per-packing summary) and
``yade_fuzz_curves.json`` (the histories), and draws ``yade_fuzz.png`` (stress and cracks against
strain, one panel per packing).  Runs are kept in ``--work`` and skipped when their output is
there, so an interrupted benchmark resumes.  Skips with one line where ``yade`` is not on PATH.

    python benchmarks/yade_fuzz.py [--fuzz 0.2 0.4 0.6] [--seeds 1 2] [--dt 0.8 0.78] [--jobs 2]
           [--work DIR] [--param NAME=VALUE ...]
"""
from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(ROOT))

from _measure import machine  # noqa: E402
from yade_side_by_side import SCENE, YADE_KEYS  # noqa: E402  (the same Yade scene and its keys)

PACK_SCRIPT = HERE / "yade_fuzz_pack.py"
RESULTS = HERE / "results"
#: thesis Table 4.4 at gamma 1.45 (the Yade scene's defaults)
BASE = dict(gamma=1.45, cohesion=9e6, tensile_strength=3.163e6, young=17e9, poisson=0.15, density=2400.0,
            friction_deg=34.25, damping=0.4, strain_rate=0.5, max_strain=0.006)
LEVELS = (0.90, 0.95)


def metrics(strain, stress, tensile, shear):
    """E, UCS, strain at peak and at the first reach of 90/95 % of it, crack counts there."""
    from jcfpm.scenes.analysis import curve_summary
    s = curve_summary(strain, stress)
    k = max(range(len(stress)), key=lambda i: stress[i])
    out = dict(young_modulus=s["young_modulus"], ucs=s["ucs"], strain_at_peak=s["strain_at_peak"],
               tensile_at_peak=int(tensile[k]), shear_at_peak=int(shear[k]))
    for lev in LEVELS:
        i = next(i for i in range(len(stress)) if stress[i] >= lev * s["ucs"])
        tag = f"{round(100 * lev)}"
        out[f"strain_at_{tag}pct"] = float(strain[i])
        out[f"tensile_at_{tag}pct"] = int(tensile[i])
        out[f"shear_at_{tag}pct"] = int(shear[i])
    return out


def make_packing(fuzz, seed, work):
    path = work / f"pack_f{fuzz:g}_s{seed}.txt"
    if not path.exists():
        tmp = path.with_suffix(".part")
        subprocess.run(["yade", "-n", "-j1", "-x", str(PACK_SCRIPT), f"fuzz={fuzz!r}", f"seed={seed}", f"out={tmp}"],
                       check=True, cwd=str(work), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        tmp.rename(path)
    return path


def run_yade(pack, params, out):
    if out.exists():
        return json.loads(out.read_text())
    tmp = out.with_suffix(".part")
    cmd = (["yade", "-n", "-j1", "-x", str(SCENE), f"pack={pack}", f"out={tmp}"]
           + [f"{YADE_KEYS[k]}={params[k]!r}" for k in YADE_KEYS])
    with open(out.with_suffix(".log"), "w") as fh:
        subprocess.run(cmd, check=True, stdout=fh, stderr=subprocess.STDOUT, env=dict(os.environ, OMP_NUM_THREADS="1"))
    tmp.rename(out)
    return json.loads(out.read_text())


def run_jcfpm(pack, params, out):
    if out.exists():
        return json.loads(out.read_text())
    spec = out.with_suffix(".spec.json")
    spec.write_text(json.dumps(dict(packing=str(pack), params=params)))
    with open(out.with_suffix(".log"), "w") as fh:
        subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", str(spec), str(out)], check=True,
                       stdout=fh, stderr=subprocess.STDOUT, env=dict(os.environ, NUMBA_NUM_THREADS="1"), cwd=str(ROOT))
    return json.loads(out.read_text())


def worker(spec_path, out_path):
    from jcfpm.io import atomic_path, read_packing
    from jcfpm.params import validate_params
    from jcfpm.scenes import run_test
    spec = json.loads(Path(spec_path).read_text())
    pos, rad, attrs = read_packing(spec["packing"])
    attrs = dict(attrs, shape="cylinder")  # the Yade text packings are the thesis cylinder
    params = validate_params(dict(spec["params"], yade_compat=True, threads=1, record_every=100))
    res = run_test(pos, rad, params, attrs)
    h = res["history"]
    at = res["attrs"]
    doc = dict(N=len(rad), bonds_initial=int(at["n_bonds_initial"]), dt=float(at["dt"]), steps=int(at["steps"]),
               wall_s=float(at["wall_time_s"]), area_m2=float(at["stress_area"]), L0_m=float(at["gauge_length"]),
               history={k: [float(x) for x in h[k]] for k in ("step", "strain", "stress", "broken_tensile",
                                                                 "broken_shear")})
    with atomic_path(Path(out_path)) as tmp:
        Path(tmp).write_text(json.dumps(doc))
    os._exit(0)


def rel(a, b):
    return (a - b) / b


def summarise(runs, dts):
    """Per packing: each code's mean over dt and its spread (max - min over dt, relative to the
    mean), and jcfpm's mean against Yade's mean."""
    keys = ["young_modulus", "ucs", "strain_at_peak", "strain_at_90pct", "strain_at_95pct"]
    out = {}
    for pk in sorted({r["packing"] for r in runs}):
        rr = [r for r in runs if r["packing"] == pk]
        d = dict(fuzz=rr[0]["fuzz"], seed=rr[0]["seed"], N=rr[0]["N"])
        for code in ("yade", "jcfpm"):
            vals = {k: [r["metrics"][k] for r in rr if r["code"] == code] for k in keys}
            d[code] = {k: dict(mean=sum(v) / len(v), spread=(max(v) - min(v)) / (sum(v) / len(v)), n=len(v),
                               std=(sum((x - sum(v) / len(v)) ** 2 for x in v) / (len(v) - 1)) ** 0.5
                               if len(v) > 1 else None)
                       for k, v in vals.items()}
        d["jcfpm_vs_yade"] = {k: rel(d["jcfpm"][k]["mean"], d["yade"][k]["mean"]) for k in keys}
        # the difference of the means in standard errors of that difference (the dt scatter of each code)
        d["difference_in_standard_errors"] = {}
        for k in keys:
            y, j = d["yade"][k], d["jcfpm"][k]
            if y["std"] is not None and j["std"] is not None:
                se = (y["std"] ** 2 / y["n"] + j["std"] ** 2 / j["n"]) ** 0.5
                d["difference_in_standard_errors"][k] = (j["mean"] - y["mean"]) / se if se > 0 else None
        # the done-when of the issue: strain at peak within Yade's dt spread + 3 %, UCS 3 %, E 2 %
        d["within"] = dict(
            strain_at_peak=abs(d["jcfpm_vs_yade"]["strain_at_peak"]) <= d["yade"]["strain_at_peak"]["spread"] + 0.03,
            ucs=abs(d["jcfpm_vs_yade"]["ucs"]) <= 0.03, young_modulus=abs(d["jcfpm_vs_yade"]["young_modulus"]) <= 0.02)
        out[pk] = d
    return out


def pooled(summary):
    """Over every packing of each fuzz and over all: the mean of the per-packing jcfpm-Yade differences and
    its standard error (their scatter over the packings), per output."""
    keys = ["young_modulus", "ucs", "strain_at_peak", "strain_at_90pct", "strain_at_95pct"]
    groups = {f"fuzz {f:g}": [d for d in summary.values() if d["fuzz"] == f]
              for f in sorted({d["fuzz"] for d in summary.values()})}
    groups["all"] = list(summary.values())
    out = {}
    for name, ds in groups.items():
        row = {}
        for k in keys:
            v = [d["jcfpm_vs_yade"][k] for d in ds]
            m = sum(v) / len(v)
            se = ((sum((x - m) ** 2 for x in v) / (len(v) - 1)) ** 0.5 / len(v) ** 0.5) if len(v) > 1 else None
            row[k] = dict(mean=m, standard_error=se, packings=len(v))
        out[name] = row
    return out


def markdown(summary):
    """The per-packing table of docs/accuracy.md (means over the time steps; spread = (max - min) / mean)."""
    rows = ["| fuzz, seed | N | E: Yade [GPa], jcfpm | UCS: Yade [MPa], jcfpm | strain at peak: Yade, jcfpm "
            "| Yade's dt spread, jcfpm's | strain at 95 % of the peak: Yade, jcfpm | within (E 2 %, UCS 3 %, strain "
            "spread + 3 %) |", "|---|---|---|---|---|---|---|---|"]
    for d in summary.values():
        y, j, v = d["yade"], d["jcfpm"], d["jcfpm_vs_yade"]
        rows.append(
            f"| {d['fuzz']:g}, {d['seed']} | {d['N']} | {y['young_modulus']['mean'] / 1e9:.2f}, "
            f"{100 * v['young_modulus']:+.1f} % | {y['ucs']['mean'] / 1e6:.2f}, {100 * v['ucs']:+.1f} % | "
            f"{y['strain_at_peak']['mean']:.5f}, {100 * v['strain_at_peak']:+.1f} % | "
            f"{100 * y['strain_at_peak']['spread']:.1f} %, {100 * j['strain_at_peak']['spread']:.1f} % | "
            f"{y['strain_at_95pct']['mean']:.5f}, {100 * v['strain_at_95pct']:+.1f} % | "
            f"{'yes' if all(d['within'].values()) else 'no: ' + ', '.join(k for k, ok in d['within'].items() if not ok)} |")
    return "\n".join(rows) + "\n"


def markdown_pooled(pool):
    rows = ["| packings | E | UCS | strain at peak | strain at 95 % of the peak |", "|---|---|---|---|---|"]
    for name, r in pool.items():
        cell = [f"{100 * r[k]['mean']:+.2f} ± {100 * r[k]['standard_error']:.2f} %" if r[k]["standard_error"]
                is not None else f"{100 * r[k]['mean']:+.2f} %"
                for k in ("young_modulus", "ucs", "strain_at_peak", "strain_at_95pct")]
        rows.append(f"| {name} ({r['ucs']['packings']}) | " + " | ".join(cell) + " |")
    return "\n".join(rows) + "\n"


def draw(curves, summary, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator
    names = list(summary)
    ncol = min(3, len(names))
    nrow = math.ceil(len(names) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(5.2 * ncol, 4.0 * nrow), squeeze=False)
    for ax, pk in zip(axes.flat, names):
        ax2 = ax.twinx()
        for c in curves[pk]:
            col = "C0" if c["code"] == "yade" else "C3"
            ls = "-" if c["dt_safety"] == max(x["dt_safety"] for x in curves[pk]) else "--"
            lab = f"{'Yade 2023.02a' if c['code'] == 'yade' else 'jcfpm'}, dt {c['dt_safety']:g}·PWave"
            ax.plot(c["strain"], [s / 1e6 for s in c["stress"]], color=col, ls=ls, lw=1.2, label=lab)
            ax2.plot(c["strain"], [t + s for t, s in zip(c["tensile"], c["shear"])], color=col, ls=ls, lw=0.6,
                     alpha=0.5)
        s = summary[pk]
        v = s["jcfpm_vs_yade"]
        ax.set_title(f"fuzz {s['fuzz']:g}, seed {s['seed']}, N {s['N']}\njcfpm vs Yade (means over dt): E "
                     f"{100 * v['young_modulus']:+.1f} %, UCS {100 * v['ucs']:+.1f} %, strain at peak "
                     f"{100 * v['strain_at_peak']:+.1f} %\nYade's own dt spread of the strain at peak: "
                     f"{100 * s['yade']['strain_at_peak']['spread']:.1f} %", fontsize=8)
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.set_xlabel("axial strain [-]")
        ax.set_ylabel("axial stress [MPa] (thick)")
        ax2.set_ylabel("broken bonds, tensile + shear [-] (thin)")
        ax.set_xlim(left=0)
        ax.set_ylim(bottom=0)
        ax2.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5, loc="upper left")
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    fig.suptitle("Yade randomDensePack fuzz packings, thesis parameters, γ 1.45: Yade 2023.02a against jcfpm "
                 "(yade_compat)", fontsize=10)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--worker", nargs=2, help=argparse.SUPPRESS)
    ap.add_argument("--fuzz", type=float, nargs="+", default=[0.2, 0.4, 0.6])
    ap.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--dt", type=float, nargs="+", default=[0.8, 0.78], help="time-step safety factors")
    ap.add_argument("--jcfpm-dt", type=float, nargs="*", default=None,
                    help="jcfpm's own safety factors (default: those of --dt)")
    ap.add_argument("--more-dt", action="append", default=[], metavar="FUZZ=F,F",
                    help="more safety factors for the packings of one fuzz, both codes (a closer look at its noise)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--work", default=str(ROOT / ".bench" / "yade_fuzz"))
    ap.add_argument("--param", action="append", default=[], metavar="NAME=VALUE")
    ap.add_argument("--results", default=str(RESULTS))
    a = ap.parse_args(argv)
    if a.worker:
        return worker(*a.worker)
    if shutil.which("yade") is None:
        print("skipped: yade is not on PATH (Debian: apt-get install -y yade)")
        return 0
    from jcfpm.io import atomic_path
    from jcfpm.params import parse_assignments
    params = dict(BASE, **parse_assignments(a.param))
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    packs = {(f, s): make_packing(f, s, work) for f in a.fuzz for s in a.seeds}
    jdt = a.dt if a.jcfpm_dt is None else a.jcfpm_dt
    more = {}
    for item in a.more_dt:
        f, _, dts = item.partition("=")
        more[float(f)] = [float(x) for x in dts.split(",") if x]
    jobs = []
    for (f, s), pk in packs.items():
        for dt in a.dt + [d for d in more.get(f, []) if d not in a.dt]:
            jobs.append(("yade", f, s, dt, pk))
        for dt in jdt + [d for d in more.get(f, []) if d not in jdt]:
            jobs.append(("jcfpm", f, s, dt, pk))
    # the long Yade runs first, so that the two queues end together
    jobs.sort(key=lambda j: (j[0] != "yade", -j[1]))

    def one(job):
        code, f, s, dt, pk = job
        p = dict(params, dt_safety=dt)
        out = work / f"{code}_f{f:g}_s{s}_dt{dt:g}.json"
        t = time.time()
        r = run_yade(pk, p, out) if code == "yade" else run_jcfpm(pk, p, out)
        print(f"  {code:5s} fuzz {f:g} seed {s} dt {dt:g}: {r['steps']} steps, {time.time() - t:.0f} s", flush=True)
        return job, r

    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        done = list(ex.map(one, jobs))
    runs, curves = [], {}
    for (code, f, s, dt, pk), r in done:
        h = r["history"]
        if code == "yade":
            strain, stress, ten, sh = h["strain"], h["stress"], h["tensile_cracks"], h["shear_cracks"]
        else:
            strain, stress, ten, sh = h["strain"], h["stress"], h["broken_tensile"], h["broken_shear"]
        name = f"fuzz{f:g}_seed{s}"
        runs.append(dict(code=code, fuzz=f, seed=s, dt_safety=dt, packing=name, N=r["N"],
                         bonds_initial=r["bonds_initial"], dt=r["dt"], steps=r["steps"], wall_s=r["wall_s"],
                         area_m2=r["area_m2"], L0_m=r["L0_m"], metrics=metrics(strain, stress, ten, sh)))
        curves.setdefault(name, []).append(dict(code=code, dt_safety=dt, strain=strain, stress=stress, tensile=ten,
                                                shear=sh))
    summary = summarise(runs, a.dt)
    pool = pooled(summary)
    results = Path(a.results)
    results.mkdir(parents=True, exist_ok=True)
    doc = dict(what=__doc__.split("\n")[0], params=params, dt_safety=dict(yade=a.dt, jcfpm=jdt, more=more), runs=runs,
               summary=summary, pooled=pool, machine=machine(), wall_s=time.time() - t0,
               command="python benchmarks/yade_fuzz.py " + " ".join(sys.argv[1:]))
    with atomic_path(results / "yade_fuzz.json") as tmp:
        Path(tmp).write_text(json.dumps(doc, indent=1))
    with atomic_path(results / "yade_fuzz_curves.json") as tmp:
        Path(tmp).write_text(json.dumps(curves))
    draw(curves, summary, results / "yade_fuzz.png")
    table = markdown(summary) + "\n" + markdown_pooled(pool)
    with atomic_path(results / "yade_fuzz.md") as tmp:
        Path(tmp).write_text(table)
    print(table)
    for pk, d in summary.items():
        v = d["jcfpm_vs_yade"]
        print(f"{pk}: E {100 * v['young_modulus']:+.2f} %, UCS {100 * v['ucs']:+.2f} %, strain at peak "
              f"{100 * v['strain_at_peak']:+.2f} % (Yade dt spread {100 * d['yade']['strain_at_peak']['spread']:.2f} %, "
              f"jcfpm {100 * d['jcfpm']['strain_at_peak']['spread']:.2f} %), at 95 % {100 * v['strain_at_95pct']:+.2f} %")
    print(f"wrote {results / 'yade_fuzz.json'} and {results / 'yade_fuzz.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
