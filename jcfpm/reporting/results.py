"""Run files and study summaries as pandas objects, and the aggregation of run files into
``results/summary.h5`` and the study tables.

Loaders (every one returns pandas objects with the CF units of its columns in
``df.attrs["units"]``, ``{column: units}``, ``1`` for dimensionless and counts; text columns have
none; ``df.attrs["long_names"]`` describes the columns):

- :func:`load_run` ``(run.h5)``: the history, one row per sample (``step``, ``time``, ``strain``,
  ``stress``, ...), the run's root attributes in ``df.attrs``;
- :func:`load_cracks` ``(run.h5)``: one row per bond rupture (``step``, ``position_x``, ``mode`` and
  ``mode_name``, ``energy``, ``sphere_a``, ``sphere_b``, ``event``, ...);
- :func:`load_events` ``(run.h5)``: one row per acoustic-emission event;
- :func:`load_spheres` ``(run.h5)``: the final sphere state (position, radius, damage, displacement);
- :func:`load_runs` ``(summary.h5)``: the runs table, one row per (study, variant, seed);
- :func:`load_curve` ``(summary.h5, run)``: one run's history from the summary, and its attributes.

``summary.h5`` layout (h5py; no PyTables needed; written by :func:`jcfpm.io.write_summary`):

- group ``runs``: one 1-D dataset per column on the dimension ``run_index``, one row per (study,
  variant, seed), in this column order (:func:`collect`): ``study``, ``variant``, ``seed``; the
  factors ``method``, ``radius`` [m], ``fuzz`` [1] and every other key the study varies (one column
  each, numeric where its values are numbers: :func:`jcfpm.reporting.tables.variant_values`);
  ``run`` (the curve key) and ``file``; every simulation parameter (the run's value, the run file's
  where the study left the scene's default); then the results (:data:`RESULT_KEYS`: ``scene``'s
  strength ``peak_stress`` [Pa] and its name ``ucs``, ``uts``, ``sigma1_peak``,
  ``splitting_strength``, ``strain_at_peak``, ``young_modulus``, ``poisson_ratio``, ``dilatancy_*``,
  the confined and splitting scenes' results, counts, timings, ``status``); a numeric column has its
  CF ``units``, every column its ``long_name``;
- group ``curves/<study>/<variant>/seed~<seed>`` (the run file's path below ``results/runs/``,
  without ``.h5``; a file two studies share is stored once, under its owner's key, which the
  ``run`` column of both rows holds): the ``history`` datasets of the run with their ``units``,
  ``long_name`` and the dimension ``step``, and the run's root attributes.

Example::

    from jcfpm.reporting.results import load_curve, load_cracks, load_runs
    runs = load_runs("results/summary.h5")
    runs[["study", "variant", "seed", "ucs"]], runs.attrs["units"]["ucs"]      # 'Pa'
    curve, attrs = load_curve("results/summary.h5", runs.run[0])
    cracks = load_cracks(runs.file[0])
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError
from ..io import (ATTR_UNITS, CRACK_UNITS, EVENT_UNITS, FINISHED, attribute_units, cf_units,  # noqa: F401
                  read_file_attrs, read_group, read_run, read_summary_curve, read_summary_runs, write_summary)
from ..params import PARAMS
from .tables import variant_values

__all__ = ["load_run", "load_runs", "load_curve", "load_cracks", "load_events", "load_spheres", "collect",
           "write_summary", "study_table", "packing_rows", "study_run_attrs", "RESULT_KEYS", "PACKING_COLUMNS",
           "CRACK_COLUMNS", "EVENT_COLUMNS", "SPHERE_COLUMNS", "MODE_NAMES"]

#: the result columns of the runs table (run-file root attributes, in this order; a parameter of the
#: same name, e.g. ``scene`` or ``strain_rate``, is a parameter column instead)
RESULT_KEYS = (
    "scene", "status", "peak_stress", "ucs", "uts", "sigma1_peak", "splitting_strength", "strain_at_peak",
    "young_modulus", "poisson_ratio", "poisson_ratio_full", "dilatancy_stress", "dilatancy_fraction",
    # confined compression (jcfpm.scenes.confined)
    "deviator_peak", "hydrostatic_steps", "axial_start_step", "n_surface_loaded", "lateral_stress_second_half",
    "lateral_stress_prepeak", "lateral_stress_section_second_half", "lateral_stress_hydrostatic",
    "axial_stress_hydrostatic",
    # Brazilian splitting (jcfpm.scenes.brazilian)
    "peak_load", "centre_tension_ratio", "centre_compression_ratio", "centre_crack_stress", "centre_crack_fraction",
    "centre_tension_analytic", "centre_compression_analytic", "specimen_diameter", "specimen_length",
    "specimen_size_from", "specimen_axis", "loading_axis", "platen_speed", "n_strip_bottom", "n_strip_top",
    # every scene
    "n_particles", "n_bonds_initial", "coordination", "broken_tensile", "broken_shear", "n_cracks", "n_events",
    "spheres_shed", "steps", "dt", "layer_speed", "stress_area", "stress_area_method", "gauge_length",
    "n_bottom_layer", "n_top_layer", "n_lateral_gauge", "lw_volume", "kinetic_energy_initial", "wall_time_s",
    "setup_time_s", "jit_load_time_s", "particle_steps_per_s", "resumed_at_step", "packing_solid_fraction",
)
#: ``long_name`` of the runs table's columns other than the parameters (whose description is theirs)
COLUMN_NAMES = {
    "study": "study", "variant": "variant: the varied key~value pairs joined by / (base: none)",
    "seed": "packing seed", "run": "curve key (group curves/<run>)", "file": "run file",
    "method": "packing method", "radius": "mean sphere radius of the packing", "fuzz": "radius fuzz of the packing",
    "scene": "test scene",
    "status": "how the run ended (ok: failed past the peak; max_strain, max_steps, diverged ...)",
    "peak_stress": "peak stress (the scene's strength)", "ucs": "uniaxial compressive strength",
    "uts": "uniaxial tensile strength", "sigma1_peak": "peak axial stress of the confined test",
    "splitting_strength": "splitting tensile strength 2P/(pi L D)", "strain_at_peak": "strain at the peak",
    "young_modulus": "secant Young's modulus (10-50 % of the peak)", "poisson_ratio": "Poisson's ratio (lateral gauge)",
    "poisson_ratio_full": "Poisson's ratio (whole lateral surface)",
    "dilatancy_stress": "stress at the onset of dilatancy",
    "dilatancy_fraction": "dilatancy onset stress over the peak", "deviator_peak": "peak deviator stress",
    "hydrostatic_steps": "steps of the hydrostatic phase", "axial_start_step": "first step of the axial phase",
    "n_surface_loaded": "surface spheres under the confining pressure",
    "lateral_stress_second_half": "mean lateral stress, second half of the axial phase",
    "lateral_stress_prepeak": "mean lateral stress before the peak",
    "lateral_stress_section_second_half": "mean section lateral stress, second half of the axial phase",
    "lateral_stress_hydrostatic": "lateral stress at the end of the hydrostatic phase",
    "axial_stress_hydrostatic": "axial stress at the end of the hydrostatic phase", "peak_load": "peak platen load",
    "centre_tension_ratio": "centre horizontal tension over 2P/(pi L D)",
    "centre_compression_ratio": "centre vertical compression over 6P/(pi L D)",
    "centre_crack_stress": "splitting stress at the peak of the centre tension",
    "centre_crack_fraction": "centre crack stress over the peak",
    "centre_tension_analytic": "elastic disc's centre tension ratio",
    "centre_compression_analytic": "elastic disc's centre compression ratio", "specimen_diameter": "specimen diameter",
    "specimen_length": "specimen length", "specimen_size_from": "where the specimen size came from",
    "specimen_axis": "specimen axis", "loading_axis": "loading axis", "platen_speed": "platen speed",
    "n_strip_bottom": "spheres of the bottom bearing strip", "n_strip_top": "spheres of the top bearing strip",
    "n_particles": "spheres", "n_bonds_initial": "initial bonds", "coordination": "initial bonds per sphere",
    "broken_tensile": "bonds broken in tension", "broken_shear": "bonds broken in shear", "n_cracks": "cracks",
    "n_events": "acoustic-emission events", "spheres_shed": "spheres shed by the specimen", "steps": "time steps",
    "dt": "time step", "layer_speed": "speed of each loaded layer", "stress_area": "stress area",
    "stress_area_method": "how the stress area was obtained", "gauge_length": "gauge length",
    "n_bottom_layer": "spheres of the bottom loaded layer", "n_top_layer": "spheres of the top loaded layer",
    "n_lateral_gauge": "spheres of the lateral gauge", "lw_volume": "volume of the Love-Weber stress region",
    "kinetic_energy_initial": "initial kinetic energy", "wall_time_s": "wall time of the run",
    "setup_time_s": "set-up time", "jit_load_time_s": "kernel load time",
    "particle_steps_per_s": "sphere steps per second",
    "resumed_at_step": "step the run was resumed at (-1: not resumed)",
    "packing_solid_fraction": "solid fraction of the packing", "threads": "numba threads",
}
#: the text results: ``""`` in the rows of a run file without them
TEXT_RESULTS = ("scene", "status", "specimen_size_from", "specimen_axis", "loading_axis", "stress_area_method")
#: the factor columns every runs table has (the packing's); a study's other varied keys follow them
PACKING_FACTORS = ("method", "radius", "fuzz")
FACTOR_UNITS = {"seed": "1", "radius": "m", "fuzz": "1"}


def curve_key(study, variant, seed):
    """The key of a run's curve in ``summary.h5``: ``<study>/<variant>/seed~<seed>``, its run file's path
    below ``results/runs/`` without ``.h5``."""
    return f"{study}/{variant}/seed~{seed}"


def _curve_keys(runs):
    """``{run file: curve key}``: the key of the entry whose own path the file is (the owner of a file
    two studies share), else of the first entry that names it; a key made unique where two files would
    share one."""
    keys = {}
    for r in runs:
        f, own = str(r["path"]), curve_key(r["study"], r["variant"], r["seed"])
        mine = Path(f).with_suffix("").as_posix().endswith(own)
        if f not in keys or (mine and not Path(f).with_suffix("").as_posix().endswith(keys[f])):
            keys[f] = own
    seen, out = set(), {}
    for f, k in keys.items():
        key, i = k, 1
        while key in seen:
            i += 1
            key = f"{k}~{i}"
        seen.add(key)
        out[f] = key
    return out


def _variant_factors(variant):
    try:
        return variant_values(variant)
    except ValueError:  # not a key~value path (a hand-made index): no factors
        return {}


def collect(runs):
    """The runs table of a study index and its curves, for :func:`jcfpm.io.write_summary`.

    ``runs``: dicts with ``study``, ``variant`` (path ``key~value/...``, ``base``), ``seed``,
    ``packing`` (``method``, ``radius``, ``fuzz``), ``params`` and ``path`` (the run file), as
    :func:`jcfpm.studies.design.run_index` gives them.  Returns ``(df, curves)``: ``df`` one row per
    entry, columns in the order of the module docstring, ``df.attrs["units"]`` (CF units of every
    numeric column) and ``df.attrs["long_names"]``; ``curves`` ``{curve key: (history, attrs, units)}``,
    one per run file (:func:`curve_key`; the ``run`` column).
    """
    runs = list(runs)
    keys = _curve_keys(runs)
    curves, rows = {}, []
    factors = list(PACKING_FACTORS)
    for r in runs:
        f = str(r["path"])
        if keys[f] not in curves:
            run = read_run(f)
            curves[keys[f]] = (run["history"], run["attrs"], {k: run["units"][k] for k in run["history"]
                                                             if k in run["units"]})
        at = curves[keys[f]][1]
        values = _variant_factors(r["variant"])
        factors += [k for k in values if k not in factors]
        row = dict(study=r["study"], variant=r["variant"], seed=int(r["seed"]), method=r["packing"]["method"],
                   radius=float(r["packing"]["radius"]), fuzz=float(r["packing"]["fuzz"]))
        for k, v in values.items():
            if k not in row and k not in PARAMS:
                row[k] = v
        row.update(run=keys[f], file=f)
        for k in PARAMS:  # a varied one among them is a factor column
            if k in row:
                continue
            v = r["params"].get(k)
            if v is None:
                v = at.get(k, values.get(k))  # the study left it to the scene: the value the run used
            if k in r["params"] or k in at or k in values:
                row[k] = np.nan if v is None else v
        for k in RESULT_KEYS:
            if k not in row:
                row[k] = at.get(k, "" if k in TEXT_RESULTS else np.nan)
        rows.append(row)
    lead = ["study", "variant", "seed"] + factors + ["run", "file"]
    params = [k for k in PARAMS if k not in lead and any(k in row for row in rows)]
    results = [k for k in RESULT_KEYS if k not in lead and k not in params]
    df = pd.DataFrame(rows, columns=lead + params + results)
    units, names = {}, {}
    for col in df.columns:
        if col in PARAMS:
            u, names[col] = cf_units(PARAMS[col].unit), PARAMS[col].description
        else:
            u, names[col] = FACTOR_UNITS.get(col) or ATTR_UNITS.get(col), COLUMN_NAMES.get(col, col)
        if u and _numeric(df[col]):
            units[col] = u
    df.attrs["units"], df.attrs["long_names"] = units, names
    return df, curves


def _numeric(s):
    if s.dtype.kind in "biuf":
        return True
    return s.dtype == object and all(x is None or isinstance(x, (int, float, np.number, np.bool_)) for x in s)


def _decode(v):
    if v.dtype.kind in "OS":
        return np.asarray([x.decode() if isinstance(x, bytes) else x for x in v], dtype=object)
    return v


def load_run(path):
    """The history of one run file as a pandas DataFrame, one row per sample (columns ``step``,
    ``time``, ``strain``, ``stress``, ...).

    ``df.attrs`` holds the run's root attributes (summary, parameters, versions) and
    ``df.attrs["units"]`` the units of every column and attribute that has one (CF strings:
    ``Pa``, ``s``, ``J``, ``1`` for dimensionless).  Example::

        df = load_run("run.h5")
        df.plot(x="strain", y="stress")
        df.attrs["status"], df.attrs["peak_stress"], df.attrs["units"]["stress"]
    """
    run = read_run(path)
    df = pd.DataFrame(run["history"])
    df.attrs = dict(run["attrs"])
    df.attrs["units"] = run["units"]
    df.attrs["file"] = str(path)
    return df


def load_runs(path="results/summary.h5"):
    """The runs table of a study summary: one row per study, variant and seed.

    Parameters
    ----------
    path : str or Path
        A ``summary.h5`` (rule ``aggregate``, :func:`jcfpm.io.write_summary`).

    Returns
    -------
    pandas.DataFrame
        Columns in the stored order (``study``, ``variant``, ``seed``, the factors, ``run``,
        ``file``, the parameters, the results: module docstring); ``df.attrs["units"]`` the CF units
        of every numeric column, ``df.attrs["long_names"]`` what each column is.  Summaries written
        before the order was stored come back with ``study``, ``variant``, ``seed`` first, the rest
        alphabetical.

    Raises
    ------
    InputError
        ``path`` is missing or not a summary (the message names it).

    Examples
    --------
    >>> runs = load_runs("results/summary.h5")                       # doctest: +SKIP
    >>> runs[runs.study == "gamma"].groupby("gamma").ucs.mean()      # doctest: +SKIP
    >>> runs.attrs["units"]["ucs"]                                   # doctest: +SKIP
    'Pa'
    """
    got = read_group(path, "runs", kind="jcfpm-summary")
    if got is None:
        raise InputError(f"{path}: no 'runs' group: not a jcfpm summary")
    data, units, names, _ = got
    lead = [k for k in ("study", "variant", "seed") if k in data]
    cols = lead + [k for k in data if k not in lead]
    df = pd.DataFrame({k: _decode(data[k]) for k in cols}, columns=cols)
    df.attrs = {"units": units, "long_names": names, "file": str(path)}
    return df


def load_curve(path, run):
    """One run's history from a study summary, and the run's attributes.

    Parameters
    ----------
    path : str or Path
        A ``summary.h5``.
    run : str
        The ``run`` column of :func:`load_runs` (``study/variant/seed~N``; ``run0000`` in
        summaries written before the curves were keyed by their run).

    Returns
    -------
    (pandas.DataFrame, dict)
        The history, one row per sample (``step``, ``strain``, ``stress``, ...), with ``df.attrs``
        the run's root attributes plus ``units`` (``{column or attribute: CF units}``) and
        ``long_names``; and the run's root attributes as a dict.

    Examples
    --------
    >>> runs = load_runs("results/summary.h5")                          # doctest: +SKIP
    >>> curve, attrs = load_curve("results/summary.h5", runs.run[0])    # doctest: +SKIP
    >>> curve.plot(x="strain", y="stress"); attrs["ucs"]                # doctest: +SKIP
    """
    got = read_group(path, f"curves/{run}", kind="jcfpm-summary")
    if got is None:
        raise InputError(f"{path}: no curve {run!r} (group curves/{run})")
    hist, units, names, attrs = got
    df = pd.DataFrame(hist)
    df.attrs = dict(attrs)
    df.attrs["units"] = {**attribute_units(attrs), **units}
    df.attrs["long_names"] = names
    df.attrs["file"], df.attrs["run"] = str(path), run
    return df, attrs


#: the columns of :func:`load_cracks` (a crack group's other datasets follow them)
CRACK_COLUMNS = ("step", "time", "strain", "position_x", "position_y", "position_z", "normal_x", "normal_y",
                 "normal_z", "mode", "mode_name", "energy", "area", "sphere_a", "sphere_b", "bond", "event")
#: the columns of :func:`load_events`
EVENT_COLUMNS = ("step", "end_step", "time", "strain", "position_x", "position_y", "position_z", "n_cracks",
                 "energy", "magnitude")
#: the columns of :func:`load_spheres` (``displacement*`` only where the run file has ``positions0``)
SPHERE_COLUMNS = ("position_x", "position_y", "position_z", "radius", "velocity_x", "velocity_y", "velocity_z",
                  "bonds_initial", "broken_tensile", "broken_shear", "damage", "displacement_x", "displacement_y",
                  "displacement_z", "displacement")
#: ``mode`` of a crack or bond (``flag_values`` / ``flag_meanings`` of the run file) -> ``mode_name``
MODE_NAMES = {0: "intact", 1: "tensile", 2: "shear"}
_SPLIT = {"position": ("position_x", "position_y", "position_z"), "normal": ("normal_x", "normal_y", "normal_z"),
          "sphere_ids": ("sphere_a", "sphere_b"), "positions": ("position_x", "position_y", "position_z"),
          "velocities": ("velocity_x", "velocity_y", "velocity_z")}


def _table(arrays, units, names, columns, index):
    """A DataFrame of a run file group's datasets: 2-D ones split into a column per component
    (:data:`_SPLIT`, else ``<name>_<i>``), the units and long names carried over to the new columns;
    every one of ``columns`` present (empty where the group has no rows)."""
    data, cu, cn = {}, {}, {}
    for k, v in arrays.items():
        parts = [k] if v.ndim == 1 else list(_SPLIT.get(k, [f"{k}_{i}" for i in range(v.shape[1])]))
        for i, c in enumerate(parts):
            data[c] = v if v.ndim == 1 else v[:, i]
            if k in units:
                cu[c] = units[k]
            if k in names:
                cn[c] = names[k] + ("" if v.ndim == 1 else f" ({c.rsplit('_', 1)[-1]})")
    n = len(next(iter(data.values()))) if data else 0
    for c in columns:
        data.setdefault(c, np.zeros(n, dtype=object if c == "mode_name" else float) if n == 0 else np.full(n, np.nan))
    # the declared columns' units also where the group has no rows: their own, or their vector's
    for k, parts in _SPLIT.items():
        for c in parts:
            if k in units and c in columns:
                cu.setdefault(c, units[k])
    for c in columns:
        if c in units:
            cu.setdefault(c, units[c])
    df = pd.DataFrame(data, columns=list(columns) + [c for c in data if c not in columns])
    df.index.name = index
    return df, cu, cn


def _run_group(path, group):
    """``read_group`` of a run file's group, ``({}, {}, {}, {})`` for a group the file lacks."""
    got = read_group(path, group, kind="jcfpm-run")
    return got if got is not None else ({}, {}, {}, {})


