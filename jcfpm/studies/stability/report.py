"""The stability study's workflow entry point (:func:`stability_report`): ``summary.csv`` and
``report.md`` with its tables and texts; the figures come from
:mod:`jcfpm.studies.stability.figures`."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ...io import FINISHED as OK
from ...io import atomic_path
from ...reporting.tables import cf_unit, write_table
from .config import MAP_AXES, REFERENCE_SMALLEST, axis_text
from .figures import plot_map, plot_pareto
from .measurements import cheapest, equal, same, seed_spread, setting_text, summary_table, value_text


COLUMNS = ["kind", "knob", "value", "value_unit", "default", "status", "diverged_at_step", "ucs_mpa", "strain_at_peak",
           "slope_gpa", "reference", "is_reference", "ucs_err_pct", "strain_at_peak_err_pct", "slope_err_pct",
           "wall_time_s", "steps", "particle_steps", "n_particles", "dt_s", "t_peak_s", "t_transit_s",
           "t_peak_over_transit", "ke_over_elastic_at_peak", "max_ke_over_input", "dt_safety", "strain_rate",
           "damping", "verlet_margin", "gamma", "radius", "fuzz", "method", "coordination", "study", "variant", "seed",
           "path"]


#: descriptions, and the units of the columns without a unit suffix, of ``summary.csv`` (the knobs' and
#: the parameters' from the parameter table; jcfpm.reporting.tables.write_table)
SUMMARY_UNITS = {
    "kind": (None, "knob: a sweep run, seed_check: one re-run on another seed, seed: the seed spread, map: a map cell"),
    "knob": (None, "the swept knob (map_<axis>: the stability map against it)"),
    "value": ("{value_unit}", "the knob's value (a map: its axis value)"),
    "value_unit": (None, "SI unit of the row's value"),
    "default": (None, "whether the run is at the default settings"),
    "ucs": ("Pa", "peak axial stress"), "slope": ("Pa", "initial slope: secant 10 % to 50 % of the peak"),
    "reference": (None, "the sweep's reference run (the converged answer)"),
    "is_reference": (None, "whether the run is its sweep's reference"),
    "ucs_err": ("1", "relative UCS error against the reference"),
    "strain_at_peak_err": ("1", "relative error of the strain at peak against the reference"),
    "slope_err": ("1", "relative error of the initial slope against the reference"),
    "dt_s": ("s", "time step"), "t_peak_s": ("s", "time of the peak"),
    "t_transit_s": ("s", "time a compression wave takes to cross the specimen"),
    "t_peak_over_transit": ("1", "t_peak / t_transit"),
    "ke_over_elastic_at_peak": ("1", "kinetic over elastic energy at the peak"),
    "max_ke_over_input": ("1", "max over the run of KE / (KE0 + W)"),
}


def value_unit(knob):
    """The SI unit of a knob's value (``map_<axis>``: of the axis; None for the packing method)."""
    from ...params import PARAMS

    k = knob[len("map_"):] if knob.startswith("map_") else knob
    if k in PARAMS:
        return cf_unit(PARAMS[k].unit)
    return {"radius": "m", "fuzz": "1", "seed": "1"}.get(k)


def stability_report(index, settings, summary_csv, report_md, figures_dir):
    """Workflow entry point: ``summary.csv``, ``report.md`` and the figures (PNG and PDF)."""
    df = summary_table(index, settings["defaults"])
    out = df.assign(ucs_mpa=df.ucs / 1e6, slope_gpa=df.slope / 1e9, value_unit=df.knob.map(value_unit))[COLUMNS]
    write_table(out, summary_csv, "Stability study: one row per run", units=SUMMARY_UNITS)
    figures_dir = Path(figures_dir)
    spread = seed_spread(df)
    figs = [plot_pareto(df, settings, spread, figures_dir / "stability_pareto.png")]
    for axis in MAP_AXES:
        if (df.knob == f"map_{axis}").any():
            figs.append(plot_map(df, axis, settings, figures_dir / f"stability_map_{axis}.png"))
    write_report(df, settings, spread, report_md, [Path(f) for f in figs])
    return df


