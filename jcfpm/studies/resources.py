"""What a cluster job of the workflow asks for: sphere count, steps, threads, run time, memory, priority.

Used by ``workflow/rules/simulate.smk`` (``threads:``, ``priority:``, ``resources:``) so that
``snakemake --profile profiles/slurm`` submits every run with a SLURM request that fits it
(``docs/slurm.md``).  Nothing here reads a packing file: the numbers come from the config alone,
so they exist before the packing does (dry runs, the DAG, the priorities).

Formulas
--------
Spheres (random, hexagonal, rsa; a sphere is kept if it lies entirely inside the specimen, so the
centres fill the specimen shrunk by r)::

    N = phi_cell * V_inner / (4/3 pi r^3 (1 + fuzz^2))
    V_inner = pi (D/2 - r)^2 (H - 2 r)              cylinder
            = (lx - 2r) (ly - 2r) (lz - 2r)          box

with the cell solid fractions ``phi_cell`` of :data:`PHI_CELL` (random and relaxed 0.548, the
generators' cell fraction; another generator counts as hexagonal; hexagonal 0.7405, the close-packed lattice; rsa 0.324, from its 115 601 spheres, 30.8 %, at 0.5 mm) and ``1 + fuzz^2`` the mean of
``(1 + fuzz u)^3`` for radii evenly spread over ``r (1 +/- fuzz)``.  Against the counts of
README "Packings" (50 x 100 mm cylinder, seed 1): random 0.25-1.25 mm within 0.5 %, fuzz 0.2-0.6 at
1.25 mm within 0.4 %, hexagonal 0.25-1.25 mm within 0.4 %, the quick profile's 10 x 10 x 20 mm box
(135-330 spheres) within 4 % (``tests/test_resources.py``).

Steps (the most the run can take; it usually stops earlier, once the stress has fallen below
``stop_fraction`` of the peak)::

    dt    = dt_safety * r (1 - fuzz) * sqrt(density / young)
    steps = min(max_steps, ceil(max_strain / (strain_rate * dt)) + hydro)

``hydro`` = 0, except for the confined scene under pressure: its hydrostatic phase, 20 transit
times of a P wave over the specimen, ``20 (H - 2 r) / (sqrt(young / density) dt)`` (1 950 steps of
the 1.25 mm cylinder).

Wall time of ``simulate`` on ``t`` threads and the request (minutes, rounded up)::

    wall    = T_START + N * T_SETUP + N * steps * T_STEP / speedup(t),   speedup(t) = t / (1 + SERIAL (t - 1))
    runtime = max(RUNTIME_MIN, ceil(MARGIN * wall / 60)) * attempt

Memory (MB, rounded up to 100 MB)::

    mem_mb = max(MEM_MIN, MARGIN * (MEM_BASE + N * MEM_PER_SPHERE[method])) * (1 + (attempt - 1) / 2)

``attempt`` is Snakemake's (1 on the first submission, 2 on the first retry ...): a job killed for its
time limit is resubmitted with twice the time and continues from its checkpoint.  No request asks for
more than the config's ``cluster.max_runtime_min`` (a partition's time limit; 1 440 min by default): a
longer run is killed at the limit and its next submission continues from the checkpoint, so it needs
:func:`attempts_needed` submissions (the workflow warns when that is more than its retries allow).
Jobs that ask for at most ``cluster.group_short_min`` minutes form the group ``short_runs``
(:func:`job_group`), which ``profiles/slurm`` submits in bundles (``group-components``).

Measurements behind the constants (this 2-core Xeon, one thread, README "Speed", docs/performance.md):

- ``T_STEP`` 350 ns per particle-step, one thread: an upper bound.  The vectorised kernels measure 162 ns
  steady state on the thesis cylinder (11 582 spheres, 6.2 M particle-steps/s) and 207 ns on a 1.17 M-sphere
  packing (``benchmarks/scale_million.py``); the 0.5 mm study run took 1 051 s on two threads (195 525
  spheres, 37 300 steps: 144 ns per particle-step).  Earlier kernels: 264-313 ns.  On a 2-core AMD EPYC
  (Zen 3, KVM) the same kernels measure 294-321 ns on the thesis cylinder and 363-461 ns at 1.17 M spheres,
  and two threads give 1.66x (``results/*_epyc.json``): still inside ``MARGIN * T_STEP`` (525 ns).
- ``speedup`` two threads 1.88x one thread on the thesis cylinder (``results/threads.json``); the study's
  large runs 1.7-2.0x (0.5 mm: 20.8 against 36-43 steps/s; 0.75 mm hexagonal 899 against 483 s, random
  279 against 139 s, ``docs/performance.md``).
- ``T_START`` 30 s: numba compiles for about 20 s in a fresh cache (0.03 s cached), imports and the
  run file; ``T_SETUP`` 10 us per sphere for the bond search and set-up (0.2-0.7 s measured on the
  quick profile's boxes, mostly fixed cost).
- ``MEM_BASE`` 200 MB: peak RSS 189 MB of a 150-sphere run inside a Snakemake job (quick profile,
  ``benchmarks/simulate/*.tsv``), the interpreter with numpy, scipy, numba 135 MiB.
- ``MEM_PER_SPHERE`` 1.75 kB random (and rsa) / 2.25 kB hexagonal above the interpreter, peak, 0.5 mm
  packings (docs/performance.md "Memory"), kept as upper bounds: 0.95 kB at 1.17 M spheres (random)
  with the arrays of the memory revision (crack log, stored normal force), 1.29 kB before it.
- ``MARGIN`` 1.5 for a cluster node slower or busier than this one.
- Packing (``rule pack``, README "Packings" cost): random 85-105 us per kept sphere, 147 s and 730 MB
  peak at 1.6 M spheres; :func:`pack_request` asks for ``MARGIN * (T_START + 150 us * N)`` and
  ``MARGIN * (MEM_BASE + 0.5 kB * N)``.

Threads and priority: a run gets one thread per :data:`SPHERES_PER_THREAD` expected spheres (at least
one: below 40 000 spheres one thread, 0.75 mm two, 0.5 mm nine, 0.25 mm eighty), and Snakemake caps
``threads`` at ``--cores`` locally and at ``max-threads`` (16 in ``profiles/slurm``: a node) on a cluster;
the run time is asked for the threads the job gets.  The speed-up model is Amdahl's law with the serial
fraction :data:`SERIAL` measured on two threads (1.88x): it predicts 3.4x on 4, 5.5x on 8, 8.2x on 16
and 10.7x on 32 threads; what limits it beyond two threads (the serial per-chunk work, the memory
bandwidth the force kernel shares) has not been measured on more than two cores.  Every
run's priority is its expected one-thread work in core-minutes, so the longest runs start first
(longest-processing-time-first, which shortens the critical path of the study).
"""
from __future__ import annotations

