"""Every HDF5 file jcfpm writes (run, packing, summary.h5) opens in xarray with real dimensions and
CF units, and the pandas loaders of jcfpm.reporting.results return tables with units
(docs/file_formats.md)."""
import h5py
import numpy as np
import pytest

from jcfpm.api import pack, simulate
from jcfpm.io import InputError, read_attrs, read_packing, read_run
from jcfpm.params import PARAMS
from jcfpm.reporting.results import (CRACK_COLUMNS, EVENT_COLUMNS, RESULT_KEYS, collect, load_cracks, load_curve,
                                     load_events, load_run, load_runs, load_spheres, write_summary)

xr = pytest.importorskip("xarray")
pytest.importorskip("h5netcdf")

BOX = dict(shape="box", box=(0.006, 0.006, 0.012))
PACKING = {"method": "random", "radius": 1.0e-3, "fuzz": 0.0}


def _run(packing, out, **params):
    simulate(packing, {"threads": 1, **params}, out, checkpoint_every_s=0, log=lambda *a: None)
    return out


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """A small box packing (23 spheres) and its runs: two compressions to failure (gamma 1.45 and 1.3: cracks
    and events), one stopped after 200 steps (no crack yet), a confined and a tension run, a Brazilian run
    on a small cylinder, and a summary of the compressions (the gamma study and a base study sharing a file)."""
    d = tmp_path_factory.mktemp("xarray")
    box = d / "packings" / "box.h5"
    box.parent.mkdir()
    pack(box, "random", 1.0e-3, seed=1, **BOX)
    cyl = d / "packings" / "cylinder.h5"
    pack(cyl, "random", 1.0e-3, seed=1, shape="cylinder", diameter=0.008, height=0.006)
    runs = d / "results" / "runs"
    (runs / "gamma" / "gamma~1.45").mkdir(parents=True)
    (runs / "gamma" / "gamma~1.3").mkdir(parents=True)
    out = dict(box=box, cylinder=cyl,
               run=_run(box, runs / "gamma" / "gamma~1.45" / "seed~1.h5", gamma=1.45),
               run13=_run(box, runs / "gamma" / "gamma~1.3" / "seed~1.h5", gamma=1.3),
               short=_run(box, d / "short.h5", max_steps=200),
               confined=_run(box, d / "confined.h5", scene="confined", confining_pressure=1e6),
               tension=_run(box, d / "tension.h5", scene="tension"),
               brazilian=_run(cyl, d / "brazilian.h5", scene="brazilian"))
    index = [dict(study="gamma", variant="gamma~1.45", seed=1, path=str(out["run"]), packing=PACKING,
                  params={"gamma": 1.45}),
             dict(study="gamma", variant="gamma~1.3", seed=1, path=str(out["run13"]), packing=PACKING,
                  params={"gamma": 1.3}),
             # a study whose base run is the gamma study's 1.45 run: one file, one curve, two rows
             dict(study="calibration", variant="base", seed=1, path=str(out["run"]), packing=PACKING, params={})]
    out["summary"] = d / "results" / "summary.h5"
    write_summary(out["summary"], *collect(index))
    return out


def _groups(path):
    names = ["/"]
    with h5py.File(path, "r") as f:
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Group) else None)
    return names


@pytest.mark.parametrize("name", ["run", "short", "confined", "tension", "brazilian", "box", "cylinder", "summary"])
def test_every_group_opens_in_xarray_with_real_dimensions_and_units(files, name):
    with h5py.File(files[name], "r") as f:  # every axis of every dataset on a dimension scale (not guessed by size)
        unattached = []
        f.visititems(lambda n, o: unattached.extend(f"{n}[{i}]" for i in range(o.ndim) if len(o.dims[i]) != 1)
                     if isinstance(o, h5py.Dataset) and not o.is_scale else None)
        assert unattached == []
    opened = 0
    for g in _groups(files[name]):
        with xr.open_dataset(files[name], group=g, engine="h5netcdf") as ds:
            assert not [dim for dim in ds.dims if str(dim).startswith("phony_dim")], (name, g, dict(ds.sizes))
            dict(ds.attrs)  # every attribute readable (booleans are HDF5 enums)
            for k, v in ds.variables.items():
                if v.dtype.kind in "biuf":
                    assert isinstance(v.attrs.get("units"), str) and v.attrs["units"], (name, g, k)
                else:  # text: described, exempt from units
                    assert v.attrs.get("long_name"), (name, g, k)
            opened += len(ds.variables) > 0
    assert opened >= {"summary": 3, "box": 1, "cylinder": 1}.get(name, 4)


