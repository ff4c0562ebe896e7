"""Bayesian calibration: the posterior over the free micro parameters given macroscopic targets
(``jcfpm infer CONFIG.yaml``, ``snakemake -j2 infer``; docs/calibration.md, "Inference (posterior)").

:mod:`jcfpm.studies.calibrate` searches for one parameter set that meets the targets; the thesis found
that no unique one exists.  This package returns the distribution of the parameter sets that meet
them within their noise: a sequential Monte Carlo over the prior box (adaptive multiple importance
sampling: Sobol points of the prior, then draws of a weighted Gaussian KDE of the posterior so far,
every sample of every iteration weighted by prior × likelihood / the mixture of the proposals), the
likelihood independent Gaussians on the targets' relative errors, their variance the seed scatter
measured on the runs plus the lab's stated uncertainty.

Submodules:

- :mod:`.config`: the ``infer`` section, checked (:func:`settings`), the targets and the tests they need;
- :mod:`.smc`: the statistics (prior box, Sobol, weighted KDE, MIS weights, noise model, likelihood,
  weighted quantiles, the proposal of an iteration), numpy and scipy only;
- :mod:`.outputs`: the files of an inference, the outputs of a sample's runs, an iteration's ``outputs.csv``,
  the posterior of the iterations so far (:func:`.outputs.posterior_of`);
- :mod:`.steps`: the steps (propose, run parameters, the whole loop :func:`run_inference`);
- :mod:`.report`: ``posterior.csv``, ``summary.json``, ``report.md``, the corner plot, outputs against targets;
- :mod:`.workflow`: the workflow interface of :mod:`jcfpm.studies` and the lookups of ``infer.smk``.
"""
from .config import FREE, TARGETS, check_free, check_targets, read_config, run_params, tests_of
from .outputs import collect_iteration, read_history, read_samples, run_path, sample_values
from .report import infer_report, plot_corner, plot_outputs, summarise
from .smc import (Box, WeightedKDE, ess, log_likelihood, log_mixture, mis_weights, noise_model, propose, sobol,
                  weigh, weighted_quantile, weighted_summary)
from .steps import propose_iteration, run_inference, run_parameters
from .workflow import (LIGHT_REQUEST, ROOT, SECTIONS, captions, collect_settings, collected_runs, curve_inputs, in_all,
                       inputs, iteration_runs, outputs, params, propose_inputs, propose_settings, request_run,
                       run_packing, run_requests, run_resources, run_settings, settings, test_pattern)

__all__ = [
    "FREE", "TARGETS", "check_free", "check_targets", "read_config", "run_params", "tests_of",
    "collect_iteration", "read_history", "read_samples", "run_path", "sample_values",
    "infer_report", "plot_corner", "plot_outputs", "summarise",
    "Box", "WeightedKDE", "ess", "log_likelihood", "log_mixture", "mis_weights", "noise_model", "propose", "sobol",
    "weigh", "weighted_quantile", "weighted_summary",
    "propose_iteration", "run_inference", "run_parameters",
    "LIGHT_REQUEST", "ROOT", "SECTIONS", "captions", "collect_settings", "collected_runs", "propose_settings",
    "run_settings", "curve_inputs", "in_all", "inputs",
    "iteration_runs", "outputs", "params", "propose_inputs", "request_run", "run_packing", "run_requests",
    "run_resources", "settings", "test_pattern",
]
