"""The uniaxial scene against Yade on the same packing (the stored reference curves)."""
import json

import numba
import numpy as np
import pytest

from jcfpm.scenes.analysis import curve_summary, relative_differences
from jcfpm.io import read_packing
from jcfpm.scenes import run_test as run_uniaxial
from jcfpm.scenes.platens import loaded_layers, yade_section_area
from jcfpm.params import validate_params


@pytest.fixture(scope="module")
def small(request):
    from conftest import REFERENCE, yade_cylinder_attrs
    if not REFERENCE.exists():
        pytest.skip("Yade reference data not found")
    pos, rad, attrs = read_packing(REFERENCE / "pack_small_r1.0mm.txt")
    attrs = yade_cylinder_attrs(attrs)  # the cylinder a text packing does not name, its size from the extent
    ref = json.load(open(REFERENCE / "uniax_small_r1.0mm_g1.45.json"))
    return pos, rad, attrs, ref


def test_layers_area_and_gauge_match_yade(small):
    pos, rad, _, ref = small
    bottom, top = loaded_layers(pos, rad)
    assert list(np.flatnonzero(bottom)) == ref["neg_ids"]
    assert list(np.flatnonzero(top)) == ref["pos_ids"]
    assert yade_section_area(pos, rad) == pytest.approx(ref["area_m2"], rel=1e-12)
    L0 = pos[ref["pos_ids"][0], 2] - pos[ref["neg_ids"][0], 2]
    assert L0 == pytest.approx(ref["L0_m"], rel=1e-6)


def test_small_specimen_curve_lies_on_yade(small):
    """Tolerances from the reference README's noise table for this specimen (harmless
    numerical changes move Yade's own UCS by ~2 % and strain at peak by ~7 %); the
    initial slope moves far less and is held to 1 %."""
    pos, rad, attrs, ref = small
    res = run_uniaxial(pos, rad, validate_params(dict(yade_compat=True, threads=1)), attrs)
    at = res["attrs"]
    assert at["status"] == "ok"
    assert at["n_bonds_initial"] == ref["bonds_initial"]
    assert at["dt"] == pytest.approx(ref["dt"], rel=1e-12)
    yade = curve_summary(ref["history"]["strain"], ref["history"]["stress"])
    rel = relative_differences(at, yade)
    assert abs(rel["young_modulus"]) < 0.01, rel
    assert abs(rel["ucs"]) < 0.03, rel
    # The strain at peak of this 1 272-sphere specimen is ill-conditioned: its curve has two
    # maxima within 6 % of each other (0.0019 and 0.0022 in Yade's curve), and round-off in the
    # crack order decides which is the higher (Yade's own moves by -7 % under dt 0.8 -> 0.5).
    # So: our curve must come within 3 % of its peak stress at a strain within 8 % of Yade's
    # strain at peak (it does at the same maximum as Yade's), and the strain at peak itself
    # must be within 20 %.
    h = res["history"]
    near_peak = h["strain"][h["stress"] >= 0.97 * at["ucs"]]
    assert np.min(np.abs(near_peak / yade["strain_at_peak"] - 1)) < 0.08, (near_peak, yade)
    assert abs(rel["strain_at_peak"]) < 0.20, rel
    # the curve, not only three numbers: before the first cracks (strain < 0.3 of the peak
    # strain) the same physics gives the same stress to round-off level (measured 1e-5 of
    # the peak); up to 0.7 of the peak strain, where cracking starts, within 3 % of the peak
    ys = np.interp(h["strain"], ref["history"]["strain"], ref["history"]["stress"])
    elastic = h["strain"] < 0.3 * yade["strain_at_peak"]
    assert np.max(np.abs(h["stress"][elastic] - ys[elastic])) < 1e-4 * yade["ucs"]
    rising = h["strain"] < 0.7 * yade["strain_at_peak"]
    assert np.max(np.abs(h["stress"][rising] - ys[rising])) < 0.03 * yade["ucs"]
    # bookkeeping: bonds broken by mode add up, history arrays have equal length
    assert at["broken_tensile"] + at["broken_shear"] == int(np.count_nonzero(res["final"]["bond_broken"]))
    assert len({len(v) for v in h.values()}) == 1


