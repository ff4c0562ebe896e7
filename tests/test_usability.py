"""What a new user meets: --version, python -m jcfpm, help with defaults, one-line errors for
bad files, 'did you mean' for names, an honest label when no failure was reached, the run
file's units / dimension scale / flags / relative packing path, load_run, and the notebook in
docs/ on the small Yade packing."""
import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from jcfpm import __version__, cli
from jcfpm.io import InputError, read_run

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    """The small Yade specimen to strain 0.0004: stops at max_strain before any failure."""
    d = tmp_path_factory.mktemp("usability")
    (d / "packs").mkdir()
    pack = d / "packs" / "pack.txt"
    pack.write_text((ROOT / "tests" / "data" / "yade" / "pack_small_r1.0mm.txt").read_text())
    (d / "runs").mkdir()
    out = d / "runs" / "run.h5"
    assert cli.main(["simulate", "--packing", str(pack), "--shape", "cylinder", "--param", "max_strain=0.0004",
                     "--param", "threads=1", "--out", str(out), "--quiet"]) == 0
    return out


def test_version_and_python_m():
    r = subprocess.run([sys.executable, "-m", "jcfpm", "--version"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == f"jcfpm {__version__}"
    r = subprocess.run([sys.executable, "-m", "jcfpm", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "simulate" in r.stdout and "``" not in r.stdout


@pytest.mark.parametrize("cmd", ["pack", "simulate", "inspect", "calibrate", "infer"])  # export-vtk: no option with a fixed default (tests/reporting/test_xdmf.py)
def test_every_subcommand_help_has_defaults_and_an_example(cmd, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main([cmd, "--help"])
    assert e.value.code == 0
    text = capsys.readouterr().out
    assert "examples:" in text and f"jcfpm {cmd} " in text.split("examples:")[1]
    assert "(default: " in " ".join(text.split())


def test_run_file_units_scale_flags_relative_packing_and_time(short_run):
    with h5py.File(short_run) as f:
        assert f.attrs["date_created"].endswith("+00:00")
        assert f.attrs["packing"] == os.path.join("..", "packs", "pack.txt")
        h = f["history"]
        assert h["stress"].attrs["units"] == "Pa" and h["time"].attrs["units"] == "s"
        assert h["strain"].attrs["units"] == "1" and "long_name" in h["stress"].attrs
        assert h["step"].is_scale
        for k in h:
            assert "units" in h[k].attrs, k
            if k != "step":
                assert h[k].dims[0][0] == h["step"], k
        fin = f["final"]
        for k in fin:
            assert "units" in fin[k].attrs, k
        assert list(fin["bond_mode"].attrs["flag_values"]) == [0, 1, 2]
        assert fin["bond_mode"].attrs["flag_meanings"] == "intact broken_in_tension broken_in_shear"
        for k in ("young", "cohesion", "density", "gamma", "ucs", "peak_stress", "dt", "strain_rate"):
            assert f.attrs[k + "_units"], k
        assert f.attrs["young_units"] == "Pa" and f.attrs["density_units"] == "kg m-3"
        assert f.attrs["friction_deg_units"] == "degree"


def test_load_run_gives_history_and_attributes(short_run):
    from jcfpm.reporting.results import load_run

    df = load_run(short_run)
    assert {"step", "time", "strain", "stress"} <= set(df.columns) and len(df) > 5
    assert df.attrs["status"] == "max_strain" and df.attrs["n_particles"] == 1272
    assert df.attrs["units"]["stress"] == "Pa" and df.attrs["units"]["young"] == "Pa"


def test_older_run_files_with_unit_attributes_still_read(short_run, tmp_path):
    old = tmp_path / "old.h5"
    old.write_bytes(short_run.read_bytes())
    with h5py.File(old, "a") as f:
        for d in f["history"].values():
            d.attrs["unit"] = d.attrs.pop("units")
        f.attrs["ucs_unit"] = f.attrs.pop("ucs_units")
    run = read_run(old)
    assert run["units"]["stress"] == "Pa" and run["units"]["ucs"] == "Pa"


def test_no_failure_reached_is_not_called_a_strength(short_run, capsys):
    assert cli.main(["inspect", str(short_run)]) == 0
    out = capsys.readouterr().out
    assert "no failure reached (max_strain): peak so far" in out and "UCS" not in out


def test_truncated_and_foreign_files_give_one_line(short_run, tmp_path, capsys):
    bad = tmp_path / "cut.h5"
    bad.write_bytes(short_run.read_bytes()[:5000])
    for argv in (["inspect", str(bad)], ["simulate", "--packing", str(bad), "--out", str(tmp_path / "r.h5")]):
        assert cli.main(argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "cut.h5" in err and "Traceback" not in err
    with pytest.raises(InputError, match="truncated"):
        read_run(bad)
    r = subprocess.run([sys.executable, "-m", "jcfpm", "inspect", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stderr.count("\n") == 1


def test_did_you_mean_for_study_and_calibration_names():
    from jcfpm.studies.calibrate import check_free, check_targets
    from jcfpm.studies.design import expand_studies

    cfg = {"studies": {"g": {"packing": {"method": "random", "radius": 1e-3}, "vary": {"gama": [1.3]}}}}
    with pytest.raises(InputError, match="did you mean 'gamma'"):
        expand_studies(cfg)
    cfg = {"studies": {"g": {"packing": {"methd": "random", "radius": 1e-3}}}}
    with pytest.raises(InputError, match="did you mean 'method'"):
        expand_studies(cfg)
    with pytest.raises(InputError, match="did you mean 'cohesion'"):
        check_free({"cohesio": None})
    with pytest.raises(InputError, match="did you mean 'ucs'"):
        check_targets({"uccs": 1e6})  # ("usc" is as close to uts as to ucs)


def test_notebook_loads_a_run_and_a_study_and_draws_figures(short_run, tmp_path, monkeypatch):
    """Every code cell of docs/load_results.ipynb, in order, on the short run and a summary made from it."""
    from jcfpm.reporting.results import collect, write_summary

    summary = tmp_path / "summary.h5"
    index = [{"study": "demo", "variant": "base", "seed": 1, "path": str(short_run),
              "packing": {"method": "yade", "radius": 1e-3, "fuzz": 0.0}, "params": {"max_strain": 0.0004}}]
    write_summary(summary, *collect(index))
    monkeypatch.setenv("JCFPM_NOTEBOOK_RUN", str(short_run))
    monkeypatch.setenv("JCFPM_NOTEBOOK_SUMMARY", str(summary))
    monkeypatch.setenv("JCFPM_NOTEBOOK_FIGURES", str(tmp_path))
    monkeypatch.chdir(ROOT / "docs")
    nb = json.loads((ROOT / "docs" / "load_results.ipynb").read_text())
    ns = {}
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            exec(compile("".join(cell["source"]), "load_results.ipynb", "exec"), ns)
    for name in ("notebook_run.png", "notebook_study.png"):
        assert (tmp_path / name).stat().st_size > 5000, name
    assert np.isfinite(ns["run"].stress).all()


def test_figure_styles_sequential_colours_and_a_line_style_per_packing():
    from jcfpm.reporting.study_report import order_variants, variant_styles

    v = order_variants(["method~random/radius~0.00125", "method~hexagonal/radius~0.001", "method~random/radius~0.001",
                  "method~hexagonal/radius~0.00125"])
    assert [x.split("/")[1] for x in v] == ["radius~0.001"] * 2 + ["radius~0.00125"] * 2  # stable, by radius
    st = variant_styles(v)
    assert [s["ls"] for s in st] == ["--" if "hexagonal" in x else "-" for x in v]
    assert st[0]["color"] == st[1]["color"] != st[2]["color"]  # colour follows the radius, not the method
    g = variant_styles(order_variants(["gamma~1.5", "gamma~1.2", "gamma~1.3"]))
    assert len({s["color"] for s in g}) == 3


def test_crack_map_is_a_density(short_run, tmp_path):
    from jcfpm.reporting.cracks import crack_density, crack_midpoints, plot_crack_map

    run = read_run(short_run, final=True)
    mid = crack_midpoints(run["final"])
    broken = run["final"]["bond_mode"] != 0
    frac, xe, ze = crack_density(mid, broken, 0, 8)
    ok = np.isfinite(frac)
    assert frac.shape == (8, 8) and ok.any() and (frac[ok] >= 0).all() and (frac[ok] <= 1).all()
    assert plot_crack_map(run, tmp_path / "map.png").stat().st_size > 5000


def test_progress_off_a_terminal_is_timestamped_log_lines_and_on_one_a_bar(caplog):
    import io
    import logging

    from jcfpm.reporting.progress import ProgressPrinter

    p = ProgressPrinter(io.StringIO(), log_every_s=0.0, max_strain=0.01, max_steps=10 ** 6)
    with caplog.at_level(logging.INFO, logger="jcfpm"):
        p(100, 0.005, 5e6, 6e6, 1000.0)
        p(200, 0.006, 4e6, 6e6, 1000.0, final=True)
    assert "strain 0.00500" in caplog.text and "50.0 % of the limits" in caplog.text and "(end)" in caplog.text
    tty = io.StringIO()
    bar = ProgressPrinter(tty, force=True, every_s=0.0, max_strain=0.01)
    bar(100, 0.005, 5e6, 6e6, 1000.0)
    bar(200, 0.006, 4e6, 6e6, 1000.0, final=True)
    out = tty.getvalue()
    assert "100%" in out and "left" in out and "steps/s" in out


def test_one_version_source_and_citation_agree():
    """The version is written once (jcfpm.__version__; pyproject reads it) and CITATION.cff states the same."""
    from importlib.metadata import version
    from pathlib import Path

    import yaml

    root = Path(__file__).resolve().parents[1]
    assert 'dynamic = ["version"]' in (root / "pyproject.toml").read_text()
    cff = yaml.safe_load((root / "CITATION.cff").read_text())
    assert str(cff["version"]) == __version__
    assert version("jcfpm") == __version__
    import datetime

    assert datetime.date.fromisoformat(str(cff["date-released"])) <= datetime.date.today()


def test_package_metadata_names_authors_and_classifiers():
    from importlib.metadata import metadata

    meta = metadata("jcfpm")
    assert meta["Author"] or meta["Author-email"]
    assert any(c.startswith("Topic :: Scientific/Engineering") for c in meta.get_all("Classifier"))
    assert meta["License"] or meta["License-Expression"]
