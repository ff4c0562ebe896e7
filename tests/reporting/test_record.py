"""The results of record (jcfpm.reporting.record): collecting a results folder, the stamped pages, the
README block, and the shipped record regenerated from its own data."""
import json
import os
import subprocess
from pathlib import Path

import h5py
import numpy as np

import pandas as pd
import pytest

from jcfpm.reporting.record import (BEGIN, END, code_changes, collect_record, headline, job_times, page_name,
                                    publish, readme_block, render, replace_block, run_code, run_costs, stamp_line,
                                    RUN_COST_UNITS, compare, docs_pages, main)
from jcfpm.reporting.study_report import CSV_UNITS
from jcfpm.reporting.tables import write_table

ROOT = Path(__file__).resolve().parents[2]
PNG = b"\x89PNG\r\n\x1a\n" + b"\0" * 16  # the bytes are copied, not read


def _results(tmp_path):
    res = tmp_path / "results"
    (res / "figures").mkdir(parents=True)
    (res / "figures" / "fig_5_2.png").write_bytes(PNG)
    (res / "figures" / "confinement_envelope.png").write_bytes(PNG)
    t = pd.DataFrame([dict(quantity="ucs", unit="Pa", jcfpm_mean=12.95e6, jcfpm_spread=0.67e6, thesis_dem=14.03e6,
                           experiment=13.72e6, jcfpm_vs_experiment_pct=-5.6, thesis_vs_experiment_pct=2.2),
                      dict(quantity="strain_at_peak", unit="1", jcfpm_mean=0.002098, jcfpm_spread=4.7e-5,
                           thesis_dem=0.0022, experiment=0.00197, jcfpm_vs_experiment_pct=6.5,
                           thesis_vs_experiment_pct=11.7)])
    write_table(t, res / "tables" / "table_5_1.csv", "Table 5.1", **CSV_UNITS["table_5_1"])
    (res / "tables" / "summary.md").write_text("# jcfpm study tables\n\n| a |\n|---|\n| 1 |\n")
    (res / "report.md").write_text("# report\n\n![Fig. 5.2](figures/fig_5_2.png)\n[a link](https://example.org)\n")
    (res / "confinement").mkdir()
    (res / "confinement" / "report.md").write_text("# k\n\n![envelope](../figures/confinement_envelope.png)\n")
    (res / "confinement" / "summary.json").write_text(json.dumps(dict(fit=dict(k=5.92, k_se=0.17, sigma3_max_mpa=8.0))))
    (res / "premise").mkdir()
    (res / "premise" / "summary.json").write_text(json.dumps(dict(gamma=[1.2, 1.45], ratio=[5.15, 6.59])))
    (res / "sensitivity").mkdir()
    (res / "sensitivity" / "summary.json").write_text(json.dumps(dict(runs=28, leaders=dict(ucs=["tensile_strength",
                                                                                             "poisson"]))))
    young = pd.DataFrame(dict(variant=["young~1e+10", "young~1.7e+10"], young=[1e10, 1.7e10], ucs=[7.37e6, 7.40e6],
                              young_modulus=[2.8e9, 4.8e9]))
    write_table(young, res / "tables" / "study_young.csv", units={"young": "Pa", "ucs": "Pa", "young_modulus": "Pa"})
    (res / "runs").mkdir()  # no run files: the stamp counts none
    bench = tmp_path / "benchmarks" / "simulate"
    bench.mkdir(parents=True)
    for name, s, end in (("a.tsv", 100.0, 1_000_000.0), ("b.tsv", 50.0, 1_000_400.0)):
        (bench / name).write_text("s\th:m:s\n" + f"{s}\t0:00:00\n")
        os.utime(bench / name, (end, end))
    # the CSV's sidecar is no declared output (its rule writes it beside the CSV): the record takes it along
    outputs = ["results/report.md", "results/tables/summary.md", "results/tables/table_5_1.csv",
               "results/confinement/report.md",
               "results/confinement/summary.json", "results/premise/summary.json", "results/sensitivity/summary.json",
               "results/tables/study_young.csv",
               "results/figures/fig_5_2.png", "results/figures/confinement_envelope.png"]
    return res, outputs


