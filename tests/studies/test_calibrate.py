"""jcfpm.studies.calibrate: recovering the solver's own parameters on a tiny specimen, the cache, bad input.

The tiny box (10 x 10 x 20 mm, R 1 mm, 150 spheres) runs in about a second.  Its strain at
the peak jumps between local maxima by up to 30 % under 1 % parameter changes, so the
parameter-recovery test targets the UCS and the secant slope, which move smoothly.
"""
import json
import subprocess
import sys

import numpy as np
import pytest

from jcfpm import io
from jcfpm.api import pack
from jcfpm.studies.calibrate import Calibration, calibrate, curve_misfit, read_curve_csv, workflow_cases
from jcfpm.io import InputError
from jcfpm.scenes import run_test as run_uniaxial
from jcfpm.params import validate_params

FREE = {"cohesion": None, "tensile_strength": None, "young": None}
BASE = {"record_every": 20, "threads": 1}


@pytest.fixture(scope="module")
def packings(tmp_path_factory):
    d = tmp_path_factory.mktemp("cal")
    paths = []
    for seed in (1, 2):
        p = d / f"p{seed}.h5"
        pack(p, "relaxed", 1e-3, seed=seed, shape="box", box=(0.01, 0.01, 0.02))  # no tiling: smooth responses
        paths.append(p)
    return paths


def _loaded(paths):
    return [io.read_packing(p) for p in paths]


def _mean_response(packs, params):
    at = [run_uniaxial(p[0], p[1], params, p[2])["attrs"] for p in packs]
    return {k: float(np.mean([a[k] for a in at])) for k in ("ucs", "strain_at_peak", "young_modulus")}


def test_recovers_the_parameters_that_produced_the_target(packings):
    packs = _loaded(packings)
    base = validate_params(BASE)
    true = dict(base, cohesion=1.3 * base["cohesion"], tensile_strength=1.3 * base["tensile_strength"],
                young=0.8 * base["young"])
    target = _mean_response(packs, true)
    cal = Calibration(packs, base, FREE, {"ucs": target["ucs"], "young_modulus": target["young_modulus"]},
                      tolerance={"ucs": 0.01, "young_modulus": 0.01}, max_evaluations=8, log=lambda m: None)
    res = cal.run()
    assert res["converged"], res["history"]
    assert res["evaluations"] <= 8
    assert abs(res["ucs_mean"] / target["ucs"] - 1) <= 0.01
    assert abs(res["young_modulus_mean"] / target["young_modulus"] - 1) <= 0.01
    # recovered within 5 % (the tiny specimen's UCS is a rough function of the strengths: ~3 % steps)
    for k in ("cohesion", "tensile_strength", "young"):
        assert res["parameters"][k] == pytest.approx(true[k], rel=0.05), k
    # the start ratio c / t is kept by the tied strength factor
    assert res["parameters"]["cohesion"] / res["parameters"]["tensile_strength"] == pytest.approx(
        base["cohesion"] / base["tensile_strength"], rel=1e-9)


def test_scaling_step_alone_meets_a_slope_target(packings):
    """The elastic slope is proportional to E: one scaling step lands within 1 %."""
    packs = _loaded(packings)[:1]
    base = validate_params(BASE)
    target = _mean_response(packs, dict(base, young=1.5 * base["young"]))["young_modulus"]
    res = Calibration(packs, base, {"young": None}, {"young_modulus": target}, tolerance={"young_modulus": 0.01},
                      log=lambda m: None).run()
    assert res["converged"] and res["evaluations"] == 2
    assert res["parameters"]["young"] == pytest.approx(1.5 * base["young"], rel=0.01)


def test_free_gamma_is_solved_with_the_gamma_study_sensitivity(packings):
    """gamma free, UCS target from gamma 1.35: the secant steps (started from d ln UCS / d gamma = 3,
    the gamma study's slope) meet it; on 150 spheres bonds appear in steps as gamma grows, so the
    recovered gamma is only checked to 0.05."""
    packs = _loaded(packings)
    base = validate_params(BASE)
    target = _mean_response(packs, dict(base, gamma=1.35))["ucs"]
    res = Calibration(packs, base, {"gamma": (1.2, 1.6)}, {"ucs": target}, tolerance={"ucs": 0.01},
                      max_evaluations=8, log=lambda m: None).run()
    assert res["converged"] and res["evaluations"] <= 6, res["history"]
    assert abs(res["ucs_mean"] / target - 1) <= 0.01
    assert res["parameters"]["gamma"] == pytest.approx(1.35, abs=0.05)
    assert [h["phase"] for h in res["history"]][:2] == ["baseline", "scaling"]


