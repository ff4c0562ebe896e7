"""Global sensitivity of the macroscopic response to the micro parameters: Morris elementary effects.

Which parameter sets which property?  The thesis varied one parameter at a time around the
calibrated set; a Morris screening (Morris 1991, Campolongo et al. 2007, through SALib)
moves every parameter over its whole range, one at a time along ``r`` random trajectories
of ``k + 1`` points on a ``levels``-level grid, so that the elementary effects
``EE_i = (Y(x + Δ e_i) - Y(x)) / Δ`` are sampled all over the parameter box:

- ``mu_star`` (the mean of ``|EE_i|``): how much output ``Y`` changes when parameter ``i``
  moves through its range (``Δ`` is a fraction of the range, so ``mu_star`` is in the output's
  unit per full range), the importance;
- ``sigma`` (their standard deviation): how much that change depends on where the other
  parameters are, an interaction or a non-linearity;
- ``mu_star_conf``: the bootstrap half-width (95 %) of ``mu_star``.

The design has ``r (k + 1)`` points; each point runs every scene of ``scenes`` (uniaxial
compression and direct tension) on ``seeds`` packings (the same packings at every point,
so the elementary effects are not drowned in packing noise), and the outputs are the seed
means:

========================  =========  =====================================================
output                    scene      run-file attribute
========================  =========  =====================================================
``ucs`` [Pa]              uniaxial   ``peak_stress`` (status ``ok``: the post-peak drop was reached)
``young_modulus`` [Pa]    uniaxial   ``young_modulus`` (secant 10-50 % of the peak)
``strain_at_peak`` [-]    uniaxial   ``strain_at_peak`` (status ``ok``)
``poisson_ratio`` [-]     uniaxial   ``poisson_ratio`` (mid-height gauge, 10-50 % of the peak)
``uts`` [Pa]              tension    ``peak_stress`` (status ``ok``)
``sigma1_confined`` [Pa]  confined   ``peak_stress`` at ``confining_pressure`` p (status ``ok``)
``k`` [-]                 both       Mohr-Coulomb slope ``(sigma1_confined - ucs) / p`` (seed means)
========================  =========  =====================================================

The confined scene is optional (``scenes: [uniaxial, tension, confined]``, one more run per point
and seed at ``confining_pressure``, default 4 MPa); ``k`` is then the secant slope of sigma_1
against sigma_3 between 0 and p, the quantity the confinement study fits (jcfpm.studies.confinement).

A trajectory with a missing output (a run without failure, a diverged one) is left out of
that output's indices; ``trajectories`` in ``indices.csv`` says how many were used.

The runs are ordinary workflow runs (``results/runs/sensitivity/point~NNN/scene~S/seed~N.h5``,
through the ``simulate`` rule); :func:`expand_sensitivity` lists them from the config's
``sensitivity`` section, :func:`sensitivity_report` reads them back and writes
``indices.csv``, ``design.csv``, ``report.md``, ``summary.json`` and the figure.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..io import FINISHED, InputError, atomic_path, read_file_attrs
from ..params import PARAMS, validate_params
from ..reporting.tables import cf_unit, write_table
from .design import PACKING_KEYS, captions_of, config_section, once, run_files, run_identity, study_runs
from .stability import expand_stability

STUDY = "sensitivity"
SECTION_KEYS = ("enabled", "in_all", "packing", "seeds", "trajectories", "levels", "design_seed", "scenes",
                "params", "ranges", "num_resamples", "confining_pressure")
#: the parameters a design may move (the micro parameters of Table 4.4 and gamma)
PARAMETERS = ("young", "poisson", "tensile_strength", "cohesion", "friction_deg", "gamma")
SCENES = ("uniaxial", "tension", "confined")
DEFAULT_SCENES = ["uniaxial", "tension"]
DEFAULT_CONFINING_PRESSURE = 4.0e6  # [Pa] the confined scene's pressure at every design point
#: output -> (scene, run-file attribute, needs a failure (status ok), unit, label, scale to the label's unit)
OUTPUTS = {
    "ucs": ("uniaxial", "peak_stress", True, "Pa", "UCS [MPa]", 1e-6),
    "young_modulus": ("uniaxial", "young_modulus", False, "Pa", "initial modulus [GPa]", 1e-9),
    "strain_at_peak": ("uniaxial", "strain_at_peak", True, "-", "strain at peak [-]", 1.0),
    "poisson_ratio": ("uniaxial", "poisson_ratio", False, "-", "Poisson's ratio [-]", 1.0),
    "uts": ("tension", "peak_stress", True, "Pa", "UTS [MPa]", 1e-6),
    "sigma1_confined": ("confined", "peak_stress", True, "Pa", "σ1 under confinement [MPa]", 1e-6),
    "k": ("confined", None, True, "-", "Mohr-Coulomb slope k [-]", 1.0),  # derived: (sigma1_confined - ucs) / p
}
#: the units of the design table's columns (``design.csv``; the parameters' come from the parameter table)
DESIGN_UNITS = {"point": ("1", "design point"), "runs": ("1", "runs of the point (every scene and seed)"),
                "runs_computed": ("1", "runs computed (a point the design visits twice runs once)"),
                "wall_time_s": ("s", "wall time of the point's runs"),
                **{o: (v[3], f"{v[4].split(' [')[0]}, seed mean") for o, v in OUTPUTS.items()}}
#: the units of ``indices.csv``: mu_star, mu_star_conf, sigma, mu and mean_output in the row's output unit
INDEX_UNITS = {"output": (None, "output (a column of design.csv)"), "parameter": (None, "design parameter"),
               "unit": (None, "SI unit of the row's output (of mu_star, mu_star_conf, sigma, mu, mean_output)"),
               "mu_star": ("{unit}", "mean of |elementary effect| over a full parameter range"),
               "mu_star_conf": ("{unit}", "bootstrap 95 % half-width of mu_star"),
               "sigma": ("{unit}", "standard deviation of the elementary effects"),
               "mu": ("{unit}", "mean of the elementary effects"),
               "mean_output": ("{unit}", "mean of the output over the design"),
               "mu_star_rel": ("1", "mu_star over |mean_output|"), "sigma_rel": ("1", "sigma over |mean_output|"),
               "trajectories": ("1", "trajectories used")}
SYMBOLS = {"young": "E", "poisson": "ν", "tensile_strength": "t", "cohesion": "c", "friction_deg": "φ",
           "gamma": "γ"}


# ----------------------------------------------------------------------------- config -> design -> runs
def section(config):
    """The ``sensitivity`` section, checked (None when absent or disabled)."""
    s = config_section(config, "sensitivity", SECTION_KEYS)
    if s is None:
        return None
    ranges = s.get("ranges") or {}
    if len(ranges) < 2:
        raise InputError("sensitivity.ranges: give at least two parameters with [lower, upper] bounds")
    for k, b in ranges.items():
        if k not in PARAMETERS:
            raise InputError(f"sensitivity.ranges.{k}: not a design parameter; allowed: {', '.join(PARAMETERS)}")
        if not isinstance(b, (list, tuple)) or len(b) != 2 or not float(b[0]) < float(b[1]):
            raise InputError(f"sensitivity.ranges.{k} = {b!r}: must be [lower, upper] with lower < upper "
                             f"[{PARAMS[k].unit}]")
        for v in b:
            try:
                validate_params({k: float(v)})
            except InputError as e:
                raise InputError(f"sensitivity.ranges.{k}: {e}") from None
    for sc in s.get("scenes", DEFAULT_SCENES):
        if sc not in SCENES:
            raise InputError(f"sensitivity.scenes: {sc!r} is not a scene here; allowed: {', '.join(SCENES)}")
    p = s.get("confining_pressure", DEFAULT_CONFINING_PRESSURE)
    if not isinstance(p, (int, float)) or not 0 < float(p) <= 100e6:
        raise InputError(f"sensitivity.confining_pressure = {p!r}: must be in (0, 100 MPa] [Pa]")
    for k in s.get("packing") or {}:
        if k not in PACKING_KEYS:
            raise InputError(f"sensitivity.packing.{k}: unknown key; allowed: {', '.join(PACKING_KEYS)}")
    return s


def problem(s):
    """SALib's problem dict of the section: names and bounds, in ``ranges`` order."""
    names = list(s["ranges"])
    return {"num_vars": len(names), "names": names, "bounds": [[float(v) for v in s["ranges"][k]] for k in names]}


