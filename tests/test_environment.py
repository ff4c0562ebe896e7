"""The pinned environments agree with pyproject.toml: the conda environment of every rule
(workflow/envs/jcfpm.yaml) and the lock of the tested set (workflow/envs/requirements.lock), both
written by workflow/envs/lock.py."""
import tomllib
from pathlib import Path

import yaml
from packaging.requirements import Requirement

ROOT = Path(__file__).resolve().parents[1]
META = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def _norm(name):
    return name.lower().replace("_", "-")


def _lock():
    out = {}
    for line in (ROOT / "workflow/envs/requirements.lock").read_text().splitlines():
        if line and not line.startswith("#"):
            name, version = line.split("==")
            out[_norm(name)] = version
    return out


def _conda():
    env = yaml.safe_load((ROOT / "workflow/envs/jcfpm.yaml").read_text())
    out = {}
    for dep in env["dependencies"]:
        name, _, version = dep.partition(" =")
        out[_norm(name)] = version
    return out


def test_every_dependency_is_locked_at_a_version_pyproject_allows():
    lock = _lock()
    reqs = [Requirement(r) for r in META["dependencies"] + META["optional-dependencies"]["test"]
            + META["optional-dependencies"]["slurm"]]
    missing = [r.name for r in reqs if _norm(r.name) not in lock]
    assert not missing, f"not in requirements.lock (run python workflow/envs/lock.py): {missing}"
    outside = [f"{r.name}=={lock[_norm(r.name)]} against {r.specifier}" for r in reqs
               if not r.specifier.contains(lock[_norm(r.name)], prereleases=True)]
    assert not outside, outside


def test_conda_environment_pins_every_run_time_dependency_at_the_locked_version():
    lock, conda = _lock(), _conda()
    assert "python" in conda
    for r in (Requirement(x) for x in META["dependencies"]):
        name = _norm(r.name)
        assert name in conda, f"{r.name} missing from workflow/envs/jcfpm.yaml"
        assert conda[name] == lock[name], f"{r.name}: jcfpm.yaml {conda[name]}, requirements.lock {lock[name]}"
    assert "rich" in conda  # the progress bar of jcfpm simulate
