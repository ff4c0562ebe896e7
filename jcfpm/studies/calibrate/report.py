"""What a calibration writes: one case's folder (:func:`write_outputs`: ``summary.json``,
``report.md``, ``params.yaml``, ``curves.csv``, ``calibration.png``) and the workflow's merged report over the
cases (:func:`calibration_report`), with the non-uniqueness of the calibrated parameters
(:func:`uniqueness`, :func:`uniqueness_text`).  Figures: :mod:`jcfpm.reporting.figures`."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from ...io import InputError, atomic_path
from ...reporting.tables import json_safe, read_table, write_table
from .config import TARGET_KEYS


#: the columns of ``curves.csv`` (the seed-mean curve; jcfpm.reporting.tables.write_table, and a target curve
#: for :func:`jcfpm.studies.calibrate.curves.read_curve_csv`, which reads the units from its sidecar)
CURVE_UNITS = {"strain": ("1", "axial strain"), "stress": ("Pa", "axial stress, compression positive, mean of the seeds")}
#: descriptions, and the units of the columns without a unit suffix, of ``calibration.csv``
TABLE_UNITS = {"case": (None, "calibration case"), "role": (None, "the case's role (main, alternative, finer model)"),
               "ucs": ("Pa", "UCS, mean of the seeds"), "ucs_std": ("Pa", "UCS, sample standard deviation over the seeds"),
               "ucs_error": ("1", "relative UCS error against its target"),
               "strain_at_peak": ("1", "strain at the peak, mean of the seeds"),
               "strain_std": ("1", "strain at the peak, sample standard deviation over the seeds"),
               "strain_error": ("1", "relative error of the strain at peak against its target"),
               "slope": ("Pa", "secant modulus of the specimen, mean of the seeds"),
               "uts": ("Pa", "UTS, mean of the seeds"), "uts_error": ("1", "relative UTS error against its target"),
               "curve_misfit": ("1", "RMS misfit of the mean curve over the lab peak stress"),
               "converged": (None, "whether every target was met"), "seeds": ("1", "packings averaged")}


def write_outputs(out_dir, res, target_curve=None):
    from ...reporting.figures import mean_curve, plot_calibration

    out_dir = Path(out_dir)
    curves = res.pop("curves")
    g, m = mean_curve(curves)[:2] if len(curves) > 1 else curves[0]
    write_table(pd.DataFrame({"strain": np.asarray(g, float), "stress": np.asarray(m, float)}), out_dir / "curves.csv",
                "Mean stress-strain curve of the calibrated model", units=CURVE_UNITS)
    _write_fragment(out_dir / "params.yaml", res["parameters"],
                    f"# calibrated by jcfpm calibrate: mean of {res['seeds']} seeds, UCS {res['ucs_mean'] / 1e6:.3f} MPa, "
                    f"strain at peak {res['strain_at_peak_mean']:.5f} "
                    f"({'converged' if res['converged'] else 'NOT converged'}, {res['runs']} runs). "
                    "Use with `jcfpm simulate --params params.yaml`, as a study's `params_file:` or under its `params:`.\n")
    c = res.get("curve") or {}
    label = None
    if target_curve is not None:
        label = f"lab curve ({Path(c['file']).name})" if c.get("file") else "target curve"
    plot_calibration(curves, res, out_dir / "calibration.png", target_curve=target_curve, target_label=label)
    _write_json(out_dir / "summary.json", res)
    with atomic_path(out_dir / "report.md") as tmp:
        Path(tmp).write_text(case_report(res))
    return res


def _num(k, v):
    """A target's value in its report unit: MPa, GPa or as is."""
    if v is None or not np.isfinite(v):
        return "–"
    return f"{v / 1e6:.3f}" if k in ("ucs", "uts") else f"{v / 1e9:.2f}" if k == "young_modulus" else f"{v:.5f}"


def misfit_text(c):
    """One sentence: the curve misfit, its grid and post-peak fraction (``summary["curve"]``)."""
    span = (f"to the strain {c['grid_end']:.5f} after the peak where the lab stress has fallen to {c['post_peak']:g} "
            f"of its peak (pre- and post-peak)" if c.get("post_peak") is not None else
            f"to the lab peak strain {c['grid_end']:.5f} (pre-peak only)")
    short = c.get("short_seeds") or 0
    return (f"Curve misfit {c['misfit']:.4f} (tolerance {c['tolerance']:g}: {'met' if c['met'] else 'NOT met'}): the RMS "
            f"difference between the seed-mean model stress and the lab stress on {c.get('grid_points')} evenly spaced "
            f"strains from 0 {span}, "
            + (f"{c['rms_pa'] / 1e6:.3f} MPa, " if c.get("rms_pa") is not None else "")
            + f"over the lab peak {c['lab_peak_stress'] / 1e6:.3f} MPa (at strain {c['lab_peak_strain']:.5f}). "
            f"A model curve counts as 0 beyond the end of its run ({short} of the seeds end before the grid does).")


