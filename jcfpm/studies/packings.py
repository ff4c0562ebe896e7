"""Thesis packing tables and pictures regenerated from :mod:`jcfpm.specimen.packing`.

Table 4.2 (random, mono-disperse: count and solid fraction against radius), Table 5.2 /
Fig. 5.19 (random against hexagonal), Fig. 4.1 (solid fraction against radius), the
mid-plane slices of Fig. 5.11-5.18 and the fuzz packings of Fig. 5.21-5.23 (slice and
radius histogram).  Reference values: thesis (../shared/seed, Tables 4.2 and 5.2) and
Yade 2023.02a measured on the same cylinder (shared/reference/yade/NOTES.md).

This module writes the CSV, Markdown and PNG outputs it is asked for; the packings
themselves come from :func:`jcfpm.specimen.packing.make_packing`.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..reporting import thesis
from ..reporting.tables import md_table, write_table
from ..specimen import coordination, make_packing, radius_histogram

RADII = (0.25e-3, 0.5e-3, 0.75e-3, 1.0e-3, 1.25e-3)
"""Thesis radii [m]."""
FUZZES = (0.2, 0.4, 0.6)
"""Thesis fuzz coefficients [-] (Fig. 5.21-5.23, at r = 1.25 mm)."""

# radius [mm] -> (count, solid fraction [%]) for the 50 x 100 mm cylinder (thesis Tables 4.2, 5.2)
THESIS_RANDOM = dict(thesis.TABLE_4_2)
THESIS_HEXAGONAL = {r: (None, hexa) for r, (_, hexa) in thesis.TABLE_5_2.items()}
YADE_RANDOM = {0.75: (56612, 51.0), 1.0: (23262, 49.6), 1.25: (11582, 48.3)}
YADE_HEXAGONAL = {0.5: (263054, 70.1), 0.75: (76586, 68.9), 1.0: (31110, 66.4),
                  1.25: (15648, 65.2)}
YADE_COORDINATION = {1.4: 10.7, 1.45: 11.6}
"""Bond coordination of Yade's 1.25 mm random packing (NOTES.md)."""
GAMMAS = (1.4, 1.45)


def _mm(r):
    return round(r * 1e3, 6)


def packing_row(method, radius, fuzz=0.0, seed=1, gammas=GAMMAS, **specimen):
    """Generate one packing and measure it.

    Returns (row dict, positions (n, 3) [m], radii (n,) [m]); the row holds radius_mm,
    method, fuzz, seed, n, solid_fraction_pct, time_s [s], coordination at each gamma,
    and the thesis / Yade references with our differences where they exist.
    """
    t0 = time.perf_counter()
    pos, rad, attrs = make_packing(method, radius, fuzz=fuzz, seed=seed, **specimen)
    dt = time.perf_counter() - t0
    rmm = _mm(radius)
    row = dict(radius_mm=rmm, method=method, fuzz=fuzz, seed=seed, n=attrs["n_particles"],
               solid_fraction_pct=round(100 * attrs["solid_fraction"], 3), time_s=round(dt, 2))
    for g in gammas:
        row[f"coordination_g{g:g}"] = round(coordination(pos, rad, g), 3)
    if fuzz == 0.0 and specimen.get("shape", "cylinder") == "cylinder" and \
            specimen.get("diameter", 0.05) == 0.05 and specimen.get("height", 0.1) == 0.1:
        ref = (THESIS_RANDOM if method == "random" else THESIS_HEXAGONAL if method == "hexagonal"
               else {}).get(rmm, (None, None))
        yade = (YADE_RANDOM if method == "random" else YADE_HEXAGONAL if method == "hexagonal"
                else {}).get(rmm, (None, None))
        row.update(thesis_n=ref[0], thesis_pct=ref[1], yade_n=yade[0], yade_pct=yade[1])
        if ref[0]:
            row["n_diff_pct"] = round(100 * (row["n"] / ref[0] - 1), 2)
        if ref[1] is not None:
            row["pct_diff_pp"] = round(row["solid_fraction_pct"] - ref[1], 2)
    return row, pos, rad


#: the CSV names and units of the packing rows besides the unit suffixes (jcfpm.reporting.tables.write_table)
CSV_NAMES = {"thesis_pct": "thesis_solid_fraction_pct", "yade_pct": "yade_solid_fraction_pct",
             "pct_diff_pp": "solid_fraction_diff_pp"}
