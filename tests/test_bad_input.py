"""Bad input through the CLI: a non-zero exit, a message naming what is wrong, and no output file.

Workflow config errors are tested in tests/test_workflow.py (bad value) and here (unknown key).
"""
import subprocess
import sys

import numpy as np
import pytest
from conftest import copy_workflow, run_snakemake

from jcfpm import cli
from jcfpm.io import write_packing


def _grid(n=3, r=1e-3, gap=1.05):
    g = np.stack(np.meshgrid(*[np.arange(n)] * 3, indexing="ij"), -1).reshape(-1, 3) * 2 * r * gap + 2 * r
    return g, np.full(len(g), r)


BAD_PARAMS = [
    ("gamma=0.8", "gamma = 0.8: the interaction range coefficient"),
    ("gamma=5", "gamma = 5"),
    ("poisson=0", "poisson = 0"),
    ("poisson=1.5", "poisson = 1.5"),
    ("damping=1", "damping = 1"),
    ("damping=-0.1", "damping = -0.1"),
    ("strain_rate=0", "strain_rate = 0"),
    ("strain_rate=-1", "strain_rate = -1"),
    ("cohesion=-5", "cohesion = -5"),
    ("tensile_strength=-1e6", "tensile_strength = -1e+06"),
    ("young=0", "young = 0"),
    ("young=abc", "young = 'abc': not a number"),
    ("density=-2400", "density = -2400"),
    ("friction_deg=95", "friction_deg = 95"),
    ("softening=0.5", "softening = 0.5"),
    ("dt_safety=0", "dt_safety = 0"),
    ("max_steps=0", "max_steps = 0"),
    ("record_every=1.5", "record_every = 1.5: must be an integer"),
    ("yade_compat=maybe", "yade_compat = 'maybe': must be true or false"),
    ("nonsense=3", "unknown parameter(s) nonsense"),
    ("gamma", "expected NAME=VALUE"),
]