def test_run_file_dimensions_are_its_spheres_bonds_cracks_and_events(files):
    at = read_attrs(h5py.File(files["run"], "r"))
    n, m = at["n_particles"], at["n_bonds_initial"]
    assert at["n_cracks"] > 0 and at["n_events"] > 0 and at["status"] == "ok"
    with xr.open_dataset(files["run"], group="final", engine="h5netcdf") as ds:
        assert ds.positions.dims == ("sphere", "xyz") and ds.bond_ids.dims == ("bond", "pair")
        assert ds.sizes["sphere"] == n and ds.sizes["bond"] == m and ds.sizes["xyz"] == 3 and ds.sizes["pair"] == 2
        assert ds.bond_mode.dims == ("bond",) and ds.sphere_damage.dims == ("sphere",)
        assert ds.bottom_layer.dims == ("bottom_layer_sphere",) and ds.top_layer.dims == ("top_layer_sphere",)
        assert ds.positions.attrs["units"] == "m" and ds.velocities.attrs["units"] == "m s-1"
        np.testing.assert_array_equal(ds.sphere.values, np.arange(n))
    with xr.open_dataset(files["run"], group="cracks", engine="h5netcdf") as ds:
        assert ds.position.dims == ("crack", "xyz") and ds.sphere_ids.dims == ("crack", "pair")
        assert ds.sizes["crack"] == at["n_cracks"] and ds.energy.attrs["units"] == "J"
    with xr.open_dataset(files["run"], group="events", engine="h5netcdf") as ds:
        assert ds.position.dims == ("event", "xyz") and ds.sizes["event"] == at["n_events"]
        assert ds.attrs["moment_radius_factor"] == 5.0 and ds.attrs["p_wave_speed_units"] == "m s-1"
    with xr.open_dataset(files["run"], group="history", engine="h5netcdf") as ds:
        assert ds.stress.dims == ("step",) and ds.stress.attrs["units"] == "Pa" and "step" in ds.coords
    with xr.open_dataset(files["short"], group="cracks", engine="h5netcdf") as ds:
        assert ds.sizes["crack"] == 0 and ds.position.dims == ("crack", "xyz")
    # jcfpm's own readers leave the index datasets out, and booleans stay booleans
    run = read_run(files["run"], final=True)
    assert not {"sphere", "bond", "xyz", "pair"} & set(run["final"]) and "crack" not in run["cracks"]
    assert run["attrs"]["yade_compat"] is False and read_attrs(h5py.File(files["run"], "r")["events"])[
        "cluster_moments"] is True
    with xr.open_dataset(files["run"], engine="h5netcdf") as ds:
        assert ds.attrs["ucs_units"] == "Pa" and bool(ds.attrs["yade_compat"]) is False


@pytest.mark.parametrize("name", ["run", "confined", "tension", "brazilian", "box", "cylinder"])
def test_every_numeric_root_attribute_has_its_units(files, name):
    with h5py.File(files[name], "r") as f:
        at = read_attrs(f)
    numbers = [k for k, v in at.items() if not isinstance(v, str) and not k.endswith("_units")]
    assert len(numbers) > 10
    assert [k for k in numbers if not at.get(k + "_units")] == []
    if name in ("box", "cylinder"):
        assert at["radius_units"] == "m" and at["solid_fraction_units"] == "1" and at["n_particles_units"] == "1"
        pos, rad, _ = read_packing(files[name])
        with xr.open_dataset(files[name], engine="h5netcdf") as ds:
            assert ds.positions.dims == ("sphere", "xyz") and ds.radii.dims == ("sphere",)
            np.testing.assert_array_equal(ds.positions.values, pos)
            np.testing.assert_array_equal(ds.radii.values, rad)
    elif name == "confined":
        assert at["sigma1_peak_units"] == at["deviator_peak_units"] == at["confining_pressure_units"] == "Pa"
    elif name == "brazilian":
        assert at["splitting_strength_units"] == "Pa" and at["peak_load_units"] == "N"
    elif name == "run":
        assert at["poisson_ratio_units"] == "1" and at["dilatancy_stress_units"] == "Pa"


