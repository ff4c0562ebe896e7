"""The inference's report: ``posterior.csv`` (every sample of every iteration with its weight and
outputs), ``summary.json`` (per target and per parameter the posterior mean, MAP and 90 % credible
interval, the ESS, the run count, the noise model), ``report.md``, the corner plot of the posterior and
the plot of the outputs against the targets (PNG and PDF each).

MAP: the sample of largest prior × likelihood (the prior is uniform in the cube: the largest
likelihood).  Credible intervals: the weighted 5 % and 95 % quantiles
(:func:`jcfpm.studies.infer.smc.weighted_quantile`).  Errors against a target: relative, ``(y - T) / T``
(the curve: its misfit).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...io import atomic_path
from ...reporting.tables import json_safe, write_table
from . import smc
from .config import TARGETS
from .outputs import posterior_of, units_of, write_json

#: how the figures and the report show a parameter or an output: (symbol, scale to the shown unit, unit shown)
SHOWN = {"young": ("E", 1e-9, "GPa"), "poisson": ("ν", 1.0, "-"), "tensile_strength": ("t", 1e-6, "MPa"),
         "cohesion": ("c", 1e-6, "MPa"), "friction_deg": ("φ_b", 1.0, "°"), "gamma": ("γ", 1.0, "-"),
         "ucs": ("UCS", 1e-6, "MPa"), "strain_at_peak": ("ε at peak", 1.0, "-"),
         "young_modulus": ("E_sec", 1e-9, "GPa"), "poisson_ratio": ("ν_spec", 1.0, "-"),
         "uts": ("UTS", 1e-6, "MPa"), "f_sp": ("f_sp", 1e-6, "MPa"), "k": ("k", 1.0, "-"),
         "curve": ("curve misfit", 1.0, "-")}
NOISE_FORMULA = ("sigma_i^2 = s_i^2 / n_seeds + u_i^2; s_i: root mean square over the samples of each sample's "
                 "relative sample std over its seeds (curve: the std of the seeds' misfits); u_i: the stated "
                 "relative uncertainty")
WEIGHTS_FORMULA = ("w_k ∝ prior(z_k) L(z_k) / q_mix(z_k), q_mix = Σ_t (N_t / N_total) q_t, q_0 the uniform prior, "
                   "q_t (t >= 1) the weighted Gaussian KDE of iterations 0..t-1 truncated to the prior box; "
                   "L = Π_i N(e_i; 0, sigma_i²), e_i the relative error of target i")


def label(name):
    sym, _, unit = SHOWN[name]
    return f"{sym} [{unit}]"


def shown(name, v):
    return float(v) * SHOWN[name][1]


def posterior_table(s, df, post):
    """``posterior.csv``'s rows: iteration, sample, the free parameters, weight, log-likelihood, every
    output's seed mean and std and the seeds that gave it."""
    cols = ["iteration", "sample", *s["free"]]
    out = df[cols].copy()
    out["weight"] = post["weights"]
    out["log_likelihood"] = post["log_likelihood"]
    out["log_q_mix"] = post["log_q_mix"]
    for name in s["targets"]:
        for c in (name, f"{name}_std", f"{name}_seeds"):
            out[c] = df[c].to_numpy()
    out["wall_time_s"] = df["wall_time_s"].to_numpy(float)
    return out


