"""Files: the only module that reads or writes them.

Packing file (HDF5, ``PACK.h5``)
    datasets ``positions`` (sphere, xyz) float64 [m] and ``radii`` (sphere,) float64 [m];
    root attributes: ``generator``, every generator argument, ``shape``,
    specimen size [m], ``solid_fraction`` [-], ``n_particles``, ``jcfpm_version``, each
    number with its ``<name>_units`` (:data:`PACKING_UNITS`).
Yade SpherePack text file
    one sphere a line, ``x y z r [clumpId]`` [m], ``#`` comments; the line index
    (comments excluded) is Yade's body id.

Every dataset has a CF ``units`` attribute (``1``: dimensionless or a count; text datasets a
``long_name`` instead) and real netCDF dimensions: each axis is attached to a dimension scale,
a small index dataset (``arange``, ``units = 1``; :func:`index_scale`) named after the
dimension (``sphere``, ``bond``, ``xyz``, ``pair``, ``crack``, ``event``, ``run_index``; the
history's ``step`` is its own scale), so that ``xarray.open_dataset(path, group=...,
engine="h5netcdf")`` sees these dimensions, not ``phony_dim_*``.  The readers leave the index
datasets out (:func:`is_index`).

Every writer goes through :func:`atomic_path`: the data is written to a hidden
temporary name in the same folder and renamed when complete, so a killed job never
leaves a file that looks finished.
"""
from __future__ import annotations

import contextlib
import os
from pathlib import Path

import h5py
import numpy as np

from . import __version__
from .errors import InputError

__all__ = ["InputError"]  # re-exported: callers catch it from here or from jcfpm.errors


@contextlib.contextmanager
def atomic_path(path):
    """Yield a temporary path beside ``path``; rename it to ``path`` only on success."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part-{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _now():
    """The time now, ISO 8601 in UTC (the ``date_created`` attribute of every file)."""
    import datetime

    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


def _attr_value(v):
    """HDF5-storable form of an attribute (None becomes the string 'none')."""
    if v is None:
        return "none"
    if isinstance(v, (bool, np.bool_)):
        return np.bool_(v)
    if isinstance(v, (list, tuple)):
        return np.asarray(v)
    return v


def read_attrs(obj):
    """The attributes of an HDF5 object as Python values (bytes decoded, numpy scalars as Python
    scalars: a boolean attribute, which h5py stores as an HDF5 enum, comes back a ``bool``)."""
    out = {}
    for k, v in obj.attrs.items():
        if isinstance(v, bytes):
            v = v.decode()
        elif isinstance(v, np.generic):
            v = v.item()
        out[k] = v
    return out


# ----------------------------------------------------------------------------- dimensions
#: ``long_name`` of the index datasets (dimension scales) of every file
INDEX_NAMES = {
    "sphere": "sphere number (packing order)", "bond": "bond number (row of final/bond_ids)",
    "xyz": "Cartesian component (0 x, 1 y, 2 z)", "pair": "member of the pair (0 first, 1 second)",
    "crack": "crack number (bond rupture, in order)", "event": "acoustic-emission event number",
    "run_index": "row of the runs table", "sample": "sample number",
    "bottom_layer_sphere": "sphere of the bottom loaded layer", "top_layer_sphere": "sphere of the top loaded layer",
}
#: the dimension of a trailing axis of this length (positions, normals: ``xyz``; sphere pairs: ``pair``)
COMPONENT_DIMS = {3: "xyz", 2: "pair"}


def index_scale(group, name, n):
    """The dimension scale ``name`` of ``group``: an index dataset ``arange(n)`` with ``units = 1``
    and a ``long_name`` (:data:`INDEX_NAMES`), made on first use.  ``None`` where ``group`` already
    has a dataset ``name`` that is not this scale (another length, or data)."""
    if name in group:
        d = group[name]
        return d if isinstance(d, h5py.Dataset) and d.is_scale and d.shape == (n,) else None
    big = n > 1024  # an arange compresses to almost nothing: the index adds little to a large file
    d = group.create_dataset(name, data=np.arange(n, dtype=np.int32 if n < 2**31 else np.int64),
                             compression="gzip" if big else None, shuffle=big)
    d.attrs["units"] = "1"
    d.attrs["long_name"] = INDEX_NAMES.get(name, f"index of dimension {name}")
    d.make_scale(name)
    return d


def attach_dims(group, dset, names):
    """Attach each axis of ``dset`` to the dimension scale of ``names`` (:func:`index_scale`); an axis
    whose name is taken by a scale of another length gets its own, ``<dataset>_dim<axis>``."""
    base = dset.name.rsplit("/", 1)[-1]
    for axis, n in enumerate(dset.shape):
        name = names[axis] if axis < len(names) else COMPONENT_DIMS.get(n, f"{base}_dim{axis}")
        scale = index_scale(group, name, n)
        if scale is None:
            scale = index_scale(group, f"{base}_dim{axis}", n)
        dset.dims[axis].attach_scale(scale)


def is_index(dset):
    """True for an index dataset of :func:`index_scale` (a dimension scale other than the history's
    ``step``, which is data): what the readers leave out."""
    return isinstance(dset, h5py.Dataset) and dset.name.rsplit("/", 1)[-1] != "step" and dset.is_scale


def data_keys(group):
    """The datasets of ``group`` that are data (index datasets left out), in the group's order."""
    return [k for k, v in group.items() if isinstance(v, h5py.Dataset) and not is_index(v)]


