"""Confined compression study (thesis 6.2): the strength sigma_1 at the peak against the
confining pressure sigma_3, a Mohr-Coulomb fit, and the stress-strain curves per pressure.

Reads the ``confinement`` study's runs (scene ``confined``, :mod:`jcfpm.scenes.confined`:
``vary: {confining_pressure: [...]}``, several seeds) and writes a table, a short report, a
summary and two figures.

Fit: least squares over every run that passed its peak (status ``ok``: the stress fell below
``stop_fraction`` of the peak) of the Mohr-Coulomb criterion in principal stresses::

    sigma_1 = k sigma_3 + UCS_fit,    k = (1 + sin phi) / (1 - sin phi)
    phi = asin((k - 1) / (k + 1)),    c = UCS_fit / (2 sqrt k)        (tau = c + sigma tan phi)

with the standard errors of k and UCS_fit from the regression, carried to phi and c to first
order (their covariance included).  The slope between successive pressures (of the means) shows
how the envelope bends.  Reference: Richart, Brandtzaeg and Brown (1928), concrete cylinders under
fluid pressure: sigma_1 = f_c + 4.1 sigma_3 (k 4.1, phi 37.4 deg) over sigma_3 up to about the
compressive strength.

The runs also give the interior lateral stress (central-volume Love-Weber, ``lateral_stress``),
the lateral stress carried across the axial mid-planes (``lateral_stress_section``), Poisson's
ratio and the dilatancy onset at each pressure; the table reports them per pressure.
"""
from __future__ import annotations

import json
import math
import os

import numpy as np
import pandas as pd

from ..io import atomic_path, read_run
from ..reporting.tables import json_safe, plus_minus, sample_std, write_table
from .design import captions_of, in_every_all, index_rule, no_run_requests, run_index, runs_of, study_runs

#: Richart, Brandtzaeg & Brown (1928), Univ. Illinois Eng. Exp. Station Bulletin 185: the
#: strength of concrete under lateral fluid pressure, sigma_1 = f_c + 4.1 sigma_3
RICHART_K = 4.1
#: the study this module reads (config ``studies``)
STUDY = "confinement"


def friction_angle(k):
    """Mohr-Coulomb friction angle [deg] of the principal-stress slope ``k`` (>= 1)."""
    return math.degrees(math.asin((k - 1.0) / (k + 1.0)))


def axial_phase(history, attrs):
    """Mask of the axial-phase samples of a confined run (all samples of another scene)."""
    from ..scenes.confined import axial_start_step

    start = attrs.get("axial_start_step")
    if start is None:  # files written before the attribute: the same rule from its parts
        start = axial_start_step(int(attrs.get("hydrostatic_steps", 0)), int(attrs.get("record_every", 100)))
    return np.asarray(history["step"]) > int(start)


def axial_runs(index):
    """The runs of a study index, each read once (a file listed twice is read once): a list of
    ``(entry, attrs, history, ax, deviator)``, ``ax`` the axial-phase mask (:func:`axial_phase`) and
    ``deviator`` [Pa] on it (the stress, for a file without a deviator).  ``index``: dicts with
    ``path``, ``seed`` and ``params``."""
    out, seen = [], set()
    for r in index:
        if r["path"] in seen:
            continue
        seen.add(r["path"])
        run = read_run(r["path"])
        at, h = run["attrs"], run["history"]
        ax = axial_phase(h, at)
        out.append((r, at, h, ax, np.asarray(h["deviator"] if "deviator" in h else h["stress"])[ax]))
    return out