def summarise(s, df, proposals, counts, post):
    """``summary.json``'s content (module docstring)."""
    w = post["weights"]
    imap = int(np.argmax(post["log_likelihood"]))
    params = {}
    for name, spec in s["free"].items():
        x = df[name].to_numpy(float)
        ws = smc.weighted_summary(x, w)
        params[name] = {"unit": spec["unit"], "scale": spec["scale"], "range": spec["range"], "mean": ws["mean"],
                        "std": ws["std"], "map": float(x[imap]), "interval_90": ws["interval"]}
    targets = {}
    for name, t in s["targets"].items():
        y = df[name].to_numpy(float)
        ws = smc.weighted_summary(y, w)
        err = (lambda v: v) if name == "curve" else (lambda v: (v - t["value"]) / t["value"])  # noqa: E731
        nm = post["noise"][name]
        seen = y[np.isfinite(y)]
        errs = np.array([err(float(v)) for v in seen])
        # what the samples reached at all, whatever their weight: a target outside this range is met by no
        # sample, so the posterior's compromise, not the data's noise, sets its error
        reach = {"samples_min": float(seen.min()) if len(seen) else None,
                 "samples_max": float(seen.max()) if len(seen) else None,
                 "closest_error": float(errs[np.argmin(np.abs(errs))]) if len(seen) else None,
                 "within_samples": bool(len(seen) and seen.min() <= t["value"] <= seen.max())}
        targets[name] = {"unit": t["unit"], "value": t["value"], "uncertainty": t["uncertainty"],
                         "seed_scatter": nm["seed_scatter"], "sigma": nm["sigma"],
                         "posterior_mean": ws["mean"], "posterior_std": ws["std"], "interval_90": ws["interval"],
                         "map": float(y[imap]), "error_map": err(float(y[imap])), "error_mean": err(ws["mean"]),
                         **reach, **({"file": t["file"], "post_peak": t["post_peak"]} if name == "curve" else {})}
    it = df["iteration"].to_numpy(int)
    iterations = []
    for t, (q, n) in enumerate(zip(proposals, counts)):
        iterations.append({"iteration": t, "samples": int(n), "proposal": "prior (scrambled Sobol)" if q["kind"] == "prior"
                           else "weighted Gaussian KDE of the iterations before, truncated to the box",
                           "draws": q.get("draws"), "box_mass": q.get("box_mass"), "fitted_to": q.get("fitted_to"),
                           "weight_share": float(w[it == t].sum())})
    valid = np.isfinite(post["log_likelihood"])
    div = df["diverged_runs"].fillna(0).to_numpy(int) if "diverged_runs" in df else np.zeros(len(df), int)
    return {
        "diverged": {"runs": int(div.sum()), "samples": int(np.count_nonzero(div)),
                     "note": "a run that diverged gives no output, so its sample has likelihood 0: a numerical "
                             "failure, not evidence against its parameters (lower params.dt_safety, or narrow the "
                             "prior box)"},
        "ess": post["ess"], "samples": int(len(df)), "samples_with_outputs": int(valid.sum()),
        "runs": int(df["runs"].sum()), "wall_time_s": float(df["wall_time_s"].sum()),
        "map": {"iteration": int(df["iteration"].iloc[imap]), "sample": int(df["sample"].iloc[imap]),
                "log_likelihood": float(post["log_likelihood"][imap]),
                "parameters": {k: params[k]["map"] for k in params}},
        "parameters": params, "targets": targets,
        "noise_model": {"formula": NOISE_FORMULA, "n_seeds": s["seeds"],
                        "targets": {k: {kk: v[kk] for kk in ("seed_scatter", "uncertainty", "sigma", "samples")}
                                    for k, v in post["noise"].items()}},
        "weights": WEIGHTS_FORMULA, "prior": "uniform in the sampling space (log-uniform for scale: log) on the box",
        "iterations": iterations,
        "settings": {k: s[k] for k in ("packing", "seeds", "samples_per_iteration", "iterations", "sampler_seed",
                                       "tests", "confining_pressures")},
    }


