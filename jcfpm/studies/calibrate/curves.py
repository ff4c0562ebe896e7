"""Whole stress-strain curves as calibration targets: reading a lab curve with the units in its
header (:func:`read_curve_csv`), the misfit of the model's curves against it (:func:`curve_misfit`,
:func:`misfit_details`) and the fib Model Code 2010 compression curve (:func:`fib_mc2010_curve`),
the shipped example target ``config/curves/fib_mc2010_fcm13.72MPa.csv`` (not a measurement).

The misfit (docs/calibration.md, "Calibrating to a lab curve")::

    m = sqrt( 1/N sum_i (mean_s sigma_s(eps_i) - sigma_lab(eps_i))^2 ) / sigma_lab,peak     [-]

on the uniform grid ``eps_i = i eps_end / (N - 1)``, ``N`` = :data:`GRID_POINTS`, with ``eps_end``
the lab curve's strain at peak (the pre-peak part), or with ``post_peak = f`` the strain after the
peak where the lab stress has first fallen to ``f`` of its peak.  ``sigma_s`` is the curve of packing
(seed) ``s``, linearly interpolated, and **0 beyond the strain where its run ended** (a model that
fails before the grid's end is penalised by its whole missing stress); the lab curve is linearly
interpolated and taken through the origin if its first strain is above 0.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np

from ...io import InputError
from ...reporting.tables import UNIT_KEY, sidecar_path

#: strain units of a header ``strain [UNIT]``: factor to [-]
STRAIN_UNITS = {"-": 1.0, "1": 1.0, "%": 1e-2, "permille": 1e-3, "‰": 1e-3, "µε": 1e-6, "με": 1e-6,
                "microstrain": 1e-6}
#: stress units: factor to [Pa]
STRESS_UNITS = {"pa": 1.0, "kpa": 1e3, "mpa": 1e6, "gpa": 1e9, "psi": 6894.757293168, "n/mm2": 1e6, "n/mm²": 1e6}
ACCEPTED = ("header line with the units, e.g. 'strain [-],stress [MPa]' (units in [ ] or ( ), or in a CSVW "
            "sidecar <name>.csv-metadata.json beside the file); strain: "
            "[-], [1], [%], [permille] or [‰], [µε] or [microstrain]; stress: [Pa], [kPa], [MPa], [GPa], [psi] "
            "(or [N/mm²]); '#' lines are comments")
GRID_POINTS = 101
MIN_POINTS = 5
_COLUMN = re.compile(r"^\s*(?P<name>.*?)\s*[\[(]\s*(?P<unit>[^\])]*?)\s*[\])]\s*$")


def _unit_kind(unit):
    u = unit.strip()
    if u in STRAIN_UNITS or u.lower() in STRAIN_UNITS:
        return "strain", STRAIN_UNITS.get(u, STRAIN_UNITS.get(u.lower()))
    if u.lower() in STRESS_UNITS:
        return "stress", STRESS_UNITS[u.lower()]
    return None, None


def _pick(columns, kind, words, path):
    """Index of the one column of ``kind`` (by its unit, then by its name if several have such a unit)."""
    cand = [i for i, c in enumerate(columns) if c["kind"] == kind]
    if len(cand) > 1:
        cand = [i for i in cand if any(w in columns[i]["name"].lower() for w in words)]
    if len(cand) > 1:  # e.g. axial and lateral strain: the axial one
        cand = [i for i in cand if "axial" in columns[i]["name"].lower()] or cand
    if len(cand) != 1:
        named = [c["text"] for c in columns if any(w in c["name"].lower() for w in words)]
        if not cand and named:
            why = f"column {named[0]!r} has no accepted {kind} unit"
        elif not cand:
            why = f"no {kind} column"
        else:
            why = f"{kind} column ambiguous ({', '.join(repr(columns[i]['text']) for i in cand)})"
        raise InputError(f"target curve {path}: {why}; header {', '.join(repr(c['text']) for c in columns)}. "
                         f"Expected a {ACCEPTED}. No unit is assumed.")
    return cand[0]


def _sidecar_units(path):
    """``{column: unit}`` of the CSVW sidecar beside ``path`` (a CSV of :func:`jcfpm.reporting.tables.write_table`,
    as the calibration's ``curves.csv``); ``{}`` without one."""
    side = sidecar_path(path)
    if not side.exists():
        return {}
    try:
        cols = json.loads(side.read_text())["tableSchema"]["columns"]
        return {c["name"]: c[UNIT_KEY] for c in cols if c.get(UNIT_KEY)}
    except (ValueError, KeyError, TypeError) as e:
        raise InputError(f"target curve {path}: its sidecar {side.name} is not CSVW metadata ({e})") from None


def read_curve_csv(path, sign=1):
    """A lab curve (strain [-], stress [Pa], compression positive) from a CSV file whose header
    names the units (:data:`ACCEPTED`), or whose CSVW sidecar ``<name>.csv-metadata.json`` does (a
    table of :func:`jcfpm.reporting.tables.write_table`: the calibration's ``curves.csv``); ``#``
    lines and blank lines are skipped; the delimiter is ``,`` (or ``;`` or a tab, as in the header).  ``sign = -1`` flips a curve given with compression
    negative.  Refused (InputError naming the file, and the line where it applies): no header or
    no units in it, an ambiguous column mapping, fewer than :data:`MIN_POINTS` points, a value that
    is not a number (NaN included), a strain that decreases, a curve with compression negative
    (hint: ``--curve-sign -1``)."""
    path = Path(path)
    if sign not in (1, -1):
        raise InputError(f"curve sign {sign!r}: must be 1 or -1")
    if not path.exists():
        raise InputError(f"target curve {path}: not found")
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"target curve {path}: cannot read ({e})") from None
    body = [(n, ln.strip()) for n, ln in enumerate(lines, 1) if ln.strip() and not ln.lstrip().startswith("#")]
    if not body:
        raise InputError(f"target curve {path}: empty; expected a {ACCEPTED}")
    head_no, head = body[0]
    delim = "," if "," in head else ";" if ";" in head else "\t" if "\t" in head else ","
    side = _sidecar_units(path)
    columns = []
    for text in head.split(delim):
        m = _COLUMN.match(text)
        unit = m["unit"] if m else side.get(text.strip())
        kind, factor = _unit_kind(unit) if unit else (None, None)
        columns.append(dict(text=text.strip(), name=m["name"] if m else text.strip(), kind=kind, factor=factor))
    try:
        float(columns[0]["text"])
        numeric_header = True
    except ValueError:
        numeric_header = False
    if numeric_header:
        raise InputError(f"target curve {path}: line {head_no} is data, not a header: the units must be named. "
                         f"Expected a {ACCEPTED}. No unit is assumed.")
    ie = _pick(columns, "strain", ("strain", "eps", "ε"), path)
    isg = _pick(columns, "stress", ("stress", "sigma", "σ"), path)
    rows, where = [], []
    for n, ln in body[1:]:
        cells = ln.split(delim)
        try:
            e, s = float(cells[ie]), float(cells[isg])
        except (ValueError, IndexError):
            raise InputError(f"target curve {path}, line {n}: {ln!r}: expected numbers in the columns "
                             f"{columns[ie]['text']!r} and {columns[isg]['text']!r}") from None
        if not (math.isfinite(e) and math.isfinite(s)):
            raise InputError(f"target curve {path}, line {n}: {ln!r}: not a finite number (NaN or inf)")
        rows.append((e, s))
        where.append(n)
    if len(rows) < MIN_POINTS:
        raise InputError(f"target curve {path}: {len(rows)} data rows; at least {MIN_POINTS} are needed")
    data = np.array(rows)
    eps = sign * data[:, 0] * columns[ie]["factor"]
    sig = sign * data[:, 1] * columns[isg]["factor"]
    if np.max(sig) <= 0 or eps[-1] <= 0:
        both = np.max(sig) <= 0 and eps[-1] <= 0
        raise InputError(f"target curve {path}: compression must be positive (peak stress {np.max(sig):g} Pa, "
                         f"last strain {eps[-1]:g})"
                         + ("; this curve has compression negative in both columns: give --curve-sign -1 "
                            "(curve_sign) to flip it" if both and sign == 1 else
                            "; strain and stress must have the same sign"))
    back = np.flatnonzero(np.diff(eps) < 0)
    if back.size:
        i = int(back[0]) + 1
        raise InputError(f"target curve {path}, line {where[i]}: strain {data[i, 0]:g} after {data[i - 1, 0]:g}: "
                         "the strain must not decrease (the curve must be monotonic in strain)")
    if eps[-1] > 0.5:
        raise InputError(f"target curve {path}: strain up to {eps[-1]:g} [-]: is the unit "
                         f"{columns[ie]['text']!r} right (a percentage is [%])?")
    if np.max(sig) < 1e3:
        raise InputError(f"target curve {path}: peak stress {np.max(sig):g} Pa: is the unit "
                         f"{columns[isg]['text']!r} right?")
    return eps, sig