def read_group(path, group, kind=None):
    """One group of an HDF5 file: ``(arrays, units, long_names, attrs)`` (the data datasets in the
    group's order, :func:`data_keys`; CF ``units`` or the older ``unit``), ``None`` when the file has
    no such group.  With ``kind`` the file's root ``kind`` must be it.  A missing, foreign or unreadable
    file raises :class:`InputError` naming it."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: not found")
    try:
        with h5py.File(path, "r") as f:
            if kind is not None and _text(f.attrs.get("kind")) != kind:
                raise InputError(f"{path}: not a {kind} file (kind = {_text(f.attrs.get('kind'))!r})")
            if group not in f or not isinstance(f[group], h5py.Group):
                return None
            g = f[group]
            keys = data_keys(g)
            arrays = {k: g[k][...] for k in keys}
            units = {k: dataset_units(g[k]) for k in keys if "units" in g[k].attrs or "unit" in g[k].attrs}
            names = {k: _text(g[k].attrs["long_name"]) for k in keys if "long_name" in g[k].attrs}
            return arrays, units, names, read_attrs(g)
    except OSError as e:
        raise InputError(f"{path}: unreadable or truncated HDF5 file ({e})") from None


def _text(v):
    return v.decode() if isinstance(v, bytes) else v


# ----------------------------------------------------------------------------- packings
#: CF units of a packing file's numeric root attributes (each written as ``<name>_units``)
PACKING_UNITS = {
    "radius": "m", "fuzz": "1", "seed": "1", "diameter": "m", "height": "m", "box_lx": "m", "box_ly": "m",
    "box_lz": "m", "specimen_volume": "m3", "solid_fraction": "1", "n_particles": "1", "cell_n_particles": "1",
    "cell_solid_fraction": "1", "cell_lx": "m", "cell_ly": "m", "cell_lz": "m", "cell_repeat": "1",
    "cloud_solid_fraction": "1", "compaction_steps": "1", "compaction_stage_steps": "1", "max_cell_overlap": "1",
    "relax_iterations": "1", "relax_list_builds": "1", "relax_momentum": "1", "overlap_tol": "1", "gap": "m",
    "rsa_tries": "1", "rsa_tries_per_volume": "1",
}
PACKING_NAMES = {"positions": "sphere centre", "radii": "sphere radius"}


def write_packing(path, positions, radii, attrs=None, clump_id=None):
    """Write a packing HDF5 file atomically.

    positions : (n, 3) float64 [m]; radii : (n,) float64 [m]; attrs : dict of scalars/strings;
    clump_id : (n,) int, the clump of each sphere (-1: a sphere on its own; :mod:`jcfpm.core.clumps`), or
    None (spheres only; no dataset); with clumps, ``attrs`` must give ``clump_discretization``.
    The datasets lie on the dimensions ``sphere`` and ``xyz`` (:func:`attach_dims`); each numeric
    attribute of :data:`PACKING_UNITS` gets its ``<name>_units``.
    """
    positions = np.ascontiguousarray(positions, dtype=np.float64)
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if positions.ndim != 2 or positions.shape[1] != 3 or radii.shape != (positions.shape[0],):
        raise ValueError("positions must be (n, 3) and radii (n,)")
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["kind"] = "jcfpm-packing"
            f.attrs["jcfpm_version"] = __version__
            f.attrs["n_particles"] = len(radii)
            for k, v in (attrs or {}).items():
                f.attrs[k] = _attr_value(v)
            f.attrs.setdefault("date_created", _now())
            for k, u in PACKING_UNITS.items():
                if k in f.attrs and not isinstance(f.attrs[k], (str, bytes)):
                    f.attrs[k + "_units"] = u
            for name, data, dims in (("positions", positions, ("sphere", "xyz")), ("radii", radii, ("sphere",))):
                d = f.create_dataset(name, data=data)
                d.attrs["units"] = "m"
                d.attrs["long_name"] = PACKING_NAMES[name]
                attach_dims(f, d, dims)
            if clump_id is not None:
                if "clump_discretization" not in (attrs or {}):
                    raise ValueError("write_packing: a packing with clumps needs attrs['clump_discretization']")
                d = f.create_dataset("clump_id", data=np.asarray(clump_id, dtype=np.int32))
                d.attrs["units"] = "1"
                d.attrs["long_name"] = "clump of each sphere (-1: a sphere on its own)"
                attach_dims(f, d, ("sphere",))


def read_yade_text(path):
    """Read a Yade SpherePack text file (``x y z r [clumpId]``).

    Returns positions (n, 3) [m], radii (n,) [m].  Raises :class:`InputError` naming
    the line of the first bad row (wrong column count, not numeric, radius <= 0).
    """
    path = Path(path)
    rows = []
    with open(path, "r", errors="replace") as fh:
        for lineno, line in enumerate(fh, start=1):
            s = line.split("#", 1)[0].strip()
            if not s:
                continue
            parts = s.split()
            if len(parts) not in (4, 5):
                raise InputError(
                    f"{path}:{lineno}: expected 4 or 5 columns (x y z r [clumpId]), got {len(parts)}")
            try:
                vals = [float(p) for p in parts[:4]]
            except ValueError:
                raise InputError(f"{path}:{lineno}: not numeric: {s!r}") from None
            if not np.all(np.isfinite(vals)):
                raise InputError(f"{path}:{lineno}: non-finite value: {s!r}")
            if vals[3] <= 0:
                raise InputError(f"{path}:{lineno}: radius = {vals[3]}: must be > 0")
            rows.append(vals)
    if not rows:
        raise InputError(f"{path}: no spheres found (empty or only comments)")
    arr = np.asarray(rows, dtype=np.float64)
    return np.ascontiguousarray(arr[:, :3]), np.ascontiguousarray(arr[:, 3])


def write_yade_text(path, positions, radii, clump_id=None):
    """Write a Yade SpherePack text file readable by ``SpherePack.load`` (no header line:
    Yade 2023.02a refuses comment lines); the fifth column is each sphere's clump (-1: none)."""
    ids = np.full(len(radii), -1, dtype=np.int64) if clump_id is None else np.asarray(clump_id, dtype=np.int64)
    with atomic_path(path) as tmp:
        with open(tmp, "w") as fh:
            for (x, y, z), r, c in zip(positions, radii, ids):
                fh.write(f"{x:.17g} {y:.17g} {z:.17g} {r:.17g} {c:d}\n")


