"""Where the compiled kernels go (jcfpm.core.jit.cache_dir): a user's or a cluster profile's
NUMBA_CACHE_DIR, keyed by the kernel sources; a read-only installation falls back to the user's cache."""
import os
import subprocess
import sys

from jcfpm.core import jit


def test_numba_cache_dir_from_the_environment_keeps_the_source_key(tmp_path):
    got = jit.cache_dir({"NUMBA_CACHE_DIR": str(tmp_path)})
    assert got == str(tmp_path / f"jcfpm-{jit.cache_key()}")


def test_package_cache_when_nothing_is_set():
    pkg = jit.Path(jit.__file__).resolve().parents[1]
    assert jit.cache_dir({}) == str(pkg / "__pycache__" / f"numba-{jit.cache_key()}")


def test_read_only_package_falls_back_to_the_user_cache(tmp_path, monkeypatch):
    pkg = jit.Path(jit.__file__).resolve().parents[1]
    monkeypatch.setattr(jit.os, "access", lambda path, mode: False)  # as for a shared, read-only install
    got = jit.cache_dir({"XDG_CACHE_HOME": str(tmp_path)})
    assert got == str(tmp_path / "jcfpm" / f"numba-{jit.cache_key()}") and not got.startswith(str(pkg))


def test_a_fresh_process_compiles_into_numba_cache_dir(tmp_path):
    code = "import numba, jcfpm.core.jit; print(numba.config.CACHE_DIR)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}).stdout.strip()
    assert out == str(tmp_path / f"jcfpm-{jit.cache_key()}")
