"""Tables and numbers for reports: one Markdown writer, one CSV writer, one number formatter.

Every report of the package formats its tables and its ``mean ± std`` cells here, and writes
JSON through :func:`json_safe`, so that a table looks the same in every results page.
"""
from __future__ import annotations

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


def write_table(df, csv_path, title=None, floatfmt=".4g"):
    """Write a table as CSV and return it as Markdown text."""
    csv_path = Path(csv_path)
    with atomic_path(csv_path) as tmp:
        df.to_csv(tmp, index=False)
    return markdown(df, title, floatfmt)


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