def read_clumps(path):
    """The clump of each sphere of the packing ``path`` ((n,) int64, -1: a sphere on its own), or None for a
    packing of spheres only: the HDF5 dataset ``clump_id``, or a Yade text file's fifth column (clumpId)."""
    path = Path(path)
    if h5py.is_hdf5(path):
        with h5py.File(path, "r") as f:
            return np.asarray(f["clump_id"][...], dtype=np.int64) if "clump_id" in f else None
    ids = []
    with open(path, "r", errors="replace") as fh:
        for line in fh:
            parts = line.split("#", 1)[0].split()
            if parts:
                ids.append(int(float(parts[4])) if len(parts) == 5 else -1)
    ids = np.asarray(ids, dtype=np.int64)
    return ids if np.any(ids >= 0) else None


def read_packing(path):
    """Read a packing: a jcfpm HDF5 file or a Yade text file (decided by content).

    Returns ``(positions (n,3) [m], radii (n,) [m], attrs dict)``.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"packing = {str(path)!r}: file not found")
    if h5py.is_hdf5(path):
        try:
            with h5py.File(path, "r") as f:
                if "positions" not in f or "radii" not in f:
                    raise InputError(f"{path}: HDF5 file has no 'positions'/'radii' datasets: not a packing")
                pos = np.ascontiguousarray(f["positions"][...], dtype=np.float64)
                rad = np.ascontiguousarray(f["radii"][...], dtype=np.float64)
                attrs = read_attrs(f)
        except OSError as e:
            raise InputError(f"{path}: unreadable HDF5 file ({e})") from None
        if pos.ndim != 2 or pos.shape[1] != 3 or rad.shape != (pos.shape[0],):
            raise InputError(f"{path}: positions must be (n, 3) and radii (n,), got {pos.shape} and {rad.shape}")
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(rad)) and np.all(rad > 0)):
            raise InputError(f"{path}: non-finite positions or non-positive radii")
        attrs.setdefault("source_format", "jcfpm-hdf5")
        return pos, rad, attrs
    pos, rad = read_yade_text(path)
    return pos, rad, {"source_format": "yade-text", "source": str(path)}


# ----------------------------------------------------------------------------- run files
#: ``status`` of a run that finished normally (set by jcfpm.loading: stopped after the peak, or at
#: max_strain / max_steps); anything else (``diverged at step N: ...``) is a failed run
FINISHED = ("ok", "max_strain", "max_steps")
#: CF / UDUNITS unit strings ("1": dimensionless or a count) of the history datasets
HISTORY_UNITS = {
    "step": "1", "time": "s", "strain": "1", "stress": "Pa", "broken_tensile": "1",
    "broken_shear": "1", "kinetic_energy": "J", "work": "J", "elastic_energy": "J", "n_interactions": "1",
}
HISTORY_NAMES = {
    "step": "time step number", "time": "simulated time", "strain": "axial strain (loading sense positive)",
    "stress": "axial stress (loading sense positive)", "broken_tensile": "bonds broken in tension (cumulative)",
    "broken_shear": "bonds broken in shear (cumulative)", "kinetic_energy": "kinetic energy of the spheres",
    "work": "work of the loading", "elastic_energy": "elastic energy stored in the interactions",
    "n_interactions": "interactions (bonds and contacts)",
}
FINAL_UNITS = {
    "positions": "m", "velocities": "m s-1", "radii": "m", "bond_ids": "1", "bond_broken": "1",
    "bond_mode": "1", "bond_break_step": "1", "bond_break_strain": "1",
    "bottom_layer": "1", "top_layer": "1", "positions0": "m", "sphere_damage": "1",
    "clump_id": "1", "clump_positions": "m", "clump_orientations": "1",
}
#: CF flag attributes of the bond state datasets
FLAGS = {
    "bond_mode": ([0, 1, 2], "intact broken_in_tension broken_in_shear"),
    "bond_broken": ([0, 1], "intact broken"),
}
ATTR_UNITS = {
    "ucs": "Pa", "uts": "Pa", "peak_stress": "Pa", "strain_at_peak": "1", "young_modulus": "Pa", "dt": "s",
    "wall_time_s": "s", "setup_time_s": "s", "jit_load_time_s": "s", "particle_steps_per_s": "s-1",
    "stress_area": "m2", "gauge_length": "m", "layer_speed": "m s-1", "kinetic_energy_initial": "J",
    "rate_switch_step": "1", "rate_switch_strain": "1", "rate_ramp_end_step": "1",
    "strain_rate": "s-1", "n_particles": "1", "n_bonds_initial": "1", "coordination": "1", "steps": "1",
    "broken_tensile": "1", "broken_shear": "1", "packing_radius": "m", "packing_diameter": "m",
    "packing_height": "m", "packing_box_lx": "m", "packing_box_ly": "m", "packing_box_lz": "m",
    "packing_solid_fraction": "1", "packing_fuzz": "1", "packing_seed": "1",
    # every scene (jcfpm.scenes.base.LoadTest.result)
    "threads": "1", "resumed_at_step": "1", "spheres_shed": "1", "n_cracks": "1", "n_events": "1", "n_clumps": "1",
    # the platen tests (jcfpm.scenes.platens): uniaxial, tension, confined
    "n_bottom_layer": "1", "n_top_layer": "1", "poisson_ratio": "1", "poisson_ratio_full": "1",
    "dilatancy_stress": "Pa", "dilatancy_fraction": "1", "n_lateral_gauge": "1", "lw_volume": "m3",
    # confined compression (jcfpm.scenes.confined)
    "sigma1_peak": "Pa", "confining_pressure": "Pa", "hydrostatic_steps": "1", "axial_start_step": "1",
    "n_surface_loaded": "1", "deviator_peak": "Pa", "lateral_stress_second_half": "Pa",
    "lateral_stress_prepeak": "Pa", "lateral_stress_section_second_half": "Pa", "lateral_stress_hydrostatic": "Pa",
    "axial_stress_hydrostatic": "Pa",
    # Brazilian splitting (jcfpm.scenes.brazilian)
    "splitting_strength": "Pa", "specimen_diameter": "m", "specimen_length": "m", "platen_speed": "m s-1",
    "bearing_width": "1", "n_strip_bottom": "1", "n_strip_top": "1", "platen_friction_deg": "degree",
    "peak_load": "N", "centre_tension_ratio": "1", "centre_compression_ratio": "1", "centre_crack_stress": "Pa",
    "centre_crack_fraction": "1", "centre_tension_analytic": "1", "centre_compression_analytic": "1",
}
#: netCDF dimensions of the ``final`` datasets (others: ``sphere_*`` on ``sphere``, ``bond_*`` on
#: ``bond``, a trailing axis of 3 on ``xyz``, of 2 on ``pair``: :func:`final_dims`)
FINAL_DIMS = {
    "positions": ("sphere", "xyz"), "positions0": ("sphere", "xyz"), "velocities": ("sphere", "xyz"),
    "radii": ("sphere",), "bond_ids": ("bond", "pair"), "bottom_layer": ("bottom_layer_sphere",),
    "top_layer": ("top_layer_sphere",), "clump_id": ("sphere",), "clump_positions": ("clump", "xyz"),
    "clump_orientations": ("clump", "wxyz"),
}
FINAL_NAMES = {
    "positions": "sphere centre at the end", "positions0": "sphere centre at the start",
    "velocities": "sphere velocity at the end", "radii": "sphere radius", "bond_ids": "sphere numbers of the bond",
    "bond_broken": "bond broken", "bond_mode": "bond failure mode", "bond_break_step": "step the bond broke at",
    "bond_break_strain": "strain the bond broke at", "bottom_layer": "spheres of the bottom loaded layer",
    "top_layer": "spheres of the top loaded layer", "sphere_broken_tensile": "bonds of the sphere broken in tension",
    "sphere_broken_shear": "bonds of the sphere broken in shear", "sphere_bonds_initial": "initial bonds of the sphere",
    "sphere_damage": "damage index (broken / initial bonds)",
    "clump_id": "clump of the sphere (-1: on its own)", "clump_positions": "clump centre of mass at the end",
    "clump_orientations": "clump orientation at the end (unit quaternion w x y z, principal axes to world)",
}
#: the parameter tables' unit notation (jcfpm.core.paramtable) in CF / UDUNITS notation
_CF = {"-": "1", "kg/m^3": "kg m-3", "deg": "degree", "1/s": "s-1", "steps": "1", "m/s": "m s-1",
       "m^2": "m2", "R_min": "1"}


def cf_units(unit):
    """A unit of the parameter tables (``kg/m^3``, ``-``, ``deg``) as a CF units string (``kg m-3``, ``1``)."""
    return _CF.get(unit, unit)


def dataset_units(dset):
    """Units of a dataset: its CF ``units`` attribute, or the ``unit`` of files written before it."""
    u = dset.attrs.get("units", dset.attrs.get("unit", ""))
    return u.decode() if isinstance(u, bytes) else str(u)


def attribute_units(attrs):
    """``{name: units}`` of a file's root attributes from ``<name>_units`` (or the older ``<name>_unit``)."""
    out = {}
    for k, v in attrs.items():
        for suffix in ("_unit", "_units"):  # _units last: it wins where a file has both
            if k.endswith(suffix) and not isinstance(v, (int, float)):
                out[k[: -len(suffix)]] = v.decode() if isinstance(v, bytes) else str(v)
    return out


