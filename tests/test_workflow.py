"""End to end: the quick profile of the Snakemake pipeline in a temporary directory."""
import csv

import h5py
import pytest
from conftest import copy_workflow
from conftest import run_snakemake as _snakemake


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    pytest.importorskip("snakemake")
    wd = copy_workflow(tmp_path_factory.mktemp("quick"))
    r = _snakemake(wd)
    assert r.returncode == 0, r.stderr[-4000:]
    return wd


def test_snakemake_report_holds_the_tables_and_figures_with_captions(quick):
    r = _snakemake(quick, "--report", "report.html")
    assert r.returncode == 0, r.stderr[-4000:]
    html = (quick / "report.html").read_text()
    for s in ("Thesis figures", "Thesis tables", "results/figures/fig_5_20.png", "results/tables/table_5_1.csv",
              "results/figures/cracks_calibration_map.png",
              "results/figures/cracks_hexagonal_map.png", "abnormal peak", "Table 5.1: the calibration case"):
        assert s in html, s
    log = next((quick / "logs" / "simulate").rglob("*.log")).read_text()  # a run's log: timestamped lines
    assert "compiling the kernels" in log and " jcfpm: step " in log


def test_every_table_and_figure_exists_and_holds_numbers(quick):
    res = quick / "results"
    tables = sorted((res / "tables").glob("*.csv"))
    names = {t.stem for t in tables}
    assert {"table_4_2", "table_4_5", "table_5_1", "table_5_2", "study_calibration", "study_size", "study_gamma",
            "study_cohesion", "study_packing", "study_fuzz", "study_young", "study_poisson", "study_friction"} <= names
    for t in tables:
        rows = list(csv.DictReader(open(t)))
        assert rows, t
        numbers = [v for r in rows for v in r.values() if v not in ("", None)]
        assert any(_is_number(v) for v in numbers), t
    _every_csv_is_si_with_its_units(res)
    study = _read_table(res / "tables" / "study_size.csv")  # the variant's factor, a number; the UCS in Pa
    assert study.radius.dtype == float and sorted(study.radius) == [0.8e-3, 1.0e-3] and (study.ucs > 1e5).all()
    young = _read_table(res / "tables" / "study_young.csv")  # the particles' E (the factor) beside the specimen's
    assert sorted(young.young) == [10e9, 17e9] and "young_modulus_std" in young.columns and (young.young_modulus > 1e8).all()
    figs = {f.stem for f in (res / "figures").glob("fig_*.png")}
    assert {"fig_4_1", "fig_5_2", "fig_5_4", "fig_5_5", "fig_5_6", "fig_5_7", "fig_5_9", "fig_5_10", "fig_5_19",
            "fig_5_20", "fig_5_24", "fig_young", "fig_poisson", "fig_friction", "fig_size_convergence"} <= figs
    for f in (res / "figures").glob("fig_*.png"):
        assert f.stat().st_size > 5000 and f.with_suffix(".pdf").exists()
    assert list((res / "figures" / "slices").rglob("*.png"))
    for case in ("calibration", "hexagonal"):  # crack figures of the calibration case and the hexagonal packing
        for name in ("map", "curve", "slice", "events", "density_modes", "snapshot"):
            assert (res / "figures" / f"cracks_{case}_{name}.png").stat().st_size > 5000, (case, name)
    report = (res / "report.md").read_text()
    assert "Table 5.1" in report and "MPa" in report
    # nothing half-written is left behind
    assert not list(res.rglob(".*.part-*"))


def test_premise_study_compares_compression_with_tension(quick):
    import json

    res = quick / "results"
    rows = list(csv.DictReader(open(res / "tables" / "premise.csv")))
    assert [float(r["gamma"]) for r in rows] == [1.3, 1.45]
    for r in rows:
        assert float(r["ucs"]) > float(r["uts"]) > 1e5  # compression is the stronger test (SI: Pa)
        assert float(r["ratio"]) == pytest.approx(float(r["ucs"]) / float(r["uts"]), rel=1e-9)
    ans = json.loads((res / "premise" / "summary.json").read_text())
    assert ans["references"]["ec2_fctm"]["ratio"] == pytest.approx(7.98, abs=0.01)
    assert "UCS/UTS" in (res / "premise" / "report.md").read_text()
    assert (res / "figures" / "premise_ratio.png").stat().st_size > 5000