def case_report(res):
    """``report.md`` of one case: converged or not, targets against the model, the curve misfit, parameters."""
    units = {"ucs": "MPa", "strain_at_peak": "-", "young_modulus": "GPa", "uts": "MPa"}
    n = res.get("packing", {}).get("n_particles")
    lines = [f"# Calibration: {'converged' if res['converged'] else 'NOT converged (best evaluation kept)'}", "",
             f"{res['evaluations']} evaluations, {res['runs']} runs ({res['wall_time_s']:.0f} s of runs, "
             f"{res['elapsed_s']:.0f} s wall), mean of {res['seeds']} packings"
             + (f" ({', '.join(map(str, n))} spheres)" if n else "") + ".", "",
             "| target | value | model (mean ± std of the seeds) | error [%] | tolerance [%] | met |", "|---|---|---|---|---|---|"]
    for k, t in res["targets"].items():
        m, sd, err, tol = res.get(f"{k}_mean"), res.get(f"{k}_std"), res["error_pct"].get(k), res["tolerance"][k]
        lines.append(f"| {k} [{units[k]}] | {_num(k, t)} | {_num(k, m)} ± {_num(k, sd)} | {err:+.2f} | {100 * tol:g} | "
                     f"{'yes' if abs(err) <= 100 * tol else 'no'} |")
    c = res.get("curve")
    if c:
        lines.append(f"| curve misfit [-] | ≤ {c['tolerance']:g} | {c['misfit']:.4f} | | | {'yes' if c['met'] else 'no'} |")
        lines += ["", misfit_text(c), "",
                  "Lab curve: " + (f"`{c['file']}`" if c.get("file") else "given as arrays")
                  + (" (flipped: --curve-sign -1)" if c.get("sign") == -1 else "")
                  + f"; point targets from it: {', '.join(c['point_targets']) or 'none'}"
                  + (f"; the scaling step also steered by its {', '.join(c['steered_by'])}" if c.get("steered_by") else "")
                  + "."]
    lines += ["", "| parameter | start | calibrated |", "|---|---|---|"]
    for k, v in res["parameters"].items():
        s0 = res["start"][k]
        f, u = (1e6, "MPa") if k in ("cohesion", "tensile_strength") else (1e9, "GPa") if k == "young" else (1.0, "-")
        lines.append(f"| {k} [{u}] | {s0 / f:.4g} | {v / f:.4g} |")
    lines += ["", "![calibrated model against the targets](calibration.png)", ""]
    return "\n".join(lines)


def _write_fragment(path, parameters, header):
    """A config fragment ``params: {name: value}`` below ``header`` (comment lines), atomically."""
    with atomic_path(path) as tmp:
        Path(tmp).write_text(header + yaml.safe_dump({"params": {k: float(v) for k, v in parameters.items()}},
                                                     sort_keys=False))


def _write_json(path, obj):
    with atomic_path(path) as tmp:
        Path(tmp).write_text(json.dumps(json_safe(obj), indent=1))


