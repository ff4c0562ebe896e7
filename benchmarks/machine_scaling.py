"""What two threads can gain on this machine at all: numba loops of three kinds, 1 thread against N (issue 20).

Before reading a thread-scaling figure of the solver (``benchmarks/threads.py``), check the machine: on
virtual machines two vCPUs may sit on different core complexes or share a core with a neighbour, and
then even the simplest parallel loop does not scale.  Three ``prange`` loops, alternating 1 and N threads:

- compute-bound: 50 square roots per element of 2 M doubles (no memory traffic to speak of);
- DRAM-bound: a triad ``a = b + 1.5 c`` over 20 M doubles (480 MB a pass);
- cache-resident: the same triad over 100 k doubles (2.4 MB), 2 000 launches in a row, so that the
  cost of starting and joining a parallel region shows (the solver launches 4 such regions a step).

    python benchmarks/machine_scaling.py [--threads 2] [--repeats 3] [--out benchmarks/results/machine_scaling.json]

Medians of the repeats; the speed-up of each loop (time on 1 thread / time on N).  A benchmark, never part
of the test suite.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import numba
import numpy as np
from numba import njit, prange

from _measure import machine

HERE = Path(__file__).resolve().parent


@njit(parallel=True)
def compute(x):
    s = 0.0
    for i in prange(x.shape[0]):
        v = x[i]
        for _ in range(50):
            v = np.sqrt(v + 1.0)
        s += v
    return s


@njit(parallel=True)
def triad(a, b, c):
    for i in prange(a.shape[0]):
        a[i] = b[i] + 1.5 * c[i]


@njit
def triad_launches(a, b, c, reps):
    for _ in range(reps):
        triad(a, b, c)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=str(HERE / "results" / "machine_scaling.json"))
    a = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    x = rng.random(2_000_000)
    big = [np.zeros(20_000_000), rng.random(20_000_000), rng.random(20_000_000)]
    small = [np.zeros(100_000), rng.random(100_000), rng.random(100_000)]
    times = {k: {1: [], a.threads: []} for k in ("compute_ms", "dram_triad_ms", "cache_triad_launch_us")}
    for _ in range(a.repeats):
        for th in (1, a.threads):
            numba.set_num_threads(th)
            compute(x)
            triad(*big)
            triad_launches(*small, 10)  # compiled, caches warm
            t = time.perf_counter()
            compute(x)
            times["compute_ms"][th].append((time.perf_counter() - t) * 1e3)
            t = time.perf_counter()
            for _ in range(5):
                triad(*big)
            times["dram_triad_ms"][th].append((time.perf_counter() - t) / 5 * 1e3)
            t = time.perf_counter()
            triad_launches(*small, 2000)
            times["cache_triad_launch_us"][th].append((time.perf_counter() - t) / 2000 * 1e6)
    med = {k: {str(th): statistics.median(v) for th, v in d.items()} for k, d in times.items()}
    speedup = {k: d["1"] / d[str(a.threads)] for k, d in med.items()}
    res = dict(machine=machine(), threading_layer=numba.threading_layer(), threads=a.threads, repeats=a.repeats,
               load_average=os.getloadavg(), median=med, speedup=speedup,
               runs={k: {str(th): v for th, v in d.items()} for k, d in times.items()},
               dram_triad_gb_s={th: 3 * 8 * 20e6 / (t * 1e-3) / 1e9 for th, t in med["dram_triad_ms"].items()})
    Path(a.out).write_text(json.dumps(res, indent=1))
    for k in med:
        print(f"{k}: 1 thread {med[k]['1']:.1f}, {a.threads} threads {med[k][str(a.threads)]:.1f} "
              f"(speed-up {speedup[k]:.2f}x)")


if __name__ == "__main__":
    main()