import math

#: cell solid fraction of each generator (fraction of the shrunk specimen filled by kept spheres)
PHI_CELL = {"random": 0.548, "relaxed": 0.548, "hexagonal": 0.7405, "rsa": 0.324}

T_STEP = 350e-9         # s per particle-step, one thread
T_SETUP = 10e-6         # s per sphere, bond search and set-up
T_START = 30.0          # s, interpreter, numba compilation (fresh cache), run file
SERIAL = 2.0 / 1.88 - 1.0   # Amdahl's serial fraction: two threads 1.88x one (results/threads.json)
MEM_BASE = 200.0        # MB, interpreter + numpy + scipy + numba inside a Snakemake job
MEM_PER_SPHERE = {"random": 1.75e-3, "relaxed": 1.75e-3, "hexagonal": 2.25e-3, "rsa": 1.75e-3}   # MB per sphere, peak
PACK_T_SPHERE = 150e-6  # s per kept sphere (random: 85-105 us measured)
PACK_MEM_SPHERE = 0.5e-3   # MB per kept sphere (0.37 kB measured at 1.6 M)
MARGIN = 1.5
CHECKPOINT_LOSS_MIN = 5   # minutes of work a killed run loses at most (a checkpoint every 300 s of wall time)
RUNTIME_MIN = 5         # minutes, the least a job asks for
MEM_MIN = 1000          # MB, the least a job asks for
SPHERES_PER_THREAD = 20_000  # a run's threads: one per this many expected spheres (two from 40 000 on, as measured
                             # on two cores: 1.7-2.0x for the 0.5 and 0.75 mm runs, docs/performance.md)

