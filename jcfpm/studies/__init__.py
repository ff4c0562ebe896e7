"""Studies: the parameter studies of the thesis and beyond (design, measurement, reports).

A study is one module here (or a package), one config section and one rule file
(``workflow/rules/<name>.smk``), and one line in :data:`STUDIES` (the chapter-5 report, ``thesis``, is
the ``studies`` section's own, in :mod:`jcfpm.studies.design`, with the rule files aggregate, figures
and cracks).  Its module gives the workflow
the same small interface, plain Python (testable without Snakemake); ``config`` is the workflow
config:

``run_requests(config, prior) -> list[dict]``
    the runs it adds to the ``simulate`` rule beyond the ``studies`` section's (dicts like
    :func:`jcfpm.studies.design.expand_studies` returns; ``prior``: every run asked for before it,
    in registry order, so that a run equal to one of them reuses its file); ``[]`` for most.  Its
    own ``inputs`` and ``params`` name the same files: they expand the studies before it the same
    way (the sensitivity design after the stability runs; tests/studies/test_registry.py checks it).
``inputs(config) -> dict[str, list[str]]``
    the files its report rule reads, keyed by the rule's input names.
``params(config) -> dict``
    its report rule's ``params`` (plain values: the index of its runs, settings).
``outputs(config) -> dict[str, str | list[str]]``
    the files its report rule writes, keyed by the rule's output names; ``{}`` when the config
    has no such study.  A study with several rules (``thesis``) also gives one such function per
    rule; ``outputs`` is then all of them.
``in_all(config) -> bool``
    whether ``snakemake all`` builds its outputs.
``captions(config) -> dict[str, tuple[str, str]]``
    the outputs ``snakemake --report`` shows: path -> (caption ``workflow/report/<caption>.rst``,
    category); ``{}`` for none.
``SECTIONS``
    the config entries it is built from (dotted: ``"studies.premise"``, ``"stability"``); without them
    ``outputs`` is ``{}`` (``thesis``: without a ``studies`` section the workflow stops, InputError).

The Snakefile builds ``rule all`` from :func:`all_outputs`, ``common.smk`` the ``simulate`` rule's
lookup from :func:`requests` and the report flags from :func:`captions`; a rule file reads
``input: **premise.inputs(config)``, ``output: **reported(premise.outputs(config))``,
``params: **premise.params(config)``; a target that is not the report rule itself reads
``input: study_files(config, "confinement")``; ``workflow/rules/studies.smk`` makes every other study of the
``studies`` section a target by its name, its runs (:func:`run_targets`).
"""
from . import (calibrate, confinement, design, failure_cases, infer, poisson, premise, sensitivity, slopes, splitting,
               stability)
from .design import once, run_files, runs_of, study_runs

#: the studies, by name (the name of the target ``snakemake NAME`` where a rule has it); the order is the
#: order in which their runs are asked for (a sensitivity run equal to a stability run reuses its file)
STUDIES = {
    "thesis": design,  # chapter 5: the `studies` section's tables, figures, report, crack figures, slices
    "premise": premise,  # UCS/UTS against gamma (studies.premise)
    "confinement": confinement,  # sigma_1 against sigma_3 (studies.confinement)
    "slopes": slopes,  # the confinement slope k per group of the other confined studies (shape, grading)
    "poisson": poisson,  # the specimen's nu and dilatancy onset (studies.poisson)
    "splitting": splitting,  # Brazilian splitting against direct tension (studies.splitting)
    "stability": stability,  # speed against accuracy, stability maps (stability section)
    "failure_cases": failure_cases,  # the thesis' three odd curve features (part of the stability target)
    "calibrate": calibrate,  # automatic calibration (calibrate section)
    "sensitivity": sensitivity,  # Morris screening (sensitivity section)
    "infer": infer,  # Bayesian calibration: the posterior over the free parameters (infer section)
}

INTERFACE = ("run_requests", "inputs", "params", "outputs", "in_all", "captions", "SECTIONS")


def get_study(name):
    """The study module registered as ``name``."""
    try:
        return STUDIES[name]
    except KeyError:
        raise KeyError(f"study {name!r}: not registered; registered: {', '.join(STUDIES)}") from None


def _requests(config):
    runs = list(study_runs(config))
    for study in STUDIES.values():
        runs += study.run_requests(config, runs)
    return runs


def requests(config):
    """Every run the workflow may ask the ``simulate`` rule for: the ``studies`` section's
    (:func:`jcfpm.studies.design.expand_studies`), then each registered study's own, in registry
    order (computed once per config content: read it, do not change it)."""
    return once(config, "requests", _requests)


def flat(outputs):
    """The files of an ``outputs`` dict, in order."""
    return [f for v in outputs.values() for f in ([v] if isinstance(v, str) else v)]


def study_files(config, *names):
    """The output files of the studies ``names`` (the input of their targets)."""
    return [f for name in names for f in flat(get_study(name).outputs(config))]


def run_targets(config, taken=()):
    """``{name: run files}`` of every enabled study of the config's ``studies`` section whose name is not in
    ``taken`` (the rules there are already: ``snakemake premise`` stays the premise report): the targets
    ``snakemake NAME`` that make a study's packings and runs and nothing else (workflow/rules/studies.smk)."""
    runs = study_runs(config)
    targets = {name: run_files(runs_of(runs, name)) for name in (config.get("studies") or {}) if name not in taken}
    return {name: files for name, files in targets.items() if files}


def all_outputs(config):
    """What ``snakemake all`` builds: the outputs of every study whose ``in_all`` is true."""
    return study_files(config, *(name for name, study in STUDIES.items() if study.in_all(config)))


def record_outputs(config):
    """What ``snakemake record`` builds before it collects the record (jcfpm.reporting.record): the outputs of
    every registered study, those of ``all`` and those with targets of their own alike."""
    return list(dict.fromkeys(study_files(config, *STUDIES)))


def captions(config):
    """path -> (caption, category) of every output ``snakemake --report`` shows, over all studies."""
    return {path: c for study in STUDIES.values() for path, c in study.captions(config).items()}
