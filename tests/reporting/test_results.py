"""The study tables of a configuration whose studies use only the user's own packing files
(no `pack` job, so no packing table rows)."""
import numpy as np
import pandas as pd

from jcfpm.params import validate_params
from jcfpm.reporting.results import PACKING_COLUMNS, packing_rows
from jcfpm.reporting.study_report import make_tables
from jcfpm.reporting.tables import read_table


def test_no_generated_packing_gives_empty_packing_tables_and_the_study_table(tmp_path):
    packs = packing_rows([])
    assert list(packs.columns) == list(PACKING_COLUMNS) and packs.empty
    df = pd.DataFrame(dict(study=["mine"] * 2, variant=["gamma~1.45"] * 2, seed=[1, 2], ucs=[30e6, 32e6],
                           peak_stress=[30e6, 32e6], strain_at_peak=[0.002, 0.0022], young_modulus=[28e9, 29e9],
                           n_bonds_initial=[100, 110], coordination=[11.0, 11.5], broken_tensile=[50, 60],
                           broken_shear=[1, 2], n_particles=[20, 21], wall_time_s=[1.0, 1.0],
                           status=["ok", "ok"], scene=["uniaxial"] * 2))
    tables = make_tables(df, packs, validate_params({}), tmp_path)
    assert tables["table_4_2"].empty and tables["table_5_2"].empty
    mine = pd.read_csv(tmp_path / "study_mine.csv")  # the CSV in SI, the variant's factor as a column
    assert np.isclose(mine.ucs.iloc[0], 31.0e6) and mine.n_seeds.iloc[0] == 2 and mine.gamma.iloc[0] == 1.45
    assert np.isclose(mine.young_modulus.iloc[0], 28.5e9)  # the specimen's modulus, not the particles' E
    assert "young_modulus_std" in mine.columns and "young" not in mine.columns and "young_std" not in mine.columns
    for name in ("table_4_2", "table_4_5", "table_5_1", "table_5_2"):  # no rows: the header, readable
        empty = read_table(tmp_path / f"{name}.csv")
        assert empty.empty and len(empty.columns) and set(empty.attrs["units"]) == set(empty.columns)
    assert "radius" in pd.read_csv(tmp_path / "table_4_2.csv").columns
    assert "(no data)" in (tmp_path / "summary.md").read_text()
