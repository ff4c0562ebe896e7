"""Splitting (Brazilian) strength against the direct tensile strength and the UCS.

Reads the ``splitting`` study's runs (``vary: {scene: [tension, brazilian]}`` on the calibration
case's packings, several seeds: :mod:`jcfpm.scenes.brazilian`, :mod:`jcfpm.scenes.tension`) and
the ``calibration`` study's uniaxial runs on the same packings, and writes a table, a report, a
summary and a figure.

Per seed (the three tests of a seed share its packing): the splitting strength
f_sp = 2 P / (pi L D) at the peak load, the direct tensile strength UTS and the UCS; the ratios
f_sp / UTS and UCS / f_sp; their means over seeds (ratio of the means, and the sample std of the
per-seed ratios).

References set beside the model:

- Eurocode 2 (EN 1992-1-1, 3.1.2(8)): the axial tensile strength is 0.9 times the splitting
  strength, f_ct = 0.9 f_ct,sp, so f_sp / UTS = 1 / 0.9 = 1.11;
- Eurocode 2 (Table 3.1): f_ctm = 0.30 f_ck^(2/3) [MPa], so f_ct,sp = f_ctm / 0.9 at the model's
  UCS, and the ratio UCS / f_ct,sp it implies;
- the acceptance band set for the model: f_sp between 0.6 and 1.6 times the direct-tension UTS.
"""
from __future__ import annotations

import json
import math
import os

import numpy as np
import pandas as pd

from ..io import FINISHED, atomic_path, read_run
from ..reporting.results import study_run_attrs
from ..reporting.tables import json_safe, plus_minus, sample_std, write_table
from ..reporting.thesis import CONCRETE_TENSION
from .design import captions_of, in_every_all, index_rule, no_run_requests, run_index, runs_of, study_runs

#: the studies this module reads (config ``studies``)
STUDY = "splitting"
CALIBRATION = "calibration"
#: Eurocode 2, 3.1.2(8): f_ct = 0.9 f_ct,sp
EC2_DIRECT_OVER_SPLITTING = 0.9
#: the acceptance band for f_sp / UTS
ACCEPT_BAND = (0.6, 1.6)


def collect(index):
    """DataFrame of the runs: study, scene, seed, peak stress [Pa] (UCS, UTS or f_sp), strain at peak,
    bearing strip width b/D, status, wall time.  ``index``: dicts with ``study``, ``path``, ``seed``,
    ``params``; a file listed by two studies appears once per study."""
    rows = []
    for r, at in study_run_attrs(index):
        rows.append(dict(study=r["study"], scene=str(at.get("scene", r["params"].get("scene", "uniaxial"))),
                         seed=int(r["seed"]), peak_stress=float(at.get("peak_stress", math.nan)),
                         strain_at_peak=float(at.get("strain_at_peak", math.nan)),
                         bearing_width=float(at.get("bearing_width", math.nan)), status=str(at.get("status", "")),
                         wall_time_s=float(at.get("wall_time_s", math.nan)), file=r["path"]))
    return pd.DataFrame(rows)


def seed_table(df):
    """One row per seed with a finished splitting and tension run: f_sp, UTS, UCS [MPa] (NaN without
    the calibration run of that seed) and the ratios."""
    ok = df[df.status.isin(FINISHED)]
    by = {s: ok[ok.scene == s].drop_duplicates("seed").set_index("seed").peak_stress
          for s in ("brazilian", "tension", "uniaxial")}
    rows = []
    for seed in sorted(set(by["brazilian"].index) & set(by["tension"].index)):
        fsp, uts = by["brazilian"][seed], by["tension"][seed]
        ucs = by["uniaxial"].get(seed, math.nan)
        rows.append(dict(seed=seed, f_sp_mpa=fsp / 1e6, uts_mpa=uts / 1e6, ucs_mpa=ucs / 1e6,
                         f_sp_over_uts=fsp / uts, ucs_over_f_sp=ucs / fsp, ucs_over_uts=ucs / uts))
    return pd.DataFrame(rows)


#: descriptions, and the units of the columns without a unit suffix, of :func:`seed_table` (its CSV:
#: jcfpm.reporting.tables.write_table)
TABLE_UNITS = {"f_sp": ("Pa", "splitting tensile strength f_sp = 2P / (π L D) at the peak load"),
               "f_sp_over_uts": ("1", "f_sp / UTS"), "ucs_over_f_sp": ("1", "UCS / f_sp"),
               "ucs_over_uts": ("1", "UCS / UTS")}


