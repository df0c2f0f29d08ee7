"""Compiled evaluation of exponential polynomials: g(tau) = p(tau) + Re sum_j w_j exp(lambda_j tau)
(at points, on grids, and formed from a closed form's read-outs), and the one-pass pieces of the
peak searches: the scan windows' reductions (1-D extremes and candidate intervals; a field's
column maxima and candidate rectangles) and the peak boxes' ladder.

The searches call these kernels on thousands of points at a time. In NumPy each call built several
temporaries (the exponentials, their real and imaginary parts, the products) and, on small arrays,
held the interpreter lock throughout; compiled with Numba's ``nogil`` they run in one pass per point
and release the lock while they run. Shapes as in
:class:`hoistdyn.engine.expoly.ExpPolyFamily`: lam (B, m) complex, w (B, F, m) complex,
p (B, F, P) real with ascending powers.
"""

from __future__ import annotations

import cmath
import math

import numpy as np

from .._compiled import _0, _complex, _index, _real, kernel, nested


@nested
def _exp(z):
    """exp(z), complex: cos and sin alone where z is imaginary (an undamped mode's exponent), which
    is the same number to the last bit (exp(0) = 1 exactly) in seven eighths of the time."""
    if z.real == 0.0:
        return complex(math.cos(z.imag), math.sin(z.imag))
    return cmath.exp(z)


@nested
def _poly(p, b, f, t, k):
    """k-th derivative of the polynomial p[b, f] at t (Horner on the derivative's coefficients)."""
    acc = 0.0
    for i in range(p.shape[2] - 1, k - 1, -1):
        c = p[b, f, i]
        for d in range(k):  # i! / (i - k)!
            c *= i - d
        acc = acc * t + c
    return acc


@nested
def _point(lam, w, p, b, f0, G, t, orders, out):
    """g_{b, f0 + g}^(k)(t) for each order k of ``orders`` and g < G into out[q, g], from one
    exponential per exponent (the one evaluation at a point: :func:`_points` and the compiled
    peak search call it)."""
    K = len(orders)
    for q in range(K):
        for g in range(G):
            out[q, g] = _poly(p, b, f0 + g, t, orders[q])
    for j in range(lam.shape[1]):
        lj = lam[b, j]
        e = _exp(lj * t)
        for q in range(K):
            ek = e
            for _ in range(orders[q]):
                ek *= lj
            for g in range(G):
                out[q, g] += (w[b, f0 + g, j] * ek).real


@kernel("c2 c3 f3 i1 i1 f1 i1")
def _points(lam, w, p, b, f, tau, orders):
    """g_{b f}^(k)(tau) for each point n and order k: (len(orders), N, G). With f (N,), G = 1 and the
    function is f[n]; with f empty, G = F and every function of case b[n], from one exponential per
    exponent and point."""
    K, N, F = len(orders), len(b), w.shape[1]
    G = 1 if len(f) else F
    out = np.empty((K, N, G))
    for n in range(N):
        _point(lam, w, p, b[n], f[n] if len(f) else 0, G, tau[n], orders, out[:, n, :])
    return out


@nested
def _grid_row(lam, w, p, r, start, h, count, out, er, ei, t):
    """g of every function of case r at t_i = start + i h, i = 0 .. count - 1, into out[:, :count]
    (and t_i into t; er, ei: (m, >= count) scratch). The exponentials advance by one complex product
    per step (rounding grows as i eps: ~1e-13 for a few thousand points); the loops over the grid
    are innermost, where they vectorise."""
    F, m = w.shape[1], w.shape[2]
    P = p.shape[2]
    for j in range(m):
        e, z = cmath.exp(lam[r, j] * start), cmath.exp(lam[r, j] * h)
        a, b, zr, zi = e.real, e.imag, z.real, z.imag
        for i in range(count):
            er[j, i], ei[j, i] = a, b
            a, b = a * zr - b * zi, a * zi + b * zr
    for i in range(count):
        t[i] = start + h * i
    for fn in range(F):
        o = out[fn]
        for i in range(count):
            o[i] = p[r, fn, P - 1]
        for k in range(P - 2, -1, -1):  # Horner
            c = p[r, fn, k]
            for i in range(count):
                o[i] = o[i] * t[i] + c
        for j in range(m):
            x, y = w[r, fn, j].real, w[r, fn, j].imag
            for i in range(count):
                o[i] += x * er[j, i] - y * ei[j, i]


