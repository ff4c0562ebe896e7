"""Graded packings: the radii of a grading curve (a sieve table, or Fuller's curve).

A grading is the cumulative fraction by mass (volume, at one density) of particles of diameter below ``d``,
given at sieve sizes ``d_0 < d_1 < ... < d_k`` [m], from 0 at ``d_0`` (the smallest particle) to 1 at ``d_k``
(the largest), linear in ``d`` between sieves (the mass spread evenly over each sieve interval).  The number of
particles per unit diameter is then the mass density over ``d^3``, and :func:`grading_radii` gives ``n``
radii at the quantiles ``(i + 1/2) / n`` of that number distribution, largest first: the graded counterpart of
:func:`jcfpm.specimen.geometry.fuzz_radii` (deterministic, evenly spread over the distribution, as Yade's
``makeCloud`` spreads a fuzzed radius).

Sources: :func:`read_grading` (a CSV file ``size [m],passing [-]``, ``#`` comment lines; the passing fraction
non-decreasing from 0 to 1) and :func:`fuller` (Fuller and Thompson's ideal grading ``P = (d / D)^q``, truncated
below ``d_min`` and renormalised: ``P = ((d/D)^q - (d_min/D)^q) / (1 - (d_min/D)^q)``, ``q`` 0.45-0.5 for the
densest mix of a continuous grading).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputError

#: sieve points of a Fuller curve (geometrically spaced between d_min and d_max)
FULLER_POINTS = 33


def check_grading(sizes, passing, source="grading"):
    """``(sizes, passing)`` as float arrays, checked; InputError naming ``source`` and what is wrong."""
    d = np.asarray(sizes, dtype=np.float64)
    p = np.asarray(passing, dtype=np.float64)
    if d.ndim != 1 or d.shape != p.shape or len(d) < 2:
        raise InputError(f"{source}: a grading needs at least two sieve sizes, each with its passing fraction")
    if not (np.all(np.isfinite(d)) and np.all(np.isfinite(p))):
        raise InputError(f"{source}: non-finite size or passing fraction")
    if d[0] <= 0 or np.any(np.diff(d) <= 0):
        raise InputError(f"{source}: sizes must be > 0 [m] and increasing")
    if np.any(np.diff(p) < 0):
        raise InputError(f"{source}: the passing fraction must not decrease with the size")
    if p[0] != 0.0 or p[-1] != 1.0:
        raise InputError(f"{source}: the passing fraction must run from 0 at the smallest size (d_min) to 1 at the "
                         f"largest (d_max); got {p[0]:g} and {p[-1]:g}")
    return d, p


def read_grading(path):
    """``(sizes [m], passing [-])`` of a grading CSV file (module docstring)."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"--grading {path}: file not found")
    rows = []
    header = None
    for lineno, line in enumerate(path.read_text().splitlines(), start=1):
        s = line.strip()
        if not s or s.startswith("#"):
            continue
        if header is None:
            header = [c.strip().lower() for c in s.split(",")]
            if len(header) != 2 or not header[0].startswith("size") or not header[1].startswith("passing"):
                raise InputError(f"{path}:{lineno}: the header must be 'size [m],passing [-]' (diameters in metres, "
                                 f"cumulative fraction by mass passing); got {s!r}")
            if "[m]" not in header[0]:
                raise InputError(f"{path}:{lineno}: the size column must say its unit, [m]")
            continue
        parts = s.split(",")
        if len(parts) != 2:
            raise InputError(f"{path}:{lineno}: two columns expected, got {len(parts)}")
        try:
            rows.append((float(parts[0]), float(parts[1])))
        except ValueError:
            raise InputError(f"{path}:{lineno}: not numeric: {s!r}") from None
    if not rows:
        raise InputError(f"{path}: no sieve rows")
    a = np.asarray(rows)
    return check_grading(a[:, 0], a[:, 1], str(path))


def fuller(q, d_max, d_min, points=FULLER_POINTS):
    """``(sizes [m], passing [-])`` of Fuller's curve of exponent ``q`` between ``d_min`` and ``d_max`` [m]."""
    for key, v in (("fuller", q), ("d_max", d_max), ("d_min", d_min)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise InputError(f"{key} = {v!r}: must be a number > 0")
    if not d_min < d_max:
        raise InputError(f"d_min = {d_min:g} m, d_max = {d_max:g} m: d_min must be below d_max")
    d = np.geomspace(d_min, d_max, points)
    base = (d_min / d_max) ** q
    p = ((d / d_max) ** q - base) / (1.0 - base)
    p[0], p[-1] = 0.0, 1.0
    return d, p


def _number_weights(d, p):
    """Per sieve interval: (mass density ``dF/dd`` [1/m], number weight ``int dF/dd d^-3 dd``)."""
    dd = np.diff(d)
    rho = np.diff(p) / dd
    w = rho * 0.5 * (d[:-1] ** -2.0 - d[1:] ** -2.0)
    return rho, w


def grading_radii(sizes, passing, n):
    """``n`` radii [m] at the quantiles of the grading's number distribution, largest first (module docstring)."""
    d, p = check_grading(sizes, passing)
    _, w = _number_weights(d, p)
    cum = np.concatenate([[0.0], np.cumsum(w)])
    total = cum[-1]
    u = (np.arange(n) + 0.5) / n * total
    k = np.clip(np.searchsorted(cum, u, side="right") - 1, 0, len(w) - 1)
    rho = np.diff(p) / np.diff(d)
    # within interval k: rho_k (a^-2 - x^-2) / 2 = u - cum_k  ->  x = (a^-2 - 2 (u - cum_k) / rho_k)^-1/2
    a = d[k]
    x = (a ** -2.0 - 2.0 * (u - cum[k]) / rho[k]) ** -0.5
    x = np.minimum(np.maximum(x, d[0]), d[-1])
    return np.sort(0.5 * x)[::-1].copy()


def mean_radius(sizes, passing):
    """The number-mean radius [m] of a grading (the ``radius`` of a graded packing's record)."""
    d, p = check_grading(sizes, passing)
    rho, w = _number_weights(d, p)
    m1 = rho * (d[:-1] ** -1.0 - d[1:] ** -1.0)  # int rho d^-3 d dd
    return float(0.5 * np.sum(m1) / np.sum(w))


def moments(radii):
    """``(mean r, mean r^3)`` of radii [m, m^3]."""
    r = np.asarray(radii)
    return float(r.mean()), float(np.mean(r ** 3))
