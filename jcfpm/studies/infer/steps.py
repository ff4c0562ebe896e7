"""The steps of an inference, each on the files of :mod:`.outputs`: the workflow runs them as jobs
(``workflow/rules/infer.smk``), :func:`run_inference` (``jcfpm infer``) in one process.

1. :func:`propose_iteration`: iteration t's ``samples.csv`` and ``proposal.json`` from the outputs of
   iterations 0 .. t-1 (deterministic for the sampler seed and those files, so a stopped inference
   proposes the same samples again);
2. one run per sample, test and seed (``jcfpm.api.simulate`` with :func:`run_parameters`);
3. :func:`jcfpm.studies.infer.outputs.collect_iteration`: the iteration's ``outputs.csv``;
4. after the last iteration :func:`jcfpm.studies.infer.report.infer_report`.

The runs are made by a ``simulate`` function handed in (``jcfpm.api.simulate``; the studies layer does
not import the api layer), and so are the packings (``pack``: ``jcfpm.api.pack``).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ...io import InputError
from ..design import fmt
from . import smc
from .config import read_config, run_params, settings
from .outputs import (collect_iteration, history_arrays, iteration_dir, posterior_of, proposal_path, read_samples,
                      run_path, sample_values, samples_path, write_json, write_samples)


def propose_iteration(s, root, t, samples_csv=None, proposal_json=None):
    """Write iteration ``t``'s samples and proposal (to ``samples_csv`` and ``proposal_json``, default:
    their places under ``root``); iteration 0 from the prior, a later one from the weighted posterior of
    the iterations before it."""
    box = smc.Box(s["free"])
    n, seed = s["samples_per_iteration"], s["sampler_seed"]
    if t == 0:
        z, prop, info = smc.propose(0, n, box.dim, seed)
        info.update(fitted_to=None)
    else:
        df, _, _, post = posterior_of(s, root, list(range(t)))
        z_so_far = history_arrays(s, df)[3]
        weights, beta = post["weights"], 1.0
        if s.get("temper_ess"):  # the proposal fitted to L^beta (smc.tempered_weights), the posterior to L
            weights, beta = smc.tempered_weights(post["log_likelihood"], post["log_q_mix"], s["temper_ess"] * len(df))
        try:
            z, prop, info = smc.propose(t, n, box.dim, seed, z_so_far, weights, s.get("kernel_scale") or 1.0)
        except ValueError as e:
            raise InputError(f"infer iteration {t}: {e}") from None
        info.update(fitted_to={"samples": len(df), "ess": post["ess"], "beta": beta, "ess_fitted": smc.ess(weights),
                               "kernel_scale": s.get("kernel_scale") or 1.0,
                               "noise": {k: v["sigma"] for k, v in post["noise"].items()}})
    samples_csv = Path(samples_csv) if samples_csv else samples_path(root, t)
    write_samples(samples_csv, s, t, z, box)
    write_json(Path(proposal_json) if proposal_json else proposal_path(root, t),
               dict(prop, iteration=int(t), samples=int(n), **info))
    return samples_csv


def run_parameters(s, samples_csv, k, test, threads=1):
    """The parameters of sample ``k``'s run of ``test``: the section's, the test's and the sample's values
    read from ``samples_csv`` (at job time: the file the proposal wrote), ``threads`` added."""
    values = sample_values(read_samples(samples_csv), k, s["free"])
    return dict(run_params(s, test, values), threads=int(threads))


def packing_file(root, s, seed):
    """Where :func:`run_inference` keeps its packings: ``ROOT/packings/method~M/radius~R/fuzz~F/seed~S.h5``."""
    pk = s["packing"]
    return (Path(root) / "packings" / f"method~{pk['method']}" / f"radius~{fmt(pk['radius'])}"
            / f"fuzz~{fmt(pk['fuzz'])}" / f"seed~{int(seed)}.h5")


def run_inference(config, out, simulate, pack, log=print, threads=1):
    """The whole inference of the config's ``infer`` section (``config``: the dict, or a YAML file read alone,
    :func:`jcfpm.studies.infer.config.read_config`) in this process, into the folder ``out``:
    its packings (``pack``), each iteration's samples, runs (``simulate``, :func:`jcfpm.api.simulate`'s
    signature) and outputs, then the report.  Resumable: an existing ``samples.csv`` and every existing
    run file are kept (a run file is written under a temporary name and renamed, so one that exists is
    finished).  Returns the summary (:func:`jcfpm.studies.infer.report.infer_report`)."""
    from .report import infer_report

    if not isinstance(config, dict):
        config = read_config(config)
    s = settings(config)
    if s is None:
        raise InputError("infer: the config has no infer section (or it says enabled: false)")
    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    packings = {}
    for seed in range(1, s["seeds"] + 1):
        p = packing_file(root, s, seed)
        if not p.exists():
            p.parent.mkdir(parents=True, exist_ok=True)
            log(f"packing {p}")
            pk, spec = s["packing"], s["specimen"]
            pack(p, pk["method"], pk["radius"], fuzz=pk["fuzz"], seed=seed, shape=spec["shape"],
                 diameter=spec["diameter"], height=spec["height"], box=spec["box"])
        packings[seed] = p
    done = computed = 0
    for t in range(s["iterations"]):
        if not samples_path(root, t).exists():
            propose_iteration(s, root, t)
        samples = read_samples(samples_path(root, t))
        for k in samples["sample"]:
            for test in s["tests"]:
                for seed in range(1, s["seeds"] + 1):
                    f = run_path(root, t, k, test, seed)
                    done += 1
                    if f.exists():
                        continue
                    f.parent.mkdir(parents=True, exist_ok=True)
                    at = simulate(packings[seed], run_parameters(s, samples_path(root, t), k, test, threads), f,
                                  checkpoint_every_s=0, log=lambda *a: None)
                    computed += 1
                    log(f"iteration {t}, sample {k}, {test}, seed {seed}: {at['status']}, peak "
                        f"{float(at.get('peak_stress', np.nan)) / 1e6:.4g} MPa ({float(at['wall_time_s']):.1f} s)")
        collect_iteration(s, root, t)
        log(f"iteration {t}: {len(samples)} samples, outputs {iteration_dir(root, t) / 'outputs.csv'}")
    summary = infer_report(s, root, s["iterations"], root / "posterior.csv", root / "summary.json",
                           root / "report.md", root / "corner.png", root / "outputs.png")
    log(f"{root}: {done} runs ({computed} computed now), ESS {summary['ess']:.1f} of {summary['samples']} samples, "
        f"{time.time() - t0:.0f} s")
    return summary
