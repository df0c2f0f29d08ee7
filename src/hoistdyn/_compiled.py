"""One set of Numba compile options and argument conversions for every compiled kernel of hoistdyn,
the register of the kernels that Python calls, with their argument types, and the one search for a
knot that kernels of two stages share (the girder's mode shapes, the RK4 family's cubic pieces).

Below every stage: it imports nothing of hoistdyn. ``nogil`` lets a sweep's threads run the kernels
side by side; ``cache`` keeps the compiled code between runs. Kernels allocate with ``np.empty`` and
call none of NumPy's searchsorted, max, zeros, full, arange or ones: Numba compiles its own version
of each anew in every process, seconds of a first run (a test keeps them out).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.core import types as nbtypes

# (no_cfunc_wrapper: no kernel is passed as a first-class function, so the C wrapper that would
# need is not compiled)
_JIT = {"nogil": True, "cache": True, "fastmath": False, "no_cfunc_wrapper": True}

# The wrappers give each kernel one argument type (int64 indices, float64 times, complex128
# exponents, contiguous and writeable: Numba types a read-only array apart), so Numba compiles,
# and caches, a single version of each.
_ONE_LAYOUT = ("C", "W")


def _as(a, dtype) -> np.ndarray:
    """``a`` as a C-contiguous, writeable array of ``dtype``: itself when it is one already (checked
    in a fifth of np.require's time; a sweep converts some 30,000 arguments), else np.require's copy."""
    if type(a) is np.ndarray and a.dtype == dtype and a.flags.c_contiguous and a.flags.writeable:
        return a
    return np.require(a, dtype, _ONE_LAYOUT)


def _index(a) -> np.ndarray:
    return _as(a, np.int64)


def _real(a) -> np.ndarray:
    return _as(a, np.float64)


def _complex(a) -> np.ndarray:
    return _as(a, np.complex128)


def nested(function):
    """A kernel that only other kernels call: compiled with :data:`_JIT` once, as a function of its
    own, and without the wrapper that Python would call it through (that wrapper is a tenth of a
    first run's compiling). Numba's ``inline="always"`` would type and lower its body again at every
    call site; LLVM still inlines the small ones where it pays."""
    return njit(**_JIT, no_cpython_wrapper=True)(function)


# Orders and counts passed to a nested function as these, not as int literals: Numba would compile
# that function once more for each literal value it meets (seconds of a first run's compiling).
_0, _1, _2 = np.int64(0), np.int64(1), np.int64(2)


@nested
def pieces_before(knots, lo, hi, t):
    """The number of knots[lo:hi] (ascending) at or before t, less one: the piece that holds t, as
    ``np.searchsorted(knots[lo:hi], t, side="right") - 1`` (NaN t after every knot). A bisection
    written out, for NumPy's searchsorted takes half a second to compile in every process."""
    a, b = lo, hi
    while a < b:
        mid = (a + b) >> 1
        if t < knots[mid]:
            b = mid
        else:
            a = mid + 1
    return a - lo - 1


#: every kernel that Python calls, with the argument types its wrapper gives it (:func:`kernel`);
#: the kernels they call are compiled with them
KERNELS: list[tuple[object, tuple]] = []

_DTYPES = {"f": nbtypes.float64, "i": nbtypes.int64, "c": nbtypes.complex128, "?": nbtypes.boolean}


def argument_types(spec: str) -> tuple:
    """Numba's argument types of a spec such as ``"c2 f3 i1 f i ?"``: a letter alone is a scalar
    (f float64, i int64, c complex128, ? bool), a letter and a digit a C-contiguous, writeable array
    of that many dimensions (what :func:`_real`, :func:`_index` and :func:`_complex` give)."""
    out = []
    for token in spec.split():
        dtype = _DTYPES[token[0]]
        out.append(dtype if len(token) == 1 else nbtypes.Array(dtype, int(token[1:]), "C"))
    return tuple(out)


def kernel(spec: str, **options):
    """A kernel that Python calls: compiled with :data:`_JIT` (and ``options``) when first called,
    and registered in :data:`KERNELS` with its argument types (``spec``, see
    :func:`argument_types`), so that every kernel can be compiled ahead, side by side on the
    machine's cores (:func:`hoistdyn.engine.precompile.compile_kernels`)."""

    def register(function):
        dispatcher = njit(**options, **_JIT)(function)
        KERNELS.append((dispatcher, argument_types(spec)))
        return dispatcher

    return register
