"""Tables and numbers for reports: one Markdown writer, one CSV writer, one number formatter.

Every report of the package formats its tables and its ``mean ± std`` cells here, and writes
JSON through :func:`json_safe`, so that a table looks the same in every results page.

The CSV is the machine copy of a table (:func:`write_table`, read back with :func:`read_table`):
every value in SI units (a column named with a unit suffix, ``ucs_mpa``, ``radius_mm``,
``solid_fraction_pct``, is converted and loses the suffix: ``ucs`` [Pa], ``radius`` [m],
``solid_fraction`` [1]; :data:`UNIT_SUFFIXES`), one column per factor of a ``variant`` label
(``method~random/radius~0.001`` adds the columns ``method`` and ``radius``), and the units of every
column in a CSV on the Web (CSVW) sidecar ``<name>.csv-metadata.json`` beside it (the unit of a
column under ``schema:unitText``, a UDUNITS / CF string: ``Pa``, ``m``, ``s``, ``s-1``, ``degree``,
``1`` for a count or a ratio; null for text).  The Markdown text keeps the readable units (MPa,
GPa, mm, %) for the reports.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd

from ..io import atomic_path


def sample_std(x, skipna=True):
    """Sample standard deviation (ddof 1) of ``x``; NaN for fewer than two values.  With ``skipna``
    the NaN values are dropped first; without it a NaN among them gives NaN."""
    if skipna:
        x = pd.Series(x).dropna()
    return float(np.std(x, ddof=1)) if len(x) > 1 else math.nan


def cell(v, spec):
    """A number formatted with ``spec`` for a table cell; ``-`` for None or NaN, ``str`` for a non-number."""
    try:
        if v is None or not np.isfinite(v):
            return "-"
    except TypeError:
        return str(v)
    return format(v, spec)


def md_table(header, rows):
    """Markdown table from a header list and rows of already formatted cells (no trailing newline)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def markdown(df, title=None, floatfmt=".4g"):
    """A DataFrame as Markdown: NaN empty, whole numbers of 1 000 and more with all digits, other
    floats with ``floatfmt``; ``### title`` above it when given."""
    cols = list(df.columns)
    out = [f"### {title}", ""] if title else []
    out.append("| " + " | ".join(cols) + " |")
    out.append("|" + "---|" * len(cols))
    for _, r in df.iterrows():
        cells = []
        for c in cols:
            v = r[c]
            if isinstance(v, (float, np.floating)):
                if np.isnan(v):
                    cells.append("")
                elif float(v).is_integer() and abs(v) >= 1000:  # counts: all digits
                    cells.append(str(int(v)))
                else:
                    cells.append(format(v, floatfmt))
            else:
                cells.append(str(v))
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def variant_values(variant):
    """``{key: value}`` of a study variant path ``key~value/key~value`` (``base``: ``{}``), in the
    path's order; a value that reads as a number is a float, any other stays text
    (``"method~random/radius~0.001"`` gives ``{"method": "random", "radius": 0.001}``)."""
    out = {}
    if variant == "base":
        return out
    for kv in str(variant).split("/"):
        k, sep, v = kv.partition("~")
        if not sep:
            raise ValueError(f"variant {variant!r}: {kv!r} is not key~value")
        try:
            out[k] = float(v)
        except ValueError:
            out[k] = v
    return out


# ----------------------------------------------------------------------------- the CSV: SI, factor columns, units
#: the key of a column's unit in the CSVW sidecar (schema.org's "unit of measurement as text")
UNIT_KEY = "schema:unitText"
#: unit suffixes of column names: (name tokens, factor to SI, SI unit, the unit the suffix names,
#: whether the CSV drops the suffix).  ``_s``, ``_per_s`` and ``_deg`` name SI (or CF) units already and
#: stay, as in the HDF5 files and the config (``wall_time_s``, ``friction_deg``); the others are converted.
UNIT_SUFFIXES = (
    (("mn", "per", "m"), 1e6, "N m-1", "MN/m", True),
    (("per", "s"), 1.0, "s-1", "1/s", False),
    (("mpa",), 1e6, "Pa", "MPa", True),
    (("gpa",), 1e9, "Pa", "GPa", True),
    (("kpa",), 1e3, "Pa", "kPa", True),
    (("mm",), 1e-3, "m", "mm", True),
    (("pct",), 1e-2, "1", "%", True),
    (("pp",), 1e-2, "1", "percentage points", True),
    (("deg",), 1.0, "degree", "degree", False),
    (("s",), 1.0, "s", "s", False),
)
#: statistics a column name may end with, after or before its unit (``ucs_mpa_std``, ``ucs_std_mpa``)
STATISTICS = {"mean": "mean", "std": "sample standard deviation (ddof 1)", "min": "minimum",
              "max": "maximum", "median": "median", "conf": "95 % confidence half-width"}
