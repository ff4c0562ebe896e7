"""The thesis' tables and figures from a study summary, and ``report.md`` beside the thesis numbers.

Called by the workflow's aggregate / figures / report rules; pure functions of the
summary DataFrame (:func:`jcfpm.reporting.results.load_runs`) and the packing table.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..io import FINISHED as OK
from ..io import atomic_path
from . import thesis
from .convergence import convergence, plot_convergence, size_table
from .figures import plot_study_curves, plot_trend, sequential_colours
from .results import load_curve, study_table
from .tables import markdown, variant_values, write_table


def _mm(r):
    return round(1e3 * float(r), 4)


def _pct(ours, ref):
    return 100.0 * (ours - ref) / ref


# ----------------------------------------------------------------------------- tables
def table_4_2(packs):
    """Count and solid fraction of the random packings per radius: the mean over the seeds there are
    (Yade's randomDensePack, and so ``random``, ends its compaction in one of two states, so seeds
    differ by up to 1.6 points of solid fraction: docs/packing_vs_yade.md), with the range."""
    d = packs[(packs.method == "random") & (packs.fuzz == 0)]
    rows = []
    for rmm, g in d.groupby("radius_mm"):
        ref = thesis.TABLE_4_2.get(round(rmm, 4))
        n, sf = g.n_particles.mean(), g.solid_fraction_pct.mean()
        rows.append(dict(radius_mm=rmm, n_particles=n, solid_fraction_pct=sf, seeds=len(g),
                         n_min=g.n_particles.min(), n_max=g.n_particles.max(),
                         solid_fraction_min_pct=g.solid_fraction_pct.min(),
                         solid_fraction_max_pct=g.solid_fraction_pct.max(),
                         thesis_n=ref[0] if ref else np.nan, thesis_solid_fraction_pct=ref[1] if ref else np.nan,
                         diff_n_pct=_pct(n, ref[0]) if ref else np.nan,
                         diff_solid_fraction_pp=sf - ref[1] if ref else np.nan))
    return pd.DataFrame(rows, columns=TABLE_4_2_COLUMNS)


TABLE_4_2_COLUMNS = ["radius_mm", "n_particles", "solid_fraction_pct", "seeds", "n_min", "n_max",
                     "solid_fraction_min_pct", "solid_fraction_max_pct", "thesis_n", "thesis_solid_fraction_pct",
                     "diff_n_pct", "diff_solid_fraction_pp"]
TABLE_4_5_COLUMNS = ["radius_mm", "young_gpa", "poisson", "gamma", "packing_pct", "kn_mn_per_m", "ks_mn_per_m",
                     "thesis_kn", "thesis_ks", "thesis_packing_pct"]
TABLE_5_1_COLUMNS = ["quantity", "jcfpm_mean", "jcfpm_spread", "thesis_dem", "experiment", "jcfpm_vs_experiment_pct",
                     "thesis_vs_experiment_pct"]
TABLE_5_2_COLUMNS = ["radius_mm", "random_pct", "hexagonal_pct", "thesis_random_pct", "thesis_hexagonal_pct"]


def table_4_5(packs, params):
    d = packs[(packs.method == "random") & (packs.fuzz == 0) & (packs.seed == 1)].sort_values("radius_mm")
    rows = []
    for _, r in d.iterrows():
        radius = r.radius_mm / 1e3
        kn = params["young"] * radius  # eq. 4.4 for equal radii and one material: E R
        ref = thesis.TABLE_4_5.get(round(r.radius_mm, 4))
        rows.append(dict(radius_mm=r.radius_mm, young_gpa=params["young"] / 1e9, poisson=params["poisson"],
                         gamma=params["gamma"], packing_pct=r.solid_fraction_pct, kn_mn_per_m=kn / 1e6,
                         ks_mn_per_m=params["poisson"] * kn / 1e6,
                         thesis_kn=ref[0] if ref else np.nan, thesis_ks=ref[1] if ref else np.nan,
                         thesis_packing_pct=ref[2] if ref else np.nan))
    return pd.DataFrame(rows, columns=TABLE_4_5_COLUMNS)


def table_5_1(df):
    d = df[(df.study == "calibration") & df.status.isin(OK)]
    if d.empty:
        return pd.DataFrame(columns=TABLE_5_1_COLUMNS)
    ucs, eps = d.ucs.mean(), d.strain_at_peak.mean()
    exp = thesis.EXPERIMENT
    return pd.DataFrame([
        dict(quantity="UCS [psi]", jcfpm_mean=ucs / thesis.PSI, jcfpm_spread=d.ucs.std() / thesis.PSI,
             thesis_dem=thesis.TABLE_5_1["dem"][0], experiment=exp["ucs_psi"],
             jcfpm_vs_experiment_pct=_pct(ucs, exp["ucs"]),
             thesis_vs_experiment_pct=_pct(thesis.TABLE_5_1["dem"][0], exp["ucs_psi"])),
        dict(quantity="UCS [MPa]", jcfpm_mean=ucs / 1e6, jcfpm_spread=d.ucs.std() / 1e6,
             thesis_dem=thesis.TABLE_5_1_UCS_MPA, experiment=exp["ucs"] / 1e6,
             jcfpm_vs_experiment_pct=_pct(ucs, exp["ucs"]),
             thesis_vs_experiment_pct=_pct(thesis.TABLE_5_1_UCS_MPA * 1e6, exp["ucs"])),
        dict(quantity="strain at peak [-]", jcfpm_mean=eps, jcfpm_spread=d.strain_at_peak.std(),
             thesis_dem=thesis.TABLE_5_1["dem"][1], experiment=exp["strain_at_peak"],
             jcfpm_vs_experiment_pct=_pct(eps, exp["strain_at_peak"]),
             thesis_vs_experiment_pct=_pct(thesis.TABLE_5_1["dem"][1], exp["strain_at_peak"])),
    ])


def table_5_2(packs):
    d = packs[(packs.fuzz == 0) & (packs.seed == 1)]
    rows = []
    for rmm in sorted(d.radius_mm.unique()):
        sub = d[d.radius_mm == rmm]
        ran = sub[sub.method == "random"].solid_fraction_pct
        hexa = sub[sub.method == "hexagonal"].solid_fraction_pct
        ref = thesis.TABLE_5_2.get(round(rmm, 4), (np.nan, np.nan))
        rows.append(dict(radius_mm=rmm, random_pct=ran.iloc[0] if len(ran) else np.nan,
                         hexagonal_pct=hexa.iloc[0] if len(hexa) else np.nan,
                         thesis_random_pct=ref[0], thesis_hexagonal_pct=ref[1]))
    return pd.DataFrame(rows, columns=TABLE_5_2_COLUMNS)


def table_5_1_si(t):
    """Table 5.1 (:func:`table_5_1`) for its CSV: one row per quantity (``ucs``, ``strain_at_peak``), its SI
    unit in the column ``unit`` (the psi row is the MPa row in other units: left out)."""
    rows = []
    for _, r in t.iterrows():
        q = str(r.quantity)
        if q.endswith("[psi]"):
            continue
        name, unit, scale = ("ucs", "Pa", 1e6) if q.endswith("[MPa]") else ("strain_at_peak", "1", 1.0)
        rows.append(dict(quantity=name, unit=unit, **{k: r[k] * scale for k in TABLE_5_1_COLUMNS[1:5]},
                         **{k: r[k] for k in TABLE_5_1_COLUMNS[5:]}))
    return pd.DataFrame(rows, columns=["quantity", "unit"] + TABLE_5_1_COLUMNS[1:])


#: the units and CSV names of the report's tables beside the unit suffixes (jcfpm.reporting.tables.write_table)
CSV_UNITS = {
    "table_4_2": dict(units={"thesis_n": ("1", "spheres in the thesis (Table 4.2)"),
                             "diff_n": ("1", "relative difference of the mean count from the thesis'"),
                             "diff_solid_fraction": ("1", "solid fraction minus the thesis'")}),
    "table_4_5": dict(units={"kn": ("N m-1", "normal bond stiffness kn = E R (eq. 4.4, equal radii)"),
                             "ks": ("N m-1", "shear bond stiffness ks = ν kn"),
                             "thesis_kn": ("N m-1", "kn in the thesis (Table 4.5)"),
                             "thesis_ks": ("N m-1", "ks in the thesis (Table 4.5)")},
                      names={"packing_pct": "solid_fraction_pct", "thesis_packing_pct": "thesis_solid_fraction_pct",
                             "thesis_kn": "thesis_kn_mn_per_m", "thesis_ks": "thesis_ks_mn_per_m"}),
    "table_5_1": dict(units={"quantity": (None, "quantity (column name of the study tables)"),
                             "unit": (None, "SI unit of the row's jcfpm_mean, jcfpm_spread, thesis_dem, experiment"),
                             "jcfpm_mean": ("{unit}", "jcfpm, mean over the calibration case's seeds"),
                             "jcfpm_spread": ("{unit}", "jcfpm, sample standard deviation over the seeds"),
                             "thesis_dem": ("{unit}", "the thesis' DEM model (Yade), Table 5.1"),
                             "experiment": ("{unit}", "the experiment, Table 5.1"),
                             "jcfpm_vs_experiment": ("1", "relative difference of jcfpm from the experiment"),
                             "thesis_vs_experiment": ("1", "relative difference of the thesis from the experiment")}),
    "table_5_2": dict(names={"random_pct": "solid_fraction_random_pct", "hexagonal_pct": "solid_fraction_hexagonal_pct",
                             "thesis_random_pct": "thesis_solid_fraction_random_pct",
                             "thesis_hexagonal_pct": "thesis_solid_fraction_hexagonal_pct"}),
    "size_convergence": dict(units={"seeds": ("1", "packing seeds that passed their peak"),
                                    "resolution": ("1", "specimen diameter over particle diameter D/d"),
                                    "strain_at_peak": ("1", "strain at the peak, seed mean"),
                                    "strain_at_peak_std": ("1", "strain at the peak, sample std over the seeds")},
                             names={"young_gpa": "young_modulus_gpa", "young_gpa_std": "young_modulus_gpa_std"}),
    # a study table (jcfpm.reporting.results.study_table): its E is the specimen's modulus, not the particles' E
    "study": dict(names={"young_gpa": "young_modulus_gpa", "young_gpa_std": "young_modulus_gpa_std",
                         "peak_mpa": "peak_stress_mpa", "peak_mpa_std": "peak_stress_mpa_std"}),
}


def make_tables(df, packs, params, outdir):
    """Write every table (CSV) and ``summary.md``; returns the tables by name."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    tables = {"table_4_2": ("Table 4.2: random packings, count and solid fraction", table_4_2(packs)),
              "table_4_5": ("Table 4.5: bond stiffness per radius", table_4_5(packs, params)),
              "table_5_1": ("Table 5.1: calibration case against the experiment", table_5_1(df)),
              "table_5_2": ("Table 5.2: solid fraction, random against hexagonal", table_5_2(packs))}
    for study in df.study.unique():
        tables[f"study_{study}"] = (f"Study '{study}': mean, spread (std) and range over seeds", study_table(df, study))
    if "size" in set(df.study):
        tables["size_convergence"] = ("Size study against resolution D/d (seed mean and std)", size_table(df))
    md = ["# jcfpm study tables", ""]
    for name, (title, t) in tables.items():
        # an empty table still gets its file (its header), so the workflow's outputs are complete
        opts = CSV_UNITS.get("study" if name.startswith("study_") else name, {})
        if name == "table_5_1":
            write_table(table_5_1_si(t), outdir / f"{name}.csv", title, **opts)
            text = markdown(t, title)
        else:
            text = write_table(t, outdir / f"{name}.csv", title, **opts)
        md.append(text if not t.empty else f"### {title}\n\n(no data)\n")
    with atomic_path(outdir / "summary.md") as tmp:
        tmp.write_text("\n".join(md))
    return {k: v[1] for k, v in tables.items()}