def design(s):
    """The Morris design: array ``(r (k + 1), k)`` of parameter values (SALib, seeded: the same
    design at every workflow invocation)."""
    from SALib.sample import morris

    return morris.sample(problem(s), N=int(s.get("trajectories", 10)), num_levels=int(s.get("levels", 4)),
                         seed=int(s.get("design_seed", 1)))


def _packing(s):
    return {"method": "random", "radius": 1.25e-3, "fuzz": 0.0, **(s.get("packing") or {})}


def expand_sensitivity(config, runs=()):
    """The design's runs (none without an enabled section): dicts like :func:`jcfpm.studies.design.expand_studies`'
    (``study``, ``variant`` = ``point~NNN/scene~S``, ``seed``, ``values``, ``packing``, ``params``,
    ``owner``, ``path``) plus ``point`` and ``scene``.  A run identical to an earlier one (``runs``:
    the study and stability runs) reuses its file."""
    from ..specimen import check_arguments
    from .design import specimen_arguments

    s = section(config)
    if s is None:
        return []
    try:
        import SALib  # noqa: F401
    except ImportError:  # the other targets still work; `snakemake sensitivity` then fails in its report job
        import warnings

        warnings.warn("sensitivity: SALib is not installed (pip install SALib): the design has no runs")
        return []
    if STUDY in (config.get("studies") or {}):
        raise InputError(f"studies.{STUDY}: this study name is reserved for the sensitivity section")
    pk = _packing(s)
    try:
        check_arguments(pk["method"], pk["radius"], pk["fuzz"], 1, **specimen_arguments(config))
    except InputError as e:
        raise InputError(f"sensitivity.packing: {e}") from None
    base = {**(config.get("params") or {}), **(s.get("params") or {})}
    names = list(s["ranges"])
    owners = {run_identity(r["packing"], r["seed"], r["params"]): r["path"] for r in runs if r["owner"]}
    out = []
    for i, x in enumerate(design(s)):
        values = {k: float(v) for k, v in zip(names, x)}
        for scene in s.get("scenes", DEFAULT_SCENES):
            extra = {"confining_pressure": float(s.get("confining_pressure", DEFAULT_CONFINING_PRESSURE))} \
                if scene == "confined" else {}
            try:
                params = validate_params({**base, **values, "scene": scene, **extra})
            except InputError as e:
                raise InputError(f"sensitivity (point {i}, {scene}): {e}") from None
            params.pop("threads")
            variant = f"point~{i:03d}/scene~{scene}"
            for seed in range(1, int(s.get("seeds", 1)) + 1):
                ident = run_identity(pk, seed, params)
                path = f"results/runs/{STUDY}/{variant}/seed~{seed}.h5"
                owner = ident not in owners
                if owner:
                    owners[ident] = path
                out.append(dict(study=STUDY, variant=variant, seed=seed, values=values, packing=dict(pk),
                                params=params, owner=owner, path=owners[ident], point=i, scene=scene))
    return out


