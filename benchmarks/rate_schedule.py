"""Speed against accuracy of the adaptive loading schedule (rate_schedule: adaptive) on the thesis cylinder.

Every case runs once with the constant schedule (the reference) and once per adaptive variant
(``--factors`` x ``--transits``) on the same packing, one numba thread per run, ``--workers`` runs side by
side; the steps saved and the errors of the peak stress (UCS, UTS), the strain at peak and the modulus
against the constant run go to ``benchmarks/results/rate_schedule.json`` with a figure
(``docs/figures/performance/rate_schedule.png``: steps saved against the errors, every case named).

Cases (50 x 100 mm cylinder, R 1.25 mm, thesis parameters): random packings seeds 1-3 at gamma 1.2, 1.3,
1.45 and 1.5; hexagonal; fuzz 0.4; direct tension; confined at 2 MPa (the packings are made with
``jcfpm pack`` into ``--packings``, once).

    python benchmarks/rate_schedule.py --workers 2                       # the full chart
    python benchmarks/rate_schedule.py --cases random_g1.45 --seeds 1    # one case
"""
import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))

#: name -> (packing method, fuzz, parameters)
CASES = {
    "random_g1.2": ("random", 0.0, {"gamma": 1.2}),
    "random_g1.3": ("random", 0.0, {"gamma": 1.3}),
    "random_g1.45": ("random", 0.0, {"gamma": 1.45}),
    "random_g1.5": ("random", 0.0, {"gamma": 1.5}),
    "hexagonal": ("hexagonal", 0.0, {"gamma": 1.45}),
    "fuzz0.4": ("random", 0.4, {"gamma": 1.45}),
    "tension": ("random", 0.0, {"gamma": 1.45, "scene": "tension"}),
    "tension_g1.2": ("random", 0.0, {"gamma": 1.2, "scene": "tension"}),
    "tension_g1.5": ("random", 0.0, {"gamma": 1.5, "scene": "tension"}),
    "confined_2MPa": ("random", 0.0, {"gamma": 1.45, "scene": "confined", "confining_pressure": 2.0e6}),
}
#: cases run on every seed (the others on seed 1 only)
SEEDED = ("random_g1.2", "random_g1.3", "random_g1.45", "random_g1.5", "tension_g1.2", "tension_g1.5")


def packing(folder, method, fuzz, seed, radius=1.25e-3):
    from jcfpm.api import pack

    path = Path(folder) / f"{method}_r{radius:g}_f{fuzz:g}_s{seed}.h5"
    if not path.exists():
        pack(path, method, radius, fuzz=fuzz, seed=seed)
    return path


def one(job):
    """Run one (case, seed, schedule) and return its row."""
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    from jcfpm.io import read_packing
    from jcfpm.params import validate_params
    from jcfpm.scenes import run_test

    case, seed, path, params = job
    pos, rad, attrs = read_packing(path)
    p = validate_params({**params, "threads": 1})
    t0 = time.perf_counter()
    res = run_test(pos, rad, p, attrs)
    at = res["attrs"]
    early = early_stops(res["history"], p["stop_fraction"]) if p["rate_schedule"] == "constant" else {}
    return dict(early_stops=early, case=case, seed=seed, schedule=p["rate_schedule"], factor=p["rate_fast_factor"],
                transits=p["rate_ramp_transits"], steps=int(at["steps"]), wall_s=time.perf_counter() - t0,
                peak_stress=at["peak_stress"], strain_at_peak=at["strain_at_peak"],
                young_modulus=at["young_modulus"], status=at["status"], n_particles=int(at["n_particles"]),
                rate_switch_step=int(at.get("rate_switch_step", -1)),
                rate_ramp_end_step=int(at.get("rate_ramp_end_step", -1)))


#: stop fractions emulated on the constant run's history (the run is the same up to the earlier stop)
EARLY_STOPS = (0.6, 0.7, 0.8, 0.9)