# ----------------------------------------------------------------------------- figures
STUDY_FIGURES = {
    "calibration": ("fig_5_2", "Fig. 5.2: calibration case, random packing, R = 1.25 mm"),
    "size": ("fig_5_4", "Fig. 5.4: effect of particle size"),
    "gamma": ("fig_5_9", "Fig. 5.9: influence of the interaction range γ"),
    "cohesion": ("fig_5_10", "Fig. 5.10: influence of cohesion"),
    "packing": ("fig_5_20", "Fig. 5.20: random against hexagonal packing"),
    "fuzz": ("fig_5_24", "Fig. 5.24: poly-disperse packings (fuzz)"),
    # the studies the thesis left for future work (section 6.2): no thesis figure number
    "young": ("fig_young", "Influence of the particle Young's modulus E"),
    "poisson": ("fig_poisson", "Influence of the stiffness ratio ν = ks/kn"),
    "friction": ("fig_friction", "Influence of the local friction angle φ"),
    # particle shape and graded packings (section 6.2; docs/studies.md): the compression curves
    "shape": ("fig_shape", "Particle shape at equal volume (clumps), compression"),
    "grading": ("fig_grading", "Graded packings (Fuller's curve) against the mono-disperse one"),
}
#: the variants a study's figure draws, where not all: a path part each must hold, where the study varies that
#: key (the shape study's tension runs are in its table; its figure is the compression curves, on one strain scale)
FIGURE_VARIANTS = {"shape": "scene~uniaxial"}