def _collected(tmp_path, monkeypatch):
    """The results folder of :func:`_results` with its record collected into ``results/record``."""
    res, outputs = _results(tmp_path)
    monkeypatch.chdir(tmp_path)
    collect_record("results", outputs, "results/record", {}, benchmark_dir="benchmarks", root=tmp_path)
    return res


def test_job_times_span_the_first_start_to_the_last_end(tmp_path):
    _results(tmp_path)
    wall, busy, job_s, jobs = job_times(tmp_path / "benchmarks")
    # 999 900 s to 1 000 400 s; jobs ran 999 900-1 000 000 and 1 000 350-1 000 400
    assert (wall, busy, job_s, jobs) == (pytest.approx(500.0), pytest.approx(150.0), pytest.approx(150.0), 2)


def test_the_time_with_jobs_running_counts_overlapping_jobs_once(tmp_path):
    bench = tmp_path / "simulate"
    bench.mkdir()
    for name, s, end in (("a.tsv", 100.0, 1000.0), ("b.tsv", 50.0, 980.0), ("c.tsv", 10.0, 5000.0)):
        (bench / name).write_text("s\th:m:s\n" + f"{s}\t0:00:00\n")
        os.utime(bench / name, (end, end))
    wall, busy, job_s, jobs = job_times(tmp_path)
    assert wall == pytest.approx(4100.0) and busy == pytest.approx(110.0) and job_s == pytest.approx(160.0)


def test_a_record_holds_the_data_the_stamped_pages_and_the_headline_numbers(tmp_path, monkeypatch):
    res, outputs = _results(tmp_path)
    monkeypatch.chdir(tmp_path)
    stamp = collect_record("results", outputs, "results/record", {"seeds": 3}, benchmark_dir="benchmarks",
                           root=tmp_path)
    rec = res / "record"
    assert not (res / "record.part").exists()
    assert stamp["jobs"] == 2 and stamp["wall_time_s"] == pytest.approx(500.0) and stamp["runs"] == 0
    assert sorted(stamp["pages"]) == ["confinement_report.md", "study_report.md", "study_tables.md"]
    assert (rec / "data" / "tables" / "table_5_1.csv").exists() and (rec / "figures" / "fig_5_2.png").exists()
    assert (rec / "data" / "tables" / "table_5_1.csv-metadata.json").exists()
    for page in ("study_report.md", "confinement_report.md", "README.md"):
        text = (rec / page).read_text()
        assert "> Record of commit `unknown`" in text, page
        assert ("2 jobs, 8 min 20 s from the first one's start to the last one's end (2 min 30 s of it with jobs "
                "running), 150 s of job time") in text, page
    # the figure links of a page point at the record's figures/, wherever the page lived; others are kept
    assert "![envelope](figures/confinement_envelope.png)" in (rec / "confinement_report.md").read_text()
    assert "(figures/fig_5_2.png)" in (rec / "study_report.md").read_text()
    assert "[a link](https://example.org)" in (rec / "study_report.md").read_text()
    # headline numbers come from the tables and summaries, formatted from their values
    rows = {q: v for q, v, _ in headline(rec / "data")}
    assert rows["UCS, calibration case (Table 5.1)"] == "12.95 ± 0.67 MPa (experiment 13.72 MPa)"
    assert rows["UCS/UTS over γ 1.2, 1.45"] == "5.15, 6.59"
    assert "5.92 ± 0.17" in rows["confinement slope k (Mohr-Coulomb fit, σ3 ≤ 8 MPa; Richart 4.1)"]
    assert rows["what sets each output (Morris screening, 28 runs; the parameters within half of the largest μ*)"] == (
        "ucs: tensile_strength, poisson")
    assert rows["young study: UCS, E per contact modulus (uniaxial compression, seed mean)"] == "10 GPa 7.37 MPa, 2.8 GPa; 17 GPa 7.40 MPa, 4.8 GPa"
    # every page is made again from data/ and stamp.json alone
    assert render(rec) == {p: (rec / p).read_text() for p in render(rec)}


