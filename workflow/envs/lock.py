"""Write workflow/envs/requirements.lock and jcfpm.yaml: the versions of the environment the tests passed in.

    python workflow/envs/lock.py          # after `pip install -e ".[test,slurm]"` and a green `python -m pytest`

The lock lists jcfpm's dependencies (pyproject.toml: the run-time ones and the test and slurm extras)
and everything they pull in, as installed (importlib.metadata), one ``name==version`` a line, for
``pip install -r workflow/envs/requirements.lock``.  workflow/envs/jcfpm.yaml (the conda environment
of every rule) pins the same versions of the direct dependencies; tests/test_environment.py checks
that both agree with pyproject.toml.
"""
from __future__ import annotations

import importlib.metadata as md
import platform
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def _name(req):
    return re.split(r"[ <>=!~;\[(]", req.strip(), maxsplit=1)[0].lower().replace("_", "-")


def closure(roots):
    """``{name: version}`` of ``roots`` and every distribution they require (markers that do not hold
    in this interpreter are skipped)."""
    from packaging.requirements import Requirement

    seen, todo = {}, list(roots)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        try:
            dist = md.distribution(name)
        except md.PackageNotFoundError:
            continue
        seen[name] = dist.version
        for r in dist.requires or []:
            req = Requirement(r)
            if req.marker is not None and not req.marker.evaluate({"extra": ""}):
                continue
            todo.append(_name(req.name))
    return dict(sorted(seen.items()))


def direct_dependencies():
    """The names of pyproject.toml's dependencies and its test and slurm extras."""
    import tomllib

    meta = tomllib.loads((HERE.parents[1] / "pyproject.toml").read_text())["project"]
    reqs = list(meta["dependencies"])
    for extra in ("test", "slurm"):
        reqs += meta["optional-dependencies"][extra]
    return sorted({_name(r) for r in reqs})


#: conda-forge's name where it is not the PyPI one
CONDA_NAMES = {}


def run_time_dependencies():
    """The names of pyproject.toml's run-time dependencies (what a rule's job imports)."""
    import tomllib

    meta = tomllib.loads((HERE.parents[1] / "pyproject.toml").read_text())["project"]
    return sorted({_name(r) for r in meta["dependencies"]})


def conda_env(versions):
    """workflow/envs/jcfpm.yaml: the run-time dependencies at the tested versions."""
    py = ".".join(platform.python_version_tuple()[:2])
    lines = ["# Software of every rule (snakemake --sdm conda), at the versions the test suite passed with",
             "# (workflow/envs/requirements.lock; both written by `python workflow/envs/lock.py`). The jcfpm",
             "# package itself is imported from this repository (the Snakefile puts its folder on sys.path),",
             "# so jobs on a cluster need only these.",
             "channels:", "  - conda-forge", "dependencies:", f"  - python ={py}"]
    lines += [f"  - {CONDA_NAMES.get(n, n)} ={versions[n]}" for n in run_time_dependencies()]
    return "\n".join(lines) + "\n"


def main():
    versions = closure(direct_dependencies())
    lines = [f"# tested set: python {platform.python_version()} on {platform.machine()}; "
             f"written by workflow/envs/lock.py", *[f"{k}=={v}" for k, v in versions.items()]]
    (HERE / "requirements.lock").write_text("\n".join(lines) + "\n")
    (HERE / "jcfpm.yaml").write_text(conda_env(versions))
    print(f"{HERE / 'requirements.lock'}: {len(versions)} distributions; {HERE / 'jcfpm.yaml'}", file=sys.stderr)


if __name__ == "__main__":
    main()