def _finish(df, units, names, attrs, path):
    df.attrs = dict(attrs)
    df.attrs["units"] = {c: u for c, u in units.items() if c in df.columns}
    df.attrs["long_names"] = {c: n for c, n in names.items() if c in df.columns}
    df.attrs["file"] = str(path)
    return df


def load_cracks(run_path):
    """The cracks of a run file: one row per bond rupture, in order (step, then bond).

    Parameters
    ----------
    run_path : str or Path
        A run file (``jcfpm simulate``, ``results/runs/.../seed~N.h5``).

    Returns
    -------
    pandas.DataFrame
        Index ``crack``; columns :data:`CRACK_COLUMNS`: ``step``, ``time`` [s], ``strain`` [1],
        ``position_x`` / ``_y`` / ``_z`` [m] (contact point at the rupture), ``normal_x`` / ``_y`` /
        ``_z`` [1] (unit, from ``sphere_a`` to ``sphere_b``), ``mode`` (1 tensile, 2 shear) and
        ``mode_name`` (``'tensile'``, ``'shear'``), ``energy`` [J] (what the bond held), ``area`` [m2],
        ``sphere_a``, ``sphere_b`` (sphere numbers, packing order: rows of :func:`load_spheres`),
        ``bond`` (row of the run file's ``final/bond_ids``), ``event`` (row of :func:`load_events`).
        ``df.attrs["units"]`` ``{column: CF units}``, ``df.attrs["long_names"]``.  A run without
        cracks (none broke, or a file written before they were recorded): no rows, the same columns.

    Raises
    ------
    InputError
        ``run_path`` is missing or not a run file (the message names it).

    Examples
    --------
    >>> cracks = load_cracks("run.h5")                                   # doctest: +SKIP
    >>> cracks.groupby("mode_name").energy.sum()                         # doctest: +SKIP
    >>> cracks.plot.scatter(x="position_x", y="position_z", c="step")    # doctest: +SKIP
    """
    arrays, units, names, _ = _run_group(run_path, "cracks")
    units = {**CRACK_UNITS, **units}
    df, cu, cn = _table(arrays, units, names, CRACK_COLUMNS, "crack")
    if len(df):
        df["mode_name"] = [MODE_NAMES.get(int(m), str(m)) for m in df["mode"]]
    cn["mode_name"] = "failure mode (tensile, shear)"
    return _finish(df, cu, cn, {}, run_path)