def test_publish_copies_the_record_and_writes_the_readme_block(tmp_path, monkeypatch):
    res = _collected(tmp_path, monkeypatch)
    readme = tmp_path / "README.md"
    readme.write_text(f"# jcfpm\n\n## Results\n\n{BEGIN}\nold numbers\n{END}\n\n## More\n")
    pages = publish(res / "record", tmp_path / "docs" / "record", readme)
    assert "README.md" in pages and (tmp_path / "docs" / "record" / "data" / "premise" / "summary.json").exists()
    # the pages docs/ links to are written beside the record, stamped, their links pointing into it
    page = (tmp_path / "docs" / "study_report.md").read_text()
    assert page.startswith("> Record of commit") and "(record/figures/fig_5_2.png)" in page
    assert "[a link](https://example.org)" in page and not (tmp_path / "docs" / "premise.md").exists()
    text = readme.read_text()
    assert "old numbers" not in text and text.endswith("\n\n## More\n")
    assert ("| UCS, calibration case (Table 5.1) | 12.95 ± 0.67 MPa (experiment 13.72 MPa) | "
            "[tables/table_5_1.csv](docs/record/data/tables/table_5_1.csv) |") in text
    with pytest.raises(ValueError, match="no <!-- record:begin -->"):
        replace_block("# no block\n", "x")


def test_publish_fills_the_numbers_the_prose_pages_quote_and_writes_nothing_when_one_fails(tmp_path, monkeypatch):
    res = _collected(tmp_path, monkeypatch)
    readme = tmp_path / "README.md"
    readme.write_text(f"# jcfpm\n\n{BEGIN}\nold\n{END}\n")
    docs = tmp_path / "docs"
    docs.mkdir()
    cite = "<!--rec premise/summary.json ratio.1 .2f-->7.00<!--/rec-->"
    (docs / "premise.md").write_text(f"UCS/UTS at γ 1.45: {cite}.\n")
    (docs / "plain.md").write_text("no numbers from the record\n")
    publish(res / "record", docs / "record", readme)
    assert (docs / "premise.md").read_text() == (
        "UCS/UTS at γ 1.45: <!--rec premise/summary.json ratio.1 .2f-->[6.59](record/data/premise/summary.json)"
        "<!--/rec-->.\n")
    assert (docs / "plain.md").read_text() == "no numbers from the record\n"
    (docs / "premise.md").write_text(f"{cite}\n")
    (docs / "bad.md").write_text("<!--rec premise/summary.json ratio.7-->1<!--/rec-->\n")
    readme.write_text(f"# jcfpm\n\n{BEGIN}\nold\n{END}\n")
    with pytest.raises(ValueError, match="bad.md:1: premise/summary.json: no 'ratio.7'"):
        publish(res / "record", docs / "record", readme)
    assert (docs / "premise.md").read_text() == f"{cite}\n" and "old" in readme.read_text()  # nothing written


def test_a_missing_output_stops_the_record_and_leaves_no_finished_folder(tmp_path, monkeypatch):
    res, outputs = _results(tmp_path)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FileNotFoundError, match="fig_5_4.png"):
        collect_record("results", outputs + ["results/figures/fig_5_4.png"], "results/record", {},
                       benchmark_dir="benchmarks", root=tmp_path)
    assert not (res / "record").exists() and not (res / "record.part").exists()


def test_every_number_the_docs_quote_from_the_record_is_the_shipped_records():
    """README and every page of docs/ that quotes the record (its <!--rec ...--> markers) give the numbers the
    shipped record's data make; a page may quote it only once one is shipped."""
    from jcfpm.reporting.citations import has_markers, stale

    rec = ROOT / "docs" / "record"
    quoting = [f for f in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))] if has_markers(f.read_text())]
    if not (rec / "stamp.json").exists():
        assert quoting == [], f"{[f.name for f in quoting]} quote the record, but none is shipped in docs/record"
        return
    for f in quoting:
        assert stale(f, rec) == [], f"{f.name}: numbers that are not the record's (publish fills them)"


def test_the_shipped_record_is_its_data_regenerated():
    """docs/record/ (the record of the full config) and README's block are exactly what its data make."""
    rec = ROOT / "docs" / "record"
    if not (rec / "stamp.json").exists():
        pytest.skip("no record shipped in docs/record yet (snakemake -j2 record, then publish)")
    pages = render(rec)
    assert pages == {p: (rec / p).read_text() for p in pages}
    assert {f: f.read_text() for f in docs_pages(rec)} == docs_pages(rec)  # docs/study_tables.md, ...
    readme = (ROOT / "README.md").read_text()
    assert readme_block(rec) in readme