def sensitivity_index(runs):
    """What the report reads, as plain values (Snakemake params): point, scene, seed, values, path."""
    return [{k: r[k] for k in ("point", "scene", "seed", "values", "path")} for r in runs]


def settings(config):
    """What the report needs besides the runs: the problem, levels, resamples, seeds, packing."""
    s = section(config)
    if s is None:
        return {}
    return dict(problem=problem(s), levels=int(s.get("levels", 4)), trajectories=int(s.get("trajectories", 10)),
                num_resamples=int(s.get("num_resamples", 1000)), seeds=int(s.get("seeds", 1)),
                design_seed=int(s.get("design_seed", 1)), packing=_packing(s),
                scenes=list(s.get("scenes", DEFAULT_SCENES)))


# ----------------------------------------------------------------------------- workflow interface (jcfpm.studies)
SECTIONS = ("sensitivity",)  # the config entries it is built from
CAPTIONS = {"figure": "sensitivity_morris"}


def run_requests(config, prior=()):
    """The design's runs (:func:`expand_sensitivity`; ``prior``: the runs asked for before them)."""
    return expand_sensitivity(config, prior)


def _expand(config):
    prior = study_runs(config)
    return expand_sensitivity(config, prior + expand_stability(config, prior))


def _runs(config):
    """The design's runs as the workflow asks for them: after the `studies` section's and the stability
    runs (:data:`jcfpm.studies.STUDIES`' order), a run equal to one of theirs naming its file."""
    return once(config, STUDY, _expand)


