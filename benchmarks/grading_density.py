"""The thesis' gap-filling hypothesis (section 6.2: small particles filling the gaps between large ones should
pack denser), in solid fractions: mono-disperse, fuzzed and graded packings of the ``random`` generator.

For every packing and seed: the solid fraction of the compacted periodic cell (the generator's own density,
free of the specimen's wall) and of the 50 x 100 mm cylinder, the count and the number-mean radius.  A graded
packing has a smaller mean radius than its d_max, and the cylinder's wall loss falls with the radius (Table
4.2), so each graded packing is also compared with the mono-disperse packing of its own mean radius.  Writes
``benchmarks/results/grading_density.{json,md}``.

    python benchmarks/grading_density.py [--seeds 1 2 3]
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from _measure import machine  # noqa: E402

#: (label, packing arguments); radii [m]
CASES = [
    ("mono 1.25 mm", dict(radius=1.25e-3)),
    ("fuzz 0.2", dict(radius=1.25e-3, fuzz=0.2)),
    ("fuzz 0.4", dict(radius=1.25e-3, fuzz=0.4)),
    ("fuzz 0.6", dict(radius=1.25e-3, fuzz=0.6)),
    ("Fuller 0.5, 2-5 mm", dict(fuller=(0.5, 5e-3, 2e-3))),
    ("Fuller 0.5, 1.25-5 mm", dict(fuller=(0.5, 5e-3, 1.25e-3))),
    ("Fuller 0.3, 1.25-5 mm", dict(fuller=(0.3, 5e-3, 1.25e-3))),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    ap.add_argument("--out", default=str(HERE / "results" / "grading_density"))
    a = ap.parse_args(argv)
    from jcfpm.specimen import make_packing
    from jcfpm.specimen.grading import fuller

    rows = []
    for label, kw in CASES:
        kw = dict(kw)
        grading = fuller(*kw.pop("fuller")) if "fuller" in kw else None
        per = []
        for s in a.seeds:
            radius = None if grading is not None else kw["radius"]
            pos, rad, at = make_packing("random", radius, fuzz=kw.get("fuzz", 0.0), seed=s, grading=grading)
            per.append(dict(seed=s, n=int(at["n_particles"]), solid_fraction=float(at["solid_fraction"]),
                            cell_solid_fraction=float(at["cell_solid_fraction"]), mean_radius=float(rad.mean()),
                            compaction_steps=int(at["compaction_steps"])))
        row = dict(label=label, seeds=per, d_ratio=(grading[0][-1] / grading[0][0]) if grading is not None else None)
        for k in ("solid_fraction", "cell_solid_fraction", "mean_radius", "n"):
            vals = [p[k] for p in per]
            row[k] = statistics.mean(vals)
            row[k + "_std"] = statistics.stdev(vals) if len(vals) > 1 else 0.0
        rows.append(row)
        print(label, f"{100 * row['cell_solid_fraction']:.2f} % cell, {100 * row['solid_fraction']:.2f} % cylinder, "
                     f"mean r {1e3 * row['mean_radius']:.3f} mm, {row['n']:.0f} spheres", flush=True)
    # the mono-disperse packings of the graded ones' mean radii (the cylinder's wall loss at that radius)
    for row in rows:
        if row["d_ratio"] is None:
            continue
        per = []
        for s in a.seeds:
            _, rad, at = make_packing("random", round(row["mean_radius"], 7), seed=s)
            per.append(float(at["solid_fraction"]))
        row["mono_same_mean_radius_solid_fraction"] = statistics.mean(per)
        row["mono_same_mean_radius_solid_fraction_std"] = statistics.stdev(per) if len(per) > 1 else 0.0
    lines = ["| packing | spheres | number-mean radius [mm] | cell solid fraction [%] | cylinder solid fraction [%] | "
             "mono-disperse at that mean radius [%] |", "|---|---|---|---|---|---|"]
    for r in rows:
        mono = (f"{100 * r['mono_same_mean_radius_solid_fraction']:.2f} ± "
                f"{100 * r['mono_same_mean_radius_solid_fraction_std']:.2f}"
                if "mono_same_mean_radius_solid_fraction" in r else "-")
        lines.append(f"| {r['label']} | {r['n']:.0f} | {1e3 * r['mean_radius']:.3f} | "
                     f"{100 * r['cell_solid_fraction']:.2f} ± {100 * r['cell_solid_fraction_std']:.2f} | "
                     f"{100 * r['solid_fraction']:.2f} ± {100 * r['solid_fraction_std']:.2f} | {mono} |")
    res = dict(machine=machine(), command="python benchmarks/grading_density.py " + " ".join(argv or sys.argv[1:]),
               seeds=a.seeds, rows=rows)
    Path(a.out + ".json").write_text(json.dumps(res, indent=1))
    Path(a.out + ".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