def answer(table):
    """Means over seeds (ratios of means; std of the per-seed ratios) and the references at the
    model's UCS."""
    if table.empty:
        raise ValueError("splitting study: no seed has both a finished splitting and a finished tension run")
    fsp, uts, ucs = table.f_sp_mpa.mean(), table.uts_mpa.mean(), table.ucs_mpa.mean()
    out = dict(seeds=int(len(table)), f_sp_mpa=fsp, f_sp_std_mpa=sample_std(table.f_sp_mpa), uts_mpa=uts,
               uts_std_mpa=sample_std(table.uts_mpa), ucs_mpa=ucs, ucs_std_mpa=sample_std(table.ucs_mpa),
               f_sp_over_uts=fsp / uts, f_sp_over_uts_std=sample_std(table.f_sp_over_uts),
               ucs_over_f_sp=ucs / fsp if math.isfinite(ucs) else math.nan,
               ucs_over_f_sp_std=sample_std(table.ucs_over_f_sp), ucs_over_uts=ucs / uts if math.isfinite(ucs) else math.nan,
               ec2_f_sp_over_uts=1.0 / EC2_DIRECT_OVER_SPLITTING, accept_band=list(ACCEPT_BAND))
    out["within_accept_band"] = bool(ACCEPT_BAND[0] <= out["f_sp_over_uts"] <= ACCEPT_BAND[1])
    if math.isfinite(ucs):
        fctm = CONCRETE_TENSION["ec2_fctm"]["formula"](ucs)
        out["ec2_at_model_ucs"] = dict(f_ctm_mpa=fctm, f_ct_sp_mpa=fctm / EC2_DIRECT_OVER_SPLITTING,
                                       ucs_over_f_ct_sp=ucs / (fctm / EC2_DIRECT_OVER_SPLITTING),
                                       ucs_over_f_ctm=ucs / fctm)
    return out


def report_text(table, ans, bearing, figures=()):
    lines = ["# Splitting strength against direct tension and the UCS", "",
             "Brazilian test (ASTM C496: the cylinder on its side between rigid platens with bearing strips, "
             f"b/D = {bearing:.3g}; f_sp = 2P/(π L D) at the peak load), direct tension and uniaxial compression "
             "of the same packings (a seed's three tests share its packing); thesis Table 4.4 parameters.", "",
             "| seed | f_sp [MPa] | UTS [MPa] | UCS [MPa] | f_sp / UTS | UCS / f_sp | UCS / UTS |",
             "|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.seed} | {r.f_sp_mpa:.3f} | {r.uts_mpa:.3f} | {r.ucs_mpa:.2f} | {r.f_sp_over_uts:.3f} | "
                     f"{r.ucs_over_f_sp:.2f} | {r.ucs_over_uts:.2f} |")
    lines.append(f"| mean | {plus_minus(ans['f_sp_mpa'], ans['f_sp_std_mpa'], 3)} | {plus_minus(ans['uts_mpa'], ans['uts_std_mpa'], 3)} | "
                 f"{plus_minus(ans['ucs_mpa'], ans['ucs_std_mpa'], 2)} | {plus_minus(ans['f_sp_over_uts'], ans['f_sp_over_uts_std'], 3)} | "
                 f"{plus_minus(ans['ucs_over_f_sp'], ans['ucs_over_f_sp_std'], 2)} | {ans['ucs_over_uts']:.2f} |")
    lo, hi = ans["accept_band"]
    lines += ["", "Means: ratios of the seed means ± sample std of the per-seed ratios.", "",
              f"- f_sp / UTS = {ans['f_sp_over_uts']:.3f}; Eurocode 2 (3.1.2(8), f_ct = 0.9 f_ct,sp): "
              f"{ans['ec2_f_sp_over_uts']:.3f}; acceptance band {lo}-{hi}: "
              + ("inside." if ans["within_accept_band"] else "outside.")]
    ec2 = ans.get("ec2_at_model_ucs")
    if ec2:
        lines.append(f"- Eurocode 2 at the model's UCS ({ans['ucs_mpa']:.2f} MPa): f_ctm = 0.30 f_ck^(2/3) = "
                     f"{ec2['f_ctm_mpa']:.2f} MPa, f_ct,sp = f_ctm / 0.9 = {ec2['f_ct_sp_mpa']:.2f} MPa: UCS / f_ct,sp "
                     f"{ec2['ucs_over_f_ct_sp']:.2f} against the model's {ans['ucs_over_f_sp']:.2f}.")
    if figures:
        lines += [""] + [f"![{f}]({f})" for f in figures]
    return "\n".join(lines) + "\n"