CSV_UNITS = {"n": ("1", "spheres"), "thesis_n": ("1", "spheres in the thesis"), "yade_n": ("1", "spheres in Yade"),
             "n_diff": ("1", "relative difference of the count from the thesis'"),
             "solid_fraction_diff": ("1", "solid fraction minus the thesis'"),
             "time_s": ("s", "time to generate the packing"),
             "histogram_counts": (None, "spheres per radius bin, space-separated"),
             "histogram_edges": ("m", "edges of the radius bins, space-separated")}


def write_csv(rows, path, columns=()):
    """Rows (list of dicts) as a table (:func:`jcfpm.reporting.tables.write_table`: SI, with its CSVW
    sidecar); the union of keys is the header, in first-seen order (``columns`` without rows)."""
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    df = pd.DataFrame([{k: r.get(k) for k in keys} for r in rows], columns=keys or list(columns))
    units = {**CSV_UNITS, **{k: ("1", f"bonds per sphere at γ = {k[len('coordination_g'):]}")
                             for k in df.columns if k.startswith("coordination_g")}}
    write_table(df, path, units=units, names=CSV_NAMES)


def markdown_table(rows, columns):
    """Markdown table: columns = [(key, header)], missing values shown as an en dash."""
    def fmt(v):
        if v is None or v == "":
            return "–"
        if isinstance(v, float):
            return f"{v:g}"
        if isinstance(v, (int, np.integer)):
            return f"{v:,}".replace(",", " ")
        return str(v)
    return md_table([h for _, h in columns], [[fmt(r.get(k)) for k, _ in columns] for r in rows]) + "\n"


# ----------------------------------------------------------------------------- figures
def plot_slice(pos, rad, path, title="", plane_y=0.0, vmin=None, vmax=None):
    """Mid-plane slice (plane y = plane_y, the x-z section through the axis) of a packing.

    Each sphere cut by the plane is drawn as its cut circle, coloured by its radius [mm].
    """
    from matplotlib.collections import EllipseCollection

    from ..reporting.figures import pyplot

    plt = pyplot()

    d = np.abs(pos[:, 1] - plane_y)
    cut = d < rad
    p, r = pos[cut], rad[cut]
    rc = np.sqrt(r * r - d[cut] ** 2)
    x, z = p[:, 0] * 1e3, p[:, 2] * 1e3
    fig, ax = plt.subplots(figsize=(4.2, 7.0))
    rmm = r * 1e3
    lo = vmin if vmin is not None else (float(rmm.min()) if len(rmm) else 0.0)
    hi = vmax if vmax is not None else (float(rmm.max()) if len(rmm) else 1.0)
    if hi <= lo:
        lo, hi = lo * 0.9, hi * 1.1
    ec = EllipseCollection(2 * rc * 1e3, 2 * rc * 1e3, np.zeros(len(rc)), units="xy",
                           offsets=np.column_stack([x, z]), offset_transform=ax.transData,
                           cmap="viridis", edgecolors="k", linewidths=0.1)
    ec.set_array(rmm)
    ec.set_clim(lo, hi)
    ax.add_collection(ec)
    if len(x):
        ax.set_xlim(min(x.min() - 2, -1), max(x.max() + 2, 1))
        ax.set_ylim(min(z.min() - 2, -1), z.max() + 2)
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
    ax.set_title(title, fontsize=9)
    cb = fig.colorbar(ec, ax=ax, shrink=0.6)
    cb.set_label("sphere radius [mm]")
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def plot_histogram(rad, path, title="", bins=12):
    """Radius histogram (number of spheres against radius [mm])."""
    from ..reporting.figures import pyplot

    plt = pyplot()

    counts, edges = radius_histogram(rad, bins)
    fig, ax = plt.subplots(figsize=(5, 3.4))
    ax.bar(edges[:-1] * 1e3, counts, width=np.diff(edges) * 1e3, align="edge", edgecolor="k")
    ax.set_xlabel("sphere radius [mm]")
    ax.set_ylabel("number of spheres [-]")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)