def environment():
    """Versions and machine, recorded in every run file."""
    import platform
    import subprocess

    import numba

    env = {"numpy_version": np.__version__, "numba_version": numba.__version__,
           "h5py_version": h5py.__version__, "python_version": platform.python_version(),
           "machine": f"{platform.node()} {platform.machine()} {platform.processor() or ''}".strip()}
    try:
        here = Path(__file__).resolve().parent
        env["git_commit"] = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                                           text=True, timeout=5).stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        env["git_commit"] = "unknown"
    return env


#: units of the run file's ``cracks`` rows and ``events`` (jcfpm.scenes.acoustic), and the mode flags
CRACK_UNITS = {"step": "1", "time": "s", "strain": "1", "position": "m", "normal": "1", "mode": "1",
               "energy": "J", "area": "m2", "sphere_ids": "1", "bond": "1", "event": "1"}
EVENT_UNITS = {"step": "1", "end_step": "1", "time": "s", "strain": "1", "position": "m", "n_cracks": "1",
               "energy": "J", "magnitude": "1"}
CRACK_FLAGS = {"mode": ([1, 2], "broken_in_tension broken_in_shear")}
CRACK_NAMES = {
    "step": "step of the rupture", "time": "time of the rupture", "strain": "strain at the rupture",
    "position": "contact point at the rupture", "normal": "unit normal from the first sphere to the second",
    "mode": "failure mode", "energy": "elastic energy the bond held when it broke", "area": "bond area",
    "sphere_ids": "sphere numbers of the bond", "bond": "bond number (row of final/bond_ids)",
    "event": "event of the crack (row of events)",
}
EVENT_NAMES = {
    "step": "step of the first crack", "end_step": "step of the last crack", "time": "time of the first crack",
    "strain": "strain at the first crack", "position": "centroid of the cracks", "n_cracks": "cracks of the event",
    "energy": "sum of the cracks' energies", "magnitude": "moment magnitude",
}
#: CF units of the ``events`` group's numeric attributes (written as ``<name>_units`` where missing)
EVENT_ATTR_UNITS = {"moment_radius_factor": "1", "p_wave_speed": "m s-1"}


