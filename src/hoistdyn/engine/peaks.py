"""The 1-D peak search's refinement and polish, compiled (Numba ``nogil``), for both kinds of family.

:func:`hoistdyn.engine.search.maximize` scans a grid and keeps the intervals whose bound may hold a
value above their group's best; these kernels then split them until none can, and polish each
group's best by Newton. They are the one implementation of those loops: the closed form's
exponential polynomials (:class:`hoistdyn.engine.expoly.ExpPolyFamily`) and the RK4 solver's
piecewise cubics both come as arrays (:func:`family_arrays`) and are evaluated by a kind switch, so
one compiled search serves both (a compiled evaluation passed in as an argument would be compiled
again in every new process: Numba's cache misses on it).

The searches run one level at a time over all intervals, as the NumPy loops they replace did: each
level's threshold is the group's best at its start, children are listed left halves first, and
among equal values for one function the first in order wins, so the results are those of the NumPy
loops, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .._compiled import _JIT, _0, _1, _2, _index, _real, kernel, nested, pieces_before
from .kernels import _exp, _key_count, _point, _poly, _top

EXPPOLY, CUBICS = 0, 1


@nested
def _order_range(first, count):
    """The derivative orders first .. first + count - 1 (int64), as np.arange but without its
    compiling."""
    out = np.empty(count, np.int64)
    for i in range(count):
        out[i] = first + i
    return out


@nested
def _cubic(kn, koff, cf, poff, b, f, t, order):
    """g^(order)(t) of function f of case b, a piecewise cubic (Taylor coefficients per piece)."""
    k0, n = koff[b], poff[b + 1] - poff[b]
    # the piece: the last knot at or before t (clipped to the pieces)
    j = min(max(pieces_before(kn, k0, koff[b + 1], t), 0), n - 1)
    u = t - kn[k0 + j]
    c = cf[f, poff[b] + j]
    fact = (1.0, 1.0, 2.0, 6.0)
    out = 0.0
    for i in range(3, order - 1, -1):
        out = out * u + c[i] * (fact[i] / fact[i - order])
    return out


@nested
def _orders(kind, lam, w, p, kn, koff, cf, poff, b, f, t, orders, out):
    """g^(k)(t) of function f of case b for each order k of ``orders`` into out[q, 0]."""
    if kind == CUBICS:
        for q in range(len(orders)):
            out[q, 0] = _cubic(kn, koff, cf, poff, b, f, t, orders[q])
    else:
        _point(lam, w, p, b, f, _1, t, orders, out[:, :])  # (a view, as _points passes: one compile)


@nested
def _hermite_max(va, vc, da, dc, h):
    """The largest value on [0, h] of the cubic with values va, vc and slopes da, dc at its ends, and
    where it is (as a fraction of h).

    In s = t / h: H(s) = A s^3 + B s^2 + C s + va; its critical points are the roots of
    3 A s^2 + 2 B s + C (the stable quadratic formula), evaluated where they fall inside [0, 1].
    """
    C = h * da
    B = 3 * (vc - va) - h * (2 * da + dc)
    A = 2 * (va - vc) + h * (da + dc)
    out = _top(va, vc)
    where = 1.0 if vc > va else 0.0
    disc = B * B - 3 * A * C
    q = -(B + math.copysign(math.sqrt(max(disc, 0.0)), B))
    for i in range(3):  # (a zero denominator gives no point inside (0, 1))
        if i == 0:
            s = q / (3 * A) if A != 0 else 0.0
        elif i == 1:
            s = C / q if q != 0 else 0.0
        else:  # A = 0: a quadratic
            s = -C / (2 * B) if B != 0 else 0.0
        if not (disc >= 0 and s > 0 and s < 1):
            s = 0.0
        v = ((A * s + B) * s + C) * s + va
        if v > out:
            out, where = v, s
    return out, where


@nested
def _shared_slopes(lam, w, p, b, f, a, c, ends, da, dc):
    """g' at both ends of every interval into da and dc, the ends taken in the order ``ends``
    (k < N: c[k], else a[k - N]): where the case and the time repeat, the products
    exp(lambda_j t) lambda_j are those of the end before (each slope the same number, to the bit,
    as :func:`hoistdyn.engine.kernels._point` gives)."""
    N, m = len(b), lam.shape[1]
    e1 = np.empty(m, np.complex128)
    cur_b, cur_t = -1, 0.0
    for k in range(2 * N):
        end = ends[k]
        i = end if end < N else end - N
        bi = b[i]
        t = c[i] if end < N else a[i]
        if bi != cur_b or t != cur_t:
            for j in range(m):
                e1[j] = _exp(lam[bi, j] * t)
                e1[j] *= lam[bi, j]
            cur_b, cur_t = bi, t
        g = _poly(p, bi, f[i], t, _1)
        for j in range(m):
            g += (w[bi, f[i], j] * e1[j]).real
        if end < N:
            dc[i] = g
        else:
            da[i] = g


@kernel("i c2 c3 f3 f1 i1 f3 i1 f1 f2 f2 f2 i2 i1 i1 f1 f1 f1 f1 f1 f1 ? i1 f f i")
def _refine(
    kind,
    lam,
    w,
    p,
    kn,
    koff,
    cf,
    poff,
    step,
    best,
    best_t,
    scale,
    key,
    b,
    f,
    a,
    c,
    va,
    vc,
    bd,
    b4,
    hermite,
    ends,
    rtol,
    ttol,
    levels,
):
    """Split the candidate intervals (b, f, [a, c], g(a), g(c), sup|g''|, sup|g''''|) until none can
    hold a value above its group's best (key[b, f]) by rtol scale[b, f]; best and best_t are raised
    in place. See :func:`hoistdyn.engine.search._refine_1d`.

    ends (2 N): the order in which to take the slopes at the intervals' ends (:func:`refine`;
    empty: interval by interval, the kind of family's own way)."""
    gtop = np.empty(_key_count(key.reshape(-1)))
    gtop[:] = -np.inf
    for i in range(key.shape[0]):
        for j in range(key.shape[1]):
            if key[i, j] >= 0 and best[i, j] > gtop[key[i, j]]:
                gtop[key[i, j]] = best[i, j]
    jet = np.empty((2, 1))
    value, value_slope = _order_range(_0, _1), _order_range(_0, _2)
    N = len(b)
    da, dc = np.empty(N), np.empty(N)
    if hermite and kind == EXPPOLY and len(ends) == 2 * N:
        _shared_slopes(lam, w, p, b, f, a, c, ends, da, dc)
    elif hermite:
        for i in range(N):
            _orders(kind, lam, w, p, kn, koff, cf, poff, b[i], f[i], c[i], value_slope, jet)
            dc[i] = jet[1, 0]
        for i in range(N):
            # neighbouring grid intervals share a point: its slope is evaluated once
            if i > 0 and b[i] == b[i - 1] and f[i] == f[i - 1] and a[i] == c[i - 1]:
                da[i] = dc[i - 1]
                continue
            _orders(kind, lam, w, p, kn, koff, cf, poff, b[i], f[i], a[i], value_slope, jet)
            da[i] = jet[1, 0]
    for _ in range(levels):
        top = gtop.copy()  # the threshold of this level: each group's best at its start
        N = len(b)
        # children: left halves in 0 .. K - 1, right halves in K .. 2 K - 1 (K known at the end)
        L = np.empty((N, 8))
        Rt = np.empty((N, 8))
        Li = np.empty((N, 2), np.int64)
        K = 0
        for i in range(N):
            bi, fi, ai, ci = b[i], f[i], a[i], c[i]
            wi = ci - ai
            ub = _top(va[i], vc[i]) + bd[i] * wi**2 / 8
            at = 0.5
            if hermite:
                hmax, at = _hermite_max(va[i], vc[i], da[i], dc[i], wi)
                ub = -_top(-ub, -(hmax + b4[i] * wi**4 / 384))
            thr = top[key[bi, fi]] + rtol * scale[bi, fi]
            if not (ub > thr and wi > ttol * max(ci, step[bi]) and math.isfinite(ub)):
                continue
            if hermite:
                m = ai + min(max(at, 0.125), 0.875) * (ci - ai)
                _orders(kind, lam, w, p, kn, koff, cf, poff, bi, fi, m, value_slope, jet)
            else:
                m = 0.5 * (ai + ci)
                _orders(kind, lam, w, p, kn, koff, cf, poff, bi, fi, m, value, jet)
                jet[1, 0] = 0.0
            vm, dm = jet[0, 0], jet[1, 0]
            if vm > best[bi, fi]:
                best[bi, fi], best_t[bi, fi] = vm, m
                g = key[bi, fi]
                if vm > gtop[g]:
                    gtop[g] = vm
            Li[K, 0], Li[K, 1] = bi, fi
            L[K, 0], L[K, 1], L[K, 2], L[K, 3] = ai, m, va[i], vm
            L[K, 4], L[K, 5], L[K, 6], L[K, 7] = da[i], dm, bd[i], b4[i]
            Rt[K, 0], Rt[K, 1], Rt[K, 2], Rt[K, 3] = m, ci, vm, vc[i]
            Rt[K, 4], Rt[K, 5], Rt[K, 6], Rt[K, 7] = dm, dc[i], bd[i], b4[i]
            K += 1
        if K == 0:
            return
        b, f = np.empty(2 * K, np.int64), np.empty(2 * K, np.int64)
        a, c, va, vc = np.empty(2 * K), np.empty(2 * K), np.empty(2 * K), np.empty(2 * K)
        da, dc, bd, b4 = np.empty(2 * K), np.empty(2 * K), np.empty(2 * K), np.empty(2 * K)
        for half in range(2):
            S = L if half == 0 else Rt
            for k in range(K):
                i = half * K + k
                b[i], f[i] = Li[k, 0], Li[k, 1]
                a[i], c[i], va[i], vc[i] = S[k, 0], S[k, 1], S[k, 2], S[k, 3]
                da[i], dc[i], bd[i], b4[i] = S[k, 4], S[k, 5], S[k, 6], S[k, 7]


@kernel("i c2 c3 f3 f1 i1 f3 i1 f1 f2 f2 f1 i1 i1 i")
def _polish(kind, lam, w, p, kn, koff, cf, poff, step, best, best_t, hi, b, f, steps):
    """Newton on g' = 0 from best_t[b, f] of each listed function, each step capped at the grid step
    and kept within [0, hi[b]] if it does not lower g, at most ``steps`` steps: one that leaves t
    where it is (no step, or one not kept) ends it, a fixed point where the next would take the same
    values; best, best_t updated in place."""
    d, v0 = np.empty((2, 1)), np.empty((1, 1))
    slope_curvature, value = _order_range(_1, _2), _order_range(_0, _1)
    for i in range(len(b)):
        bi, fi = b[i], f[i]
        t, v = best_t[bi, fi], best[bi, fi]
        moving = True
        for _ in range(steps):
            if not moving:  # (a fixed point: every further step would take the same values)
                continue
            _orders(kind, lam, w, p, kn, koff, cf, poff, bi, fi, t, slope_curvature, d)
            g1, g2 = d[0, 0], d[1, 0]
            s = -g1 / g2 if g2 < 0 else 0.0
            cap = step[bi]
            tn = t + min(max(s, -cap), cap)
            tn = min(max(tn, 0.0), hi[bi])
            _orders(kind, lam, w, p, kn, koff, cf, poff, bi, fi, tn, value, v0)
            t_was = t
            if v0[0, 0] >= v:
                t, v = tn, v0[0, 0]
            moving = t != t_was
        best[bi, fi], best_t[bi, fi] = v, t


@njit(**_JIT)  # (for the tests alone: no run calls it, so compile_kernels leaves it out)
def _hermite_maxima(va, vc, da, dc, h):
    out, where = np.empty(len(va)), np.empty(len(va))
    for i in range(len(va)):
        out[i], where[i] = _hermite_max(va[i], vc[i], da[i], dc[i], h[i])
    return out, where


def hermite_max(va, vc, da, dc, h) -> tuple[np.ndarray, np.ndarray]:
    """The largest value on [0, h] of each cubic with values va, vc and slopes da, dc at its ends,
    and where it is (as a fraction of h): (value, where), each (N,)."""
    va, vc, da, dc, h = np.broadcast_arrays(*(np.asarray(x, float) for x in (va, vc, da, dc, h)))
    return _hermite_maxima(*(_real(x.ravel()) for x in (va, vc, da, dc, h)))


def family_arrays(fam) -> tuple:
    """(kind, lam, w, p, knots, knot offsets, pieces, piece offsets) of a family for the kernels
    (the other kind's arrays empty), built once per family."""
    cached = fam.__dict__.get("_peak_arrays")
    if cached is not None:
        return cached
    if hasattr(fam, "lam"):
        none = (np.zeros(0), np.zeros(1, np.int64), np.zeros((0, 0, 4)), np.zeros(1, np.int64))
        out = (EXPPOLY, fam.lam, fam.w, fam.p, *none)
    else:
        kn = np.concatenate(fam.knots) if fam.knots else np.zeros(0)
        koff = np.concatenate([[0], np.cumsum([len(k) for k in fam.knots])]).astype(np.int64)
        cf = np.ascontiguousarray(np.concatenate(fam.coefs, axis=1), np.float64)
        poff = np.concatenate([[0], np.cumsum([c.shape[1] for c in fam.coefs])]).astype(np.int64)
        out = (
            CUBICS,
            np.zeros((1, 0), complex),
            np.zeros((1, 1, 0), complex),
            np.zeros((1, 1, 1)),
            kn,
            koff,
            cf,
            poff,
        )
    fam.__dict__["_peak_arrays"] = out
    return out


def refine(fam, best, best_t, scale, key, b, f, a, c, va, vc, bd, b4, hermite, rtol, ttol, levels):
    """Compiled :func:`hoistdyn.engine.search._refine_1d` (best, best_t (B, F) raised in place).

    An exponential polynomial's slopes at the intervals' ends are taken sorted by case and grid
    point, so that the read-outs whose intervals meet at one instant share its exponentials (1.3 to
    1.75 slopes per distinct instant in the built-in sweeps); the grid point only orders them, the
    times themselves are compared."""
    arrays = family_arrays(fam)
    ends = np.zeros(0, np.int64)
    if hermite and arrays[0] == EXPPOLY and len(b):
        rows = np.concatenate([b, b])
        point = np.rint(np.concatenate([c, a]) / fam.step[rows])
        ends = np.argsort(rows * 2.0**32 + point)
    _refine(
        *arrays,
        _real(fam.step),
        best,
        best_t,
        _real(scale),
        _index(key),
        _index(b),
        _index(f),
        *(_real(x) for x in (a, c, va, vc, bd)),
        _real(b4),
        bool(hermite),
        _index(ends),
        float(rtol),
        float(ttol),
        int(levels),
    )


def polish(fam, best, best_t, hi, b, f, steps: int = 3) -> None:
    """Compiled Newton polish of the listed maxima (best, best_t (B, F) updated in place)."""
    _polish(*family_arrays(fam), _real(fam.step), best, best_t, _real(hi), _index(b), _index(f), int(steps))