@kernel("c2 c3 f3 f1 f1 i")
def _grid(lam, w, p, start, h, count):
    """g at tau = start_b + i h_b, i = 0 .. count - 1: (B, F, count), row by row (:func:`_grid_row`)."""
    B, F, m = w.shape
    out = np.empty((B, F, count))
    er, ei, t = np.empty((m, count)), np.empty((m, count)), np.empty(count)
    for r in range(B):
        _grid_row(lam, w, p, r, start[r], h[r], count, out[r], er, ei, t)
    return out


@nested
def _taylor_bound(p, r, f, lo, hi, k):
    """sup |p_rf^(k)| on [lo, hi] <= sum_i |p^(k + i)(lo)| (hi - lo)^i / i! (Taylor's terms at lo)."""
    out, c = 0.0, 1.0
    for i in range(p.shape[2] - k):
        out += abs(_poly(p, r, f, lo, k + i)) * c
        c *= (hi - lo) / (i + 1)
    return out


@kernel("f3 f1 f1 i")
def _poly_bound(p, lo, hi, order):
    """sup |p_bf^(order)| on [lo_b, hi_b] of every case b and function f, (B, F): the scan windows'
    bound of a closed form's polynomial part (the event search's bound, :func:`_taylor_bound`)."""
    B, F, _ = p.shape
    out = np.empty((B, F))
    for b in range(B):
        for f in range(F):
            out[b, f] = _taylor_bound(p, b, f, lo[b], hi[b], order)
    return out


@nested
def _bound(lam, w, p, r, f, lo, hi, k):
    """An upper bound of |g_rf^(k)| on [lo, hi]: the polynomial part's Taylor bound, and
    sum_j |w_j| |lam_j|^k exp(max(Re lam_j t) at the ends)."""
    out = _taylor_bound(p, r, f, lo, hi, k)
    for j in range(lam.shape[1]):
        lj = lam[r, j]
        grow = math.exp(max(lj.real * lo, lj.real * hi)) if lj.real != 0 else 1.0  # (exp(0) = 1)
        out += abs(w[r, f, j]) * abs(lj) ** k * grow
    return out


@kernel("c2 c3 f3 i1 i1 f1 f1 i")
def _bounds(lam, w, p, b, f, lo, hi, order):
    """:func:`_bound` of g_{b f}^(order) on [lo, hi] for each (case, function, interval) n (N,)."""
    out = np.empty(len(b))
    for n in range(len(b)):
        out[n] = _bound(lam, w, p, b[n], f[n], lo[n], hi[n], order)
    return out


@kernel("c2 c3 f2 f2 f1 f1 f1 f2")
def _field_bounds(lam, w, poly0, poly2, Y0, Y2, Y4, tau):
    """The time bounds of a field's scan window, each (R, W) over the intervals of tau (R, W + 1):
    sum_j Y0_j sup|Q_j''|, sum_j Y2_j sup|Q_j|, sum_j Y4_j sup|Q_j|, sum_j Y2_j sup|Q_j''|, with
    sup|Q_j^(k)| on an interval <= sum_m |w_jm| |lam_m|^k exp(max(Re lam_m t) at its ends) + the
    polynomial part's bound over the window (poly0, poly2 (R, n)). Undamped rows: one value per row."""
    R, n, m = w.shape
    W = tau.shape[1] - 1
    Mtt, glob, x4, xtt = np.empty((R, W)), np.empty((R, W)), np.empty((R, W)), np.empty((R, W))
    grow = np.empty(m)
    for r in range(R):
        damped = False
        for k in range(m):
            grow[k] = 1.0  # (an undamped row's factors; a damped row sets its own per interval)
            if lam[r, k].real != 0:
                damped = True
        for i in range(W if damped else min(W, 1)):
            if damped:
                for k in range(m):
                    lr = lam[r, k].real
                    grow[k] = math.exp(max(lr * tau[r, i], lr * tau[r, i + 1]))
            a, b, c, d = 0.0, 0.0, 0.0, 0.0
            for j in range(n):
                q0, q2 = 0.0, 0.0
                for k in range(m):
                    aw = abs(w[r, j, k])
                    q0 += aw * grow[k]
                    q2 += aw * abs(lam[r, k]) ** 2 * grow[k]
                q0 += poly0[r, j]
                q2 += poly2[r, j]
                a += Y0[j] * q2
                b += Y2[j] * q0
                c += Y4[j] * q0
                d += Y2[j] * q2
            Mtt[r, i], glob[r, i], x4[r, i], xtt[r, i] = a, b, c, d
        if not damped:
            for i in range(1, W):
                Mtt[r, i], glob[r, i], x4[r, i], xtt[r, i] = Mtt[r, 0], glob[r, 0], x4[r, 0], xtt[r, 0]
    return Mtt, glob, x4, xtt


