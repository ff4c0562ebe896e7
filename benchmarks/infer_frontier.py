"""What the five-target inference's samples can reach, in the model's own dimensionless terms.

Scaling c, t and E by one factor scales every stress output by it and leaves the strains as they are (a
quasi-static run), so of the five targets (UCS, strain at peak, E_sec, nu, UTS) one fixes the stress scale and
four are dimensionless: the strength ratio UCS/UTS, the curve's shape E_sec * strain at peak / UCS (1 for a
straight line to the peak, 3.47 for the laboratory curve with Eurocode 2's modulus), the specimen's Poisson's
ratio and the strain at peak.  This script reads the samples of one or more ``posterior.csv`` (every sample of
every iteration, whatever its weight), and draws the shape ratio against nu and against UCS/UTS with the targets,
and states, for the samples within a band of nu around the target, the largest shape ratio they reached.

    python benchmarks/infer_frontier.py POSTERIOR.csv [POSTERIOR.csv ...] --label NAME [--label NAME ...]
           [--nu 0.2 --nu-band 0.01] [--out benchmarks/results/inference_frontier]
           [--figure docs/figures/calibration/inference_frontier_concrete.png]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))

#: the targets of config/infer_concrete.yaml
TARGETS = dict(ucs=13.7206e6, strain_at_peak=0.00197, young_modulus=24.19e9, poisson_ratio=0.2, uts=1.72e6)


def ratios(df):
    df = df.copy()
    df["strength_ratio"] = df["ucs"] / df["uts"]
    df["shape_ratio"] = df["young_modulus"] * df["strain_at_peak"] / df["ucs"]
    return df


def main(argv=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    from jcfpm.reporting.figures import save_figure

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("posterior", nargs="+")
    ap.add_argument("--label", action="append", default=[])
    ap.add_argument("--nu", type=float, default=TARGETS["poisson_ratio"])
    ap.add_argument("--nu-band", type=float, default=0.01)
    ap.add_argument("--out", default=str(HERE / "results" / "inference_frontier"))
    ap.add_argument("--figure", default=str(HERE.parent / "docs" / "figures" / "calibration" /
                                            "inference_frontier_concrete.png"))
    a = ap.parse_args(argv)
    labels = a.label + [Path(p).parent.name for p in a.posterior[len(a.label):]]
    t = TARGETS
    target_shape = t["young_modulus"] * t["strain_at_peak"] / t["ucs"]
    target_strength = t["ucs"] / t["uts"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6))
    summary = dict(targets=dict(shape_ratio=target_shape, strength_ratio=target_strength, nu=a.nu,
                                strain_at_peak=t["strain_at_peak"]), sets={})
    markers = "os^D"
    for k, (path, label) in enumerate(zip(a.posterior, labels)):
        df = ratios(pd.read_csv(path))
        df = df[df["shape_ratio"].notna() & df["poisson_ratio"].notna()]
        band = df[(df["poisson_ratio"] - a.nu).abs() <= a.nu_band]
        best = band.loc[band["shape_ratio"].idxmax()] if len(band) else None
        summary["sets"][label] = dict(
            samples=int(len(df)), shape_ratio_max=float(df["shape_ratio"].max()),
            nu_min=float(df["poisson_ratio"].min()), in_nu_band=int(len(band)),
            band_shape_ratio_max=float(best["shape_ratio"]) if best is not None else None,
            band_best=({c: float(best[c]) for c in ("cohesion", "tensile_strength", "young", "gamma", "poisson",
                                                   "ucs", "strain_at_peak", "young_modulus", "poisson_ratio", "uts",
                                                   "strength_ratio", "shape_ratio") if c in best}
                       if best is not None else None))
        sc = axes[0].scatter(df["poisson_ratio"], df["shape_ratio"], c=df["strength_ratio"], cmap="viridis",
                             vmin=4, vmax=12, marker=markers[k % 4], s=28, edgecolors="k", linewidths=0.3,
                             label=f"{label} ({len(df)} samples)")
        axes[1].scatter(df["strength_ratio"], df["shape_ratio"], c=df["poisson_ratio"], cmap="plasma", vmin=0.17,
                        vmax=0.26, marker=markers[k % 4], s=28, edgecolors="k", linewidths=0.3, label=label)
    axes[0].axvspan(a.nu - a.nu_band, a.nu + a.nu_band, color="0.85", zorder=0)
    for ax, x in ((axes[0], a.nu), (axes[1], target_strength)):
        ax.plot([x], [target_shape], marker="*", color="red", ms=16, ls="none", label="targets (lab, EC2)")
        ax.grid(alpha=0.3)
    axes[0].set_xlim(0.165, 0.265)  # the few samples beyond (ks/kn near the box's lower end) are counted below
    outside = sum(int(((ratios(pd.read_csv(p))["poisson_ratio"] > 0.265)).sum()) for p in a.posterior)
    if outside:
        axes[0].text(0.02, 0.98, f"{outside} sample(s) with ν > 0.265 not shown", transform=axes[0].transAxes,
                     ha="left", va="top", fontsize=8)
    axes[0].set_xlabel("specimen Poisson's ratio ν [-]")
    axes[1].set_xlabel("UCS / UTS [-]")
    for ax in axes:
        ax.set_ylabel("E_sec · strain at peak / UCS [-]")
    axes[0].legend(fontsize=7, loc="lower right")
    fig.colorbar(sc, ax=axes[0], label="UCS / UTS [-]")
    fig.colorbar(axes[1].collections[0], ax=axes[1], label="ν [-]")
    fig.suptitle("Five-target inference: what the samples reach (grey: ν within the band of the target)")
    fig.tight_layout()
    save_figure(fig, a.figure)
    Path(a.out + ".json").write_text(json.dumps(summary, indent=1))
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