def collect(runs):
    """DataFrame of the study's runs: one row per run file (sigma3, seed, sigma1 at the peak [Pa],
    deviator, strain at peak, Poisson's ratio, dilatancy onset, interior and section lateral
    stress in the second half of the axial phase, status).  Poisson's ratio and the dilatancy
    onset are measured here from the axial phase of the history (:func:`axial_phase`, the
    definitions of :mod:`jcfpm.scenes.measure`, on the deviator), so they do not depend on the
    version of the scene that wrote the file.  ``runs``: :func:`axial_runs`."""
    from ..scenes.measure import dilatancy_onset, poisson_ratio

    rows = []
    for r, at, h, ax, dev in runs:
        get = lambda k: float(at.get(k, math.nan))  # noqa: E731
        eps = np.asarray(h["strain"])[ax]
        nu = poisson_ratio(eps, np.asarray(h["lateral_strain"])[ax], dev)
        dil = dilatancy_onset(np.asarray(h["volumetric_strain"])[ax], dev)[1]
        rows.append(dict(sigma3=float(r["params"].get("confining_pressure", at.get("confining_pressure", 0.0))),
                         seed=int(r["seed"]), sigma1=get("peak_stress"), deviator=get("deviator_peak"),
                         strain_at_peak=get("strain_at_peak"), young_modulus=get("young_modulus"),
                         poisson_ratio=nu, dilatancy_fraction=dil,
                         lateral_interior=get("lateral_stress_second_half"),
                         lateral_section=get("lateral_stress_section_second_half"),
                         lateral_interior_hydrostatic=get("lateral_stress_hydrostatic"),
                         status=str(at.get("status", "")), n_particles=int(at.get("n_particles", 0)),
                         wall_time_s=get("wall_time_s"), file=r["path"]))
    return pd.DataFrame(rows)


def pressure_table(df):
    """One row per sigma_3: sigma_1 at the peak (mean, std, min, max [MPa], runs that passed their
    peak / runs), deviator, strain at peak, Poisson's ratio, dilatancy onset (fraction of the peak;
    runs whose volume reversed before the peak), interior and section lateral stress over p, and
    the slope d sigma_1 / d sigma_3 from the previous pressure (of the means)."""
    rows = []
    for s3, d in df.groupby("sigma3"):
        ok = d[d.status == "ok"]
        use = ok if len(ok) else d
        dil = use.dilatancy_fraction.dropna()
        rows.append(dict(
            sigma3_mpa=s3 / 1e6, runs=len(d), passed_peak=len(ok),
            sigma1_mpa=use.sigma1.mean() / 1e6, sigma1_std_mpa=sample_std(use.sigma1, skipna=False) / 1e6,
            sigma1_min_mpa=use.sigma1.min() / 1e6, sigma1_max_mpa=use.sigma1.max() / 1e6,
            deviator_mpa=use.deviator.mean() / 1e6, strain_at_peak=use.strain_at_peak.mean(),
            young_modulus_gpa=use.young_modulus.mean() / 1e9,
            poisson_ratio=use.poisson_ratio.mean(), poisson_ratio_std=sample_std(use.poisson_ratio.dropna(), skipna=False),
            dilatancy_fraction=float(dil.mean()) if len(dil) else math.nan, dilatancy_runs=len(dil),
            lateral_interior_ratio=(use.lateral_interior.mean() / s3) if s3 > 0 else math.nan,
            lateral_section_ratio=(use.lateral_section.mean() / s3) if s3 > 0 else math.nan))
    t = pd.DataFrame(rows).sort_values("sigma3_mpa").reset_index(drop=True)
    if len(t):
        slope = np.diff(t.sigma1_mpa.to_numpy()) / np.diff(t.sigma3_mpa.to_numpy())
        t["slope_from_previous"] = np.concatenate([[math.nan], slope])
    return t


#: descriptions, and the units of the columns without a unit suffix, of :func:`pressure_table` (its CSV:
#: jcfpm.reporting.tables.write_table; the dilatancy columns: its COLUMN_UNITS)
TABLE_UNITS = {"sigma3": ("Pa", "confining pressure σ3"),
               "sigma1": ("Pa", "axial stress σ1 at the peak, mean over the runs that passed it"),
               "deviator": ("Pa", "deviator σ1 − σ3 at the peak"),
               "passed_peak": ("1", "runs that passed their peak"),
               "lateral_interior_ratio": ("1", "interior lateral stress over the confining pressure"),
               "lateral_section_ratio": ("1", "lateral stress on the mid-height section over the confining pressure"),
               "slope_from_previous": ("1", "d σ1 / d σ3 from the previous pressure (of the means)")}


