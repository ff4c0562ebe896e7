"""The specimen's Poisson's ratio and dilatancy onset against the particle stiffness ratio
nu = ks/kn (thesis 6.2): how does the particle nu map to the specimen's?

Reads the uniaxial runs of the ``poisson`` study (``vary: {poisson: [...]}``, several seeds) and
of the ``calibration`` study (the calibration case, Table 4.4: nu = 0.15), whose run files carry
the specimen's ``poisson_ratio`` (secant -d eps_lat / d eps_axial between 10 % and 50 % of the
peak, mid-height gauge; ``poisson_ratio_full``: the whole height) and ``dilatancy_fraction``
(the stress at which the volumetric strain reverses, over the peak; NaN when the volume still
shrinks at the peak) (:mod:`jcfpm.scenes.measure`).

References set beside the model:

- the uniform-strain (Voigt) estimate of an isotropic contact network with normal and shear
  stiffness kn, ks = alpha kn: every contact follows the mean strain, so
  sigma = (N l^2 / V) <kn (n.eps.n) n n + ks (eps.n - (n.eps.n) n) n>, and with the isotropic
  averages <n_i n_j n_k n_l> = (d_ij d_kl + d_ik d_jl + d_il d_jk) / 15 the Lame constants are
  lambda ~ (kn - ks) / 15, mu ~ (2 kn + 3 ks) / 30, so nu = lambda / (2 (lambda + mu)) =
  (1 - alpha) / (4 + alpha); a bound the real network, which relaxes away from the mean strain,
  need not follow;
- concrete: nu = 0.2 (Eurocode 2, EN 1992-1-1 3.1.3, uncracked), commonly 0.15-0.22; the
  volume reverses (onset of unstable cracking, dilatancy) at about 0.75-0.9 of the peak.

Mapping: least-squares line nu_specimen = a + b nu_particle over the runs, and the ratio to the
Voigt estimate per particle nu.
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
from .design import captions_of, in_every_all, index_rule, no_run_requests, run_index, runs_of, study_runs

#: the studies this module reads (config ``studies``)
STUDY = "poisson"
CALIBRATION = "calibration"
#: concrete: Eurocode 2 (EN 1992-1-1, 3.1.3(4)) Poisson's ratio of uncracked concrete, and the common range
CONCRETE_NU = 0.2
CONCRETE_NU_RANGE = (0.15, 0.22)
#: concrete: stress at the reversal of the volumetric strain over the peak (onset of dilatancy)
CONCRETE_DILATANCY = (0.75, 0.9)


def voigt_nu(alpha):
    """Uniform-strain estimate of the specimen's Poisson's ratio for ks/kn = ``alpha`` (module doc)."""
    alpha = np.asarray(alpha, float)
    return (1.0 - alpha) / (4.0 + alpha)


def collect(index):
    """DataFrame of the runs: study, particle nu, seed, specimen nu (band, full height), dilatancy
    onset (stress [Pa], fraction), UCS [Pa], E [Pa], status.  ``index``: dicts with ``study``,
    ``path``, ``seed``, ``params``; a file listed by both studies appears once per study."""
    rows = []
    for r, at in study_run_attrs(index):
        get = lambda k: float(at.get(k, math.nan))  # noqa: E731
        rows.append(dict(study=r["study"], particle_nu=float(r["params"].get("poisson", at.get("poisson"))),
                         seed=int(r["seed"]), specimen_nu=get("poisson_ratio"),
                         specimen_nu_full=get("poisson_ratio_full"), dilatancy_stress=get("dilatancy_stress"),
                         dilatancy_fraction=get("dilatancy_fraction"), ucs=get("peak_stress"),
                         young_modulus=get("young_modulus"), strain_at_peak=get("strain_at_peak"),
                         status=str(at.get("status", "")), wall_time_s=get("wall_time_s"), file=r["path"]))
    return pd.DataFrame(rows)


def nu_table(df):
    """One row per particle nu (the ``poisson`` study; the calibration case where the study has no
    runs): specimen nu (band and full height: mean, std), the Voigt estimate and the ratio to it,
    dilatancy onset (mean fraction, std, runs that reversed before the peak / runs), UCS, E."""
    d = df[df.status.isin(FINISHED) & (df.study == (STUDY if (df.study == STUDY).any() else CALIBRATION))]
    rows = []
    for nu, g in d.groupby("particle_nu"):
        dil = g.dilatancy_fraction.dropna()
        v = float(voigt_nu(nu))
        rows.append(dict(particle_nu=nu, runs=len(g), specimen_nu=g.specimen_nu.mean(),
                         specimen_nu_std=sample_std(g.specimen_nu), specimen_nu_full=g.specimen_nu_full.mean(),
                         voigt_nu=v, specimen_over_voigt=g.specimen_nu.mean() / v,
                         dilatancy_fraction=float(dil.mean()) if len(dil) else math.nan,
                         dilatancy_fraction_std=sample_std(dil), dilatancy_runs=len(dil),
                         ucs_mpa=g.ucs.mean() / 1e6, young_modulus_gpa=g.young_modulus.mean() / 1e9))
    return pd.DataFrame(rows).sort_values("particle_nu").reset_index(drop=True)


#: descriptions, and the units of the columns without a unit suffix, of :func:`nu_table` (its CSV:
#: jcfpm.reporting.tables.write_table; the dilatancy columns: its COLUMN_UNITS)
TABLE_UNITS = {"particle_nu": ("1", "particle ν = ks/kn (the parameter poisson)"),
               "specimen_nu": ("1", "specimen's Poisson's ratio, mid-height gauge, 10 % to 50 % of the peak (mean)"),
               "specimen_nu_std": ("1", "sample standard deviation of the specimen's ν"),
               "specimen_nu_full": ("1", "specimen's Poisson's ratio, whole-height gauge (mean)"),
               "voigt_nu": ("1", "uniform-strain estimate (1 − α) / (4 + α), α the particle ν"),
               "specimen_over_voigt": ("1", "specimen ν over the uniform-strain estimate")}


def mapping(df):
    """Line nu_specimen = a + b nu_particle over the ``poisson`` study's finished runs (least squares),
    with the standard error of b; the calibration case's nu and dilatancy onset."""
    d = df[df.status.isin(FINISHED) & (df.study == STUDY)].dropna(subset=["specimen_nu"])
    out = dict(runs=int(len(d)))
    if d.particle_nu.nunique() >= 2:
        x, y = d.particle_nu.to_numpy(), d.specimen_nu.to_numpy()
        a = np.stack([x, np.ones_like(x)], axis=1)
        coef, *_ = np.linalg.lstsq(a, y, rcond=None)
        res = y - a @ coef
        dof = len(x) - 2
        se = math.sqrt(float(res @ res) / dof * np.linalg.inv(a.T @ a)[0, 0]) if dof > 0 else math.nan
        out.update(slope=float(coef[0]), slope_se=se, intercept=float(coef[1]),
                   nu_range=[float(y.min()), float(y.max())])
        # particle nu that gives concrete's 0.2 on the line (None outside the studied range)
        if coef[0] != 0:
            x20 = (CONCRETE_NU - coef[1]) / coef[0]
            out["particle_nu_for_concrete"] = float(x20) if x.min() <= x20 <= x.max() else None
    cal = df[df.status.isin(FINISHED) & (df.study == CALIBRATION)]
    if len(cal):
        dil = cal.dilatancy_fraction.dropna()
        out["calibration"] = dict(runs=int(len(cal)), particle_nu=float(cal.particle_nu.iloc[0]),
                                  specimen_nu=float(cal.specimen_nu.mean()), specimen_nu_std=sample_std(cal.specimen_nu),
                                  specimen_nu_full=float(cal.specimen_nu_full.mean()),
                                  dilatancy_fraction=float(dil.mean()) if len(dil) else None,
                                  dilatancy_fraction_std=sample_std(dil), dilatancy_runs=int(len(dil)),
                                  ucs_mpa=float(cal.ucs.mean() / 1e6))
    return out


