"""Test set-up: tiny scenes run on one numba thread (parallel launches cost more than they save
on a few spheres and stall when another process holds the second core)."""
import shutil
import subprocess
import sys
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


def run_snakemake(cwd, *args, configfile="config/quick.yaml"):
    return subprocess.run([sys.executable, "-m", "snakemake", "--configfile", configfile, "-j2", *args],
                          cwd=cwd, capture_output=True, text=True, timeout=900)


@pytest.fixture(autouse=True)
def one_numba_thread():
    numba.set_num_threads(1)
    yield


@pytest.fixture
def reference_dir():
    if not REFERENCE.exists():
        pytest.skip(f"Yade reference data not found at {REFERENCE}")
    return REFERENCE