def calibration_report(case_dirs, main, out_dir, tables_dir, figures_dir):
    """Merge the cases' summaries: ``summary.json`` (the main case's numbers at the top, every case
    under ``cases``), ``calibrated.yaml`` (config fragment), the table ``calibration.csv``/``.md``
    and the figures ``calibration_fit``, ``calibration_nonunique`` and (with a finer model)
    ``fig_5_8``.  Returns the paths written."""
    from ...reporting.figures import plot_calibration, plot_calibration_cases, plot_transfer

    out_dir, tables_dir, figures_dir = Path(out_dir), Path(tables_dir), Path(figures_dir)
    cases = {}
    for d in case_dirs:
        d = Path(d)
        cases[d.name] = dict(summary=json.loads((d / "summary.json").read_text()),
                             curve=read_table(d / "curves.csv")[["strain", "stress"]].to_numpy(float))
    if main not in cases:
        raise InputError(f"calibration report: main case {main!r} missing among {', '.join(cases)}")
    m = cases[main]["summary"]
    top = {k: m[k] for k in ("ucs_mean", "ucs_std", "strain_at_peak_mean", "strain_at_peak_std",
                             "young_modulus_mean", "runs", "evaluations", "wall_time_s", "parameters",
                             "all_parameters", "targets", "tolerance", "error_pct", "converged", "seeds", "per_seed",
                             "packings", "packing")}
    top["units"] = {"ucs_mean": "Pa", "ucs_std": "Pa", "young_modulus_mean": "Pa", "wall_time_s": "s",
                    "cohesion": "Pa", "tensile_strength": "Pa", "young": "Pa", "gamma": "-"}
    top["cases"] = {n: {k: v for k, v in c["summary"].items() if k not in ("baseline_curve",)} for n, c in cases.items()}
    top["runs_all_cases"] = int(sum(c["summary"]["runs"] for c in cases.values()))
    top["wall_time_all_cases_s"] = float(sum(c["summary"]["wall_time_s"] for c in cases.values()))
    _write_json(out_dir / "summary.json", top)
    _write_fragment(out_dir / "calibrated.yaml", m["parameters"],
                    f"# jcfpm calibrate, case {main}: mean of {m['seeds']} seeds UCS {m['ucs_mean'] / 1e6:.3f} MPa "
                    f"({m['error_pct'].get('ucs', float('nan')):+.2f} %), strain at peak "
                    f"{m['strain_at_peak_mean']:.5f} ({m['error_pct'].get('strain_at_peak', float('nan')):+.2f} %), "
                    f"{m['runs']} runs.\n# Paste under `params:` of config/config.yaml (or a study's `params:`) "
                    "to run the studies calibrated.\n")
    written = [out_dir / "summary.json", out_dir / "calibrated.yaml"]
    rows = []
    for n, c in cases.items():
        s = c["summary"]
        p = s["all_parameters"]
        start, extra = _extra_of(n, cases)  # a multi_test case: the same start with targets from another scene
        role = "main" if n == main else ("finer model" if "curve_misfit" in s else "alternative")
        if extra:
            role = ("main" if start == main else "alternative") + " + " + "+".join(extra)
        rows.append(dict(case=n, role=role,
                         radius_mm=1e3 * float(_case_radius(s)), gamma=p["gamma"], cohesion_mpa=p["cohesion"] / 1e6,
                         tensile_strength_mpa=p["tensile_strength"] / 1e6, young_gpa=p["young"] / 1e9,
                         ucs_mpa=s["ucs_mean"] / 1e6, ucs_std_mpa=s["ucs_std"] / 1e6,
                         ucs_error_pct=s["error_pct"].get("ucs"), strain_at_peak=s["strain_at_peak_mean"],
                         strain_std=s["strain_at_peak_std"], strain_error_pct=s["error_pct"].get("strain_at_peak"),
                         slope_gpa=s["young_modulus_mean"] / 1e9,
                         uts_mpa=s["uts_mean"] / 1e6 if s.get("uts_mean") is not None else np.nan,
                         uts_error_pct=s["error_pct"].get("uts", np.nan), curve_misfit_pct=100 * s.get("curve_misfit", np.nan)
                         if s.get("curve_misfit") is not None else np.nan,
                         converged=s["converged"], seeds=s["seeds"], evaluations=s["evaluations"], runs=s["runs"],
                         wall_time_s=s["wall_time_s"]))
    df = pd.DataFrame(rows)
    md = write_table(df, tables_dir / "calibration.csv", title="Calibration cases (jcfpm calibrate)", units=TABLE_UNITS)
    uniq = uniqueness(cases, main)
    if uniq:
        top["uniqueness"] = uniq
        _write_json(out_dir / "summary.json", top)
        md += "\n" + uniqueness_text(uniq) + "\n"
    with atomic_path(tables_dir / "calibration.md") as tmp:
        Path(tmp).write_text(md)
    written += [tables_dir / "calibration.csv", tables_dir / "calibration.md"]
    # figures
    mc = cases[main]
    plot_calibration([(mc["curve"][:, 0], mc["curve"][:, 1])], m, figures_dir / "calibration_fit.png",
                     title=f"Calibrated {1e3 * _case_radius(m):g} mm model against the experiment "
                           f"({m['seeds']} seeds, {m['runs']} runs)", mean_only=True)
    written.append(figures_dir / "calibration_fit.png")
    same_targets = {n: c for n, c in cases.items() if ("curve_misfit" not in c["summary"] or n == main)
                    and not _extra_of(n, cases)[1]}
    plot_calibration_cases(same_targets, main, figures_dir / "calibration_nonunique.png")
    written.append(figures_dir / "calibration_nonunique.png")
    finer = [n for n, c in cases.items() if n != main and "curve_misfit" in c["summary"]]
    if finer:
        plot_transfer(cases[main], cases[finer[0]], figures_dir / "fig_5_8.png")
        written.append(figures_dir / "fig_5_8.png")
    return written


UNIQUENESS_KEYS = ("cohesion", "tensile_strength", "young", "gamma")


def _extra_of(name, cases):
    """``(start case, [extra target keys])`` of a multi_test case ``START+key[+key]`` (names such as
    ``cohesion~6e+06`` hold a '+' themselves), or ``(None, [])``."""
    for start in sorted(cases, key=len, reverse=True):
        if name.startswith(start + "+"):
            keys = name[len(start) + 1:].split("+")
            if all(k in TARGET_KEYS for k in keys):
                return start, keys
    return None, []


