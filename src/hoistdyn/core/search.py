"""Guaranteed searches on families of smooth functions of time: first rise through zero, global maxima.

A *family* (:class:`hoistdyn.core.expoly.ExpPolyFamily`, or the RK4 solver's piecewise cubics) holds
F functions of B cases on [0, duration] and gives values on a grid, at points, and an upper bound
M_k of |g^(k)| over any interval. On an interval [a, b] of width h, g <= max(g(a), g(b)) + M_2 h^2 / 8
(the linear interpolant plus its error bound). That bound proves an interval free of a root or of a
larger value, so the searches scan a grid, keep only the intervals the bound cannot clear and split
those until the answer is certain to the tolerance: no root is skipped, no peak missed, however
coarse the grid (the grid only sets the cost).

Everything is vectorised over cases and functions; every loop is over refinement levels.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

#: values within RTOL of the function's scale are treated as equal (roundoff of the grid values)
RTOL = 1e-11
#: relative time tolerance of a located root
TTOL = 1e-15
MAX_LEVELS = 200


def window_size(B: int, F: int, m: int, budget: float = 3e6) -> int:
    """Grid points per window so that the (B, F, window) and (B, window, m) arrays stay small."""
    return int(np.clip(budget / max(B * max(F, m, 1), 1), 32, 4096))


def _window(fam, k0: NDArray, W: int, hi: NDArray):
    """Grid tau = (k0 + j) h, j = 0..W per case, cut at hi; values there and which intervals are valid."""
    h = fam.step
    start = k0 * h
    V = fam.grid_values(start, h, W + 1)
    tau = start[:, None] + h[:, None] * np.arange(W + 1)[None, :]
    # the interval that holds hi ends exactly at hi
    over = tau >= hi[:, None]
    first = np.where(over.any(axis=1), np.argmax(over, axis=1), W + 1)
    cut = np.flatnonzero(first <= W)
    if len(cut):
        tau[cut, first[cut]] = hi[cut]
        V[cut, :, first[cut]] = _values_at(fam, cut, hi[cut])
    valid = np.arange(W)[None, :] < np.minimum(first, W)[:, None]  # interval j = [tau_j, tau_j+1]
    return tau, V, valid, first


def _values_at(fam, rows: NDArray, tau: NDArray) -> NDArray:
    """All F functions of the cases ``rows`` at one time each, (len(rows), F)."""
    F = fam.shape[1]
    b = np.repeat(rows, F)
    f = np.tile(np.arange(F), len(rows))
    return fam.point_values(b, f, np.repeat(tau, F), 0).reshape(len(rows), F)


def first_rise(fam, lo: NDArray, hi: NDArray) -> NDArray:
    """First tau in (lo, hi] where ``min(g_2e, g_2e+1)`` reaches 0, for the E events of each case.

    ``fam`` has F = 2 E functions (an event of one function lists it twice); each event function is
    negative at its ``lo`` (B, E). Returns (B, E) times, inf where the event does not occur by ``hi`` (B,).
    """
    B, F = fam.shape
    E = F // 2
    out = np.full((B, E), np.inf)
    if E == 0:
        return out
    W = window_size(B, F, fam.lam.shape[1] if hasattr(fam, "lam") else 4)
    h = fam.step
    k0 = np.floor(np.min(lo, axis=1) / h).astype(float)
    todo = (lo < hi[:, None]) & np.isfinite(hi)[:, None]
    scale = np.zeros((B, F))
    while True:
        rows = np.flatnonzero(todo.any(axis=1) & (k0 * h < hi))
        if not len(rows):
            break
        sub = fam.subset(rows)
        tau, V, valid, _ = _window(sub, k0[rows], W, hi[rows])
        scale[rows] = np.maximum(scale[rows], np.abs(V).max(axis=2))
        # the interval holding lo starts at lo
        a_t = np.broadcast_to(tau[:, None, :-1], (len(rows), E, W)).copy()
        b_t = np.broadcast_to(tau[:, None, 1:], (len(rows), E, W))
        Va = np.stack([V[:, 0::2, :-1], V[:, 1::2, :-1]], axis=2)  # (R, E, 2, W)
        Vb = np.stack([V[:, 0::2, 1:], V[:, 1::2, 1:]], axis=2)
        lo_r = lo[rows]
        inside = (a_t < lo_r[:, :, None]) & (b_t > lo_r[:, :, None])
        ok = valid[:, None, :] & (b_t > lo_r[:, :, None]) & todo[rows][:, :, None]
        if inside.any():
            r, e, j = np.nonzero(inside & ok)
            a_t[r, e, j] = lo_r[r, e]
            for c in (0, 1):
                Va[r, e, c, j] = sub.point_values(r, 2 * e + c, lo_r[r, e], 0)
        hw = b_t - a_t
        bnd = np.stack([sub.grid_bound(tau, 2)[:, 0::2], sub.grid_bound(tau, 2)[:, 1::2]], axis=2)
        sc = np.stack([scale[rows][:, 0::2], scale[rows][:, 1::2]], axis=2)[..., None]
        # a rise to within roundoff of zero (RTOL of the function's scale) is not an event
        ub = np.min(np.maximum(Va, Vb) + bnd * hw[:, :, None, :] ** 2 / 8 - RTOL * sc, axis=2)
        cross = Vb.min(axis=2) >= 0
        flagged = ok & (cross | (ub >= 0))
        rr, ee = np.nonzero(flagged.any(axis=2))
        if len(rr):
            roots = _resolve(
                sub,
                rr,
                ee,
                flagged[rr, ee],
                a_t[rr, ee],
                b_t[rr, ee],
                Va[rr, ee],
                Vb[rr, ee],
                sc[rr, ee, :, 0],
                h[rows][rr],
            )
            hit = np.isfinite(roots)
            out[rows[rr[hit]], ee[hit]] = roots[hit]
            todo[rows[rr[hit]], ee[hit]] = False
        k0[rows] += W
    return out


def _resolve(fam, rr, ee, flagged, a, b, Va, Vb, scale, h) -> NDArray:
    """Depth-first search of the flagged intervals of each row, leftmost first: the first root or inf.

    rr, ee (R,): case and event; flagged, a, b (R, W); Va, Vb (R, 2, W); scale (R, 2).
    """
    R, W = flagged.shape
    S = W + 2 * MAX_LEVELS + 4
    sa, sb = np.zeros((R, S)), np.zeros((R, S))
    sva, svb = np.zeros((R, 2, S)), np.zeros((R, 2, S))
    count = flagged.sum(axis=1)
    # push the flagged intervals in reverse order: the leftmost is on top
    order = np.argsort(~flagged, axis=1, kind="stable")  # flagged first, in time order
    for k in range(int(count.max())):
        sel = np.flatnonzero(count > k)
        j = order[sel, count[sel] - 1 - k]
        sa[sel, k], sb[sel, k] = a[sel, j], b[sel, j]
        sva[sel, :, k], svb[sel, :, k] = Va[sel, :, j], Vb[sel, :, j]
    sp = count.copy()
    root = np.full(R, np.inf)
    for _ in range(MAX_LEVELS * (W + 2)):
        act = np.flatnonzero((sp > 0) & ~np.isfinite(root))
        if not len(act):
            break
        sp[act] -= 1
        top = sp[act]
        A, Bt = sa[act, top], sb[act, top]
        VA, VB = sva[act, :, top], svb[act, :, top]
        width = Bt - A
        bnd = np.stack([fam.bound(rr[act], 2 * ee[act] + c, A, Bt, 2) for c in (0, 1)], axis=1)
        ub = np.min(np.maximum(VA, VB) + bnd * width[:, None] ** 2 / 8 - RTOL * scale[act], axis=1)
        crossing = VB.min(axis=1) >= 0
        excluded = (ub < 0) & ~crossing
        small = width <= TTOL * np.maximum(Bt, h[act])
        found = small & crossing
        root[act[found]] = Bt[found]
        split = ~excluded & ~small
        if not split.any():
            continue
        s = act[split]
        A, Bt, VA, VB = A[split], Bt[split], VA[split], VB[split]
        mid = 0.5 * (A + Bt)
        vm = np.stack([fam.point_values(rr[s], 2 * ee[s] + c, mid, 0) for c in (0, 1)], axis=1)
        p = sp[s]
        sa[s, p], sb[s, p], sva[s, :, p], svb[s, :, p] = mid, Bt, vm, VB
        sa[s, p + 1], sb[s, p + 1], sva[s, :, p + 1], svb[s, :, p + 1] = A, mid, VA, vm
        sp[s] += 2
    return root


def maximize(fam, hi: NDArray | None = None) -> tuple[NDArray, NDArray]:
    """Global maximum of every function on [0, hi] (default: duration): (value, tau), each (B, F)."""
    B, F = fam.shape
    hi = fam.duration if hi is None else np.asarray(hi, float)
    W = window_size(B, F, fam.lam.shape[1] if hasattr(fam, "lam") else 4)
    h = fam.step
    best = np.full((B, F), -np.inf)
    best_t = np.zeros((B, F))
    scale = np.zeros((B, F))
    cands = []
    k0 = np.zeros(B)
    while True:
        rows = np.flatnonzero(k0 * h < hi)
        if not len(rows):
            break
        sub = fam.subset(rows)
        tau, V, valid, first = _window(sub, k0[rows], W, hi[rows])
        pts = np.arange(W + 1)[None, :] <= np.minimum(first, W)[:, None]
        Vm = np.where(pts[:, None, :], V, -np.inf)
        j = np.argmax(Vm, axis=2)
        v = np.take_along_axis(Vm, j[:, :, None], axis=2)[:, :, 0]
        better = v > best[rows]
        best[rows] = np.where(better, v, best[rows])
        best_t[rows] = np.where(better, tau[np.arange(len(rows))[:, None], j], best_t[rows])
        scale[rows] = np.maximum(scale[rows], np.where(pts[:, None, :], np.abs(V), 0).max(axis=2))
        bnd = sub.grid_bound(tau, 2)
        hw = (tau[:, 1:] - tau[:, :-1])[:, None, :]
        ub = np.maximum(V[:, :, :-1], V[:, :, 1:]) + bnd * hw**2 / 8
        keep = valid[:, None, :] & (ub > best[rows][:, :, None] + RTOL * scale[rows][:, :, None])
        r, f, jj = np.nonzero(keep)
        if len(r):
            cands.append(
                (rows[r], f, tau[r, jj], tau[r, jj + 1], V[r, f, jj], V[r, f, jj + 1], bnd[r, f, jj])
            )
        k0[rows] += W
    if cands:
        b, f, a, c, va, vc, bd = (np.concatenate(x) for x in zip(*cands))
        _refine_1d(fam, best, best_t, scale, b, f, a, c, va, vc, bd)
    _polish_1d(fam, best, best_t, hi)
    return best, best_t


def _refine_1d(fam, best, best_t, scale, b, f, a, c, va, vc, bd) -> None:
    """Split candidate intervals until none can hold a value above the best by more than the tolerance."""
    for _ in range(MAX_LEVELS):
        tol = RTOL * scale[b, f]
        ub = np.maximum(va, vc) + bd * (c - a) ** 2 / 8
        keep = (ub > best[b, f] + tol) & (c - a > TTOL * np.maximum(c, 1e-300))
        if not keep.any():
            return
        b, f, a, c, va, vc, bd = (x[keep] for x in (b, f, a, c, va, vc, bd))
        m = 0.5 * (a + c)
        vm = fam.point_values(b, f, m, 0)
        _scatter_best(best, best_t, b, f, vm, m)
        b, f = np.r_[b, b], np.r_[f, f]
        a, c, va, vc = np.r_[a, m], np.r_[m, c], np.r_[va, vm], np.r_[vm, vc]
        bd = np.r_[bd, bd]


def _scatter_best(best, best_t, b, f, v, t) -> None:
    """best[b, f] = max(best, v) with the time of the maximum (duplicates resolved by the largest v)."""
    order = np.argsort(v)
    b, f, v, t = b[order], f[order], v[order], t[order]
    better = v > best[b, f]
    # with duplicate (b, f) the last write wins, and the sort puts the largest last
    best[b[better], f[better]] = v[better]
    best_t[b[better], f[better]] = t[better]


def _polish_1d(fam, best, best_t, hi) -> None:
    """Newton on g' = 0 from each maximum (quadratic convergence), kept if it does not lower g."""
    B, F = best.shape
    b, f = np.repeat(np.arange(B), F), np.tile(np.arange(F), B)
    t = best_t.ravel().copy()
    top = hi[b]
    v = best.ravel().copy()
    for _ in range(3):
        g1 = fam.point_values(b, f, t, 1)
        g2 = fam.point_values(b, f, t, 2)
        step = np.where(g2 < 0, -g1 / np.where(g2 < 0, g2, -1.0), 0.0)
        cap = fam.step[b]
        tn = np.clip(t + np.clip(step, -cap, cap), 0.0, top)
        vn = fam.point_values(b, f, tn, 0)
        ok = vn >= v
        t, v = np.where(ok, tn, t), np.where(ok, vn, v)
    best[:] = v.reshape(B, F)
    best_t[:] = t.reshape(B, F)


