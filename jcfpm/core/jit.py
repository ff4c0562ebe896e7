"""All numba flags in one place (PySDM style).

``JIT_FLAGS`` is for serial kernels, ``PAR_FLAGS`` for kernels with ``prange``.
``cache=True`` stores the machine code (in ``__pycache__/numba-<hash of the kernel
sources>``, or a folder of ``NUMBA_CACHE_DIR``: :func:`cache_dir`), so a second process starts simulating within seconds.  ``fastmath`` stays off: it would let LLVM
reorder sums and break bitwise reproducibility.

Threading layer: OpenMP, else numba's own workqueue, TBB last.  With the TBB layer
found on this kind of machine every parallel launch leaked about 7 kB and slowed down
as the process aged (benchmarks/results/profile_step.json); a user's
``NUMBA_THREADING_LAYER`` still wins.
"""
import hashlib
import os
from pathlib import Path

import llvmlite.binding as _llvm
import numba

# Numba invalidates a cached function only when its own file changes, not when a kernel it
# calls from another file does (a law's run_steps calls the core's integrator): a stale cache
# then runs old physics.  Keying the cache folder on the sources of every module of the
# package that defines a kernel (found by "@njit", so a new law or scene is covered without a
# list to keep) makes any edit recompile everything, also inside a user's NUMBA_CACHE_DIR.
def kernel_files(package=Path(__file__).resolve().parents[1]):
    """The package's source files that the cache key covers: every module of every subpackage that
    defines a kernel (its source holds ``@njit``), and this file (the flags)."""
    return [p for p in sorted(package.rglob("*.py"))
            if b"@njit" in p.read_bytes() or p == Path(__file__).resolve()]


def cache_key(package=Path(__file__).resolve().parents[1]):
    """16 hex digits of the SHA-256 of :func:`kernel_files` (their paths and sources)."""
    h = hashlib.sha256()
    for path in kernel_files(package):
        h.update(str(path.relative_to(package)).encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def cache_dir(environ=os.environ, package=Path(__file__).resolve().parents[1]):
    """Where the compiled kernels are kept: ``jcfpm-<cache_key>`` inside ``$NUMBA_CACHE_DIR`` when it
    is set (a cluster's shared or node-local folder: the Snakefile sets it from the config key
    ``numba_cache_dir``), else ``numba-<cache_key>`` in the package's ``__pycache__``, or in
    ``$XDG_CACHE_HOME/jcfpm`` (``~/.cache/jcfpm``) where the package folder is read-only (an
    installation shared by many users).  The key is in every case, so an edited kernel never
    meets machine code compiled from the old source."""
    key = cache_key(package)
    if environ.get("NUMBA_CACHE_DIR"):
        return str(Path(environ["NUMBA_CACHE_DIR"]) / f"jcfpm-{key}")
    if os.access(package, os.W_OK):
        return str(package / "__pycache__" / f"numba-{key}")
    home = Path(environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return str(home / "jcfpm" / f"numba-{key}")


numba.config.CACHE_DIR = cache_dir()

if "NUMBA_THREADING_LAYER" not in os.environ and "NUMBA_THREADING_LAYER_PRIORITY" not in os.environ:
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "workqueue", "tbb"]

# The law's chunked kernel (jcfpm.laws.jcfpm.interaction_forces) vectorises only if LLVM may check
# at run time that its 32 buffer rows and its arrays do not overlap: numba marks no array argument
# noalias, and LLVM's default allows 8 such checks per loop ("loop not vectorized: too many memory
# checks needed").  The checks run once per loop entry (a chunk of 64 interactions).  These are
# process-wide LLVM options: other numba code compiled in the same process may vectorise more
# (an option an LLVM version does not know is ignored with a message, not fatal).
# The leapfrog (jcfpm.core.integrate) on flat views of the (n, 3) arrays needs more run-time
# assumptions on its strides than the default 16 ("too many SCEV assumptions").
for _opt in ("--runtime-memory-check-threshold=1000", "--vectorize-memory-check-threshold=1000",
             "--memory-check-merge-threshold=1000", "--vectorize-scev-check-threshold=1000"):
    _llvm.set_option("jcfpm", _opt)

JIT_FLAGS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy")
PAR_FLAGS = dict(JIT_FLAGS, parallel=True)
