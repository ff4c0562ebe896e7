"""The confinement slope k of every other study that runs the confined scene over several pressures.

A study of the ``studies`` section whose runs are all of scene ``confined`` and whose ``vary`` has
``confining_pressure`` (two or more values) and at least one other key (``clump``, ``grading``, a
parameter) is a *slope study*: its runs are grouped by the other keys and each group gets the
Mohr-Coulomb fit of :func:`jcfpm.studies.confinement.mohr_coulomb` (``sigma_1 = k sigma_3 + UCS_fit``
over the runs that passed their peak), the chord slope from the lowest to the highest pressure and the
mean sigma_1 at each pressure.  The ``confinement`` study itself (one group: its pressures) is
:mod:`jcfpm.studies.confinement`'s.

Outputs per slope study ``NAME``: ``results/tables/NAME_k.{csv,md}`` (one row per group) and
``results/figures/NAME_envelope.png`` (sigma_1 at the peak against sigma_3, one colour per group, the
fitted lines and Richart's k = 4.1 from each group's intercept).  ``snakemake -j2 slopes`` builds them.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..io import atomic_path
from ..reporting.tables import write_table
from .confinement import RICHART_K, axial_runs, collect, mohr_coulomb
from .design import captions_of, in_every_all, index_rule, no_run_requests, run_index, runs_of, study_runs

#: the config entries it is built from: the shipped slope studies (a study of a user's config that runs the
#: confined scene over several pressures and varies something else is one too)
SECTIONS = ("studies.shape_confinement", "studies.grading_confinement")
CAPTIONS = {"envelope": "slopes_envelope", "table": "slopes_table"}
TABLE_UNITS = {"k": ("1", "Mohr-Coulomb slope d σ1 / d σ3 of the least-squares line over the runs past their peak"),
               "k_se": ("1", "standard error of k from the regression's residuals (NaN with two runs: no degree "
                             "of freedom left)"),
               "chord_slope": ("1", "(mean σ1 at the highest pressure − at the lowest) / (their difference)"),
               "k_over_richart": ("1", "k over Richart's 4.1 for concrete"),
               "r2": ("1", "coefficient of determination of the fit"),
               "runs": ("1", "runs in the fit (past their peak)"),
               "pressures": ("1", "confining pressures in the fit"),
               "runs_total": ("1", "runs of the group"),
               "seeds": ("1", "packing seeds of the group")}


def slope_studies(config):
    """``{name: group keys}`` of the slope studies of ``config`` (see the module's doc), in config order."""
    runs = study_runs(config)
    out = {}
    for name, study in (config.get("studies") or {}).items():
        if name == "confinement" or not study.get("enabled", True):
            continue
        vary = study.get("vary") or {}
        if len(vary.get("confining_pressure") or []) < 2 or len(vary) < 2:
            continue
        mine = runs_of(runs, name)
        if mine and all(r["params"].get("scene") == "confined" for r in mine):
            out[name] = [k for k in vary if k != "confining_pressure"]
    return out


def _index(config):
    """The runs of the slope studies: study, path, seed, params and the varied values of each."""
    return run_index(runs_of(study_runs(config), *slope_studies(config)),
                     keys=("study", "path", "seed", "params", "values"))


def _label(keys, values):
    return ", ".join(f"{k} {values[k]}" for k in keys)


def group_table(df, keys):
    """One row per group of ``keys`` (columns of ``df``, :func:`jcfpm.studies.confinement.collect`'s rows
    with the group values added): the fit, the chord slope and the mean σ1 at each pressure [MPa]."""
    rows = []
    for vals, d in df.groupby(keys, sort=False):
        vals = vals if isinstance(vals, tuple) else (vals,)
        row = dict(zip(keys, vals))
        ok = d[d.status == "ok"]
        means = ok.groupby("sigma3").sigma1.mean() / 1e6
        try:
            fit = mohr_coulomb(d)
        except ValueError:
            fit = dict(k=math.nan, k_se=math.nan, ucs_fit_mpa=math.nan, phi_deg=math.nan, cohesion_mpa=math.nan,
                       r2=math.nan, runs=len(ok), pressures=len(means), k_over_richart=math.nan)
        chord = ((means.iloc[-1] - means.iloc[0]) / ((means.index[-1] - means.index[0]) / 1e6)
                 if len(means) >= 2 else math.nan)
        row.update(k=fit["k"], k_se=fit["k_se"], chord_slope=chord, k_over_richart=fit["k_over_richart"],
                   ucs_fit_mpa=fit["ucs_fit_mpa"], phi_deg=fit["phi_deg"], cohesion_mpa=fit["cohesion_mpa"],
                   r2=fit["r2"], runs=fit["runs"], pressures=fit["pressures"], runs_total=len(d),
                   seeds=int(d.seed.nunique()))
        for s3, s1 in means.items():
            row[f"sigma1_at_{s3 / 1e6:g}_mpa"] = s1
        rows.append(row)
    return pd.DataFrame(rows)


def plot_envelopes(name, df, keys, table, png):
    """σ1 at the peak against σ3 per group: every run (dots), the fitted line and Richart's slope from
    the group's fitted intercept (dashed, thin)."""
    from ..reporting.figures import plt, save_figure

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    colours = plt.get_cmap("tab10")
    xmax = df.sigma3.max() / 1e6
    xs = np.array([0.0, xmax])
    for i, (_, row) in enumerate(table.iterrows()):
        col = colours(i % 10)
        sel = np.logical_and.reduce([df[k] == row[k] for k in keys])
        d = df[sel & (df.status == "ok")]
        lab = f"{_label(keys, row)}: k = {row.k:.2f}" if np.isfinite(row.k) else _label(keys, row)
        ax.plot(d.sigma3 / 1e6, d.sigma1 / 1e6, "o", color=col, ms=4, label=lab)
        if np.isfinite(row.k):
            ax.plot(xs, row.k * xs + row.ucs_fit_mpa, "-", color=col, lw=1.2)
            ax.plot(xs, RICHART_K * xs + row.ucs_fit_mpa, "--", color=col, lw=0.7, alpha=0.7)
    ax.plot([], [], "k--", lw=0.7, label=f"Richart k = {RICHART_K} from each intercept")
    ax.set_xlabel("confining pressure σ3 [MPa]")
    ax.set_ylabel("axial stress at the peak σ1 [MPa]")
    ax.set_title(f"Confined compression, study {name}: σ1 = k σ3 + UCS_fit per group", fontsize=9)
    ax.set_xlim(left=-0.1 * xmax, right=1.08 * xmax)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    save_figure(fig, png)


def slopes_report(name, index, keys):
    """The slope table and figure of the slope study ``name`` (its files: :func:`study_outputs`; ``index``: its
    runs, entries of :func:`_index`; ``keys``: the group keys); returns the table."""
    o = study_outputs(name)
    runs = axial_runs(index)
    df = collect(runs)
    values = {r["path"]: r["values"] for r in index}
    for k in keys:
        df[k] = [values[f][k] for f in df.file]
    table = group_table(df, keys)
    md = write_table(table, o["table"], f"Confinement slope k per group, study {name}", ".4g", units=TABLE_UNITS)
    with atomic_path(o["table_md"]) as tmp:
        Path(tmp).write_text(md + "\n")
    plot_envelopes(name, df, keys, table, o["envelope"])
    return table


# ----------------------------------------------------------------------------- workflow interface (jcfpm.studies)
run_requests = no_run_requests  # its runs are the studies section's
in_all = in_every_all


def study_outputs(name):
    """The files of one slope study."""
    return dict(table=f"results/tables/{name}_k.csv", table_md=f"results/tables/{name}_k.md",
                envelope=f"results/figures/{name}_envelope.png", pdf=f"results/figures/{name}_envelope.pdf")


inputs, _params = index_rule(_index)


def params(config):
    return {**_params(config), "groups": slope_studies(config)}


def outputs(config):
    """Every slope study's files (``{}`` without one)."""
    out = {}
    for name in slope_studies(config):
        for k, f in study_outputs(name).items():
            out[f"{name}_{k}"] = f
    return out


def captions(config):
    return {f: c for name in slope_studies(config)
            for f, c in captions_of(study_outputs(name), CAPTIONS, "Confinement slopes").items()}