def pinning(s, df, proposals, counts):
    """Which targets pin which parameters: for each target alone (and for all of them), each free
    parameter's 90 % credible interval as a fraction of its prior's in the sampling space (1: the data
    say nothing; 0.1: a tenth of the prior range is left), from the same samples reweighted with that
    target's likelihood alone (no new run; the samples were drawn for the joint posterior, so a single
    target's wider posterior is seen through fewer samples: its ESS is given).  ``{set: {"ess", name:
    fraction}}``, ``set`` a target's name or ``"all"``."""
    from .outputs import history_arrays

    mean, std, n_valid, z = history_arrays(s, df)
    sets = {name: {name: t} for name, t in s["targets"].items()}
    if len(sets) > 1:
        sets["all"] = dict(s["targets"])
    out = {}
    for key, targets in sets.items():
        post = smc.weigh(targets, s["seeds"], mean, std, n_valid, z, proposals, counts)
        row = {"ess": post["ess"]}
        for j, name in enumerate(s["free"]):
            lo, hi = smc.weighted_quantile(z[:, j], post["weights"], [0.05, 0.95])
            row[name] = float(hi - lo) / 0.9  # a uniform prior's 90 % interval spans 0.9 of the cube
        out[key] = row
    return out


def _fmt(name, v):
    return "—" if v is None or not math.isfinite(v) else f"{shown(name, v):.4g}"


def report_text(summary):
    """``report.md``: the parameters and the targets, the noise model, the iterations."""
    s = summary
    lines = ["# Inference: the posterior of the free micro parameters", "",
             f"{s['samples']} samples in {len(s['iterations'])} iterations ({s['runs']} runs, {s['wall_time_s']:.0f} s "
             f"of runs), {s['samples_with_outputs']} with every output; effective sample size **{s['ess']:.1f}**. "
             f"MAP: iteration {s['map']['iteration']}, sample {s['map']['sample']}.", ""]
    dv = s.get("diverged", {})
    if dv.get("runs"):
        lines += [f"**Warning: {dv['runs']} runs of {dv['samples']} samples diverged** ({dv['note']}).", ""]
    lines += [
             "| parameter | scale | prior range | posterior mean | MAP | 90 % interval |", "|---|---|---|---|---|---|"]
    for name, p in s["parameters"].items():
        lines.append(f"| {label(name)} | {p['scale']} | {_fmt(name, p['range'][0])}-{_fmt(name, p['range'][1])} | "
                     f"{_fmt(name, p['mean'])} | {_fmt(name, p['map'])} | {_fmt(name, p['interval_90'][0])}-"
                     f"{_fmt(name, p['interval_90'][1])} |")
    lines += ["", "| target | value | u | seed scatter s | σ | posterior mean (error) | MAP (error) | 90 % interval |",
              "|---|---|---|---|---|---|---|---|"]
    for name, t in s["targets"].items():
        sc = "—" if t["seed_scatter"] is None else f"{t['seed_scatter']:.3g}"
        lines.append(f"| {label(name)} | {_fmt(name, t['value'])} | {t['uncertainty']:.3g} | {sc} | {t['sigma']:.3g} | "
                     f"{_fmt(name, t['posterior_mean'])} ({100 * t['error_mean']:+.2f} %) | {_fmt(name, t['map'])} "
                     f"({100 * t['error_map']:+.2f} %) | {_fmt(name, t['interval_90'][0])}-"
                     f"{_fmt(name, t['interval_90'][1])} |")
    lines += ["", "What the samples reached, whatever their weight (a target outside this range is met by no sample "
              "in the prior box as sampled):", "", "| target | value | samples' range | closest sample's error |",
              "|---|---|---|---|"]
    for name, t in s["targets"].items():
        if t.get("samples_min") is None:
            continue
        if name == "curve":
            where = f"{_fmt(name, t['samples_min'])}-{_fmt(name, t['samples_max'])}"
            closest = f"{_fmt(name, t['closest_error'])}"
        else:
            where = (f"{_fmt(name, t['samples_min'])}-{_fmt(name, t['samples_max'])}"
                     + ("" if t["within_samples"] else " (target outside)"))
            closest = f"{100 * t['closest_error']:+.2f} %"
        lines.append(f"| {label(name)} | {_fmt(name, t['value'])} | {where} | {closest} |")
    if s.get("pinning"):
        names = [k for k in s["parameters"]]
        lines += ["", "Which targets pin which parameters: each parameter's 90 % interval as a fraction of its prior's "
                  "(sampling space; 1: not constrained), the same samples reweighted with one target at a time:", "",
                  "| targets | " + " | ".join(label(n) for n in names) + " | ESS |",
                  "|---|" + "---|" * (len(names) + 1)]
        for key, row in s["pinning"].items():
            lines.append(f"| {label(key) if key in SHOWN else key} | " + " | ".join(f"{row[n]:.2f}" for n in names)
                         + f" | {row['ess']:.1f} |")
    lines += ["", f"Noise model: {s['noise_model']['formula']}; n_seeds = {s['noise_model']['n_seeds']}.", "",
              "| iteration | proposal | samples | draws | mass in the box | posterior weight |", "|---|---|---|---|---|---|"]
    for i in s["iterations"]:
        lines.append(f"| {i['iteration']} | {i['proposal']} | {i['samples']} | {i['draws']} | {i['box_mass']:.3g} | "
                     f"{i['weight_share']:.3f} |")
    return "\n".join(lines) + "\n"


