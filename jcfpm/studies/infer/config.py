"""What an inference is asked for, checked before any work: the ``infer`` section of a workflow config
(the same dict ``jcfpm infer CONFIG.yaml`` reads) -> :func:`settings`, a plain dict (JSON values only)
that every step of the workflow and the command line takes.

The section (workflow/schemas/config.schema.yaml has the same keys, ranges and defaults)::

    infer:
      packing: {method: random, radius: 1.25e-3, fuzz: 0.0}   # the packings (one per seed, the same every sample)
      seeds: 3                                                # packings per sample; outputs are their mean
      params: {record_every: 20}                              # on top of the top-level params
      free:                                                   # the prior: uniform in the sampling space
        cohesion: {range: [3.0e+6, 30.0e+6], scale: log}      # [Pa]; log: log-uniform
        gamma: {range: [1.3, 1.6], scale: linear}             # [-]
      targets:                                                # value [the output's unit], uncertainty [1]
        ucs: {value: 13.7206e+6, uncertainty: 0.03}
        curve: {file: lab.csv, uncertainty: 0.05}             # misfit of the mean uniaxial curve (target 0)
      samples_per_iteration: 24
      iterations: 4
      sampler_seed: 1
      confining_pressures: [2.0e+6, 4.0e+6]                   # [Pa]; only with the target k
      temper_ess: null                                        # or a fraction: proposals fitted to L^beta keeping that ESS
      kernel_scale: 1.0                                       # factor on the proposal kernels' std (0, 1]

``scale`` is required for every free parameter (no default: a log-uniform and a uniform prior give
different posteriors), ``uncertainty`` for every target (the lab's relative uncertainty, may be 0).
"""
from __future__ import annotations

import math
from pathlib import Path

from ...io import InputError
from ...params import PARAMS, suggest, validate_params
from ..design import PACKING_KEYS, check_packing_entry, config_section, fmt, specimen_arguments

SECTION = "infer"
SECTION_KEYS = ("enabled", "packing", "seeds", "params", "free", "targets", "samples_per_iteration", "iterations",
                "sampler_seed", "confining_pressures", "temper_ess", "kernel_scale")
#: the micro parameters that may be free (jcfpm.params names)
FREE = ("young", "poisson", "tensile_strength", "cohesion", "friction_deg", "gamma")
SCALES = ("linear", "log")

#: target -> (test, run-file attribute, needs the post-peak drop (status ok), unit, label)
#: ``k`` is derived from the confined tests (a least-squares slope, jcfpm.studies.confinement.mohr_coulomb),
#: ``curve`` from the uniaxial histories (jcfpm.studies.calibrate.curves.misfit_details)
TARGETS = {
    "ucs": ("uniaxial", "peak_stress", True, "Pa", "UCS"),
    "strain_at_peak": ("uniaxial", "strain_at_peak", True, "1", "strain at peak"),
    "young_modulus": ("uniaxial", "young_modulus", False, "Pa", "secant modulus (10-50 % of the peak)"),
    "poisson_ratio": ("uniaxial", "poisson_ratio", False, "1", "Poisson's ratio"),
    "uts": ("tension", "peak_stress", True, "Pa", "direct tensile strength"),
    "f_sp": ("brazilian", "peak_stress", True, "Pa", "splitting strength (Brazilian)"),
    "k": ("confined", "peak_stress", True, "1", "confinement slope dσ1/dσ3"),
    "curve": ("uniaxial", None, False, "1", "curve misfit (RMS / lab peak)"),
}
#: the scenes of the tests (the test ``confined~P`` is the confined scene at the pressure P)
TEST_SCENES = {"uniaxial": "uniaxial", "tension": "tension", "brazilian": "brazilian", "confined": "confined"}
LIMITS = {"seeds": (1, 20), "samples_per_iteration": (2, 10000), "iterations": (1, 100), "sampler_seed": (0, 2 ** 31 - 1)}
DEFAULTS = {"seeds": 3, "samples_per_iteration": 24, "iterations": 4, "sampler_seed": 1}
MAX_UNCERTAINTY = 1.0


def _temper_ess(sec):
    """``temper_ess``: None (the proposals follow the posterior itself) or a fraction in (0, 1]."""
    v = sec.get("temper_ess")
    if v is None:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 < float(v) <= 1.0:
        raise InputError(f"{SECTION}.temper_ess = {v!r}: must be a number in (0, 1] (the effective sample size the "
                         "proposal's tempered weights keep, as a fraction of the samples so far) or null (off)")
    return float(v)


def _kernel_scale(sec):
    """``kernel_scale``: a factor in (0, 1] on the proposal kernels' standard deviations (default 1)."""
    v = sec.get("kernel_scale", 1.0)
    if v is None:
        return 1.0
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 < float(v) <= 1.0:
        raise InputError(f"{SECTION}.kernel_scale = {v!r}: must be a number in (0, 1] (a factor on the proposal "
                         "kernels' standard deviations; 1: the weighted KDE's own bandwidth)")
    return float(v)