def test_confinement_study_fits_mohr_coulomb_and_zero_pressure_is_the_uniaxial_run(quick):
    """Part of `all` (and `snakemake confinement`): three pressures on the quick box, one seed."""
    import json

    from jcfpm.io import read_run

    res = quick / "results"
    rows = list(csv.DictReader(open(res / "tables" / "confinement.csv")))
    assert [float(r["sigma3"]) for r in rows] == [0.0, 1.0e6, 2.0e6]  # SI: Pa
    s1 = [float(r["sigma1"]) / 1e6 for r in rows]
    assert s1[1] > s1[0] + 1.0 and s1[2] > s1[1] + 1.0  # the peak rises by more than the pressure
    for r in rows[1:]:
        assert 0.0 < float(r["poisson_ratio"]) < 0.5
        # the section carries the pressure (measured 0.99); the interior volume of this tiny box does not
        assert float(r["lateral_section_ratio"]) == pytest.approx(1.0, abs=0.05)
    fit = json.loads((res / "confinement" / "summary.json").read_text())["fit"]
    assert 1.0 < fit["k"] < 20.0 and 0.0 < fit["phi_deg"] < 90.0 and fit["cohesion_mpa"] > 0
    assert fit["ucs_fit_mpa"] == pytest.approx(s1[0], rel=0.2)
    # p = 0 in the confined scene is the uniaxial test: the calibration run's peak, bit for bit
    uni = read_run(quick / "results/runs/calibration/base/seed~1.h5")["attrs"]
    zero = read_run(quick / "results/runs/confinement/confining_pressure~0/seed~1.h5")["attrs"]
    assert zero["scene"] == "confined" and zero["peak_stress"] == uni["peak_stress"]
    assert "Richart" in (res / "confinement" / "report.md").read_text()
    for f in ("confinement_envelope", "confinement_curves"):
        assert (res / "figures" / f"{f}.png").stat().st_size > 5000 and (res / "figures" / f"{f}.pdf").exists()


def test_poisson_study_maps_particle_nu_to_the_specimen(quick):
    """Part of `all` (and `snakemake poisson`): the poisson study's two runs and the calibration case."""
    import json

    res = quick / "results"
    rows = list(csv.DictReader(open(res / "tables" / "poisson.csv")))
    assert [float(r["particle_nu"]) for r in rows] == [0.15, 0.3]
    for r in rows:
        assert 0.0 < float(r["specimen_nu"]) < 0.5
        nu = float(r["particle_nu"])
        assert float(r["voigt_nu"]) == pytest.approx((1 - nu) / (4 + nu), rel=1e-9)  # CSV: 12 digits
    s = json.loads((res / "poisson" / "summary.json").read_text())
    assert s["mapping"]["calibration"]["runs"] == 2 and _is_number(str(s["mapping"]["slope"]))
    assert "dilatancy" in (res / "poisson" / "report.md").read_text()
    for f in ("poisson_nu", "poisson_volumetric"):
        assert (res / "figures" / f"{f}.png").stat().st_size > 5000


