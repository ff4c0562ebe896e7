"""All numba flags in one place (PySDM style).

``JIT_FLAGS`` is for serial kernels, ``PAR_FLAGS`` for kernels with ``prange``.
``cache=True`` stores the machine code next to the sources, so a second process
starts simulating within seconds.  ``fastmath`` stays off: it would let LLVM
reorder sums and break bitwise reproducibility.

Threading layer: OpenMP, else numba's own workqueue, TBB last.  With the TBB layer
found on this kind of machine every parallel launch leaked about 7 kB and slowed down
as the process aged (benchmarks/results/profile_step.json); a user's
``NUMBA_THREADING_LAYER`` still wins.
"""
import os

import numba

if "NUMBA_THREADING_LAYER" not in os.environ and "NUMBA_THREADING_LAYER_PRIORITY" not in os.environ:
    numba.config.THREADING_LAYER_PRIORITY = ["omp", "workqueue", "tbb"]

JIT_FLAGS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy")
PAR_FLAGS = dict(JIT_FLAGS, parallel=True)
