"""Figures (matplotlib, headless): stress-strain curves with the thesis' experiment."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .io import atomic_path  # noqa: E402

#: Pando and Flores' uniaxial test (thesis Fig. 5.3, Table 5.1): UCS 1990 psi at strain 0.00197
EXPERIMENT = {"ucs": 13.72e6, "strain_at_peak": 0.00197}


def plot_curves(curves, png, title="Uniaxial compression", experiment=True, styles=None):
    """Plot ``[(strain, stress [Pa], label), ...]`` to ``png`` (and a PDF beside it)."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    for i, (eps, sig, label) in enumerate(curves):
        kw = (styles or [{}] * len(curves))[i]
        ax.plot(eps, [s / 1e6 for s in sig], label=label, **kw)
    if experiment:
        ax.plot([EXPERIMENT["strain_at_peak"]], [EXPERIMENT["ucs"] / 1e6], "k*", ms=11,
                label="experiment, Pando & Flores (13.72 MPa at 0.00197)")
    ax.set_xlabel("axial strain [-]")
    ax.set_ylabel("axial stress [MPa]")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = Path(png)
    with atomic_path(png) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    plt.close(fig)
    return png
