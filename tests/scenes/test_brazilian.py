"""The Brazilian splitting scene: the specimen on its side between platens with bearing strips, the
elastic centre stress against the line-load solution, the splitting failure, resume, bad input."""
import math

import numba
import numpy as np
import pytest

from jcfpm.io import InputError, read_checkpoint, write_checkpoint
from jcfpm.params import validate_params
from jcfpm.scenes import SCENES, run_test
from jcfpm.scenes.brazilian import BrazilianSplitting, disc_centre_average, lay_on_side, specimen_size

ELASTIC = dict(tensile_strength=1e12, cohesion=1e12)


@pytest.fixture(scope="module")
def small():
    from conftest import read_reference

    return read_reference("pack_small_r1.0mm.txt")


def brazilian(**kw):
    return validate_params(dict(scene="brazilian", threads=1, **kw))


def test_registered_with_its_parameters():
    assert SCENES["brazilian"] is BrazilianSplitting
    p = validate_params({"scene": "brazilian"})
    assert p["strain_rate"] == BrazilianSplitting.DEFAULT_STRAIN_RATE
    assert p["bearing_width"] == pytest.approx(1 / 6) and p["platen_friction_deg"] == 34.25
    with pytest.raises(InputError, match=r"bearing_width = 1\.2: .*\[-\] must be ≥ 0 and < 1"):
        validate_params({"scene": "brazilian", "bearing_width": 1.2})
    with pytest.raises(InputError, match=r"platen_friction_deg = 90: .*\[deg\] must be ≥ 0 and < 90"):
        validate_params({"scene": "brazilian", "platen_friction_deg": 90})


def test_specimen_lies_on_its_side_between_the_platens(small):
    pos, rad, attrs = small
    turned = lay_on_side(pos, rad)
    # the cylinder's axis (z, 40 mm) now lies along x; its 20 mm diameter spans y and z
    assert np.ptp(turned[:, 0]) == pytest.approx(np.ptp(pos[:, 2]), rel=1e-12)
    assert np.ptp(turned[:, 2]) == pytest.approx(np.ptp(pos[:, 0]), rel=1e-12)
    d, length, note = specimen_size(turned, rad, attrs)
    assert "D from the sphere extent, L from the sphere extent" in note
    assert d == pytest.approx(0.02, rel=0.02) and length == pytest.approx(0.04, rel=0.01)
    with pytest.raises(InputError, match="needs a cylinder"):
        specimen_size(turned, rad, {"shape": "box"})
    with pytest.raises(InputError, match="brazilian.*give no shape"):  # never assumed (a Yade text packing)
        specimen_size(turned, rad, {})
    # each size it is given, the other from the extent
    d2, length2, note2 = specimen_size(turned, rad, dict(attrs, diameter=0.02, diameter_from="--diameter"))
    assert (d2, length2) == (0.02, length) and "D from --diameter, L from the sphere extent" in note2
    t = BrazilianSplitting(pos, rad, brazilian(), attrs)
    sc = t.sc
    # platens at the extreme spheres, closing at rate D / 2 each; stress area pi L D / 2, gauge D
    z = sc.pos[:, 2]
    assert sc.wall_origin[0, 2] == pytest.approx(np.min(z - sc.radius)) and sc.wall_normal[0, 2] == 1.0
    assert sc.wall_origin[1, 2] == pytest.approx(np.max(z + sc.radius)) and sc.wall_normal[1, 2] == -1.0
    assert sc.wall_velocity[:, 2] == pytest.approx([0.15 * d, -0.15 * d], rel=1e-12)
    assert t.area == pytest.approx(math.pi * length * d / 2) and t.h0 == d
    # each bearing strip (b = D/6 = 1.7 sphere diameters wide, 20 diameters long) seats a row of
    # spheres across the whole length; their seats are the gaps they start at
    for k, (n, side) in enumerate(((t.n_strip_bottom, -1.0), (t.n_strip_top, 1.0))):
        assert 25 < n < 80
        seated = np.flatnonzero(sc.wall_seat[k] > 0)
        gap = side * sc.wall_origin[k, 2] - (side * z[seated] + sc.radius[seated])
        assert np.allclose(sc.wall_seat[k, seated], gap, rtol=0, atol=1e-15)
        assert np.all(np.abs(sc.pos[seated, 1] - sc.wall_origin[k, 1]) <= d / 12 + 1e-12)
        assert np.ptp(sc.pos[seated, 0]) > 0.8 * length
    bare = BrazilianSplitting(pos, rad, brazilian(bearing_width=0.0), attrs)
    assert bare.n_strip_top == 0 and not bare.sc.wall_seat.any()