def test_stability_outputs_exist_and_the_diverged_cell_is_recorded(quick):
    res = quick / "results"
    rows = list(csv.DictReader(open(res / "stability" / "summary.csv")))
    knobs = {r["knob"] for r in rows}
    assert {"dt_safety", "strain_rate", "damping", "verlet_margin", "radius", "map_gamma", "map_fuzz"} <= knobs
    cell = [r for r in rows if r["knob"] == "map_gamma" and r["dt_safety"] == "1.6"]
    assert len(cell) == 2 and all(r["status"].startswith("diverged at step ") for r in cell), cell
    ok = [r for r in rows if r["knob"] == "map_gamma" and r["dt_safety"] == "0.8"]
    assert ok and all(r["status"] == "max_strain" for r in ok)
    dflt = [r for r in rows if r["knob"] == "dt_safety" and r["default"] == "True"]
    assert dflt[0]["path"] == "results/runs/calibration/base/seed~1.h5" and _is_number(dflt[0]["ucs_err"])
    hexa = [r for r in rows if r["knob"] == "map_method" and r["method"] == "hexagonal"]
    rand = [r for r in rows if r["knob"] == "map_method" and r["method"] == "random"]
    # the lattice has more bonds per sphere than the random packing (on this small box 12.4 against 10-11)
    assert len(hexa) == 3 and float(hexa[0]["coordination"]) > float(rand[0]["coordination"]) + 1
    for name in ("stability_pareto", "stability_map_gamma", "stability_map_fuzz", "stability_map_method"):
        png = res / "figures" / f"{name}.png"
        assert png.stat().st_size > 5000 and png.with_suffix(".pdf").exists()
    report = (res / "stability" / "report.md").read_text()
    assert "Safe region" in report and "Quasi-static" in report and "1.6 (step" in report
    assert "Seed check" in report  # dt_safety 1.2 and its reference re-run on seed 2
    assert any(r["kind"] == "seed_check" and r["seed"] == "2" and r["value"] == "1.2" for r in rows)


def test_summary_is_readable_with_the_documented_helper(quick):
    from jcfpm.reporting.results import load_curve, load_runs

    df = load_runs(quick / "results" / "summary.h5")
    assert set(df.study) == {"calibration", "size", "gamma", "cohesion", "packing", "fuzz", "premise", "young",
                             "poisson", "friction", "shape", "grading", "confinement"}
    # the shape study: each sphere of the base packing replaced by a dimer of its volume (twice the members)
    shape = df[df.study == "shape"].set_index("clump")
    assert shape.loc["dimer", "n_particles"] == 2 * shape.loc["none", "n_particles"]
    grading = df[df.study == "grading"].set_index("grading")
    assert grading.loc["fuller_quick", "n_particles"] != grading.loc["none", "n_particles"]
    # the E, nu and phi studies: their default variant is the calibration run, shared (one file)
    young = df[df.study == "young"].set_index("young")
    assert young.loc[17e9, "file"] == df[(df.study == "calibration") & (df.seed == 1)].file.iloc[0]
    assert young.loc[10e9, "young_modulus"] < young.loc[17e9, "young_modulus"]  # a softer particle, a softer specimen
    comp = df[df.scene == "uniaxial"]
    assert (comp.ucs > 0).all() and (df.status == "ok").sum() >= len(df) // 2
    tens = df[df.scene == "tension"]
    assert len(tens) == 2 and (tens.uts > 0).all() and (tens.peak_stress == tens.uts).all() and tens.ucs.isna().all()
    curve, attrs = load_curve(quick / "results" / "summary.h5", df.run.iloc[0])
    assert {"strain", "stress", "broken_tensile"} <= set(curve.columns) and attrs["ucs"] == df.ucs.iloc[0]
    with h5py.File(quick / "results" / "summary.h5") as f:
        assert f.attrs["kind"] == "jcfpm-summary"


def test_rerun_does_nothing_and_a_changed_variant_reruns_alone(quick):
    r = _snakemake(quick, "-n")
    assert r.returncode == 0 and "Nothing to be done" in (r.stdout + r.stderr)
    cfg = quick / "config" / "quick.yaml"
    text = cfg.read_text()
    cfg.write_text(text.replace("vary: {cohesion: [7.0e+6, 9.0e+6]}", "vary: {cohesion: [6.0e+6, 9.0e+6]}"))
    try:
        r = _snakemake(quick, "-n")
        out = r.stdout + r.stderr
        assert r.returncode == 0, out[-2000:]
        jobs = _job_counts(out)
        assert jobs.get("simulate") == 1 and jobs.get("pack", 0) == 0, jobs
        assert "cohesion~6e+06" in out
        assert {"aggregate", "figures", "report"} <= set(jobs)
    finally:
        cfg.write_text(text)


def _read_table(path):
    from jcfpm.reporting.tables import read_table

    return read_table(path)