def write_curve_csv(path, strain, stress, comment=None, stress_unit="MPa"):
    """A curve as CSV (``strain [-],stress [UNIT]``, ``comment`` as ``#`` lines above), the format
    :func:`read_curve_csv` reads."""
    factor = STRESS_UNITS[stress_unit.lower()]
    head = "".join(f"# {c}\n" for c in (comment or "").splitlines())
    rows = "".join(f"{e:.8g},{s / factor:.8g}\n" for e, s in zip(strain, stress))
    Path(path).write_text(f"{head}strain [-],stress [{stress_unit}]\n{rows}")
    return Path(path)


# ----------------------------------------------------------------------------- misfit
def _as_curves(curves):
    """One ``(strain, stress)`` curve or a list of them -> a list."""
    return [curves] if len(curves) == 2 and np.ndim(curves[0][0]) == 0 else list(curves)


def misfit_grid(target, post_peak=None, n=GRID_POINTS):
    """The misfit's strain grid over the lab curve ``target``: ``{"grid", "end", "peak_strain",
    "peak_stress", "post_peak", "points"}``; ``end`` is the lab strain at peak, or with
    ``post_peak = f`` (0 < f < 1) the strain after the peak where the lab stress first falls to
    ``f`` of the peak (linear interpolation; InputError if it never does)."""
    e, s = np.asarray(target[0], float), np.asarray(target[1], float)
    k = int(np.argmax(s))
    peak, end = float(s[k]), float(e[k])
    if post_peak is not None:
        f = float(post_peak)
        if not 0 < f < 1:
            raise InputError(f"curve_post_peak = {post_peak!r}: must be > 0 and < 1 (a fraction of the lab peak)")
        after = np.flatnonzero(s[k:] <= f * peak)
        if not after.size:
            raise InputError(f"curve_post_peak = {f:g}: the lab curve does not fall to {f:g} of its peak after it "
                             f"(lowest after the peak: {s[k:].min() / peak:.3f}); give a larger fraction or a longer curve")
        j = k + int(after[0])
        s0, s1, e0, e1 = s[j - 1], s[j], e[j - 1], e[j]
        end = float(e0 + (e1 - e0) * (f * peak - s0) / (s1 - s0)) if s1 != s0 else float(e1)
    if not end > 0:
        raise InputError(f"target curve: peak at strain {end:g}; the misfit needs a peak at a strain > 0")
    return dict(grid=np.linspace(0.0, end, n), end=end, peak_strain=float(e[k]), peak_stress=peak,
                post_peak=None if post_peak is None else float(post_peak), points=int(n))