def mohr_coulomb(df):
    """Least-squares fit of sigma_1 = k sigma_3 + UCS_fit over the runs that passed their peak:
    dict with k, UCS_fit [MPa], phi [deg], c [MPa], their standard errors, R^2, the number of runs
    and pressures, and k against Richart's 4.1."""
    ok = df[df.status == "ok"]
    x, y = ok.sigma3.to_numpy() / 1e6, ok.sigma1.to_numpy() / 1e6
    n, levels = len(x), len(np.unique(x))
    if levels < 2:
        raise ValueError(f"confinement study: {levels} pressure(s) with a run past its peak; a fit needs 2")
    a = np.stack([x, np.ones_like(x)], axis=1)
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    k, b = (float(v) for v in coef)
    res = y - a @ coef
    dof = n - 2
    cov = (float(res @ res) / dof) * np.linalg.inv(a.T @ a) if dof > 0 else np.full((2, 2), math.nan)
    sk, sb, skb = math.sqrt(cov[0, 0]), math.sqrt(cov[1, 1]), float(cov[0, 1])
    ss = float(np.sum((y - y.mean()) ** 2))
    phi = friction_angle(k) if k > 1.0 else math.nan
    c = b / (2.0 * math.sqrt(k)) if k > 0 else math.nan
    # first-order error propagation: d phi / dk = 1 / ((k + 1) sqrt k) [rad]; c = b / (2 sqrt k)
    s_phi = math.degrees(sk / ((k + 1.0) * math.sqrt(k))) if k > 1.0 else math.nan
    dc_db, dc_dk = 1.0 / (2.0 * math.sqrt(k)), -b / (4.0 * k ** 1.5)
    s_c = math.sqrt(max(dc_db ** 2 * sb ** 2 + dc_dk ** 2 * sk ** 2 + 2 * dc_db * dc_dk * skb, 0.0))
    return dict(k=k, k_se=sk, ucs_fit_mpa=b, ucs_fit_se_mpa=sb, phi_deg=phi, phi_se_deg=s_phi,
                cohesion_mpa=c, cohesion_se_mpa=s_c, r2=1.0 - float(res @ res) / ss if ss > 0 else math.nan,
                runs=n, pressures=levels, sigma3_max_mpa=float(x.max()),
                richart_k=RICHART_K, richart_phi_deg=friction_angle(RICHART_K), k_over_richart=k / RICHART_K)


def curves(runs):
    """Axial-phase curves per pressure: ``{sigma3 [Pa]: [dict(seed, axial, deviator [Pa], lateral,
    volumetric), ...]}`` (strains from the start of the axial phase, compression positive).
    ``runs``: :func:`axial_runs`."""
    out = {}
    for r, _at, h, ax, dev in runs:
        s3 = float(r["params"].get("confining_pressure", 0.0))
        out.setdefault(s3, []).append(dict(seed=int(r["seed"]), axial=np.asarray(h["strain"])[ax], deviator=dev,
                                           lateral=np.asarray(h["lateral_strain"])[ax],
                                           volumetric=np.asarray(h["volumetric_strain"])[ax]))
    return dict(sorted(out.items()))


def _num(v, digits):
    return "—" if not math.isfinite(v) else f"{v:.{digits}f}"


