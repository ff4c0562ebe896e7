"""The inference's workflow interface (:mod:`jcfpm.studies`) and the lookups of its rules
(``workflow/rules/infer.smk``): the checkpoint ``infer_propose`` writes an iteration's samples, ``infer_run``
makes one run of a sample, ``infer_collect`` an iteration's outputs, ``infer_report`` the posterior.

Its runs are not the ``simulate`` rule's (their parameters are known only once the checkpoint has
proposed them): :func:`run_requests` is empty, and ``infer_run`` reads the sample's values from
``samples.csv`` at job time.  Its packings are the ``pack`` rule's (:func:`jcfpm.studies.design.packing_path`).
"""
from __future__ import annotations

import re

from ..design import once, packing_path
from ..resources import MEM_MIN, RUNTIME_MIN, run_request
from .config import SECTION
from .config import settings as checked_settings
from .outputs import outputs_path, proposal_path, read_samples, run_paths, samples_path

SECTIONS = (SECTION,)  # the config entries it is built from
ROOT = "results/inference"


def settings(config):
    """:func:`jcfpm.studies.infer.config.settings` of the config, computed once per config content."""
    return once(config, "infer", checked_settings)


def run_requests(config, prior=()):
    """Runs of the ``simulate`` rule: none (``infer_run`` makes the inference's runs, from the samples)."""
    return []


def _iteration_files(config, iterations):
    return {"samples": [str(samples_path(ROOT, t)) for t in iterations],
            "proposals": [str(proposal_path(ROOT, t)) for t in iterations],
            "outputs": [str(outputs_path(ROOT, t)) for t in iterations]}


def inputs(config):
    """What ``infer_report`` reads: every iteration's samples, proposal and outputs."""
    s = settings(config)
    return _iteration_files(config, range(s["iterations"])) if s else {}


def params(config):
    """``infer_report``'s params: the checked section (:func:`settings`)."""
    s = settings(config)
    return {"settings": s} if s else {}


def outputs(config):
    """The files of ``infer_report``, the outputs of ``snakemake infer`` (none without the section)."""
    if not settings(config):
        return {}
    return {"posterior": f"{ROOT}/posterior.csv", "summary": f"{ROOT}/summary.json", "report": f"{ROOT}/report.md",
            "corner": f"{ROOT}/corner.png", "corner_pdf": f"{ROOT}/corner.pdf",
            "outputs_plot": f"{ROOT}/outputs.png", "outputs_plot_pdf": f"{ROOT}/outputs.pdf"}


def in_all(config):
    """``snakemake all`` leaves the inference out (``snakemake infer``)."""
    return False


def captions(config):
    out = outputs(config)
    if not out:
        return {}
    return {out["corner"]: ("infer_corner", "Inference"), out["outputs_plot"]: ("infer_outputs", "Inference")}


# ----------------------------------------------------------------------------- the rules' lookups
def test_pattern(config):
    """The ``test`` wildcard's constraint: the section's tests (``none`` without the section)."""
    s = settings(config)
    return "|".join(map(re.escape, s["tests"])) if s else "none"


def propose_inputs(config):
    """``infer_propose``'s input function: wildcards -> the samples, proposals and outputs of every
    iteration before ``wildcards.iteration`` (none for iteration 0)."""
    def inputs_of(wildcards):
        return _iteration_files(config, range(int(wildcards.iteration)))

    return inputs_of


#: the keys of the settings each job reads (what its ``params`` hold: a change elsewhere, e.g. more ``iterations``,
#: re-runs none of the finished jobs)
STEP_KEYS = {"propose_prior": ("free", "samples_per_iteration", "sampler_seed"),
             "propose": ("free", "targets", "seeds", "samples_per_iteration", "sampler_seed", "temper_ess",
                         "kernel_scale"),
             "collect": ("free", "targets", "tests", "seeds")}


def _subset(s, keys):
    return {k: s[k] for k in keys}