def report_text(table, mp, figures=()):
    lines = ["# Poisson's ratio and dilatancy onset against the particle stiffness ratio ν = ks/kn", "",
             "Uniaxial compression, Table 4.4 parameters except ν; the specimen's ν is the secant −Δε_lat/Δε_axial "
             "between 10 % and 50 % of the peak at the mid-height gauge (whole-height gauge in brackets); dilatancy "
             "onset = stress at the reversal of the volumetric strain ε_ax + 2 ε_lat, over the peak (runs that "
             "reversed before the peak / runs). Mean ± sample std over seeds.", "",
             "| particle ν = ks/kn | specimen ν | uniform-strain estimate (1−α)/(4+α) | specimen / estimate | "
             "dilatancy onset [fraction of peak] | UCS [MPa] | E [GPa] |", "|---|---|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.particle_nu:g} | {plus_minus(r.specimen_nu, r.specimen_nu_std, 3)} ({r.specimen_nu_full:.3f}) | "
                     f"{r.voigt_nu:.3f} | {r.specimen_over_voigt:.2f} | "
                     f"{plus_minus(r.dilatancy_fraction, r.dilatancy_fraction_std, 2)} ({r.dilatancy_runs}/{r.runs}) | "
                     f"{r.ucs_mpa:.2f} | {r.young_modulus_gpa:.2f} |")
    lines.append("")
    if "slope" in mp:
        p20 = mp.get("particle_nu_for_concrete")
        sign = "−" if mp["slope"] < 0 else "+"
        lines += [f"Mapping (least squares over {mp['runs']} runs): specimen ν = {mp['intercept']:.3f} {sign} "
                  f"{abs(mp['slope']):.3f} (± {mp['slope_se']:.3f}) × particle ν; over the studied range the specimen's ν "
                  f"runs from {mp['nu_range'][0]:.3f} to {mp['nu_range'][1]:.3f}. Concrete's ν = {CONCRETE_NU} "
                  "(Eurocode 2, uncracked; commonly 0.15-0.22) is "
                  + (f"reached at particle ν ≈ {p20:.2f}." if p20 is not None else "not reached on the line within the "
                     "studied particle ν."), ""]
    cal = mp.get("calibration")
    if cal:
        dil = ("no reversal before the peak" if cal["dilatancy_fraction"] is None
               else f"{plus_minus(cal['dilatancy_fraction'], cal['dilatancy_fraction_std'], 2)} of the peak "
                    f"({cal['dilatancy_runs']}/{cal['runs']} runs reversed before it)")
        lines += [f"Calibration case (particle ν {cal['particle_nu']:g}, {cal['runs']} seeds, UCS {cal['ucs_mpa']:.2f} "
                  f"MPa): specimen ν {plus_minus(cal['specimen_nu'], cal['specimen_nu_std'], 3)} (whole height "
                  f"{cal['specimen_nu_full']:.3f}); dilatancy onset {dil}; concrete: "
                  f"{CONCRETE_DILATANCY[0]}-{CONCRETE_DILATANCY[1]}.", ""]
    if figures:
        lines += [f"![{f}]({f})" for f in figures]
    return "\n".join(lines) + "\n"