@kernel("f3 i1")
def _extremes(V, last):
    """Per row r and function f, over the points 0 .. last[r] of V (R, F, W): the index of the
    largest value (the first of equals; the first NaN, as np.argmax), the largest and the least
    value (NaN if any is)."""
    R, F, _ = V.shape
    j = np.empty((R, F), np.int64)
    hi, lo = np.empty((R, F)), np.empty((R, F))
    for r in range(R):
        for f in range(F):
            row = V[r, f]
            k, top, low = 0, row[0], row[0]
            if top == top:  # (NaN != NaN)
                for i in range(1, last[r] + 1):
                    x = row[i]
                    if x != x:
                        k, top, low = i, x, x
                        break
                    if x > top:
                        k, top = i, x
                    if x < low:
                        low = x
            j[r, f], hi[r, f], lo[r, f] = k, top, low
    return j, hi, lo


@nested
def _top(a, b):
    """max(a, b), NaN if either is (as np.maximum)."""
    if a != a or b != b:
        return a + b
    return a if a >= b else b


@nested
def _key_count(keys):
    """1 + the largest key, 0 if none is >= 0 (a loop: NumPy's max() alone takes a third of a second
    to compile)."""
    n = 0
    for k in keys:
        if k >= n:
            n = k + 1
    return n


@kernel("i1 f1")
def _largest_by_key(keys, values):
    """Index of the largest of ``values`` for each distinct key (>= 0), in the keys' ascending order;
    among equal values the last in order, NaN above every number (as a stable sort puts it)."""
    best = np.empty(_key_count(keys), np.int64)
    best[:] = -1
    for i in range(len(keys)):
        k = keys[i]
        j = best[k]
        v = values[i]
        if j < 0:
            best[k] = i
        elif values[j] != values[j]:  # a NaN gives way to a later NaN only
            if v != v:
                best[k] = i
        elif v != v or v >= values[j]:
            best[k] = i
    n = 0
    for k in range(len(best)):
        if best[k] >= 0:
            best[n] = best[k]
            n += 1
    return best[:n].copy()


@kernel("f1 i1 f1")
def _group_max(values, keys, elsewhere):
    """The largest of ``values`` over each entry's key (NaN if any is, as np.maximum), ``elsewhere``
    where the key is < 0."""
    top = np.empty(_key_count(keys))
    top[:] = -np.inf
    for i in range(len(keys)):
        k = keys[i]
        if k >= 0:
            v = values[i]
            if v != v or v > top[k]:
                top[k] = v
    out = np.empty(len(keys))
    for i in range(len(keys)):
        out[i] = top[keys[i]] if keys[i] >= 0 else elsewhere[i]
    return out


@nested
def _grown(a, cap):
    """a (K, c) copied into the first rows of a new (cap, c) array (element by element: a slice
    assignment would compile Numba's shape-mismatch error path, seconds of compile time)."""
    out = np.empty((cap, a.shape[1]), a.dtype)
    for i in range(a.shape[0]):
        for j in range(a.shape[1]):
            out[i, j] = a[i, j]
    return out


@nested
def _interval_above(V, bnd, hw, thr, one, r, f, j):
    """Whether max(g_j, g_j+1) + bnd h_j^2 / 8 > thr on grid interval j of row r, function f."""
    return _top(V[r, f, j], V[r, f, j + 1]) + bnd[r, f, 0 if one else j] * hw[r, j] ** 2 / 8 > thr[r, f]


