# Validation and the generic helpers: the run and packing lookups of the pack and simulate rules, their cluster
# requests, the report captions. What a study reads and writes comes from its module (jcfpm.studies.STUDIES:
# run_requests, inputs, params, outputs, in_all, captions); each rule file imports its own.
import os

from snakemake.logging import logger
from snakemake.utils import validate

from jcfpm.studies import all_outputs, captions, requests, study_files  # all_outputs: the Snakefile's; study_files: targets'
from jcfpm.reporting.tables import sidecar_path
from jcfpm.studies.design import CLUMP_DISCRETIZATION, grading_curve, packing_key, packing_path, specimen_arguments
from jcfpm.studies.resources import (attempts_needed, cluster_settings, job_group, numba_cache_environment,
                                     packing_request, run_request)


validate(config, "../schemas/config.schema.yaml")
# every run any study asks for (raises with the bad key named before any job starts): the simulate rule's lookup
OWNED = {r["path"]: r for r in requests(config) if r["owner"]}
# the packing entry of every clump or graded packing the runs ask for: the pack rules' lookup (request, curve)
PACKINGS = {packing_path(*packing_key(r["packing"], r["seed"])): r["packing"] for r in OWNED.values()
            if "file" not in r["packing"] and len(packing_key(r["packing"], r["seed"])) > 4}
CAPTIONS = captions(config)  # path -> (caption, category) of every output `snakemake --report` shows


wildcard_constraints:
    study="[^/]+",
    variant=".+",
    seed="[0-9]+",
    method="[a-z]+",
    radius="[0-9.e+-]+",
    fuzz="[0-9.e+-]+",
    clump="[a-z]+",
    grading="[A-Za-z0-9_]+",


def with_sidecars(outputs):
    """A rule's outputs (name -> file or files) and, under ``<name>_csvw``, the CSVW units sidecar
    (jcfpm.reporting.tables.sidecar_path) of each CSV among them: written by the same job, so declared
    with it (`snakemake --delete-all-output` removes both)."""
    out = dict(outputs)
    for k, v in outputs.items():
        files = [v] if isinstance(v, str) else list(v)
        cars = [str(sidecar_path(f)) for f in files if str(f).endswith(".csv")]
        if cars:
            out[f"{k}_csvw"] = cars[0] if isinstance(v, str) else cars
    return out


def reported(outputs):
    """A rule's outputs (name -> file or files, with their CSV sidecars: :func:`with_sidecars`) with every
    file in CAPTIONS flagged for `snakemake --report` (caption workflow/report/<caption>.rst, category);
    the others as they are."""

    def flag(f):
        if f not in CAPTIONS:
            return f
        caption, category = CAPTIONS[f]
        return report(f, caption=f"../report/{caption}.rst", category=category)

    return {k: flag(v) if isinstance(v, str) else [flag(f) for f in v] for k, v in with_sidecars(outputs).items()}


# ----------------------------------------------------------------------------- the simulate and pack rules
def _run(wildcards):
    return OWNED[f"results/runs/{wildcards.study}/{wildcards.variant}/seed~{wildcards.seed}.h5"]


def packing_of_run(wildcards):
    """The run's packing: the study's own file (packing.file / packing.folder), else the pack rule's."""
    r = _run(wildcards)
    if "file" in r["packing"]:
        return r["packing"]["file"]
    return packing_path(*packing_key(r["packing"], r["seed"]))


def run_specimen(wildcards):
    """The specimen of a study's own packing (shape, diameter, height, box: jcfpm.api.simulate's ``specimen``),
    {} for a generated packing (it carries its own)."""
    return _run(wildcards)["packing"].get("specimen", {})


def run_params(wildcards):
    return _run(wildcards)["params"]


def vtk_dir(kind="vtk"):
    """The folder (a pattern of the run's wildcards) of a run's ParaView files: ``vtk``, the frames written during
    the run (config vtk_every > 0, rule simulate); ``vtk_final``, its final state (rule export_vtk)."""
    return f"results/{kind}/{{study}}/{{variant}}/seed~{{seed}}"


def specimen():
    return specimen_arguments(config)


# ----------------------------------------------------------------------------- cluster requests (jcfpm.studies.resources)
CLUSTER = cluster_settings(config)  # max_runtime_min, group_short_min, numba_cache_dir
RETRIES = 2  # the simulate and pack rules' retries: a job killed at its time limit runs again from its checkpoint
# where the jobs keep the compiled kernels (jcfpm.core.jit.cache_dir); cluster jobs inherit the environment
os.environ.update(numba_cache_environment(CLUSTER, workflow.non_local_exec, os.environ))