def early_stops(hist, stop_fraction):
    """What a constant run would have given had it stopped once the stress fell below ``f`` of the peak
    (LoadTest.stop_reason's rule: more than 20 samples, below f x the peak so far), for each ``f`` of
    :data:`EARLY_STOPS` above the run's own ``stop_fraction``: steps, peak, strain at peak, modulus."""
    import numpy as np

    from jcfpm.scenes.analysis import curve_summary

    stress, strain, step = (np.asarray(hist[k]) for k in ("stress", "strain", "step"))
    out = {}
    for f in EARLY_STOPS:
        if f <= stop_fraction:
            continue
        peak, end = 0.0, len(stress) - 1
        for i, sig in enumerate(stress):
            if i + 1 > 20 and peak > 0 and sig < f * peak:
                end = i
                break
            peak = max(peak, sig)
        s = curve_summary(strain[: end + 1], stress[: end + 1])
        out[str(f)] = dict(steps=int(step[end]), peak_stress=s["ucs"], strain_at_peak=s["strain_at_peak"],
                           young_modulus=s["young_modulus"])
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    ap.add_argument("--seeds", type=int, default=3, help="seeds of the gamma cases (others: seed 1)")
    ap.add_argument("--factors", type=float, nargs="+", default=[2.0, 4.0])
    ap.add_argument("--transits", type=float, nargs="+", default=[5.0, 20.0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--packings", default="/tmp/jcfpm_rate_schedule_packings")
    ap.add_argument("--out", default=str(HERE / "results" / "rate_schedule.json"))
    ap.add_argument("--figure", default=str(ROOT / "docs" / "figures" / "performance" / "rate_schedule.png"))
    a = ap.parse_args(argv)
    Path(a.packings).mkdir(parents=True, exist_ok=True)
    jobs = []
    for case in a.cases:
        method, fuzz, params = CASES[case]
        for seed in range(1, (a.seeds if case in SEEDED else 1) + 1):
            path = packing(a.packings, method, fuzz, seed)
            jobs.append((case, seed, path, dict(params)))
            for f in a.factors:
                for tr in a.transits:
                    jobs.append((case, seed, path, dict(params, rate_schedule="adaptive", rate_fast_factor=f,
                                                        rate_ramp_transits=tr)))
    t0 = time.perf_counter()
    rows = []
    with ProcessPoolExecutor(a.workers) as ex:
        for row in ex.map(one, jobs):
            rows.append(row)
            print(f"{row['case']:14s} seed {row['seed']} {row['schedule']:8s} x{row['factor']:g} "
                  f"{row['transits']:g} transits: {row['steps']} steps, peak {row['peak_stress'] / 1e6:.4f} MPa, "
                  f"strain {row['strain_at_peak']:.6f}, E {row['young_modulus'] / 1e9:.3f} GPa, "
                  f"{row['wall_s']:.1f} s, {row['status']}", flush=True)
    ref = {(r["case"], r["seed"]): r for r in rows if r["schedule"] == "constant"}
    for r in rows:
        c = ref[(r["case"], r["seed"])]
        r["steps_saved"] = 1.0 - r["steps"] / c["steps"]
        for k in ("peak_stress", "strain_at_peak", "young_modulus"):
            r[f"{k}_error"] = r[k] / c[k] - 1.0
    for c in ref.values():  # the early stops as rows of their own ("stop_fraction" schedule)
        for f, e in c["early_stops"].items():
            row = dict(case=c["case"], seed=c["seed"], schedule="stop_fraction", factor=1.0, transits=0.0,
                       stop_fraction=float(f), steps=e["steps"], steps_saved=1.0 - e["steps"] / c["steps"])
            for k in ("peak_stress", "strain_at_peak", "young_modulus"):
                row[k] = e[k]
                row[f"{k}_error"] = e[k] / c[k] - 1.0
            rows.append(row)
    import platform

    out = dict(method=__doc__.split("\n\n")[1].replace("\n", " "), machine=platform.processor() or platform.machine(),
               cpu_count=os.cpu_count(), workers=a.workers, wall_s=time.perf_counter() - t0, rows=rows)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(out, indent=1))
    figure(rows, a.figure)
    print(f"wrote {a.out} and {a.figure}")


def figure(rows, path):
    from jcfpm.reporting.figures import plt, save_figure

    adaptive = [r for r in rows if r["schedule"] != "constant"]
    variants = sorted({(r["schedule"], r["factor"], r["transits"], r.get("stop_fraction", 0.0)) for r in adaptive})

    def name(v):
        return f"adaptive x{v[1]:g}, {v[2]:g} transits" if v[0] == "adaptive" else f"stop at {v[3]:g} of the peak"

    def key_of(r):
        return (r["schedule"], r["factor"], r["transits"], r.get("stop_fraction", 0.0))
    cases = sorted({r["case"] for r in adaptive})
    markers = dict(zip(cases, "osD^v<>px*"))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for ax, key, label, band in ((axes[0], "peak_stress_error", "peak stress (UCS, UTS) error [%]", 0.5),
                                 (axes[1], "strain_at_peak_error", "strain at peak error [%]", 2.0)):
        for i, v in enumerate(variants):
            for c in cases:
                pts = [r for r in adaptive if key_of(r) == v and r["case"] == c]
                ax.scatter([100 * r[key] for r in pts], [100 * r["steps_saved"] for r in pts], marker=markers[c],
                           color=f"C{i}", label=name(v) if (c == cases[0] and ax is axes[0]) else None, alpha=0.8)
        ax.axvspan(-band, band, color="0.9", zorder=0)
        ax.axvline(0, color="0.5", lw=0.8)
        ax.set_xlabel(label + f" (grey: ±{band:g} %)")
    axes[0].set_ylabel("steps saved against the constant rate [%]")
    axes[0].legend(fontsize=8, title="schedule")
    handles = [plt.Line2D([], [], ls="", marker=markers[c], color="0.3", label=c) for c in cases]
    axes[1].legend(handles=handles, fontsize=8, title="case")
    fig.suptitle("Fewer steps against the constant-rate run to stop_fraction 0.5, 50 x 100 mm cylinder, R 1.25 mm")
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path)


if __name__ == "__main__":
    main()
