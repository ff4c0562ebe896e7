"""Figures (matplotlib, headless): stress-strain curves with the thesis' experiment."""
from __future__ import annotations

import functools
from pathlib import Path

from ..io import atomic_path
from .thesis import EXPERIMENT


@functools.cache
def pyplot():
    """``matplotlib.pyplot`` on the headless Agg backend, imported on first use (importing it costs about
    0.2 s, which every Snakemake start would pay through the study registry)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def __getattr__(name):
    """``from jcfpm.reporting.figures import plt``: :func:`pyplot`, imported then."""
    if name == "plt":
        return pyplot()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def plot_curves(curves, png, title="Uniaxial compression", experiment=True, styles=None):
    """Plot ``[(strain, stress [Pa], label), ...]`` to ``png`` and a PDF beside it."""
    fig, ax = pyplot().subplots(figsize=(6.4, 4.4))
    for i, (eps, sig, label) in enumerate(curves):
        kw = (styles or [{}] * len(curves))[i]
        ax.plot(eps, [s / 1e6 for s in sig], label=label, **kw)
    _finish_stress_strain(fig, ax, png, title, experiment, fontsize=8)
    return Path(png)


def mean_curve(curves, n=200):
    """Mean and min-max band of several (strain, stress) curves on a common strain grid."""
    import numpy as np

    end = min(float(np.max(e)) for e, _ in curves)
    grid = np.linspace(0.0, end, n)
    ys = np.array([np.interp(grid, e, s) for e, s in curves])
    return grid, ys.mean(axis=0), ys.min(axis=0), ys.max(axis=0)


def sequential_colours(n, cmap="viridis"):
    """``n`` colours of a sequential colour map, in order (an ordered parameter: γ, c, fuzz, radius);
    the light yellow end is left out so that every curve stays visible on white."""
    import numpy as np

    cm = pyplot().get_cmap(cmap)
    return [cm(x) for x in (np.linspace(0.0, 0.85, n) if n > 1 else [0.35])]


def plot_study_curves(groups, png, title, experiment=True, styles=None):
    """One mean curve per group with its seed spread shaded: ``[(label, [(strain, stress), ...]), ...]``.

    ``styles``: one dict per group (``color``, ``ls``); default: sequential colours in the groups'
    order (the variants of an ordered parameter).  The legend sits beside the axes, where it
    hides no curve."""
    fig, ax = pyplot().subplots(figsize=(8.6, 4.4))
    styles = styles or [{"color": c} for c in sequential_colours(len(groups))]
    for (label, curves), st in zip(groups, styles):
        c, ls = st.get("color"), st.get("ls", "-")
        if len(curves) == 1:
            ax.plot(curves[0][0], curves[0][1] / 1e6, color=c, ls=ls, label=label)
            continue
        g, m, lo, hi = mean_curve(curves)
        ax.plot(g, m / 1e6, color=c, ls=ls, label=f"{label} (mean of {len(curves)} seeds)")
        ax.fill_between(g, lo / 1e6, hi / 1e6, color=c, alpha=0.15, lw=0)
    if experiment:
        ax.plot([EXPERIMENT["strain_at_peak"]], [EXPERIMENT["ucs"] / 1e6], "k*", ms=11,
                label=f"experiment, Pando & Flores ({EXPERIMENT['ucs'] / 1e6:.2f} MPa at {EXPERIMENT['strain_at_peak']})")
    stress_strain_axes(ax, title, 7)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, frameon=False)
    fig.tight_layout()
    save_figure(fig, png)


def plot_trend(series, png, xlabel, ylabel, title, reference=None):
    """Points with error bars: ``series = [(label, x, mean, spread), ...]``; ``reference = (label, x, y)``."""
    fig, ax = pyplot().subplots(figsize=(6.0, 4.2))
    for i, (label, x, y, err) in enumerate(series):
        ax.errorbar(x, y, yerr=err, marker="o", capsize=3, color=f"C{i}", label=label)
    if reference is not None:
        lab, x, y = reference
        ax.plot(x, y, "ks--", mfc="none", label=lab)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, png)


def _finish_stress_strain(fig, ax, png, title, experiment, fontsize):
    """Experiment point, axes in MPa and strain, legend; save PNG and PDF."""
    if experiment:
        ax.plot([EXPERIMENT["strain_at_peak"]], [EXPERIMENT["ucs"] / 1e6], "k*", ms=11,
                label=f"experiment, Pando & Flores ({EXPERIMENT['ucs'] / 1e6:.2f} MPa at {EXPERIMENT['strain_at_peak']})")
    stress_strain_axes(ax, title, fontsize)
    fig.tight_layout()
    save_figure(fig, png)


def stress_strain_axes(ax, title, fontsize):
    """Axis labels (strain [-], stress [MPa]), title, grid, origin at zero, legend."""
    ax.set_xlabel("axial strain [-]")
    ax.set_ylabel("axial stress [MPa]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=fontsize)


def save_figure(fig, png):
    """Write ``fig`` as ``png`` (120 dpi) and a PDF beside it, each atomically; close it; return the PNG's path."""
    png = Path(png)
    with atomic_path(png) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    pdf = png.with_suffix(".pdf")
    with atomic_path(pdf) as tmp:
        fig.savefig(tmp, format="pdf")
    pyplot().close(fig)
    return png