def _bins(spec, n=16):
    lo, hi = spec["range"]
    return np.geomspace(lo, hi, n + 1) if spec["scale"] == "log" else np.linspace(lo, hi, n + 1)


def plot_corner(s, df, post, png):
    """The corner (pair) plot: weighted 1-D histograms on the diagonal, every sample below it coloured and
    sized by its weight, the MAP marked (red), the prior box as the axes' limits."""
    from ...reporting.figures import pyplot, save_figure

    plt = pyplot()

    names = list(s["free"])
    d = len(names)
    w = post["weights"]
    imap = int(np.argmax(post["log_likelihood"]))
    order = np.argsort(w)
    fig, axes = plt.subplots(d, d, figsize=(2.3 * d + 0.8, 2.3 * d + 0.4), squeeze=False)
    sc = None
    for i, yi in enumerate(names):
        for j, xj in enumerate(names):
            ax = axes[i, j]
            if j > i:
                ax.axis("off")
                continue
            x = df[xj].to_numpy(float)
            if i == j:
                ax.hist(x, bins=_bins(s["free"][xj]), weights=w, color="tab:blue", alpha=0.8)
                ax.axvline(x[imap], color="red", lw=1.2)
                ax.set_yticks([])
            else:
                y = df[yi].to_numpy(float)
                ax.scatter(x, y, s=4, color="0.75", lw=0)
                sc = ax.scatter(x[order], y[order], s=4 + 120 * w[order] / max(w.max(), 1e-300), c=w[order],
                                cmap="viridis", lw=0)
                ax.plot(x[imap], y[imap], marker="*", color="red", ms=10, mec="k", mew=0.5, ls="none")
                _prior_axis(ax.yaxis, ax.set_ylim, ax.set_yscale, s["free"][yi], yi)
            _prior_axis(ax.xaxis, ax.set_xlim, ax.set_xscale, s["free"][xj], xj)
            ax.tick_params(axis="x", labelbottom=i == d - 1, labelrotation=45)
            ax.tick_params(axis="y", labelleft=j == 0 and i > 0)
            if i == d - 1:
                ax.set_xlabel(label(xj))
            if j == 0 and i > 0:
                ax.set_ylabel(label(yi))
    width, height = fig.get_size_inches()
    left, bottom, top = 0.85 / width, 0.95 / height, 1.0 - 0.45 / height  # room for the labels, in inches
    fig.subplots_adjust(left=left, right=1.0 - 0.15 / width, bottom=bottom, top=top, wspace=0.08, hspace=0.08)
    if sc is not None:  # in the empty upper right, a third of a cell below the top
        cax = fig.add_axes([0.58, top - 0.35 * (top - bottom) / d, 0.36, 0.1 / height])
        fig.colorbar(sc, cax=cax, orientation="horizontal", label="posterior weight of a sample")
    fig.suptitle(f"posterior: {len(df)} samples, ESS {post['ess']:.1f}; red: MAP", fontsize=10, x=0.3)
    return save_figure(fig, png)


