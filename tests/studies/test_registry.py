"""The study registry (jcfpm.studies.STUDIES) and the workflow interface every study gives the Snakefile."""
import copy
import posixpath
from pathlib import Path

import pytest
import yaml

from jcfpm.io import InputError
from jcfpm.studies import INTERFACE, STUDIES, all_outputs, captions, flat, requests, study_files

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = {name: yaml.safe_load((ROOT / "config" / f"{name}.yaml").read_text()) for name in ("config", "quick")}


def _without(config, dotted):
    """``config`` without the entry ``dotted`` (``"studies.premise"``)."""
    cfg = copy.deepcopy(config)
    *parents, key = dotted.split(".")
    node = cfg
    for p in parents:
        node = node.get(p) or {}
    node.pop(key, None)
    return cfg


@pytest.mark.parametrize("name", STUDIES)
def test_every_study_gives_the_workflow_interface(name):
    study = STUDIES[name]
    missing = [f for f in INTERFACE if not hasattr(study, f)]
    assert not missing, f"{name}: no {', '.join(missing)}"
    assert isinstance(study.SECTIONS, tuple) and study.SECTIONS


@pytest.mark.parametrize("cfg", CONFIGS)
@pytest.mark.parametrize("name", STUDIES)
def test_outputs_are_files_under_results(name, cfg):
    config = CONFIGS[cfg]
    out = STUDIES[name].outputs(config)
    assert isinstance(out, dict)
    for key, v in out.items():
        assert isinstance(key, str) and key.isidentifier(), key  # a rule's output name
        assert isinstance(v, str) or (isinstance(v, list) and all(isinstance(f, str) for f in v)), (key, v)
    files = flat(out)
    assert len(files) == len(set(files)), f"{name}: a file listed twice"
    for f in files:
        assert f.startswith("results/") and posixpath.normpath(f) == f and "{" not in f, f
    for key, v in STUDIES[name].inputs(config).items():  # the report rule's inputs: files too
        assert isinstance(v, list) and all(isinstance(f, str) for f in v), (key, v)
    assert isinstance(STUDIES[name].params(config), dict) and isinstance(STUDIES[name].in_all(config), bool)


@pytest.mark.parametrize("cfg", CONFIGS)
def test_no_two_studies_claim_the_same_file(cfg):
    config = CONFIGS[cfg]
    owner = {}
    for name, study in STUDIES.items():
        for f in flat(study.outputs(config)):
            assert f not in owner, f"{f}: written by {owner[f]} and {name}"
            owner[f] = name
    # and `snakemake all` is the outputs of the studies in it, each file once
    assert sorted(all_outputs(config)) == sorted(f for name, study in STUDIES.items() if study.in_all(config)
                                                 for f in flat(study.outputs(config)))
    assert set(study_files(config, "stability", "failure_cases")) <= set(owner)


@pytest.mark.parametrize("cfg", CONFIGS)
@pytest.mark.parametrize("name", STUDIES)
def test_a_study_missing_from_the_config_has_no_outputs(name, cfg):
    config = CONFIGS[cfg]
    study = STUDIES[name]
    reduced = config
    for dotted in study.SECTIONS:
        reduced = _without(reduced, dotted)
    if name == "thesis":  # the `studies` section is required: the workflow stops before any job
        with pytest.raises(InputError, match="studies"):
            study.outputs(reduced)
        return
    assert study.outputs(reduced) == {}
    # quick.yaml has no splitting study and no slope study (a clump's confined run takes minutes)
    assert study.outputs(config) or cfg == "quick" and name in ("splitting", "slopes")


@pytest.mark.parametrize("cfg", CONFIGS)
def test_captions_name_outputs_and_existing_caption_files(cfg):
    config = CONFIGS[cfg]
    outputs = {f for study in STUDIES.values() for f in flat(study.outputs(config))}
    for path, (caption, category) in captions(config).items():
        assert path in outputs or "{crack}" in path, path  # crack figures: the rule's wildcard path
        assert (ROOT / "workflow" / "report" / f"{caption}.rst").exists(), (path, caption)
        assert isinstance(category, str) and category


@pytest.mark.parametrize("cfg", CONFIGS)
def test_every_run_file_is_computed_once(cfg):
    runs = requests(CONFIGS[cfg])
    owned = [r["path"] for r in runs if r["owner"]]
    assert len(owned) == len(set(owned))
    assert {r["path"] for r in runs} <= set(owned)  # a shared run names a file some study computes
    assert requests(CONFIGS[cfg]) is runs  # computed once per config content


@pytest.mark.parametrize("cfg", CONFIGS)
@pytest.mark.parametrize("name", STUDIES)
def test_every_run_file_a_report_reads_is_one_the_simulate_rule_makes(name, cfg):
    """A study that adds runs names its inputs from the same expansion as the registry's lookup (the
    sensitivity design after the stability runs): a shared run is read from the file that holds it."""
    config = CONFIGS[cfg]
    owned = {r["path"] for r in requests(config) if r["owner"]}
    study = STUDIES[name]
    runs = [f for v in study.inputs(config).values() for f in v if f.startswith("results/runs/")]
    assert set(runs) <= owned, sorted(set(runs) - owned)[:5]
    index = study.params(config).get("index", [])
    assert {r["path"] for r in index} <= owned