def maximize_field(
    fam,
    shapes,
    norms: tuple[NDArray, NDArray],
    x: NDArray,
    objectives,
    static=None,
    hi: NDArray | None = None,
):
    """Global maxima over (x, tau) of ``|Y(x)^T Q(tau) + [s(x)]|``, e.g. the girder deflection.

    fam: the family of Q (F = n functions); shapes(x, orders) -> [Y^(k)(x) (len(x), n)] (x-derivatives
    in physical units); norms: (sup |Y_j|, sup |Y_j''|) over the span, (n,) each; x: the initial lines
    (the ends of the domain included); objectives: one bool per objective, whether s(x) is added;
    static: (s(x), s', s'', sup|s''|) or None. Each objective is the larger of the maxima of +f and
    -f, which share one incumbent (so the sign that never wins is pruned at once). On a rectangle
    the bilinear interpolant errs by at most (hx^2 sup|f_xx| + ht^2 sup|f_tt|) / 8, with
    |f_xx| <= sum_j sup|Y_j''| sup|Q_j| (+ sup|s''|) and |f_tt| <= sum_j sup|Y_j| sup|Q_j''| over the
    time interval; a rectangle is split across whichever of the two terms is larger.
    Returns (value, x, tau), each (B, len(objectives)).
    """
    B, n = fam.shape
    hi = fam.duration if hi is None else np.asarray(hi, float)
    no = len(objectives)
    variants = [(sign, o) for o in range(no) for sign in (1.0, -1.0)]
    signs = np.array([s for s, _ in variants])
    group = np.array([o for _, o in variants])
    with_s = np.array([objectives[o] for o in group], bool)
    x = np.asarray(x, float)
    Yx = shapes(x, (0,))[0]  # (nx, n)
    sx = static[0](x) if static is not None else np.zeros(len(x))
    Y0, Y2 = norms
    s2 = static[3] if static is not None else 0.0
    W = window_size(B, n * max(len(x), 1), fam.lam.shape[1] if hasattr(fam, "lam") else 4)
    h = fam.step
    best = np.full((B, no), -np.inf)
    best_x, best_t = np.zeros((B, no)), np.zeros((B, no))
    scale = np.zeros((B, no))
    cands = []
    hx = np.diff(x)
    k0 = np.zeros(B)
    while True:
        rows = np.flatnonzero(k0 * h < hi)
        if not len(rows):
            break
        sub = fam.subset(rows)
        tau, Q, valid, first = _window(sub, k0[rows], W, hi[rows])
        base = np.einsum("xn,bnt->bxt", Yx, Q)  # (R, nx, W+1)
        Mxx = np.einsum("n,bnw->bw", Y2, sub.grid_bound(tau, 0))
        Mtt = np.einsum("n,bnw->bw", Y0, sub.grid_bound(tau, 2))
        ht = tau[:, 1:] - tau[:, :-1]
        pts = np.arange(W + 1)[None, :] <= np.minimum(first, W)[:, None]
        Vs = []
        for v in range(len(variants)):
            V = signs[v] * (base + (sx[None, :, None] if with_s[v] else 0.0))
            Vs.append(V)
            o = group[v]
            Vm = np.where(pts[:, None, :], V, -np.inf)
            flat = Vm.reshape(len(rows), -1)
            k = np.argmax(flat, axis=1)
            val = flat[np.arange(len(rows)), k]
            ix, it = np.unravel_index(k, Vm.shape[1:])
            better = val > best[rows, o]
            best[rows, o] = np.where(better, val, best[rows, o])
            best_x[rows, o] = np.where(better, x[ix], best_x[rows, o])
            best_t[rows, o] = np.where(better, tau[np.arange(len(rows)), it], best_t[rows, o])
            scale[rows, o] = np.maximum(
                scale[rows, o], np.where(pts[:, None, :], np.abs(V), 0).max(axis=(1, 2))
            )
        for v, V in enumerate(Vs):
            o = group[v]
            corner = np.maximum(
                np.maximum(V[:, :-1, :-1], V[:, 1:, :-1]), np.maximum(V[:, :-1, 1:], V[:, 1:, 1:])
            )
            mxx = Mxx + (s2 if with_s[v] else 0.0)
            ub = (
                corner
                + (hx[None, :, None] ** 2 * mxx[:, None, :] + ht[:, None, :] ** 2 * Mtt[:, None, :]) / 8
            )
            keep = valid[:, None, :] & (
                ub > best[rows, o][:, None, None] + RTOL * scale[rows, o][:, None, None]
            )
            r, i, j = np.nonzero(keep)
            if len(r):
                cands.append(
                    (
                        np.full(len(r), v),
                        rows[r],
                        x[i],
                        x[i + 1],
                        tau[r, j],
                        tau[r, j + 1],
                        V[r, i, j],
                        V[r, i + 1, j],
                        V[r, i, j + 1],
                        V[r, i + 1, j + 1],
                        mxx[r, j],
                        Mtt[r, j],
                    )
                )
        k0[rows] += W

    def value(vv, b, xs, ts):
        Y = shapes(xs, (0,))[0]
        Qp = np.stack([fam.point_values(b, np.full(len(b), j), ts, 0) for j in range(n)], axis=1)
        out = np.einsum("nj,nj->n", Y, Qp)
        if static is not None:
            out = out + np.where(with_s[vv], static[0](xs), 0.0)
        return signs[vv] * out

    if cands:
        c = [np.concatenate(part) for part in zip(*cands)]
        _refine_2d(value, group, best, best_x, best_t, scale, *c)
    _polish_2d(fam, shapes, static, with_s, group, best, best_x, best_t, x[0], x[-1], hi)
    return best, best_x, best_t