def _label(variant, study):
    if variant == "base":
        return study
    parts = []
    for kv in variant.split("/"):
        k, v = kv.split("~", 1)
        if k == "radius":
            parts.append(f"R = {1e3 * float(v):g} mm")
        elif k == "cohesion":
            parts.append(f"c = {float(v) / 1e6:g} MPa")
        elif k == "gamma":
            parts.append(f"γ = {v}")
        elif k == "fuzz":
            parts.append(f"fuzz = {v}")
        elif k == "young":
            parts.append(f"E = {float(v) / 1e9:g} GPa")
        elif k == "poisson":
            parts.append(f"ν = {v}")
        elif k == "friction_deg":
            parts.append(f"φ = {v}°")
        elif k == "clump":
            parts.append("spheres" if v == "none" else f"{v}s")
        elif k == "grading":
            parts.append("mono-disperse" if v == "none" else f"graded: {v}")
        else:
            parts.append(f"{k} = {v}")
    return ", ".join(parts)


#: line style of each packing method (Fig. 5.20 draws both at every radius)
METHOD_STYLES = {"random": "-", "relaxed": ":", "hexagonal": "--", "rsa": "-."}


def order_variants(variants):
    """The variants sorted by their values (an ordered parameter: radius, γ, c, fuzz); text keys keep
    their order."""
    def key(v):
        vals = variant_values(v)
        return tuple((0, x) if isinstance(x, float) else (1, 0.0) for x in vals.values())
    return sorted(variants, key=key)