@kernel("f3 i1 f3 f2 f2")
def _intervals_above(V, last, bnd, hw, thr):
    """(r, f, j) of the grid intervals j < last[r] of V (R, F, W+1) on which g may exceed thr[r, f]:
    max(g_j, g_j+1) + bnd[r, f, j] hw[r, j]^2 / 8 > thr (bnd (R, F, W), or (R, F, 1) when it is
    the same over the window), in the order r, f, j. Counted, then listed: an output array that
    grew inside the loops would have its reference count kept at every grid point (15 ns each,
    against 0.5 for the test itself)."""
    R, F, _ = V.shape
    one = bnd.shape[2] == 1
    K = 0
    for r in range(R):
        for f in range(F):
            for j in range(last[r]):
                if _interval_above(V, bnd, hw, thr, one, r, f, j):
                    K += 1
    out = np.empty((K, 3), np.int64)
    K = 0
    for r in range(R):
        for f in range(F):
            for j in range(last[r]):
                if _interval_above(V, bnd, hw, thr, one, r, f, j):
                    out[K, 0], out[K, 1], out[K, 2] = r, f, j
                    K += 1
    return out


@kernel("f2 f2 f2 f2 f2 f2 f2 f2 f2 f1 f1 f1 f1 f1 f1", error_model="numpy")
def _box_widths(f, fx, fxx, ft, ftt, fxt, room, dl, reach, T0, M30, M21, M12, M03, lad):
    """The widest x half-width per point p, side (left, right) and time half-width T0[p] lad[j]
    of a peak box's ladder that passes the tests of :func:`hoistdyn.engine.search.peak_boxes`
    ((P, 2, len(lad)); 0 where none does): f and its jet (P, 2) one-sided at the point, room = the
    limit less f, dl the sliver at a knot, reach the x room to the next knot, M_ab (P,) the
    third-derivative bounds; rx = reach lad[i], rt = T0 lad[j] as in the NumPy ladder it replaces."""
    P, S = f.shape[0], len(lad)
    R = np.empty((P, 2, S))
    for p in range(P):
        for sd in range(2):
            side = -1.0 if sd == 0 else 1.0
            gx, gt, rm, d = abs(fx[p, sd]), abs(ft[p, sd]), room[p, sd], dl[p, sd]
            for j in range(S):
                rt = T0[p] * lad[j]
                widest = 0.0
                for i in range(S):
                    rx = reach[p, sd] * lad[i]
                    a, c, e = fxx[p, sd] * (rx * rx), abs(fxt[p, sd]) * rx * rt, ftt[p, sd] * (rt * rt)
                    alpha = (M30[p] * math.pow(rx, 3.0) + 3 * M21[p] * (rx * rx) * rt) / 6
                    gamma = (3 * M12[p] * rx * (rt * rt) + M03[p] * math.pow(rt, 3.0)) / 6
                    A11, A22 = a / 2 + alpha, e / 2 + gamma
                    smooth = A11 <= 0 and A22 <= 0 and A11 * A22 >= (c * c) / 4 and gx * rx + gt * rt <= rm
                    sliver = gx * d + (abs(a) / 2 + alpha + c) * d / rx
                    falls = side * fx[p, sd] < 0 and _top(A11, 0.0) + c <= gx * rx and A22 <= 0
                    falls = falls and gt * rt + sliver <= rm
                    keeps = gx * rx + gt * rt + (abs(a) + 2 * c + abs(e)) / 2 + alpha + gamma <= f[p, sd]
                    if (smooth or falls) and keeps and rx > 2 * d and rm > 0 and rx > widest:
                        widest = rx
                R[p, sd, j] = widest
    return R


@nested
def _abs_field(Y, s, Q, r, t, i):
    """|Y_i . Q[r, :, t] + s_i|: the field at x line i and grid point t of row r."""
    acc = 0.0
    for k in range(Y.shape[1]):
        acc += Y[i, k] * Q[r, k, t]
    return abs(acc + s[i])


