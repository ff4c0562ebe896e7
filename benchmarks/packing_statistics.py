"""Packing statistics of Yade randomDensePack packings against jcfpm's ``random`` / ``relaxed``.

Not a test.  For every packing (Yade text or jcfpm HDF5) it measures, on the 50 x 100 mm
cylinder at gamma = 1.45 unless stated:

- n, solid fraction, coordination at gamma 1.0 (real contacts: overlap >= 0) and 1.45 (bonds);
- gap distribution: (dij - ri - rj) / (ri + rj) of every pair within gamma 1.45 (histogram);
- fabric tensor of bond directions F = <n n>: its largest minus smallest eigenvalue, and Fzz;
- radial density profile: solid fraction of sphere centres' volume in 0.25 R shells from the
  lateral surface inwards (first 6 R), and the mean over the first 2 R;
- loaded layers: spheres with z - 2.2 r <= 0 or z + 2.2 r >= H (Yade's UniaxialStrainer rule):
  count and bonds per layer sphere;
- surface spheres (centre within 1.5 R of the lateral surface): mean bond coordination;
- bond-angle distribution: angles between pairs of bonds of one sphere (histogram), and the
  mean local bond-orientational order q6;
- the UCS of a run file, when one is given for the packing (``--runs``).

    python benchmarks/packing_statistics.py --yade ../shared/reference/yade/pack_random_r1.25mm*.txt \\
        --packings new:random_s{1..4}.h5 old:relaxed_s{1..4}.h5 --runs RUNDIR --out docs/packing

``--runs RUNDIR``: for a packing file X, RUNDIR/run_X.h5 (jcfpm) or RUNDIR/yade_X.h5 (Yade text)
is read for the UCS.  Writes OUT/packing_statistics.csv / .md and OUT/fig_*.png.
"""
import argparse
import csv
from pathlib import Path

import h5py
import numpy as np
try:
    from scipy.special import sph_harm_y
except ImportError:  # scipy < 1.15
    from scipy.special import sph_harm as _sh

    def sph_harm_y(n, m, theta, phi):
        return _sh(m, n, phi, theta)
from scipy.spatial import cKDTree

D, H, GAMMA = 0.05, 0.1, 1.45


def load(path):
    path = Path(path)
    if path.suffix == ".txt":
        a = np.loadtxt(path, usecols=(0, 1, 2, 3))
        return a[:, :3], a[:, 3]
    with h5py.File(path, "r") as f:
        for k in ("positions", "pos"):
            if k in f:
                return f[k][()], f["radii"][()]
    from jcfpm import io
    p = io.read_packing(path)
    return p[0], p[1]


def pairs_within(pos, rad, gamma):
    pr = cKDTree(pos).query_pairs(2 * gamma * rad.max(), output_type="ndarray")
    d = np.linalg.norm(pos[pr[:, 1]] - pos[pr[:, 0]], axis=1)
    s = rad[pr[:, 0]] + rad[pr[:, 1]]
    keep = d <= gamma * s
    return pr[keep], d[keep], s[keep]


def q6_mean(pos, pr, n):
    """Mean over spheres with >= 4 bonds of Steinhardt's local q6."""
    v = pos[pr[:, 1]] - pos[pr[:, 0]]
    v /= np.linalg.norm(v, axis=1)[:, None]
    th = np.arccos(np.clip(v[:, 2], -1, 1))
    ph = np.arctan2(v[:, 1], v[:, 0])
    q = np.zeros((n, 13), dtype=complex)
    cnt = np.bincount(pr.ravel(), minlength=n)
    for mi, m in enumerate(range(-6, 7)):
        y = sph_harm_y(6, m, th, ph)
        y_back = sph_harm_y(6, m, np.pi - th, ph + np.pi)
        np.add.at(q[:, mi], pr[:, 0], y)
        np.add.at(q[:, mi], pr[:, 1], y_back)
    ok = cnt >= 4
    qlm = q[ok] / cnt[ok, None]
    return float(np.mean(np.sqrt(4 * np.pi / 13 * np.sum(np.abs(qlm) ** 2, axis=1))))


def bond_angles(pos, pr, n, rng, max_pairs=400_000):
    """cos of angles between two bonds of one sphere (a random subset)."""
    nb = [[] for _ in range(n)]
    for a, b in pr:
        nb[a].append(b)
        nb[b].append(a)
    out = []
    for i in range(n):
        js = nb[i]
        if len(js) < 2:
            continue
        v = pos[js] - pos[i]
        v /= np.linalg.norm(v, axis=1)[:, None]
        c = v @ v.T
        iu = np.triu_indices(len(js), 1)
        out.append(c[iu])
    c = np.concatenate(out)
    if len(c) > max_pairs:
        c = rng.choice(c, max_pairs, replace=False)
    return c