def _pct(x):
    return "n/a" if not np.isfinite(x) else f"{x:+.2f} %"


def safe_range(d, tol):
    """Values of one sweep (sorted) that finished normally with |UCS error| < tol, as text runs of
    neighbouring tested values (``0.1–0.8``, ``0.1–0.4, 1.0``); the reference counts as safe."""
    d = d.sort_values("value")
    good = (d.status.isin(OK) & ((d.ucs_err_pct.abs() < tol) | d.is_reference.astype(bool))).to_numpy()
    knob = d.knob.iloc[0] if len(d) else ""
    vals, parts, start = d.value.to_numpy(), [], None
    for i, g in enumerate(good):
        if g and start is None:
            start = i
        if start is not None and (not g or i == len(good) - 1):
            end = i if g else i - 1
            parts.append(value_text(knob, vals[start]) if start == end else
                         f"{value_text(knob, vals[start])}–{value_text(knob, vals[end])}")
            start = None
    return ", ".join(parts) if parts else "none"


def write_report(df, settings, spread, path, figures=()):
    """``report.md``: the safe-region table, the default's error, the loading rate, the
    quasi-static checks and the stability limits of the maps."""
    tols = settings["tolerances_pct"]
    dflt = settings["defaults"]
    knobs = df[df.kind == "knob"]
    L = ["# Speed against accuracy and stability", "",
         "Generated by the workflow (`snakemake -j2 stability`, `jcfpm.studies.stability`). One sweep per knob, every other "
         "parameter at its default; errors in % against the converged reference of each sweep (smallest dt_safety, "
         "slowest strain rate, finest radius; damping and neighbour margin against the slowest-rate run). Cost = "
         "wall time of the run loop (the machine may have been shared: `particle_steps` in `summary.csv` is the "
         "load-independent cost). Diverged runs are listed as diverged; their values are not defined.", ""]
    n = spread["n_seeds"]
    L += [f"Seed-to-seed spread ({n} seeds of study '{settings.get('seed_study')}', std / mean): "
          f"UCS {spread['ucs']:.2f} %, strain at peak {spread['strain_at_peak']:.2f} %, initial slope "
          f"{spread['slope']:.2f} %. Errors below these do not matter for a parameter study." if n >= 2 else
          "Seed-to-seed spread: fewer than 2 seeds, not available.", ""]
    L += ["## Safe region per knob", "",
          f"Safe range: tested values that did not diverge and whose UCS error stays below {tols[-1]:g} %. "
          "Cheapest: the least wall time among the non-reference runs under the limit.", ""]
    head = ["knob", "reference", "values tested", f"safe range (UCS < {tols[-1]:g} %)"]
    head += [f"cheapest, UCS < {t:g} %" for t in tols] + ["diverges at"]
    L += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for knob in dict.fromkeys(knobs.knob):
        d = knobs[knobs.knob == knob]
        cells = [knob, d.reference.iloc[0] or "none", ", ".join(value_text(knob, v) for v in sorted(d.value)),
                 safe_range(d, tols[-1])]
        for t in tols:
            c = cheapest(d, t)
            cells.append("none" if c is None else f"{value_text(knob, c.value)} ({c.wall_time_s:.3g} s, {_pct(c.ucs_err_pct)})")
        div = d[d.diverged_at_step >= 0].sort_values("value")
        cells.append(", ".join(f"{value_text(knob, v)} (step {s})" for v, s in zip(div.value, div.diverged_at_step)) or "no")
        L.append("| " + " | ".join(cells) + " |")
    L.append("")
    for t in tols:
        c = cheapest(knobs, t)
        L.append(f"- Cheapest setting over all sweeps with UCS error < {t:g} %: " +
                 ("none" if c is None else f"{setting_text(c)} ({c.wall_time_s:.3g} s, UCS {_pct(c.ucs_err_pct)}, "
                                           f"against {c.reference})"))
    L.append("")
    L += _default_text(knobs, dflt) + _seed_check_text(df, dflt) + _rate_text(knobs, dflt, tols[0])
    L += _quasi_static_text(knobs)
    L += _map_text(df, settings) + _run_table(knobs)
    if figures:
        L += ["## Figures", ""] + [f"![{f.stem}](../figures/{f.name})" for f in figures] + [""]
    with atomic_path(path) as tmp:
        Path(tmp).write_text("\n".join(L))