@kernel("f2 f2 f3 i1")
def _field_columns(Y, S, Q, last):
    """Per objective o and row r: col[o, r, t] = max over the x lines of |f| at grid point t (0
    past last[r]; NaN if any value is), the grid point of the largest (the first of equals or the
    first NaN) and its x line (the first of equals). f = Y Q[r] + S[o] (Y (nx, n), S (no, nx),
    Q (R, n, W+1)); Y Q is formed once for all objectives, x line by x line over the window's
    points (the loops over the points innermost, where they vectorise)."""
    no, nx = S.shape
    R, n, T = Q.shape
    col = np.empty((no, R, T))
    col[:] = 0
    it = np.empty((no, R), np.int64)
    ix = np.empty((no, R), np.int64)
    base = np.empty(T)
    for r in range(R):
        cnt = last[r] + 1
        q = Q[r]
        for i in range(nx):
            for t in range(cnt):
                base[t] = 0.0
            for k in range(n):
                y = Y[i, k]
                qk = q[k]
                for t in range(cnt):
                    base[t] += y * qk[t]
            for o in range(no):
                s = S[o, i]
                c = col[o, r]
                if i == 0:
                    for t in range(cnt):
                        c[t] = abs(base[t] + s)
                else:  # (a NaN, once in, stays: a > NaN and NaN != NaN are both false)
                    for t in range(cnt):
                        a = abs(base[t] + s)
                        c[t] = a if (a > c[t] or a != a) else c[t]
        for o in range(no):
            c, k = col[o, r], _0
            for t in range(1, cnt):
                top = c[k]
                if top == top and (c[t] != c[t] or c[t] > top):
                    k = t
            it[o, r] = k
            s = S[o]
            j, top = 0, _abs_field(Y, s, Q, r, k, _0)
            if top == top:
                for i in range(1, nx):
                    a = _abs_field(Y, s, Q, r, k, i)
                    if a != a or a > top:
                        j, top = i, a
                        if a != a:
                            break
            ix[o, r] = j
    return col, it, ix


@kernel("f2 f2 f2 f2 f3 f3 i1 f2 f3 f2 f3 f2 f1 f2")
def _field_candidates(Y, Yxx, S, Sxx, Q, col, last, tol, gxx, Mtt, x4, xtt, hx, ht2):
    """The rectangles [x_i, x_i+1] x [t_j, t_j+1] of a scan window that may hold |f| above tol[o, r]
    (see :func:`hoistdyn.engine.search.maximize_field`): (o, r, j, i, the four corner values |f| at
    (i, j), (i+1, j), (i, j+1), (i+1, j+1), and the bound of |f_xx| on the rectangle), in the order
    o, r, j, i. Each rectangle is screened by ever finer bounds: the column maxima with the global
    bound of f_xx (gxx[o, r, j]), the corners with it, then |f_xx| from its own corner values
    plus its bilinear error (x4[o, r, j] bounds |f_xxxx|, xtt[r, j] |f_xxtt|)."""
    no, nx = S.shape
    R = Q.shape[0]
    n = Y.shape[1]
    hx2max = 0.0
    for i in range(nx - 1):
        hx2max = max(hx2max, hx[i] * hx[i])
    cap = 64
    ints = np.empty((cap, 4), np.int64)
    reals = np.empty((cap, 5))
    K = 0
    lo = np.empty(nx)
    hi = np.empty(nx)
    # one row's rectangles go to a scratch table first, the output grows once per row: an output
    # that grew inside the loops over the rectangles would have its reference count kept at each
    # of them (as in _intervals_above)
    most = 0
    for r in range(R):
        most = max(most, last[r])
    row_ints = np.empty((most * max(nx - 1, 0), 2), np.int64)
    row_reals = np.empty((most * max(nx - 1, 0), 5))
    for o in range(no):
        s, sxx = S[o], Sxx[o]
        for r in range(R):
            th = tol[o, r]
            kr = 0
            for j in range(last[r]):
                h2t = ht2[r, j]
                screen = _top(col[o, r, j], col[o, r, j + 1]) + (hx2max * gxx[o, r, j] + h2t * Mtt[r, j]) / 8
                if not screen > th:
                    continue
                for i in range(nx):
                    lo[i] = _abs_field(Y, s, Q, r, j, i)
                    hi[i] = _abs_field(Y, s, Q, r, j + 1, i)
                for i in range(nx - 1):
                    corner = _top(_top(lo[i], hi[i]), _top(lo[i + 1], hi[i + 1]))
                    h2x = hx[i] * hx[i]
                    if not corner + (h2x * gxx[o, r, j] + h2t * Mtt[r, j]) / 8 > th:
                        continue
                    cxx = 0.0
                    for di in range(2):
                        for dj in range(2):
                            acc = 0.0
                            for k in range(n):
                                acc += Yxx[i + di, k] * Q[r, k, j + dj]
                            cxx = _top(cxx, abs(acc + sxx[i + di]))
                    mxx = -_top(-(cxx + (h2x * x4[o, r, j] + h2t * xtt[r, j]) / 8), -gxx[o, r, j])
                    if not corner + (h2x * mxx + h2t * Mtt[r, j]) / 8 > th:
                        continue
                    row_ints[kr, 0], row_ints[kr, 1] = j, i
                    row_reals[kr, 0], row_reals[kr, 1] = lo[i], lo[i + 1]
                    row_reals[kr, 2], row_reals[kr, 3] = hi[i], hi[i + 1]
                    row_reals[kr, 4] = mxx
                    kr += 1
            if K + kr > cap:
                while K + kr > cap:
                    cap *= 2
                ints, reals = _grown(ints, cap), _grown(reals, cap)
            for q in range(kr):
                ints[K, 0], ints[K, 1], ints[K, 2], ints[K, 3] = o, r, row_ints[q, 0], row_ints[q, 1]
                for c in range(5):
                    reals[K, c] = row_reals[q, c]
                K += 1
    return ints[:K], reals[:K]