_CYLINDER = dict(shape="cylinder", diameter=0.05, height=0.1, box=None)

#: the config's ``cluster`` section where it is silent (workflow/schemas/config.schema.yaml)
CLUSTER_DEFAULTS = {"max_runtime_min": 1440, "group_short_min": 10, "numba_cache_dir": None}


def numba_cache_environment(cluster, non_local, environ):
    """``{"NUMBA_CACHE_DIR": absolute path}`` for the workflow's jobs, or ``{}``: the ``cluster`` section's
    ``numba_cache_dir``, else ``.snakemake/numba-cache`` of the working folder under a cluster executor
    (``non_local``: the nodes share it, and the package folder may be read-only there); nothing where
    ``environ`` already has ``NUMBA_CACHE_DIR`` (the user's wins) or a local run needs none."""
    import os

    if environ.get("NUMBA_CACHE_DIR"):
        return {}
    folder = cluster.get("numba_cache_dir") or (".snakemake/numba-cache" if non_local else None)
    return {"NUMBA_CACHE_DIR": os.path.abspath(folder)} if folder else {}


def cluster_settings(config):
    """The config's ``cluster`` section with :data:`CLUSTER_DEFAULTS` where it says nothing (a config of
    ``base: none`` without the section gets them all)."""
    return {**CLUSTER_DEFAULTS, **((config or {}).get("cluster") or {})}


def expected_spheres(method, radius, fuzz=0.0, shape="cylinder", diameter=0.05, height=0.1, box=None):
    """Expected number of spheres of a packing (``jcfpm pack`` arguments; formula in the module doc)."""
    r, f = float(radius), float(fuzz)
    phi = PHI_CELL.get(method, PHI_CELL["hexagonal"])  # a generator not measured here: the densest fraction
    if shape == "box":
        lx, ly, lz = (float(v) for v in box)
        v_inner = max(lx - 2 * r, 0.0) * max(ly - 2 * r, 0.0) * max(lz - 2 * r, 0.0)
    else:
        v_inner = math.pi * max(diameter / 2 - r, 0.0) ** 2 * max(height - 2 * r, 0.0)
    v_sphere = 4.0 / 3.0 * math.pi * r ** 3 * (1.0 + f * f)
    return max(1, int(round(phi * v_inner / v_sphere)))


def run_steps(params, radius, fuzz=0.0, height=0.1):
    """Most steps a run can take: ``min(max_steps, max_strain / (strain_rate dt))`` (module doc),
    plus, for the confined scene under pressure, its hydrostatic phase (20 P-wave transits of the
    specimen, ``height`` [m]: :func:`jcfpm.scenes.confined.hydrostatic_steps`).
    ``params``: the run's parameters (missing ones take the defaults of :mod:`jcfpm.params`)."""
    from ..params import validate_params

    p = validate_params(dict(params or {}))
    dt = p["dt_safety"] * float(radius) * (1.0 - float(fuzz)) * math.sqrt(p["density"] / p["young"])
    steps = math.ceil(p["max_strain"] / (p["strain_rate"] * dt))
    if p["scene"] == "confined" and p["confining_pressure"] > 0:
        from ..scenes.confined import hydrostatic_steps

        steps += hydrostatic_steps(max(float(height) - 2.0 * float(radius), 0.0), p["young"], p["density"], dt)[1]
    return int(min(p["max_steps"], steps))