def plot_calibration(curves, res, png, target_curve=None, title=None, mean_only=False, target_label=None):
    """Calibrated model (each seed thin, their mean thick) against the targets (point and/or curve).
    ``mean_only``: ``curves`` holds the mean curve alone.  ``target_curve`` (strain [-], stress [Pa]) is
    drawn dashed, labelled ``target_label``; with ``res["curve"]`` (the misfit) the misfit's strain grid
    is shaded and its value is in the legend."""
    import numpy as np

    fig, ax = pyplot().subplots(figsize=(6.4, 4.4))
    if mean_only:
        ax.plot(curves[0][0], np.asarray(curves[0][1]) / 1e6, color="C0", lw=2,
                label=f"calibrated model, mean of {res['seeds']} seeds")
    for i, (e, s) in enumerate([] if mean_only else curves):
        ax.plot(e, np.asarray(s) / 1e6, color="C0", lw=0.7, alpha=0.5, label="seeds" if i == 0 else None)
    if len(curves) > 1 and not mean_only:
        g, m, _, _ = mean_curve(curves)
        ax.plot(g, m / 1e6, color="C0", lw=2, label=f"calibrated model, mean of {len(curves)} seeds")
    if target_curve is not None:
        ax.plot(target_curve[0], np.asarray(target_curve[1]) / 1e6, "k--", lw=1.5, label=target_label or "target curve")
        c = res.get("curve")
        if c:
            ax.axvspan(0.0, c["grid_end"], color="0.5", alpha=0.08, lw=0,
                       label=f"misfit grid 0-{c['grid_end']:.5f}"
                             + (f" (to {c['post_peak']:g} of the lab peak after it)" if c.get("post_peak") else " (pre-peak)")
                             + f": misfit {c['misfit']:.3f} (tolerance {c['tolerance']:g})")
    t = res["targets"]
    if "ucs" in t and "strain_at_peak" in t:
        ax.plot([t["strain_at_peak"]], [t["ucs"] / 1e6], "r*", ms=13,
                label=f"target: {t['ucs'] / 1e6:.2f} MPa at strain {t['strain_at_peak']:.5f}")
    elif "ucs" in t:
        ax.axhline(t["ucs"] / 1e6, color="r", ls=":", label=f"target UCS {t['ucs'] / 1e6:.2f} MPa")
    ax.plot([res["strain_at_peak_mean"]], [res["ucs_mean"] / 1e6], "o", mfc="none", mec="C0", ms=9,
            label=f"model: {res['ucs_mean'] / 1e6:.2f} MPa at {res['strain_at_peak_mean']:.5f}")
    _finish_stress_strain(fig, ax, png, title or f"calibrated ({res['runs']} runs{'' if res['converged'] else ', NOT converged'})\n"
                                   f"{_param_text(res['parameters'])}",
                          experiment=False, fontsize=7)