def report_text(table, fit, df, figures=()):
    """Markdown: the table per pressure, the fit, Richart's reference, the lateral-stress checks."""
    lines = ["# Confined compression: σ1 at the peak against the confining pressure σ3", "",
             f"Scene `confined` (lateral pressure on the re-found surface, hydrostatic ramp, then axial compression at "
             f"the strain rate); {len(df)} runs, {df.seed.nunique()} seed(s) per pressure, "
             f"{int(df.n_particles.median())} spheres (median). σ1 = platen stress at the peak (includes σ3); mean ± "
             "sample std over the runs that passed their peak (fall below `stop_fraction` of it).", "",
             "| σ3 [MPa] | σ1 at peak [MPa] | σ1 − σ3 [MPa] | strain at peak | ν (secant 10-50 %) | dilatancy onset "
             "[fraction of peak] | dσ1/dσ3 from previous | interior / section lateral stress over σ3 |",
             "|---|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        runs = f"{r.passed_peak}/{r.runs}" if r.passed_peak != r.runs else f"{r.runs}"
        dil = f"{_num(r.dilatancy_fraction, 2)} ({r.dilatancy_runs}/{r.runs})"
        lat = ("—" if not math.isfinite(r.lateral_interior_ratio)
               else f"{r.lateral_interior_ratio:.3f} / {r.lateral_section_ratio:.3f}")
        lines.append(f"| {r.sigma3_mpa:g} | {plus_minus(r.sigma1_mpa, r.sigma1_std_mpa, 2)} ({runs}) | {r.deviator_mpa:.2f} | "
                     f"{r.strain_at_peak:.5f} | {plus_minus(r.poisson_ratio, r.poisson_ratio_std, 3)} | {dil} | "
                     f"{_num(r.slope_from_previous, 2)} | {lat} |")
    lines += ["", "## Mohr-Coulomb fit", "",
              f"Least squares over {fit['runs']} runs at {fit['pressures']} pressures (σ3 up to "
              f"{fit['sigma3_max_mpa']:g} MPa): σ1 = k σ3 + UCS_fit, k = (1 + sin φ) / (1 − sin φ), c = UCS_fit / (2 √k).",
              "",
              "| quantity | JCFPM | concrete (Richart et al. 1928) |", "|---|---|---|",
              f"| k = dσ1/dσ3 [-] | {fit['k']:.2f} ± {fit['k_se']:.2f} | {RICHART_K} |",
              f"| friction angle φ [deg] | {fit['phi_deg']:.1f} ± {fit['phi_se_deg']:.1f} | {fit['richart_phi_deg']:.1f} |",
              f"| cohesion c [MPa] | {fit['cohesion_mpa']:.2f} ± {fit['cohesion_se_mpa']:.2f} | f_c / (2 √4.1) = 0.247 f_c |",
              f"| UCS_fit (intercept) [MPa] | {fit['ucs_fit_mpa']:.2f} ± {fit['ucs_fit_se_mpa']:.2f} | f_c |",
              f"| R² | {fit['r2']:.4f} | |", "",
              f"k = {fit['k']:.2f} ± {fit['k_se']:.2f} (standard error of the regression) is {fit['k_over_richart']:.2f} "
              "times Richart's 4.1."]
    sl = table.slope_from_previous.to_numpy()
    if len(table) > 2 and np.isfinite(sl[1:]).all():
        t = table.sigma3_mpa.to_numpy()
        lines[-1] += (f" The slope between successive pressures runs from {sl[1]:.2f} ({t[0]:g}-{t[1]:g} MPa) to "
                      f"{sl[-1]:.2f} ({t[-2]:g}-{t[-1]:g} MPa): " + ("the envelope bends down." if sl[-1] < sl[1]
                                                                    else "the envelope does not bend down."))
    lines.append("")
    if (table.passed_peak < table.runs).any():
        lines += ["Runs that stopped at `max_strain` or `max_steps` before their stress fell past the peak are left "
                  "out of the means and the fit (their σ1 is a lower bound).", ""]
    lines += ["Interior lateral stress: the central-volume Love-Weber radial stress (`history/lateral_stress`) averaged "
              "over the second half of the axial phase; section: the lateral force carried across the two axial "
              "mid-planes over their area (`history/lateral_stress_section`, σ3 at equilibrium). docs/confinement.md "
              "explains why the two differ.", ""]
    if figures:
        lines += [f"![{f}]({f})" for f in figures]
    return "\n".join(lines) + "\n"


def plot_envelope(df, table, fit, png):
    """σ1 at the peak against σ3: every run, the means ± std, the fit and Richart's line; and the
    Mohr circles of the mean peaks with the fitted envelope tau = c + sigma tan phi."""
    from ..reporting.figures import save_figure, plt

    ok = df[df.status == "ok"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10.4, 4.4))
    ax.plot(ok.sigma3 / 1e6, ok.sigma1 / 1e6, "o", ms=4, color="0.6", mfc="none", label="runs (one per seed)")
    ax.errorbar(table.sigma3_mpa, table.sigma1_mpa, yerr=table.sigma1_std_mpa.fillna(0), fmt="s", color="C0",
                capsize=3, label="mean ± std over seeds")
    x = np.linspace(0.0, float(table.sigma3_mpa.max()) * 1.05, 50)
    ax.plot(x, fit["k"] * x + fit["ucs_fit_mpa"], "C0-",
            label=f"fit σ1 = {fit['k']:.2f} σ3 + {fit['ucs_fit_mpa']:.2f} MPa (φ {fit['phi_deg']:.1f}°, "
                  f"c {fit['cohesion_mpa']:.2f} MPa)")
    zero = table[table.sigma3_mpa == 0.0]
    fc, fc_label = ((float(zero.sigma1_mpa.iloc[0]), "f_c = JCFPM UCS at σ3 = 0") if len(zero)
                    else (fit["ucs_fit_mpa"], "f_c = fit intercept"))
    ax.plot(x, RICHART_K * x + fc, "k--", lw=1, label=f"concrete, Richart et al. 1928: σ1 = f_c + 4.1 σ3 ({fc_label})")
    ax.set_xlabel("confining pressure σ3 [MPa]")
    ax.set_ylabel("axial stress at the peak σ1 [MPa]")
    ax.set_title("Strength under confinement", fontsize=9)
    ax.set_xlim(left=-0.02 * float(x[-1]))
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    th = np.linspace(0.0, math.pi, 100)
    for r, col in zip(table.itertuples(), _colours(len(table))):
        cen, rad = 0.5 * (r.sigma1_mpa + r.sigma3_mpa), 0.5 * (r.sigma1_mpa - r.sigma3_mpa)
        ax2.plot(cen + rad * np.cos(th), rad * np.sin(th), color=col, label=f"σ3 = {r.sigma3_mpa:g} MPa")
    smax = float(table.sigma1_mpa.max()) * 1.05
    s = np.linspace(0.0, smax, 50)
    phi = math.radians(fit["phi_deg"])
    ax2.plot(s, fit["cohesion_mpa"] + s * math.tan(phi), "C0-", label="fitted envelope τ = c + σ tan φ")
    ax2.set_xlabel("normal stress σ [MPa]")
    ax2.set_ylabel("shear stress τ [MPa]")
    ax2.set_title("Mohr circles at the mean peak", fontsize=9)
    ax2.set_xlim(0, smax)
    ax2.set_ylim(0, 0.75 * float((table.sigma1_mpa - table.sigma3_mpa).max()))
    ax2.set_aspect("equal", adjustable="box")
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=6, loc="upper left")
    fig.suptitle("JCFPM confined compression: peak strength against confining pressure (compression positive)",
                 fontsize=9)
    fig.tight_layout()
    save_figure(fig, png)


