"""Speed-against-accuracy and stability study (jcfpm.studies.stability): expansion, the pure helpers on
synthetic numbers, and the report on a few tiny real runs (one of them diverges)."""
import csv
import math
from pathlib import Path

import h5py
import numpy as np
import pandas as pd
import pytest
import yaml

from jcfpm.api import pack, simulate
from jcfpm.io import InputError
from jcfpm.studies.stability import (add_errors, cheapest, expand_stability, measure, output_files, pareto_front,
                             report_settings, stability_index, stability_report, transit_time)
from jcfpm.studies.design import expand_studies

ROOT = Path(__file__).resolve().parents[2]


def _expand(cfg):
    runs = expand_studies(cfg)
    return runs, expand_stability(cfg, runs)


# ----------------------------------------------------------------------------- expansion
def test_full_config_expands_with_the_default_run_shared_and_the_thesis_runs_unchanged():
    cfg = yaml.safe_load(open(ROOT / "config" / "config.yaml"))
    runs, stab = _expand(cfg)
    assert not any(r["study"].startswith("stability") for r in runs)  # kept out of the thesis aggregation
    by = {(r["study"], r["variant"]): r for r in stab if r["seed"] == 1}
    cal = "results/runs/calibration/base/seed~1.h5"
    for key in (("stability_dt_safety", "dt_safety~0.8"), ("stability_strain_rate", "strain_rate~0.5"),
                ("stability_damping", "damping~0.4"), ("stability_verlet_margin", "verlet_margin~0.2")):
        assert not by[key]["owner"] and by[key]["path"] == cal, key
    r = by[("stability_dt_safety", "dt_safety~0.1")]
    assert r["owner"] and r["path"] == "results/runs/stability_dt_safety/dt_safety~0.1/seed~1.h5"
    assert r["params"]["dt_safety"] == 0.1 and r["params"]["strain_rate"] == 0.5 and "threads" not in r["params"]
    g = by[("stability_map_gamma", "dt_safety~1.6/gamma~1.2")]
    assert g["params"]["max_strain"] == 0.001 and g["params"]["gamma"] == 1.2 and g["params"]["dt_safety"] == 1.6
    f = by[("stability_map_fuzz", "dt_safety~1.2/fuzz~0.4")]
    assert f["packing"]["fuzz"] == 0.4 and f["params"]["gamma"] == 1.45
    # fuzz 0 is the gamma map's gamma = 1.45 row: computed once
    assert by[("stability_map_fuzz", "dt_safety~0.8/fuzz~0")]["path"] == by[("stability_map_gamma", "dt_safety~0.8/gamma~1.45")]["path"]
    # seed check: dt 1.0, 1.2 with the reference 0.1 and the default 0.8, rates 0.1, 0.2, 1.0 with 0.05 and 0.5,
    # on seeds 2-3 (the default's are the calibration study's runs)
    sc = [r for r in stab if r["seed"] != 1]
    assert len(sc) == 2 * (4 + 5) and sum(r["owner"] for r in sc) == 2 * (3 + 4)
    assert {r["path"] for r in sc if not r["owner"]} == {"results/runs/calibration/base/seed~2.h5",
                                                        "results/runs/calibration/base/seed~3.h5"}
    stab = [r for r in stab if r["seed"] == 1]
    # the packing map: its random row is the gamma map's gamma = 1.45 row, its hexagonal row is new
    h = by[("stability_map_method", "dt_safety~1.2/method~hexagonal")]
    assert h["owner"] and h["packing"]["method"] == "hexagonal" and h["params"]["dt_safety"] == 1.2
    assert by[("stability_map_method", "dt_safety~0.8/method~random")]["path"] == by[("stability_map_gamma", "dt_safety~0.8/gamma~1.45")]["path"]
    assert len(stab) == 27 + 40 + 32 + 16 and sum(r["owner"] for r in stab) == 23 + 40 + 24 + 8
    index = stability_index(cfg, runs, stab)
    radius = [r for r in index if r["knob"] == "radius"]
    assert sorted(r["value"] for r in radius) == [0.25e-3, 0.5e-3, 0.75e-3, 1.0e-3, 1.25e-3]
    assert [r["path"] for r in radius if r["value"] == 1.25e-3] == [cal]
    assert sorted(r["value"] for r in index if r["kind"] == "seed") == [1, 2, 3]
    out = output_files(cfg)
    assert out["summary"] == "results/stability/summary.csv" and "results/figures/stability_map_fuzz.pdf" in out["figures"]
    assert report_settings(cfg)["defaults"] == dict(dt_safety=0.8, strain_rate=0.5, damping=0.4, verlet_margin=0.2,
                                                    gamma=1.45, radius=1.25e-3, fuzz=0.0, method="random")