def variant_styles(variants):
    """Colour and line style per variant: sequential colours along the numeric key (the one that
    varies most), a line style per packing method."""
    vals = [variant_values(v) for v in variants]
    numeric = [k for k in (vals[0] if vals else {}) if all(isinstance(x.get(k), float) for x in vals)]
    if not numeric:  # text keys only (a clump template, a grading's name): one categorical colour each
        return [{"color": f"C{i % 10}", "ls": METHOD_STYLES.get(x.get("method"), "-")} for i, x in enumerate(vals)]
    levels = sorted({x[numeric[0]] for x in vals})
    colours = dict(zip(levels, sequential_colours(len(levels))))
    return [{"color": colours[x[numeric[0]]], "ls": METHOD_STYLES.get(x.get("method"), "-")} for x in vals]


def _groups(df, summary, study):
    d = df[(df.study == study) & df.status.isin(OK)]
    keep = FIGURE_VARIANTS.get(study)
    if keep is not None and d.variant.str.contains(keep.split("~")[0] + "~", regex=False).any():
        d = d[d.variant.str.split("/").apply(lambda parts: keep in parts)]  # (a study that varies that key)
    groups, variants = [], order_variants(list(d.variant.unique()))
    for variant in variants:
        curves = []
        for run in d[d.variant == variant].run:
            h, _ = load_curve(summary, run)
            curves.append((h.strain.to_numpy(), h.stress.to_numpy()))
        keep = "/".join(p for p in variant.split("/") if p != FIGURE_VARIANTS.get(study)) or variant
        groups.append((_label(keep, study), curves))
    return groups, variant_styles(variants)


