"""The size study against resolution (jcfpm.reporting.convergence) on made-up runs."""
import math

import numpy as np
import pandas as pd
import pytest

from jcfpm.reporting.convergence import convergence, pooled_std, read_size_table, size_table

AREA = math.pi * 0.05 ** 2 / 4  # the 50 mm cylinder's stress area [m^2]


def _runs(ucs_of_h, noise=(-0.3e6, 0.0, 0.3e6), radii=(0.25e-3, 0.5e-3, 0.75e-3, 1.0e-3, 1.25e-3), one_seed=0.25e-3):
    rows = []
    for r in radii:
        h = 2 * r / 0.05  # d/D
        for seed, dn in enumerate(noise[:1] if r == one_seed else noise, 1):
            ucs = ucs_of_h(h) + (0 if r == one_seed else dn)
            rows.append(dict(study="size", radius=r, seed=seed, status="ok", ucs=ucs,
                             strain_at_peak=2e-3, young_modulus=11e9, n_particles=int(1e4 * (1.25e-3 / r) ** 3),
                             stress_area=AREA))
    rows.append(dict(rows[-1], seed=9, status="max_strain", ucs=1.0))  # no failure: left out
    return pd.DataFrame(rows)


def test_the_table_has_one_row_per_radius_finest_first_with_resolution():
    t = size_table(_runs(lambda h: 16e6 - 60e6 * h))
    assert list(t.radius_mm) == [0.25, 0.5, 0.75, 1.0, 1.25]
    assert list(t.seeds) == [1, 3, 3, 3, 3]  # the run without failure is not counted
    assert t.resolution.iloc[0] == pytest.approx(100.0) and t.resolution.iloc[-1] == pytest.approx(20.0)
    assert math.isnan(t.ucs_mpa_std.iloc[0]) and t.ucs_mpa_std.iloc[1] == pytest.approx(0.3)
    assert pooled_std(t) == pytest.approx(0.3)


def test_a_trend_that_keeps_rising_is_still_changing_and_extrapolates_to_its_limit():
    c = convergence(size_table(_runs(lambda h: 16e6 - 150e6 * h)))  # 1.5 MPa per step of d/D of 0.01
    assert c["finest_mm"] == 0.25 and c["change_mpa"] == pytest.approx(1.5)
    assert c["scatter_mpa"] == pytest.approx(0.3 * math.sqrt(1 + 1 / 3))
    assert c["levels_off"] is False and "is still changing at D/d 100" in c["text"]
    assert c["ucs_inf_mpa"] == pytest.approx(16.0, abs=0.2) and c["p"] == pytest.approx(1.0, abs=0.15)


def test_a_trend_that_has_flattened_levels_off():
    c = convergence(size_table(_runs(lambda h: 15e6 - 2e12 * h ** 4)))  # flat below D/d 40
    assert c["levels_off"] is True and "levels off" in c["text"]
    assert abs(c["change_mpa"]) < 2 * c["scatter_mpa"]


def test_without_a_radius_of_two_seeds_the_claim_cannot_be_judged():
    df = _runs(lambda h: 16e6 - 60e6 * h, noise=(0.0,))
    c = convergence(size_table(df))
    assert c["levels_off"] is None and "cannot be judged" in c["text"] and c["ucs_inf_mpa"] is None
    assert convergence(size_table(df[df.radius == 1e-3]))["levels_off"] is None  # one radius
    assert np.isnan(pooled_std(size_table(df)))


def test_the_size_study_adds_its_convergence_table_to_the_workflow_outputs():
    from jcfpm.reporting.study_report import table_files

    assert "results/tables/size_convergence.csv" in table_files(s for s in ("calibration", "size"))  # a generator
    assert "results/tables/size_convergence.csv" not in table_files(["calibration", "gamma"])


def test_the_written_table_reads_back_in_its_own_units(tmp_path):
    """size_convergence.csv is SI (radius [m], UCS [Pa]); read_size_table gives size_table's rows again."""
    from jcfpm.reporting.study_report import CSV_UNITS
    from jcfpm.reporting.tables import write_table

    t = size_table(_runs(lambda h: 16e6 - 60e6 * h))
    write_table(t, tmp_path / "size_convergence.csv", **CSV_UNITS["size_convergence"])
    back = read_size_table(tmp_path / "size_convergence.csv")
    pd.testing.assert_frame_equal(back, t[back.columns], check_dtype=False, rtol=1e-11)
    assert convergence(back)["text"] == convergence(t)["text"]


def test_the_convergence_figure_is_written_with_its_pdf(tmp_path):
    from jcfpm.reporting.convergence import plot_convergence

    png = plot_convergence(size_table(_runs(lambda h: 16e6 - 60e6 * h)), tmp_path / "fig_size_convergence.png")
    assert png.stat().st_size > 5000 and png.with_suffix(".pdf").exists()