def test_no_section_or_disabled_means_no_runs():
    cfg = {"studies": {"calibration": {"packing": {}}}}
    assert expand_stability(cfg, expand_studies(cfg)) == [] and output_files(cfg) == {}
    cfg["stability"] = {"enabled": False, "knobs": {"dt_safety": [0.4]}}
    assert expand_stability(cfg, expand_studies(cfg)) == []


BAD = [
    ({"knobs": {"dt_safety": [0.4, 2.5]}}, r"stability.knobs.dt_safety \(2.5\): dt_safety = 2.5: .* must be > 0 and ≤ 2"),
    ({"knobs": {"damping": [1.0]}}, r"stability.knobs.damping \(1.0\): damping = 1: .* must be ≥ 0 and < 1"),
    ({"knobs": {"strain_rate": 0.5}}, r"stability.knobs.strain_rate = 0.5: must be a list"),
    ({"knobs": {"dt": [0.4]}}, r"stability.knobs.dt: unknown knob; allowed: dt_safety, strain_rate"),
    ({"map": {"dt_safety": [0.8], "fuzz": [1.2]}}, r"stability.map \(dt_safety 0.8, fuzz 1.2\): fuzz = 1.2: must be in \[0, 1\)"),
    ({"map": {"dt_safety": [0.8], "gamma": [0.5]}}, r"gamma = 0.5: .* must be ≥ 1 and ≤ 3"),
    ({"map": {"gamma": [1.3]}}, r"stability.map.gamma: a map needs stability.map.dt_safety"),
    ({"map": {"dt_safety": [0.8], "gamma": [1.3], "max_strain": 0}}, r"max_strain = 0: .* must be > 0"),
    ({"size_study": "sise"}, r"stability.size_study = 'sise': no enabled study of that name \(enabled: calibration, size, gamma"),
    ({"size_study": "gamma"}, r"stability.size_study = 'gamma': that study must vary the radius alone"),
    ({"seed_study": "size"}, r"stability.seed_study = 'size': that study must vary nothing but the seed"),
    ({"tolerances_pct": [0.0]}, r"stability.tolerances_pct \(0.0\): each limit must be a number > 0 and ≤ 100"),
    ({"seed": 0}, r"stability.seed = 0: must be an integer from 1 to 100"),
    ({"packing": {"radius": 0.5}}, r"stability.packing: radius = 0.5"),
    ({"bogus": 1}, r"stability.bogus: unknown key"),
    ({"knobs": {"dt_safety": [0.4]}, "seed_check": {"seeds": [2], "dt_safety": [0.6]}},
     r"stability.seed_check.dt_safety = 0.6: not among stability.knobs.dt_safety \(0.4\)"),
    ({"knobs": {"dt_safety": [0.4]}, "seed_check": {"seeds": [1], "dt_safety": [0.4]}},
     r"stability.seed_check.seeds: seed 1 is the sweeps' own seed"),
    ({"knobs": {"dt_safety": [0.4]}, "seed_check": {"dt_safety": [0.4]}}, r"stability.seed_check.seeds = None"),
    ({"seed_check": {"seeds": [2], "gamma": [1.4]}}, r"stability.seed_check.gamma: unknown key"),
    ({"map": {"dt_safety": [0.8], "method": ["cubic"]}}, r"stability.map.method \('cubic'\): unknown packing"),
]


@pytest.mark.parametrize("section, message", BAD)
def test_bad_values_are_named_before_any_work(section, message):
    cfg = yaml.safe_load(open(ROOT / "config" / "quick.yaml"))
    cfg["stability"] = {"packing": {"radius": 1e-3}, **section}
    with pytest.raises(InputError, match=message):
        _expand(cfg)


def test_study_names_beginning_with_stability_are_reserved():
    cfg = {"studies": {"stability_x": {"packing": {}}}, "stability": {"knobs": {"dt_safety": [0.4]}}}
    with pytest.raises(InputError, match=r"studies.stability_x: .* reserved"):
        _expand(cfg)


