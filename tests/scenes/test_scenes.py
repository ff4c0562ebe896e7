"""Every registered test scene, through its registry entry, on the small Yade packing."""
import numpy as np
import pytest

from jcfpm.io import read_packing
from jcfpm.params import validate_params
from jcfpm.scenes import SCENES, run_test


@pytest.fixture(scope="module")
def small():
    from conftest import REFERENCE

    return read_packing(REFERENCE / "pack_small_r1.0mm.txt")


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
