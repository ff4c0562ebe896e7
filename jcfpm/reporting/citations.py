"""Numbers in the prose pages that come from the results of record, filled in from its data.

A number a page quotes from the record is written as a marker around its text::

    the calibration case gives <!--rec tables/table_5_1.csv quantity=ucs jcfpm_mean MPa .2f-->[12.95](record/data/tables/table_5_1.csv)<!--/rec--> MPa

``<!--rec SOURCE [KEY=VALUE ...] FIELD [UNIT] [FORMAT]-->``:

``SOURCE``
    a file of the record's ``data/`` folder: a table (CSV with its CSVW sidecar, read by
    :func:`jcfpm.reporting.tables.read_table`) or a JSON file (a study's ``summary.json``).
``KEY=VALUE``
    (tables) the row: every named column equal to its value (numbers compared as numbers); exactly one
    row must match.  A table of one row needs none.
``FIELD``
    the column of a table; the dotted path of a JSON value (``fit.k``, ``cases.experiment.ucs_mean``,
    a list's element by its index: ``ratio.2``).
``UNIT``
    what the SI value is shown in: one of :data:`UNITS` (default ``1``, as it is).
``FORMAT``
    a Python format spec (default ``.4g``): ``.2f``, ``.3g``, ``,.0f``.

:func:`fill` writes every marker's text again, the formatted value as a link to its source (relative to
the page), and :func:`stale` lists the markers whose text differs from what the data give: the test
that the shipped pages are the record's (``tests/reporting/test_record.py``) runs it over README and
every page of docs/, so a number typed by hand, or one left over from an older record, fails it.
``python -m jcfpm.reporting.record publish`` fills them when it publishes a record.

``python -m jcfpm.reporting.citations find RECORD NUMBER ...`` prints the markers whose value shows as
``NUMBER`` (in any unit of :data:`UNITS`, with as many decimals as ``NUMBER`` has): what to write around
a number a page takes from the record.
"""
from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

from ..errors import InputError
from .tables import read_table, row_keys

#: display unit -> factor from SI
UNITS = {"1": 1.0, "%": 100.0, "MPa": 1e-6, "GPa": 1e-9, "kN": 1e-3, "mm": 1e3}
#: a marker: its spec, then its text up to the closing tag (never across another marker's opening, so an
#: unclosed marker is an error, not the next marker's text; a re-wrapped text may span lines)
MARKER = re.compile(r"<!--rec (?P<spec>[^>]*?)-->(?P<text>(?:(?!<!--rec\b).)*?)<!--/rec-->", re.S)
OPEN = re.compile(r"<!--rec\b")


def _spec(spec, where):
    """``(source, {key: value}, field, unit, fmt)`` of a marker's spec (module doc)."""
    toks = spec.split()
    if len(toks) < 2:
        raise InputError(f"{where}: <!--rec {spec}-->: needs at least a source and a field")
    source, rest = toks[0], toks[1:]
    rows = {}
    while rest and "=" in rest[0]:
        k, _, v = rest.pop(0).partition("=")
        rows[k] = v
    if not rest:
        raise InputError(f"{where}: <!--rec {spec}-->: no field after the row keys")
    field, rest = rest[0], rest[1:]
    unit, fmt = "1", ".4g"
    for t in rest:
        if t in UNITS:
            unit = t
        elif t[0] in ".,_+- 0123456789" and _is_format(t):
            fmt = t
        else:
            raise InputError(f"{where}: <!--rec {spec}-->: {t!r} is neither a unit ({', '.join(UNITS)}) "
                             "nor a format spec (.2f, .3g)")
    return source, rows, field, unit, fmt


def _is_format(t):
    try:
        format(1.5, t)
    except ValueError:
        return False
    return True


def _equal(cell, want):
    try:
        return math.isclose(float(cell), float(want), rel_tol=1e-9, abs_tol=0.0)
    except (TypeError, ValueError):
        return str(cell) == want


def _matching(t, rows):
    """Which rows of table ``t`` have every column of ``rows`` (``{column: text}``) equal to its value."""
    return [all(_equal(r[k], v) for k, v in rows.items()) for _, r in t.iterrows()]