def inputs(config):
    """What ``sensitivity_report`` reads: the design's runs."""
    return {"runs": run_files(_runs(config))}


def params(config):
    return {"index": sensitivity_index(_runs(config)), "settings": settings(config)}


def outputs(config):
    """The files of ``sensitivity_report``, the outputs of ``snakemake sensitivity`` (none without an
    enabled section)."""
    if section(config) is None:
        return {}
    return dict(indices="results/sensitivity/indices.csv", design="results/sensitivity/design.csv",
                report="results/sensitivity/report.md", summary="results/sensitivity/summary.json",
                figure="results/figures/sensitivity_morris.png", pdf="results/figures/sensitivity_morris.pdf")


def in_all(config):
    """Whether ``snakemake all`` includes the sensitivity study (``sensitivity.in_all``)."""
    s = section(config)
    return bool(s and s.get("in_all", False))


def captions(config):
    return captions_of(outputs(config), CAPTIONS, "Sensitivity")


# ----------------------------------------------------------------------------- runs -> outputs -> indices
def _attrs(path):
    return read_file_attrs(path)


def collect(index):
    """DataFrame with one row per design point: the parameter values, every output (seed mean;
    NaN when a seed lacks it), and the runs' wall time [s] and count."""
    rows, seen = {}, set()
    for r in index:
        a = _attrs(r["path"])
        row = rows.setdefault(r["point"], dict(point=r["point"], **r["values"], _vals={}, wall_time_s=0.0, runs=0,
                                               runs_computed=0))
        row["runs"] += 1
        if r["path"] not in seen:  # a point the design visits twice (trajectories share grid points) runs once
            seen.add(r["path"])
            row["runs_computed"] += 1
            row["wall_time_s"] += float(a.get("wall_time_s", float("nan")))
        if r["scene"] == "confined":
            row["_p"] = float(a.get("confining_pressure", float("nan")))
        for out, (scene, key, needs_failure, *_rest) in OUTPUTS.items():
            if r["scene"] != scene or key is None:
                continue
            v = a.get(key, float("nan"))
            status = str(a.get("status", ""))
            ok = status == "ok" if needs_failure else status in FINISHED
            v = float(v) if ok and v is not None and math.isfinite(float(v)) else float("nan")
            row["_vals"].setdefault(out, []).append(v)
    table = []
    for p in sorted(rows):
        row = rows[p]
        vals = row.pop("_vals")
        p_conf = row.pop("_p", float("nan"))
        for out in OUTPUTS:
            if out in vals:
                row[out] = float(np.mean(vals[out]))  # NaN if any seed is NaN
        if "sigma1_confined" in row and "ucs" in row and p_conf > 0:
            row["k"] = (row["sigma1_confined"] - row["ucs"]) / p_conf
        table.append(row)
    return pd.DataFrame(table)


