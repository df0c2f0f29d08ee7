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
#: a maximum is certain to PEAK_RTOL of the function's scale (then Newton polishes its time and value)
PEAK_RTOL = 1e-9
#: grids on which the interval bound is this fraction of a function's size: coarser grids cost less
#: to scan and leave more intervals to split (the results do not depend on them)
PEAK_EPS = 2e-3
EVENT_EPS = 2e-2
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


def _needed(k0: NDArray, h: NDArray, hi: NDArray, W: int) -> int:
    """Grid intervals this window needs: the most any case has left, at most W."""
    return int(min(W, max(1, np.ceil(np.max((hi - k0 * h) / h) - 1e-9))))


def _values_at(fam, rows: NDArray, tau: NDArray) -> NDArray:
    """All F functions of the cases ``rows`` at one time each, (len(rows), F)."""
    F = fam.shape[1]
    b = np.repeat(rows, F)
    f = np.tile(np.arange(F), len(rows))
    return fam.point_values(b, f, np.repeat(tau, F), 0).reshape(len(rows), F)


def first_rise(fam, lo: NDArray, hi: NDArray) -> NDArray:
    """First tau in (lo, hi] where ``min(g_2e, g_2e+1)`` reaches 0, for the E events of each case.

    ``fam`` has F = 2 E functions (an event of one function lists it twice); each event function is
    negative at its ``lo`` (B, E). Returns (B, E) times: the first event of each case is exact, and
    so is any other that occurs within the same grid window; later ones (which end no regime) are
    left at inf, as are events that do not occur by ``hi`` (B,).
    """
    B, F = fam.shape
    E = F // 2
    out = np.full((B, E), np.inf)
    if E == 0:
        return out
    if hasattr(fam, "curvature_step"):
        fam = fam.with_step(fam.curvature_step(EVENT_EPS))
    W_max = window_size(B, F, fam.lam.shape[1] if hasattr(fam, "lam") else 4)
    W = min(32, W_max)  # windows grow: most regimes end early
    h = fam.step
    k0 = np.floor(np.min(lo, axis=1) / h).astype(float)
    todo = (lo < hi[:, None]) & np.isfinite(hi)[:, None]
    scale = np.zeros((B, F))
    while True:
        rows = np.flatnonzero(todo.any(axis=1) & (k0 * h < hi) & ~np.isfinite(out).any(axis=1))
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
        gb = sub.grid_bound(tau, 2)
        bnd = np.stack([gb[:, 0::2], gb[:, 1::2]], axis=2)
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
        W = min(2 * W, W_max)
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
        bnd = _pair_call(fam.bound, rr[act], ee[act], A, Bt, 2)
        ub = np.min(np.maximum(VA, VB) + bnd * width[:, None] ** 2 / 8 - RTOL * scale[act], axis=1)
        crossing = VB.min(axis=1) >= 0
        excluded = (ub < 0) & ~crossing
        small = width <= TTOL * np.maximum(Bt, h[act])
        found = small & crossing
        root[act[found]] = Bt[found]
        # a single function rising through the interval with g' > sup|g''| width stays monotone:
        # its root there is unique, so Newton can finish it (every interval to its left is cleared)
        single = (VA[:, 0] == VA[:, 1]) & (VB[:, 0] == VB[:, 1]) & crossing & ~small
        newton = np.zeros(len(act), bool)
        if single.any():
            k = np.flatnonzero(single)
            g1 = fam.point_values(rr[act[k]], 2 * ee[act[k]], A[k], 1)
            k = k[g1 > bnd[k, 0] * width[k]]
            if len(k):
                root[act[k]] = _newton_root(fam, rr[act[k]], 2 * ee[act[k]], A[k], Bt[k], h[act[k]])
                newton[k] = True
        split = ~excluded & ~small & ~newton
        if not split.any():
            continue
        s = act[split]
        A, Bt, VA, VB = A[split], Bt[split], VA[split], VB[split]
        mid = 0.5 * (A + Bt)
        vm = _pair_call(fam.point_values, rr[s], ee[s], mid, 0)
        p = sp[s]
        sa[s, p], sb[s, p], sva[s, :, p], svb[s, :, p] = mid, Bt, vm, VB
        sa[s, p + 1], sb[s, p + 1], sva[s, :, p + 1], svb[s, :, p + 1] = A, mid, VA, vm
        sp[s] += 2
    return root