@pytest.mark.parametrize("param, message", BAD_PARAMS)
def test_bad_parameter(tmp_path, capsys, param, message):
    pos, rad = _grid()
    pack = tmp_path / "p.h5"
    write_packing(pack, pos, rad, {})
    out = tmp_path / "run.h5"
    assert cli.main(["simulate", "--packing", str(pack), "--param", param, "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert not out.exists()


def _bad_packings(tmp):
    pos, rad = _grid()
    cases = []
    p = tmp / "missing.txt"
    cases.append((p, "file not found"))
    p = tmp / "truncated.txt"
    p.write_text("0 0 0 0.001 -1\n0.002 0 0 0.001 -1\n0.004 0")
    cases.append((p, "truncated.txt:3: expected 4 or 5 columns"))
    p = tmp / "columns.txt"
    p.write_text("0 0 0 0.001 -1 7\n")
    cases.append((p, "columns.txt:1: expected 4 or 5 columns (x y z r [clumpId]), got 6"))
    p = tmp / "text.txt"
    p.write_text("# ok\n0 0 0 0.001\nx y z r\n")
    cases.append((p, "text.txt:3: not numeric"))
    p = tmp / "empty.txt"
    p.write_text("# nothing\n")
    cases.append((p, "no spheres found"))
    p = tmp / "negative.txt"
    p.write_text("0 0 0 -0.001\n")
    cases.append((p, "negative.txt:1: radius = -0.001: must be > 0"))
    p = tmp / "nan.txt"
    p.write_text("0 nan 0 0.001\n")
    cases.append((p, "nan.txt:1: non-finite value"))
    p = tmp / "overlap.h5"
    q = pos.copy()
    q[-1] = q[0] - [1.5e-3, 0, 0]  # outside the grid, overlapping sphere 0 only, by 0.5 R
    write_packing(p, q, rad, {})
    cases.append((p, "overlap by 50.0 % of the smaller radius (at most 5 % allowed)"))
    p = tmp / "outside.h5"
    write_packing(p, pos, rad, {"shape": "cylinder", "diameter": 0.004, "height": 0.02})
    cases.append((p, "lies outside the cylinder specimen"))
    p = tmp / "few.txt"
    p.write_text("0 0 0 0.001\n0.003 0 0 0.001\n")
    cases.append((p, "2 spheres; a test needs at least 10"))
    p = tmp / "truncated.h5"
    write_packing(p, pos, rad, {})
    data = p.read_bytes()
    p.write_bytes(data[: len(data) // 2])
    cases.append((p, "unreadable HDF5 file"))
    p = tmp / "run_as_packing.h5"
    import h5py
    with h5py.File(p, "w") as f:
        f.create_group("history")
    cases.append((p, "not a packing"))
    return cases


def test_bad_packing_files(tmp_path, capsys):
    cases = _bad_packings(tmp_path)
    assert len(cases) >= 10
    for pack, message in cases:
        out = tmp_path / f"run_{pack.stem}.h5"
        rc = cli.main(["simulate", "--packing", str(pack), "--out", str(out), "--quiet"])
        err = capsys.readouterr().err
        assert rc == 2, (pack, err)
        assert message in err, (pack, err)
        assert not out.exists()


BAD_PACK_ARGS = [
    (["--radius", "0.02"], "radius = 0.02"),
    (["--radius", "0"], "radius = 0"),
    (["--radius", "1e-3", "--fuzz", "1"], "fuzz = 1"),
    (["--radius", "1e-3", "--fuzz", "-0.1"], "fuzz = -0.1"),
    (["--radius", "1e-3", "--method", "hexagonal", "--fuzz", "0.2"], "fuzz"),
    (["--radius", "1e-3", "--diameter", "-0.05"], "diameter = -0.05"),
]


@pytest.mark.parametrize("args, message", BAD_PACK_ARGS)
def test_bad_pack_arguments(tmp_path, capsys, args, message):
    out = tmp_path / "p.h5"
    assert cli.main(["pack", *args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert not out.exists()


def test_unknown_method_is_refused_by_the_parser(tmp_path):
    r = subprocess.run([sys.executable, "-m", "jcfpm.cli", "pack", "--method", "cubic", "--radius", "1e-3",
                        "--out", str(tmp_path / "p.h5")], capture_output=True, text=True)
    assert r.returncode == 2 and "invalid choice: 'cubic'" in r.stderr
    assert not (tmp_path / "p.h5").exists()


def test_inspect_of_a_missing_file(tmp_path, capsys):
    assert cli.main(["inspect", str(tmp_path / "nothing.h5")]) == 2
    assert "not found" in capsys.readouterr().err


@pytest.mark.parametrize("old, new, message", [
    ("vary: {gamma: [1.3, 1.45]}", "vary: {gamma: [0.8, 1.45]}", "gamma = 0.8"),
    ("seeds: 1 ", "seedz: 1 ", "seedz"),
    ("vary: {fuzz: [0.0, 0.3]}", "vary: {fuzz: [0.0, 1.3]}", "fuzz"),
    ("size_study: size ", "size_study: sise ", "stability.size_study = 'sise': no enabled study"),
    ("dt_safety: [0.4, 0.8, 1.2]", "dt_safety: [0.4, 0.8, 2.5]", "dt_safety"),
])
def test_bad_config_stops_the_workflow_before_any_job(tmp_path, old, new, message):
    pytest.importorskip("snakemake")
    copy_workflow(tmp_path)
    cfg = tmp_path / "config" / "quick.yaml"
    text = cfg.read_text()
    assert old in text
    cfg.write_text(text.replace(old, new))
    r = run_snakemake(tmp_path, "-n")
    assert r.returncode != 0
    assert message in r.stdout + r.stderr
    assert not (tmp_path / "results").exists()


def _without_sensitivity_ranges(text):
    """quick.yaml with the sensitivity section's ``ranges`` block cut out (its indented lines)."""
    lines, out, skipping = text.splitlines(), [], False
    for line in lines:
        if line.startswith("  ranges:"):
            skipping = True
            continue
        if skipping and line.startswith("    "):
            continue
        skipping = False
        out.append(line)
    return "\n".join(out) + "\n"


def test_config_without_sensitivity_section_is_valid(tmp_path):
    """A profile that leaves the (optional) sensitivity study out must still validate and plan its runs."""
    pytest.importorskip("snakemake")
    copy_workflow(tmp_path)
    cfg = tmp_path / "config" / "quick.yaml"
    text = cfg.read_text()
    start = text.index("sensitivity:")
    end = text.index("packing_table:")
    cfg.write_text(text[:start] + text[end:])
    r = run_snakemake(tmp_path, "-n")
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    assert "simulate" in r.stdout + r.stderr


def test_enabled_sensitivity_without_ranges_is_refused(tmp_path):
    pytest.importorskip("snakemake")
    copy_workflow(tmp_path)
    cfg = tmp_path / "config" / "quick.yaml"
    cfg.write_text(_without_sensitivity_ranges(cfg.read_text()))
    assert "ranges:" not in cfg.read_text().split("packing_table:")[0].split("sensitivity:")[1]
    r = run_snakemake(tmp_path, "-n", "sensitivity")
    assert r.returncode != 0
    assert "sensitivity.ranges" in r.stdout + r.stderr
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize("packing, message", [
    ({"file": "missing.txt", "shape": "cylinder"}, "studies.own.packing.file = 'missing.txt': file not found"),
    ({"folder": "nowhere", "shape": "box"}, "studies.own.packing.folder = 'nowhere': folder not found"),
    ({"folder": "config", "shape": "box"}, "studies.own.packing.folder = 'config': no packing files"),
    ({"file": "pack.txt"}, "studies.own.packing.shape: not given, and pack.txt carries no specimen shape"),
    ({"file": "pack.txt", "shape": "cylinder", "radius": 1e-3}, "studies.own.packing.radius: not a key of a "
                                                                "study's own packings"),
    ({"file": "pack.txt", "shape": "cylinder", "diameter": 0.01}, "studies.own.packing.diameter: diameter = 0.01 m, "
                                                                  "but the spheres of packing pack.txt span"),
])
def test_bad_own_packing_stops_the_workflow_before_any_job(tmp_path, packing, message):
    """A study's own packings (packing.file / packing.folder) are checked before any job: the key named."""
    pytest.importorskip("snakemake")
    import yaml

    from conftest import REFERENCE

    copy_workflow(tmp_path)
    (tmp_path / "pack.txt").write_text((REFERENCE / "pack_small_r1.0mm.txt").read_text())
    schema = yaml.safe_load((tmp_path / "workflow" / "schemas" / "config.schema.yaml").read_text())
    cfg = {"studies": {"own": {"packing": packing}}, **({"base": "none"} if "base" in schema["properties"] else {})}
    (tmp_path / "config" / "own.yaml").write_text(yaml.safe_dump(cfg))
    r = run_snakemake(tmp_path, "-n", configfile="config/own.yaml")
    assert r.returncode != 0
    assert message in r.stdout + r.stderr, (r.stdout + r.stderr)[-3000:]
    assert not (tmp_path / "results").exists()


def test_the_config_schema_takes_every_registered_packing_method():
    """Every `method` enum of the workflow's schema is the registry's list: a method the command line and
    the studies take is not refused by the schema (nor one refused by the code let through)."""
    import yaml
    from conftest import ROOT
    from jcfpm.specimen import METHODS

    enums = []

    def walk(node, key=""):
        if isinstance(node, dict):
            if key in ("method", "methods") and ("enum" in node or "enum" in node.get("items", {})):
                enums.append(node.get("enum", node.get("items", {}).get("enum")))
            for k, v in node.items():
                walk(v, k)
        elif isinstance(node, list):
            for v in node:
                walk(v, key)

    walk(yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text()))
    assert len(enums) >= 4
    for e in enums:
        assert sorted(e) == sorted(METHODS), e
    # and the cluster requests know every method (a study of a method they lack would fail at planning)
    from jcfpm.studies.resources import MEM_PER_SPHERE, PHI_CELL
    assert set(PHI_CELL) == set(METHODS) and set(MEM_PER_SPHERE) == set(METHODS)