def uniqueness(cases, main):
    """Does the extra target (a ``multi_test`` case ``NAME+uts``) remove the non-uniqueness?  For the
    starts that have both versions (main case and alternatives), the spread of each calibrated
    parameter over the starts without and with the extra target: ``{"starts", "extra", "without": {name:
    {min, max, spread_pct}}, "with": {...}, "converged_without", "converged_with"}``; None without
    multi_test cases.  spread_pct = 100 (max / min - 1)."""
    pairs = [(_extra_of(n, cases)[0], n) for n in cases if _extra_of(n, cases)[1]]
    if not pairs:
        return None

    def spread(names):
        out = {}
        for k in UNIQUENESS_KEYS + ("c_over_t",):
            v = [cases[n]["summary"]["all_parameters"]["cohesion"] / cases[n]["summary"]["all_parameters"][
                "tensile_strength"] if k == "c_over_t" else cases[n]["summary"]["all_parameters"][k] for n in names]
            out[k] = dict(min=float(min(v)), max=float(max(v)), spread_pct=100.0 * (max(v) / min(v) - 1.0),
                          values={n: float(x) for n, x in zip(names, v)})
        return out

    without, with_ = [a for a, _ in pairs], [b for _, b in pairs]
    groups = {}  # starts that share gamma: does the extra target pin the other parameters at one gamma?
    for a, b in pairs:
        groups.setdefault(float(cases[a]["summary"]["all_parameters"]["gamma"]), []).append((a, b))
    same = {f"{g:g}": dict(starts=[a for a, _ in ab], without=spread([a for a, _ in ab]),
                           with_extra=spread([b for _, b in ab])) for g, ab in groups.items() if len(ab) > 1}
    return dict(starts=without, same_gamma=same, extra=sorted({k for n in with_ for k in _extra_of(n, cases)[1]}),
                without=spread(without),
                with_extra=spread(with_),
                converged_without={n: bool(cases[n]["summary"]["converged"]) for n in without},
                converged_with={n: bool(cases[n]["summary"]["converged"]) for n in with_},
                uts_without={n: cases[n]["summary"].get("uts_mean") for n in without})


def uniqueness_text(u):
    """Markdown: the parameter spread over the starts, without and with the extra target."""
    names = {"cohesion": "c", "tensile_strength": "t", "young": "E", "gamma": "γ", "c_over_t": "c/t"}
    same = u.get("same_gamma") or {}
    lines = [f"### Non-uniqueness: {len(u['starts'])} starts ({', '.join(u['starts'])}) without and with "
             f"the target(s) {', '.join(u['extra'])}", "",
             "Spread = max / min - 1 of each calibrated parameter over the starts"
             + (" (all starts; then the starts that share γ)." if same else "."), "",
             "| parameter | spread without [%] | spread with [%] |"
             + "".join(f" γ = {g}: without [%] | γ = {g}: with [%] |" for g in same),
             "|---|---|---|" + "---|---|" * len(same)]
    for k in UNIQUENESS_KEYS + ("c_over_t",):
        lines.append(f"| {names[k]} | {u['without'][k]['spread_pct']:.1f} | {u['with_extra'][k]['spread_pct']:.1f} |"
                     + "".join(f" {s['without'][k]['spread_pct']:.1f} | {s['with_extra'][k]['spread_pct']:.1f} |"
                               for s in same.values()))
    ok_x = all(u["converged_with"].values())
    lines += ["", f"Converged: without {sum(u['converged_without'].values())}/{len(u['starts'])}, with "
                  f"{sum(u['converged_with'].values())}/{len(u['starts'])}."]
    if ok_x:
        red = [names[k] for k in UNIQUENESS_KEYS + ("c_over_t",)
               if u["with_extra"][k]["spread_pct"] < 0.5 * u["without"][k]["spread_pct"]]
        lines.append("The extra target narrows the spread of " + (", ".join(red) if red else "no parameter")
                     + " over all starts to less than half; a parameter fixed by a start (γ) stays where the "
                     "start put it.")
    else:
        missed = [n for n, ok in u["converged_with"].items() if not ok]
        lines.append(f"With the extra target {', '.join(missed)} missed the targets within max_evaluations (best "
                     "evaluation kept): at the start's γ the free parameters did not reach every target together, "
                     "so the spreads above compare best evaluations, not solutions. The ratio UCS/UTS is set mostly "
                     "by γ (premise study): free γ (calibrate.free) to meet both strengths.")
    return "\n".join(lines)


def _case_radius(summary):
    return float(summary["packing"]["radius"])
