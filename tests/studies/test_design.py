"""Study expansion (config -> runs and packings) and the generated parameter schema."""
from pathlib import Path

import pytest
import yaml

from jcfpm.io import InputError
from jcfpm.params import json_schema
from jcfpm.studies.design import expand_studies, fmt, packing_requests

ROOT = Path(__file__).resolve().parents[2]


def test_full_config_expands_with_shared_runs_and_packings():
    cfg = yaml.safe_load(open(ROOT / "config" / "config.yaml"))
    runs = expand_studies(cfg)
    by = {(r["study"], r["variant"], r["seed"]): r for r in runs}
    base = by[("calibration", "base", 1)]
    assert base["owner"] and base["path"] == "results/runs/calibration/base/seed~1.h5"
    # the gamma = 1.45, c = 9 MPa and fuzz = 0 variants are the calibration runs: computed once
    for key in (("gamma", "gamma~1.45", 1), ("cohesion", "cohesion~9e+06", 1), ("fuzz", "fuzz~0", 1),
                ("size", "radius~0.00125", 1)):
        assert not by[key]["owner"] and by[key]["path"] == base["path"], key
    assert by[("gamma", "gamma~1.2", 2)]["params"]["gamma"] == 1.2
    assert by[("packing", "method~hexagonal/radius~0.001", 1)]["packing"]["method"] == "hexagonal"
    packs = packing_requests(cfg, runs)
    assert ("random", 0.00025, 0.0, 1) in packs and ("hexagonal", 0.00025, 0.0, 1) in packs
    assert len(packs) == len(set(packs))


def test_bad_study_values_are_named():
    cfg = {"studies": {"g": {"packing": {"radius": 1e-3}, "vary": {"gamma": [0.8]}}}}
    with pytest.raises(InputError, match=r"studies.g .*gamma = 0.8"):
        expand_studies(cfg)
    with pytest.raises(InputError, match=r"studies.g.vary.gama: unknown key"):
        expand_studies({"studies": {"g": {"packing": {}, "vary": {"gama": [1.2]}}}})
    with pytest.raises(InputError, match=r"must be a non-empty list"):
        expand_studies({"studies": {"g": {"packing": {}, "vary": {"gamma": 1.2}}}})


def test_path_values():
    assert fmt(0.00125) == "0.00125" and fmt(9e6) == "9e+06" and fmt(1.45) == "1.45" and fmt("random") == "random"


def test_params_schema_file_is_generated_from_the_parameter_table():
    on_disk = yaml.safe_load(open(ROOT / "workflow" / "schemas" / "params.schema.yaml"))
    assert on_disk == json_schema(), "run: python -m jcfpm.params > workflow/schemas/params.schema.yaml"


def test_a_study_of_its_own_packings_runs_each_file_once_and_makes_none(tmp_path):
    """``packing: {file: ...}`` / ``{folder: ...}``: one run per file (a folder's files sorted by name are the
    seeds), no packing to make, the specimen passed on, the job's request from the file's spheres."""
    from jcfpm.studies.resources import run_request

    pack = ROOT / "tests" / "data" / "yade" / "pack_small_r1.0mm.txt"
    for name in ("b.txt", "a.h5.txt", "notes.md"):
        (tmp_path / name).write_text(pack.read_text())
    cfg = {"studies": {
        "one": {"packing": {"file": str(pack), "shape": "cylinder"}, "vary": {"gamma": [1.4, 1.45]}},
        "many": {"packing": {"folder": str(tmp_path), "shape": "cylinder", "height": 0.04}, "seeds": 5},
        "gen": {"packing": {"radius": 1e-3}}}}
    runs = expand_studies(cfg)
    one = [r for r in runs if r["study"] == "one"]
    assert [r["variant"] for r in one] == ["gamma~1.4", "gamma~1.45"] and {r["seed"] for r in one} == {1}
    pk = one[0]["packing"]
    assert pk["file"] == str(pack) and pk["specimen"] == {"shape": "cylinder"} and pk["method"] == "file"
    assert pk["n_spheres"] == 1272 and pk["radius"] == pytest.approx(1e-3) and pk["fuzz"] == pytest.approx(0.0)
    many = [r for r in runs if r["study"] == "many"]
    assert [(r["seed"], Path(r["packing"]["file"]).name) for r in many] == [(1, "a.h5.txt"), (2, "b.txt")]
    assert all(r["owner"] for r in many)  # two files: two computations, though their spheres are the same
    assert many[0]["packing"]["specimen"] == {"shape": "cylinder", "height": 0.04}
    assert packing_requests(cfg, runs) == [("random", 0.001, 0.0, 1)]  # the generated study's only
    q = run_request(one[0], {"shape": "box", "box": [0.01, 0.01, 0.02], "diameter": 0.05, "height": 0.1})
    assert q["spheres"] == 1272  # the file's count, not the config specimen's estimate