def test_outputs_and_replay_of_a_killed_calibration(packings, tmp_path):
    out = tmp_path / "cal"
    args = dict(params=BASE, free=FREE, targets={"ucs": 5.0e6, "young_modulus": 4.0e9},
                tolerance={"ucs": 0.02, "young_modulus": 0.02}, max_evaluations=6, log=lambda m: None)
    first = calibrate(packings, out_dir=out, **args)
    for name in ("summary.json", "params.yaml", "curves.csv", "calibration.png", "calibration.pdf",
                 "evaluations.jsonl"):
        assert (out / name).stat().st_size > 0, name
    s = json.loads((out / "summary.json").read_text())
    for k in ("ucs_mean", "strain_at_peak_mean", "runs", "wall_time_s", "parameters"):
        assert k in s
    assert s["runs"] == 2 * s["evaluations"] and s["runs_computed"] == s["runs"]
    eps, sig = read_curve_csv(out / "curves.csv")
    assert np.max(sig) == pytest.approx(s["ucs_mean"], rel=0.1)  # the mean curve's peak is near the mean UCS
    # a re-run (e.g. after a kill) replays the cached evaluations instead of running them again
    (out / "summary.json").unlink()
    again = calibrate(packings, out_dir=out, **args)
    assert again["runs_computed"] == 0 and again["runs"] == first["runs"]
    assert again["parameters"] == first["parameters"]
    # a cache line cut short by a kill is ignored
    with open(out / "evaluations.jsonl", "a") as f:
        f.write('{"key": "abc", "ru')
    assert calibrate(packings, out_dir=out, **args)["runs_computed"] == 0


def test_curve_target_and_misfit(tmp_path):
    eps = np.linspace(0, 0.003, 31)
    sig = 1e10 * eps * (1 - eps / 0.006)
    f = tmp_path / "curve.csv"
    np.savetxt(f, np.column_stack([eps, sig]), delimiter=",", header="strain [-],stress [Pa]", comments="")
    e2, s2 = read_curve_csv(f)
    assert np.allclose(e2, eps) and np.allclose(s2, sig)
    assert curve_misfit((eps, sig), (eps, sig)) == 0.0
    # the grid: 101 strains from 0 to the lab peak (here the last point)
    assert curve_misfit((eps, 1.1 * sig), (eps, sig)) == pytest.approx(
        0.1 * np.sqrt(np.mean(np.interp(np.linspace(0, 0.003, 101), eps, sig) ** 2)) / sig.max(), rel=1e-6)


@pytest.mark.parametrize("kwargs, message", [
    (dict(free={"friction_deg": None}), "free.friction_deg: cannot be calibrated"),
    (dict(free={"young": (5e10, 1e10)}), "lower bound must be below"),
    (dict(free={"young": (1e9, 2e9)}), "start value must lie within the bounds free.young"),
    (dict(free={"cohesion": (-1.0, 1e7)}), "free.cohesion bounds"),
    (dict(targets={"ucs": -3.0}), "targets.ucs = -3.0: must be a number > 0 [Pa]"),
    (dict(targets={"peak": 3.0}), "targets.peak: unknown target"),
    (dict(targets={}), "give at least one of"),
    (dict(tolerance={"ucs": 1.5}), "tolerance.ucs = 1.5"),
    (dict(params={"gamma": 0.5}), "gamma = 0.5"),
    (dict(max_evaluations=0), "max_evaluations = 0"),
])
def test_bad_input_is_refused_before_any_work(packings, tmp_path, kwargs, message):
    args = dict(params=BASE, free=FREE, targets={"ucs": 5e6}, out_dir=tmp_path / "never", log=lambda m: None)
    args.update(kwargs)
    with pytest.raises(InputError) as e:
        calibrate(packings, **args)
    assert message in str(e.value)
    assert not (tmp_path / "never").exists()


def test_bad_curve_file(tmp_path):
    f = tmp_path / "c.csv"
    f.write_text("strain [-],stress [Pa]\n0,0\n0.001,1e6\n")
    with pytest.raises(InputError, match="2 data rows; at least 5"):
        read_curve_csv(f)
    np.savetxt(f, np.column_stack([np.linspace(0, 1e-3, 6), np.linspace(0, 10, 6)]), delimiter=",")
    with pytest.raises(InputError, match="units must be named"):  # no header: no unit is assumed
        read_curve_csv(f)