def test_summary_runs_table_order_units_factors_and_curves(files):
    df = load_runs(files["summary"])
    cols = list(df.columns)
    assert cols[:9] == ["study", "variant", "seed", "method", "radius", "fuzz", "gamma", "run", "file"]
    params = [k for k in PARAMS if k in cols]
    results = [k for k in RESULT_KEYS if k in cols and k not in PARAMS]
    assert cols == cols[:9] + [k for k in params if k != "gamma"] + results  # factors, parameters, results
    assert "threads" in params and "scene" in params and cols.count("gamma") == 1
    for k in ("sigma1_peak", "splitting_strength", "poisson_ratio", "dilatancy_stress", "uts", "n_cracks"):
        assert k in results, k
    assert list(df.study) == ["gamma", "gamma", "calibration"]
    # the factor is numeric, the variant's value; the base row's is the run's
    assert df.gamma.dtype.kind == "f" and list(df.gamma) == [1.45, 1.3, 1.45]
    u = df.attrs["units"]
    assert u["ucs"] == "Pa" and u["radius"] == "m" and u["gamma"] == "1" and u["seed"] == "1"
    assert u["young"] == "Pa" and u["density"] == "kg m-3" and u["wall_time_s"] == "s" and u["n_cracks"] == "1"
    assert u["sigma1_peak"] == "Pa" and u["poisson_ratio"] == "1"
    numeric = [c for c in cols if df[c].dtype.kind in "biuf"]
    assert [c for c in numeric if not u.get(c)] == [] and len(numeric) > 60
    assert not {"study", "variant", "run", "file", "method", "status", "scene"} & set(u)
    assert df.attrs["long_names"]["gamma"] == PARAMS["gamma"].description
    # results from the run files
    at = read_attrs(h5py.File(files["run"], "r"))
    row = df.iloc[0]
    assert row.ucs == at["ucs"] and row.poisson_ratio == at["poisson_ratio"] and row.status == "ok"
    assert np.isnan(row.sigma1_peak) and row.specimen_axis == "" and row.scene == "uniaxial"
    # curves keyed by the run's path below results/runs; the shared file stored once, under its owner's key
    assert list(df.run) == ["gamma/gamma~1.45/seed~1", "gamma/gamma~1.3/seed~1", "gamma/gamma~1.45/seed~1"]
    with h5py.File(files["summary"], "r") as f:
        assert sorted(f["curves/gamma"]) == ["gamma~1.3", "gamma~1.45"] and "calibration" not in f["curves"]
    for r in df.itertuples():
        curve, attrs = load_curve(files["summary"], r.run)
        hist = load_run(r.file)
        np.testing.assert_array_equal(curve.stress.to_numpy(), hist.stress.to_numpy())
        assert list(curve.columns) == list(hist.columns) and attrs["ucs"] == r.ucs
        assert curve.attrs["units"]["stress"] == "Pa" and curve.attrs["units"]["time"] == "s"
        assert curve.attrs["long_names"]["stress"] == "axial stress (loading sense positive)"
    with xr.open_dataset(files["summary"], group="curves/" + df.run[1], engine="h5netcdf") as ds:
        assert ds.stress.dims == ("step",) and ds.stress.attrs["units"] == "Pa"
    with xr.open_dataset(files["summary"], group="runs", engine="h5netcdf") as ds:
        assert ds.ucs.dims == ("run_index",) and ds.sizes["run_index"] == 3 and ds.ucs.attrs["units"] == "Pa"
        assert list(ds.data_vars)[:3] == ["study", "variant", "seed"]


def test_load_cracks_events_and_spheres(files):
    run = read_run(files["run"], final=True)
    cr, ev, fin = run["cracks"], run["events"], run["final"]
    c = load_cracks(files["run"])
    assert tuple(c.columns) == CRACK_COLUMNS and c.index.name == "crack" and len(c) == run["attrs"]["n_cracks"]
    np.testing.assert_array_equal(c.position_y.to_numpy(), cr["position"][:, 1])
    np.testing.assert_array_equal(c.sphere_b.to_numpy(), cr["sphere_ids"][:, 1])
    np.testing.assert_array_equal(c.step.to_numpy(), cr["step"])
    assert list(c.mode_name) == [{1: "tensile", 2: "shear"}[m] for m in cr["mode"]]
    cu = c.attrs["units"]
    assert cu["position_x"] == "m" and cu["normal_z"] == "1" and cu["energy"] == "J" and cu["area"] == "m2"
    assert cu["time"] == "s" and "mode_name" not in cu and cu["sphere_a"] == "1"
    e = load_events(files["run"])
    assert tuple(e.columns) == EVENT_COLUMNS and len(e) == run["attrs"]["n_events"] and e.n_cracks.sum() == len(c)
    np.testing.assert_array_equal(e.magnitude.to_numpy(), ev["magnitude"])
    assert e.attrs["units"]["position_z"] == "m" and e.attrs["units"]["energy"] == "J"
    assert e.attrs["moment_radius_factor"] == 5.0
    s = load_spheres(files["run"])
    assert s.index.name == "sphere" and len(s) == run["attrs"]["n_particles"]
    for k in ("position_x", "radius", "velocity_z", "damage", "broken_tensile", "bonds_initial", "displacement"):
        assert k in s.columns, k
    np.testing.assert_array_equal(s.radius.to_numpy(), fin["radii"])
    np.testing.assert_array_equal(s.damage.to_numpy(), fin["sphere_damage"])
    np.testing.assert_array_equal(s.displacement_z.to_numpy(), fin["positions"][:, 2] - fin["positions0"][:, 2])
    assert s.displacement.max() > 0 and s.damage.max() > 0
    su = s.attrs["units"]
    assert su["position_x"] == su["radius"] == su["displacement"] == "m" and su["velocity_x"] == "m s-1"
    assert su["damage"] == "1"
    # the sphere numbers of a crack are rows of the sphere table
    assert set(c.sphere_a) | set(c.sphere_b) <= set(s.index)