def morris_indices(df, settings_):
    """``indices`` DataFrame: one row per output and parameter (mu_star, mu_star_conf, sigma, mu in the
    output's unit per full parameter range; ``mu_star_rel`` and ``sigma_rel``: the same over the output's
    mean, [-]; ``trajectories`` used)."""
    from SALib.analyze import morris

    pb = settings_["problem"]
    k = pb["num_vars"]
    X = df[pb["names"]].to_numpy(float)
    n_traj = len(X) // (k + 1)
    rows = []
    for out, (scene, _key, _nf, unit, *_r) in OUTPUTS.items():
        if out not in df:
            continue
        Y = df[out].to_numpy(float)
        keep = [t for t in range(n_traj) if np.all(np.isfinite(Y[t * (k + 1):(t + 1) * (k + 1)]))]
        sel = np.concatenate([np.arange(t * (k + 1), (t + 1) * (k + 1)) for t in keep]) if keep else np.array([], int)
        if len(keep) < 1:
            for i, name in enumerate(pb["names"]):
                rows.append(dict(output=out, parameter=name, mu_star=np.nan, mu_star_conf=np.nan, sigma=np.nan,
                                 mu=np.nan, mean_output=np.nan, mu_star_rel=np.nan, sigma_rel=np.nan, unit=unit,
                                 trajectories=0))
            continue
        res = morris.analyze(pb, X[sel], Y[sel], num_resamples=int(settings_.get("num_resamples", 1000)),
                             conf_level=0.95, num_levels=int(settings_.get("levels", 4)),
                             seed=int(settings_.get("design_seed", 1)))
        mean = float(np.mean(Y[sel]))
        for i, name in enumerate(pb["names"]):
            ms, sg = float(res["mu_star"][i]), float(res["sigma"][i])
            rows.append(dict(output=out, parameter=name, mu_star=ms, mu_star_conf=float(res["mu_star_conf"][i]),
                             sigma=sg, mu=float(res["mu"][i]), mean_output=mean, mu_star_rel=ms / abs(mean),
                             sigma_rel=sg / abs(mean), unit=unit, trajectories=len(keep)))
    return pd.DataFrame(rows)


def leaders(ind, share=0.5):
    """``{output: [parameters whose mu_star is at least share × the largest, largest first]}``."""
    out = {}
    for o, g in ind.groupby("output", sort=False):
        g = g.dropna(subset=["mu_star"]).sort_values("mu_star", ascending=False)
        if len(g):
            top = g.mu_star.iloc[0]
            out[o] = [p for p, m in zip(g.parameter, g.mu_star) if m >= share * top]
    return out


def plot_morris(ind, png):
    """μ* against σ per output, both over the output's mean [%] (PNG and PDF)."""
    from ..reporting.figures import save_figure, plt

    outs = list(dict.fromkeys(ind.output))
    n = len(outs)
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.8 * rows), squeeze=False)
    for ax, o in zip(axes.flat, outs):
        g = ind[ind.output == o]
        x, y, xe = 100 * g.mu_star_rel, 100 * g.sigma_rel, 100 * g.mu_star_conf / g.mean_output.abs()
        ax.errorbar(x, y, xerr=xe, fmt="o", ms=5, capsize=2, color="C0")
        for p, xi, yi in zip(g.parameter, x, y):
            if np.isfinite(xi) and np.isfinite(yi):
                ax.annotate(SYMBOLS.get(p, p), (xi, yi), textcoords="offset points", xytext=(4, 3))
        top = np.nanmax(np.r_[x.to_numpy(), y.to_numpy(), 1e-9]) * 1.15
        ax.plot([0, top], [0, top], ":", color="0.6", lw=0.8)  # sigma = mu*: interaction as large as the effect
        ax.set_xlim(0, top)
        ax.set_ylim(0, top)
        ax.set_title(f"{OUTPUTS[o][4].split(' [')[0]} ({int(g.trajectories.iloc[0])} trajectories)", fontsize=10)
        ax.set_xlabel("μ* / mean output [%]")
        ax.set_ylabel("σ / mean output [%]")
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    fig.suptitle("Morris screening: effect over each parameter's range (μ*) against interaction (σ)", fontsize=11)
    fig.tight_layout()
    save_figure(fig, png)


