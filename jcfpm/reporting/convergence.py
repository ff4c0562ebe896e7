"""Does the response converge as the particles get finer?  The size study against resolution D/d.

The thesis (section 5.2) ran 1.25 to 0.5 mm and says that "after a certain resolution of the model,
further decrease in particle size does not affect the material response".  :func:`size_table` gives,
per radius of a study that varies ``radius``, the seeds, the UCS, the strain at peak and the modulus
(mean and sample std over the seeds) and the resolution D/d (specimen diameter over particle
diameter, D from the run's stress area).  :func:`convergence` answers the claim from it:

- the change of the mean UCS between the two finest radii against the seed scatter of that
  difference, ``sqrt(s^2/n_1 + s^2/n_2)`` with ``s`` the pooled within-radius std (the radii with two
  or more seeds; a radius of one seed has no scatter of its own).  The UCS *levels off* where the
  change is within twice that scatter, and is *still changing* otherwise;
- the trend's limit: a least-squares fit ``UCS = UCS_inf + a h^p`` over every radius, ``h = d/D``,
  ``p`` in [0.25, 4], each mean weighted by its standard error (from the pooled ``s``).  With four or
  more radii it is an extrapolation to ``h = 0``; it says what the trend points to, not a measurement.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .tables import sample_std

OK = ("ok",)  # runs that passed their peak (a max_strain run's peak is a lower bound)


def size_table(df, study="size"):
    """One row per radius of ``study`` (the runs table of ``summary.h5``): radius [mm], seeds, D/d, spheres,
    UCS [MPa], strain at peak, E [GPa] (mean, std over seeds; runs that passed their peak), finest first."""
    d = df[(df.study == study) & df.status.isin(OK)]
    rows = []
    for r, g in d.groupby("radius"):
        area = g["stress_area"].mean() if "stress_area" in g else math.nan
        diameter = math.sqrt(4.0 * area / math.pi) if area == area else math.nan  # a box: of the same area
        rows.append(dict(radius_mm=1e3 * r, seeds=len(g), resolution=diameter / (2.0 * r),
                         n_particles=float(g.n_particles.mean()),
                         ucs_mpa=g.ucs.mean() / 1e6, ucs_mpa_std=sample_std(g.ucs) / 1e6,
                         strain_at_peak=g.strain_at_peak.mean(), strain_at_peak_std=sample_std(g.strain_at_peak),
                         young_gpa=g.young_modulus.mean() / 1e9, young_gpa_std=sample_std(g.young_modulus) / 1e9))
    return pd.DataFrame(rows).sort_values("radius_mm").reset_index(drop=True) if rows else pd.DataFrame()


def read_size_table(csv_path):
    """:func:`size_table`'s rows back from the CSV it was written to (``size_convergence.csv``: SI columns,
    ``radius`` [m], ``ucs`` [Pa], ``young_modulus`` [Pa]), in its own units (mm, MPa, GPa)."""
    from .tables import read_table

    t = read_table(csv_path)
    if t.empty:  # a size study without a run that passed its peak
        return pd.DataFrame()
    out = pd.DataFrame(dict(radius_mm=1e3 * t.radius, seeds=t.seeds, resolution=t.resolution,
                            n_particles=t.n_particles, ucs_mpa=t.ucs / 1e6, ucs_mpa_std=t.ucs_std / 1e6,
                            strain_at_peak=t.strain_at_peak, strain_at_peak_std=t.strain_at_peak_std,
                            young_gpa=t.young_modulus / 1e9, young_gpa_std=t.young_modulus_std / 1e9))
    return out.sort_values("radius_mm").reset_index(drop=True)


def pooled_std(t, col="ucs_mpa"):
    """The pooled within-radius sample std of ``col`` over the radii with two or more seeds (NaN: none)."""
    m = t[t.seeds > 1]
    dof = float((m.seeds - 1).sum())
    return math.sqrt(float(((m.seeds - 1) * m[f"{col}_std"] ** 2).sum()) / dof) if dof > 0 else math.nan


def convergence(t):
    """The answer to the thesis' claim from :func:`size_table`'s rows: a dict with the finest two radii [mm],
    their UCS change [MPa] and [%], its seed scatter [MPa], ``levels_off`` (bool, None without a scatter), the
    fit ``ucs_inf_mpa``, ``a``, ``p`` (None with fewer than four radii) and ``text``, a sentence."""
    if len(t) < 2:
        return dict(text="fewer than two radii: no convergence to judge", levels_off=None)
    s = pooled_std(t)
    f, c = t.iloc[0], t.iloc[1]  # finest, next
    change = f.ucs_mpa - c.ucs_mpa
    scatter = s * math.sqrt(1.0 / f.seeds + 1.0 / c.seeds) if s == s else math.nan
    levels = None if scatter != scatter else bool(abs(change) <= 2.0 * scatter)
    out = dict(finest_mm=float(f.radius_mm), next_mm=float(c.radius_mm), resolution_finest=float(f.resolution),
               change_mpa=float(change), change_pct=float(100.0 * change / c.ucs_mpa), scatter_mpa=scatter,
               pooled_std_mpa=s, levels_off=levels, ucs_inf_mpa=None, a=None, p=None)
    if len(t) >= 4 and s == s:
        from scipy.optimize import curve_fit

        h = 1.0 / t.resolution.to_numpy()
        if not np.all(np.isfinite(h)):
            h = 2.0 * t.radius_mm.to_numpy()  # no stress area: d itself [mm] (the same fit, another scale of a)
        y = t.ucs_mpa.to_numpy()
        sig = s / np.sqrt(t.seeds.to_numpy())
        try:
            (u_inf, a, p), _ = curve_fit(lambda x, u, a, p: u + a * x ** p, h, y, p0=(y[0], y[-1] - y[0], 1.0),
                                         sigma=sig, bounds=([-np.inf, -np.inf, 0.25], [np.inf, np.inf, 4.0]))
            out.update(ucs_inf_mpa=float(u_inf), a=float(a), p=float(p))
        except (RuntimeError, ValueError):
            pass
    verdict = ("levels off" if levels else "is still changing" if levels is not None
               else "cannot be judged (no radius with two seeds)")
    res = (lambda r: f" (D/d {r:.0f})" if r == r else "")  # noqa: E731
    against = (f", against a seed scatter of that difference of {scatter:.2f} MPa" if scatter == scatter else "")
    text = (f"From {c.radius_mm:g}{res(c.resolution)} to {f.radius_mm:g} mm{res(f.resolution)} the mean UCS moves "
            f"{change:+.2f} MPa ({out['change_pct']:+.1f} %){against}: the UCS {verdict}"
            + (f" at D/d {f.resolution:.0f}" if f.resolution == f.resolution else ""))
    if out["ucs_inf_mpa"] is not None:
        text += (f"; the trend UCS = UCS_inf + a (d/D)^p over the {len(t)} radii extrapolates to "
                 f"{out['ucs_inf_mpa']:.2f} MPa (p = {out['p']:.2f})")
    out["text"] = text + "."
    return out


def plot_convergence(t, png):
    """The size study against resolution: UCS, strain at peak and E against D/d (:func:`size_table`'s rows),
    each radius at its seed mean with its seed std as error bar (none for a radius of one seed) and its
    radius and seeds beside it; on the UCS panel the fit of :func:`convergence` and its limit UCS_inf, and
    the seed-scatter band of the finest radius' change.  PNG and PDF."""
    from .figures import pyplot, save_figure

    plt = pyplot()

    c = convergence(t)
    x = t.resolution.to_numpy()
    if not np.all(np.isfinite(x)):
        x = 1.0 / (2.0 * t.radius_mm.to_numpy())  # no stress area: 1/d [1/mm], the same order
        xlabel = "1 / particle diameter [1/mm], log scale"
    else:
        xlabel = "D/d (specimen / particle diameter) [-], log scale"
    fig, axes = plt.subplots(1, 3, figsize=(13.0, 4.2))
    panels = (("ucs_mpa", "UCS [MPa]"), ("strain_at_peak", "strain at peak [-]"), ("young_gpa", "E (secant) [GPa]"))
    for ax, (col, label) in zip(axes, panels):
        err = t[f"{col}_std"].to_numpy(dtype=float)
        ax.errorbar(x, t[col], yerr=np.where(np.isfinite(err), err, 0.0), marker="o", capsize=3, color="C0",
                    label="jcfpm, seed mean ± std")
        if col == "ucs_mpa":
            for xi, (_, r) in zip(x, t.iterrows()):
                ax.annotate(f"{r.radius_mm:g} mm\n{int(r.seeds)} seed" + ("s" if r.seeds != 1 else ""),
                            (xi, r[col]), textcoords="offset points", xytext=(0, 10), ha="center", fontsize=7,
                            color="0.3")
        ax.set_xscale("log")
        ax.set_xticks(x, [f"{v:.3g}" for v in x])
        ax.minorticks_off()
        ax.margins(x=0.1, y=0.15)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    ax = axes[0]
    if c.get("ucs_inf_mpa") is not None:
        xs = np.geomspace(0.8 * x.min(), 1.5 * x.max(), 200)
        ax.plot(xs, c["ucs_inf_mpa"] + c["a"] * (1.0 / xs) ** c["p"], "C1-",
                label=f"fit UCS_inf + a (d/D)^p, p = {c['p']:.2f}")
        ax.axhline(c["ucs_inf_mpa"], color="C1", ls="--", lw=1, label=f"UCS_inf = {c['ucs_inf_mpa']:.2f} MPa")
    if c.get("scatter_mpa") is not None and c["scatter_mpa"] == c["scatter_mpa"] and len(t) >= 2:
        nxt = t.iloc[1].ucs_mpa
        ax.axhspan(nxt - 2 * c["scatter_mpa"], nxt + 2 * c["scatter_mpa"], color="0.6", alpha=0.2,
                   label="next radius ± 2 × scatter of the change")
    ax.legend(fontsize=7)
    verdict = {True: "levels off", False: "is still changing",
               None: "cannot be judged (no radius with two seeds)"}[c.get("levels_off")]
    fig.suptitle(f"Size study against resolution: the UCS {verdict} at the finest radius "
                 "(thesis 5.2: finer particles stop changing the response)", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, png)