def load_events(run_path):
    """The acoustic-emission events of a run file (cracks clustered as Yade's ``recordMoments``).

    Parameters
    ----------
    run_path : str or Path
        A run file.

    Returns
    -------
    pandas.DataFrame
        Index ``event`` (the ``event`` column of :func:`load_cracks`); columns :data:`EVENT_COLUMNS`:
        ``step`` and ``end_step`` (first and last crack), ``time`` [s], ``strain`` [1],
        ``position_x`` / ``_y`` / ``_z`` [m] (centroid), ``n_cracks``, ``energy`` [J], ``magnitude`` [1].
        ``df.attrs`` holds the clustering parameters and formulas (``moment_radius_factor``,
        ``magnitude_formula``, ...), ``units`` and ``long_names``.  A run without events: no rows,
        the same columns.

    Raises
    ------
    InputError
        ``run_path`` is missing or not a run file (the message names it).

    Examples
    --------
    >>> events = load_events("run.h5")                          # doctest: +SKIP
    >>> events.magnitude.hist(); events.attrs["magnitude_formula"]  # doctest: +SKIP
    """
    arrays, units, names, attrs = _run_group(run_path, "events")
    units = {**EVENT_UNITS, **units}
    df, cu, cn = _table(arrays, units, names, EVENT_COLUMNS, "event")
    return _finish(df, cu, cn, attrs, run_path)