def _row_at(knobs, knob, value):
    d = knobs[(knobs.knob == knob) & same(knobs.value, value)]
    return d.iloc[0] if len(d) else None


def _default_text(knobs, dflt):
    L = ["## The default setting", ""]
    parts = []
    for knob in ("strain_rate", "dt_safety"):
        r = _row_at(knobs, knob, dflt[knob])
        if r is not None and r.reference and not r.is_reference:
            parts.append((knob, r))
    if not parts:
        return L + ["Not measured (the default is not in the strain-rate or dt_safety sweep, or is its reference).", ""]
    for knob, r in parts:
        L.append(f"- default against {r.reference}: UCS {_pct(r.ucs_err_pct)}, strain at peak "
                 f"{_pct(r.strain_at_peak_err_pct)}, initial slope {_pct(r.slope_err_pct)} "
                 f"({r.wall_time_s:.3g} s)")
    if len(parts) == 2:
        tot = sum(abs(r.ucs_err_pct) for _, r in parts)
        L.append(f"- if the rate and time-step errors add, the default's UCS is within {tot:.2f} % of the "
                 "converged answer (slowest rate and smallest dt together, not run: it would cost the product of "
                 "both refinements)")
    return L + [""]


def seed_check_table(df, defaults):
    """Seed means of the re-run sweep values: one row per knob and value with the UCS of each seed
    [Pa], their mean, the error of the mean against the reference's mean [%] and the errors of each
    seed against the reference on the same packing [%] (paired, so the packing's own noise shows)."""
    sc = df[df.kind == "seed_check"]
    rows = []
    for knob in dict.fromkeys(sc.knob):
        d = df[(df.knob == knob) & df.kind.isin(["knob", "seed_check"])]
        seeds = sorted(d[d.kind == "seed_check"].seed.unique().tolist() + d[d.kind == "knob"].seed.unique().tolist())
        vals = sorted(sc[sc.knob == knob].value.unique())
        if knob in REFERENCE_SMALLEST:
            ref = d[same(d.value, min(vals))]
        else:  # damping and margin: the slowest-rate runs of the same seeds, when re-run
            r = df[(df.knob == "strain_rate") & df.kind.isin(["knob", "seed_check"])]
            ref = r[same(r.value, r.value.min())] if len(r) else r
        ref_ucs = {int(x.seed): x.ucs for _, x in ref.iterrows() if x.status in OK}
        ref_eps = {int(x.seed): x.strain_at_peak for _, x in ref.iterrows() if x.status in OK}
        for v in vals:
            e = d[same(d.value, v)]
            ucs = {int(x.seed): x.ucs for _, x in e.iterrows() if x.status in OK}
            eps = {int(x.seed): x.strain_at_peak for _, x in e.iterrows() if x.status in OK}
            both = [sd for sd in seeds if sd in ucs and sd in ref_ucs]
            m = float(np.mean([ucs[sd] for sd in both])) if both else np.nan
            mr = float(np.mean([ref_ucs[sd] for sd in both])) if both else np.nan
            me = float(np.mean([eps[sd] for sd in both])) if both else np.nan
            mre = float(np.mean([ref_eps[sd] for sd in both])) if both else np.nan
            rows.append(dict(knob=knob, value=v, default=bool(same(v, defaults.get(knob, np.nan))),
                             is_reference=bool(len(ref) and same(v, ref.value.iloc[0]) and ref.knob.iloc[0] == knob),
                             seeds=both, n_failed=len(seeds) - len(ucs), ucs=[ucs[sd] for sd in both], ucs_mean=m,
                             ucs_mean_err_pct=100.0 * (m - mr) / mr,
                             ucs_seed_err_pct=[100.0 * (ucs[sd] - ref_ucs[sd]) / ref_ucs[sd] for sd in both],
                             strain_mean_err_pct=100.0 * (me - mre) / mre,
                             wall_time_s=float(e.wall_time_s.mean())))
    return pd.DataFrame(rows)