def test_page_names_follow_the_results_layout():
    assert page_name("report.md") == "study_report.md" and page_name("tables/summary.md") == "study_tables.md"
    assert page_name("confinement/report.md") == "confinement_report.md"
    assert page_name("tables/calibration.md") == "calibration_table.md"
    assert page_name("stability/failure_cases.md") == "failure_cases_report.md"


def _run_file(path, **attrs):
    path.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(path, "w") as h:
        h.attrs.update(attrs)


def test_run_costs_take_the_run_files_and_the_jobs_peak_memory(tmp_path):
    runs, bench = tmp_path / "results" / "runs", tmp_path / "benchmarks"
    _run_file(runs / "size" / "radius~0.00025" / "seed~1.h5", n_particles=1_630_000, threads=2, steps=80_000,
              wall_time_s=7200.0)
    _run_file(runs / "size" / "radius~0.001" / "seed~1.h5", n_particles=25_000, threads=1, steps=20_000,
              wall_time_s=600.0)
    tsv = bench / "simulate" / "size" / "radius~0.00025" / "seed~1.tsv"
    tsv.parent.mkdir(parents=True)
    tsv.write_text("s\th:m:s\tmax_rss\tmax_vms\n3600.0\t1:00:00\t9216.5\t12000.0\n")  # the last sitting
    t = run_costs(runs, bench)
    assert list(t.run) == ["size/radius~0.00025/seed~1", "size/radius~0.001/seed~1"]  # costliest first
    assert t.core_hours.tolist() == pytest.approx([4.0, 600.0 / 3600.0])
    assert t.max_rss_mib[0] == 9216.5 and np.isnan(t.max_rss_mib[1])  # no benchmark file: unknown, not 0
    write_table(t, tmp_path / "data" / "run_costs.csv", "costs", **RUN_COST_UNITS)  # as collect_record does
    rows = {q: v for q, v, _ in headline(tmp_path / "data")}
    assert rows["costliest run"] == ("size/radius~0.00025/seed~1: 1,630,000 spheres, 80,000 steps, 2 h 00 min on "
                                     "2 threads, peak memory 9.0 GiB")
    assert rows["size study: longest run per radius (wall time, peak memory)"] == (
        "0.25 mm 2 h 00 min (2 threads, 9.0 GiB); 1 mm 10 min 00 s (1 thread, unknown)")
    assert rows["solver time of every run (results/runs, results/inference)"] == (
        "2 runs, 4 h 10 min of core time (2 h 10 min of wall time)")


def test_run_code_follows_imports_inside_functions_and_registries(tmp_path):
    files = {
        "workflow/scripts/pack.py": "from jcfpm.api import pack\n",
        "workflow/scripts/simulate.py": "import os\nfrom jcfpm.api import simulate\n",
        "jcfpm/__init__.py": "",
        "jcfpm/api.py": "def pack():\n    from .specimen import random\n\ndef simulate():\n    from . import scenes\n",
        "jcfpm/specimen/__init__.py": "",
        "jcfpm/specimen/random.py": "import numpy\n",
        "jcfpm/scenes/__init__.py": "from importlib import import_module\nS = {'u': import_module('.uniaxial', __name__)}\n",
        "jcfpm/scenes/uniaxial.py": "from ..core.step import step\n",
        "jcfpm/core/__init__.py": "",
        "jcfpm/core/step.py": "",
        "jcfpm/reporting/__init__.py": "",
        "jcfpm/reporting/record.py": "from ..api import simulate\n",  # imports the run code; no run imports it
    }
    for name, text in files.items():
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text(text)
    assert run_code(tmp_path) == sorted(set(files) - {"jcfpm/reporting/__init__.py", "jcfpm/reporting/record.py"})
    real = run_code(ROOT)  # the repository's own: the laws come through their registry, the reports do not run
    assert {"jcfpm/laws/jcfpm.py", "jcfpm/core/integrate.py", "jcfpm/specimen/clumps.py",
            "workflow/scripts/simulate.py"} <= set(real)
    assert "jcfpm/reporting/record.py" not in real and "jcfpm/studies/slopes.py" not in real


def _git(root, *args):
    return subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=root, check=True,
                          capture_output=True, text=True).stdout.strip()


