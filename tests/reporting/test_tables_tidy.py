"""The CSV tables are the machine copy (jcfpm.reporting.tables.write_table / read_table): SI units,
one column per factor of the variant, the units of every column in a CSVW sidecar, a header even
without rows; the Markdown keeps the readable units."""
import json
import math

import numpy as np
import pandas as pd
import pytest

from jcfpm.reporting.tables import UNIT_KEY, read_table, sidecar_path, unit_suffix, write_table


def _sidecar(csv):
    return json.loads(sidecar_path(csv).read_text())


def _units(csv):
    return {c["name"]: c[UNIT_KEY] for c in _sidecar(csv)["tableSchema"]["columns"]}


def test_unit_suffixes_are_converted_to_si_and_renamed(tmp_path):
    df = pd.DataFrame(dict(radius_mm=[1.25], ucs_mpa=[12.95], ucs_mpa_std=[0.67], sigma1_min_mpa=[20.0],
                           young_gpa=[17.0], cohesion_kpa=[9000.0], solid_fraction_pct=[48.9],
                           diff_solid_fraction_pp=[0.8], kn_mn_per_m=[21.25], wall_time_s=[12.5],
                           friction_deg=[34.25], particle_steps_per_s=[1.5e6], strain_at_peak=[0.0021],
                           strain_at_peak_std=[5e-5], n_seeds=[3]))
    md = write_table(df, tmp_path / "t.csv", "T")
    out = pd.read_csv(tmp_path / "t.csv")
    assert list(out.columns) == ["radius", "ucs", "ucs_std", "sigma1_min", "young", "cohesion", "solid_fraction",
                                 "diff_solid_fraction", "kn", "wall_time_s", "friction_deg", "particle_steps_per_s",
                                 "strain_at_peak", "strain_at_peak_std", "n_seeds"]
    r = out.iloc[0]
    for name, value in (("radius", 1.25e-3), ("ucs", 12.95e6), ("ucs_std", 0.67e6), ("sigma1_min", 20e6),
                        ("young", 17e9), ("cohesion", 9e6), ("solid_fraction", 0.489), ("diff_solid_fraction", 0.008),
                        ("kn", 21.25e6), ("wall_time_s", 12.5), ("friction_deg", 34.25), ("n_seeds", 3)):
        assert r[name] == pytest.approx(value, rel=1e-12), name
    assert _units(tmp_path / "t.csv") == {
        "radius": "m", "ucs": "Pa", "ucs_std": "Pa", "sigma1_min": "Pa", "young": "Pa", "cohesion": "Pa",
        "solid_fraction": "1", "diff_solid_fraction": "1", "kn": "N m-1", "wall_time_s": "s", "friction_deg": "degree",
        "particle_steps_per_s": "s-1", "strain_at_peak": "1", "strain_at_peak_std": "1", "n_seeds": "1"}
    assert not any(c.endswith(("_mpa", "_gpa", "_kpa", "_mm", "_pct", "_pp")) for c in out.columns)
    # the Markdown keeps the readable units and the names that say them
    assert "| radius_mm | ucs_mpa |" in md and "| 1.25 | 12.95 |" in md and md.startswith("### T")


def test_a_statistic_after_or_before_the_unit_gives_the_same_column():
    assert unit_suffix("ucs_mpa_std")[:2] == unit_suffix("ucs_std_mpa")[:2] == ("ucs", "std")
    assert unit_suffix("solid_fraction_min_pct")[:4] == ("solid_fraction", "min", 1e-2, "1")
    assert unit_suffix("status") is None and unit_suffix("mm") is None and unit_suffix("ratio_std") is None


