"""The thesis' premise: does the interaction range gamma give JCFPM concrete's ratio of
compressive to tensile strength?  (Abstract, section 3.2.2.)

Reads the ``premise`` study's runs (uniaxial compression and direct tension at every gamma,
several seeds, :mod:`jcfpm.scenes`) and writes a table, a short report and two figures:
UCS and UTS against gamma, and the ratio UCS/UTS against gamma and against the bond
coordination number, with the concrete references of :data:`jcfpm.reporting.thesis.CONCRETE_TENSION`
at the experiment's UCS.

Ratio per gamma: mean UCS over seeds / mean UTS over seeds; its spread is the sample
standard deviation of the per-seed ratios (a seed's compression and tension run on the same
packing).  The gamma at which the ratio reaches a reference is interpolated linearly between
the studied gammas (None when the ratio never reaches it).
"""
from __future__ import annotations

import json
import math
import os

import numpy as np
import pandas as pd

from ..io import FINISHED, atomic_path, read_run
from ..reporting.tables import plus_minus, write_table
from ..reporting.thesis import CONCRETE_TENSION, DIRECT_TENSION_FRACTION, EXPERIMENT
from .design import in_every_all, index_rule, no_run_requests, run_index, runs_of, study_runs


def references(fc=EXPERIMENT["ucs"]):
    """The concrete ratios fc / ft at compressive strength ``fc`` [Pa]: dict name -> (ft [Pa], ratio, label)."""
    out = {}
    for k, ref in CONCRETE_TENSION.items():
        ft = ref["formula"](fc / 1e6) * 1e6
        out[k] = (ft, fc / ft, ref["label"])
    return out


def collect(index):
    """DataFrame of the premise runs: one row per run file with scene, gamma, seed, strength,
    strain at peak and coordination.  ``index``: dicts with ``path``, ``seed`` and ``params``."""
    rows, seen = [], set()
    for r in index:
        if r["path"] in seen:
            continue
        seen.add(r["path"])
        at = read_run(r["path"])["attrs"]
        rows.append(dict(scene=at.get("scene", "uniaxial"), gamma=float(r["params"]["gamma"]), seed=int(r["seed"]),
                         peak_stress=float(at.get("peak_stress", at.get("ucs", math.nan))),
                         strain_at_peak=float(at["strain_at_peak"]), coordination=float(at["coordination"]),
                         n_particles=int(at["n_particles"]), status=str(at["status"]),
                         strain_rate=float(at.get("strain_rate", r["params"].get("strain_rate", math.nan))),
                         wall_time_s=float(at["wall_time_s"]), file=r["path"]))
    return pd.DataFrame(rows)


def premise_table(df):
    """One row per gamma: UCS and UTS (mean, std [MPa], seeds), ratio (of means; std of per-seed
    ratios), coordination, strain at peak of each test."""
    ok = df[df.status.isin(FINISHED)]
    rows = []
    for g, d in ok.groupby("gamma"):
        c, t = d[d.scene == "uniaxial"].set_index("seed"), d[d.scene == "tension"].set_index("seed")
        both = c.index.intersection(t.index)
        per_seed = (c.loc[both, "peak_stress"] / t.loc[both, "peak_stress"]).to_numpy()
        ucs, uts = c.peak_stress.mean(), t.peak_stress.mean()
        rows.append(dict(
            gamma=g, coordination=d.coordination.mean(),
            ucs_mpa=ucs / 1e6, ucs_std_mpa=c.peak_stress.std() / 1e6, ucs_seeds=len(c),
            uts_mpa=uts / 1e6, uts_std_mpa=t.peak_stress.std() / 1e6, uts_seeds=len(t),
            ratio=ucs / uts if uts > 0 else math.nan,
            ratio_std=float(np.std(per_seed, ddof=1)) if len(per_seed) > 1 else math.nan,
            strain_at_peak_c=c.strain_at_peak.mean(), strain_at_peak_t=t.strain_at_peak.mean()))
    return pd.DataFrame(rows).sort_values("gamma").reset_index(drop=True)