def stats(pos, rad):
    n = len(rad)
    R = float(rad.mean())
    out = dict(n=n, solid_fraction_pct=100 * np.sum(4 / 3 * np.pi * rad ** 3) / (np.pi * D * D / 4 * H))
    pr1, d1, s1 = pairs_within(pos, rad, 1.0)
    out["coord_g1.0"] = 2 * len(pr1) / n
    out["mean_overlap_pct_R"] = 100 * float(np.mean(s1 - d1) / R) if len(d1) else 0.0
    pr, d, s = pairs_within(pos, rad, GAMMA)
    out["coord_g1.45"] = 2 * len(pr) / n
    gap = (d - s) / s
    out["gap_frac_below_0.05"] = float(np.mean(gap < 0.05))
    out["gap_frac_below_0.01"] = float(np.mean(gap < 0.01))
    v = (pos[pr[:, 1]] - pos[pr[:, 0]]) / d[:, None]
    F = v.T @ v / len(v)
    ev = np.linalg.eigvalsh(F)
    out["fabric_Fzz"] = float(F[2, 2])
    out["fabric_anisotropy"] = float(ev[-1] - ev[0])
    rho = np.hypot(pos[:, 0], pos[:, 1])
    depth = (D / 2 - rho) / R  # centre depth from the lateral surface [R]
    vol = 4 / 3 * np.pi * rad ** 3
    edges = np.arange(0, 6.01, 0.25)
    prof = []
    for a, b in zip(edges[:-1], edges[1:]):
        ro, ri = D / 2 - a * R, D / 2 - b * R
        m = (depth >= a) & (depth < b)
        prof.append(vol[m].sum() / (np.pi * (ro * ro - ri * ri) * H))
    out["_profile"] = (edges, np.array(prof))
    m2 = depth < 3.0
    out["surface_sf_3R_pct"] = 100 * vol[m2].sum() / (np.pi * (D ** 2 / 4 - (D / 2 - 3 * R) ** 2) * H)
    cnt = np.bincount(pr.ravel(), minlength=n)
    surf = depth < 1.5
    out["surface_coord"] = float(cnt[surf].mean())
    out["bulk_coord"] = float(cnt[depth > 4].mean())
    bot = pos[:, 2] - 2.2 * rad <= pos[:, 2].min() - rad[np.argmin(pos[:, 2])]
    zmin = (pos[:, 2] - rad).min()
    zmax = (pos[:, 2] + rad).max()
    bot = pos[:, 2] - 2.2 * rad <= zmin
    top = pos[:, 2] + 2.2 * rad >= zmax
    out["layer_bottom_n"] = int(bot.sum())
    out["layer_top_n"] = int(top.sum())
    out["layer_min_n"] = int(min(bot.sum(), top.sum()))
    out["layer_coord"] = float(cnt[bot | top].mean())
    rng = np.random.default_rng(0)
    out["_gap"] = gap
    out["_angles"] = bond_angles(pos, pr, n, rng)
    out["q6"] = q6_mean(pos, pr, n)
    return out


def ucs_of(runs, path):
    if runs is None:
        return None
    p = Path(path)
    for cand in (Path(runs) / f"run_{p.stem}.h5", Path(runs) / f"yade_{p.stem}.h5"):
        if cand.exists():
            with h5py.File(cand, "r") as f:
                return float(f.attrs["ucs"]) / 1e6
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--yade", nargs="*", default=[], help="Yade text packings")
    ap.add_argument("--packings", nargs="*", default=[], help="LABEL:path.h5 jcfpm packings")
    ap.add_argument("--runs", default=None, help="folder with run_<stem>.h5 / yade_<stem>.h5")
    ap.add_argument("--out", default="docs/packing")
    a = ap.parse_args()
    items = [("yade", p) for p in a.yade] + [tuple(s.split(":", 1)) for s in a.packings]
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, raw = [], []
    for label, path in items:
        pos, rad = load(path)
        st = stats(pos, rad)
        st["ucs_MPa"] = ucs_of(a.runs, path)
        raw.append((label, Path(path).stem, st))
        rows.append(dict(family=label, packing=Path(path).stem,
                         **{k: (round(v, 4) if isinstance(v, float) else v) for k, v in st.items()
                            if not k.startswith("_")}))
        print(rows[-1], flush=True)
    keys = list(rows[0])
    with open(out / "packing_statistics.csv", "w", newline="") as f:
        w = csv.DictWriter(f, keys)
        w.writeheader()
        w.writerows(rows)
    scal = [k for k in keys if k not in ("family", "packing", "ucs_MPa")]
    md = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    md += ["| " + " | ".join(str(r[k]) for k in keys) + " |" for r in rows]
    u = np.array([r["ucs_MPa"] if r["ucs_MPa"] is not None else np.nan for r in rows])
    ok = ~np.isnan(u)
    corr = []
    if ok.sum() >= 3:
        md += ["", "Pearson correlation with the UCS over the packings with a run:", "",
               "| statistic | r |", "|---|---|"]
        for k in scal:
            x = np.array([float(r[k]) for r in rows])[ok]
            c = float(np.corrcoef(x, u[ok])[0, 1]) if np.std(x) > 0 else float("nan")
            corr.append((k, c))
            md.append(f"| {k} | {c:+.2f} |")
    (out / "packing_statistics.md").write_text("\n".join(md) + "\n")
    plots(raw, rows, corr, out)
    print(f"wrote {out}/packing_statistics.csv, .md, fig_*.png")