def test_variant_factors_are_columns_numeric_where_numeric(tmp_path):
    df = pd.DataFrame(dict(variant=["method~random/radius~0.001", "method~hexagonal/radius~0.00125", "base"],
                           ucs_mpa=[13.0, 29.4, 12.0]))
    write_table(df, tmp_path / "s.csv")
    out = pd.read_csv(tmp_path / "s.csv")
    assert list(out.columns) == ["variant", "method", "radius", "ucs"]
    assert out.radius.dtype == float and out.radius.tolist()[:2] == [0.001, 0.00125] and math.isnan(out.radius[2])
    assert out.method.tolist()[:2] == ["random", "hexagonal"] and out.variant[2] == "base"
    assert _units(tmp_path / "s.csv") == {"variant": None, "method": None, "radius": "m", "ucs": "Pa"}
    # a factor the table already has (here converted from a suffix) is not added twice
    write_table(pd.DataFrame(dict(variant=["radius~0.001/gamma~1.3"], radius_mm=[1.0], gamma=[1.3])), tmp_path / "d.csv")
    assert list(pd.read_csv(tmp_path / "d.csv").columns) == ["variant", "radius", "gamma"]


def test_the_sidecar_is_csvw_and_names_a_unit_for_every_column(tmp_path):
    df = pd.DataFrame(dict(variant=["gamma~1.3", "gamma~1.45"], ucs_mpa=[8.8, 12.9], status=["ok", "max_strain"],
                           converged=[True, False], n_seeds=[3, 2]))
    write_table(df, tmp_path / "study_gamma.csv", "Study 'gamma'")
    meta = _sidecar(tmp_path / "study_gamma.csv")
    assert sidecar_path(tmp_path / "study_gamma.csv").name == "study_gamma.csv-metadata.json"
    assert meta["@context"] == "http://www.w3.org/ns/csvw" and meta["url"] == "study_gamma.csv"
    assert meta["dc:title"] == "Study 'gamma'"
    cols = meta["tableSchema"]["columns"]
    header = list(pd.read_csv(tmp_path / "study_gamma.csv").columns)
    assert [c["name"] for c in cols] == [c["titles"] for c in cols] == header
    for c in cols:
        assert UNIT_KEY in c and c["dc:description"], c
        base = c["datatype"]["base"] if isinstance(c["datatype"], dict) else c["datatype"]
        assert base in ("number", "integer", "string", "boolean")
        assert (c[UNIT_KEY] is not None) == (base in ("number", "integer")), c
    back = read_table(tmp_path / "study_gamma.csv")
    assert back.attrs["units"] == {"variant": None, "gamma": "1", "ucs": "Pa", "status": None, "converged": None,
                                   "n_seeds": "1"}
    assert back.ucs.tolist() == [8.8e6, 12.9e6] and back.converged.tolist() == [True, False]
    assert back.gamma.dtype == float and back.attrs["title"] == "Study 'gamma'"


def test_an_empty_table_is_written_with_its_header_and_reads_back(tmp_path):
    df = pd.DataFrame(columns=["radius_mm", "n_particles", "solid_fraction_pct", "method"])
    md = write_table(df, tmp_path / "e.csv")
    assert (tmp_path / "e.csv").stat().st_size > 0
    back = pd.read_csv(tmp_path / "e.csv")
    assert back.empty and list(back.columns) == ["radius", "n_particles", "solid_fraction", "method"]
    tidy = read_table(tmp_path / "e.csv")
    assert tidy.empty and tidy.attrs["units"] == {"radius": "m", "n_particles": "1", "solid_fraction": "1",
                                                  "method": None}
    assert "radius_mm" in md
    with pytest.raises(ValueError, match="none.csv.*without columns"):
        write_table(pd.DataFrame(), tmp_path / "none.csv")
    assert not (tmp_path / "none.csv").exists() and not sidecar_path(tmp_path / "none.csv").exists()