def test_code_changes_name_the_run_code_that_differs_from_the_record_commit(tmp_path):
    _git(tmp_path, "init", "-q")
    (tmp_path / "law.py").write_text("k = 1\n")
    (tmp_path / "report.py").write_text("a = 1\n")
    _git(tmp_path, "add", ".")
    _git(tmp_path, "commit", "-qm", "a")
    a = _git(tmp_path, "rev-parse", "HEAD")
    (tmp_path / "law.py").write_text("k = 2\n")
    _git(tmp_path, "commit", "-qam", "b")
    b = _git(tmp_path, "rev-parse", "HEAD")
    (tmp_path / "report.py").write_text("a = 2\n")
    _git(tmp_path, "commit", "-qam", "c")
    c = _git(tmp_path, "rev-parse", "HEAD")
    got = code_changes(tmp_path, c, {a: 3, b: 2, c: 1, "unknown": 1}, ["law.py"])
    assert got == {a: ["law.py"], b: [], "unknown": None}
    stamp = dict(commit=c, dirty=False, runs=7, run_commits={a: 3, b: 2, c: 1, "unknown": 1}, run_code_changes=got,
                 date="2026-01-01", wall_time_s=60.0, job_seconds=60.0, jobs=7,
                 machine=dict(cpu_model="cpu", cores=2, python="3", numba="0"))
    line = stamp_line(stamp)
    assert f"differs from this commit's ({a[:10]}: law.py; unknown: not comparable)" in line
    same = dict(stamp, run_commits={b: 2, c: 1}, run_code_changes={b: []})
    assert "the code a run executes is the same at all of them" in stamp_line(same)


def test_diff_names_each_column_that_moved_and_the_rows_one_side_lacks(tmp_path, capsys):
    units = {"ucs": "Pa", "young_modulus": "Pa", "seeds": "1", "wall_time_s": "s"}
    rec = pd.DataFrame(dict(variant=["gamma~1.2", "gamma~1.45", "gamma~1.6"], ucs=[6.0e6, 13.0e6, 16.0e6],
                            young_modulus=[9e9, 10e9, 11e9], seeds=[3, 3, 3], wall_time_s=[60.0, 70.0, 80.0]))
    ours = rec.iloc[:2].copy()
    ours.loc[1, "ucs"] = 14.3e6  # +10 % at gamma 1.45
    ours["wall_time_s"] *= 3.0  # another machine: what a run cost is no difference of the model
    write_table(rec, tmp_path / "record" / "data" / "tables" / "study_gamma.csv", units=units)
    write_table(ours, tmp_path / "results" / "tables" / "study_gamma.csv", units=units)
    t = compare(tmp_path / "results", tmp_path / "record").set_index("column", drop=False)
    assert t.loc["ucs", "max_rel_diff"] == pytest.approx(0.1) and t.loc["ucs", "worst_at"] == "variant=gamma~1.45"
    assert t.loc["young_modulus", "max_rel_diff"] == 0.0 and t.loc["ucs", "rows"] == 2
    assert "rows only in the record" in set(t.worst_at) and "wall_time_s" not in set(t.column)
    assert main(["diff", str(tmp_path / "results"), str(tmp_path / "record"), "--tolerance", "0.05"]) == 1
    out = capsys.readouterr().out
    assert "tables/study_gamma.csv: ucs: 10 % at variant=gamma~1.45 (2 rows)" in out
    assert "tables/study_gamma.csv: rows only in the record (1)" in out and "young_modulus" not in out
    with pytest.raises(SystemExit):
        main(["diff", str(tmp_path / "results"), str(tmp_path / "record"), "--tolerance", "-1"])
    assert "--tolerance = -1.0: must be >= 0" in capsys.readouterr().err


