"""The confinement slope per group (jcfpm.studies.slopes) on made-up runs, and which studies are slope studies."""
import copy
import math
from pathlib import Path

import pandas as pd
import pytest
import yaml

from jcfpm.studies.slopes import group_table, outputs, slope_studies

ROOT = Path(__file__).resolve().parents[2]


def _runs():
    rows = []
    for shape, k, ucs in (("none", 6.0, 13e6), ("dimer", 4.0, 20e6)):
        for s3 in (0.0, 2e6, 4e6):
            rows.append(dict(clump=shape, sigma3=s3, seed=1, sigma1=k * s3 + ucs, status="ok", file=f"{shape}{s3}"))
    # a run that stopped before its peak (max_strain): a lower bound, not in the fit nor in the means
    rows.append(dict(clump="dimer", sigma3=4e6, seed=2, sigma1=1e6, status="max_strain", file="unfinished"))
    return pd.DataFrame(rows)


def test_each_group_gets_its_own_slope_intercept_and_means():
    t = group_table(_runs(), ["clump"]).set_index("clump")
    assert list(t.index) == ["none", "dimer"]  # the config's order, not sorted
    assert t.loc["none", "k"] == pytest.approx(6.0) and t.loc["dimer", "k"] == pytest.approx(4.0)
    assert t.loc["dimer", "ucs_fit_mpa"] == pytest.approx(20.0)
    assert t.loc["dimer", "chord_slope"] == pytest.approx(4.0)
    assert t.loc["dimer", "sigma1_at_4_mpa"] == pytest.approx(36.0)  # the unfinished run is not in the mean
    assert t.loc["dimer", "runs"] == 3 and t.loc["dimer", "runs_total"] == 4
    assert t.loc["none", "k_over_richart"] == pytest.approx(6.0 / 4.1)


def test_a_group_with_one_pressure_past_its_peak_has_no_slope():
    df = _runs()
    df.loc[(df.clump == "none") & (df.sigma3 > 0), "status"] = "max_strain"
    t = group_table(df, ["clump"]).set_index("clump")
    assert math.isnan(t.loc["none", "k"]) and math.isnan(t.loc["none", "chord_slope"])
    assert t.loc["dimer", "k"] == pytest.approx(4.0)


def test_the_shape_and_grading_confinement_studies_are_slope_studies_and_confinement_is_not():
    cfg = yaml.safe_load(open(ROOT / "config" / "config.yaml"))
    assert slope_studies(cfg) == {"shape_confinement": ["clump"], "grading_confinement": ["grading"]}
    assert outputs(cfg)["shape_confinement_table"] == "results/tables/shape_confinement_k.csv"
    # a study of the uniaxial scene that varies the pressure is not one (the pressure does nothing there)
    other = copy.deepcopy(cfg)
    other["studies"]["shape_confinement"]["params"]["scene"] = "uniaxial"
    assert "shape_confinement" not in slope_studies(other)
    # one pressure: nothing to fit
    other["studies"]["grading_confinement"]["vary"]["confining_pressure"] = [2e6]
    assert slope_studies(other) == {}