def test_cli_calibrate(packings, tmp_path):
    out = tmp_path / "cli"
    r = subprocess.run([sys.executable, "-m", "jcfpm.cli", "calibrate", "--packing", str(packings[0]),
                        "--target", "young_modulus=6e9", "--free", "young=1e9:1e11", "--param", "record_every=20",
                        "--param", "threads=1", "--out-dir", str(out)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "converged" in r.stdout and "young = " in r.stdout
    assert json.loads((out / "summary.json").read_text())["converged"] is True
    r = subprocess.run([sys.executable, "-m", "jcfpm.cli", "calibrate", "--packing", str(packings[0]),
                        "--target", "ucs=abc", "--out-dir", str(out)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "--target ucs='abc': not a number" in r.stderr


def test_workflow_cases_name_the_bad_key():
    cfg = {"params": {}, "calibrate": {"packing": {"method": "random", "radius": 1e-3}, "seeds": 2,
                                       "alternatives": {"g": {"gamma": 0.5}}, "transfer": {"radius": 0.8e-3}}}
    with pytest.raises(InputError, match=r"calibrate.alternatives.g: gamma = 0.5"):
        workflow_cases(cfg)
    cfg["calibrate"]["alternatives"] = {"g": {"gamma": 1.4}}
    cases = workflow_cases(cfg)
    assert list(cases) == ["experiment", "g", "radius~0.0008"]
    assert cases["radius~0.0008"]["depends"] == "experiment" and len(cases["radius~0.0008"]["packings"]) == 2
    assert cases["g"]["params"]["gamma"] == 1.4 and cases["experiment"]["params"]["gamma"] == 1.45
    cfg["calibrate"]["free"] = {"young": [1e9, 2e9]}
    with pytest.raises(InputError, match="start value must lie within the bounds free.young"):
        workflow_cases(cfg)


def test_bad_curve_target_key_is_refused_before_any_file(packings, tmp_path):
    f = tmp_path / "curve.csv"
    eps = np.linspace(0, 0.003, 31)
    np.savetxt(f, np.column_stack([eps, 1e10 * eps * (1 - eps / 0.006)]), delimiter=",",
               header="strain [-],stress [Pa]", comments="")
    with pytest.raises(InputError, match="'peak' is not a target"):
        calibrate(packings, BASE, FREE, {}, tmp_path / "never", target_curve=f, curve_keys=("peak",),
                  log=lambda m: None)
    assert not (tmp_path / "never").exists()


def test_targets_from_two_scenes_run_both_tests_and_pin_the_tensile_strength(packings):
    """A UCS target (compression) and a UTS target (direct tension) from t x 1.2, c x 1.1: every evaluation
    runs both tests on the packing, c and t move apart (a tied factor cannot meet both), the UTS pins t."""
    packs = _loaded(packings)[:1]
    base = validate_params(BASE)
    true = dict(base, tensile_strength=1.2 * base["tensile_strength"], cohesion=1.1 * base["cohesion"])
    pos, rad, attrs = packs[0]
    ucs = run_uniaxial(pos, rad, dict(true, scene="uniaxial"), attrs)["attrs"]["ucs"]
    uts = run_uniaxial(pos, rad, dict(true, scene="tension"), attrs)["attrs"]["uts"]
    cal = Calibration(packs, base, {"cohesion": None, "tensile_strength": None}, {"ucs": ucs, "uts": uts},
                      tolerance={"ucs": 0.02, "uts": 0.02}, max_evaluations=6, log=lambda m: None)
    assert cal.scenes == ["uniaxial", "tension"] and [g for g, _ in cal.groups] == ["cohesion", "tensile_strength"]
    res = cal.run()
    assert res["converged"], res["history"]
    assert res["runs"] == 2 * res["evaluations"]  # one packing, two tests per evaluation
    assert abs(res["uts_mean"] / uts - 1) <= 0.02 and abs(res["ucs_mean"] / ucs - 1) <= 0.02
    assert res["parameters"]["tensile_strength"] == pytest.approx(true["tensile_strength"], rel=0.03)
    assert res["per_seed"][0]["uts"] == pytest.approx(res["uts_mean"])


def test_multi_test_cases_repeat_every_start_with_the_extra_target():
    cfg = {"params": {}, "calibrate": {"packing": {"method": "random", "radius": 1e-3}, "seeds": 2,
                                       "targets": {"ucs": 13.72e6, "strain_at_peak": 0.00197},
                                       "alternatives": {"gamma~1.4": {"gamma": 1.4}},
                                       "multi_test": {"targets": {"uts": 1.72e6}, "tolerance": {"uts": 0.03}}}}
    cases = workflow_cases(cfg)
    assert list(cases) == ["experiment", "gamma~1.4", "experiment+uts", "gamma~1.4+uts"]
    assert cases["gamma~1.4+uts"]["targets"] == {"ucs": 13.72e6, "strain_at_peak": 0.00197, "uts": 1.72e6}
    assert cases["gamma~1.4+uts"]["params"]["gamma"] == 1.4 and cases["gamma~1.4+uts"]["tolerance"]["uts"] == 0.03
    assert cases["experiment"]["targets"] == {"ucs": 13.72e6, "strain_at_peak": 0.00197}
    cfg["calibrate"]["multi_test"] = {"targets": {"ucs": 1e7}}
    with pytest.raises(InputError, match="calibrate.multi_test.targets: give targets the main case does not have"):
        workflow_cases(cfg)


def test_uniqueness_compares_the_starts_without_and_with_the_extra_target():
    from jcfpm.studies.calibrate import uniqueness, uniqueness_text

    def case(c, t, e, g, ok=True):
        return {"summary": {"all_parameters": {"cohesion": c, "tensile_strength": t, "young": e, "gamma": g},
                            "converged": ok}}

    cases = {"experiment": case(10e6, 3.8e6, 15e9, 1.45), "cohesion~6e+06": case(7e6, 3.9e6, 15e9, 1.45),
             "gamma~1.4": case(11e6, 4e6, 18e9, 1.4, ok=False),
             "experiment+uts": case(9e6, 3.9e6, 15e9, 1.45), "cohesion~6e+06+uts": case(8e6, 3.9e6, 15e9, 1.45),
             "gamma~1.4+uts": case(6e6, 4.2e6, 18e9, 1.4), "radius~0.0008": case(5e6, 2e6, 10e9, 1.45)}
    u = uniqueness(cases, "experiment")
    assert u["starts"] == ["experiment", "cohesion~6e+06", "gamma~1.4"] and u["extra"] == ["uts"]
    assert u["without"]["cohesion"]["spread_pct"] == pytest.approx(100 * (11 / 7 - 1))
    assert u["same_gamma"]["1.45"]["with_extra"]["tensile_strength"]["spread_pct"] == pytest.approx(0.0)
    assert u["same_gamma"]["1.45"]["with_extra"]["cohesion"]["spread_pct"] == pytest.approx(12.5)
    assert u["converged_without"]["gamma~1.4"] is False and all(u["converged_with"].values())
    text = uniqueness_text(u)
    assert "γ = 1.45: with [%]" in text and "Converged: without 2/3, with 3/3." in text
    assert uniqueness({"experiment": cases["experiment"]}, "experiment") is None


def test_a_clump_packing_is_calibrated_as_clumps(tmp_path):
    """A dimer packing's members overlap within their clumps: calibrate reads its clumps, and every evaluation
    runs them (its modulus is the clump run's, not the one of the same spheres unclumped)."""
    p = tmp_path / "dimers.h5"
    pack(p, "random", 1e-3, seed=1, clump="dimer", shape="box", box=(0.01, 0.01, 0.02))
    pos, rad, attrs = io.read_packing(p)
    params = validate_params(BASE)
    clumped = run_uniaxial(pos, rad, params, attrs, clump_id=io.read_clumps(p))["attrs"]["young_modulus"]
    res = calibrate([p], params=BASE, free={"young": None}, targets={"young_modulus": clumped},
                    tolerance={"young_modulus": 1e-9}, max_evaluations=1, out_dir=tmp_path / "cal", log=lambda m: None)
    assert res["young_modulus_mean"] == pytest.approx(clumped, rel=1e-12)  # the start point: the clump run itself


def test_a_text_clump_packing_without_its_discretization_is_refused(tmp_path):
    p = tmp_path / "clumps.txt"
    p.write_text("".join(f"{0.002 * i} 0 0 0.001 {i // 2}\n" for i in range(12)))  # x y z r clumpId: dimers
    with pytest.raises(InputError, match="clumps, but no clump_discretization"):
        calibrate([p], params=BASE, free={"young": None}, targets={"young_modulus": 1e10}, out_dir=tmp_path / "c",
                  log=lambda m: None)