def _colours(n):
    from ..reporting.figures import sequential_colours

    return sequential_colours(n)


def plot_curves(groups, png):
    """Deviator σ1 − σ3 against axial strain (right) and lateral strain (left, negative: the
    specimen bulges), and volumetric strain against axial strain, one colour per pressure, one
    line per seed."""
    from ..reporting.figures import save_figure, plt

    from matplotlib.ticker import MaxNLocator

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11.6, 4.6))
    top = 0.0
    for (s3, runs), col in zip(groups.items(), _colours(len(groups))):
        for i, c in enumerate(runs):
            lab = f"σ3 = {s3 / 1e6:g} MPa" + (f" ({len(runs)} seeds)" if len(runs) > 1 else "") if i == 0 else None
            ax.plot(c["axial"], c["deviator"] / 1e6, color=col, lw=1, label=lab)
            ax.plot(c["lateral"], c["deviator"] / 1e6, color=col, lw=1, ls="--")
            ax2.plot(c["axial"], c["volumetric"], color=col, lw=1, label=lab)
            top = max(top, float(np.max(c["volumetric"])) if len(c["volumetric"]) else 0.0)
    ax.axvline(0.0, color="k", lw=0.6)
    ax.xaxis.set_major_locator(MaxNLocator(7))
    ax.set_xlabel("lateral strain (dashed; < 0: bulging)  |  axial strain (solid)  [-]")
    ax.set_ylabel("deviator stress σ1 − σ3 [MPa]")
    ax.set_title("Deviator against axial and lateral strain (mid-height gauge)", fontsize=9)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    ax2.axhline(0.0, color="k", lw=0.6)
    ax2.set_xlabel("axial strain [-]")
    ax2.set_ylabel("volumetric strain [-]")
    ax2.set_title("Volumetric strain ε_ax + 2 ε_lat (compaction > 0), then dilatancy", fontsize=9)
    if top > 0:
        ax2.set_ylim(-6.0 * top, 1.3 * top)  # the turn, not the whole post-peak dilation
    ax2.set_xlim(left=0)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=7, loc="lower left")
    fig.suptitle("JCFPM confined compression: strains from the start of the axial phase, compression positive",
                 fontsize=9)
    fig.tight_layout()
    save_figure(fig, png)