#: the unit notation of the parameter tables (jcfpm.params) -> UDUNITS / CF
CF_UNITS = {"-": "1", "": "1", "deg": "degree", "1/s": "s-1", "kg/m^3": "kg m-3", "steps": "1",
            "R_min": "1"}
#: known column names without a unit suffix: name -> (unit, description); a parameter's name takes its
#: unit from the parameter table (jcfpm.params), a name ``n_*`` is a count (unit ``1``); anything else
#: numeric needs ``units=`` from the caller.  Unit None: a text column.
COLUMN_UNITS = {
    "variant": (None, "the run's variant label, key~value/... of the varied values ('base': none varied)"),
    "study": (None, "study name"), "status": (None, "run status ('ok': the post-peak drop was reached)"),
    "method": (None, "packing method"), "file": (None, "file path"), "path": (None, "file path"),
    "scene": (None, "test scene"),
    "seed": ("1", "packing seed"), "seeds": ("1", "seeds (packings)"), "runs": ("1", "runs"),
    "steps": ("1", "time steps"), "particle_steps": ("1", "spheres times time steps"),
    "evaluations": ("1", "model evaluations"), "trajectories": ("1", "Morris trajectories used"),
    "diverged_at_step": ("1", "time step at which the run diverged (-1: it did not)"),
    "strain_at_peak": ("1", "axial strain at the peak stress"),
    "coordination": ("1", "bonds per sphere at the start"),
    "broken_tensile": ("1", "bonds broken in tension (mode 1)"),
    "broken_shear": ("1", "bonds broken in shear (mode 2)"),
    "ucs": ("Pa", "uniaxial compressive strength (peak axial stress)"),
    "uts": ("Pa", "direct tensile strength (peak stress)"),
    "peak": ("Pa", "peak stress of the run's test"), "peak_stress": ("Pa", "peak stress of the run's test"),
    "young_modulus": ("Pa", "specimen's secant modulus, 10 % to 50 % of the peak"),
    "poisson_ratio": ("1", "specimen's Poisson's ratio"),
    "dilatancy_fraction": ("1", "axial stress at the dilatancy onset over the peak (mean)"),
    "dilatancy_fraction_std": ("1", "sample standard deviation of the dilatancy onset over the peak"),
    "dilatancy_runs": ("1", "runs whose volume reversed before the peak"),
    "radius": ("m", "particle radius of the packing"),
    "fuzz": ("1", "radius spread of the packing (radii in R (1 ± fuzz))"),
    "solid_fraction": ("1", "solid fraction of the packing"),
    "wall_time_s": ("s", "wall time of the run loop"),
}


def cf_unit(unit):
    """``unit`` in UDUNITS / CF notation (``-`` -> ``1``, ``deg`` -> ``degree``, ``1/s`` -> ``s-1``)."""
    return CF_UNITS.get(unit, unit)


def sidecar_path(csv_path):
    """The CSVW metadata file of a CSV: ``<name>.csv-metadata.json`` beside it."""
    csv_path = Path(csv_path)
    return csv_path.with_name(csv_path.name + "-metadata.json")


def unit_suffix(name):
    """``(base, statistic, factor, SI unit, unit named, drop)`` of a column name with a unit suffix
    (:data:`UNIT_SUFFIXES`; the suffix last, or before one statistic of :data:`STATISTICS`), else None;
    ``unit_suffix("ucs_mpa_std")`` and ``unit_suffix("ucs_std_mpa")`` give ``("ucs", "std", 1e6, "Pa",
    "MPa", True)``: the CSV's column ``ucs_std`` [Pa]."""
    tokens = str(name).split("_")
    stats = (None, tokens[-1]) if tokens[-1] in STATISTICS else (None,)
    for stat in stats:
        head = tokens[:-1] if stat else tokens
        for suffix, factor, unit, shown, drop in UNIT_SUFFIXES:
            k = len(suffix)
            if len(head) > k and tuple(head[-k:]) == suffix:
                base = "_".join(head[:-k])
                if stat is None:
                    base, stat = _split_stat(base)
                return base, stat, factor, unit, shown, drop
    return None