def _refine_2d(
    value, group, best, best_x, best_t, scale, v, b, x0, x1, t0, t1, f00, f10, f01, f11, mxx, mtt
) -> None:
    """Split candidate rectangles (across the larger error term) until none can beat the incumbent."""
    for _ in range(MAX_LEVELS):
        o = group[v]
        ex, et = (x1 - x0) ** 2 * mxx / 8, (t1 - t0) ** 2 * mtt / 8
        ub = np.maximum(np.maximum(f00, f10), np.maximum(f01, f11)) + ex + et
        keep = ub > best[b, o] + RTOL * scale[b, o]
        keep &= (x1 - x0 > 1e-13 * np.abs(x1)) | (t1 - t0 > TTOL * np.maximum(t1, 1e-300))
        if not keep.any():
            return
        v, b, x0, x1, t0, t1, f00, f10, f01, f11, mxx, mtt, ex, et = (
            a[keep] for a in (v, b, x0, x1, t0, t1, f00, f10, f01, f11, mxx, mtt, ex, et)
        )
        sx = ex >= et  # split in x (else in time)
        xm = np.where(sx, 0.5 * (x0 + x1), x0)
        tm = np.where(sx, t0, 0.5 * (t0 + t1))
        # the two new points: on the low and high edges of the other coordinate
        pa_x, pa_t = np.where(sx, xm, x0), np.where(sx, t0, tm)
        pb_x, pb_t = np.where(sx, xm, x1), np.where(sx, t1, tm)
        N = len(v)
        vals = value(np.tile(v, 2), np.tile(b, 2), np.r_[pa_x, pb_x], np.r_[pa_t, pb_t]).reshape(2, N)
        fa, fb = vals
        vv, bb = np.r_[v, v], np.r_[b, b]
        val, xx, tt = vals.ravel(), np.r_[pa_x, pb_x], np.r_[pa_t, pb_t]
        order = np.argsort(val)
        vv, bb, val, xx, tt = vv[order], bb[order], val[order], xx[order], tt[order]
        oo = group[vv]
        better = val > best[bb, oo]
        best[bb[better], oo[better]] = val[better]
        best_x[bb[better], oo[better]] = xx[better]
        best_t[bb[better], oo[better]] = tt[better]
        # children; x split: (x0, xm) and (xm, x1); time split: (t0, tm) and (tm, t1)
        cx0 = np.r_[x0, np.where(sx, xm, x0)]
        cx1 = np.r_[np.where(sx, xm, x1), x1]
        ct0 = np.r_[t0, np.where(sx, t0, tm)]
        ct1 = np.r_[np.where(sx, t1, tm), t1]
        # x split: left child corners (f00, fa, f01, fb), right child (fa, f10, fb, f11)
        # t split: low child corners (f00, f10, fa, fb), high child (fa, fb, f01, f11)
        g00 = np.r_[f00, np.where(sx, fa, fa)]
        g10 = np.r_[np.where(sx, fa, f10), np.where(sx, f10, fb)]
        g01 = np.r_[np.where(sx, f01, fa), np.where(sx, fb, f01)]
        g11 = np.r_[np.where(sx, fb, fb), f11]
        v, b = np.r_[v, v], np.r_[b, b]
        x0, x1, t0, t1 = cx0, cx1, ct0, ct1
        f00, f10, f01, f11 = g00, g10, g01, g11
        mxx, mtt = np.r_[mxx, mxx], np.r_[mtt, mtt]