def _seed_check_text(df, defaults):
    t = seed_check_table(df, defaults)
    if t.empty:
        return []
    L = ["## Seed check: the same settings on more packings", "",
         "Each value re-run on the packings of other seeds, and compared with the reference on the same "
         "packing: the error of the seed mean is the systematic part, the spread of the per-seed errors is "
         "one packing's noise.", "",
         "| knob | value | seeds | UCS per seed [MPa] | mean UCS [MPa] | error of the mean | per-seed errors | "
         "strain at peak, error of the mean | mean wall time [s] |", "|---|---|---|---|---|---|---|---|---|"]
    for _, r in t.iterrows():
        tag = " (reference)" if r.is_reference else (" (default)" if r.default else "")
        L.append(f"| {r.knob} | {value_text(r.knob, r.value)}{tag} | {', '.join(str(x) for x in r.seeds)} | "
                 f"{', '.join(f'{u / 1e6:.3f}' for u in r.ucs)} | {r.ucs_mean / 1e6:.3f} | "
                 + ("reference" if r.is_reference else _pct(r.ucs_mean_err_pct)) + " | "
                 + ("" if r.is_reference else ", ".join(_pct(x) for x in r.ucs_seed_err_pct)) + " | "
                 + ("" if r.is_reference else _pct(r.strain_mean_err_pct)) + f" | {r.wall_time_s:.3g} |")
    return L + [""]


def _rate_text(knobs, dflt, tol):
    d = knobs[knobs.knob == "strain_rate"].sort_values("value")
    if d.empty:
        return []
    base = _row_at(knobs, "strain_rate", dflt["strain_rate"])
    L = ["## Loading rate", ""]
    faster = d[d.value > dflt["strain_rate"]]
    best = None
    for _, r in faster.iterrows():  # the rates must stay under the limit all the way up
        if r.status in OK and abs(r.ucs_err_pct) < tol:
            best = r
        else:
            break
    ref = f"against {d.reference.iloc[0]}"
    b = (f"default {dflt['strain_rate']:g} /s: UCS {_pct(base.ucs_err_pct)}, strain at peak "
         f"{_pct(base.strain_at_peak_err_pct)}, slope {_pct(base.slope_err_pct)}, {base.wall_time_s:.3g} s"
         if base is not None else f"default {dflt['strain_rate']:g} /s not run")
    if faster.empty:
        L.append(f"No rate above the default {dflt['strain_rate']:g} /s was tested.")
    elif best is None:
        r = faster.iloc[0]
        L.append(f"The rate cannot rise above {dflt['strain_rate']:g} /s without a UCS error of {tol:g} % or more "
                 f"({ref}): at {r.value:g} /s it is " +
                 (f"{_pct(r.ucs_err_pct)}" if r.status in OK else f"'{r.status}'") + f" ({b}).")
    else:
        gain = base.wall_time_s / best.wall_time_s if base is not None else float("nan")
        L.append(f"The loading rate can rise to {best.value:g} /s with every UCS error up to it below {tol:g} % "
                 f"({ref}): UCS {_pct(best.ucs_err_pct)}, strain at peak {_pct(best.strain_at_peak_err_pct)}, "
                 f"slope {_pct(best.slope_err_pct)}, {best.wall_time_s:.3g} s, {gain:.2g}× faster than the default "
                 f"({b}).")
    return L + [""]


