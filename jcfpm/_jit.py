"""All numba flags in one place (PySDM style).

``JIT_FLAGS`` is for serial kernels, ``PAR_FLAGS`` for kernels with ``prange``.
``cache=True`` stores the machine code next to the sources, so a second process
starts simulating within seconds.  ``fastmath`` stays off: it would let LLVM
reorder sums and break bitwise reproducibility.
"""
JIT_FLAGS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy")
PAR_FLAGS = dict(JIT_FLAGS, parallel=True)