def _split_stat(name):
    tokens = str(name).split("_")
    if len(tokens) > 1 and tokens[-1] in STATISTICS:
        return "_".join(tokens[:-1]), tokens[-1]
    return str(name), None


def _entry(v):
    """A ``units=`` value: a unit, or (unit, description)."""
    if isinstance(v, (tuple, list)):
        unit, desc = v
    else:
        unit, desc = v, None
    return (None if unit is None else cf_unit(str(unit))), desc


def _known(name, units):
    """``(unit, description, found)`` of a column name without a unit suffix: the caller's ``units``,
    :data:`COLUMN_UNITS`, the parameter table, a count ``n_*``; the name without a trailing statistic
    next (``strain_at_peak_std`` as ``strain_at_peak``)."""
    from ..params import PARAMS

    base, stat = _split_stat(name)
    for key in ((name, base) if stat else (name,)):
        pre = f"{STATISTICS[stat]} of: " if key != name else ""
        if key in units:
            unit, desc = _entry(units[key])
            return unit, pre + (desc or _describe(key)), True
        if key in COLUMN_UNITS:
            unit, desc = COLUMN_UNITS[key]
            return unit, pre + desc, True
        if key in PARAMS:
            p = PARAMS[key]
            return (None if p.kind is str else cf_unit(p.unit)), pre + p.description, True
        if key.startswith("n_"):
            return "1", pre + f"count ({key})", True
    return None, str(name), False


def _describe(name, units=()):
    """A column's description: the caller's (``units``), the tables above, else its name."""
    from ..params import PARAMS

    if name in units and _entry(units[name])[1]:
        return _entry(units[name])[1]
    if name in COLUMN_UNITS:
        return COLUMN_UNITS[name][1]
    if name in PARAMS:
        return PARAMS[name].description
    return name


def _kind(s):
    """CSVW datatype of a column: ``boolean``, ``integer``, ``number`` or ``string`` (None: no rows)."""
    if pd.api.types.is_bool_dtype(s):
        return "boolean"
    if pd.api.types.is_integer_dtype(s):
        return "integer"
    if pd.api.types.is_float_dtype(s):
        return "number"
    vals = [v for v in s if not (v is None or (isinstance(v, float) and math.isnan(v)))]
    if not vals:
        return None
    if all(isinstance(v, (bool, np.bool_)) for v in vals):
        return "boolean"
    if all(isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_)) for v in vals):
        return "number"
    return "string"


def factor_columns(variants):
    """``{key: values}``: one column per key of the variant labels ``variants`` (:func:`variant_values`,
    first-seen order), numeric (float, NaN where a variant lacks the key) when every value of it is a
    number, else text."""
    vals = [variant_values(v) if isinstance(v, str) else {} for v in variants]
    keys = list(dict.fromkeys(k for x in vals for k in x))
    out = {}
    for k in keys:
        col = [x.get(k) for x in vals]
        if all(v is None or isinstance(v, float) for v in col):
            out[k] = pd.Series([math.nan if v is None else v for v in col], dtype=float)
        else:
            out[k] = pd.Series([None if v is None else (f"{v:g}" if isinstance(v, float) else v) for v in col],
                               dtype=object)
    return out