# ----------------------------------------------------------------------------- pure helpers
def test_seed_check_table_pairs_each_seed_with_its_reference():
    from jcfpm.studies.stability import seed_check_table

    rows = []
    for seed, ref, dflt in ((1, 10.0, 9.8), (2, 11.0, 11.22), (3, 12.0, 12.0)):
        kind = "knob" if seed == 1 else "seed_check"
        rows += [dict(kind=kind, knob="dt_safety", value=0.1, seed=seed, status="ok", ucs=ref, strain_at_peak=1e-3,
                      wall_time_s=8.0),
                 dict(kind=kind, knob="dt_safety", value=0.8, seed=seed, status="ok", ucs=dflt,
                      strain_at_peak=1.1e-3, wall_time_s=1.0)]
    rows.append(dict(kind="seed", knob="seed", value=1.0, seed=1, status="ok", ucs=9.8, strain_at_peak=1e-3,
                     wall_time_s=1.0))
    t = seed_check_table(pd.DataFrame(rows), {"dt_safety": 0.8})
    ref, d = t[t.value == 0.1].iloc[0], t[t.value == 0.8].iloc[0]
    assert ref.is_reference and not ref.default and d.default and d.seeds == [1, 2, 3]
    assert d.ucs_seed_err_pct == pytest.approx([-2.0, 2.0, 0.0])  # paired with the same seed's reference
    assert d.ucs_mean_err_pct == pytest.approx(100 * (33.02 / 33.0 - 1))
    assert d.strain_mean_err_pct == pytest.approx(10.0) and d.wall_time_s == 1.0



def test_pareto_front_on_known_points():
    cost = [1, 2, 3, 4, 2, np.nan, 5]
    err = [10, 5, 5, 1, -6, 0.1, 1]  # |error| counts; NaN cost never on the front; (5, 1) beaten by (4, 1)
    assert pareto_front(cost, err).tolist() == [True, True, False, True, False, False, False]
    assert pareto_front([1, 1], [2, 2]).tolist() == [True, True]  # equal points do not beat each other


def _synthetic():
    """dt sweep (0.1 reference, 1.6 diverged), rate sweep (0.05 reference) and damping, with known errors."""
    rows = [("dt_safety", 0.1, "ok", 100.0, 80.0), ("dt_safety", 0.4, "ok", 100.5, 20.0),
            ("dt_safety", 0.8, "ok", 101.5, 10.0), ("dt_safety", 1.2, "ok", 103.0, 7.0),
            ("dt_safety", 1.6, "diverged at step 100: x", np.nan, 0.1),
            ("strain_rate", 0.05, "ok", 200.0, 100.0), ("strain_rate", 0.5, "ok", 202.0, 10.0),
            ("strain_rate", 5.0, "ok", 260.0, 1.0), ("damping", 0.4, "ok", 202.0, 10.0),
            ("damping", 0.8, "ok", 201.0, 12.0)]
    df = pd.DataFrame([dict(kind="knob", knob=k, value=v, status=s, ucs=u, strain_at_peak=u / 1e5, slope=1e9,
                            wall_time_s=w) for k, v, s, u, w in rows])
    return add_errors(df, {"dt_safety": 0.8, "strain_rate": 0.5, "damping": 0.4})


def test_errors_against_each_sweeps_reference():
    df = _synthetic().set_index(["knob", "value"])
    assert df.loc[("dt_safety", 0.8), "ucs_err_pct"] == pytest.approx(1.5)
    assert df.loc[("dt_safety", 0.1), "is_reference"] and df.loc[("dt_safety", 0.1), "ucs_err_pct"] == 0
    assert math.isnan(df.loc[("dt_safety", 1.6), "ucs_err_pct"])
    assert df.loc[("strain_rate", 5.0), "ucs_err_pct"] == pytest.approx(30.0)
    # damping against the slowest-rate run, which is not one of its own
    assert df.loc[("damping", 0.8), "ucs_err_pct"] == pytest.approx(0.5)
    assert df.loc[("damping", 0.8), "reference"] == "strain_rate = 0.05"
    assert not df.loc[("damping", 0.4), "is_reference"]


def test_cheapest_setting_under_each_limit():
    df = _synthetic()
    dt = df[df.knob == "dt_safety"]
    assert cheapest(dt, 1.0).value == 0.4  # 0.5 %; 0.8 is 1.5 %
    assert cheapest(dt, 2.0).value == 0.8
    assert cheapest(dt, 5.0).value == 1.2  # the diverged 1.6 is cheaper but never chosen
    assert cheapest(dt, 0.1) is None  # only the reference (error 0 by definition) is below
    assert cheapest(df, 1.0).knob == "damping"  # over all sweeps: damping 0.8, 12 s, 0.5 %


def test_transit_time_formula():
    # h0 = 0.1 m, E = 11 GPa, rho_bulk = 2400 kg/m^3 x 0.48: c = 3.1 km/s, 32 microseconds
    assert transit_time(0.1, 11e9, 2400 * 0.48) == pytest.approx(0.1 / math.sqrt(11e9 / 1152.0))
    assert math.isnan(transit_time(0.1, float("nan"), 1000.0))