def _trend(df, study, key, scale=1.0):
    d = df[(df.study == study) & df.status.isin(OK)]
    out = {}
    for method in d.method.unique():
        m = d[d.method == method]
        g = m.groupby(key)
        out[method] = (np.array(sorted(g.groups)) * scale, g.ucs.mean().sort_index().to_numpy(),
                       g.ucs.std().fillna(0).sort_index().to_numpy(), g.strain_at_peak.mean().sort_index().to_numpy(),
                       g.strain_at_peak.std().fillna(0).sort_index().to_numpy())
    return out


def make_figures(df, packs, summary, outdir):
    """Write the thesis figures (PNG and PDF) that the studies present in ``df`` allow."""
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    made = []
    for study, (name, title) in STUDY_FIGURES.items():
        if study in set(df.study):
            groups, styles = _groups(df, summary, study)
            if groups:
                plot_study_curves(groups, outdir / f"{name}.png", title, styles=styles)
                made.append(name)
    if "size" in set(df.study):
        t = _trend(df, "size", "radius", 1e3).get("random")
        if t is not None:
            ref_x = [r for r, v in thesis.SIZE_STUDY.items() if v[0]]
            plot_trend([("jcfpm, random (mean ± std over seeds)", t[0], t[1] / 1e6, t[2] / 1e6)],
                       outdir / "fig_5_6.png", "particle radius [mm]", "UCS [MPa]", "Fig. 5.6: effect of particle size on the UCS",
                       ("thesis (section 5.2)", ref_x, [thesis.SIZE_STUDY[r][0] for r in ref_x]))
            ref_x = sorted(thesis.SIZE_STUDY)
            plot_trend([("jcfpm, random (mean ± std over seeds)", t[0], t[3], t[4])],
                       outdir / "fig_5_7.png", "particle radius [mm]", "strain at peak [-]",
                       "Fig. 5.7: effect of particle size on the peak strain",
                       ("thesis (section 5.2)", ref_x, [thesis.SIZE_STUDY[r][1] for r in ref_x]))
            made += ["fig_5_6", "fig_5_7"]
        conv = size_table(df)
        if len(conv):
            plot_convergence(conv, outdir / "fig_size_convergence.png")
            made.append("fig_size_convergence")
    ran = packs[(packs.method == "random") & (packs.fuzz == 0) & (packs.seed == 1)].sort_values("radius_mm")
    if len(ran):
        ref = sorted(thesis.TABLE_4_2)
        plot_trend([("jcfpm random packing", ran.radius_mm.to_numpy(), ran.solid_fraction_pct.to_numpy(), None)],
                   outdir / "fig_4_1.png", "particle radius [mm]", "solid fraction inside the cylinder [%]",
                   "Fig. 4.1: effect of particle size on packing density",
                   ("thesis Table 4.2 (Yade)", ref, [thesis.TABLE_4_2[r][1] for r in ref]))
        made.append("fig_4_1")
        if "size" in set(df.study):
            sz = df[df.study == "size"].groupby("radius").packing_solid_fraction.first()
            plot_trend([("jcfpm, packings of the size study", 1e3 * sz.index.to_numpy(), 100 * sz.to_numpy(), None)],
                       outdir / "fig_5_5.png", "particle radius [mm]", "solid fraction [%]",
                       "Fig. 5.5: effect of particle size on the packing density",
                       ("thesis Table 4.5", ref, [thesis.TABLE_4_5[r][2] for r in ref]))
            made.append("fig_5_5")
    hexa = packs[(packs.method == "hexagonal") & (packs.seed == 1)].sort_values("radius_mm")
    if len(hexa) and len(ran):
        ref = sorted(thesis.TABLE_5_2)
        fig_series = [("jcfpm random", ran.radius_mm.to_numpy(), ran.solid_fraction_pct.to_numpy(), None),
                      ("jcfpm hexagonal", hexa.radius_mm.to_numpy(), hexa.solid_fraction_pct.to_numpy(), None)]
        plot_trend(fig_series, outdir / "fig_5_19.png", "particle radius [mm]", "solid fraction [%]",
                   "Fig. 5.19: packing density, hexagonal against random",
                   ("thesis Table 5.2, hexagonal", ref, [thesis.TABLE_5_2[r][1] for r in ref]))
        made.append("fig_5_19")
    return made