def _pair_call(method, b, e, *args):
    """``method`` on both functions 2e and 2e + 1 of each event in one call, as (N, 2)."""
    n = len(b)
    both = [np.concatenate([a, a]) if isinstance(a, np.ndarray) else a for a in args]
    return method(np.concatenate([b, b]), np.concatenate([2 * e, 2 * e + 1]), *both).reshape(2, n).T


def _newton_root(fam, b, f, lo, hi, h) -> NDArray:
    """The root of a function increasing on [lo, hi] (g(lo) < 0 <= g(hi)): Newton kept in the bracket."""
    x = hi.copy()
    todo = np.ones(len(x), bool)
    for _ in range(60):
        k = np.flatnonzero(todo)
        if not len(k):
            break
        g0 = fam.point_values(b[k], f[k], x[k], 0)
        g1 = fam.point_values(b[k], f[k], x[k], 1)
        lo[k] = np.where(g0 < 0, x[k], lo[k])
        hi[k] = np.where(g0 < 0, hi[k], x[k])
        step = g0 / np.where(g1 > 0, g1, np.inf)
        # (quadratic convergence: a step below 1e-14 means the next would be at roundoff)
        conv = (np.abs(step) <= 1e-14 * np.maximum(x[k], h[k])) | (g0 == 0)
        conv |= hi[k] - lo[k] <= TTOL * np.maximum(hi[k], h[k])
        nx = x[k] - step
        nx = np.where((nx > lo[k]) & (nx < hi[k]), nx, 0.5 * (lo[k] + hi[k]))
        x[k] = np.where(conv, x[k], nx)
        todo[k[conv]] = False
    return x


def maximize(
    fam, hi: NDArray | None = None, eps: float = PEAK_EPS, groups: NDArray | None = None
) -> tuple[NDArray, NDArray]:
    """Global maximum of every function on [0, hi] (default: duration): (value, tau), each (B, F).

    The grid is the coarsest on which the interval bound stays below ``eps`` of each function's size.
    ``groups`` (B,): rows that are parts of one quantity (the segments of one case): the tolerance is
    relative to the largest size in the group, so a segment where the function is ~0 costs nothing.
    """
    if hasattr(fam, "curvature_step"):
        fam = fam.with_step(fam.curvature_step(eps))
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
        Wn = _needed(k0[rows], h[rows], hi[rows], W)
        tau, V, valid, first = _window(sub, k0[rows], Wn, hi[rows])
        pts = np.arange(Wn + 1)[None, :] <= np.minimum(first, Wn)[:, None]
        Vm = V if pts.all() else np.where(pts[:, None, :], V, -np.inf)
        j = np.argmax(Vm, axis=2)
        v = np.take_along_axis(Vm, j[:, :, None], axis=2)[:, :, 0]
        better = v > best[rows]
        best[rows] = np.where(better, v, best[rows])
        best_t[rows] = np.where(better, tau[np.arange(len(rows))[:, None], j], best_t[rows])
        vmin = np.min(V if pts.all() else np.where(pts[:, None, :], V, np.inf), axis=2)
        scale[rows] = np.maximum(scale[rows], np.maximum(np.abs(v), np.abs(vmin)))
        bnd = sub.grid_bound(tau, 2)
        hw = (tau[:, 1:] - tau[:, :-1])[:, None, :]
        ub = np.maximum(V[:, :, :-1], V[:, :, 1:])
        ub += bnd * hw**2 / 8
        keep = valid[:, None, :] & (ub > best[rows][:, :, None] + PEAK_RTOL * scale[rows][:, :, None])
        r, f, jj = np.nonzero(keep)
        if len(r):
            cands.append(
                (rows[r], f, tau[r, jj], tau[r, jj + 1], V[r, f, jj], V[r, f, jj + 1], bnd[r, f, jj])
            )
        k0[rows] += Wn
    scale = _group_scale(scale, groups)
    if cands:
        b, f, a, c, va, vc, bd = (np.concatenate(x) for x in zip(*cands))
        _refine_1d(fam, best, best_t, scale, b, f, a, c, va, vc, bd)
    _polish_1d(fam, best, best_t, hi)
    return best, best_t