def _integer(sec, key):
    v = sec.get(key, DEFAULTS[key])
    lo, hi = LIMITS[key]
    if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
        raise InputError(f"{SECTION}.{key} = {v!r}: must be an integer from {lo} to {hi}")
    return int(v)


def check_free(free):
    """``{name: {"range": [lo, hi], "scale": "log" | "linear", "unit"}}``, checked: a known parameter,
    lo < hi inside the parameter's own limits, lo > 0 on a log scale, the scale given."""
    if not isinstance(free, dict) or not free:
        raise InputError(f"{SECTION}.free: give at least one free parameter, {{name: {{range: [lo, hi], scale: "
                         f"log|linear}}}}; allowed: {', '.join(FREE)}")
    out = {}
    for name, spec in free.items():
        where = f"{SECTION}.free.{name}"
        if name not in FREE:
            raise InputError(f"{where}: cannot be free{suggest(name, FREE)}; allowed: {', '.join(FREE)}")
        unit = PARAMS[name].unit
        if not isinstance(spec, dict):
            raise InputError(f"{where} = {spec!r}: must be {{range: [lo, hi], scale: log|linear}} [{unit}]")
        unknown = sorted(set(spec) - {"range", "scale"})
        if unknown:
            raise InputError(f"{where}.{unknown[0]}: unknown key; allowed: range, scale")
        b = spec.get("range")
        if not isinstance(b, (list, tuple)) or len(b) != 2 or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in b):
            raise InputError(f"{where}.range = {b!r}: must be [lower, upper], two numbers [{unit}]")
        lo, hi = float(b[0]), float(b[1])
        if not lo < hi:
            raise InputError(f"{where}.range = [{lo:g}, {hi:g}] [{unit}]: the lower bound must be below the upper")
        for v in (lo, hi):
            try:
                validate_params({name: v})
            except InputError as e:
                raise InputError(f"{where}.range = [{lo:g}, {hi:g}]: {e}") from None
        scale = spec.get("scale")
        if scale not in SCALES:
            raise InputError(f"{where}.scale = {scale!r}: required, one of log (log-uniform prior) or linear "
                             "(uniform prior); there is no default, the two give different posteriors")
        if scale == "log" and lo <= 0:
            raise InputError(f"{where}: scale log needs a range above 0 [{unit}], not [{lo:g}, {hi:g}]")
        out[name] = {"range": [lo, hi], "scale": scale, "unit": unit}
    return out


def check_targets(targets, seeds, confining_pressures, specimen):
    """``{name: {"value", "uncertainty", "unit"[, "file", "post_peak"]}}``, checked; a target without
    a stated uncertainty needs at least 2 seeds (its noise is then the measured seed scatter alone)."""
    if not isinstance(targets, dict) or not targets:
        raise InputError(f"{SECTION}.targets: give at least one target, {{name: {{value: V, uncertainty: U}}}}; "
                         f"allowed: {', '.join(TARGETS)}")
    out = {}
    for name, spec in targets.items():
        where = f"{SECTION}.targets.{name}"
        if name not in TARGETS:
            raise InputError(f"{where}: unknown target{suggest(name, tuple(TARGETS))}; allowed: {', '.join(TARGETS)}")
        unit = TARGETS[name][3]
        keys = ("file", "uncertainty", "post_peak") if name == "curve" else ("value", "uncertainty")
        if not isinstance(spec, dict):
            raise InputError(f"{where} = {spec!r}: must be {{{', '.join(keys[:2])}}}")
        unknown = sorted(set(spec) - set(keys))
        if unknown:
            raise InputError(f"{where}.{unknown[0]}: unknown key; allowed: {', '.join(keys)}")
        u = spec.get("uncertainty")
        if u is None or isinstance(u, bool) or not isinstance(u, (int, float)) or not 0 <= u <= MAX_UNCERTAINTY:
            raise InputError(f"{where}.uncertainty = {u!r}: required, the lab's relative uncertainty of the target, "
                             f"a number from 0 to {MAX_UNCERTAINTY:g} [1] (0: the seed scatter alone)")
        if u == 0 and seeds < 2:
            raise InputError(f"{where}.uncertainty = 0 with {SECTION}.seeds = {seeds}: the noise of a target without "
                             "a stated uncertainty is the seed-to-seed scatter measured on the runs, which needs at "
                             "least 2 seeds; give seeds >= 2 or an uncertainty > 0")
        entry = {"uncertainty": float(u), "unit": unit}
        if name == "curve":
            f = spec.get("file")
            if not isinstance(f, str) or not f:
                raise InputError(f"{where}.file = {f!r}: required, a CSV with the units in its header "
                                 "(jcfpm calibrate --curve)")
            from ..calibrate.curves import misfit_grid, read_curve_csv

            curve = read_curve_csv(f)  # refused here, before any run, with the file named
            pp = spec.get("post_peak")
            if pp is not None:
                misfit_grid(curve, float(pp))
            entry.update(value=0.0, file=str(f), post_peak=None if pp is None else float(pp))
        else:
            v = spec.get("value")
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise InputError(f"{where}.value = {v!r}: required, a number > 0 [{unit}]")
            if name in ("strain_at_peak", "poisson_ratio") and v >= 0.5:
                raise InputError(f"{where}.value = {v!r}: must be below 0.5 [1]")
            entry["value"] = float(v)
        out[name] = entry
    if "k" in out:
        p = confining_pressures
        if not isinstance(p, list) or len(p) < 2 or not all(
                isinstance(x, (int, float)) and not isinstance(x, bool) and 0 <= x <= 100e6 for x in p) \
                or len(set(float(x) for x in p)) != len(p):
            raise InputError(f"{SECTION}.confining_pressures = {p!r}: the target k needs at least two different "
                             "confining pressures from 0 to 100 MPa [Pa] (k: least-squares slope of σ1 against σ3)")
    elif confining_pressures is not None:
        raise InputError(f"{SECTION}.confining_pressures: only with the target k (give targets.k or leave it out)")
    if "f_sp" in out and specimen["shape"] != "cylinder":
        raise InputError(f"{SECTION}.targets.f_sp: the Brazilian test needs a cylinder specimen (specimen.shape: "
                         f"cylinder), not {specimen['shape']!r}")
    return out