def plot(table, df, png_nu, png_volumetric, index):
    """Figures: specimen ν and dilatancy onset against the particle ν (with the references); axial
    stress over the peak against the volumetric strain, one line per run."""
    from ..reporting.figures import save_figure, plt, sequential_colours

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10.0, 4.2))
    d = df[df.status.isin(FINISHED) & (df.study == STUDY)]
    ax.axhspan(*CONCRETE_NU_RANGE, color="0.88", label="concrete, commonly 0.15-0.22")
    ax.axhline(CONCRETE_NU, color="k", ls=":", lw=1, label="concrete, Eurocode 2: 0.2")
    x = np.linspace(0.0, max(0.35, float(table.particle_nu.max()) * 1.1), 50)
    ax.plot(x, voigt_nu(x), "k--", lw=1, label="uniform-strain estimate (1 − α) / (4 + α)")
    ax.plot(d.particle_nu, d.specimen_nu, "o", ms=4, color="0.6", mfc="none", label="runs (one per seed)")
    ax.errorbar(table.particle_nu, table.specimen_nu, yerr=table.specimen_nu_std.fillna(0), fmt="s-", color="C0",
                capsize=3, label="specimen ν, mid-height gauge (mean ± std)")
    ax.plot(table.particle_nu, table.specimen_nu_full, "^:", color="C1", label="specimen ν, whole-height gauge (mean)")
    ax.set_xlabel("particle stiffness ratio α = ν = ks/kn [-]")
    ax.set_ylabel("specimen Poisson's ratio [-]")
    ax.set_xlim(left=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=6.5, loc="upper right")
    ax.set_title("Specimen ν: secant −Δε_lat/Δε_axial, 10-50 % of the peak", fontsize=9)
    ax2.axhspan(*CONCRETE_DILATANCY, color="0.88", label="concrete: 0.75-0.9 of the peak")
    ax2.plot(d.particle_nu, d.dilatancy_fraction, "o", ms=4, color="0.6", mfc="none", label="runs (one per seed)")
    ax2.errorbar(table.particle_nu, table.dilatancy_fraction, yerr=table.dilatancy_fraction_std.fillna(0), fmt="s-",
                 color="C2", capsize=3, label="JCFPM (mean ± std of the runs that reversed)")
    ax2.set_xlabel("particle stiffness ratio α = ν = ks/kn [-]")
    ax2.set_ylabel("reversal stress / peak stress [-]")
    ax2.set_ylim(0, 1.05)
    ax2.set_xlim(left=0)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=6.5, loc="lower right")
    ax2.set_title("Onset of dilatancy: stress at the volumetric-strain reversal", fontsize=9)
    fig.suptitle("Uniaxial compression: Poisson's ratio and dilatancy against the contact stiffness ratio", fontsize=9)
    fig.tight_layout()
    save_figure(fig, png_nu)

    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    nus = sorted(d.particle_nu.unique()) or sorted(df.particle_nu.unique())
    cols = dict(zip(nus, sequential_colours(len(nus))))
    done, seen = set(), set()
    for r in index:
        nu = float(r["params"].get("poisson", math.nan))
        if r["study"] != STUDY or r["path"] in seen or nu not in cols:
            continue
        seen.add(r["path"])
        h = read_run(r["path"])["history"]
        s = np.asarray(h["stress"])
        k = int(np.argmax(s)) + 1  # up to the peak: the post-peak dilation would dwarf the turn
        ax.plot(np.asarray(h["volumetric_strain"])[:k], s[:k] / s[k - 1], color=cols[nu], lw=1,
                label=None if nu in done else f"particle ν = {nu:g}")
        done.add(nu)
    ax.axhspan(*CONCRETE_DILATANCY, color="0.9", zorder=0, label="concrete: reversal at 0.75-0.9 of the peak")
    ax.axvline(0.0, color="k", lw=0.6)
    ax.set_xlabel("volumetric strain ε_ax + 2 ε_lat [-] (compaction positive)")
    ax.set_ylabel("axial stress / peak stress [-]")
    ax.set_title("Volumetric strain in uniaxial compression up to the peak (one line per seed)", fontsize=9)
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    save_figure(fig, png_volumetric)