def _prior_axis(axis, set_lim, set_scale, spec, name, n=4):
    """An axis over the prior range (log for ``scale: log``) with ``n`` ticks even in the sampling space,
    labelled in the unit shown (:data:`SHOWN`)."""
    import matplotlib.ticker as mticker

    lo, hi = spec["range"]
    if spec["scale"] == "log":
        set_scale("log")
    ticks = np.geomspace(lo, hi, n) if spec["scale"] == "log" else np.linspace(lo, hi, n)
    axis.set_ticks(ticks)
    f = SHOWN[name][1]
    axis.set_major_formatter(mticker.FuncFormatter(lambda v, _p: f"{v * f:.3g}"))
    axis.set_minor_locator(mticker.NullLocator())
    set_lim(lo, hi)


def plot_outputs(s, df, post, png):
    """Each target: the weighted distribution of the model's output (seed means), the target and its σ
    band (the likelihood's σ_i: seed scatter and stated uncertainty), the MAP's output."""
    from ...reporting.figures import pyplot, save_figure

    plt = pyplot()

    names = list(s["targets"])
    w = post["weights"]
    imap = int(np.argmax(post["log_likelihood"]))
    ncols = min(len(names), 4)
    nrows = -(-len(names) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 3.0 * nrows), squeeze=False)
    for ax in axes.flat[len(names):]:
        ax.axis("off")
    for ax, name in zip(axes.flat, names):
        t = s["targets"][name]
        y = df[name].to_numpy(float)
        ok = np.isfinite(y)
        sig = post["noise"][name]["sigma"]
        lo, hi = (0.0, sig) if name == "curve" else (t["value"] * (1 - sig), t["value"] * (1 + sig))
        ax.axvspan(shown(name, lo), shown(name, hi), color="tab:orange", alpha=0.25, label="target ± σ")
        ax.axvline(shown(name, t["value"]), color="tab:orange", lw=1.5, label="target")
        if ok.any():
            vals = shown(name, 1.0) * y[ok]
            edges = np.linspace(min(vals.min(), shown(name, lo)), max(vals.max(), shown(name, hi)), 21)
            ax.hist(vals, bins=edges, weights=w[ok], color="tab:blue", alpha=0.7, label="posterior")
            ax.hist(vals, bins=edges, weights=np.full(ok.sum(), 1.0 / ok.sum()), histtype="step", color="0.4",
                    label="all samples")
            ax.axvline(shown(name, y[imap]), color="red", ls="--", lw=1.2, label="MAP")
        ax.set_xlabel(label(name))
        ax.set_ylabel("weight")
        ax.set_title(TARGETS[name][4], fontsize=9)
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, png)


def infer_report(s, root, iterations, posterior_csv, summary_json, report_md, corner_png, outputs_png):
    """Read the ``iterations`` (a count) of the inference under ``root`` and write the report's files;
    returns the summary."""
    df, proposals, counts, post = posterior_of(s, root, list(range(int(iterations))))
    table = posterior_table(s, df, post)
    write_table(table, posterior_csv, title="inference posterior: every sample with its weight",
                units=units_of(s))
    summary = summarise(s, df, proposals, counts, post)
    summary["pinning"] = pinning(s, df, proposals, counts)
    write_json(summary_json, json_safe(summary))
    with atomic_path(Path(report_md)) as tmp:
        Path(tmp).write_text(report_text(summary))
    plot_corner(s, df, post, corner_png)
    plot_outputs(s, df, post, outputs_png)
    return summary


def read_posterior(path):
    """``posterior.csv`` as a DataFrame (units in ``attrs["units"]``)."""
    from ...reporting.tables import read_table

    return read_table(path)