def write_report(ind, df, settings_, path):
    pb = settings_["problem"]
    k = pb["num_vars"]
    runs, wall, computed = int(df.runs.sum()), float(df.wall_time_s.sum()), int(df.runs_computed.sum())
    lines = ["# Global sensitivity: Morris elementary effects", "",
             f"{settings_['trajectories']} trajectories × ({k} + 1) points = {len(df)} design points "
             f"({settings_['levels']} levels, design seed {settings_['design_seed']}, SALib), each run as "
             f"{' and '.join(settings_['scenes'])} on {settings_['seeds']} packing(s) "
             f"({settings_['packing']['method']}, R = {1e3 * float(settings_['packing']['radius']):g} mm): "
             f"{runs} runs ({computed} computed: trajectories that share a grid point share its runs), "
             f"{wall:.0f} s of run time ({wall / max(computed, 1):.1f} s per run).", "",
             "Ranges: " + ", ".join(f"{SYMBOLS.get(n, n)} ({n}) {_v(n, b[0])}-{_v(n, b[1])}"
                                    for n, b in zip(pb["names"], pb["bounds"])) + ".", "",
             "μ* is the mean absolute change of the output when one parameter moves through its whole range "
             "(here over the output's mean, %); σ is the spread of that change over the rest of the box "
             "(non-linearity or interaction). Parameters at ≥ 50 % of the largest μ* are named as setting the output.",
             "", "## Which parameter sets which property", ""]
    lead = leaders(ind)
    for o in OUTPUTS:
        g = ind[ind.output == o].sort_values("mu_star", ascending=False)
        if g.empty:
            continue
        if o not in lead:
            lines.append(f"- **{OUTPUTS[o][4]}**: no trajectory with this output in every run.")
            continue
        rank = ", ".join(f"{SYMBOLS.get(p, p)} {100 * m:.1f} % (σ {100 * s:.1f} %)"
                         for p, m, s in zip(g.parameter, g.mu_star_rel, g.sigma_rel) if np.isfinite(m))
        lines.append(f"- **{OUTPUTS[o][4]}** (mean {_out(o, g.mean_output.iloc[0])}, "
                     f"{int(g.trajectories.iloc[0])} trajectories): set by "
                     f"{' and '.join(SYMBOLS.get(p, p) for p in lead[o])}; μ*: {rank}.")
    lines += ["", "## Indices", "", "| output | parameter | μ* | μ* conf (95 %) | σ | μ*/mean [%] | σ/mean [%] |",
              "|---|---|---|---|---|---|---|"]
    for r in ind.itertuples():
        lines.append(f"| {r.output} | {r.parameter} | {r.mu_star:.4g} {r.unit} | {r.mu_star_conf:.3g} | "
                     f"{r.sigma:.4g} | {100 * r.mu_star_rel:.2f} | {100 * r.sigma_rel:.2f} |")
    lines += ["", "![Morris μ* against σ](../figures/sensitivity_morris.png)", ""]
    with atomic_path(path) as tmp:
        Path(tmp).write_text("\n".join(lines))


def _v(name, v):
    return f"{v / 1e9:g} GPa" if name == "young" else f"{v / 1e6:g} MPa" if PARAMS[name].unit == "Pa" else f"{v:g}"


def _out(o, v):
    return f"{v * OUTPUTS[o][5]:.4g} {OUTPUTS[o][4].split('[')[1].rstrip(']')}"


def sensitivity_report(index, settings_, indices_csv, design_csv, report_md, summary_json, png):
    """Read the runs, compute the indices, write every output; returns the indices DataFrame."""
    df = collect(index)
    ind = morris_indices(df, settings_)
    write_table(df, design_csv, "Morris design: parameter values and outputs (seed means) per point", units=DESIGN_UNITS)
    cols = ["output", "parameter", "mu_star", "mu_star_conf", "sigma", "mu", "mean_output", "mu_star_rel", "sigma_rel",
            "unit", "trajectories"]
    write_table(ind[cols].assign(unit=ind.unit.map(cf_unit)), indices_csv,
                "Morris indices per output and parameter", units=INDEX_UNITS)
    plot_morris(ind, png)
    write_report(ind, df, settings_, report_md)
    summary = dict(settings=settings_, points=len(df), runs=int(df.runs.sum()), runs_computed=int(df.runs_computed.sum()),
                   wall_time_s=float(df.wall_time_s.sum()), leaders=leaders(ind),
                   units={"wall_time_s": "s"})
    with atomic_path(summary_json) as tmp:
        Path(tmp).write_text(json.dumps(summary, indent=1, default=float))
    return ind