# ----------------------------------------------------------------------------- the report on real runs
@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """A 150-sphere box and seven short runs: dt sweep with a diverged run, rate sweep, a 2 x 1 map, 2 seeds."""
    d = tmp_path_factory.mktemp("stability")
    box = dict(shape="box", box=(0.01, 0.01, 0.02))
    for seed in (1, 2):
        pack(d / f"p{seed}.h5", "random", 1.0e-3, seed=seed, **box)
    base = dict(threads=1, max_strain=0.003)
    cases = {"dt04": (1, dict(dt_safety=0.4)), "dt08": (1, {}), "dt16": (1, dict(dt_safety=1.6)),
             "r025": (1, dict(strain_rate=0.25)), "seed2": (2, {}),
             "m08": (1, dict(max_strain=0.001)), "m16": (1, dict(dt_safety=1.6, max_strain=0.001))}
    for name, (seed, p) in cases.items():
        simulate(d / f"p{seed}.h5", {**base, **p}, d / f"{name}.h5", checkpoint_every_s=0, log=lambda *a: None)

    def row(kind, knob, value, name, seed=1, variant=None):  # the variant labels as the workflow's (key~value)
        variant = variant or ("base" if kind == "seed" else f"{knob}~{value:g}")
        return dict(kind=kind, knob=knob, value=value, study=f"s_{knob}", variant=variant, seed=seed,
                    path=str(d / f"{name}.h5"))

    index = [row("knob", "dt_safety", 0.4, "dt04"), row("knob", "dt_safety", 0.8, "dt08"),
             row("knob", "dt_safety", 1.6, "dt16"), row("knob", "strain_rate", 0.25, "r025"),
             row("knob", "strain_rate", 0.5, "dt08"), row("map", "map_gamma", 1.45, "m08", variant="dt_safety~0.8/gamma~1.45"),
             row("map", "map_gamma", 1.45, "m16", variant="dt_safety~1.6/gamma~1.45"), row("seed", "seed", 1, "dt08"),
             row("seed", "seed", 2, "seed2", 2)]
    settings = dict(tolerances_pct=[1.0, 2.0], map_max_strain=0.001, size_study=None, seed_study="calibration",
                    defaults=dict(dt_safety=0.8, strain_rate=0.5, damping=0.4, verlet_margin=0.1, gamma=1.45,
                                  radius=1e-3, fuzz=0.0))
    out = d / "out"
    df = stability_report(index, settings, out / "summary.csv", out / "report.md", out / "figures")
    return d, out, df


def test_report_records_the_diverged_run_and_writes_every_output(tiny):
    d, out, df = tiny
    rows = list(csv.DictReader(open(out / "summary.csv")))
    assert len(rows) == 9
    div = [r for r in rows if r["knob"] == "dt_safety" and float(r["value"]) == 1.6][0]
    assert div["status"].startswith("diverged at step ") and int(div["diverged_at_step"]) > 0
    assert div["ucs"] == "" and div["ucs_err"] == ""  # not defined, not dropped (the CSV in SI: ucs [Pa])
    assert div["value_unit"] == "1" and [r for r in rows if r["knob"] == "strain_rate"][0]["value_unit"] == "s-1"
    dflt = [r for r in rows if r["knob"] == "strain_rate" and float(r["value"]) == 0.5][0]
    assert dflt["reference"] == "strain_rate = 0.25" and dflt["default"] == "True"
    assert float(dflt["t_peak_over_transit"]) > 10 and 0 <= float(dflt["ke_over_elastic_at_peak"]) < 0.1
    mp = [r for r in rows if r["kind"] == "map"]
    assert {r["status"][:8] for r in mp} == {"max_stra", "diverged"}
    assert all(float(r["max_ke_over_input"]) > 0 for r in mp)
    assert float([r for r in mp if r["status"].startswith("diverged")][0]["max_ke_over_input"]) > 1
    for name in ("stability_pareto", "stability_map_gamma"):
        png = out / "figures" / f"{name}.png"
        assert png.stat().st_size > 5000 and png.with_suffix(".pdf").exists()
    text = (out / "report.md").read_text()
    assert "| dt_safety | dt_safety = 0.4 |" in text and "1.6 (step" in text and "Quasi-static" in text
    assert not list(out.rglob(".*.part-*"))


def test_old_run_file_without_elastic_energy_gives_nan_not_an_error(tiny):
    d, _, _ = tiny
    old = d / "old.h5"
    old.write_bytes((d / "dt08.h5").read_bytes())
    with h5py.File(old, "a") as f:
        del f["history/elastic_energy"]
        del f.attrs["kinetic_energy_initial"]
    m = measure(old)
    assert m["status"] in ("ok", "max_strain") and m["ucs"] > 0
    assert math.isnan(m["ke_over_elastic_at_peak"]) and math.isnan(m["max_ke_over_input"])
    assert m["t_peak_over_transit"] > 10