def poisson_report(index, table_csv, report_md, summary_json, png_nu, png_volumetric):
    """Everything the workflow's ``poisson_report`` rule writes (each file atomically)."""
    from pathlib import Path

    df = collect(index)
    table = nu_table(df)
    if table.empty:
        raise ValueError("poisson study: no finished uniaxial run")
    mp = mapping(df)
    write_table(table, table_csv, "Poisson's ratio and dilatancy onset per particle ν", units=TABLE_UNITS)
    summary = dict(mapping=mp, per_particle_nu=table.to_dict("records"), runs=int(len(df)),
                   wall_time_s=float(df.drop_duplicates("file").wall_time_s.sum()),
                   concrete=dict(nu=CONCRETE_NU, nu_range=list(CONCRETE_NU_RANGE),
                                 dilatancy_fraction=list(CONCRETE_DILATANCY)))
    with atomic_path(summary_json) as tmp:
        Path(tmp).write_text(json.dumps(json_safe(summary), indent=1))
    plot(table, df, png_nu, png_volumetric, index)
    rel = [os.path.relpath(p, Path(report_md).parent) for p in (png_nu, png_volumetric)]
    with atomic_path(report_md) as tmp:
        Path(tmp).write_text(report_text(table, mp, rel))
    return table, mp


# ----------------------------------------------------------------------------- workflow interface (jcfpm.studies)
SECTIONS = ("studies.poisson",)  # the config entries it is built from
CAPTIONS = {"table": "poisson_table", "nu": "poisson_nu", "volumetric": "poisson_volumetric"}


def _index(config):
    """The poisson study's runs and the calibration case's (its nu and dilatancy onset): study, path,
    seed, params of each."""
    return run_index(runs_of(study_runs(config), STUDY, CALIBRATION))


run_requests = no_run_requests  # its runs are the studies section's
inputs, params = index_rule(_index)
in_all = in_every_all


def outputs(config):
    """The files of ``poisson_report`` (none without a poisson study)."""
    if not runs_of(study_runs(config), STUDY):
        return {}
    return dict(table="results/tables/poisson.csv", report="results/poisson/report.md",
                summary="results/poisson/summary.json", nu="results/figures/poisson_nu.png",
                volumetric="results/figures/poisson_volumetric.png",
                pdfs=["results/figures/poisson_nu.pdf", "results/figures/poisson_volumetric.pdf"])


def captions(config):
    return captions_of(outputs(config), CAPTIONS, "Poisson's ratio")