def final_dims(group, key, shape):
    """The dimensions of the ``final`` dataset ``key`` (:data:`FINAL_DIMS`; ``sphere_*`` on ``sphere``,
    ``bond_*`` on ``bond``; another one on ``sphere`` or ``bond`` where its length is theirs)."""
    if key in FINAL_DIMS:
        return FINAL_DIMS[key]
    if key.startswith("sphere_"):
        row = "sphere"
    elif key.startswith("bond_"):
        row = "bond"
    else:
        row = next((d for d in ("sphere", "bond") if d in group and shape and group[d].shape == shape[:1]),
                   f"{key}_dim0")
    return (row,)


def write_run(path, result, extra_attrs=None, param_units=None):
    """Write a run result (:meth:`jcfpm.scenes.base.LoadTest.result`) to an HDF5 file, atomically.

    Layout (docs/file_formats.md): root attributes (summary, every parameter, versions,
    ``date_created``), each with a CF ``<name>_units`` attribute where it has a unit; group
    ``history`` (equal-length 1-D datasets on the dimension scale ``step``, each with
    ``units`` and ``long_name``: :func:`write_history`); group ``final`` (sphere and bond state on the
    dimensions ``sphere``, ``bond``, ``xyz``, ``pair``: :func:`final_dims`; ``units``, ``long_name``,
    and ``flag_values`` / ``flag_meanings`` on the bond state); groups ``cracks`` and ``events``
    (:func:`_write_records`).  A ``packing`` attribute that is a
    file path is stored relative to the run file's folder.  ``param_units`` maps parameter names
    to their units in the parameter tables' notation (``jcfpm.params.param_units``).
    """
    path = Path(path)
    extra = dict(extra_attrs or {})
    if "packing" in extra and Path(str(extra["packing"])).exists():
        extra["packing"] = os.path.relpath(Path(str(extra["packing"])).resolve(), path.resolve().parent)
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["kind"] = "jcfpm-run"
            f.attrs["date_created"] = _now()
            for k, v in result["params"].items():
                f.attrs[k] = _attr_value(v)
            for k, v in {**result["attrs"], **environment(), **extra}.items():
                f.attrs[k] = _attr_value(v)
            units = {k: cf_units(u) for k, u in (param_units or {}).items() if k in result["params"]}
            units.update({k: u for k, u in ATTR_UNITS.items() if k in f.attrs})
            for k, u in units.items():
                f.attrs[k + "_units"] = u
            hist = {k: np.asarray(v) for k, v in result["history"].items()}
            hu = result.get("history_units", {})
            write_history(f.create_group("history", track_order=True), hist,
                          {k: HISTORY_UNITS.get(k) or hu.get(k, "1") for k in hist})
            g = f.create_group("final", track_order=True)
            for k, v in result["final"].items():
                v = np.asarray(v)
                d = g.create_dataset(k, data=v, compression="gzip", compression_opts=4)
                d.attrs["units"] = FINAL_UNITS.get(k, "1")
                if k in FINAL_NAMES:
                    d.attrs["long_name"] = FINAL_NAMES[k]
                if k in FLAGS:
                    d.attrs["flag_values"] = np.asarray(FLAGS[k][0], dtype=d.dtype)
                    d.attrs["flag_meanings"] = FLAGS[k][1]
                attach_dims(g, d, final_dims(g, k, v.shape))
            _write_records(f, result)