def confinement_report(index, table_csv, table_md, report_md, summary_json, png_envelope, png_curves):
    """Everything the workflow's ``confinement_report`` rule writes (each file atomically)."""
    from pathlib import Path

    runs = axial_runs(index)  # every run file read once for the table and the curves
    df = collect(runs)
    table = pressure_table(df)
    fit = mohr_coulomb(df)
    md = write_table(table, table_csv, "Confined compression: per confining pressure", ".4g", units=TABLE_UNITS)
    with atomic_path(table_md) as tmp:
        Path(tmp).write_text(md + "\n")
    summary = dict(fit=json_safe(fit), pressures=[json_safe(r) for r in table.to_dict("records")],
                   runs=int(len(df)), wall_time_s=float(df.wall_time_s.sum()),
                   statuses=df.status.value_counts().to_dict())
    with atomic_path(summary_json) as tmp:
        Path(tmp).write_text(json.dumps(summary, indent=1))
    plot_envelope(df, table, fit, png_envelope)
    plot_curves(curves(runs), png_curves)
    rel = [os.path.relpath(p, Path(report_md).parent) for p in (png_envelope, png_curves)]
    with atomic_path(report_md) as tmp:
        Path(tmp).write_text(report_text(table, fit, df, rel))
    return table, fit


# ----------------------------------------------------------------------------- workflow interface (jcfpm.studies)
SECTIONS = ("studies.confinement",)  # the config entries it is built from
CAPTIONS = {"table": "confinement_table", "envelope": "confinement_envelope", "curves": "confinement_curves"}


def _index(config):
    """The confinement study's runs: study, path, seed, params of each."""
    return run_index(runs_of(study_runs(config), STUDY))


run_requests = no_run_requests  # its runs are the studies section's
inputs, params = index_rule(_index)
in_all = in_every_all


def outputs(config):
    """The files of ``confinement_report`` (none without a confinement study)."""
    if not _index(config):
        return {}
    return dict(table="results/tables/confinement.csv", table_md="results/tables/confinement.md",
                report="results/confinement/report.md", summary="results/confinement/summary.json",
                envelope="results/figures/confinement_envelope.png", curves="results/figures/confinement_curves.png",
                pdfs=["results/figures/confinement_envelope.pdf", "results/figures/confinement_curves.pdf"])


def captions(config):
    return captions_of(outputs(config), CAPTIONS, "Confinement")