def test_bad_own_packings_are_named():
    pack = str(ROOT / "tests" / "data" / "yade" / "pack_small_r1.0mm.txt")
    for packing, message in [
        ({"file": pack}, r"studies.s.packing.shape: not given, and .*pack_small_r1.0mm.txt carries no specimen shape"),
        ({"file": pack, "shape": "cylinder", "method": "random"}, r"studies.s.packing.method: not a key of a study's own"),
        ({"shape": "box"}, r"studies.s.packing.shape: a key of a study's own packings; give packing.file"),
        ({"file": pack, "folder": "x", "shape": "box"}, r"studies.s.packing: give file or folder, not both"),
        ({"file": pack, "shape": "box", "box": [0.01, 0.01, 0.04]}, r"studies.s.packing.box: box_lx = 0.01 m, but"),
    ]:
        with pytest.raises(InputError, match=message):
            expand_studies({"studies": {"s": {"packing": packing}}})
    with pytest.raises(InputError, match=r"studies.s.vary.radius: a study of its own packings"):
        expand_studies({"studies": {"s": {"packing": {"file": pack, "shape": "cylinder"}, "vary": {"radius": [1e-3]}}}})


def test_shape_and_grading_studies_expand_to_their_own_packings_and_honest_requests():
    from jcfpm.studies.design import packing_path
    from jcfpm.studies.resources import run_request

    cfg = {"gradings": {"fq": {"fuller": 0.5, "d_min": 1.5e-3, "d_max": 3e-3}},
           "studies": {"shape": {"packing": {"radius": 1e-3}, "vary": {"clump": ["none", "dimer"]}},
                       "grading": {"packing": {"radius": 1e-3}, "vary": {"grading": ["none", "fq"]}}}}
    runs = expand_studies(cfg)
    by = {(r["study"], r["variant"]): r for r in runs}
    dimer, graded = by[("shape", "clump~dimer")], by[("grading", "grading~fq")]
    assert not by[("grading", "grading~none")]["owner"]  # the same packing and parameters as shape's spheres
    packs = packing_requests(cfg, runs)
    assert ("random", 1e-3, 0.0, 1) in packs and ("random", 1e-3, 0.0, 1, "dimer", "none") in packs
    assert packing_path(*("random", 1e-3, 0.0, 1, "dimer", "none")) == \
        "results/packings/method~random/radius~0.001/fuzz~0/clump~dimer/seed~1.h5"
    assert packing_path(*("random", 1e-3, 0.0, 1, "none", "fq")) == "results/packings/method~random/grading~fq/seed~1.h5"
    # the request counts a clump packing's members and takes the time step of its smallest sphere
    spheres = run_request(by[("shape", "clump~none")])
    two = run_request(dimer)
    assert two["spheres"] == 2 * spheres["spheres"] and two["steps"] > spheres["steps"]
    assert dimer["packing"]["clump_members"] == 2 and abs(dimer["packing"]["clump_scale"] - 0.840) < 1e-3
    assert graded["packing"]["r_min"] >= 0.75e-3 - 1e-12 and run_request(graded)["spheres"] < spheres["spheres"]


def test_bad_clump_and_grading_keys_are_named():
    with pytest.raises(InputError, match=r"clump = 'pentamer'.*none, sphere, dimer"):
        expand_studies({"studies": {"s": {"packing": {"clump": "pentamer"}}}})
    with pytest.raises(InputError, match=r"grading = 'sand': not a grading of the config's gradings"):
        expand_studies({"studies": {"s": {"packing": {"grading": "sand"}}}})
    with pytest.raises(InputError, match=r"gradings.g: .*d_min must be below d_max"):
        expand_studies({"gradings": {"g": {"fuller": 0.5, "d_min": 3e-3, "d_max": 1e-3}},
                        "studies": {"s": {"packing": {"grading": "g"}}}})
    with pytest.raises(InputError, match=r"method = 'rsa': takes no grading"):
        expand_studies({"gradings": {"g": {"fuller": 0.5, "d_min": 1e-3, "d_max": 2e-3}},
                        "studies": {"s": {"packing": {"method": "rsa", "grading": "g"}}}})


def test_seeds_of_gives_a_costly_radius_fewer_seeds_and_names_a_bad_entry():
    cfg = yaml.safe_load(open(ROOT / "config" / "config.yaml"))
    size = [r for r in expand_studies(cfg) if r["study"] == "size"]
    seeds = {}
    for r in size:
        seeds.setdefault(r["variant"], []).append(r["seed"])
    assert seeds["radius~0.00025"] == [1]  # seeds_of: {radius: {0.25e-3: 1}}
    assert seeds["radius~0.0005"] == [1, 2, 3] and seeds["radius~0.001"] == [1, 2, 3]  # the study's seeds: 3
    study = {"packing": {"radius": 1e-3}, "vary": {"radius": [1e-3, 2e-3]}, "seeds": 2}
    assert len(expand_studies({"studies": {"s": {**study, "seeds_of": {"radius": {"2e-3": 1}}}}})) == 3  # text key
    with pytest.raises(InputError, match=r"studies.s.seeds_of.gamma: not a key of the study's vary"):
        expand_studies({"studies": {"s": {**study, "seeds_of": {"gamma": {1.2: 1}}}}})
    with pytest.raises(InputError, match=r"studies.s.seeds_of.radius.0.003: not one of vary.radius \(0.001, 0.002\)"):
        expand_studies({"studies": {"s": {**study, "seeds_of": {"radius": {3e-3: 1}}}}})
    with pytest.raises(InputError, match=r"seeds must be an integer 1-100"):
        expand_studies({"studies": {"s": {**study, "seeds_of": {"radius": {2e-3: 0}}}}})