def plots(raw, rows, corr, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    colours = {"yade": "k", "new": "tab:blue", "old": "tab:red"}
    fams = list(dict.fromkeys(r[0] for r in raw))
    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    bins = np.linspace(-0.03, 0.45, 97)
    for fam in fams:
        c = colours.get(fam, None)
        gaps = np.concatenate([st["_gap"] for l, _, st in raw if l == fam])
        ax[0, 0].hist(gaps, bins=bins, histtype="step", density=True, color=c, label=fam)
        ang = np.concatenate([st["_angles"] for l, _, st in raw if l == fam])
        ax[0, 1].hist(np.degrees(np.arccos(np.clip(ang, -1, 1))), bins=90, histtype="step",
                      density=True, color=c, label=fam)
        for i, (l, _, st) in enumerate([x for x in raw if x[0] == fam]):
            e, p = st["_profile"]
            ax[1, 0].plot(0.5 * (e[1:] + e[:-1]), 100 * p, color=c, alpha=0.7, label=fam if i == 0 else None)
    ax[0, 0].set_xlabel("gap (d - ri - rj) / (ri + rj), pairs within gamma 1.45")
    ax[0, 0].set_ylabel("density")
    ax[0, 0].set_yscale("log")
    ax[0, 0].legend()
    ax[0, 0].set_title("contact-gap distribution")
    ax[0, 1].set_xlabel("angle between two bonds of a sphere [deg]")
    ax[0, 1].set_title("bond-angle distribution (gamma 1.45)")
    ax[0, 1].legend()
    ax[1, 0].set_xlabel("centre depth from the lateral surface [R]")
    ax[1, 0].set_ylabel("solid fraction of the shell [%]")
    ax[1, 0].set_title("radial density profile")
    ax[1, 0].legend()
    for fam in fams:
        x = [r["n"] for r in rows if r["family"] == fam and r["ucs_MPa"] is not None]
        y = [r["ucs_MPa"] for r in rows if r["family"] == fam and r["ucs_MPa"] is not None]
        ax[1, 1].plot(x, y, "o", color=colours.get(fam), label=fam)
    ax[1, 1].set_xlabel("spheres in the cylinder")
    ax[1, 1].set_ylabel("UCS [MPa] (thesis parameters, gamma 1.45)")
    ax[1, 1].set_title("UCS against count")
    ax[1, 1].legend()
    fig.tight_layout()
    fig.savefig(out / "fig_packing_statistics.png", dpi=110)
    plt.close(fig)
    if corr:
        keys = [k for k, _ in corr][:12]
        fig, axs = plt.subplots(3, 4, figsize=(14, 9))
        for axx, k in zip(axs.ravel(), keys):
            for fam in fams:
                x = [r[k] for r in rows if r["family"] == fam and r["ucs_MPa"] is not None]
                y = [r["ucs_MPa"] for r in rows if r["family"] == fam and r["ucs_MPa"] is not None]
                axx.plot(x, y, "o", color=colours.get(fam), label=fam)
            axx.set_title(f"{k} (r = {dict(corr)[k]:+.2f})", fontsize=9)
            axx.set_ylabel("UCS [MPa]", fontsize=8)
        axs[0, 0].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(out / "fig_ucs_vs_statistics.png", dpi=100)
        plt.close(fig)


if __name__ == "__main__":
    main()