def model_on_grid(curves, grid):
    """Mean stress of the model's curves (seeds) on ``grid``; each curve is 0 beyond its last strain."""
    ys = []
    for e, s in _as_curves(curves):
        e, s = np.asarray(e, float), np.asarray(s, float)
        ys.append(np.where(grid <= e[-1], np.interp(grid, e, s), 0.0))
    return np.mean(ys, axis=0)


def misfit_details(curves, target, post_peak=None, n=GRID_POINTS):
    """The misfit (module docstring) and how it was taken: ``{"value" [-], "rms_pa", "grid_end",
    "grid_points", "post_peak", "peak_stress", "peak_strain", "short_seeds"}`` (``short_seeds``:
    how many model curves end before the grid does, and are counted as 0 there)."""
    g = misfit_grid(target, post_peak, n)
    e, s = np.asarray(target[0], float), np.asarray(target[1], float)
    if e[0] > 0:
        e, s = np.concatenate([[0.0], e]), np.concatenate([[0.0], s])
    lab = np.interp(g["grid"], e, s)
    cs = _as_curves(curves)
    rms = float(np.sqrt(np.mean((model_on_grid(cs, g["grid"]) - lab) ** 2)))
    return dict(value=rms / g["peak_stress"], rms_pa=rms, grid_end=g["end"], grid_points=g["points"],
                post_peak=g["post_peak"], peak_stress=g["peak_stress"], peak_strain=g["peak_strain"],
                short_seeds=int(sum(float(np.max(c[0])) < g["end"] for c in cs)))


def curve_misfit(curves, target, post_peak=None, n=GRID_POINTS):
    """The misfit [-] (module docstring) of the model's curve(s) against the lab curve ``target``."""
    return misfit_details(curves, target, post_peak, n)["value"]


# ----------------------------------------------------------------------------- fib Model Code 2010
E_C0 = 21.5e9        # [Pa], fib MC2010 eq. 5.1-21
EPS_C_LIM = 3.5e-3   # [-], fib MC2010 Table 5.1-8, C12-C50