def test_a_numeric_column_of_unknown_units_raises_naming_it(tmp_path):
    df = pd.DataFrame(dict(variant=["gamma~1.3"], ucs_mpa=[8.8], mystery=[1.0]))
    with pytest.raises(ValueError, match="'mystery'"):
        write_table(df, tmp_path / "u.csv")
    assert not (tmp_path / "u.csv").exists()  # nothing half-written
    with pytest.raises(ValueError, match="factor 'wobble'"):
        write_table(pd.DataFrame(dict(variant=["wobble~2"], ucs_mpa=[1.0])), tmp_path / "u.csv")
    with pytest.raises(ValueError, match="'label_mpa' is string"):
        write_table(pd.DataFrame(dict(label_mpa=["a"])), tmp_path / "u.csv")
    # the caller states it: then it is written, with that unit
    write_table(df, tmp_path / "u.csv", units={"mystery": ("kg m-3", "a density")})
    assert _units(tmp_path / "u.csv")["mystery"] == "kg m-3"
    assert read_table(tmp_path / "u.csv").attrs["descriptions"]["mystery"] == "a density"


def test_a_unit_per_row_names_its_text_column(tmp_path):
    df = pd.DataFrame(dict(quantity=["ucs", "strain_at_peak"], unit=["Pa", "1"], value=[13e6, 0.002]))
    write_table(df, tmp_path / "q.csv", units={"value": "{unit}"})
    assert read_table(tmp_path / "q.csv").attrs["units"]["value"] == "{unit}"
    with pytest.raises(ValueError, match="names no text column"):
        write_table(df, tmp_path / "q.csv", units={"value": "{nope}"})


def test_names_rename_a_column_before_the_unit_rule(tmp_path):
    df = pd.DataFrame(dict(radius_mm=[1.0], random_pct=[49.0]))
    md = write_table(df, tmp_path / "r.csv", names={"random_pct": "solid_fraction_random_pct"})
    assert list(pd.read_csv(tmp_path / "r.csv").columns) == ["radius", "solid_fraction_random"] and "random_pct" in md
    with pytest.raises(ValueError, match="both be written as 'radius'"):
        write_table(pd.DataFrame(dict(radius_mm=[1.0], radius=[1e-3])), tmp_path / "r.csv")


def test_read_table_refuses_a_csv_without_its_sidecar(tmp_path):
    pd.DataFrame(dict(a=[1])).to_csv(tmp_path / "bare.csv", index=False)
    with pytest.raises(ValueError, match="bare.csv-metadata.json is missing"):
        read_table(tmp_path / "bare.csv")