def test_diff_compares_infinite_zero_and_text_values_and_names_missing_columns():
    from jcfpm.reporting.record import compare_tables

    rec = pd.DataFrame(dict(variant=["a", "b", "c"], resolution=[float("inf"), 1.0, 2.0], broken=[0.0, 0.0, 3.0],
                            status=["ok", "ok", "no failure reached"], e=[1.0, 2.0, 3.0]))
    ours = rec.drop(columns="e").copy()
    ours.loc[1, "resolution"] = 2.0  # a real difference beside an infinite value on both sides
    ours.loc[1, "broken"] = 5.0  # against the record's 0: no relative difference, but a difference
    ours.loc[2, "status"] = "ok"  # text that changed: the row is still matched by its variant
    got = {c: (n, d, w) for c, n, d, w in compare_tables(ours, rec)}
    assert got["resolution"] == (3, 1.0, "variant=b")
    assert got["broken"][1] == float("inf") and got["broken"][2] == "variant=b"
    assert got["status"] == (3, float("inf"), "variant=c") and None not in got
    assert got["e"] == (0, float("inf"), "column only in the record")


def test_diff_with_no_table_in_common_is_an_error(tmp_path, capsys):
    (tmp_path / "results").mkdir()
    write_table(pd.DataFrame(dict(quantity=["ucs"], value=[1e6])), tmp_path / "record" / "data" / "tables" / "t.csv",
                units={"value": "Pa"})
    assert main(["diff", str(tmp_path / "results"), str(tmp_path / "record")]) == 2
    assert "no table in common (the record has 1" in capsys.readouterr().err


def test_a_failed_publish_leaves_the_published_record_and_pages_as_they_were(tmp_path, monkeypatch):
    res = _collected(tmp_path, monkeypatch)
    docs = tmp_path / "docs"
    docs.mkdir()
    publish(res / "record", docs / "record")
    before = {f: f.read_bytes() for f in docs.rglob("*") if f.is_file()}
    (res / "record" / "stamp.json").write_text((res / "record" / "stamp.json").read_text().replace('"date"', '"datum"'))
    (tmp_path / "README.md").write_text("# no block\n")
    with pytest.raises(ValueError, match="no <!-- record:begin -->"):
        publish(res / "record", docs / "record", tmp_path / "README.md")
    assert {f: f.read_bytes() for f in docs.rglob("*") if f.is_file()} == before
    assert not (docs / "record.part").exists()


def test_the_shape_headline_takes_the_compression_rows_of_a_study_of_two_scenes(tmp_path):
    t = pd.DataFrame(dict(variant=["clump~none/scene~uniaxial", "clump~none/scene~tension", "clump~dimer/scene~uniaxial"],
                          clump=["none", "none", "dimer"], scene=["uniaxial", "tension", "uniaxial"],
                          ucs=[13.07e6, float("nan"), 14.2e6], young_modulus=[11.1e9, 12.0e9, 14.0e9]))
    write_table(t, tmp_path / "data" / "tables" / "study_shape.csv", units={"ucs": "Pa", "young_modulus": "Pa"})
    rows = {q: v for q, v, _ in headline(tmp_path / "data")}
    assert rows["shape study: UCS, E per clump (uniaxial compression, seed mean)"] == (
        "none 13.07 MPa, 11.1 GPa; dimer 14.20 MPa, 14.0 GPa")


def test_the_record_counts_the_study_runs_and_the_bayesian_calibrations(tmp_path, monkeypatch):
    res, outputs = _results(tmp_path)
    monkeypatch.chdir(tmp_path)
    attrs = dict(git_commit="abc", n_particles=100, threads=1, steps=1000, wall_time_s=10.0)
    _run_file(res / "runs" / "size" / "radius~0.001" / "seed~1.h5", **attrs)
    _run_file(res / "inference" / "iter~0" / "sample~0" / "uniaxial" / "seed~1.h5", **dict(attrs, wall_time_s=20.0))
    tsv = tmp_path / "benchmarks" / "infer_run" / "iter~0" / "sample~0" / "uniaxial" / "seed~1.tsv"
    tsv.parent.mkdir(parents=True)
    tsv.write_text("s\tmax_rss\n21.0\t300.0\n")
    stamp = collect_record("results", outputs, "results/record", {}, benchmark_dir="benchmarks", root=tmp_path)
    assert stamp["runs"] == 2 and stamp["run_commits"] == {"abc": 2}
    from jcfpm.reporting.tables import read_table

    costs = read_table(res / "record" / "data" / "run_costs.csv")
    assert list(costs.run) == ["inference/iter~0/sample~0/uniaxial/seed~1", "size/radius~0.001/seed~1"]
    assert list(costs.study) == ["inference", "size"] and costs.max_rss_mib[0] == 300.0