def mc2010_tangent_modulus(f_cm, alpha_e=1.0):
    """fib Model Code 2010 eq. 5.1-21: E_ci = E_c0 alpha_E (f_cm / 10 MPa)^(1/3) [Pa]
    (alpha_E = 1 for quartzite aggregate); ``f_cm`` [Pa]."""
    return E_C0 * alpha_e * (f_cm / 10e6) ** (1.0 / 3.0)


def fib_mc2010_stress(eps, f_cm, eps_c1, e_ci):
    """fib Model Code 2010 eq. 5.1-26 (compression positive): sigma_c = f_cm (k eta - eta^2) /
    (1 + (k - 2) eta), eta = eps / eps_c1, k = E_ci / E_c1, E_c1 = f_cm / eps_c1; [Pa].
    Refuses k <= 1 (the formula then has no maximum at eps_c1)."""
    k = e_ci * eps_c1 / f_cm
    if not k > 1:
        raise InputError(f"fib MC2010 curve: k = E_ci / E_c1 = {k:.3g} <= 1 (E_ci {e_ci:g} Pa, E_c1 = f_cm / eps_c1 = "
                         f"{f_cm / eps_c1:g} Pa): the formula has no peak at eps_c1 then; raise E_ci or eps_c1")
    eta = np.asarray(eps, float) / eps_c1
    return f_cm * (k * eta - eta ** 2) / (1.0 + (k - 2.0) * eta)


def fib_mc2010_curve(f_cm, eps_c1, e_ci, n=80, eps_end=EPS_C_LIM):
    """``n`` points ``(strain [-], stress [Pa])`` of eq. 5.1-26 from 0 to ``eps_end`` (default the
    Code's limit eps_c,lim = 0.0035), spaced evenly before and after the peak with the peak
    (eps_c1, f_cm) itself among them."""
    if not eps_end > eps_c1:
        raise InputError(f"fib MC2010 curve: eps_end {eps_end:g} must be beyond eps_c1 {eps_c1:g}")
    n_pre = max(2, round((n - 1) * eps_c1 / eps_end))
    eps = np.concatenate([np.linspace(0.0, eps_c1, n_pre + 1), np.linspace(eps_c1, eps_end, n - n_pre)[1:]])
    return eps, fib_mc2010_stress(eps, f_cm, eps_c1, e_ci)


EXAMPLE_CURVE = "config/curves/fib_mc2010_fcm13.72MPa.csv"


def example_curve_inputs():
    """The shipped example's inputs: f_cm and eps_c1 the thesis' experiment (1990 psi at 0.00197),
    E_ci from eq. 5.1-21 with alpha_E = 1 (the thesis gives no lab modulus)."""
    from ...reporting.thesis import EXPERIMENT

    f_cm, eps_c1 = EXPERIMENT["ucs"], EXPERIMENT["strain_at_peak"]
    e_ci = mc2010_tangent_modulus(f_cm)
    return dict(f_cm=f_cm, eps_c1=eps_c1, e_ci=e_ci, e_c1=f_cm / eps_c1, k=e_ci * eps_c1 / f_cm, eps_end=EPS_C_LIM)


def write_example_curve(path=EXAMPLE_CURVE, n=80):
    """Write the example target curve (``python -m jcfpm.studies.calibrate.curves [PATH]``)."""
    p = example_curve_inputs()
    eps, sig = fib_mc2010_curve(p["f_cm"], p["eps_c1"], p["e_ci"], n=n, eps_end=p["eps_end"])
    comment = (f"NOT A MEASUREMENT: the fib Model Code 2010 compression curve, eq. 5.1-26, sigma_c/f_cm = "
               f"(k eta - eta^2)/(1 + (k - 2) eta), eta = eps_c/eps_c1, k = E_ci/E_c1, E_c1 = f_cm/eps_c1; "
               f"f_cm = {p['f_cm'] / 1e6:.4f} MPa (1990 psi) and eps_c1 = {p['eps_c1']} (the thesis' laboratory UCS "
               f"and strain at peak), E_ci = 21.5 GPa (f_cm/10 MPa)^(1/3) = {p['e_ci'] / 1e9:.3f} GPa (eq. 5.1-21, "
               f"alpha_E = 1, quartzite; the thesis gives no lab modulus), k = {p['k']:.3f}; {n} points from 0 to "
               f"eps_c,lim = {p['eps_end']} (Table 5.1-8), where sigma = {sig[-1] / p['f_cm']:.3f} f_cm. "
               "Written by jcfpm.studies.calibrate.curves.write_example_curve.")
    return write_curve_csv(path, eps, sig, comment)


if __name__ == "__main__":
    import sys

    print(write_example_curve(*(sys.argv[1:2] or [EXAMPLE_CURVE])))