def value(data, source, rows, field, where="citation"):
    """The SI value a marker names, from the record's data folder ``data``."""
    path = Path(data) / source
    if not path.exists():
        raise InputError(f"{where}: {source}: not in the record's data ({data})")
    if path.suffix == ".json":
        if rows:
            raise InputError(f"{where}: {source}: a JSON source takes no row keys ({rows})")
        v = json.loads(path.read_text())
        for part in field.split("."):
            try:
                v = v[int(part)] if isinstance(v, list) else v[part]
            except (KeyError, IndexError, ValueError, TypeError):
                raise InputError(f"{where}: {source}: no {field!r} (at {part!r})") from None
        if isinstance(v, (dict, list)):
            raise InputError(f"{where}: {source}: {field!r} is not one value")
        return _finite(v, where, source, field)
    try:
        t = read_table(path)
    except ValueError as e:
        raise InputError(f"{where}: {e}") from None
    for k in rows:
        if k not in t.columns:
            raise InputError(f"{where}: {source}: no column {k!r} to choose the row by")
    if field not in t.columns:
        raise InputError(f"{where}: {source}: no column {field!r}; columns: {', '.join(t.columns)}")
    hit = t[_matching(t, rows)]
    if len(hit) != 1:
        sel = " ".join(f"{k}={v}" for k, v in rows.items()) or "(no row keys)"
        raise InputError(f"{where}: {source}: {sel} matches {len(hit)} rows, not one")
    return _finite(hit.iloc[0][field], where, source, field)


def _finite(v, where, source, field):
    """A value a page may show: text, or a finite number (a missing or NaN one is refused)."""
    if isinstance(v, str):
        return v
    if v is None or not math.isfinite(float(v)):
        raise InputError(f"{where}: {source}: {field!r} is {v!r} in the record: no number to quote")
    return v


def render_value(v, unit, fmt):
    """A value in ``unit`` with ``fmt`` (text values as they are)."""
    if isinstance(v, str):
        return v
    return format(float(v) * UNITS[unit], fmt)


def _link(page, record, source):
    """The link from ``page`` to a file of the record's data."""
    target = Path(record) / "data" / source
    return Path(os.path.relpath(target, Path(page).parent)).as_posix()


def _masked(text):
    """``text`` with its code (fenced blocks, inline code spans) blanked to the same length, newlines kept:
    a marker shown as an example in code is no marker."""
    def blank(m):
        return re.sub(r"[^\n]", "\0", m.group(0))

    text = re.sub(r"^[ \t]*(```|~~~).*?^[ \t]*\1[^\n]*$", blank, text, flags=re.S | re.M)
    return re.sub(r"`[^`\n]+`", blank, text)


def fill(text, page, record, link_to=None):
    """``text`` (of the file ``page``) with the text of every marker made from the record folder ``record``
    (its links pointing at ``link_to``, by default ``record`` itself: where the record will be read);
    InputError naming the page and the marker where one cannot be filled or is left open.  Markers in
    code (fenced blocks, inline code) are examples and stay as they are."""
    masked = _masked(text)
    out, pos = [], 0
    for m in MARKER.finditer(masked):
        line = text.count("\n", 0, m.start()) + 1
        where = f"{page}:{line}"
        if OPEN.search(masked, pos, m.start()):
            raise InputError(f"{page}: a <!--rec ...--> before line {line} has no <!--/rec-->")
        spec = m["spec"]
        source, rows, field, unit, fmt = _spec(spec, where)
        shown = render_value(value(Path(record) / "data", source, rows, field, where), unit, fmt)
        link = _link(page, record if link_to is None else link_to, source)
        out += [text[pos:m.start()], f"<!--rec {spec}-->[{shown}]({link})<!--/rec-->"]
        pos = m.end()
    if OPEN.search(masked, pos):
        raise InputError(f"{page}: a <!--rec ...--> after line {text.count(chr(10), 0, pos) + 1} has no <!--/rec-->")
    return "".join(out) + text[pos:]