def _polish_2d(fam, shapes, static, with_s, group, best, best_x, best_t, x_lo, x_hi, hi) -> None:
    """2-D Newton on the gradient of |f| from each maximum, kept where it does not lower the value."""
    B, no = best.shape
    n = fam.shape[1]
    b = np.repeat(np.arange(B), no)
    o = np.tile(np.arange(no), B)
    ws = np.array([with_s[np.flatnonzero(group == k)[0]] for k in range(no)])[o]
    xs, ts, val = best_x.ravel().copy(), best_t.ravel().copy(), best.ravel().copy()

    def field(xx, tt, orders):
        Y = shapes(xx, (0, 1, 2))
        Q = [
            np.stack([fam.point_values(b, np.full(len(b), j), tt, k) for j in range(n)], axis=1)
            for k in orders
        ]
        return Y, Q

    for _ in range(3):
        (Y, Y1, Y2), Q = field(xs, ts, (0, 1, 2))
        f = np.einsum("nj,nj->n", Y, Q[0])
        fx = np.einsum("nj,nj->n", Y1, Q[0])
        fxx = np.einsum("nj,nj->n", Y2, Q[0])
        ft = np.einsum("nj,nj->n", Y, Q[1])
        ftt = np.einsum("nj,nj->n", Y, Q[2])
        fxt = np.einsum("nj,nj->n", Y1, Q[1])
        if static is not None:
            f = f + np.where(ws, static[0](xs), 0.0)
            fx = fx + np.where(ws, static[1](xs), 0.0)
            fxx = fxx + np.where(ws, static[2](xs), 0.0)
        sg = np.where(f >= 0, 1.0, -1.0)
        fx, fxx, ft, ftt, fxt = sg * fx, sg * fxx, sg * ft, sg * ftt, sg * fxt
        det = fxx * ftt - fxt**2
        ok = (fxx < 0) & (det > 0)
        safe = np.where(ok, det, 1.0)
        dx = np.where(ok, -(ftt * fx - fxt * ft) / safe, 0.0)
        dt = np.where(ok, -(fxx * ft - fxt * fx) / safe, 0.0)
        # at an end of the time the maximum is on that edge: Newton in x along it
        edge_t = (ts <= 0) | (ts >= hi[b])
        dt = np.where(edge_t, 0.0, dt)
        dx = np.where(edge_t & (fxx < 0), -fx / np.where(fxx < 0, fxx, -1.0), dx)
        capx = (x_hi - x_lo) / 64
        xn = np.clip(xs + np.clip(dx, -capx, capx), x_lo, x_hi)
        tn = np.clip(ts + np.clip(dt, -fam.step[b], fam.step[b]), 0.0, hi[b])
        Yn = shapes(xn, (0,))[0]
        Qn = np.stack([fam.point_values(b, np.full(len(b), j), tn, 0) for j in range(n)], axis=1)
        vn = np.einsum("nj,nj->n", Yn, Qn)
        if static is not None:
            vn = vn + np.where(ws, static[0](xn), 0.0)
        vn = np.abs(vn)
        better = vn >= val
        xs, ts, val = np.where(better, xn, xs), np.where(better, tn, ts), np.where(better, vn, val)
    best[:] = val.reshape(B, no)
    best_x[:] = xs.reshape(B, no)
    best_t[:] = ts.reshape(B, no)
