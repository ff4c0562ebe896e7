"""The results of record (jcfpm.reporting.record): collecting a results folder, the stamped pages, the
README block, and the shipped record regenerated from its own data."""
import json
import os
from pathlib import Path

import pandas as pd
import pytest

from jcfpm.reporting.record import (BEGIN, END, collect_record, headline, job_times, page_name, publish,
                                    readme_block, render, replace_block)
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
    (res / "runs").mkdir()  # no run files: the stamp counts none
    bench = tmp_path / "benchmarks" / "simulate"
    bench.mkdir(parents=True)
    for name, s, end in (("a.tsv", 100.0, 1_000_000.0), ("b.tsv", 50.0, 1_000_400.0)):
        (bench / name).write_text("s\th:m:s\n" + f"{s}\t0:00:00\n")
        os.utime(bench / name, (end, end))
    # the CSV's sidecar is no declared output (its rule writes it beside the CSV): the record takes it along
    outputs = ["results/report.md", "results/tables/summary.md", "results/tables/table_5_1.csv",
               "results/confinement/report.md",
               "results/confinement/summary.json", "results/premise/summary.json",
               "results/figures/fig_5_2.png", "results/figures/confinement_envelope.png"]
    return res, outputs


def test_job_times_span_the_first_start_to_the_last_end(tmp_path):
    _results(tmp_path)
    wall, job_s, jobs = job_times(tmp_path / "benchmarks")
    assert (wall, job_s, jobs) == (pytest.approx(500.0), pytest.approx(150.0), 2)  # 999 900 s to 1 000 400 s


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
        assert "> Record of commit `unknown`" in text and "8 min 20 s wall time, 150 s of 2 jobs" in text, page
    # the figure links of a page point at the record's figures/, wherever the page lived; others are kept
    assert "![envelope](figures/confinement_envelope.png)" in (rec / "confinement_report.md").read_text()
    assert "(figures/fig_5_2.png)" in (rec / "study_report.md").read_text()
    assert "[a link](https://example.org)" in (rec / "study_report.md").read_text()
    # headline numbers come from the tables and summaries, formatted from their values
    rows = {q: v for q, v, _ in headline(rec / "data")}
    assert rows["UCS, calibration case (Table 5.1)"] == "12.95 ± 0.67 MPa (experiment 13.72 MPa)"
    assert rows["UCS/UTS over γ 1.2, 1.45"] == "5.15, 6.59"
    assert "5.92 ± 0.17" in rows["confinement slope k (Mohr-Coulomb fit, σ3 ≤ 8 MPa; Richart 4.1)"]
    # every page is made again from data/ and stamp.json alone
    assert render(rec) == {p: (rec / p).read_text() for p in render(rec)}


def test_publish_copies_the_record_and_writes_the_readme_block(tmp_path, monkeypatch):
    res, outputs = _results(tmp_path)
    monkeypatch.chdir(tmp_path)
    collect_record("results", outputs, "results/record", {}, benchmark_dir="benchmarks", root=tmp_path)
    readme = tmp_path / "README.md"
    readme.write_text(f"# jcfpm\n\n## Results\n\n{BEGIN}\nold numbers\n{END}\n\n## More\n")
    pages = publish(res / "record", tmp_path / "docs" / "record", readme)
    assert "README.md" in pages and (tmp_path / "docs" / "record" / "data" / "premise" / "summary.json").exists()
    text = readme.read_text()
    assert "old numbers" not in text and text.endswith("\n\n## More\n")
    assert "- UCS, calibration case (Table 5.1): 12.95 ± 0.67 MPa" in text
    with pytest.raises(ValueError, match="no <!-- record:begin -->"):
        replace_block("# no block\n", "x")


def test_a_missing_output_stops_the_record_and_leaves_no_finished_folder(tmp_path, monkeypatch):
    res, outputs = _results(tmp_path)
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FileNotFoundError, match="fig_5_4.png"):
        collect_record("results", outputs + ["results/figures/fig_5_4.png"], "results/record", {},
                       benchmark_dir="benchmarks", root=tmp_path)
    assert not (res / "record").exists() and not (res / "record.part").exists()


def test_the_shipped_record_is_its_data_regenerated():
    """docs/record/ (the record of the full config) and README's block are exactly what its data make."""
    rec = ROOT / "docs" / "record"
    if not (rec / "stamp.json").exists():
        pytest.skip("no record shipped in docs/record yet (snakemake -j2 record, then publish)")
    pages = render(rec)
    assert pages == {p: (rec / p).read_text() for p in pages}
    readme = (ROOT / "README.md").read_text()
    assert readme_block(rec) in readme


def test_page_names_follow_the_results_layout():
    assert page_name("report.md") == "study_report.md" and page_name("tables/summary.md") == "study_tables.md"
    assert page_name("confinement/report.md") == "confinement_report.md"
    assert page_name("tables/calibration.md") == "calibration_table.md"
    assert page_name("stability/failure_cases.md") == "failure_cases_report.md"