def _markers(text):
    """``[(line, spec, text)]`` of the markers of ``text`` outside code."""
    return [(text.count("\n", 0, m.start()) + 1, m["spec"], text[m.start("text"):m.end("text")])
            for m in MARKER.finditer(_masked(text))]


def stale(page, record):
    """The markers of ``page`` whose text is not what ``record`` gives: ``[(line, spec, text, expected)]``."""
    text = Path(page).read_text()
    new = fill(text, page, record)
    return [(line, spec, old, want) for (line, spec, old), (_, _, want) in zip(_markers(text), _markers(new))
            if old != want]


def has_markers(text):
    """Whether ``text`` holds a marker outside code."""
    return bool(OPEN.search(_masked(text)))


def _leaves(v, path=""):
    """``(dotted path, value)`` of every number in a JSON value."""
    if isinstance(v, dict):
        for k, x in v.items():
            yield from _leaves(x, f"{path}.{k}" if path else str(k))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from _leaves(x, f"{path}.{i}" if path else str(i))
    elif isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
        yield path, float(v)


def _selector(t, i, keys):
    """The fewest ``KEY=VALUE`` of ``keys`` (in their order) that pick row ``i`` of ``t`` alone, as text
    (``""`` for a table of one row; None where no such selection can be written: a value with a space)."""
    if len(t) == 1:
        return ""
    r, picked = t.loc[i], []
    for k in keys:
        v = r[k]
        if isinstance(v, str):
            text = v
        elif isinstance(v, (int, float)) and not isinstance(v, bool) and v == v:
            text = f"{float(v):.12g}"
        else:
            text = None  # missing: no value to select by
        if text is None or " " in text:
            continue
        picked.append(f"{k}={text}")
        if sum(_matching(t, dict(p.split("=", 1) for p in picked))) == 1:
            return " ".join(picked)
    return None


def find(record, number):
    """The marker specs of the record folder ``record`` whose value shows as the text ``number``
    (``"12.95"``: any unit of :data:`UNITS`, as many decimals as it has)."""
    decimals = len(number.split(".")[1]) if "." in number else 0
    fmt = f".{decimals}f"
    out = []
    data = Path(record) / "data"
    for f in sorted(data.rglob("*")):
        rel = f.relative_to(data).as_posix()
        if f.suffix == ".json" and not f.name.endswith("-metadata.json"):
            cells = [("", field, v) for field, v in _leaves(json.loads(f.read_text()))]
        elif f.suffix == ".csv":
            try:
                t = read_table(f)
            except ValueError:
                continue
            keys = row_keys(t)
            cells = []
            for i, r in t.iterrows():
                sel = _selector(t, i, keys)
                if sel is None:
                    continue
                cells += [(sel, c, float(r[c])) for c in t.columns
                          if c not in keys and isinstance(r[c], (int, float)) and math.isfinite(float(r[c]))]
        else:
            continue
        for sel, field, v in cells:
            for unit, factor in UNITS.items():
                if format(v * factor, fmt) == number:
                    out.append(" ".join(x for x in (rel, sel, field, unit, fmt) if x))
    return out


def main(argv=None):
    import argparse

    ap = argparse.ArgumentParser(prog="python -m jcfpm.reporting.citations",
                                 description="the markers of a record whose value shows as a given number")
    sub = ap.add_subparsers(dest="cmd", required=True)
    f = sub.add_parser("find", help="print <!--rec ...--> markers whose value shows as NUMBER")
    f.add_argument("record", help="the record folder (docs/record)")
    f.add_argument("numbers", nargs="+", help="numbers as a page shows them (12.95, 0.00210)")
    a = ap.parse_args(argv)
    if not (Path(a.record) / "data").is_dir():
        ap.error(f"{a.record}: no data/ folder: not a record (snakemake -j2 record writes results/record)")
    for n in a.numbers:
        got = find(a.record, n)
        print(f"{n}:" + (" no value of the record shows as this" if not got else ""))
        for spec in got:
            print(f"  <!--rec {spec}-->{n}<!--/rec-->", flush=True)
    return 0


if __name__ == "__main__":
    import sys

    sys.exit(main())
