"""How the workflow's configuration layers (Snakefile, docs/studies.md): config/config.yaml is the default that
--configfile files and --config values merge over; a config file with ``base: none`` (config/quick.yaml) stands
alone; every study of ``studies`` is a target by its name. Dry runs only (``snakemake -n``, its Job stats)."""
import shutil

import pytest
from conftest import ROOT, copy_workflow, run_snakemake

from jcfpm.studies import run_targets

MINE = """\
specimen: {shape: box, box: [0.01, 0.01, 0.02]}   # the quick box
studies:
  mine: {packing: {method: random, radius: 1.0e-3}, vary: {gamma: [1.3, 1.5]}, seeds: 1}
"""


@pytest.fixture(scope="module")
def wd(tmp_path_factory):
    pytest.importorskip("snakemake")
    d = copy_workflow(tmp_path_factory.mktemp("layering"))
    shutil.copytree(ROOT / "profiles", d / "profiles")
    (d / "my.yaml").write_text(MINE)
    return d


def job_counts(r):
    """``{rule: count}`` and the total from the "Job stats" table of a dry run."""
    out = r.stdout + r.stderr
    assert r.returncode == 0, out[-3000:]
    counts, on = {}, False
    for line in out.splitlines():
        if line.startswith("job ") and "count" in line:
            on = True
        elif on:
            parts = line.split()
            if len(parts) == 2 and parts[1].isdigit():
                counts[parts[0]] = int(parts[1])
                if parts[0] == "total":
                    return counts
    raise AssertionError(f"no Job stats table in:\n{out[-3000:]}")


def test_config_on_the_command_line_layers_on_the_default(wd):
    full = job_counts(run_snakemake(wd, "-n", configfile=None))
    assert full["simulate"] > 200  # the full study of config/config.yaml
    assert job_counts(run_snakemake(wd, "-n", "--config", "vtk_every=5", configfile=None)) == full


def test_a_config_file_with_one_study_plans_exactly_that_study_through_its_name(wd):
    counts = job_counts(run_snakemake(wd, "-n", "mine", configfile="my.yaml"))
    # one packing (radius 1 mm, seed 1), the two gamma values, the target itself
    assert counts == {"pack": 1, "simulate": 2, "mine": 1, "total": 4}


def test_every_study_is_a_target_and_the_report_targets_keep_their_rules(wd):
    counts = job_counts(run_snakemake(wd, "-n", "calibration", "gamma", configfile="config/quick.yaml"))
    # calibration: seeds 1 and 2; gamma: 1.3 and 1.45, whose run is the calibration run of seed 1 (one file)
    assert counts == {"pack": 2, "simulate": 3, "calibration": 1, "gamma": 1, "total": 7}, counts
    counts = job_counts(run_snakemake(wd, "-n", "premise", configfile="config/quick.yaml"))
    assert counts == {"pack": 1, "simulate": 4, "premise": 1, "total": 6}  # the premise report, as before


@pytest.mark.parametrize("target, total", [("all", 62), ("stability", 34), ("calibrate", 8), ("premise", 6),
                                           ("confinement", 6), ("poisson", 7), ("splitting", 1),
                                           ("sensitivity", 31), ("slopes", 1), ("record", 101)])
def test_the_quick_profile_stands_alone(wd, target, total):
    """config/quick.yaml says `base: none`: merged over config/config.yaml it would keep the full study's studies.
    (all: the shape and grading studies add a clump and a graded packing and their two runs; slopes: no slope
    study, the target alone; record: every study's jobs and the record job.)"""
    assert job_counts(run_snakemake(wd, "-n", "--profile", "profiles/quick", target, configfile=None))["total"] == total


def test_a_missing_base_is_named(wd):
    r = run_snakemake(wd, "-n", "--config", "base=config/nothing.yaml", configfile=None)
    assert r.returncode != 0 and "config/nothing.yaml" in r.stdout + r.stderr


def test_run_targets_skip_taken_names_and_disabled_studies():
    config = {"specimen": {"shape": "box", "box": [0.01, 0.01, 0.02]},
              "studies": {"a": {"packing": {"method": "random", "radius": 1.0e-3}, "vary": {"gamma": [1.3, 1.45]}},
                          "premise": {"packing": {"method": "random", "radius": 1.0e-3}},
                          "off": {"enabled": False, "packing": {"method": "random", "radius": 1.0e-3}}}}
    assert run_targets(config, {"premise"}) == {"a": ["results/runs/a/gamma~1.3/seed~1.h5",
                                                      "results/runs/a/gamma~1.45/seed~1.h5"]}
