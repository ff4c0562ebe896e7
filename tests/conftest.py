"""Test set-up: tiny scenes run on one numba thread (parallel launches cost more than they save
on a few spheres and stall when another process holds the second core)."""
import atexit
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numba
import pytest

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "data" / "yade"  # the Yade reference files the tests need (README there)


def copy_workflow(dest):
    """Copy the Snakefile, workflow/ and config/ into ``dest`` (jcfpm itself is the installed package)."""
    shutil.copy(ROOT / "Snakefile", dest)
    shutil.copytree(ROOT / "workflow", Path(dest) / "workflow")
    shutil.copytree(ROOT / "config", Path(dest) / "config")
    return Path(dest)


def _local_snakemake_env():
    """The environment of the tests' (local) Snakemake runs.  Snakemake loads every installed executor
    plugin when it starts, and the SLURM plugin then asks ``scontrol show config`` for the cluster's
    MinJobAge: on a machine with the SLURM client installed but no controller running (``.ci/slurm``
    leaves its packages behind) that call waits about 9 s before it fails, at every start.  A stand-in
    ``scontrol`` first on the PATH fails at once; these runs do not use SLURM."""
    global _ENV
    if _ENV is None:
        _ENV = dict(os.environ)
        if shutil.which("scontrol") is not None:
            stub = Path(tempfile.mkdtemp(prefix="jcfpm-tests-bin-"))
            atexit.register(shutil.rmtree, stub, ignore_errors=True)
            (stub / "scontrol").write_text("#!/bin/sh\nexit 1\n")
            (stub / "scontrol").chmod(0o755)
            _ENV["PATH"] = f"{stub}{os.pathsep}{_ENV.get('PATH', '')}"
    return _ENV


_ENV = None


def run_snakemake(cwd, *args, configfile="config/quick.yaml"):
    return subprocess.run([sys.executable, "-m", "snakemake", "--configfile", configfile, "-j2", *args],
                          cwd=cwd, capture_output=True, text=True, timeout=900, env=_local_snakemake_env())


@pytest.fixture(autouse=True)
def one_numba_thread():
    numba.set_num_threads(1)
    yield


@pytest.fixture
def reference_dir():
    if not REFERENCE.exists():
        pytest.skip(f"Yade reference data not found at {REFERENCE}")
    return REFERENCE
