"""Wall time of the thesis studies through ``snakemake -j2`` in a clean clone (issue 20).

Clones this repository's committed state into a fresh folder (so the numba cache and ``results/`` are
empty, as for a new user), runs ::

    snakemake [targets] -j<cores> --configfile benchmarks/thesis_studies.yaml

there with the clone's own package on ``PYTHONPATH``, times it, and gathers every job's Snakemake
``benchmark:`` file (``benchmarks/<rule>/...tsv`` in the clone: seconds and peak memory of each job)
into one JSON: the wall time, job seconds per rule, the runs given more than one thread, and every job
sorted by its time.  Rules without a ``benchmark:`` (aggregation, figures, report) count in the wall time
only.  Run it on an idle machine: the wall time is the figure the issue asks for.

    python benchmarks/time_studies.py [--cores 2] [--configfile benchmarks/thesis_studies.yaml]
           [--keep DIR] [--out benchmarks/results/thesis_studies_time.json] [targets ...]

A benchmark, never part of the test suite.
"""
from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _measure import machine

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def job_table(clone):
    """Every job's benchmark row: ``[{job, rule, s, max_rss_mb}]`` from ``benchmarks/<rule>/**.tsv``."""
    rows = []
    bench = clone / "benchmarks"
    for rule_dir in sorted(p for p in bench.iterdir() if p.is_dir() and p.name not in ("results", "packings")):
        for tsv in sorted(rule_dir.rglob("*.tsv")):
            with tsv.open() as fh:
                rec = next(csv.DictReader(fh, delimiter="\t"))
            rss = rec.get("max_rss", "NA")
            rows.append(dict(job=str(tsv.relative_to(bench).with_suffix("")), rule=rule_dir.name, s=float(rec["s"]),
                             max_rss_mb=float(rss) if rss not in ("NA", "-", "") else None))
    return rows


def two_thread_runs(clone):
    """The simulate jobs Snakemake gave more than one thread: from each job's announcement in the newest
    Snakemake log (its ``threads:`` line, or ``cpus_per_task=`` among its resources)."""
    log = max((clone / ".snakemake" / "log").glob("*.snakemake.log"), key=os.path.getmtime, default=None)
    if log is None:
        return []
    out, rule, wc = [], None, None
    for line in log.read_text().splitlines():
        s = line.strip()
        if s.startswith("rule ") or s.startswith("localrule "):
            rule, wc = s.split()[1].rstrip(":"), None
        elif s.startswith("wildcards:"):
            wc = s[len("wildcards:"):].strip()
        elif rule == "simulate" and wc is not None:
            n = None
            if s.startswith("threads:"):
                n = int(s.split()[1])
            elif s.startswith("resources:") and "cpus_per_task=" in s:
                n = int(s.split("cpus_per_task=")[1].split(",")[0])
            if n is not None and n > 1 and wc not in out:
                out.append(wc)
    return out


def collect(clone, wall, cmd, commit, load0):
    """The JSON record of a finished run in ``clone``."""
    jobs = job_table(clone)
    per_rule = {}
    for j in jobs:
        r = per_rule.setdefault(j["rule"], dict(jobs=0, s=0.0))
        r["jobs"] += 1
        r["s"] = round(r["s"] + j["s"], 2)
    h, rem = divmod(wall, 3600)
    m, s = divmod(rem, 60)
    return dict(command=" ".join(cmd) + f" (clean clone of {commit}, fresh numba cache)", commit=commit,
                machine=machine(),
                load_start=load0, load_end=os.getloadavg()[0], wall=f"{int(h)}:{int(m):02d}:{s:05.2f}",
                wall_s=round(wall, 1), jobs_with_benchmark=len(jobs),
                simulate_runs=per_rule.get("simulate", {}).get("jobs", 0),
                packings=per_rule.get("pack", {}).get("jobs", 0), per_rule_job_seconds=per_rule,
                two_thread_runs=two_thread_runs(clone),
                jobs_by_time=sorted(jobs, key=lambda j: -j["s"]),
                note="benchmark tsv of each job (Snakemake 'benchmark:'); rules without one (aggregate, figures, "
                     "report, crack figures, packing slices) are in the wall time only")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("targets", nargs="*")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--configfile", default="benchmarks/thesis_studies.yaml")
    ap.add_argument("--keep", help="clone into this folder and keep it (default: a temporary one, removed)")
    ap.add_argument("--out", default=str(HERE / "results" / "thesis_studies_time.json"))
    a = ap.parse_args()

    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True, check=True).stdout.strip()
    dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                           capture_output=True, text=True, check=True).stdout.strip()
    if dirty:
        print("note: uncommitted changes are not in the clone; timing commit", commit, file=sys.stderr)
    work = Path(a.keep) if a.keep else Path(tempfile.mkdtemp(prefix="jcfpm-studies-"))
    clone = work / "jcfpm"
    if clone.exists():
        sys.exit(f"{clone} exists: give --keep a new folder")
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
    # the shared Yade data sit beside the repository; the clone finds them the same way
    shared = ROOT.parent / "shared"
    if shared.exists() and not (work / "shared").exists():
        (work / "shared").symlink_to(shared)
    env = dict(os.environ, PYTHONPATH=str(clone))
    env.pop("NUMBA_CACHE_DIR", None)
    # the targets before the options: --configfile takes every word after it as a file
    cmd = ["snakemake", *a.targets, f"-j{a.cores}", "--configfile", a.configfile]
    load0 = os.getloadavg()[0]
    t0 = time.time()
    proc = subprocess.run(cmd, cwd=clone, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.time() - t0
    (work / "snakemake.log").write_text(proc.stdout)
    if proc.returncode != 0:
        print(proc.stdout[-4000:])
        sys.exit(f"snakemake failed (exit {proc.returncode}); its output: {work / 'snakemake.log'}")
    res = collect(clone, wall, cmd, commit, load0)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    Path(a.out).write_text(json.dumps(res, indent=1))
    print(f"wall {res['wall']} ({wall:.0f} s), {res['jobs_with_benchmark']} jobs with a benchmark file; "
          f"wrote {a.out}")
    if not a.keep:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