# ----------------------------------------------------------------------------- report
def _trend_text(df, study, key):
    d = df[(df.study == study) & df.status.isin(OK)]
    if d.empty or key not in d:
        return None
    g = d.groupby(key).ucs.mean().sort_index()
    if len(g) < 2:
        return None
    diffs = np.diff(g.to_numpy())
    if np.all(diffs > 0):
        shape = "increases"
    elif np.all(diffs < 0):
        shape = "decreases"
    elif np.all(diffs >= 0):
        shape = "increases, then levels off (equal values)"
    elif np.all(diffs <= 0):
        shape = "decreases, then levels off (equal values)"
    else:
        shape = "is not monotonic"
    vals = ", ".join(f"{k:g}: {v / 1e6:.2f} MPa" for k, v in g.items())
    return f"mean UCS {shape} with {key} ({vals})"


def make_report(df, tables, path, figures=()):
    """``report.md``: our numbers beside the thesis numbers, differences stated."""
    lines = ["# jcfpm parameter study: our numbers beside the thesis", "",
             "Generated by the workflow from `results/summary.h5`. Spreads are sample standard deviations over "
             "seeds (independent random packings). Thesis values from the thesis, chapters 4-5 (CITATION.cff).", ""]
    t = tables.get("table_5_1")
    if t is not None and not t.empty:
        cal = df[df.study == "calibration"]
        lines += [f"## Table 5.1: calibration case (R = {1e3 * cal.radius.iloc[0]:g} mm {cal.method.iloc[0]} packing, "
                  f"γ = {cal.gamma.iloc[0]:g}, c = {cal.cohesion.iloc[0] / 1e6:g} MPa, {len(cal)} seeds)", "",
                  markdown(t, floatfmt=".4g"),
                  "The thesis' own model was 1.6 % above the experiment in UCS and 11.7 % in strain at failure "
                  "(0.0022 against 0.00197); the jcfpm column is what the same parameters give on our packings.", ""]
    for name, title in (("table_4_2", "Table 4.2: random packings"), ("table_5_2", "Table 5.2: random against hexagonal"),
                        ("table_4_5", "Table 4.5: bond stiffness")):
        t = tables.get(name)
        if t is not None and not t.empty:
            lines += [f"## {title}", "", markdown(t, floatfmt=".4g"), ""]
    for study, key in (("size", "radius"), ("gamma", "gamma"), ("cohesion", "cohesion"), ("fuzz", "fuzz"),
                       ("packing", "method"), ("young", "young"), ("poisson", "poisson"), ("friction", "friction_deg")):
        t = tables.get(f"study_{study}")
        if t is None or t.empty:
            continue
        lines += [f"## Study '{study}'", "", f"Thesis: {thesis.FINDINGS.get(study, '')}.", ""]
        txt = _trend_text(df, study, key) if key != "method" else None
        if txt:
            lines += [f"jcfpm: {txt}.", ""]
        lines += [markdown(t, floatfmt=".4g"), ""]
        conv = tables.get("size_convergence") if study == "size" else None
        if conv is not None and not conv.empty:
            lines += ["### Convergence with resolution (thesis 5.2: \"further decrease in particle size does not "
                      "affect the material response\")", "", convergence(conv)["text"], "",
                      markdown(conv, floatfmt=".4g"), ""]
        if "status" in t and t.status.astype(str).str.startswith("no failure").any():
            lines += ["Variants marked *no failure reached* stopped at `max_strain` or `max_steps` before the "
                      "post-peak drop: their UCS column is the peak so far, not a strength (raise `max_strain`).", ""]
    if figures:
        lines += ["## Figures", ""] + [f"![{f}](figures/{f}.png)" for f in figures] + [""]
    with atomic_path(path) as tmp:
        Path(tmp).write_text("\n".join(lines))