def _every_csv_is_si_with_its_units(res):
    """Every CSV under ``res`` reads back with pandas and read_table, has its CSVW sidecar with a unit for
    every numeric column (and the key for every column), and no unit suffix left in its header."""
    import json

    import pandas as pd

    from jcfpm.reporting.tables import UNIT_KEY, sidecar_path, unit_suffix

    csvs = sorted(res.rglob("*.csv"))
    assert csvs
    for f in csvs:
        header = list(pd.read_csv(f).columns)
        cols = json.loads(sidecar_path(f).read_text())["tableSchema"]["columns"]
        assert [c["name"] for c in cols] == header, f
        for c in cols:
            base = c["datatype"]["base"] if isinstance(c["datatype"], dict) else c["datatype"]
            assert UNIT_KEY in c and (c[UNIT_KEY] is not None) == (base in ("number", "integer")), (f, c)
        left = [h for h in header if (u := unit_suffix(h)) is not None and u[5]]
        assert not left, (f, left)
        assert set(_read_table(f).attrs["units"]) == set(header), f
    return csvs


def _is_number(v):
    try:
        float(v)
        return True
    except ValueError:
        return False


def _job_counts(text):
    counts, on = {}, False
    for line in text.splitlines():
        if line.startswith("job ") and "count" in line:
            on = True
            continue
        if on:
            parts = line.split()
            if len(parts) == 2 and parts[1].isdigit():
                counts[parts[0]] = int(parts[1])
            elif parts and parts[0] == "total":
                break
    return counts


def test_calibrate_target_writes_summary_table_and_figures(quick):
    """`snakemake calibrate` on the quick profile: every case converges to its targets, and the
    summary, config fragment, table and figures (calibration fit, non-uniqueness, Fig. 5.8) exist."""
    import json

    r = _snakemake(quick, "calibrate")
    assert r.returncode == 0, r.stderr[-4000:]
    res = quick / "results"
    s = json.loads((res / "calibration" / "summary.json").read_text())
    assert s["converged"] and abs(s["error_pct"]["ucs"]) <= 2.0 and s["runs"] >= 2
    assert set(s["cases"]) == {"experiment", "cohesion~6e+06", "radius~0.0008"}
    assert s["cases"]["cohesion~6e+06"]["parameters"]["cohesion"] != s["parameters"]["cohesion"]
    rows = list(csv.DictReader(open(res / "tables" / "calibration.csv")))
    assert [r["case"] for r in rows] == ["experiment", "cohesion~6e+06", "radius~0.0008"]
    assert all(r["converged"] == "True" for r in rows)
    assert float(rows[0]["ucs"]) == pytest.approx(s["ucs_mean"], rel=1e-9)  # SI: Pa
    _every_csv_is_si_with_its_units(res)  # curves.csv of every case included
    assert "params:" in (res / "calibration" / "calibrated.yaml").read_text()
    for f in ("calibration_fit", "calibration_nonunique", "fig_5_8"):
        assert (res / "figures" / f"{f}.png").stat().st_size > 5000


def test_sensitivity_target_writes_morris_indices_for_six_parameters(quick):
    """`snakemake sensitivity` on the quick profile: 2 Morris trajectories over six parameters, each point
    run in compression and tension (28 tiny runs through the simulate rule); one row per parameter and output."""
    import json

    r = _snakemake(quick, "sensitivity")
    assert r.returncode == 0, r.stderr[-4000:]
    res = quick / "results" / "sensitivity"
    rows = list(csv.DictReader(open(res / "indices.csv")))
    params = {"young", "poisson", "tensile_strength", "cohesion", "friction_deg", "gamma"}
    outputs = {"ucs", "young_modulus", "strain_at_peak", "poisson_ratio", "uts"}
    assert {(x["output"], x["parameter"]) for x in rows} == {(o, p) for o in outputs for p in params}
    assert all(_is_number(x["mu_star"]) and _is_number(x["sigma"]) and _is_number(x["mu_star_conf"]) for x in rows)
    assert {x["unit"] for x in rows} == {"Pa", "1"} and _read_table(res / "indices.csv").attrs["units"]["mu_star"] == "{unit}"
    _every_csv_is_si_with_its_units(res)
    uts = {x["parameter"]: float(x["mu_star"]) for x in rows if x["output"] == "uts"}
    assert max(uts, key=uts.get) == "tensile_strength"  # a bond's tensile strength sets the specimen's
    assert uts["cohesion"] < 0.05 * uts["tensile_strength"]  # cohesion acts in shear only
    s = json.loads((res / "summary.json").read_text())
    assert s["runs"] == 28 and s["points"] == 14
    assert "Which parameter sets which property" in (res / "report.md").read_text()
    png = quick / "results" / "figures" / "sensitivity_morris.png"
    assert png.stat().st_size > 5000 and png.with_suffix(".pdf").exists()