def _group_scale(scale: NDArray, groups: NDArray | None) -> NDArray:
    """Each row's scale raised to the largest of its group (per function)."""
    if groups is None:
        return scale
    top = np.zeros((int(groups.max()) + 1, *scale.shape[1:]))
    np.maximum.at(top, groups, scale)
    return np.maximum(scale, top[groups])


def _refine_1d(fam, best, best_t, scale, b, f, a, c, va, vc, bd) -> None:
    """Split candidate intervals until none can hold a value above the best by more than the tolerance."""
    for _ in range(MAX_LEVELS):
        tol = PEAK_RTOL * scale[b, f]
        ub = np.maximum(va, vc) + bd * (c - a) ** 2 / 8
        # (an overflowed bound cannot be refined: such a case reports what the grid found)
        keep = (ub > best[b, f] + tol) & (c - a > TTOL * np.maximum(c, fam.step[b])) & np.isfinite(ub)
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
    norms: tuple[NDArray, NDArray, NDArray],
    x: NDArray,
    objectives,
    static=None,
    hi: NDArray | None = None,
    eps: float = 2e-3,
    groups: NDArray | None = None,
):
    """Global maxima over (x, tau) of ``|Y(x)^T Q(tau) + [s(x)]|``, e.g. the girder deflection.

    fam: the family of Q (F = n functions); shapes(x, orders) -> [Y^(k)(x) (len(x), n)] (x-derivatives
    in physical units); norms: sup |Y_j|, |Y_j''|, |Y_j^(4)| over the span, (n,) each; x: the initial
    lines (the ends of the domain and the carriages included); objectives: one bool per objective,
    whether s(x) is added; static: (s(x), s', s'', sup|s''|, sup|s^(4)|) or None.

    On a rectangle |f| is at most its largest corner value plus the bilinear interpolant's error
    bound (hx^2 sup|f_xx| + ht^2 sup|f_tt|) / 8, with |f_tt| <= sum_j sup|Y_j| sup|Q_j''| over the
    time interval and |f_xx| bounded the same way from its own corner values (Y is smooth between
    the carriages); a rectangle is split across whichever term is larger. The time grid is the
    coarsest on which the time term stays below ``eps`` of the field's size.
    Returns (value, x, tau), each (B, len(objectives)).
    """
    B, n = fam.shape
    hi = fam.duration if hi is None else np.asarray(hi, float)
    no = len(objectives)
    with_s = np.asarray(objectives, bool)
    x = np.asarray(x, float)
    Y0, Y2, Y4 = norms  # sup |Y_j|, |Y_j''|, |Y_j^(4)| (the last between carriages)
    if hasattr(fam, "curvature_step"):
        fam = fam.with_step(fam.curvature_step(eps, weights=Y0))
    Yx, Yxx = shapes(x, (0, 2))  # (nx, n)
    sx = static[0](x) if static is not None else np.zeros(len(x))
    sxx = static[2](x) if static is not None else np.zeros(len(x))
    s2 = static[3] if static is not None else 0.0
    s4 = static[4] if static is not None else 0.0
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
        R = len(rows)
        sub = fam.subset(rows)
        Wn = _needed(k0[rows], h[rows], hi[rows], W)
        tau, Q, valid, first = _window(sub, k0[rows], Wn, hi[rows])
        base = np.einsum("xn,bnt->bxt", Yx, Q)  # (R, nx, W+1)
        Qa, Q2 = sub.grid_bound(tau, 0), sub.grid_bound(tau, 2)
        Mtt = np.einsum("n,bnw->bw", Y0, Q2)
        ht2 = (tau[:, 1:] - tau[:, :-1])[:, None, :] ** 2
        hx2 = hx[None, :, None] ** 2
        glob = np.einsum("n,bnw->bw", Y2, Qa)
        pts = (np.arange(Wn + 1)[None, :] <= np.minimum(first, Wn)[:, None])[:, None, :]
        for o in range(no):
            ws = 1.0 if with_s[o] else 0.0
            A = np.abs(base + sx[None, :, None]) if with_s[o] else np.abs(base)
            A *= pts  # |f| >= 0: points past the end count as 0
            flat = A.reshape(R, -1)
            k = np.argmax(flat, axis=1)
            val = flat[np.arange(R), k]
            ix, it = np.unravel_index(k, A.shape[1:])
            better = val > best[rows, o]
            best[rows, o] = np.where(better, val, best[rows, o])
            best_x[rows, o] = np.where(better, x[ix], best_x[rows, o])
            best_t[rows, o] = np.where(better, tau[np.arange(R), it], best_t[rows, o])
            scale[rows, o] = np.maximum(scale[rows, o], val)
            corner = np.maximum(
                np.maximum(A[:, :-1, :-1], A[:, 1:, :-1]), np.maximum(A[:, :-1, 1:], A[:, 1:, 1:])
            )
            tol = (best[rows, o] + PEAK_RTOL * scale[rows, o])[:, None, None]
            # the global bound of f_xx first; where even that clears a rectangle, nothing more is needed
            rough = corner + (hx2 * (glob + ws * s2)[:, None, :] + ht2 * Mtt[:, None, :]) / 8
            r, i, j = np.nonzero(valid[:, None, :] & (rough > tol))
            if not len(r):
                continue
            # |f_xx| on the rectangle: its largest corner value plus the bilinear error of f_xx itself
            # (|f_xxxx| <= sum |Y_j^(4)| |Q_j| + |s^(4)|, |f_xxtt| <= sum |Y_j''| |Q_j''|)
            cxx = np.zeros(len(r))
            for di, dj in ((0, 0), (1, 0), (0, 1), (1, 1)):
                fx = np.einsum("kn,kn->k", Yxx[i + di], Q[r, :, j + dj]) + ws * sxx[i + di]
                cxx = np.maximum(cxx, np.abs(fx))
            x4 = np.einsum("n,kn->k", Y4, Qa[r, :, j]) + ws * s4
            xtt = np.einsum("n,kn->k", Y2, Q2[r, :, j])
            h2x, h2t = hx[i] ** 2, ht2[r, 0, j]
            mxx = np.minimum(cxx + (h2x * x4 + h2t * xtt) / 8, glob[r, j] + ws * s2)
            ub = corner[r, i, j] + (h2x * mxx + h2t * Mtt[r, j]) / 8
            keep = ub > tol[r, 0, 0]
            r, i, j, mxx = r[keep], i[keep], j[keep], mxx[keep]
            if len(r):
                cands.append(
                    (
                        np.full(len(r), o),
                        rows[r],
                        x[i],
                        x[i + 1],
                        tau[r, j],
                        tau[r, j + 1],
                        A[r, i, j],
                        A[r, i + 1, j],
                        A[r, i, j + 1],
                        A[r, i + 1, j + 1],
                        mxx,
                        Mtt[r, j],
                    )
                )
        k0[rows] += Wn

    def value(oo, b, xs, ts):
        f = np.einsum("nj,nj->n", shapes(xs, (0,))[0], fam.point_all(b, ts, 0))
        if static is not None:
            f = f + np.where(with_s[oo], static[0](xs), 0.0)
        return np.abs(f)

    scale = _group_scale(scale, groups)
    if cands:
        c = [np.concatenate(part) for part in zip(*cands)]
        _refine_2d(value, best, best_x, best_t, scale, (x[-1] - x[0]) * 1e-13, fam.step, *c)
    _polish_2d(fam, shapes, static, with_s, best, best_x, best_t, x[0], x[-1], hi)
    return best, best_x, best_t