@nested
def _parts(packed, nz):
    """E0, E1, E2 and D of read-outs side by side in ``packed`` (B, F, 3 nz + 3), as
    :class:`hoistdyn.model.regimes.Functional` holds them: views, not copies."""
    return packed[:, :, :nz], packed[:, :, nz : 2 * nz], packed[:, :, 2 * nz : 3 * nz], packed[:, :, 3 * nz :]


@kernel("f3 c3 c2 c2 f3")
def _readouts(packed, psi, lam, amp, poly):
    """The closed form's read-outs g = E0 z + E1 z' + E2 z'' + D(tau) as exponential polynomials:
    w (B, F, m) = (E0 Psi + E1 Psi lam + E2 Psi lam^2) amp, p (B, F, max(P, 3)) = sum_d E_d poly^(d)
    + D, for z = poly(tau) + Re(Psi (amp exp(lam tau))) (Psi (B, nz, m), poly (B, nz, P)).
    packed (B, F, 3 nz + 3): E0, E1, E2 and D side by side (a read-out's ``packed``)."""
    B, F, nz = packed.shape[0], packed.shape[1], psi.shape[1]
    E0, E1, E2, D = _parts(packed, nz)
    m, P = lam.shape[1], poly.shape[2]
    Pw = max(P, D.shape[2])
    w = np.empty((B, F, m), np.complex128)
    p = np.empty((B, F, Pw))
    p[:] = 0
    for b in range(B):
        for f in range(F):
            for j in range(m):
                x0, x1, x2 = 0j, 0j, 0j
                for k in range(nz):
                    s = psi[b, k, j]
                    x0 += E0[b, f, k] * s
                    x1 += E1[b, f, k] * s
                    x2 += E2[b, f, k] * s
                lj = lam[b, j]
                w[b, f, j] = (x0 + lj * x1 + lj * lj * x2) * amp[b, j]
            for k in range(nz):
                e0, e1, e2 = E0[b, f, k], E1[b, f, k], E2[b, f, k]
                for i in range(P):
                    c = poly[b, k, i]
                    acc = e0 * c
                    if i + 1 < P:
                        acc += e1 * (i + 1) * poly[b, k, i + 1]
                    if i + 2 < P:
                        acc += e2 * (i + 2) * (i + 1) * poly[b, k, i + 2]
                    p[b, f, i] += acc
            for i in range(D.shape[2]):
                p[b, f, i] += D[b, f, i]
    return w, p


def points(lam, w, p, b, f, tau, orders) -> np.ndarray:
    """g_{b f}^(k)(tau) for (case, function, time) triples (broadcast together) and each order k of
    ``orders``: (len(orders), *shape)."""
    b, f, tau = np.broadcast_arrays(b, f, tau)
    out = _points(lam, w, p, _index(b.ravel()), _index(f.ravel()), _real(tau.ravel()), _index(orders))
    return out.reshape(len(orders), *b.shape)


def points_all(lam, w, p, b, tau, orders) -> np.ndarray:
    """All F functions of cases b at times tau (each (N,)) for each order: (len(orders), N, F)."""
    return _points(lam, w, p, _index(b), _index(()), _real(tau), _index(orders))