def _own_packing_config(wd, packing):
    """A config of one study on its own packing (``packing``: the study's packing section), standing alone."""
    import yaml

    from conftest import ROOT

    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    cfg = {"params": {"max_strain": 0.003}, "seeds": 1, "studies": {"own": {"packing": packing}}}
    if "base" in schema["properties"]:
        cfg["base"] = "none"  # this file is the whole configuration
    (wd / "config" / "own.yaml").write_text(yaml.safe_dump(cfg))
    return "config/own.yaml"


def test_a_study_of_its_own_text_packing_runs_it_with_its_specimen(tmp_path):
    """`packing: {file: PACK.txt, shape: cylinder}`: the run reads the user's file (no pack job) and its
    simulate job gets the specimen; a dry run, then the run itself (a few seconds)."""
    pytest.importorskip("snakemake")
    from conftest import REFERENCE

    wd = copy_workflow(tmp_path)
    pack = REFERENCE / "pack_small_r1.0mm.txt"
    cfg = _own_packing_config(wd, {"file": str(pack), "shape": "cylinder"})
    run = "results/runs/own/base/seed~1.h5"
    r = _snakemake(wd, "-n", run, configfile=cfg)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-3000:]
    jobs = _job_counts(out)
    assert jobs.get("simulate") == 1 and "pack" not in jobs, jobs
    assert str(pack) in out  # the user's file is the run's input
    r = _snakemake(wd, run, configfile=cfg)
    assert r.returncode == 0, (r.stdout + r.stderr)[-3000:]
    with h5py.File(wd / run) as f:
        assert f.attrs["status"] == "ok" and f.attrs["packing_shape"] == "cylinder"
        assert f.attrs["stress_area_method"].endswith("shape from --shape, D from the sphere extent")
    # the same run as jcfpm simulate --shape cylinder gives
    from jcfpm.api import simulate

    at = simulate(pack, {"max_strain": 0.003, "threads": 1}, tmp_path / "cli.h5", checkpoint_every_s=0,
                  log=lambda *a: None, specimen={"shape": "cylinder"})
    with h5py.File(wd / run) as f:
        assert f.attrs["ucs"] == at["ucs"] and f.attrs["stress_area"] == at["stress_area"]


def test_a_study_of_a_folder_of_packings_runs_one_seed_per_file(tmp_path):
    pytest.importorskip("snakemake")
    from conftest import REFERENCE

    wd = copy_workflow(tmp_path)
    folder = wd / "mine"
    folder.mkdir()
    for name in ("b.txt", "a.txt", "README.md"):
        (folder / name).write_text((REFERENCE / "pack_small_r1.0mm.txt").read_text())
    cfg = _own_packing_config(wd, {"folder": "mine", "shape": "cylinder", "diameter": 0.02, "height": 0.04})
    r = _snakemake(wd, "-n", "-p", "results/runs/own/base/seed~1.h5", "results/runs/own/base/seed~2.h5",
                   configfile=cfg)
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-3000:]
    assert _job_counts(out).get("simulate") == 2 and "mine/a.txt" in out and "mine/b.txt" in out
    r = _snakemake(wd, "-n", "results/runs/own/base/seed~3.h5", configfile=cfg)  # two files: two seeds
    assert r.returncode != 0