def propose_settings(config):
    """``infer_propose``'s ``params.settings``: wildcards -> the keys its iteration's proposal depends on
    (iteration 0: the box, the count and the seed; later ones the targets and seeds too)."""
    def settings_of(wildcards):
        step = "propose_prior" if int(wildcards.iteration) == 0 else "propose"
        sub = _subset(settings(config), STEP_KEYS[step])
        # at their defaults (off, 1) not keys, so that an inference made before they existed stays current
        if sub.get("temper_ess", 0) is None:
            del sub["temper_ess"]
        if sub.get("kernel_scale", 0) == 1.0:
            del sub["kernel_scale"]
        return sub

    return settings_of


def run_settings(config):
    """``infer_run``'s ``params.settings``: wildcards -> the section's parameters, its test and the free names."""
    def settings_of(wildcards):
        s = settings(config)
        return {"params": s["params"], "tests": {wildcards.test: s["tests"][wildcards.test]}, "free": s["free"]}

    return settings_of


def collect_settings(config):
    """``infer_collect``'s ``params.settings``: the targets, tests, seeds and free names."""
    s = settings(config)
    return _subset(s, STEP_KEYS["collect"]) if s else None


def run_packing(config):
    """``infer_run``'s packing: wildcards -> the ``pack`` rule's file of ``wildcards.seed``."""
    def packing_of(wildcards):
        pk = settings(config)["packing"]
        return packing_path(pk["method"], pk["radius"], pk["fuzz"], int(wildcards.seed))

    return packing_of


def request_run(config, test):
    """A run of ``test`` as :func:`jcfpm.studies.resources.run_request` reads it: the section's packing
    and the parameters with the most steps the prior box allows (steps grow with E: the largest E of
    its range), so the request is an upper bound for every sample."""
    s = settings(config)
    p = dict(s["params"], **s["tests"][test])
    if "young" in s["free"]:
        p["young"] = s["free"]["young"]["range"][1]
    return {"packing": dict(s["packing"]), "params": p}


def iteration_runs(config, samples_csv, iteration):
    """``infer_collect``'s runs: every run file of the samples in ``samples_csv`` (the checkpoint's output)."""
    s = settings(config)
    ks = [int(k) for k in read_samples(samples_csv)["sample"]]
    return [str(p) for p in run_paths(ROOT, int(iteration), ks, s["tests"], s["seeds"])]


def curve_inputs(config):
    """The lab curve file of a ``curve`` target (a list: none without one)."""
    s = settings(config)
    c = (s or {}).get("targets", {}).get("curve")
    return [c["file"]] if c else []


def collected_runs(config, checkpoints):
    """``infer_collect``'s input function: wildcards -> the run files of the iteration's samples, listed from
    the ``samples.csv`` of the checkpoint ``infer_propose`` (Snakemake re-evaluates the DAG once it is
    written)."""
    def runs_of(wildcards):
        samples = checkpoints.infer_propose.get(iteration=wildcards.iteration).output.samples
        return iteration_runs(config, samples, wildcards.iteration)

    return runs_of


def run_resources(config, max_runtime=None):
    """``infer_run``'s ``(runtime, mem_mb)`` functions (:func:`jcfpm.studies.resources.run_request` of
    :func:`request_run` on the section's specimen; ``max_runtime`` [min]: the cluster's cap)."""
    def request(wildcards, attempt, threads=1):
        s = settings(config)
        return run_request(request_run(config, wildcards.test), s["specimen"], attempt, threads, max_runtime)

    def runtime(wildcards, attempt, threads):
        return request(wildcards, attempt, threads)["runtime"]

    def mem_mb(wildcards, attempt):
        return request(wildcards, attempt)["mem_mb"]

    return runtime, mem_mb


#: what the propose, collect and report jobs ask for: the least a job asks for (they take seconds: a KDE over
#: at most a few thousand samples, reading one iteration's run files)
LIGHT_REQUEST = {"runtime": RUNTIME_MIN, "mem_mb": MEM_MIN}