def test_a_run_without_cracks_gives_empty_tables_and_a_foreign_file_is_refused(files, tmp_path):
    for path in (files["short"], tmp_path / "old.h5"):
        if path.name == "old.h5":  # a run file from before the cracks were recorded
            path.write_bytes(files["short"].read_bytes())
            with h5py.File(path, "a") as f:
                del f["cracks"], f["events"]
        c, e = load_cracks(path), load_events(path)
        assert c.empty and tuple(c.columns) == CRACK_COLUMNS and c.attrs["units"]["energy"] == "J"
        assert e.empty and tuple(e.columns) == EVENT_COLUMNS and e.attrs["units"]["position_x"] == "m"
    for loader in (load_cracks, load_events, load_spheres):
        with pytest.raises(InputError, match="box.h5"):
            loader(files["box"])
        with pytest.raises(InputError, match="missing.h5"):
            loader(tmp_path / "missing.h5")
    with pytest.raises(InputError, match="short.h5"):
        load_runs(files["short"])


def test_files_of_the_layout_before_dimensions_and_keyed_curves_still_load(tmp_path):
    """A run file and a summary.h5 as written before the dimension scales (no index datasets, the older
    ``unit`` attribute, alphabetical columns, curves under ``run0000``)."""
    run = tmp_path / "old_run.h5"
    with h5py.File(run, "w") as f:
        f.attrs["kind"] = "jcfpm-run"
        f.attrs["ucs"], f.attrs["ucs_unit"] = 2.0e7, "Pa"
        h = f.create_group("history")
        for k, v, u in (("step", np.arange(1, 4) * 100, "-"), ("strain", np.array([0.0, 1e-4, 2e-4]), "-"),
                        ("stress", np.array([0.0, 1e6, 2e6]), "Pa")):
            h.create_dataset(k, data=v).attrs["unit"] = u
        g = f.create_group("final")
        g.create_dataset("positions", data=np.zeros((2, 3))).attrs["unit"] = "m"
        g.create_dataset("radii", data=np.full(2, 1e-3)).attrs["unit"] = "m"
    df = load_run(run)
    assert list(df.stress) == [0.0, 1e6, 2e6] and df.attrs["units"]["stress"] == "Pa"
    s = load_spheres(run)
    assert len(s) == 2 and s.attrs["units"]["radius"] == "m" and "displacement" not in s
    assert load_cracks(run).empty
    summary = tmp_path / "summary.h5"
    with h5py.File(summary, "w") as f:
        f.attrs["kind"] = "jcfpm-summary"
        g = f.create_group("runs")
        for k, v in (("ucs", [2.0e7]), ("seed", [1]), ("study", ["s"]), ("variant", ["base"]), ("run", ["run0000"])):
            g.create_dataset(k, data=np.asarray(v, dtype=h5py.string_dtype() if isinstance(v[0], str) else None))
        c = f.create_group("curves/run0000")
        c.create_dataset("stress", data=np.array([0.0, 1e6]))
        c.attrs["ucs"] = 2.0e7
    runs = load_runs(summary)
    assert list(runs.columns)[:3] == ["study", "variant", "seed"] and runs.study[0] == "s"
    curve, attrs = load_curve(summary, runs.run[0])
    assert list(curve.stress) == [0.0, 1e6] and attrs["ucs"] == 2.0e7