def test_polydisperse_specimen_breaks_the_same_bonds_at_the_same_steps_as_yade():
    """Unequal radii (Yade's randomDensePack, rRelFuzz 0.4: radii 0.6-1.4 mm), Yade's scene recorded every 10
    steps: every rule that unequal radii exercise (bond area pi min(Ra, Rb)^2, kn and ks of two radii, the
    loaded layers' 2.2 R, the stress area, the time step of the smallest sphere) enters the crack sequence, so
    the same physics breaks the first bonds at the same steps.  Measured: the first 21 cracks at exactly
    Yade's steps (the first difference at step 4 640), the counts within 2 of Yade's to step 5 310 (60
    cracks), then a drift as round-off picks between nearly critical bonds (200 cracks at the same step,
    500 at 8 350 against Yade's 8 220)."""
    from conftest import read_reference, REFERENCE
    pos, rad, attrs = read_reference("pack_small_fuzz0.4_r1.0mm.txt")
    ref = json.load(open(REFERENCE / "uniax_small_fuzz0.4_r1.0mm_g1.45.json"))
    assert rad.max() / rad.min() > 2.0  # really poly-disperse
    res = run_uniaxial(pos, rad, validate_params(dict(yade_compat=True, threads=1, record_every=10,
                                                      max_strain=4.6e-4)), attrs)
    at, h = res["attrs"], res["history"]
    assert at["n_bonds_initial"] == ref["bonds_initial"]
    assert at["dt"] == pytest.approx(ref["dt"], rel=1e-12)
    assert at["stress_area"] == pytest.approx(ref["area_m2"], rel=1e-12)
    assert at["gauge_length"] == pytest.approx(ref["L0_m"], rel=1e-12)
    y = {k: np.asarray(v) for k, v in ref["history"].items()}
    steps = np.asarray(h["step"])
    rows = np.searchsorted(y["iter"], steps)
    ok = (rows < len(y["iter"])) & (y["iter"][np.minimum(rows, len(y["iter"]) - 1)] == steps)
    assert ok.sum() > 400  # the common samples, every 10 steps to strain 4.6e-4 (about 5 100 steps)
    rows, steps = rows[ok], steps[ok]
    ours = (np.asarray(h["broken_tensile"]) + np.asarray(h["broken_shear"]))[ok]
    yade = (y["tensile_cracks"] + y["shear_cracks"])[rows]
    first = yade <= 20
    assert yade[-1] > 30 and first.sum() > 100
    assert np.array_equal(ours[first], yade[first])  # the first 20 cracks at the same steps
    assert np.max(np.abs(ours - yade)) <= 2
    # before the first crack the same stress to round-off (measured 1.1e-6 of Yade's UCS)
    elastic = yade == 0
    assert np.max(np.abs(np.asarray(h["stress"])[ok][elastic] - y["stress"][rows][elastic])) < 1e-5 * ref["ucs_Pa"]


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two numba threads")
def test_result_is_bitwise_independent_of_thread_count(small):
    pos, rad, attrs, _ = small
    runs = [run_uniaxial(pos, rad, validate_params(dict(threads=k, max_strain=6e-4)), attrs) for k in (1, 2)]
    assert runs[1]["attrs"]["threads"] == 2
    for key in ("stress", "strain", "kinetic_energy", "broken_tensile"):
        assert np.array_equal(runs[0]["history"][key], runs[1]["history"][key]), key
    assert np.array_equal(runs[0]["final"]["positions"], runs[1]["final"]["positions"])


def test_default_definitions_use_nominal_area(small):
    pos, rad, attrs, _ = small
    res = run_uniaxial(pos, rad, validate_params(dict(max_strain=2e-4)), attrs)
    at = res["attrs"]
    assert at["status"] == "max_strain"
    assert "D from the sphere extent" in at["stress_area_method"]
    # 20 mm cylinder: nominal area pi D^2 / 4 with D estimated from the sphere extent
    assert at["stress_area"] == pytest.approx(np.pi * 0.02 ** 2 / 4, rel=0.03)
    # strain = rate * time, exactly (the layers move at the imposed speed)
    h = res["history"]
    assert np.allclose(h["strain"], 0.5 * h["time"], rtol=1e-9)


def test_nominal_area_never_assumes_a_shape(small):
    """A scene given attributes without a shape refuses (a Yade text packing carries none); a box's area
    is lx ly, from its attributes or from the extent along x and y, and the method says which."""
    from jcfpm.io import InputError
    from jcfpm.scenes.measure import CentralVolume, LateralGauge
    from jcfpm.scenes.platens import nominal_area

    pos, rad, attrs, _ = small
    bare = {k: v for k, v in attrs.items() if k != "shape"}
    for make in (lambda: nominal_area(pos, rad, bare), lambda: LateralGauge(pos, rad, bare),
                 lambda: CentralVolume(pos, rad, bare), lambda: nominal_area(pos, rad, dict(bare, shape="sphere")),
                 lambda: run_uniaxial(pos, rad, validate_params(dict(yade_compat=True, max_steps=10)), bare)):
        with pytest.raises(InputError, match="give (no shape|shape = 'sphere'); the specimen must be a cylinder or a box"):
            make()
    area, note = nominal_area(pos, rad, {"shape": "box", "box_lx": 0.01, "box_ly": 0.02, "box_from": "--box"})
    assert area == pytest.approx(2e-4, rel=1e-12) and note == "box 0.01 m x 0.02 m; shape from the packing attributes, size from --box"
    area, note = nominal_area(pos, rad, {"shape": "box", "shape_from": "--shape"})
    width = np.max(pos[:, :2] + rad[:, None], axis=0) - np.min(pos[:, :2] - rad[:, None], axis=0)
    assert area == pytest.approx(width[0] * width[1], rel=1e-12)
    assert note.endswith("shape from --shape, size from the sphere extent")


def test_too_large_time_step_is_detected_as_diverged_and_the_default_is_not(small):
    pos, rad, attrs, _ = small
    bad = run_uniaxial(pos, rad, validate_params(dict(threads=1, dt_safety=1.6, max_strain=0.001)), attrs)
    st = bad["attrs"]["status"]
    assert st.startswith("diverged at step ") and "try dt_safety <= 0.8" in st, st
    assert bad["attrs"]["steps"] <= 300  # within a few hundred steps of the start
    good = run_uniaxial(pos, rad, validate_params(dict(threads=1, max_strain=0.001)), attrs)
    assert good["attrs"]["status"] == "max_strain"
    h = good["history"]
    assert np.all(h["kinetic_energy"] < 0.05 * h["work"][-1])