_SPHERE_RENAME = {"radii": "radius", "sphere_damage": "damage", "sphere_broken_tensile": "broken_tensile",
                  "sphere_broken_shear": "broken_shear", "sphere_bonds_initial": "bonds_initial"}


def load_spheres(run_path):
    """The final state of a run's spheres: one row per sphere, in packing order.

    Parameters
    ----------
    run_path : str or Path
        A run file.

    Returns
    -------
    pandas.DataFrame
        Index ``sphere`` (the sphere numbers of :func:`load_cracks`' ``sphere_a``, ``sphere_b``);
        columns ``position_x`` / ``_y`` / ``_z`` [m] (at the end), ``radius`` [m], ``velocity_x`` /
        ``_y`` / ``_z`` [m s-1], ``bonds_initial``, ``broken_tensile``, ``broken_shear`` (its bonds),
        ``damage`` [1] (broken over initial bonds, Yade's damageIndex), and where the run file has the
        initial positions ``displacement_x`` / ``_y`` / ``_z`` and ``displacement`` (its length) [m]
        (:data:`SPHERE_COLUMNS`); a scene's other per-sphere arrays follow.  ``df.attrs["units"]``,
        ``df.attrs["long_names"]``.

    Raises
    ------
    InputError
        ``run_path`` is missing or not a run file (the message names it).

    Examples
    --------
    >>> s = load_spheres("run.h5")                                    # doctest: +SKIP
    >>> s[s.damage > 0.5].plot.scatter(x="position_x", y="position_z")  # doctest: +SKIP
    """
    arrays, units, names, _ = _run_group(run_path, "final")
    if "positions" not in arrays:
        raise InputError(f"{run_path}: no final/positions: not a complete run file")
    n = len(arrays["positions"])
    keep = {k: v for k, v in arrays.items()
            if v.ndim >= 1 and len(v) == n and not k.startswith("bond_") and k not in ("bottom_layer", "top_layer")}
    p0 = keep.pop("positions0", None)
    ren = {k: _SPHERE_RENAME.get(k, k[len("sphere_"):] if k.startswith("sphere_") else k) for k in keep}
    df, cu, cn = _table({ren[k]: v for k, v in keep.items()}, {ren[k]: u for k, u in units.items() if k in ren},
                        {ren[k]: x for k, x in names.items() if k in ren}, [], "sphere")
    if p0 is not None:
        u = arrays["positions"] - p0
        for i, c in enumerate("xyz"):
            df[f"displacement_{c}"] = u[:, i]
            cu[f"displacement_{c}"], cn[f"displacement_{c}"] = units.get("positions0", "m"), f"displacement ({c})"
        df["displacement"] = np.linalg.norm(u, axis=1)
        cu["displacement"], cn["displacement"] = units.get("positions0", "m"), "displacement length"
    order = [c for c in SPHERE_COLUMNS if c in df.columns]
    df = df[order + [c for c in df.columns if c not in order]]
    return _finish(df, cu, cn, {}, run_path)