def tests_of(targets, confining_pressures=None):
    """The tests every sample runs, test name -> parameter overrides (``uniaxial``, ``tension``,
    ``brazilian``, ``confined~P`` per confining pressure P [Pa])."""
    out = {}
    for name in targets:
        test = TARGETS[name][0]
        if test == "confined":
            for p in confining_pressures:
                out[f"confined~{fmt(float(p))}"] = {"scene": "confined", "confining_pressure": float(p)}
        else:
            out[test] = {"scene": TEST_SCENES[test]}
    order = ("uniaxial", "tension", "brazilian")
    return dict(sorted(out.items(), key=lambda kv: (order.index(kv[0]) if kv[0] in order else 3,
                                                    kv[1].get("confining_pressure", 0.0))))


def settings(config):
    """The config's ``infer`` section, checked and completed (a plain dict; None without the section or
    with ``enabled: false``): ``packing``, ``specimen``, ``seeds``, ``params`` (validated, without
    ``threads``), ``free``, ``targets``, ``tests``, ``samples_per_iteration``, ``iterations``,
    ``sampler_seed``, ``confining_pressures``.  Raises InputError naming the key and what is allowed."""
    sec = config_section(config, SECTION, SECTION_KEYS)
    if sec is None:
        return None
    pk = {"method": "random", "radius": 1.25e-3, "fuzz": 0.0, **(sec.get("packing") or {})}
    for k in pk:
        if k not in PACKING_KEYS:
            raise InputError(f"{SECTION}.packing.{k}: unknown key{suggest(k, PACKING_KEYS)}; allowed: "
                             f"{', '.join(PACKING_KEYS)}")
    check_packing_entry(f"{SECTION}.packing", pk, 1, config)
    seeds = _integer(sec, "seeds")
    spec = specimen_arguments(config)
    free = check_free(sec.get("free"))
    cp = sec.get("confining_pressures")
    targets = check_targets(sec.get("targets"), seeds, cp, spec)
    tests = tests_of(targets, cp)
    base = {**(config.get("params") or {}), **(sec.get("params") or {})}
    for name in free:
        base.pop(name, None)
    for test, over in tests.items():
        try:
            validate_params({**base, **over})
        except InputError as e:
            raise InputError(f"{SECTION}.params (test {test}): {e}") from None
    params = validate_params(base)
    params.pop("threads")
    return {"packing": {"method": pk["method"], "radius": float(pk["radius"]), "fuzz": float(pk["fuzz"])},
            "specimen": spec, "seeds": seeds, "params": params, "free": free, "targets": targets, "tests": tests,
            "samples_per_iteration": _integer(sec, "samples_per_iteration"), "iterations": _integer(sec, "iterations"),
            "sampler_seed": _integer(sec, "sampler_seed"), "temper_ess": _temper_ess(sec),
            "kernel_scale": _kernel_scale(sec),
            "confining_pressures": None if cp is None else [float(p) for p in cp]}


def read_config(path):
    """A workflow config file (YAML) as a dict, read alone (no layering on config/config.yaml: the file must
    hold the ``infer`` section, and the ``params`` and ``specimen`` its runs need); InputError naming the
    file when it cannot be read or is not a mapping."""
    import yaml

    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: config file not found")
    try:
        cfg = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise InputError(f"{path}: not YAML: {e}") from None
    if not isinstance(cfg, dict):
        raise InputError(f"{path}: a config is a mapping of sections (infer:, params:, specimen:), not {type(cfg).__name__}")
    return cfg


def run_params(s, test, values):
    """The parameters of one run: the section's, the test's, the sample's ``values`` (the free
    parameters), validated."""
    return validate_params({**s["params"], **s["tests"][test], **values})


def target_file(s):
    """The lab curve's file (a path) or None."""
    c = s["targets"].get("curve")
    return None if c is None else Path(c["file"])