#: the units of :func:`premise_table`'s columns without a unit suffix (its CSV: jcfpm.reporting.tables.write_table)
TABLE_UNITS = {"ucs_seeds": ("1", "seeds with a finished compression run"),
               "uts_seeds": ("1", "seeds with a finished tension run"),
               "ratio": ("1", "UCS / UTS, the ratio of the means"),
               "ratio_std": ("1", "sample standard deviation of the per-seed UCS / UTS"),
               "strain_at_peak_c": ("1", "strain at the peak, compression"),
               "strain_at_peak_t": ("1", "strain at the peak, tension")}


def gamma_reaching(table, ratio):
    """Smallest gamma [-] at which the ratio reaches ``ratio`` (linear between studied gammas), or None."""
    g, r = table.gamma.to_numpy(), table.ratio.to_numpy()
    for i in range(len(g)):
        if r[i] >= ratio:
            if i == 0:
                return float(g[0])
            return float(g[i - 1] + (g[i] - g[i - 1]) * (ratio - r[i - 1]) / (r[i] - r[i - 1]))
    return None


def answer(table):
    """The premise's answer as a dict (ratios, references, crossing gammas)."""
    refs = references()
    lo, hi = (1.0 / DIRECT_TENSION_FRACTION[1], 1.0 / DIRECT_TENSION_FRACTION[0])
    out = dict(gamma=table.gamma.tolist(), ratio=table.ratio.tolist(),
               ratio_range=[float(table.ratio.min()), float(table.ratio.max())],
               direct_tension_ratio_range=[lo, hi], references={})
    for k, (ft, ratio, label) in refs.items():
        out["references"][k] = dict(label=label, tensile_strength_mpa=ft / 1e6, ratio=ratio,
                                    gamma_reaching=gamma_reaching(table, ratio))
    out["gamma_reaching_direct_range_low"] = gamma_reaching(table, lo)
    return out


def _fmt_gamma(g, table):
    if g is None:
        return f"not reached over γ {table.gamma.min():g}-{table.gamma.max():g}"
    return f"reached at γ ≈ {g:.2f}"


def report_text(table, ans, figures=()):
    """Markdown: the table and the answer, with the references named for what they are."""
    lines = ["# The premise: UCS/UTS against the interaction range γ", "",
             "Uniaxial compression and direct tension (the loaded layers pulled apart) of the same packings, "
             "thesis Table 4.4 parameters; ratio = mean UCS / mean UTS over seeds (± sample std of the per-seed "
             "ratios).", "",
             "| γ | coordination | UCS [MPa] | UTS [MPa] | UCS/UTS | strain at peak, compression / tension |",
             "|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.gamma:g} | {r.coordination:.2f} | {plus_minus(r.ucs_mpa, r.ucs_std_mpa, 2)} ({r.ucs_seeds}) | "
                     f"{plus_minus(r.uts_mpa, r.uts_std_mpa, 3)} ({r.uts_seeds}) | {plus_minus(r.ratio, r.ratio_std, 2)} | "
                     f"{r.strain_at_peak_c:.5f} / {r.strain_at_peak_t:.6f} |")
    lines += ["", "Concrete references at the experiment's UCS (13.72 MPa), and where the model's ratio reaches "
                  "them:", ""]
    for k, ref in ans["references"].items():
        lines.append(f"- {ref['label']}: {ref['tensile_strength_mpa']:.2f} MPa, ratio {ref['ratio']:.2f}; "
                     f"{_fmt_gamma(ref['gamma_reaching'], table)}.")
    lo, hi = ans["direct_tension_ratio_range"]
    lines.append(f"- Direct tension is commonly 7-11 % of the compressive strength: ratio {lo:.1f}-{hi:.1f}; "
                 f"its low end is {_fmt_gamma(ans['gamma_reaching_direct_range_low'], table)}.")
    lines += ["", f"Over the studied γ the model's ratio runs from {ans['ratio_range'][0]:.2f} to "
                  f"{ans['ratio_range'][1]:.2f}."]
    if figures:
        lines += [""] + [f"![{f}]({f})" for f in figures]
    return "\n".join(lines) + "\n"


