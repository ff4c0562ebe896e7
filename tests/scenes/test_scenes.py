"""Every registered test scene, through its registry entry, on the small Yade packing."""
import numpy as np
import pytest

from jcfpm.params import validate_params
from jcfpm.scenes import SCENES, run_test


@pytest.fixture(scope="module")
def small():
    from conftest import read_reference

    return read_reference("pack_small_r1.0mm.txt")


@pytest.fixture(scope="module")
def runs(small):
    pos, rad, attrs = small
    return {name: run_test(pos, rad, validate_params(dict(scene=name, threads=1)), attrs) for name in SCENES}


@pytest.mark.parametrize("name", list(SCENES))
def test_scene_runs_past_its_peak_and_names_its_result(runs, name):
    res = runs[name]
    at, h = res["attrs"], res["history"]
    cls = SCENES[name]
    assert at["scene"] == name and at["status"] == "ok"
    assert at["strain_rate"] == cls.DEFAULT_STRAIN_RATE
    # peak_stress [Pa] and strain_at_peak [-], positive in the scene's own loading sense
    k = int(np.argmax(h["stress"]))
    assert at["peak_stress"] == h["stress"][k] > 0 and at["strain_at_peak"] == h["strain"][k] > 0
    assert at[cls.PEAK_NAME] == at["peak_stress"]
    # past the peak the stress fell below stop_fraction of it
    assert h["stress"][-1] < 0.5 * at["peak_stress"]
    # the loading moves the layers at the set rate: strain = rate * time (both positive)
    assert np.allclose(h["strain"], at["strain_rate"] * h["time"], rtol=1e-9)
    assert at["broken_tensile"] + at["broken_shear"] > 0


def test_tension_is_weaker_than_compression_and_breaks_in_tension(runs):
    u, t = runs["uniaxial"]["attrs"], runs["tension"]["attrs"]
    assert t["uts"] < 0.5 * u["ucs"]
    assert t["broken_tensile"] > 5 * t["broken_shear"]
    # the same elastic specimen: the initial slopes agree (both are E of the same bonds)
    assert t["young_modulus"] == pytest.approx(u["young_modulus"], rel=0.1)


def test_tension_pulls_the_layers_apart(runs, small):
    res = runs["tension"]
    fin = res["final"]
    z0, z1 = fin["positions0"][:, 2], fin["positions"][:, 2]
    top, bot = fin["top_layer"], fin["bottom_layer"]
    assert np.mean(z1[top] - z0[top]) > 0 > np.mean(z1[bot] - z0[bot])


def test_scene_is_part_of_the_parameters_and_errors_name_the_choices():
    from jcfpm.io import InputError

    assert validate_params({})["scene"] == "uniaxial"
    assert validate_params({"scene": "tension"})["strain_rate"] == SCENES["tension"].DEFAULT_STRAIN_RATE
    with pytest.raises(InputError, match="scene = 'shear'.*one of uniaxial, tension"):
        validate_params({"scene": "shear"})
    with pytest.raises(InputError, match="did you mean 'gamma'"):
        validate_params({"gama": 1.4})


def test_compression_measures_poisson_dilatancy_and_the_contact_stress(runs):
    res = runs["uniaxial"]
    at, h = res["attrs"], res["history"]
    assert 0.0 < at["poisson_ratio"] < 0.5
    assert np.allclose(h["volumetric_strain"], h["strain"] + 2 * h["lateral_strain"], rtol=0, atol=1e-15)
    # the volume shrinks first, then grows before the peak (dilatancy)
    assert 0.3 < at["dilatancy_fraction"] < 1.0
    k = int(np.argmax(h["stress"]))
    rising = np.arange(len(h["stress"])) < k
    rising &= h["stress"] > 0.1 * at["peak_stress"]
    # virial of all contacts / (A h) equals the platen stress at quasi-static equilibrium (measured: 0.4 %)
    assert np.allclose(h["lw_stress_zz_all"][rising], h["stress"][rising], rtol=0.02)
    # interior: axial stress carried, lateral stress near zero (unconfined)
    assert np.all(h["lw_stress_zz"][rising] > h["stress"][rising])
    assert np.max(np.abs(h["lateral_stress"][rising] / h["lw_stress_zz"][rising])) < 0.03


def test_lateral_gauge_reads_a_uniform_radial_expansion():
    from jcfpm.scenes.measure import LateralGauge, poisson_ratio

    rng = np.random.default_rng(0)
    n = 4000
    rho = 0.01 * np.sqrt(rng.random(n))
    th = 2 * np.pi * rng.random(n)
    pos = np.stack([rho * np.cos(th), rho * np.sin(th), 0.04 * rng.random(n)], 1)
    rad = np.full(n, 2e-4)
    g = LateralGauge(pos, rad, {"shape": "cylinder"})
    assert g.n_band > 20
    moved = pos * np.array([1.001, 1.001, 1.0])
    # bulging: negative, as compression is positive (the gauge axis is the extent centre, within 1e-4 D of 0)
    assert g.strain(moved) == pytest.approx(-1e-3, rel=2e-3)
    box = LateralGauge(pos + 0.02, rad, {"shape": "box"})
    assert box.strain((pos + 0.02) * np.array([1.002, 1.0, 1.0])) == pytest.approx(-1e-3, rel=0.05)
    # secant Poisson ratio of a linear response
    ax = np.linspace(0, 1e-3, 50)
    assert poisson_ratio(ax, -0.2 * ax, 1e10 * ax) == pytest.approx(0.2, rel=1e-9)


@pytest.mark.parametrize("name", list(SCENES))
def test_run_file_gives_every_history_column_its_units(runs, name, tmp_path):
    import h5py

    from jcfpm.io import write_run

    path = tmp_path / f"{name}.h5"
    write_run(path, runs[name])
    with h5py.File(path) as f:
        units = {k: d.attrs["units"] for k, d in f["history"].items()}
    for k, u in units.items():
        if "stress" in k or k in ("deviator", "confinement_applied", "centre_tension", "centre_compression"):
            assert u == "Pa", (k, u)
        elif k.startswith("load"):
            assert u == "N", (k, u)
        elif "strain" in k or k in ("step", "broken_tensile", "broken_shear", "n_interactions", "platen_contacts"):
            assert u == "1", (k, u)
    assert units["time"] == "s" and units["work"] == "J"


@pytest.mark.parametrize("law", sorted(__import__("jcfpm.laws", fromlist=["LAWS"]).LAWS))
@pytest.mark.parametrize("name", list(SCENES))
def test_every_scene_runs_with_every_registered_law(small, name, law):
    """The core and the scenes reach a law only through its contract (laws/__init__.py): each
    scene sets up and loads a specimen with each registered law."""
    pos, rad, attrs = small
    res = run_test(pos, rad, validate_params(dict(scene=name, law=law, threads=1, max_steps=300)), attrs)
    hist = res["history"]
    assert res["attrs"]["steps"] == 300 and res["params"]["law"] == law
    assert np.all(np.isfinite(hist["stress"])) and np.max(np.abs(hist["stress"])) > 0
