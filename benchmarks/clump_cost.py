"""The price of clumps per step: the uniaxial step of clump packings against that of the sphere packing they
replace, side by side in one process, in steady state.

For the sphere packing (``jcfpm pack`` of the given cylinder and radius) and each template's clump packing of
it, a uniaxial test (thesis parameters, one thread) is set up and warmed up; then, ``--repeats`` times in turn
over the packings, ``--steps`` steps are timed after a first ``--steps`` (the step-count difference, so the
start-up cancels).  Reported per packing: the median wall time per step, per member-step (the spheres,
members included) and per clump-step (a grain: a clump or a sphere), and their ratios to the spheres'.  Writes
``benchmarks/results/clump_cost.json``.

    python benchmarks/clump_cost.py [--templates dimer trimer tetrahedron] [--radius 1.25e-3] [--steps 400]
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from _measure import machine  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--templates", nargs="+", default=["dimer", "trimer", "tetrahedron"])
    ap.add_argument("--radius", type=float, default=1.25e-3)
    ap.add_argument("--diameter", type=float, default=0.05)
    ap.add_argument("--height", type=float, default=0.1)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default=str(HERE / "results" / "clump_cost.json"))
    a = ap.parse_args(argv)
    import numba

    from jcfpm.params import validate_params
    from jcfpm.scenes import get_scene
    from jcfpm.specimen import make_clump_packing, make_packing

    numba.set_num_threads(1)
    p = validate_params({"threads": 1})
    tests = {}
    pos, rad, at = make_packing("random", a.radius, seed=1, diameter=a.diameter, height=a.height)
    tests["spheres"] = (get_scene("uniaxial")(pos, rad, p, at), len(rad))
    for t in a.templates:
        mp, mr, cid, cat = make_clump_packing("random", a.radius, t, 15, seed=1, diameter=a.diameter, height=a.height)
        tests[t] = (get_scene("uniaxial")(mp, mr, p, cat, clump_id=cid), int(cat["n_clumps"]))
    for test, _ in tests.values():
        test.sc.warm_up()
        test.sc.advance(a.steps)
    per_step = {k: [] for k in tests}
    for _ in range(a.repeats):
        for k, (test, _) in tests.items():
            t0 = time.perf_counter()
            test.sc.advance(a.steps)
            t1 = time.perf_counter()
            test.sc.advance(2 * a.steps)
            t2 = time.perf_counter()
            per_step[k].append(((t2 - t1) - (t1 - t0)) / a.steps)
    rows = {}
    for k, (test, grains) in tests.items():
        s = statistics.median(per_step[k])
        rows[k] = dict(members=int(test.sc.n), grains=grains, bonds=int(test.sc.n_bonds), s_per_step=s,
                       s_per_member_step=s / test.sc.n, s_per_grain_step=s / grains)
    base = rows["spheres"]
    for r in rows.values():
        r["per_member_step_ratio"] = r["s_per_member_step"] / base["s_per_member_step"]
        r["per_grain_step_ratio"] = r["s_per_grain_step"] / base["s_per_grain_step"]
        r["per_bond_step_ratio"] = (r["s_per_step"] / r["bonds"]) / (base["s_per_step"] / base["bonds"])
    res = dict(machine=machine(), command="python benchmarks/clump_cost.py " + " ".join(argv or sys.argv[1:]),
               radius=a.radius, diameter=a.diameter, height=a.height, steps=a.steps, repeats=a.repeats, rows=rows,
               samples=per_step)
    Path(a.out).write_text(json.dumps(res, indent=1))
    for k, r in rows.items():
        print(f"{k:12s} {r['members']:7d} members {r['grains']:7d} grains {r['bonds']:8d} bonds  "
              f"{r['s_per_step'] * 1e3:7.2f} ms/step  per member-step x{r['per_member_step_ratio']:.2f}  "
              f"per grain-step x{r['per_grain_step_ratio']:.2f}  per bond-step x{r['per_bond_step_ratio']:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