def plot_solid_fraction(random_rows, hex_rows, path_fig41, path_fig519):
    """Fig. 4.1 (random: ours, thesis, Yade) and Fig. 5.19 (random against hexagonal), PNG and PDF."""
    from ..reporting.figures import plot_trend

    def xy(rows):
        rows = sorted(rows, key=lambda r: r["radius_mm"])
        return [r["radius_mm"] for r in rows], [r["solid_fraction_pct"] for r in rows]

    def ref(d):
        ks = sorted(d)
        return ks, [d[k][1] for k in ks]

    xlabel, ylabel = "particle radius [mm]", "solid fraction in the cylinder [%]"
    plot_trend([("jcfpm random", *xy(random_rows), None),
                ("Yade 2023.02a randomDensePack", *ref(YADE_RANDOM), None)],
               path_fig41, xlabel, ylabel, "Fig. 4.1: solid fraction against radius (50 x 100 mm cylinder)",
               ("thesis Table 4.2 (Yade)", *ref(THESIS_RANDOM)))
    series = [("jcfpm random", *xy(random_rows), None)]
    if hex_rows:
        series.append(("jcfpm hexagonal", *xy(hex_rows), None))
    series.append(("Yade regularHexa", *ref(YADE_HEXAGONAL), None))
    plot_trend(series, path_fig519, xlabel, ylabel, "Fig. 5.19 / Table 5.2: hexagonal against random",
               ("thesis Table 5.2, hexagonal", *ref(THESIS_HEXAGONAL)))


# ----------------------------------------------------------------------------- driver
RANDOM_COLUMNS = [("radius_mm", "radius [mm]"), ("n", "N"), ("thesis_n", "thesis N"),
                  ("n_diff_pct", "ΔN [%]"), ("yade_n", "Yade N"),
                  ("solid_fraction_pct", "solid fraction [%]"), ("thesis_pct", "thesis [%]"),
                  ("pct_diff_pp", "Δ [pp]"), ("yade_pct", "Yade [%]"),
                  ("coordination_g1.4", "Z(γ=1.4)"), ("coordination_g1.45", "Z(γ=1.45)"),
                  ("time_s", "time [s]")]
HEX_COLUMNS = [("radius_mm", "radius [mm]"), ("n", "N"), ("yade_n", "Yade N"),
               ("solid_fraction_pct", "solid fraction [%]"), ("thesis_pct", "thesis Table 5.2 [%]"),
               ("pct_diff_pp", "Δ [pp]"), ("yade_pct", "Yade [%]"), ("time_s", "time [s]")]
FUZZ_COLUMNS = [("radius_mm", "radius [mm]"), ("fuzz", "fuzz"), ("n", "N"),
                ("solid_fraction_pct", "solid fraction [%]"), ("r_min_mm", "r min [mm]"),
                ("r_max_mm", "r max [mm]"), ("r_mean_mm", "r mean [mm]"),
                ("coordination_g1.4", "Z(γ=1.4)"), ("coordination_g1.45", "Z(γ=1.45)"),
                ("time_s", "time [s]")]


