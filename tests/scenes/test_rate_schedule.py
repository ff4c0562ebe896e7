"""The platen scenes' loading schedule (rate_schedule): constant, or adaptive (fast until the first
rupture, then a ramp down to the scene's rate). On the small Yade specimen (1 272 spheres, ~2 s a run)."""
import math

import numpy as np
import pytest

from jcfpm.io import read_packing
from jcfpm.params import validate_params
from jcfpm.scenes import run_test
from jcfpm.scenes.uniaxial import UniaxialCompression

MAX_STRAIN = 0.0012  # past the first ruptures (strain ~0.0004) and the ramp, before the peak


@pytest.fixture(scope="module")
def small():
    from conftest import REFERENCE, yade_cylinder_attrs
    pos, rad, attrs = read_packing(REFERENCE / "pack_small_r1.0mm.txt")
    return pos, rad, yade_cylinder_attrs(attrs)


def _run(small, **kw):
    pos, rad, attrs = small
    p = validate_params({"threads": 1, "max_strain": MAX_STRAIN, **kw})
    return run_test(pos, rad, p, attrs)


def _same(a, b):
    for k in a["history"]:
        assert np.array_equal(np.asarray(a["history"][k]), np.asarray(b["history"][k])), k


def test_constant_is_the_default_and_a_factor_of_one_changes_nothing(small):
    const = _run(small)
    assert const["params"]["rate_schedule"] == "constant" and const["attrs"]["rate_switch_step"] == -1
    _same(const, _run(small, rate_schedule="adaptive", rate_fast_factor=1.0))


def test_adaptive_loads_fast_until_the_first_rupture_then_at_the_scene_rate(small):
    const = _run(small)
    fast = _run(small, rate_schedule="adaptive", rate_fast_factor=4.0, rate_ramp_transits=5.0)
    h, at = fast["history"], fast["attrs"]
    t, eps = np.asarray(h["time"]), np.asarray(h["strain"])
    rate = const["attrs"]["strain_rate"]
    # before the switch the strain grows 4x as fast as in the constant run (same samples, same dt)
    i = int(np.searchsorted(h["step"], at["rate_switch_step"]))  # the sample at which it switched
    assert i > 2 and h["step"][i] == at["rate_switch_step"]
    assert eps[i] / t[i] == pytest.approx(4.0 * rate, rel=0.05)
    # the switch comes at the first sample with a broken bond
    broken = np.asarray(h["broken_tensile"]) + np.asarray(h["broken_shear"])
    assert broken[i] > 0 and broken[i - 1] == 0
    assert at["rate_switch_strain"] == eps[i]
    # the ramp lasts 5 transit times, then the strain grows at the scene's rate
    pos, rad, attrs = small
    test = UniaxialCompression(pos, rad, validate_params({"threads": 1}), attrs)
    transit = test.h0 / (math.sqrt(17e9 / 2400.0) * test.sc.dt)
    assert at["rate_ramp_end_step"] - at["rate_switch_step"] == math.ceil(5.0 * transit)
    j = int(np.searchsorted(h["step"], at["rate_ramp_end_step"])) + 2
    slope = (eps[-1] - eps[j]) / (t[-1] - t[j])
    assert slope == pytest.approx(rate, rel=0.05)
    assert h["step"][-1] < const["history"]["step"][-1]  # the same strain in fewer steps


def test_adaptive_run_resumes_bit_for_bit_mid_ramp(small):
    pos, rad, attrs = small
    p = validate_params({"threads": 1, "max_strain": MAX_STRAIN, "rate_schedule": "adaptive",
                         "rate_fast_factor": 4.0, "rate_ramp_transits": 20.0})
    whole = run_test(pos, rad, p, attrs)
    at = whole["attrs"]
    stop = (at["rate_switch_step"] + at["rate_ramp_end_step"]) // 2
    t = UniaxialCompression(pos, rad, p, attrs)
    state = {}

    def grab(test):
        if test.sc.step >= stop and not state:
            state["ck"] = test.checkpoint_state()
            test.status = "stopped"

    t.run(on_sample=grab)
    arrays, scalars = state["ck"]
    assert scalars["rate_switch_step"] == at["rate_switch_step"] and scalars["v_half"] > scalars["v_base"]
    again = UniaxialCompression.from_checkpoint_state(arrays, scalars, p, attrs).run()
    _same(whole, again)