def test_elastic_cylinder_centre_stress_is_the_line_load_solution(small):
    """Unbreakable bonds, loaded to a closure of 2e-4 D: the Love-Weber stress of the central square
    (side D/4, central half of the length) against the elastic disc under two line loads averaged
    over the same square (k_t = 0.913, k_c = 0.970 times 2P/(pi L D) and 6P/(pi L D)).  On this
    20 mm cylinder (10 spheres across) the square holds about 60 spheres: tension 0.88 / 0.913
    measured, compression 1.35 / 0.970 (the central volume carries more than its share of the
    load: +16 % in the uniaxial test on the 1.25 mm cylinder, +13 % in this check there; on this
    coarse specimen the vertical column under the strips, 1.7 sphere diameters wide, concentrates it
    further).  On the 1.25 mm cylinder: 0.901 and 1.092 (docs/scenes.md)."""
    pos, rad, attrs = small
    res = run_test(pos, rad, brazilian(max_strain=2e-4, **ELASTIC), attrs)
    at, h = res["attrs"], res["history"]
    assert at["status"] == "max_strain" and at["broken_tensile"] + at["broken_shear"] == 0
    kt, kc = disc_centre_average()
    assert (at["centre_tension_analytic"], at["centre_compression_analytic"]) == (kt, kc)
    assert kt == pytest.approx(0.913, abs=1e-3) and kc == pytest.approx(0.970, abs=1e-3)
    assert disc_centre_average(1e-4) == pytest.approx((1.0, 1.0), abs=1e-6)  # the centre values
    assert at["centre_tension_ratio"] == pytest.approx(kt, rel=0.08)
    assert kc < at["centre_compression_ratio"] < 1.5 * kc
    # linear: the ratios hold along the loading; the platens carry the same load (quasi-static)
    late = h["stress"] > 0.3 * h["stress"][-1]
    assert np.allclose(h["centre_tension"][late] / h["stress"][late], at["centre_tension_ratio"], rtol=0.02)
    assert np.allclose(h["load_bottom"][late], h["load_top"][late], rtol=0.01)
    # the splitting stress is 2P/(pi L D) of the mean platen load
    assert np.allclose(h["stress"], h["load"] / at["stress_area"], rtol=1e-12)
    assert at["stress_area"] == pytest.approx(math.pi * at["specimen_length"] * at["specimen_diameter"] / 2)


def test_splits_in_tension_across_the_loaded_plane(small):
    """To failure at the default rate: the load drops after its peak, the bonds break in tension, and
    those that break first (up to the peak) open across the vertical loaded plane (their normals lie
    mostly along y) and lie near it."""
    pos, rad, attrs = small
    res = run_test(pos, rad, brazilian(), attrs)
    at, h, cr = res["attrs"], res["history"], res["cracks"]
    assert at["status"] == "ok" and at["splitting_strength"] == at["peak_stress"]
    assert h["stress"][-1] < 0.5 * at["splitting_strength"]
    assert at["peak_load"] == pytest.approx(at["splitting_strength"] * at["stress_area"], rel=1e-12)
    assert at["broken_tensile"] > 20 * max(at["broken_shear"], 1)
    assert 1.5e6 < at["splitting_strength"] < 4.5e6  # measured 2.78 MPa (UTS of this packing: 1.84 MPa)
    # the centre cracks before the peak (its tension is largest then)
    assert 0.4 < at["centre_crack_fraction"] <= 1.0
    assert at["centre_crack_stress"] == pytest.approx(at["centre_crack_fraction"] * at["splitting_strength"])
    early = cr["strain"] <= at["strain_at_peak"]
    assert early.sum() > 100
    # mean squared normal components (1/3 each if isotropic): measured x 0.30, y 0.52, z 0.18
    n2 = np.mean(cr["normal"][early] ** 2, axis=0)
    assert n2[1] > 0.45 and n2[1] > 1.5 * n2[0] and n2[1] > 2 * n2[2]
    # near the loaded plane y = y_axis: median distance 0.077 D measured (0.20 D for cracks spread evenly over the section)
    y_axis = 0.5 * (np.min(res["final"]["positions0"][:, 1]) + np.max(res["final"]["positions0"][:, 1]))
    assert np.median(np.abs(cr["position"][early, 1] - y_axis)) < 0.12 * at["specimen_diameter"]


def test_resumes_bit_for_bit_from_a_checkpoint(small, tmp_path):
    """Stopped after a few samples (walls, seats, shear state and candidates in the checkpoint file),
    rebuilt and run on: the same history and positions as one uninterrupted run."""
    pos, rad, attrs = small
    p = brazilian(max_strain=6e-4, record_every=200)
    ref = BrazilianSplitting(pos, rad, p, attrs).run()
    path = tmp_path / "run.checkpoint"

    class Stop(Exception):
        pass

    def save(t):
        if len(t.hist["step"]) == 4:
            arrays, scalars = t.checkpoint_state()
            write_checkpoint(path, arrays, scalars, t.params, t.attrs, "fp")
            raise Stop

    with pytest.raises(Stop):
        BrazilianSplitting(pos, rad, p, attrs).run(checkpoint=save, checkpoint_every_s=0.0)
    arrays, scalars, prm, at, _ = read_checkpoint(path)
    assert arrays["scene/wall_cand"].dtype == np.int32 and arrays["scene/wall_seat"].shape == (2, len(rad))
    again = BrazilianSplitting.from_checkpoint_state(arrays, scalars, p, at).run()
    assert again["attrs"]["resumed_at_step"] == 800
    for k in ref["history"]:
        assert np.array_equal(ref["history"][k], again["history"][k]), k
    assert np.array_equal(ref["final"]["positions"], again["final"]["positions"])


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_result_is_bitwise_independent_of_thread_count(small):
    pos, rad, attrs = small
    runs = [run_test(pos, rad, validate_params(dict(scene="brazilian", threads=k, max_strain=8e-4)), attrs)
            for k in (1, 2)]
    assert runs[1]["attrs"]["threads"] == 2
    for key in ("stress", "load_bottom", "load_top", "kinetic_energy", "broken_tensile"):
        assert np.array_equal(runs[0]["history"][key], runs[1]["history"][key]), key
    assert np.array_equal(runs[0]["final"]["positions"], runs[1]["final"]["positions"])