def _param_text(p):
    """The calibrated parameters present in ``p`` in readable units: γ, c, t [MPa], E [GPa]."""
    fmt = {"gamma": lambda v: f"γ {v:.2f}", "cohesion": lambda v: f"c {v / 1e6:.2f} MPa",
           "tensile_strength": lambda v: f"t {v / 1e6:.2f} MPa", "young": lambda v: f"E {v / 1e9:.1f} GPa"}
    return ", ".join(f(p[k]) for k, f in fmt.items() if k in p)


def plot_calibration_cases(cases, main, png):
    """Non-uniqueness: mean curves of parameter sets calibrated to the same targets (left) and
    their parameters relative to the main case (right).  ``cases = {name: {summary, curve}}``."""
    import numpy as np

    fig, (ax, bx) = pyplot().subplots(1, 2, figsize=(11, 4.4), gridspec_kw={"width_ratios": [1.5, 1]})
    names = list(cases)
    for i, n in enumerate(names):
        s, c = cases[n]["summary"], cases[n]["curve"]
        ax.plot(c[:, 0], c[:, 1] / 1e6, color=f"C{i}", lw=2 if n == main else 1.3,
                label=f"{n}: {_param_text(s['all_parameters'])}\n  UCS {s['ucs_mean'] / 1e6:.2f} MPa at "
                      f"{s['strain_at_peak_mean']:.5f} ({s['runs']} runs)")
    t = cases[main]["summary"]["targets"]
    if "ucs" in t and "strain_at_peak" in t:
        ax.plot([t["strain_at_peak"]], [t["ucs"] / 1e6], "k*", ms=12, label="target (experiment)")
    stress_strain_axes(ax, "Same targets, different parameter sets (mean of seeds)", 6.5)
    keys = ["gamma", "cohesion", "tensile_strength", "young"]
    ref = cases[main]["summary"]["all_parameters"]
    w = 0.8 / max(len(names), 1)
    for i, n in enumerate(names):
        p = cases[n]["summary"]["all_parameters"]
        bx.bar(np.arange(len(keys)) + (i - (len(names) - 1) / 2) * w, [p[k] / ref[k] for k in keys], w,
               color=f"C{i}", label=n)
    bx.axhline(1.0, color="k", lw=0.8)
    bx.set_xticks(range(len(keys)), ["γ", "cohesion c", "tensile t", "Young E"])
    bx.set_ylabel(f"parameter / value of case {main} [-]")
    bx.set_title("Calibrated parameters")
    bx.legend(fontsize=7)
    bx.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    save_figure(fig, png)


def plot_transfer(coarse, fine, png):
    """Thesis Fig. 5.8: the finer model with the coarse model's parameters (before), recalibrated
    to the coarse model's mean curve (after), and that curve.  Arguments: ``{summary, curve}``."""
    import numpy as np

    fig, ax = pyplot().subplots(figsize=(6.4, 4.4))
    sc, sf = coarse["summary"], fine["summary"]
    rc, rf = 1e3 * sc["packing"]["radius"], 1e3 * sf["packing"]["radius"]
    ax.plot(coarse["curve"][:, 0], coarse["curve"][:, 1] / 1e6, color="C1", lw=2,
            label=f"{rc:g} mm, calibrated ({_param_text(sc['all_parameters'])})")
    b = sf.get("baseline_curve")
    if b:
        ax.plot(b["strain"], np.asarray(b["stress"]) / 1e6, color="C0", lw=1, ls="--",
                label=f"{rf:g} mm with the {rc:g} mm parameters")
    ax.plot(fine["curve"][:, 0], fine["curve"][:, 1] / 1e6, color="C0", lw=2,
            label=f"{rf:g} mm recalibrated ({_param_text(sf['all_parameters'])})")
    t = sc["targets"]
    is_experiment = abs(t.get("ucs", 0.0) - EXPERIMENT["ucs"]) < 0.01 * EXPERIMENT["ucs"]
    _finish_stress_strain(fig, ax, png, f"Fig. 5.8: the {rf:g} mm model brought to the {rc:g} mm response\n"
                          f"({sf['runs']} runs, RMS curve misfit {100 * sf.get('curve_misfit', float('nan')):.1f} % "
                          f"of the peak)", experiment=is_experiment, fontsize=7)