def simulate_request(wildcards, attempt=1, threads=None):
    """threads, priority, runtime [min] and mem_mb of a simulate job, from its expected spheres and steps
    (runtime for ``threads`` threads: the rule's, after Snakemake capped them at --cores), the runtime
    at most ``cluster.max_runtime_min``."""
    return run_request(_run(wildcards), specimen(), attempt, threads, CLUSTER["max_runtime_min"])


def simulate_group(wildcards):
    """``short_runs`` for a run that asks for at most ``cluster.group_short_min`` minutes, else none."""
    return job_group(run_request(_run(wildcards), specimen()), CLUSTER["group_short_min"])


def long_runs(runs, max_runtime=CLUSTER["max_runtime_min"], retries=RETRIES):
    """``(path, submissions needed)`` of the runs that need more submissions at the runtime cap than the
    rule's retries give."""
    out = []
    for r in runs:
        need = attempts_needed(run_request(r, specimen()), max_runtime)
        if need > retries + 1:
            out.append((r["path"], need))
    return out


if workflow.non_local_exec:  # on a cluster: a run that its retries cannot finish is said before it starts
    for _path, _need in long_runs(OWNED.values()):
        logger.warning(f"{_path}: needs {_need} submissions of at most cluster.max_runtime_min = "
                       f"{CLUSTER['max_runtime_min']} min (each continues from the checkpoint), more than "
                       f"the {RETRIES + 1} that retries: {RETRIES} allows: raise --retries or the cap")


def simulate_threads(wildcards):
    return simulate_request(wildcards)["threads"]


def simulate_priority(wildcards):
    return simulate_request(wildcards)["priority"]


def simulate_runtime(wildcards, attempt, threads):
    return simulate_request(wildcards, attempt, threads)["runtime"]


def simulate_mem_mb(wildcards, attempt):
    return simulate_request(wildcards, attempt)["mem_mb"]


def cpus_per_task(wildcards, threads):
    return threads


def _packing_entry(wildcards):
    """The runs' packing entry of a clump or graded packing (None for spheres of one radius or fuzzed)."""
    if "clump" not in wildcards.keys() and "grading" not in wildcards.keys():
        return None
    return PACKINGS[packing_path(wildcards.method, float(wildcards.get("radius", 0)), float(wildcards.get("fuzz", 0)),
                                 wildcards.seed, wildcards.get("clump", "none"), wildcards.get("grading", "none"))]


def pack_request(wildcards, attempt=1):
    """priority, runtime [min] and mem_mb of a pack job (runtime at most ``cluster.max_runtime_min``)."""
    pk = _packing_entry(wildcards)
    if pk is not None:
        return packing_request(None, None, specimen=specimen(), attempt=attempt, max_runtime=CLUSTER["max_runtime_min"],
                               packing=pk)
    return packing_request(wildcards.method, float(wildcards.radius), float(wildcards.fuzz), specimen(), attempt,
                           CLUSTER["max_runtime_min"])


def pack_group(wildcards):
    """``short_runs`` for a packing that asks for at most ``cluster.group_short_min`` minutes (its runs
    join it in one sbatch job where they are short too), else none."""
    return job_group(pack_request(wildcards), CLUSTER["group_short_min"])


def pack_options(wildcards):
    """jcfpm.api.pack's keywords beyond the wildcards' of a clump or graded packing: the template and its
    grid, the grading's curve (sizes [m], passing [-]) from the config's ``gradings``."""
    pk = _packing_entry(wildcards)
    if pk is None:
        return {}
    out = {}
    if pk.get("clump", "none") != "none":
        out.update(clump=pk["clump"], clump_discretization=CLUMP_DISCRETIZATION)
    if pk.get("grading", "none") != "none":
        sizes, passing = grading_curve(config, pk["grading"])
        out.update(grading=[sizes.tolist(), passing.tolist()], radius=None)
    return out


def pack_priority(wildcards):
    return pack_request(wildcards)["priority"]


def pack_runtime(wildcards, attempt):
    return pack_request(wildcards, attempt)["runtime"]


def pack_mem_mb(wildcards, attempt):
    return pack_request(wildcards, attempt)["mem_mb"]
