"""Measures of one stress-strain curve: the smoothed tangent modulus, the initial slope, where the
slope drops, the knee of a two-segment fit and the local maxima.  Strain [-], stress and moduli [Pa],
compression positive."""
from __future__ import annotations

import numpy as np
import pandas as pd

from ...scenes.analysis import peak


#: default smoothing window of the tangent modulus [-] (strain)
TANGENT_WINDOW = 1e-4
#: initial slope: median tangent modulus between these fractions of the peak stress, rising branch
INITIAL_RANGE = (0.1, 0.3)
#: fractions of the initial slope whose first crossing is reported
DROP_FRACTIONS = (0.9, 0.75, 0.5)
#: a local maximum counts when the stress falls by this fraction of the peak stress before rising above it
PROMINENCE = 0.03


def tangent_modulus(strain, stress, window=TANGENT_WINDOW):
    """Smoothed tangent modulus [Pa] of a stress-strain curve.

    At each sample, the slope of the least-squares line through the samples within
    ``window / 2`` of its strain (``window`` in strain units [-]); NaN where fewer than three
    samples fall in the window.  strain : (n,) [-]; stress : (n,) [Pa]; returns (n,) [Pa].
    """
    eps = np.asarray(strain, dtype=float)
    sig = np.asarray(stress, dtype=float)
    out = np.full(len(eps), np.nan)
    half = 0.5 * window
    for i, e in enumerate(eps):
        k = np.abs(eps - e) <= half
        if np.count_nonzero(k) < 3:
            continue
        x = eps[k] - eps[k].mean()
        if not np.any(x):
            continue
        out[i] = float(np.sum(x * (sig[k] - sig[k].mean())) / np.sum(x * x))
    return out


def _rising_index(stress, fraction, k_peak):
    """First index before ``k_peak`` where the stress reaches ``fraction`` of the peak (k_peak if never)."""
    above = np.nonzero(stress[: k_peak + 1] >= fraction * stress[k_peak])[0]
    return int(above[0]) if len(above) else k_peak


def initial_modulus(strain, stress, window=TANGENT_WINDOW, lo=INITIAL_RANGE[0], hi=INITIAL_RANGE[1]):
    """Initial slope [Pa]: median tangent modulus on the rising branch between ``lo`` and ``hi`` of the peak."""
    sig = np.asarray(stress, dtype=float)
    _, _, k = peak(strain, sig)
    if k < 2:
        return float("nan")
    et = tangent_modulus(strain, sig, window)
    i0, i1 = _rising_index(sig, lo, k), _rising_index(sig, hi, k)
    vals = et[i0: i1 + 1]
    vals = vals[np.isfinite(vals)]
    return float(np.median(vals)) if len(vals) else float("nan")


def slope_drop_strain(strain, stress, fraction=0.9, window=TANGENT_WINDOW, lo=INITIAL_RANGE[0],
                      hi=INITIAL_RANGE[1]):
    """Strain [-] where the tangent modulus first falls below ``fraction`` of the initial slope.

    The search starts where the stress first reaches ``lo`` of the peak (so the start of the
    test does not count) and ends at the peak; linear interpolation between the two samples
    that bracket the crossing.  NaN if the slope never falls that far before the peak.
    """
    eps = np.asarray(strain, dtype=float)
    sig = np.asarray(stress, dtype=float)
    _, _, k = peak(eps, sig)
    e0 = initial_modulus(eps, sig, window, lo, hi)
    if not np.isfinite(e0):
        return float("nan")
    et = tangent_modulus(eps, sig, window)
    level = fraction * e0
    for i in range(max(_rising_index(sig, lo, k), 1), k + 1):
        if np.isfinite(et[i]) and et[i] < level:
            a, b = et[i - 1], et[i]
            if not np.isfinite(a) or a == b:
                return float(eps[i])
            return float(eps[i - 1] + (eps[i] - eps[i - 1]) * (a - level) / (a - b))
    return float("nan")


def bilinear_knee(strain, stress, upto=0.9):
    """Continuous two-segment least-squares fit of the rising branch up to ``upto`` of the peak.

    Fits ``sigma = a + E1 eps + (E2 - E1) max(eps - eps_k, 0)`` for every sample strain
    ``eps_k`` with at least three samples on each side and keeps the best.  Returns a dict:
    ``knee_strain`` [-], ``knee_stress`` [Pa], ``slope_1`` and ``slope_2`` [Pa], ``rms`` [Pa].
    """
    eps = np.asarray(strain, dtype=float)
    sig = np.asarray(stress, dtype=float)
    _, _, k = peak(eps, sig)
    nan = {"knee_strain": np.nan, "knee_stress": np.nan, "slope_1": np.nan, "slope_2": np.nan, "rms": np.nan}
    if k < 7:
        return nan
    end = _rising_index(sig, upto, k)
    x, y = eps[: end + 1], sig[: end + 1]
    best = None
    for j in range(3, len(x) - 3):
        a = np.column_stack([np.ones_like(x), x, np.maximum(x - x[j], 0.0)])
        coef, *_ = np.linalg.lstsq(a, y, rcond=None)
        sse = float(np.sum((a @ coef - y) ** 2))
        if best is None or sse < best[0]:
            best = (sse, j, coef)
    if best is None:
        return nan
    sse, j, (c0, e1, de) = best
    return {"knee_strain": float(x[j]), "knee_stress": float(c0 + e1 * x[j]), "slope_1": float(e1),
            "slope_2": float(e1 + de), "rms": float(np.sqrt(sse / len(x)))}


def local_maxima(strain, stress, prominence=PROMINENCE):
    """Local maxima of a curve whose prominence is at least ``prominence`` of the peak stress.

    Prominence as in :func:`scipy.signal.find_peaks`: how far the stress must fall from the
    maximum before the curve climbs higher again (or ends).  Returns a DataFrame, one row per
    maximum in strain order: ``index``, ``strain`` [-], ``stress`` [Pa], ``prominence`` [Pa],
    and the lowest point before the next maximum (``trough_strain``, ``trough_stress``; NaN
    after the last one).
    """
    eps = np.asarray(strain, dtype=float)
    sig = np.asarray(stress, dtype=float)
    top = float(np.nanmax(sig)) if len(sig) else 0.0
    # a maximum at the last sample (curve cut before it fell) counts too: pad with a low end
    from scipy.signal import find_peaks  # imported here: scipy.signal costs 0.5 s to import

    idx, props = find_peaks(np.append(sig, -np.inf), prominence=prominence * top)
    rows = []
    for n, (i, p) in enumerate(zip(idx, props["prominences"])):
        row = {"index": int(i), "strain": float(eps[i]), "stress": float(sig[i]),
               "prominence": float(min(p, sig[i])), "trough_strain": np.nan, "trough_stress": np.nan}
        if n + 1 < len(idx):
            j = int(i + np.argmin(sig[i: idx[n + 1] + 1]))
            row["trough_strain"], row["trough_stress"] = float(eps[j]), float(sig[j])
        rows.append(row)
    return pd.DataFrame(rows, columns=["index", "strain", "stress", "prominence", "trough_strain", "trough_stress"])