def _refine_2d(
    value, best, best_x, best_t, scale, xtol, step, o, b, x0, x1, t0, t1, f00, f10, f01, f11, mxx, mtt
) -> None:
    """Split candidate rectangles (across the larger error term) until none can beat the incumbent."""
    for _ in range(MAX_LEVELS):
        ex, et = (x1 - x0) ** 2 * mxx / 8, (t1 - t0) ** 2 * mtt / 8
        ub = np.maximum(np.maximum(f00, f10), np.maximum(f01, f11)) + ex + et
        keep = (ub > best[b, o] + PEAK_RTOL * scale[b, o]) & np.isfinite(ub)
        keep &= (x1 - x0 > xtol) | (t1 - t0 > TTOL * np.maximum(t1, step[b]))
        if not keep.any():
            return
        o, b, x0, x1, t0, t1, f00, f10, f01, f11, mxx, mtt, ex, et = (
            a[keep] for a in (o, b, x0, x1, t0, t1, f00, f10, f01, f11, mxx, mtt, ex, et)
        )
        sx = ex >= et  # split in x (else in time)
        xm = np.where(sx, 0.5 * (x0 + x1), x0)
        tm = np.where(sx, t0, 0.5 * (t0 + t1))
        # the two new points: on the low and high edges of the other coordinate
        pa_x, pa_t = np.where(sx, xm, x0), np.where(sx, t0, tm)
        pb_x, pb_t = np.where(sx, xm, x1), np.where(sx, t1, tm)
        N = len(o)
        px, pt = np.r_[pa_x, pb_x], np.r_[pa_t, pb_t]
        oo, bb = np.r_[o, o], np.r_[b, b]
        vals = value(oo, bb, px, pt)
        fa, fb = vals[:N], vals[N:]
        order = np.argsort(vals)
        oo, bb, val, xx, tt = oo[order], bb[order], vals[order], px[order], pt[order]
        better = val > best[bb, oo]
        best[bb[better], oo[better]] = val[better]
        best_x[bb[better], oo[better]] = xx[better]
        best_t[bb[better], oo[better]] = tt[better]
        # x split: left child corners (f00, fa, f01, fb), right child (fa, f10, fb, f11);
        # time split: low child (f00, f10, fa, fb), high child (fa, fb, f01, f11)
        x0, x1 = np.r_[x0, np.where(sx, xm, x0)], np.r_[np.where(sx, xm, x1), x1]
        t0, t1 = np.r_[t0, np.where(sx, t0, tm)], np.r_[np.where(sx, t1, tm), t1]
        f00, f10, f01, f11 = (
            np.r_[f00, fa],
            np.r_[np.where(sx, fa, f10), np.where(sx, f10, fb)],
            np.r_[np.where(sx, f01, fa), np.where(sx, fb, f01)],
            np.r_[fb, f11],
        )
        o, b = np.r_[o, o], np.r_[b, b]
        mxx, mtt = np.r_[mxx, mxx], np.r_[mtt, mtt]


def _polish_2d(fam, shapes, static, with_s, best, best_x, best_t, x_lo, x_hi, hi) -> None:
    """2-D Newton on the gradient of |f| from each maximum, kept where it does not lower the value."""
    B, no = best.shape
    b = np.repeat(np.arange(B), no)
    ws = np.tile(with_s, B)
    xs, ts, val = best_x.ravel().copy(), best_t.ravel().copy(), best.ravel().copy()
    for _ in range(3):
        Y, Y1, Y2 = shapes(xs, (0, 1, 2))
        Q = [fam.point_all(b, ts, k) for k in (0, 1, 2)]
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
        vn = np.einsum("nj,nj->n", shapes(xn, (0,))[0], fam.point_all(b, tn, 0))
        if static is not None:
            vn = vn + np.where(ws, static[0](xn), 0.0)
        vn = np.abs(vn)
        better = vn >= val
        xs, ts, val = np.where(better, xn, xs), np.where(better, tn, ts), np.where(better, vn, val)
    best[:] = val.reshape(B, no)
    best_x[:] = xs.reshape(B, no)
    best_t[:] = ts.reshape(B, no)
