"""Figures (matplotlib, headless): stress-strain curves with the thesis' experiment."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .io import atomic_path  # noqa: E402
from .thesis import EXPERIMENT  # noqa: E402


def plot_curves(curves, png, title="Uniaxial compression", experiment=True, styles=None):
    """Plot ``[(strain, stress [Pa], label), ...]`` to ``png`` and a PDF beside it."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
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


def plot_study_curves(groups, png, title, experiment=True):
    """One mean curve per group with its seed spread shaded: ``[(label, [(strain, stress), ...]), ...]``."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for i, (label, curves) in enumerate(groups):
        c = f"C{i % 10}"
        if len(curves) == 1:
            ax.plot(curves[0][0], curves[0][1] / 1e6, color=c, label=label)
            continue
        g, m, lo, hi = mean_curve(curves)
        ax.plot(g, m / 1e6, color=c, label=f"{label} (mean of {len(curves)} seeds)")
        ax.fill_between(g, lo / 1e6, hi / 1e6, color=c, alpha=0.2, lw=0)
    _finish_stress_strain(fig, ax, png, title, experiment, fontsize=7)


def plot_trend(series, png, xlabel, ylabel, title, reference=None):
    """Points with error bars: ``series = [(label, x, mean, spread), ...]``; ``reference = (label, x, y)``."""
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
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
    _save(fig, png)


def _finish_stress_strain(fig, ax, png, title, experiment, fontsize):
    """Experiment point, axes in MPa and strain, legend; save PNG and PDF."""
    if experiment:
        ax.plot([EXPERIMENT["strain_at_peak"]], [EXPERIMENT["ucs"] / 1e6], "k*", ms=11,
                label=f"experiment, Pando & Flores ({EXPERIMENT['ucs'] / 1e6:.2f} MPa at {EXPERIMENT['strain_at_peak']})")
    ax.set_xlabel("axial strain [-]")
    ax.set_ylabel("axial stress [MPa]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=fontsize)
    fig.tight_layout()
    _save(fig, png)


def _save(fig, png):
    png = Path(png)
    with atomic_path(png) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    pdf = png.with_suffix(".pdf")
    with atomic_path(pdf) as tmp:
        fig.savefig(tmp, format="pdf")
    plt.close(fig)
