"""Taylor series of a regime's motion at an instant, and the signs they give its event functions.

The engine settles every event by the first non-zero time derivative of each candidate regime's
event functions (a tie, e.g. both supports of a symmetric crane opening at once, is decided by the
next derivative). Each check is a handful of products of matrices a few coordinates wide, for
hundreds of cases at once: as NumPy's stacked products they cost about a microsecond per case and
product, under the interpreter lock. Compiled with Numba's ``nogil`` they run in one pass per case.
"""

from __future__ import annotations

from math import factorial

import numpy as np

from .._compiled import _real, kernel
from .kernels import _parts


@kernel("f3 f3 f3 f3 f2 f2 f1 i f3")
def _series(Minv, Kr, Cr, fr, r0, r1, t, order, T):
    """z^(k), k = 0 .. max(order, 1), (B, max(order, 1) + 1, nz): r'' = Minv (f(t) - Kr r - Cr r')
    differentiated, the load f0 + f1 t + f2 t^2 (fr (B, nr, 3)), and z = T r."""
    B, nr = r0.shape
    nz = T.shape[1]
    count = max(order + 1, 2)
    out = np.empty((B, count, nz))
    r = np.empty((count, nr))
    rhs = np.empty(nr)
    for b in range(B):
        for i in range(nr):  # (element by element: an array assignment compiles its error path)
            r[0, i], r[1, i] = r0[b, i], r1[b, i]
        tb = t[b]
        for k in range(order - 1):
            for i in range(nr):
                f0, f1, f2 = fr[b, i, 0], fr[b, i, 1], fr[b, i, 2]
                if k == 0:
                    load = f0 + f1 * tb + f2 * (tb * tb)
                elif k == 1:
                    load = f1 + 2 * f2 * tb
                elif k == 2:
                    load = 2 * f2
                else:
                    load = 0.0
                kr, cr = 0.0, 0.0
                for j in range(nr):
                    kr += Kr[b, i, j] * r[k, j]
                    cr += Cr[b, i, j] * r[k + 1, j]
                rhs[i] = load - (kr + cr)
            for i in range(nr):
                acc = 0.0
                for j in range(nr):
                    acc += Minv[b, i, j] * rhs[j]
                r[k + 2, i] = acc
        for k in range(count):
            for m in range(nz):
                acc = 0.0
                for j in range(nr):
                    acc += T[b, m, j] * r[k, j]
                out[b, k, m] = acc
    return out


@kernel("f3 f3 f2 f f2")
def _first_signs(packed, series, weight, rtol, rtol0):
    """Sign of the first non-zero g^(k)(0), k = 0 .. K, of each functional (R, F); see
    :func:`first_signs`. g^(k) = sum_d E_d z^(k + d) + k! D_k; weight (R, K + 1) = tau^k / k!;
    rtol0 (R, F): the cancellation tolerance of g^(0); packed (R, F, 3 nz + 3): E0, E1, E2, D."""
    R, F, nz = packed.shape[0], packed.shape[1], series.shape[2]
    E0, E1, E2, D = _parts(packed, nz)
    K1 = weight.shape[1]
    out = np.empty((R, F))
    out[:] = 0
    g = np.empty(K1)
    mag = np.empty(K1)
    fact = (1.0, 1.0, 2.0)
    for b in range(R):
        for f in range(F):
            for k in range(K1):
                acc, size = 0.0, 0.0
                for m in range(nz):
                    for d in range(3):
                        E = (E0, E1, E2)[d][b, f, m]
                        zk = series[b, k + d, m]
                        acc += E * zk
                        size += abs(E) * abs(zk)
                if k < min(3, D.shape[2]):
                    dk = D[b, f, k] * fact[k]
                    acc += dk
                    size += abs(dk)
                g[k], mag[k] = acc, size
            top = 0.0
            for k in range(K1):
                c = abs(g[k]) * weight[b, k]
                if c != c or c > top:  # (NaN: no coefficient counts)
                    top = c
            for k in range(K1):
                cancel = rtol0[b, f] if k == 0 else rtol
                if abs(g[k]) > cancel * mag[k] + 1e-300 and abs(g[k]) * weight[b, k] > rtol * top:
                    out[b, f] = 1.0 if g[k] > 0 else -1.0
                    break
    return out


def series(Minv, Kr, Cr, fr, r0, r1, t, order: int, T) -> np.ndarray:
    """z^(k) at an instant, k = 0 .. order, (B, order + 1, nz), from the reduced equations of motion."""
    real = [_real(a) for a in (Minv, Kr, Cr, fr, r0, r1, t)]
    return _series(*real, int(order), _real(T))


def regime_series(sys, z, zd, order: int, tau=0.0) -> np.ndarray:
    """z^(k)(tau), k = 0 .. order, (B, order + 1, nz), of a regime system's motion from a state there
    (its equations of motion, :class:`hoistdyn.model.regimes.RegimeSystem`, reduced to the regime)."""
    Mr, Cr, Kr, fr = sys.reduced
    t = np.broadcast_to(np.asarray(tau, float), (len(z),))
    return series(sys.reduced_mass_inverse, Kr, Cr, fr, sys.project(z), sys.project(zd), t, order, sys.T)


def first_signs(packed, series, K: int, tau, rtol: float, rtol0=None) -> np.ndarray:
    """Sign of the first non-zero Taylor coefficient g^(k)(0), k = 0..K, of functionals with
    coefficients E_d (R, F, nz) and D (R, F, 3), side by side in ``packed`` (R, F, 3 nz + 3), on the
    series z^(k) (R, >= K + 3, nz) (R, F).

    A coefficient is zero when it is below ``rtol`` of the magnitude of its own terms (cancellation)
    or when its contribution g^(k) tau^k / k! over the time scale tau (R,) is below ``rtol`` of the
    largest contribution of any order (roundoff left in a rate that is 0, e.g. after an impact).
    ``rtol0`` (R, F), default ``rtol``: the cancellation tolerance of g^(0) alone, per functional.
    """
    k = np.arange(K + 1)
    weight = np.asarray(tau, float)[:, None] ** k[None, :] / np.array([factorial(i) for i in k], float)
    rtol0 = np.full(np.shape(packed)[:2], float(rtol)) if rtol0 is None else np.asarray(rtol0, float)
    real = [_real(a) for a in (packed, series, weight)]
    return _first_signs(*real, float(rtol), _real(rtol0))