def tidy_table(df, units=None, names=None, where="table"):
    """The machine copy of a table: ``(DataFrame, columns)``, every value in SI, a column per factor of
    ``variant``, the datatype, unit and description of every column (see :func:`write_table`);
    ValueError naming the column whose units are not known, or a name two columns would share."""
    units, names = dict(units or {}), dict(names or {})
    if len(df.columns) == 0:
        raise ValueError(f"{where}: a table without columns; give its columns (a table without rows is "
                         "written with its header)")
    entries = []  # (name, values, datatype, unit, description, source column)
    for c in df.columns:
        s = df[c].reset_index(drop=True)
        src = names.get(c, c)
        kind = _kind(s)
        suf = unit_suffix(src)
        if suf is not None:
            base, stat, factor, unit, shown, drop = suf
            if kind in ("string", "boolean"):
                raise ValueError(f"{where}: column {c!r} is {kind} but its name states a unit ({shown})")
            desc = (f"{STATISTICS[stat]} of: " if stat else "") + _describe(base if drop else src, units)
            if drop:
                src = "_".join([base] + ([stat] if stat else []))
                desc += f" (the Markdown table's column {c!r}, in {shown})"
            values = pd.to_numeric(s, errors="raise")
            if factor != 1.0 or kind != "integer":
                values, kind = values.astype(float) * factor, "number"
            entries.append((src, values, kind, unit, desc, c))
            continue
        unit, desc, found = _known(src, units)
        if kind is None:  # no rows: a known unit makes it a number, else text
            kind = "number" if unit is not None else "string"
        if kind in ("number", "integer"):
            if unit is None:
                why = "is text in the unit tables" if found else "has no unit suffix and no known unit"
                raise ValueError(f"{where}: numeric column {c!r} {why}: give its unit with "
                                 f"units={{{src!r}: ...}} (UDUNITS; '1' for a count or a ratio)")
            if kind == "number":
                s = pd.to_numeric(s, errors="raise").astype(float)
        else:
            if src not in units:
                unit = None  # text: no unit (unless the caller states one, e.g. a list of lengths)
            if kind == "string":
                s = s.astype(object).where(s.notna(), None)
        entries.append((src, s, kind, unit, desc, c))
    taken = [e[0] for e in entries]
    if "variant" in taken:
        at = taken.index("variant") + 1
        factors = []
        try:
            factors_of = factor_columns(entries[at - 1][1])
        except ValueError as e:
            raise ValueError(f"{where}: column 'variant': {e}") from None
        for k, v in factors_of.items():
            if k in taken:
                continue  # a factor the table has as a column already
            kind = "number" if v.dtype == float else "string"
            unit, desc, _found = _known(k, units)
            if kind == "number" and unit is None:
                raise ValueError(f"{where}: factor {k!r} of the column 'variant' has no known unit: give it "
                                 f"with units={{{k!r}: ...}}")
            factors.append((k, v, kind, unit if kind == "number" else None, f"factor of the variant: {desc}",
                            f"variant: {k}"))
        entries[at:at] = factors
    seen = {}
    for e in entries:
        if e[0] in seen:
            raise ValueError(f"{where}: columns {seen[e[0]]!r} and {e[5]!r} would both be written as {e[0]!r}")
        seen[e[0]] = e[5]
    kinds = {e[0]: e[2] for e in entries}
    for e in entries:
        if isinstance(e[3], str) and e[3].startswith("{"):
            ref = e[3].strip("{}")
            if kinds.get(ref) != "string":
                raise ValueError(f"{where}: column {e[5]!r}: unit {e[3]!r} names no text column of the table")
    out = pd.DataFrame({e[0]: e[1] for e in entries}, columns=[e[0] for e in entries])
    return out, [dict(name=e[0], datatype=e[2], unit=e[3], desc=e[4]) for e in entries]


def csvw_metadata(csv_name, meta, title=None):
    """The CSVW metadata (a dict) of a CSV file ``csv_name`` with the columns ``meta`` (:func:`tidy_table`)."""
    columns = []
    for m in meta:
        col = dict(name=m["name"], titles=m["name"], datatype=m["datatype"])
        if m["datatype"] == "boolean":
            col["datatype"] = {"base": "boolean", "format": "True|False"}
        col["dc:description"] = m["desc"]
        col[UNIT_KEY] = m["unit"]
        columns.append(col)
    out = {"@context": "http://www.w3.org/ns/csvw", "url": csv_name}
    if title:
        out["dc:title"] = title
    out["tableSchema"] = {"columns": columns}
    return out