def write_history(g, hist, units, names=None):
    """The history datasets ``hist`` (equal-length 1-D arrays) into group ``g``, in their order, on the
    dimension scale ``step`` (the ``step`` dataset itself; ``sample`` without one), each with its
    ``units`` (``units[k]``, else ``1``) and ``long_name`` (``names``, else :data:`HISTORY_NAMES`)."""
    names = {**HISTORY_NAMES, **(names or {})}
    scale = None
    if "step" in hist:
        scale = g.create_dataset("step", data=hist["step"])
        scale.make_scale("step")
    for k, v in hist.items():
        d = scale if k == "step" else g.create_dataset(k, data=v)
        d.attrs["units"] = units.get(k) or "1"
        if k in names:
            d.attrs["long_name"] = names[k]
        if k == "step":
            continue
        if scale is not None and v.shape == scale.shape:
            d.dims[0].attach_scale(scale)
        else:
            attach_dims(g, d, ("sample",) if scale is None else (f"{k}_dim0",))


def _write_records(f, result):
    """Groups ``cracks`` (one row per rupture, dimension ``crack``) and ``events`` (acoustic-emission
    events, dimension ``event``) of :mod:`jcfpm.scenes.acoustic`, with units, long names, flag meanings
    and the clustering parameters as attributes."""
    for name, units, names, row in (("cracks", CRACK_UNITS, CRACK_NAMES, "crack"),
                                    ("events", EVENT_UNITS, EVENT_NAMES, "event")):
        if name not in result:
            continue
        g = f.create_group(name, track_order=True)
        for k, v in result[name].items():
            v = np.asarray(v)
            d = g.create_dataset(k, data=v, compression="gzip" if np.size(v) > 1024 else None)
            d.attrs["units"] = units.get(k, "1")
            if k in names:
                d.attrs["long_name"] = names[k]
            if name == "cracks" and k in CRACK_FLAGS:
                d.attrs["flag_values"] = np.asarray(CRACK_FLAGS[k][0], dtype=d.dtype)
                d.attrs["flag_meanings"] = CRACK_FLAGS[k][1]
            attach_dims(g, d, (row,))
        for k, v in result.get(name + "_attrs", {}).items():
            g.attrs[k] = _attr_value(v)
        if name == "events":
            for k, u in EVENT_ATTR_UNITS.items():
                if k in g.attrs and k + "_units" not in g.attrs:
                    g.attrs[k + "_units"] = u