def extremes(V, last) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(argmax, max, min) over the last axis of V (R, F, W), points 0 .. last[r] of each row r."""
    return _extremes(_real(V), _index(last))


def intervals_above(V, last, bnd, hw, thr) -> np.ndarray:
    """(K, 3) = (r, f, j): the grid intervals of a scan window on which g may exceed thr, see
    :func:`_intervals_above` (a bound constant over the window may come as a broadcast view)."""
    if bnd.strides[2] == 0:
        bnd = bnd[:, :, :1]
    return _intervals_above(_real(V), _index(last), _real(bnd), _real(hw), _real(thr))


def box_widths(f, fx, fxx, ft, ftt, fxt, room, dl, reach, T0, M30, M21, M12, M03, lad) -> np.ndarray:
    """(P, 2, len(lad)): the widest passing x half-width of each peak box ladder rung, see
    :func:`_box_widths`."""
    return _box_widths(
        *(_real(a) for a in (f, fx, fxx, ft, ftt, fxt, room, dl, reach, T0, M30, M21, M12, M03, lad))
    )


def field_columns(Y, S, Q, last) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Column maxima of a field's scan window over its x lines: (col, it, ix), see
    :func:`_field_columns`."""
    return _field_columns(_real(Y), _real(S), _real(Q), _index(last))


def field_candidates(Y, Yxx, S, Sxx, Q, col, last, tol, gxx, Mtt, x4, xtt, hx, ht2):
    """The rectangles of a field's scan window that may hold its maximum: (ints (K, 4) = o, r, j, i;
    reals (K, 5) = corners (i, j), (i+1, j), (i, j+1), (i+1, j+1), bound of |f_xx|)."""
    args = (Y, Yxx, S, Sxx, Q, col)
    return _field_candidates(
        *(_real(a) for a in args), _index(last), *(_real(a) for a in (tol, gxx, Mtt, x4, xtt, hx, ht2))
    )


def readouts(packed, psi, lam, amp, poly) -> tuple[np.ndarray, np.ndarray]:
    """(w, p) of the read-outs (E0, E1, E2, D side by side, (B, F, 3 nz + 3)) of a closed form, see
    :func:`_readouts`."""
    return _readouts(_real(packed), *(_complex(a) for a in (psi, lam, amp)), _real(poly))


def largest_by_key(keys, values) -> np.ndarray:
    """Index of the largest of ``values`` (N,) for each distinct key of ``keys`` (N,) >= 0, in the
    keys' ascending order (among equal values the last; NaN above every number)."""
    return _largest_by_key(_index(keys), _real(values))


def group_max(values, keys, elsewhere) -> np.ndarray:
    """The largest of ``values`` over each entry's group ``keys`` (same shape; NaN if any is, as
    np.maximum), ``elsewhere`` (broadcast) where the key is < 0."""
    shape = np.shape(values)
    other = np.broadcast_to(np.asarray(elsewhere, float), shape).ravel()
    return _group_max(_real(np.ravel(values)), _index(np.ravel(keys)), _real(other)).reshape(shape)


def poly_bound(p, lo, hi, order: int) -> np.ndarray:
    """sup |p^(order)| of each (case, function) on [lo_b, hi_b] (B, F), by Taylor's terms at lo."""
    return _poly_bound(_real(p), _real(lo), _real(hi), int(order))


def field_bounds(lam, w, poly0, poly2, Y0, Y2, Y4, tau) -> tuple[np.ndarray, ...]:
    """A field scan window's time bounds (Mtt, glob, x4, xtt), each (R, W): see :func:`_field_bounds`."""
    return _field_bounds(lam, w, *(_real(a) for a in (poly0, poly2, Y0, Y2, Y4, tau)))


def bounds(lam, w, p, b, f, lo, hi, order: int) -> np.ndarray:
    """sup |g_{b f}^(order)| on [lo, hi] for each (case, function, interval), see :func:`_bounds`."""
    return _bounds(lam, w, p, _index(b), _index(f), _real(lo), _real(hi), int(order))


def grid(lam, w, p, start, h, count: int) -> np.ndarray:
    """g at tau = start_b + i h_b, i = 0 .. count - 1: (B, F, count)."""
    return _grid(lam, w, p, _real(start), _real(h), int(count))