def plot(table, ans, index, png):
    """Left: the splitting and direct-tension curves of every seed (stress against strain: platen
    closure / D for the splitting test, axial strain for tension).  Right: f_sp / UTS per seed with
    Eurocode 2's 1/0.9 and the acceptance band."""
    from ..reporting.figures import save_figure, plt

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10.4, 4.2), gridspec_kw=dict(width_ratios=(1.6, 1.0)))
    labels = {"brazilian": ("C0", "splitting: σ_sp = 2P/(π L D) against closure / D"),
              "tension": ("C3", "direct tension: σ against axial strain")}
    done, seen = set(), set()
    for r in index:
        if r["study"] != STUDY or r["path"] in seen:
            continue
        seen.add(r["path"])
        run = read_run(r["path"])
        sc = str(run["attrs"].get("scene", ""))
        if sc not in labels:
            continue
        col, lab = labels[sc]
        ax.plot(run["history"]["strain"], np.asarray(run["history"]["stress"]) / 1e6, color=col, lw=1,
                label=None if sc in done else lab)
        done.add(sc)
    ax.set_xlabel("strain [-] (splitting: platen closure / D)")
    ax.set_ylabel("tensile stress [MPa]")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("Splitting and direct tension, one line per seed", fontsize=9)
    lo, hi = ans["accept_band"]
    ax2.axhspan(lo, hi, color="0.9", label=f"acceptance band {lo}-{hi}")
    ax2.axhline(ans["ec2_f_sp_over_uts"], color="k", ls="--", lw=1, label="Eurocode 2: f_ct = 0.9 f_ct,sp (1.11)")
    ax2.plot(table.seed, table.f_sp_over_uts, "o", color="C0", label="JCFPM, per seed")
    ax2.axhline(ans["f_sp_over_uts"], color="C0", lw=1, label=f"JCFPM, ratio of the means ({ans['f_sp_over_uts']:.2f})")
    ax2.set_xlabel("packing seed")
    ax2.set_xticks(list(table.seed))
    ax2.set_ylabel("f_sp / UTS [-]")
    ax2.set_ylim(0, max(hi * 1.1, float(table.f_sp_over_uts.max()) * 1.1))
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=6.5, loc="lower right")
    ax2.set_title("Splitting over direct tensile strength", fontsize=9)
    fig.suptitle("JCFPM: Brazilian splitting strength against the direct tensile strength (calibration case)",
                 fontsize=9)
    fig.tight_layout()
    save_figure(fig, png)


def splitting_report(index, table_csv, report_md, summary_json, png):
    """Everything the workflow's ``splitting_report`` rule writes (each file atomically)."""
    from pathlib import Path

    df = collect(index)
    table = seed_table(df)
    ans = answer(table)
    bearing = df[df.scene == "brazilian"].bearing_width.dropna()
    ans["bearing_width"] = float(bearing.iloc[0]) if len(bearing) else math.nan
    ans["runs"] = int(len(df.drop_duplicates("file")))
    ans["wall_time_s"] = float(df.drop_duplicates("file").wall_time_s.sum())
    write_table(table, table_csv, "Splitting strength, direct tension and UCS per seed", units=TABLE_UNITS)
    with atomic_path(summary_json) as tmp:
        Path(tmp).write_text(json.dumps(json_safe(dict(ans, per_seed=table.to_dict("records"))), indent=1))
    plot(table, ans, index, png)
    rel = [os.path.relpath(png, Path(report_md).parent)]
    with atomic_path(report_md) as tmp:
        Path(tmp).write_text(report_text(table, ans, ans["bearing_width"], rel))
    return table, ans


# ----------------------------------------------------------------------------- workflow interface (jcfpm.studies)
SECTIONS = ("studies.splitting",)  # the config entries it is built from
CAPTIONS = {"table": "splitting_table", "figure": "splitting"}


def _index(config):
    """The splitting study's runs (tension, brazilian) and the calibration case's (the UCS of the same
    packings): study, path, seed, params of each."""
    return run_index(runs_of(study_runs(config), STUDY, CALIBRATION))


run_requests = no_run_requests  # its runs are the studies section's
inputs, params = index_rule(_index)
in_all = in_every_all


def outputs(config):
    """The files of ``splitting_report`` (none without a splitting study)."""
    if not runs_of(study_runs(config), STUDY):
        return {}
    return dict(table="results/tables/splitting.csv", report="results/splitting/report.md",
                summary="results/splitting/summary.json", figure="results/figures/splitting.png",
                pdf="results/figures/splitting.pdf")


def captions(config):
    return captions_of(outputs(config), CAPTIONS, "Splitting")