def study_table(df, study):
    """Mean, spread (sample std) and count per variant of one study, in readable units."""
    d = df[df.study == study].copy()
    d["ucs_mpa"] = d.ucs / 1e6
    d["young_gpa"] = d.young_modulus / 1e9
    ok = d.status.isin(FINISHED)
    agg = {"ucs_mpa": ["mean", "std", "min", "max"], "strain_at_peak": ["mean", "std"],
           "young_gpa": ["mean", "std"], "n_bonds_initial": "mean", "coordination": "mean",
           "broken_tensile": "mean", "broken_shear": "mean", "n_particles": "mean", "wall_time_s": "mean",
           "seed": "count"}
    if "scene" in d and (d.scene.fillna("uniaxial") != "uniaxial").any():
        # other scenes than compression: their strength (uts, ...) is peak_stress; ucs is NaN there
        d["peak_mpa"] = d.peak_stress / 1e6
        agg = {"peak_mpa": ["mean", "std"], **agg}
    t = d[ok].groupby("variant", sort=False).agg(agg)
    t.columns = ["_".join(c) if c[1] not in ("mean",) else c[0] for c in t.columns]
    t = t.rename(columns={"seed_count": "n_seeds"})
    bad = d[~ok].groupby("variant", sort=False).status.first()
    # finished without failing (max_strain / max_steps before the post-peak drop): the peak is no strength
    unfailed = d[ok & (d.status != "ok")].groupby("variant", sort=False).status.agg(
        lambda s: f"no failure reached ({', '.join(sorted(set(s)))} in {len(s)} of the seeds): peak so far")
    if len(bad) or len(unfailed):
        t["status"] = "ok"
        for v, s in unfailed.items():
            t.loc[v, "status"] = s
        for v, s in bad.items():
            if v not in t.index:
                t.loc[v] = np.nan
            t.loc[v, "status"] = s
    return t.reset_index()


#: the columns of :func:`packing_rows`
PACKING_COLUMNS = ("method", "radius_mm", "fuzz", "seed", "n_particles", "solid_fraction_pct", "file")


def packing_rows(paths):
    """Count and solid fraction of packing files (read from their attributes); the columns
    :data:`PACKING_COLUMNS` also when there is none (a study of the user's own packing files only)."""
    rows = []
    for p in paths:
        a = read_file_attrs(p)
        rows.append(dict(method=a.get("generator"), radius_mm=1e3 * float(a["radius"]), fuzz=float(a.get("fuzz", 0)),
                         seed=int(a.get("seed", 1)), n_particles=int(a["n_particles"]),
                         solid_fraction_pct=100 * float(a["solid_fraction"]), file=str(p)))
    return pd.DataFrame(rows, columns=list(PACKING_COLUMNS))


def study_run_attrs(index):
    """``(entry, attrs)`` for each run of a study index (dicts with ``study`` and ``path``), reading
    each run file's attributes once per study: a file that two studies share (a study's base run is
    another's variant) appears once under each."""
    seen = set()
    for r in index:
        if (r["study"], r["path"]) not in seen:
            seen.add((r["study"], r["path"]))
            yield r, read_run(r["path"])["attrs"]