# ----------------------------------------------------------------------------- the package's writers
def test_the_study_reports_write_si_tables_with_sidecars(tmp_path, monkeypatch):
    """premise, poisson and splitting reports on made-up runs (no run files): every column has its unit."""
    from jcfpm.studies import poisson, premise, splitting

    runs = [dict(scene=s, gamma=g, seed=k, peak_stress=(10e6 if s == "uniaxial" else 1.2e6) * g, strain_at_peak=0.002,
                 coordination=10.0 + g, n_particles=500, status="ok", strain_rate=0.5, wall_time_s=3.0, file=f"{s}{g}{k}")
            for s in ("uniaxial", "tension") for g in (1.3, 1.45) for k in (1, 2)]
    monkeypatch.setattr(premise, "collect", lambda index: pd.DataFrame(runs))
    monkeypatch.setattr(premise, "plot", lambda *a: None)
    premise.premise_report([], tmp_path / "premise.csv", tmp_path / "p.md", tmp_path / "p.json", tmp_path / "a.png",
                           tmp_path / "b.png")
    t = read_table(tmp_path / "premise.csv")
    assert t.gamma.tolist() == [1.3, 1.45] and t.ucs.tolist() == pytest.approx([13e6, 14.5e6])
    assert t.attrs["units"]["ucs"] == "Pa" and t.attrs["units"]["ratio"] == "1"

    nu = [dict(study="poisson", particle_nu=v, seed=k, specimen_nu=0.1 + v / 2, specimen_nu_full=0.1, dilatancy_stress=9e6,
               dilatancy_fraction=0.9 if k == 1 else np.nan, ucs=12e6, young_modulus=10e9, strain_at_peak=0.002,
               status="ok", wall_time_s=2.0, file=f"n{v}{k}") for v in (0.15, 0.3) for k in (1, 2)]
    monkeypatch.setattr(poisson, "collect", lambda index: pd.DataFrame(nu))
    monkeypatch.setattr(poisson, "plot", lambda *a: None)
    poisson.poisson_report([], tmp_path / "poisson.csv", tmp_path / "n.md", tmp_path / "n.json", tmp_path / "a.png",
                           tmp_path / "b.png")
    t = read_table(tmp_path / "poisson.csv")
    assert t.particle_nu.tolist() == [0.15, 0.3] and t.ucs.tolist() == [12e6, 12e6] and t.young_modulus[0] == 10e9

    sp = [dict(study="x", scene=s, seed=k, peak_stress=p, strain_at_peak=0.001, bearing_width=0.08, status="ok",
               wall_time_s=1.0, file=f"{s}{k}") for s, p in (("brazilian", 1.5e6), ("tension", 1.3e6), ("uniaxial", 13e6))
          for k in (1, 2)]
    monkeypatch.setattr(splitting, "collect", lambda index: pd.DataFrame(sp))
    monkeypatch.setattr(splitting, "plot", lambda *a: None)
    splitting.splitting_report([], tmp_path / "splitting.csv", tmp_path / "s.md", tmp_path / "s.json", tmp_path / "s.png")
    t = read_table(tmp_path / "splitting.csv")
    assert t.f_sp.tolist() == [1.5e6, 1.5e6] and t.attrs["units"]["f_sp_over_uts"] == "1"
    for name in ("premise", "poisson", "splitting"):
        header = pd.read_csv(tmp_path / f"{name}.csv").columns
        assert set(_units(tmp_path / f"{name}.csv")) == set(header)
        assert not any(c.endswith(("_mpa", "_gpa", "_pct", "_mm")) for c in header), name


def test_the_packing_tables_and_the_calibration_curve_are_tables_too(tmp_path):
    from jcfpm.errors import InputError
    from jcfpm.studies.calibrate.curves import read_curve_csv
    from jcfpm.studies.calibrate.report import CURVE_UNITS
    from jcfpm.studies.packings import RANDOM_COLUMNS, write_csv

    rows = [dict(radius_mm=1.25, method="random", fuzz=0.0, seed=1, n=11739, solid_fraction_pct=49.6, time_s=3.2,
                 **{"coordination_g1.45": 11.6}, thesis_n=11582, thesis_pct=48.9, yade_n=None, yade_pct=None,
                 n_diff_pct=1.36, pct_diff_pp=0.7)]
    write_csv(rows, tmp_path / "table_4_2_random.csv")
    t = read_table(tmp_path / "table_4_2_random.csv")
    assert t.radius[0] == 1.25e-3 and t.solid_fraction[0] == pytest.approx(0.496)
    assert t.thesis_solid_fraction[0] == pytest.approx(0.489) and t.attrs["units"]["coordination_g1.45"] == "1"
    write_csv([], tmp_path / "empty.csv", [k for k, _ in RANDOM_COLUMNS])  # no radii: the header
    assert list(pd.read_csv(tmp_path / "empty.csv").columns)[:2] == ["radius", "n"]
    # the calibration's mean curve: a table whose sidecar states the units, a target curve as it is
    eps = np.linspace(0.0, 0.003, 20)
    sig = 13e6 * np.sin(np.pi * eps / 0.004)
    write_table(pd.DataFrame(dict(strain=eps, stress=sig)), tmp_path / "curves.csv", units=CURVE_UNITS)
    e, s = read_curve_csv(tmp_path / "curves.csv")
    assert e == pytest.approx(eps, rel=1e-11) and s == pytest.approx(sig, rel=1e-11)
    sidecar_path(tmp_path / "curves.csv").unlink()
    with pytest.raises(InputError, match="No unit is assumed"):  # without its units it is refused
        read_curve_csv(tmp_path / "curves.csv")