def run_report(outdir, radii=RADII, fuzzes=FUZZES, fuzz_radius=1.25e-3, seed=1, slices=True,
               log=print):
    """Regenerate the packing tables and figures into ``outdir``.

    Writes table_4_2_random.{csv,md}, table_5_2_hexagonal.{csv,md}, fuzz.{csv,md},
    packing_tables.md (all three), fig_4_1_solid_fraction.png, fig_5_19_random_vs_hex.png,
    slice_{random,hexagonal}_r{R}mm.png, slice_fuzz{F}_r{R}mm.png, hist_fuzz{F}_r{R}mm.png.
    Returns dict(random=rows, hexagonal=rows, fuzz=rows).
    """
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    rand_rows, hex_rows, fuzz_rows = [], [], []
    for r in sorted(radii):
        for method, rows in (("random", rand_rows), ("hexagonal", hex_rows)):
            row, pos, rad = packing_row(method, r, seed=seed)
            rows.append(row)
            log(f"{method:9s} r = {_mm(r):g} mm: N = {row['n']}, "
                f"{row['solid_fraction_pct']:.2f} %, {row['time_s']} s")
            if slices:
                plot_slice(pos, rad, out / f"slice_{method}_r{_mm(r):g}mm.png",
                           f"{_mm(r):g} mm, {method}: y = 0 section "
                           f"(N = {row['n']}, {row['solid_fraction_pct']:.1f} %)")
            del pos, rad
    for f in fuzzes:
        row, pos, rad = packing_row("random", fuzz_radius, fuzz=f, seed=seed)
        row.update(r_min_mm=round(float(rad.min()) * 1e3, 4), r_max_mm=round(float(rad.max()) * 1e3, 4),
                   r_mean_mm=round(float(rad.mean()) * 1e3, 4))
        counts, edges = radius_histogram(rad, 12)
        row["histogram_counts"] = " ".join(str(c) for c in counts)
        row["histogram_edges"] = " ".join(f"{e:.6g}" for e in edges)  # [m]
        fuzz_rows.append(row)
        log(f"random    r = {_mm(fuzz_radius):g} mm fuzz {f:g}: N = {row['n']}, "
            f"{row['solid_fraction_pct']:.2f} %")
        tag = f"fuzz{f:g}_r{_mm(fuzz_radius):g}mm"
        lo, hi = fuzz_radius * (1 - max(fuzzes)) * 1e3, fuzz_radius * (1 + max(fuzzes)) * 1e3
        plot_slice(pos, rad, out / f"slice_{tag}.png",
                   f"{_mm(fuzz_radius):g} mm, fuzz {f:g}: y = 0 section (N = {row['n']}, "
                   f"{row['solid_fraction_pct']:.1f} %)", vmin=lo, vmax=hi)
        plot_histogram(rad, out / f"hist_{tag}.png",
                       f"radii, {_mm(fuzz_radius):g} mm fuzz {f:g} (N = {row['n']})")
    write_csv(rand_rows, out / "table_4_2_random.csv", [k for k, _ in RANDOM_COLUMNS])
    write_csv(hex_rows, out / "table_5_2_hexagonal.csv", [k for k, _ in HEX_COLUMNS])
    write_csv(fuzz_rows, out / "fuzz.csv", [k for k, _ in FUZZ_COLUMNS])
    md_r = markdown_table(rand_rows, RANDOM_COLUMNS)
    md_h = markdown_table(hex_rows, HEX_COLUMNS)
    md_f = markdown_table(fuzz_rows, FUZZ_COLUMNS)
    (out / "table_4_2_random.md").write_text(md_r)
    (out / "table_5_2_hexagonal.md").write_text(md_h)
    (out / "fuzz.md").write_text(md_f)
    (out / "packing_tables.md").write_text(
        f"# Packing tables (seed {seed}, cylinder 50 x 100 mm)\n\n"
        "## Table 4.2: random, mono-disperse\n\n" + md_r +
        f"\nYade's coordination at 1.25 mm: {YADE_COORDINATION[1.4]} (γ = 1.4), "
        f"{YADE_COORDINATION[1.45]} (γ = 1.45).\n"
        "\n## Table 5.2: hexagonal\n\n" + md_h +
        f"\n## Fuzz (random, r = {_mm(fuzz_radius):g} mm)\n\n" + md_f)
    if rand_rows:
        plot_solid_fraction(rand_rows, hex_rows, out / "fig_4_1_solid_fraction.png",
                            out / "fig_5_19_random_vs_hex.png")
    return dict(random=rand_rows, hexagonal=hex_rows, fuzz=fuzz_rows)


def slice_figure(packing_file, png):
    """Mid-plane slice picture of a packing file (the plane through the specimen's y centre)."""
    from ..io import atomic_path, read_packing

    pos, rad, attrs = read_packing(packing_file)
    plane_y = 0.5 * (float(np.min(pos[:, 1] - rad)) + float(np.max(pos[:, 1] + rad)))
    title = (f"{attrs.get('generator', '')} packing, R = {1e3 * float(attrs.get('radius', rad.mean())):g} mm, "
             f"fuzz {attrs.get('fuzz', 0)}\n{len(rad)} spheres, solid fraction "
             f"{100 * float(attrs.get('solid_fraction', float('nan'))):.1f} %")
    with atomic_path(png) as tmp:
        plot_slice(pos, rad, str(tmp) + ".png", title=title, plane_y=plane_y)
        import os
        os.replace(str(tmp) + ".png", tmp)