def plot(table, png_strength, png_ratio):
    """Figures: UCS and UTS against gamma; the ratio against gamma and against coordination."""
    from ..reporting.figures import save_figure, plt

    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    ax.errorbar(table.gamma, table.ucs_mpa, yerr=table.ucs_std_mpa, marker="o", capsize=3, color="C0",
                label="UCS, uniaxial compression")
    ax.set_xlabel("interaction range γ [-]")
    ax.set_ylabel("UCS [MPa]", color="C0")
    ax2 = ax.twinx()
    ax2.errorbar(table.gamma, table.uts_mpa, yerr=table.uts_std_mpa, marker="s", capsize=3, color="C3",
                 label="UTS, direct tension")
    ax2.set_ylabel("UTS [MPa]", color="C3")
    ax.axhline(EXPERIMENT["ucs"] / 1e6, color="C0", ls=":", lw=1, label="experiment UCS 13.72 MPa")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="upper left")
    ax.set_title("Strength against the interaction range (mean ± std over seeds)", fontsize=9)
    ax.grid(alpha=0.3)
    save_figure(fig, png_strength)

    refs = references()
    lo, hi = 1.0 / DIRECT_TENSION_FRACTION[1], 1.0 / DIRECT_TENSION_FRACTION[0]
    fig, axes = plt.subplots(1, 2, figsize=(9.6, 4.2), sharey=True)
    for ax, x, xl in ((axes[0], table.gamma, "interaction range γ [-]"),
                      (axes[1], table.coordination, "bond coordination number (bonds per sphere) [-]")):
        ax.axhspan(lo, hi, color="0.85", label=f"concrete, direct tension 7-11 % of fc (ratio {lo:.1f}-{hi:.1f})")
        ax.axhline(refs["ec2_fctm"][1], color="k", ls="--", lw=1,
                   label=f"Eurocode 2 fctm (direct): ratio {refs['ec2_fctm'][1]:.2f}")
        ax.axhline(refs["aci_fr"][1], color="k", ls=":", lw=1,
                   label=f"ACI 318 fr (flexural, upper bound on ft): ratio {refs['aci_fr'][1]:.2f}")
        ax.errorbar(x, table.ratio, yerr=table.ratio_std, marker="o", capsize=3, color="C2", label="JCFPM, UCS/UTS")
        for g, xv, rv in zip(table.gamma, x, table.ratio):
            ax.annotate(f"γ {g:g}", (xv, rv), textcoords="offset points", xytext=(4, -10), fontsize=6)
        ax.set_xlabel(xl)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("UCS / UTS [-]")
    axes[0].legend(fontsize=6, loc="upper left")
    fig.suptitle("Compressive over tensile strength: JCFPM against concrete (fc = 13.72 MPa)", fontsize=9)
    save_figure(fig, png_ratio)


def premise_report(index, table_csv, report_md, summary_json, png_strength, png_ratio):
    """Everything the workflow's ``premise`` rule writes (each file atomically)."""
    from pathlib import Path

    df = collect(index)
    table = premise_table(df)
    if table.empty or table.ratio.isna().all():
        raise ValueError("premise study: no gamma has both a finished compression and a finished tension run")
    write_table(table, table_csv, "UCS and UTS against the interaction range", units=TABLE_UNITS)
    ans = answer(table)
    ans["runs"] = int(len(df))
    ans["wall_time_s"] = float(df.wall_time_s.sum())
    with atomic_path(summary_json) as tmp:
        Path(tmp).write_text(json.dumps(ans, indent=1))
    plot(table, png_strength, png_ratio)
    rel = [os.path.relpath(p, Path(report_md).parent) for p in (png_strength, png_ratio)]
    with atomic_path(report_md) as tmp:
        Path(tmp).write_text(report_text(table, ans, rel))
    return table, ans


# ----------------------------------------------------------------------------- workflow interface (jcfpm.studies)
STUDY = "premise"
SECTIONS = ("studies.premise",)  # the config entries it is built from


def _index(config):
    """The premise study's runs: path, seed, params of each (a shared run names the file that holds it)."""
    return run_index(runs_of(study_runs(config), STUDY), ("path", "seed", "params"))


run_requests = no_run_requests  # its runs are the studies section's
inputs, params = index_rule(_index)
in_all = in_every_all


def outputs(config):
    """The ``premise`` rule's files (none without a premise study)."""
    if not _index(config):
        return {}
    return dict(table="results/tables/premise.csv", report="results/premise/report.md",
                summary="results/premise/summary.json", strength="results/figures/premise_strength.png",
                ratio="results/figures/premise_ratio.png",
                pdfs=["results/figures/premise_strength.pdf", "results/figures/premise_ratio.pdf"])


def captions(config):
    return {}