def read_run(path, final=False):
    """Read a run file: ``{'attrs': dict, 'history': dict of arrays[, 'final': dict], 'units': dict}``.

    ``units`` maps history (and final) datasets and root attributes to their units (CF
    ``units``, or the ``unit`` attributes of older files).  A missing, truncated or foreign
    file raises :class:`InputError` with the file named.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(f"run file {str(path)!r}: not found")
    try:
        with h5py.File(path, "r") as f:
            if f.attrs.get("kind") != "jcfpm-run":
                raise InputError(f"{path}: not a jcfpm run file (kind = {f.attrs.get('kind')!r})")
            attrs = read_attrs(f)
            hist = data_keys(f["history"])
            out = {"attrs": attrs, "history": {k: f["history"][k][...] for k in hist}}
            units = attribute_units(attrs)
            units.update({k: dataset_units(f["history"][k]) for k in hist})
            if final:
                keys = data_keys(f["final"])
                out["final"] = {k: f["final"][k][...] for k in keys}
                units.update({f"final/{k}": dataset_units(f["final"][k]) for k in keys})
                for name in ("cracks", "events"):  # jcfpm.scenes.acoustic; absent from older run files
                    if name in f:
                        keys = data_keys(f[name])
                        out[name] = {k: f[name][k][...] for k in keys}
                        out[name + "_attrs"] = read_attrs(f[name])
                        units.update({f"{name}/{k}": dataset_units(f[name][k]) for k in keys})
            out["units"] = units
    except (OSError, KeyError) as e:
        raise InputError(f"{path}: unreadable or truncated HDF5 file ({e})") from None
    return out


# ----------------------------------------------------------------------------- checkpoints
def checkpoint_path(run_path):
    """Where the checkpoint of run file ``run_path`` lives (beside it)."""
    run_path = Path(run_path)
    return run_path.with_name(run_path.name + ".checkpoint")


def write_checkpoint(path, arrays, scalars, params, attrs, fingerprint):
    """Write a run checkpoint (all arrays and scalars of the test) atomically."""
    import json

    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["kind"] = "jcfpm-checkpoint"
            f.attrs["jcfpm_version"] = __version__
            f.attrs["fingerprint"] = fingerprint
            f.attrs["params_json"] = json.dumps(params)
            f.attrs["attrs_json"] = json.dumps({k: (v.item() if isinstance(v, np.generic) else v)
                                                for k, v in attrs.items()}, default=str)
            for k, v in arrays.items():
                f.create_dataset(k, data=v)
            g = f.create_group("scalars")
            for k, v in scalars.items():
                g.attrs[k] = v


def read_checkpoint(path):
    """Read back :func:`write_checkpoint`: ``(arrays, scalars, params, attrs, fingerprint)``."""
    import json

    with h5py.File(path, "r") as f:
        if f.attrs.get("kind") != "jcfpm-checkpoint":
            raise InputError(f"{path}: not a jcfpm checkpoint")
        arrays = {}
        f.visititems(lambda name, obj: arrays.__setitem__(name, obj[...]) if isinstance(obj, h5py.Dataset) else None)
        scalars = read_attrs(f["scalars"])
        return (arrays, scalars, json.loads(f.attrs["params_json"]), json.loads(f.attrs["attrs_json"]),
                f.attrs["fingerprint"])


# ----------------------------------------------------------------------------- study summaries
def write_summary(path, df, curves):
    """Write ``summary.h5`` atomically (layout: :mod:`jcfpm.reporting.results`).

    ``df`` (one row per run: :func:`jcfpm.reporting.results.collect`) becomes group ``runs``: a 1-D
    dataset per column, in the DataFrame's order (the group tracks its creation order), on the
    dimension ``run_index``; a numeric column gets its CF ``units`` from ``df.attrs["units"]`` (else
    :data:`ATTR_UNITS`, :data:`HISTORY_UNITS`), every column its ``long_name`` from
    ``df.attrs["long_names"]``; text is stored as UTF-8 strings, a missing text value as ``""``.
    ``curves`` (``key -> (history, attrs[, units])``) become groups ``curves/<key>`` (``key`` may hold
    ``/``: ``study/variant/seed~1``): the history datasets (:func:`write_history`, with ``units``
    ``{column: CF units}``) and the run's root attributes ``attrs``.
    """
    units = {**HISTORY_UNITS, **ATTR_UNITS, **dict(df.attrs.get("units") or {})}
    names = dict(df.attrs.get("long_names") or {})
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["kind"] = "jcfpm-summary"
            f.attrs["jcfpm_version"] = __version__
            f.attrs["date_created"] = _now()
            g = f.create_group("runs", track_order=True)
            g.attrs["long_name"] = "one row per study, variant and seed"
            rows = index_scale(g, "run_index", len(df))
            for col in df.columns:
                v = df[col].to_numpy()
                text = _text_column(v)
                if text is not None:
                    d = g.create_dataset(col, data=np.asarray(text, dtype=h5py.string_dtype()))
                else:
                    if v.dtype == object:  # numbers (or booleans) and None
                        v = np.asarray([np.nan if x is None else float(x) for x in v], dtype=float)
                    d = g.create_dataset(col, data=v.astype(float) if v.dtype == bool else v)
                    if units.get(col):
                        d.attrs["units"] = units[col]
                if col in names:
                    d.attrs["long_name"] = names[col]
                d.dims[0].attach_scale(rows)
            c = f.create_group("curves", track_order=True)
            for name, entry in curves.items():
                hist, at = entry[0], entry[1]
                cu = {**HISTORY_UNITS, **(dict(entry[2]) if len(entry) > 2 else {})}
                h = c.create_group(name, track_order=True)
                write_history(h, {k: np.asarray(v) for k, v in hist.items()}, cu)
                for k, v in at.items():
                    try:
                        h.attrs[k] = _attr_value(v)
                    except TypeError:
                        h.attrs[k] = str(v)


def _text_column(v):
    """The values of a DataFrame column as ``str`` (a missing value ``""``) if it holds text, else None."""
    if v.dtype.kind in "US":
        return [str(x) for x in v]
    if v.dtype != object:
        return None
    def missing(x):
        return x is None or (isinstance(x, float) and np.isnan(x))
    if all(missing(x) or isinstance(x, (int, float, np.number, np.bool_)) for x in v):
        return None
    return ["" if missing(x) else str(x) for x in v]


def read_summary_runs(path):
    """Group ``runs`` of a ``summary.h5``: ``{column: 1-D array}`` in the stored column order (strings as
    Python str; the ``run_index`` dimension left out).  :func:`read_group` gives units and long names too."""
    got = read_group(path, "runs")
    if got is None:
        raise InputError(f"{path}: no 'runs' group: not a jcfpm summary")
    data = got[0]
    for k, v in data.items():
        if v.dtype.kind in "OS":
            data[k] = np.asarray([x.decode() if isinstance(x, bytes) else x for x in v], dtype=object)
    return data


def read_summary_curve(path, run):
    """Group ``curves/<run>`` of a ``summary.h5`` (``run``: the ``run`` column of its runs table,
    ``study/variant/seed~N``, or ``run0000`` in summaries written before the curves were keyed by
    their run): ``({dataset: array}, attrs)``."""
    got = read_group(path, f"curves/{run}")
    if got is None:
        raise InputError(f"{path}: no curve {run!r} (group curves/{run})")
    return got[0], got[3]


def read_file_attrs(path):
    """The root attributes of an HDF5 file (a packing, a run, a summary) as Python values."""
    with h5py.File(path, "r") as f:
        return read_attrs(f)


def file_kind(path):
    """``'jcfpm-run'``, ``'jcfpm-packing'``, ``'jcfpm-summary'`` (the root ``kind`` attribute) of an HDF5
    file, ``None`` for one without it, ``'yade-text'`` for a file that is not HDF5.  A truncated or
    unreadable HDF5 file raises :class:`InputError` naming it."""
    if not h5py.is_hdf5(path):
        return "yade-text"
    try:
        with h5py.File(path, "r") as f:
            kind = f.attrs.get("kind")
    except OSError as e:
        raise InputError(f"{path}: unreadable or truncated HDF5 file ({e})") from None
    return kind.decode() if isinstance(kind, bytes) else kind


def fingerprint(positions, radii, params, clump_id=None):
    """Identity of a run's input (SHA-256, hex): the packing arrays (with its clumps, if any) and every
    parameter except ``threads``.  A checkpoint resumes only a run of the same fingerprint."""
    import hashlib
    import json

    h = hashlib.sha256()
    h.update(np.ascontiguousarray(positions, dtype=np.float64).tobytes())
    h.update(np.ascontiguousarray(radii, dtype=np.float64).tobytes())
    if clump_id is not None:  # (spheres only: the fingerprint of before)
        h.update(np.ascontiguousarray(clump_id, dtype=np.int64).tobytes())
    h.update(json.dumps({k: v for k, v in sorted(params.items()) if k != "threads"}).encode())
    return h.hexdigest()