# ----------------------------------------------------------------------------- workflow entry points
def aggregate(index, packing_files, params, summary_path, tables_dir):
    """Collect the runs into ``summary.h5`` and write every table."""
    from ..params import validate_params
    from .results import collect, packing_rows, write_summary

    df, curves = collect(index)
    write_summary(summary_path, df, curves)
    make_tables(df, packing_rows(packing_files), validate_params({k: v for k, v in params.items()}), tables_dir)


def figures_from_summary(summary_path, packing_files, outdir):
    from .results import load_runs, packing_rows

    return make_figures(load_runs(summary_path), packing_rows(packing_files), summary_path, outdir)


def report_from_summary(summary_path, packing_files, params, path):
    import tempfile

    from ..params import validate_params
    from .results import load_runs, packing_rows

    df = load_runs(summary_path)
    packs = packing_rows(packing_files)
    with tempfile.TemporaryDirectory() as tmp:  # the tables again, in memory; the CSVs belong to aggregate
        tables = make_tables(df, packs, validate_params(dict(params)), tmp)
    figs = sorted(p.stem for p in (Path(path).parent / "figures").glob("fig_*.png"))
    make_report(df, tables, path, figs)



# ----------------------------------------------------------------------------- the report's files
# Named here, chosen by the workflow (jcfpm.studies.design, the study `thesis`: workflow/rules/aggregate.smk,
# figures.smk, cracks.smk) from the config's `studies` and `packing_table` sections.
THESIS_TABLES = ["table_4_2", "table_4_5", "table_5_1", "table_5_2"]
CRACK_FIGURES = ["map", "curve", "slice", "events", "gutenberg_richter", "density_modes", "orientation", "snapshot"]


def table_files(studies):
    """Tables 4.2, 4.5, 5.1, 5.2, one table per study (``studies``: their names, in config order),
    ``summary.md``."""
    studies = list(dict.fromkeys(studies))  # in config order, each once (a generator is read once)
    names = THESIS_TABLES + [f"study_{s}" for s in studies] + (["size_convergence"] if "size" in studies else [])
    return [f"results/tables/{n}.csv" for n in names] + ["results/tables/summary.md"]


def figure_files(studies, packings):
    """The figures of ``studies`` (:data:`STUDY_FIGURES`; Fig. 5.5-5.7 with the size study), Fig. 4.1 with
    random packings and Fig. 5.19 with random and hexagonal ones among ``packings`` ((method, radius,
    fuzz, seed); mono-disperse, seed 1), PNG and PDF."""
    studies = set(studies)
    names = [STUDY_FIGURES[s][0] for s in STUDY_FIGURES if s in studies]
    if "size" in studies:
        names += ["fig_5_5", "fig_5_6", "fig_5_7", "fig_size_convergence"]
    methods = {p[0] for p in packings if p[2] == 0.0 and p[3] == 1}
    if "random" in methods:
        names.append("fig_4_1")
    if {"random", "hexagonal"} <= methods:
        names.append("fig_5_19")
    return [f"results/figures/{n}.{ext}" for n in names for ext in ("png", "pdf")]


def crack_figure_files(case):
    """The crack figures of one case (:func:`jcfpm.reporting.cracks.crack_figures` with prefix ``cracks_<case>``)."""
    return [f"results/figures/cracks_{case}_{n}.{ext}" for n in CRACK_FIGURES for ext in ("png", "pdf")]


def caption_name(path):
    """The caption (``workflow/report/<name>.rst``) of a table or figure of the report: ``study_table`` for a
    study table, ``cracks_<figure>`` for a crack figure of any case, else the file's own name."""
    name = Path(path).stem
    if name.startswith("study_"):
        return "study_table"
    if name.startswith("cracks_"):
        return f"cracks_{name.split('_', 2)[2]}"
    return name