def simulate_threads(n_spheres):
    """Threads a run asks for: one per :data:`SPHERES_PER_THREAD` expected spheres, at least one (Snakemake
    caps them at ``--cores`` or ``max-threads``)."""
    return max(1, int(n_spheres) // SPHERES_PER_THREAD)


def speedup(threads):
    """Expected speed-up of ``threads`` threads over one: Amdahl's law, serial fraction :data:`SERIAL`."""
    t = max(int(threads), 1)
    return t / (1.0 + SERIAL * (t - 1))


def simulate_wall_s(n_spheres, steps, threads=1):
    """Expected wall time [s] of one ``simulate`` job (module doc; no margin)."""
    return T_START + n_spheres * T_SETUP + n_spheres * steps * T_STEP / speedup(threads)


def _minutes(seconds, attempt, max_runtime=None):
    minutes = max(RUNTIME_MIN, math.ceil(MARGIN * seconds / 60.0)) * max(int(attempt), 1)
    return minutes if max_runtime is None else min(minutes, int(max_runtime))


def attempts_needed(request, max_runtime=None):
    """Submissions a job of first-attempt ``request`` (a dict with ``runtime`` [min], uncapped) needs
    when no submission may ask for more than ``max_runtime`` [min] and each continues from the
    checkpoint of the one before (at most :data:`CHECKPOINT_LOSS_MIN` of work lost per kill)."""
    if max_runtime is None or request["runtime"] <= max_runtime:
        return 1
    useful = max(int(max_runtime) - CHECKPOINT_LOSS_MIN, 1)
    return int(math.ceil(request["runtime"] / useful))


def job_group(request, short_min):
    """The cluster job group of a job of first-attempt ``request`` (``runtime`` [min]): ``"short_runs"``
    when it asks for at most ``short_min`` minutes (profiles/slurm bundles such jobs, ``group-components``,
    into one sbatch job), else None (a job of its own).  ``short_min`` None or 0: no group."""
    return "short_runs" if short_min and request["runtime"] <= short_min else None


def _mb(mb, attempt):
    mb = max(MEM_MIN, MARGIN * mb) * (1.0 + (max(int(attempt), 1) - 1) / 2.0)
    return int(math.ceil(mb / 100.0) * 100)


def simulate_request(n_spheres, steps, method="random", threads=None, attempt=1, max_runtime=None):
    """What one ``simulate`` job asks for: ``dict(threads, runtime [min], mem_mb, priority)``; no more run
    time than ``max_runtime`` [min] (a partition's limit: the run continues from its checkpoint in the
    next submission)."""
    threads = simulate_threads(n_spheres) if threads is None else int(threads)
    return dict(threads=threads,
                runtime=_minutes(simulate_wall_s(n_spheres, steps, threads), attempt, max_runtime),
                mem_mb=_mb(MEM_BASE + n_spheres * MEM_PER_SPHERE.get(method, max(MEM_PER_SPHERE.values())), attempt),
                priority=int(math.ceil(simulate_wall_s(n_spheres, steps, 1) / 60.0)))


#: packings run before any simulation: they are cheap (seconds to minutes) and each gates the runs
#: on it; with a priority by their own cost they waited behind every 1.25 mm run, and the longest run
#: of the study (0.5 mm, priority 153) could not start until its packing was made late in the study
PACK_PRIORITY = 100_000


def pack_request(n_spheres, attempt=1, max_runtime=None):
    """What one ``pack`` job asks for: ``dict(runtime [min], mem_mb, priority)``, at most ``max_runtime``
    [min] (a packing has no checkpoint; the largest, 1.6 M spheres, takes minutes)."""
    wall = T_START + n_spheres * PACK_T_SPHERE
    return dict(runtime=_minutes(wall, attempt, max_runtime), mem_mb=_mb(MEM_BASE + n_spheres * PACK_MEM_SPHERE, attempt),
                priority=PACK_PRIORITY)


def run_request(run, specimen=None, attempt=1, threads=None, max_runtime=None):
    """The request of a workflow run (an entry of :func:`jcfpm.studies.design.expand_studies`: ``packing``
    {method, radius, fuzz} and ``params``), on ``specimen`` (:func:`jcfpm.studies.design.specimen_arguments`),
    with ``spheres`` and ``steps`` added to :func:`simulate_request`'s dict; ``threads`` None: those of
    :func:`simulate_threads`."""
    pk = run["packing"]
    n, r_min, fuzz = packed_spheres(pk, specimen)
    spec = specimen or _CYLINDER
    height = float(spec["box"][2]) if spec.get("shape") == "box" else float(spec.get("height", 0.1))
    if "n_spheres" in pk:  # a study's own packing file: its count and height (jcfpm.studies.design.own_packings)
        n, height = int(pk["n_spheres"]), float(pk["height"])
    steps = run_steps(run.get("params"), r_min, fuzz, height)
    return dict(simulate_request(n, steps, pk["method"], threads, attempt, max_runtime), spheres=n, steps=steps)


def packed_spheres(pk, specimen=None):
    """``(spheres, radius, fuzz)`` of a run's ``packing`` entry for :func:`run_steps`: the expected count (a
    clump packing: its members, ``clump_members`` per sphere; a graded packing: from its radii's ``r3_mean``)
    and the radius and fuzz whose ``radius (1 - fuzz)`` is the smallest sphere (the time step's)
    (:func:`jcfpm.studies.design.packing_sizes` adds what a clump or graded packing needs)."""
    spec = specimen or _CYLINDER
    if "r3_mean" in pk:  # graded: the count from the mean volume, the time step from the smallest radius
        r_eq = float(pk["r3_mean"]) ** (1.0 / 3.0)
        n, r_min, fuzz = expected_spheres(pk["method"], r_eq, 0.0, **spec), float(pk["r_min"]), 0.0
    else:
        n, r_min, fuzz = expected_spheres(pk["method"], pk["radius"], pk.get("fuzz", 0.0), **spec), pk["radius"], \
            pk.get("fuzz", 0.0)
    if "clump_members" in pk:
        n, r_min = n * int(pk["clump_members"]), float(r_min) * float(pk["clump_scale"])
    return n, float(r_min), float(fuzz)


def packing_request(method, radius, fuzz=0.0, specimen=None, attempt=1, max_runtime=None, packing=None):
    """The request of a workflow ``pack`` job, with ``spheres`` added to :func:`pack_request`'s dict
    (``packing``: a run's packing entry instead, for a clump or graded packing: :func:`packed_spheres`)."""
    if packing is not None:
        n = packed_spheres(packing, specimen)[0]
    else:
        n = expected_spheres(method, radius, fuzz, **(specimen or _CYLINDER))
    return dict(pack_request(n, attempt, max_runtime), spheres=n)


def request_table(radii=(0.25e-3, 0.5e-3, 0.75e-3, 1.0e-3, 1.25e-3), methods=("random", "hexagonal"),
                  params=None, specimen=None, max_threads=16):
    """Markdown table of what a run asks for at each packing size (README, docs/slurm.md), its threads
    capped at ``max_threads`` (profiles/slurm's ``max-threads``)."""
    rows = ["| packing | radius | spheres (expected) | steps (at most) | threads | runtime [min] | mem_mb | "
            "retry 1: runtime / mem_mb |", "|---|---|---|---|---|---|---|---|"]
    for method in methods:
        for r in radii:
            run = dict(packing=dict(method=method, radius=r, fuzz=0.0), params=dict(params or {}))
            n = run_request(run, specimen)["threads"]
            t = min(n, max_threads)
            q, q2 = run_request(run, specimen, threads=t), run_request(run, specimen, attempt=2, threads=t)
            rows.append(f"| {method} | {r * 1e3:g} mm | {q['spheres']:,} | {q['steps']:,} | {q['threads']} | "
                        f"{q['runtime']:,} | {q['mem_mb']:,} | {q2['runtime']:,} / {q2['mem_mb']:,} |"
                        .replace(",", " "))
    return "\n".join(rows)


if __name__ == "__main__":  # python -m jcfpm.studies.resources: the table of docs/slurm.md
    print(request_table())