def write_table(df, csv_path, title=None, floatfmt=".4g", units=None, names=None):
    """Write a table as CSV (the machine copy) with its CSVW sidecar, and return it as Markdown text
    (``df`` as it is, readable units; ``### title`` above it when given).

    The CSV: a column whose name ends with a unit suffix (:data:`UNIT_SUFFIXES`, a statistic after or
    before it: ``ucs_mpa_std``, ``ucs_std_mpa``) converted to SI and renamed (``ucs_std`` [Pa]); every
    key of a ``variant`` column (:func:`variant_values`) one more column beside it, numeric where numeric
    (not when the table has that column already); the other columns as they are, their units from
    ``units`` (``{column: unit}`` or ``{column: (unit, description)}``, UDUNITS / CF notation, ``-`` read
    as ``1``; ``"{col}"``: the unit of each row is in the text column ``col``), else from
    :data:`COLUMN_UNITS`, the parameter table or a count name ``n_*``.  A numeric column of unknown
    units raises ValueError naming it (no unit is assumed); so does a table without columns (a table
    without rows is written with its header).  ``names`` (``{column: name}``) renames a column in the
    CSV before the unit rule applies (``{"random_pct": "solid_fraction_random_pct"}``).  Numbers with 12
    significant digits, NaN as an empty cell.  Both files are written atomically, the sidecar
    (:func:`sidecar_path`) first."""
    csv_path = Path(csv_path)
    out, meta = tidy_table(df, units, names, where=str(csv_path))
    with atomic_path(sidecar_path(csv_path)) as tmp:
        Path(tmp).write_text(json.dumps(csvw_metadata(csv_path.name, meta, title), indent=1, ensure_ascii=False)
                             + "\n")
    with atomic_path(csv_path) as tmp:
        out.to_csv(tmp, index=False, float_format="%.12g")
    return markdown(df, title, floatfmt)


#: text columns that are values, not the name of a row (a run's status: how many seeds passed their peak)
TEXT_VALUES = ("status",)


def row_keys(t):
    """The columns that name a row of a table (what a comparison matches rows by): its text columns but
    :data:`TEXT_VALUES` and those holding only booleans, else its first column."""
    from pandas.api.types import is_numeric_dtype

    text = [c for c in t.columns if not is_numeric_dtype(t[c]) and c not in TEXT_VALUES
            and not set(t[c].dropna().map(type)) <= {bool}]
    return text or [t.columns[0]]


def read_table(csv_path):
    """A CSV written by :func:`write_table` as a DataFrame, with ``df.attrs["units"]`` (``{column: unit}``,
    None for text; ``"{col}"``: per row, in column ``col``), ``df.attrs["descriptions"]`` and
    ``df.attrs["title"]`` from its CSVW sidecar; ValueError when the sidecar is missing or names other
    columns than the CSV's header."""
    csv_path = Path(csv_path)
    side = sidecar_path(csv_path)
    if not side.exists():
        raise ValueError(f"{csv_path}: no units: its sidecar {side.name} is missing")
    meta = json.loads(side.read_text())
    cols = meta["tableSchema"]["columns"]
    kinds = {c["name"]: (c["datatype"]["base"] if isinstance(c["datatype"], dict) else c["datatype"]) for c in cols}
    dtype = {n: object for n, k in kinds.items() if k == "string"}
    df = pd.read_csv(csv_path, dtype=dtype, keep_default_na=False, na_values=[""])
    if list(df.columns) != [c["name"] for c in cols]:
        raise ValueError(f"{csv_path}: header {list(df.columns)} is not the columns of {side.name} "
                         f"{[c['name'] for c in cols]}")
    for n, k in kinds.items():
        if k == "number":
            df[n] = pd.to_numeric(df[n]).astype(float)
        elif k == "integer" and df[n].dtype == object:
            df[n] = pd.to_numeric(df[n])
        elif k == "boolean" and df[n].dtype == object:
            df[n] = df[n].map({"True": True, "False": False})
        elif k == "string":
            df[n] = df[n].astype(object).where(df[n].notna(), None)
    df.attrs["units"] = {c["name"]: c.get(UNIT_KEY) for c in cols}
    df.attrs["descriptions"] = {c["name"]: c.get("dc:description") for c in cols}
    df.attrs["title"] = meta.get("dc:title")
    return df


def plus_minus(mean, std, digits):
    """``mean ± std`` with ``digits`` decimals for a report; ``—`` when the mean is not finite, the
    mean alone when the spread is not (one run)."""
    if not math.isfinite(mean):
        return "—"
    return f"{mean:.{digits}f}" if not math.isfinite(std) else f"{mean:.{digits}f} ± {std:.{digits}f}"


def json_safe(v):
    """``v`` made writable by ``json.dumps`` as standard JSON: every non-finite float (at any depth of
    dicts, lists and tuples) becomes None (null, not NaN), numpy scalars and arrays become Python
    numbers and lists."""
    if isinstance(v, dict):
        return {k: json_safe(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [json_safe(x) for x in v]
    if isinstance(v, np.ndarray):
        return json_safe(v.tolist())
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.integer):
        return int(v)
    return v
