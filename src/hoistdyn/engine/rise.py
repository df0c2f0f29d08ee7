"""The first rise of event functions through zero, compiled: the engine's event search.

Each event is ``min(g_2e, g_2e+1)`` of an exponential polynomial family (F = 2 E functions, a
single function listed twice); it is negative at its start ``lo`` and the search returns the first
tau in (lo, hi] where it reaches 0 (both functions >= 0). The guarantee is the one of
:mod:`hoistdyn.engine.search`: on an interval of width h, g <= max(g_a, g_b) + M_2 h^2 / 8 with
M_2 >= sup |g''| there, so an interval that this bound keeps below zero (for either function) holds
no root, and the others are split until the root is certain to TTOL.

One case at a time, in time order: grid windows from lo (32 intervals, doubling to 4096: most
regimes end early), each event's intervals scanned left to right, and the first interval the bound
cannot clear split depth first, left half first, so the first root found is the earliest. A case
stops at the window in which any of its events occurs: that event is exact, and so is any other in
the same window; later ones (which end no regime) are left at inf. :func:`start_after_ties` gives
``lo`` for an event that is 0 at the start of its regime (its element has just switched). Compiled
with Numba's ``nogil``, a batch's search runs outside the interpreter lock, and a case's roots do
not depend on the other cases of its batch.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .._compiled import _0, _1, _2, _real, kernel, nested
from .kernels import _bound, _exp, _grid_row, _poly, _taylor_bound
from .search import MAX_LEVELS, RTOL, TTOL

#: grids on which the interval bound is this fraction of a function's size (the roots do not depend on it)
EVENT_EPS = 2e-2
#: windows start at this many grid intervals and double up to WINDOW_MAX
WINDOW_START, WINDOW_MAX = 32, 4096
#: Newton iterations on a root bracketed in a monotone interval (it converges in a handful)
NEWTON_ITERATIONS = 60


@nested
def _pair(lam, w, p, r, f0, f1, t):
    """g_f0(t) and g_f1(t) of case r from one exponential per exponent."""
    a, b = _poly(p, r, f0, t, _0), _poly(p, r, f1, t, _0)
    for j in range(lam.shape[1]):
        e = _exp(lam[r, j] * t)
        a += (w[r, f0, j] * e).real
        b += (w[r, f1, j] * e).real
    return a, b


@nested
def _jet(lam, w, p, r, f, t):
    """g_f(t) and g_f'(t) of case r."""
    g, d = _poly(p, r, f, t, _0), _poly(p, r, f, t, _1)
    for j in range(lam.shape[1]):
        e = w[r, f, j] * _exp(lam[r, j] * t)
        g += e.real
        d += (e * lam[r, j]).real
    return g, d


@nested
def _curvature(lam, p, a2, r, f, lo, hi):
    """An upper bound of |g_f''| on [lo, hi] (a2[f, j] = |w_fj| |lambda_j|^2; a growing damped term
    taken at its larger end)."""
    out = _taylor_bound(p, r, f, lo, hi, _2)
    for j in range(lam.shape[1]):
        lr = lam[r, j].real
        out += a2[f, j] * (math.exp(max(lr * lo, lr * hi)) if lr != 0 else 1.0)
    return out


@nested
def _value(lam, w, p, r, f, t, k):
    """g_f^(k)(t) of case r."""
    out = _poly(p, r, f, t, k)
    for j in range(lam.shape[1]):
        lj = lam[r, j]
        e = w[r, f, j] * _exp(lj * t)
        for _ in range(k):
            e *= lj
        out += e.real
    return out


