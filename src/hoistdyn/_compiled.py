"""One set of Numba compile options and argument conversions for every compiled kernel of hoistdyn.

Below every stage: it imports nothing of hoistdyn. ``nogil`` lets a sweep's threads run the kernels
side by side; ``cache`` keeps the compiled code between runs.
"""

from __future__ import annotations

import numpy as np

_JIT = {"nogil": True, "cache": True, "fastmath": False}

# The wrappers give each kernel one argument type (int64 indices, float64 times, contiguous), so
# Numba compiles, and caches, a single version of each.


def _index(a) -> np.ndarray:
    return np.ascontiguousarray(a, np.int64)


def _real(a) -> np.ndarray:
    return np.ascontiguousarray(a, np.float64)
