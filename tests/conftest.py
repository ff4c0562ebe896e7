"""Test set-up: tiny scenes run on one numba thread (parallel launches cost more than they save
on a few spheres and stall when another process holds the second core)."""
from pathlib import Path

import numba
import pytest

REFERENCE = Path(__file__).resolve().parents[1].parent / "shared" / "reference" / "yade"


@pytest.fixture(autouse=True)
def one_numba_thread():
    numba.set_num_threads(1)
    yield


@pytest.fixture
def reference_dir():
    if not REFERENCE.exists():
        pytest.skip(f"Yade reference data not found at {REFERENCE}")
    return REFERENCE