@kernel("c2 c3 f3 f1 f i")
def _tie_starts(lam, w, p, step, rtol, orders):
    B, F = w.shape[0], w.shape[1]
    out = np.empty((B, F // 2))
    out[:] = 0
    start = np.empty(F)  # (both set for each function before they are read)
    neg = np.empty(F, np.bool_)
    for r in range(B):
        h = step[r]
        for f in range(F):
            scale = _bound(lam, w, p, r, f, 0.0, h, _0) + 1e-300
            g0 = _value(lam, w, p, r, f, 0.0, _0)
            neg[f] = g0 < -rtol * scale
            start[f] = 0.0
            if neg[f] or abs(g0) > rtol * scale:
                continue
            for k in range(1, orders + 1):  # the first derivative that is not zero at roundoff
                gk = _value(lam, w, p, r, f, 0.0, k)
                if abs(gk) <= rtol * _bound(lam, w, p, r, f, 0.0, h, k):
                    continue
                if gk < 0:
                    M = _bound(lam, w, p, r, f, 0.0, 0.5 * h, k + 1)
                    num = (k + 1) * abs(gk)
                    start[f] = 0.5 * h if num >= M * h else num / (2 * M if M > 0 else 1.0)
                break
        for e in range(F // 2):
            if not (neg[2 * e] or neg[2 * e + 1]):  # one negative component is enough for the minimum
                out[r, e] = max(start[2 * e], start[2 * e + 1])
    return out


def start_after_ties(fam, rtol: float = 1e-9, orders: int = 4) -> NDArray:
    """Where each event ``min(g_2e, g_2e+1)`` may start its search (B, E).

    An event function that is 0 at tau = 0 (its element has just switched) and leaves zero
    downwards is certainly negative on (0, tau_s] with tau_s from its first non-zero derivative
    g^(k)(0) < 0 and the bound M of |g^(k+1)| over half the family's step h:
    tau_s = (k + 1) |g^(k)(0)| / (2 M), at most h / 2. A value or derivative is zero when it is below
    ``rtol`` of its bound over [0, h]. One negative component is enough for the minimum.
    """
    return _tie_starts(fam.lam, fam.w, fam.p, _real(fam.step), float(rtol), int(orders))


@nested
def _newton(lam, w, p, r, f, lo, hi, h, ttol):
    """The root of g_f increasing on [lo, hi] (g(lo) < 0 <= g(hi)): Newton kept in the bracket."""
    x = hi
    for _ in range(NEWTON_ITERATIONS):
        g0, g1 = _jet(lam, w, p, r, f, x)
        if g0 < 0:
            lo = x
        else:
            hi = x
        step = g0 / g1 if g1 > 0 else 0.0
        # (quadratic convergence: a step below 1e-14 means the next would be at roundoff)
        if abs(step) <= 1e-14 * max(x, h) or g0 == 0 or hi - lo <= ttol * max(hi, h):
            break
        nx = x - step
        x = nx if lo < nx < hi else 0.5 * (lo + hi)
    return x


@nested
def _push(stack, n, a, b, va0, va1, vb0, vb1, depth):
    row = stack[n]
    row[0], row[1], row[2], row[3], row[4], row[5], row[6] = a, b, va0, va1, vb0, vb1, depth


@nested
def _resolve(lam, w, p, a2, r, f0, a, b, va0, va1, vb0, vb1, stack, scale, h, rtol, ttol):
    """The first root of min(g_f0, g_f0+1) in [a, b] (values at the ends given), or inf: split depth
    first, left half first, at most len(stack) - 1 times (``stack``: (levels + 1, 7) scratch)."""
    f1 = f0 + 1
    levels = stack.shape[0] - 1
    s0, s1 = scale[f0], scale[f1]
    _push(stack, 0, a, b, va0, va1, vb0, vb1, 0.0)
    n = 1
    while n:
        n -= 1
        row = stack[n]
        A, Bt, va0, va1, vb0, vb1, depth = row[0], row[1], row[2], row[3], row[4], row[5], row[6]
        if depth >= levels or not min(va0, va1) < 0:  # both >= 0 at its start: the rise is to the left
            continue
        width = Bt - A
        m0 = _curvature(lam, p, a2, r, f0, A, Bt)
        m1 = _curvature(lam, p, a2, r, f1, A, Bt)
        q = width * width / 8
        ub = min(max(va0, vb0) + m0 * q - rtol * s0, max(va1, vb1) + m1 * q - rtol * s1)
        crossing = min(vb0, vb1) >= 0
        small = width <= ttol * max(Bt, h)
        if small and crossing:
            return Bt
        if ub < 0 and not crossing:  # one function stays below zero throughout
            continue
        if small:
            continue
        # a single function rising through the interval with g' > sup|g''| width stays monotone:
        # its root there is unique, so Newton finishes it
        if crossing and va0 == va1 and vb0 == vb1 and _jet(lam, w, p, r, f0, A)[1] > m0 * width:
            return _newton(lam, w, p, r, f0, A, Bt, h, ttol)
        mid = 0.5 * (A + Bt)
        c0, c1 = _pair(lam, w, p, r, f0, f1, mid)
        _push(stack, n, mid, Bt, c0, c1, vb0, vb1, depth + 1)
        _push(stack, n + 1, A, mid, va0, va1, c0, c1, depth + 1)
        n += 2
    return np.inf


@kernel("c2 c3 f3 f1 f2 f1 f f i i i")
def _first_rise(lam, w, p, step, lo, hi, rtol, ttol, levels, w0, w1):
    B, F = w.shape[0], w.shape[1]
    E = F // 2
    out = np.empty((B, E))
    out[:] = np.inf
    V = np.empty((F, w1 + 1))
    tau = np.empty(w1 + 1)
    scale = np.empty(F)
    gb = np.empty((F, w1))
    m = lam.shape[1]
    a2 = np.empty((F, m))
    grow = np.empty((m, w1))
    er, ei = np.empty((m, w1 + 1)), np.empty((m, w1 + 1))  # the grid's exponentials (scratch)
    todo = np.empty(E, np.bool_)
    stack = np.empty((levels + 1, 7))
    for r in range(B):
        if not math.isfinite(hi[r]):
            continue
        any_todo = False
        for e in range(E):
            todo[e] = lo[r, e] < hi[r]
            any_todo |= todo[e]
        if not any_todo:
            continue
        damped = False
        for j in range(m):
            lj = lam[r, j]
            damped |= lj.real != 0
            for f in range(F):
                a2[f, j] = abs(w[r, f, j]) * (lj.real**2 + lj.imag**2)
        h = step[r]
        first = np.inf
        for e in range(E):
            first = min(first, lo[r, e])
        k0 = math.floor(first / h)
        for f in range(F):
            scale[f] = 0.0
        W = w0
        found = False
        while k0 * h < hi[r] and not found:
            n = int(min(W, max(1, math.ceil((hi[r] - k0 * h) / h - 1e-9))))
            start = k0 * h
            _grid_row(lam, w, p, r, start, h, n + 1, V, er, ei, tau)
            last = n  # the interval that holds hi ends exactly at hi
            for i in range(n + 1):
                if tau[i] >= hi[r]:
                    tau[i] = hi[r]
                    for f in range(0, F, 2):
                        V[f, i], V[f + 1, i] = _pair(lam, w, p, r, f, f + 1, hi[r])
                    last = i
                    break
            # the curvature bound of each interval: the exponentials' growth factors once per
            # interval, the polynomial part once per window (it is smooth and usually small)
            if damped:
                for j in range(m):
                    lr = lam[r, j].real
                    for i in range(last):
                        grow[j, i] = math.exp(max(lr * tau[i], lr * tau[i + 1]))
            for f in range(F):
                for i in range(last + 1):
                    scale[f] = max(scale[f], abs(V[f, i]))
                c = _taylor_bound(p, r, f, tau[0], tau[last], _2)
                if damped:
                    for i in range(last):
                        gb[f, i] = c
                    for j in range(m):
                        for i in range(last):
                            gb[f, i] += a2[f, j] * grow[j, i]
                else:
                    for j in range(m):
                        c += a2[f, j]
                    for i in range(last):
                        gb[f, i] = c
            for e in range(E):
                if not todo[e]:
                    continue
                f0, le = 2 * e, lo[r, e]
                for j in range(last):
                    a, b = tau[j], tau[j + 1]
                    if b <= le:
                        continue
                    va0, va1 = V[f0, j], V[f0 + 1, j]
                    if a < le:  # the interval that holds lo starts at lo
                        a = le
                        va0, va1 = _pair(lam, w, p, r, f0, f0 + 1, le)
                    vb0, vb1 = V[f0, j + 1], V[f0 + 1, j + 1]
                    q = (b - a) * (b - a) / 8
                    ub = min(
                        max(va0, vb0) + gb[f0, j] * q - rtol * scale[f0],
                        max(va1, vb1) + gb[f0 + 1, j] * q - rtol * scale[f0 + 1],
                    )
                    if ub < 0 and min(vb0, vb1) < 0:
                        continue
                    root = _resolve(
                        lam, w, p, a2, r, f0, a, b, va0, va1, vb0, vb1, stack, scale, h, rtol, ttol
                    )
                    if root < np.inf:
                        out[r, e] = root
                        todo[e] = False
                        found = True
                        break
            k0 += n
            W = min(2 * W, w1)
    return out


def first_rise(fam, lo: NDArray, hi: NDArray) -> NDArray:
    """First tau in (lo, hi] where ``min(g_2e, g_2e+1)`` reaches 0, for the E events of each case.

    ``fam``: an :class:`~hoistdyn.engine.expoly.ExpPolyFamily` with F = 2 E functions (an event of one
    function lists it twice); each event function is negative at its ``lo`` (B, E). Returns (B, E)
    times: the first event of each case is exact, and so is any other that occurs within the same
    grid window; later ones are left at inf, as are events that do not occur by ``hi`` (B,). The
    grid is the coarsest on which the interval bound is EVENT_EPS of each function's size.
    """
    B, F = fam.shape
    if F == 0:
        return np.full((B, 0), np.inf)
    return _first_rise(
        fam.lam,
        fam.w,
        fam.p,
        _real(fam.curvature_step(EVENT_EPS)),
        _real(np.broadcast_to(lo, (B, F // 2))),
        _real(hi),
        RTOL,
        TTOL,
        MAX_LEVELS,
        WINDOW_START,
        WINDOW_MAX,
    )
