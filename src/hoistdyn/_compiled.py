"""One set of Numba compile options and argument conversions for every compiled kernel of hoistdyn.

Below every stage: it imports nothing of hoistdyn. ``nogil`` lets a sweep's threads run the kernels
side by side; ``cache`` keeps the compiled code between runs.
"""

from __future__ import annotations

import numpy as np

_JIT = {"nogil": True, "cache": True, "fastmath": False}

# The wrappers give each kernel one argument type (int64 indices, float64 times, complex128
# exponents, contiguous and writeable: Numba types a read-only array apart), so Numba compiles,
# and caches, a single version of each.
_ONE_LAYOUT = ("C", "W")


def _index(a) -> np.ndarray:
    return np.require(a, np.int64, _ONE_LAYOUT)


def _real(a) -> np.ndarray:
    return np.require(a, np.float64, _ONE_LAYOUT)


def _complex(a) -> np.ndarray:
    return np.require(a, np.complex128, _ONE_LAYOUT)