def _quasi_static_text(knobs):
    d = knobs[knobs.status.isin(OK)]
    L = ["## Quasi-static conditions", "",
         "t_transit = h0 / c, c = √(E / ρ_bulk): h0 the gauge length (between the loaded layers), E the run's "
         "secant modulus (10-50 % of the peak), ρ_bulk = particle density × solid fraction. A test is "
         "quasi-static when the time to peak is many transit times and the kinetic energy at the peak is small "
         "against the elastic energy stored in the interactions (NaN: run file without the elastic energy).", ""]
    if d.empty:
        return L + ["No sweep run finished.", ""]
    i = d.t_peak_over_transit.idxmin() if d.t_peak_over_transit.notna().any() else None
    if i is not None:
        r = d.loc[i]
        L.append(f"Smallest t_peak / t_transit: {r.t_peak_over_transit:.3g} ({setting_text(r)}); largest KE / E_el at the "
                 f"peak: {d.ke_over_elastic_at_peak.max():.3g}.")
        L.append("")
    L += ["| knob | value | t_peak [ms] | t_transit [µs] | t_peak / t_transit | KE / E_el at peak |",
          "|---|---|---|---|---|---|"]
    for _, r in d.sort_values(["knob", "value"]).iterrows():
        L.append(f"| {r.knob} | {value_text(r.knob, r.value)} | {1e3 * r.t_peak_s:.4g} | {1e6 * r.t_transit_s:.4g} | "
                 f"{r.t_peak_over_transit:.4g} | {r.ke_over_elastic_at_peak:.3g} |")
    return L + [""]


def _map_text(df, settings):
    L = []
    for axis in MAP_AXES:
        d = df[df.knob == f"map_{axis}"]
        if d.empty:
            continue
        L += [f"## Stability map: dt_safety against {axis}", "",
              f"Runs to strain {settings['map_max_strain']:g}; max KE / (KE0 + work) is 1 at most while energy is "
              "conserved (the run loop stops a run as diverged above 1).", "",
              f"| {axis} | largest stable dt_safety tested | smallest diverged dt_safety (step) | max KE / input, "
              "largest stable |", "|---|---|---|---|"]
        for y in sorted(d[axis].unique()):
            row = d[equal(d[axis], y)]
            ok, div = row[row.diverged_at_step < 0], row[row.diverged_at_step >= 0]
            lo = ok.dt_safety.max() if len(ok) else np.nan
            first = div.sort_values("dt_safety").iloc[0] if len(div) else None
            ratio = ok.loc[ok.dt_safety.idxmax(), "max_ke_over_input"] if len(ok) else np.nan
            L.append(f"| {axis_text(y)} | {lo:g} | " +
                     (f"{first.dt_safety:g} (step {first.diverged_at_step})" if first is not None else "none") +
                     f" | {ratio:.3g} |")
        L.append("")
    return L


def _run_table(knobs):
    L = ["## Every sweep run", "", "| knob | value | status | UCS [MPa] | UCS err | strain at peak err | slope err | "
         "wall time [s] | steps | reference |", "|---|---|---|---|---|---|---|---|---|---|"]
    for _, r in knobs.iterrows():
        st = "diverged" if r.diverged_at_step >= 0 else r.status
        L.append(f"| {r.knob} | {value_text(r.knob, r.value)}{' (default)' if r.default else ''} | {st} | {r.ucs / 1e6:.4g} | "
                 f"{'reference' if r.is_reference else _pct(r.ucs_err_pct)} | {_pct(r.strain_at_peak_err_pct)} | "
                 f"{_pct(r.slope_err_pct)} | {r.wall_time_s:.3g} | {r.steps} | {r.reference} |")
    return L + [""]
