"""Guaranteed searches on families of smooth functions of time: global maxima, of functions and of
fields (the first rise through zero, the engine's event search, is :mod:`hoistdyn.engine.rise`).

A *family* (:class:`hoistdyn.engine.expoly.ExpPolyFamily`, or the RK4 solver's piecewise cubics) holds
F functions of B cases on [0, duration] and gives values on a grid, at points, and an upper bound
M_k of |g^(k)| over any interval. On an interval [a, b] of width h, g <= max(g(a), g(b)) + M_2 h^2 / 8
(the linear interpolant plus its error bound). That bound proves an interval free of a root or of a
larger value, so the searches scan a grid, keep only the intervals the bound cannot clear and split
those until the answer is certain to the tolerance: no root is skipped, no peak missed, however
coarse the grid (the grid only sets the cost).

Everything is vectorised over cases and functions; every loop is over refinement levels. The scan
windows are reduced by compiled one-pass kernels (:mod:`hoistdyn.engine.kernels`): each window's
extremes, and the field's column maxima and the rectangles that may hold its peak.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from . import kernels, peaks

#: values within RTOL of the function's scale are treated as equal (roundoff of the grid values)
RTOL = 1e-11
#: a maximum is certain to PEAK_RTOL of the function's scale (then Newton polishes its time and value)
PEAK_RTOL = 1e-9
#: grids on which the interval bound is this fraction of a function's size: coarser grids cost less
#: to scan and leave more intervals to split (the results do not depend on them)
PEAK_EPS = 2e-2
#: the same for a field's time grid (its x lines add the rest; bench/search_settings.py measures both)
FIELD_EPS = 1e-2
#: relative time tolerance of a located root
TTOL = 1e-15
MAX_LEVELS = 200


def window_size(B: int, F: int, m: int, budget: float = 3e6) -> int:
    """Grid points per window so that the (B, F, window) and (B, window, m) arrays stay small."""
    return int(np.clip(budget / max(B * max(F, m, 1), 1), 32, 4096))


def _window(fam, k0: NDArray, W: int, hi: NDArray):
    """Grid tau = (k0 + j) h, j = 0..W per case, cut at hi; values there, and the index of the cut
    (W + 1 where the window ends before hi): intervals j < min(first, W) are in [0, hi]."""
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
        V[cut, :, first[cut]] = fam.point_all(cut, hi[cut])  # (all F from one exponential)
    return tau, V, first


def _needed(k0: NDArray, h: NDArray, hi: NDArray, W: int) -> int:
    """Grid intervals this window needs: the most any case has left, at most W."""
    return int(min(W, max(1, np.ceil(np.max((hi - k0 * h) / h) - 1e-9))))


def _scan_windows(fam, hi: NDArray, key: NDArray, W: int, cells_per_row: int):
    """The scan windows of every wanted row, block by block (:func:`_blocks`), each window's rows
    side by side: yields (rows, family of those rows, tau, values, last interval index per row,
    group_best) with group_best(best) each row's group best (the group's scan so far)."""
    h = fam.step
    for block in _blocks(key, cells_per_row):  # (a group's scan does not depend on the other groups)
        kb = key[block]
        k0 = np.zeros(len(block))
        while True:
            act = np.flatnonzero(k0 * h[block] < hi[block])
            if not len(act):
                break
            rows = block[act]
            sub = fam.subset(rows)
            Wn = _needed(k0[act], h[rows], hi[rows], W)
            tau, V, first = _window(sub, k0[act], Wn, hi[rows])

            def group_best(best, block=block, kb=kb, act=act):
                """This window's rows' group bests in ``best`` (B, F), their groups' scan so far."""
                return _group_best(best[block], kb)[act]

            yield rows, sub, tau, V, np.minimum(first, Wn), group_best
            k0[act] += Wn


#: grid values per block of a scan's rows: a scan window's arrays then stay in the processor's
#: cache (some 4 MB each), which two cores scanning side by side feel (docs/speed.md)
BLOCK_CELLS = 500_000


def _blocks(key: NDArray, cells_per_row: int) -> list[NDArray]:
    """The rows a scan needs (any function wanted), in blocks of whole groups of at most
    :data:`BLOCK_CELLS` grid values (or one group), each block's rows ascending.

    A group's scan reads only its own rows, so the blocks find the candidates of one scan over all
    rows, in the same order within each group. Rows whose functions belong to different groups
    (the groups could not be cut apart) make one block of them all.
    """
    B, F = key.shape
    wanted = key >= 0
    rows = np.flatnonzero(wanted.any(axis=1))
    group = np.where(wanted, key // F, -1).max(axis=1)
    low = np.where(wanted, key // F, np.iinfo(np.int64).max).min(axis=1)
    per_block = max(1, BLOCK_CELLS // max(cells_per_row, 1))
    if len(rows) <= per_block or np.any(low[rows] != group[rows]):
        return [rows] if len(rows) else []
    rows = rows[np.argsort(group[rows], kind="stable")]
    g = group[rows]
    starts = np.flatnonzero(g[1:] != g[:-1]) + 1  # where each group but the first begins
    cuts = [0]
    for s, end in zip(starts, [*starts[1:], len(rows)]):
        if end - cuts[-1] > per_block:  # the group that begins at s would overfill the block
            cuts.append(s)
    return [np.sort(rows[a:b]) for a, b in zip(cuts, [*cuts[1:], len(rows)])]


def maximize(
    fam, hi: NDArray | None = None, eps: float | None = None, groups: NDArray | None = None
) -> tuple[NDArray, NDArray]:
    """Global maximum of every function on [0, hi] (default: duration): (value, tau), each (B, F).

    The grid is the coarsest on which the interval bound stays below ``eps`` (default
    :data:`PEAK_EPS`) of each function's size.
    ``groups`` (B,) or (B, F): rows that are parts of one quantity (the segments of one case), -1 for
    a row whose function is not wanted (left at -inf). Only the group's maximum is certified: the
    tolerance is relative to the group's largest size, and a row's interval is dropped as soon as it
    cannot beat the best value of the whole group (so a segment that holds no peak costs little);
    the other rows' values are the lower values their own search reached. The scan runs in blocks
    of whole groups (:func:`_scan_windows`), so that a window's arrays stay in the processor's cache.
    """
    eps = PEAK_EPS if eps is None else eps
    if hasattr(fam, "curvature_step"):
        fam = fam.with_step(fam.curvature_step(eps))
    B, F = fam.shape
    hi = fam.duration if hi is None else np.asarray(hi, float)
    W = window_size(B, F, fam.lam.shape[1] if hasattr(fam, "lam") else 4)
    best = np.full((B, F), -np.inf)
    best_t = np.zeros((B, F))
    scale = np.zeros((B, F))
    key = _group_keys(groups, B, F)
    cands = []
    for rows, sub, tau, V, last, group_best in _scan_windows(fam, hi, key, W, F * (W + 1)):
        # the largest and least value over the points up to the end (one pass, compiled)
        j, v, vmin = kernels.extremes(V, last)
        better = v > best[rows]
        best[rows] = np.where(better, v, best[rows])
        best_t[rows] = np.where(better, tau[np.arange(len(rows))[:, None], j], best_t[rows])
        scale[rows] = np.maximum(scale[rows], np.maximum(np.abs(v), np.abs(vmin)))
        bnd = sub.grid_bound(tau, 2)
        hw = tau[:, 1:] - tau[:, :-1]
        thr = group_best(best) + PEAK_RTOL * scale[rows]
        # an interval is kept when max(g_a, g_b) + bound h^2 / 8 > thr (one compiled pass)
        r, f, jj = kernels.intervals_above(V, last, bnd, hw, thr).T
        if len(r):
            cands.append(
                (rows[r], f, tau[r, jj], tau[r, jj + 1], V[r, f, jj], V[r, f, jj + 1], bnd[r, f, jj])
            )
    scale = _group_scale(scale, key)
    if cands:
        b, f, a, c, va, vc, bd = (np.concatenate(x) for x in zip(*cands))
        _refine_1d(fam, best, best_t, scale, key, b, f, a, c, va, vc, bd)
    _polish_1d(fam, best, best_t, hi, _group_top(best, key))
    best[key < 0] = -np.inf
    return best, best_t


def _group_keys(groups: NDArray | None, B: int, F: int) -> NDArray:
    """(B, F) index of each row's function in its group, -1 where it is not wanted."""
    if groups is None:
        return np.arange(B * F).reshape(B, F)
    G = np.asarray(groups)
    G = np.broadcast_to(G[:, None], (B, F)) if G.ndim == 1 else G
    return np.where(G >= 0, G * F + np.arange(F)[None, :], -1)


def _group_max(values: NDArray, key: NDArray, elsewhere) -> NDArray:
    """The largest of ``values`` over each row's group, ``elsewhere`` where the row is not wanted."""
    return kernels.group_max(values, key, elsewhere)


def _group_best(best: NDArray, key: NDArray) -> NDArray:
    """The best value of each row's group (inf where the row is not wanted: nothing is kept there)."""
    return _group_max(best, key, np.inf)


def _group_top(best: NDArray, key: NDArray) -> NDArray:
    """(B, F) True at one row of each group holding the group's best value (the one to polish)."""
    b, f = np.nonzero(key >= 0)
    i = kernels.largest_by_key(key[b, f], best[b, f])
    out = np.zeros(key.shape, bool)
    out[b[i], f[i]] = True
    return out


def _group_scale(scale: NDArray, key: NDArray) -> NDArray:
    """Each row's scale raised to the largest of its group (per function)."""
    return _group_max(scale, key, scale)


def _refine_1d(fam, best, best_t, scale, key, b, f, a, c, va, vc, bd) -> None:
    """Split candidate intervals until none can hold a value above its group's best by the tolerance.

    On a smooth family an interval also carries g' at its ends: g is at most the largest value of its
    cubic Hermite interpolant plus sup|g''''| h^4 / 384, a bound that shrinks as h^4 (so a peak is
    certain after a few splits, where the h^2 bound needs a dozen); the smaller bound is used, and
    an interval is split where the interpolant peaks (the value there is within the h^4 term of the
    interval's maximum, so the group's best rises at once; kept off the ends, so each split shrinks
    the interval). An overflowed bound cannot be refined: such a case reports what the grid found.
    Compiled, one level at a time over all intervals (:func:`hoistdyn.engine.peaks.refine`).
    """
    hermite = getattr(fam, "smooth", False)
    # the intervals whose h^2 bound already falls below the best the scan found (the refinement's
    # first threshold) would be dropped before any split: drop them before their bounds are formed
    keep = np.maximum(va, vc) + bd * (c - a) ** 2 / 8 > _group_best(best, key)[b, f] + PEAK_RTOL * scale[b, f]
    b, f, a, c, va, vc, bd = (x[keep] for x in (b, f, a, c, va, vc, bd))
    b4 = fam.bound(b, f, a, c, 4) if hermite else np.zeros(len(b))
    peaks.refine(
        fam, best, best_t, scale, key, b, f, a, c, va, vc, bd, b4, hermite, PEAK_RTOL, TTOL, MAX_LEVELS
    )


def _scatter_best(best, b, f, v, *where) -> None:
    """best[b, f] = max(best, v), and each (target, values) pair of ``where`` written where it rose.

    Among equal values for one (b, f) the first in order wins: the order of one case's points is its
    own, so the choice does not depend on the other cases of a batch. NaN never wins.
    """
    flat = b * best.shape[1] + f
    top = best.reshape(-1).copy()
    np.fmax.at(top, flat, v)
    win = np.flatnonzero((v == top[flat]) & (v > best.reshape(-1)[flat]))
    if not len(win):
        return
    win = win[np.unique(flat[win], return_index=True)[1]]
    bw, fw = b[win], f[win]
    best[bw, fw] = v[win]
    for target, values in where:
        target[bw, fw] = values[win]


def _polish_1d(fam, best, best_t, hi, wanted) -> None:
    """Newton on g' = 0 from each wanted maximum (quadratic convergence), kept if it does not lower g
    (compiled: :func:`hoistdyn.engine.peaks.polish`)."""
    b, f = np.nonzero(wanted)
    peaks.polish(fam, best, best_t, hi, b, f)


def maximize_field(
    fam,
    shapes,
    norms: tuple[NDArray, NDArray, NDArray],
    x: NDArray,
    objectives,
    static=None,
    hi: NDArray | None = None,
    eps: float | None = None,
    groups: NDArray | None = None,
    kinks: NDArray | None = None,
):
    """Global maxima over (x, tau) of ``|Y(x)^T Q(tau) + [s(x)]|``, e.g. the girder deflection.

    fam: the family of Q (F = n functions); shapes(x, orders) -> [Y^(k)(x) (len(x), n)] (x-derivatives
    in physical units); norms: sup |Y_j^(k)| over the span for k = 0..4, (n,) each; x: the initial
    lines (the ends of the domain and the carriages included); objectives: one bool per objective,
    whether s(x) is added; static: (s(x), s', s'', sup|s''|, sup|s^(4)|, sup|s'''|) or None; kinks:
    the x between which Y and s are smooth (the carriages, each one of the lines x; the domain's
    ends are added).

    On a rectangle |f| is at most its largest corner value plus the bilinear interpolant's error
    bound (hx^2 sup|f_xx| + ht^2 sup|f_tt|) / 8, with |f_tt| <= sum_j sup|Y_j| sup|Q_j''| over the
    time interval and |f_xx| bounded the same way from its own corner values (Y is smooth between
    the carriages); a rectangle is split across whichever term is larger. The time grid is the
    coarsest on which the time term stays below ``eps`` (default :data:`FIELD_EPS`) of the field's
    size. ``groups`` as in :func:`maximize`, (B,) or (B, len(objectives)).
    Returns (value, x, tau), each (B, len(objectives)).
    """
    B, n = fam.shape
    hi = fam.duration if hi is None else np.asarray(hi, float)
    no = len(objectives)
    with_s = np.asarray(objectives, bool)
    x = np.asarray(x, float)
    Y0, _, Y2, _, Y4 = norms  # sup |Y_j|, |Y_j''|, |Y_j^(4)| (the last between carriages)
    eps = FIELD_EPS if eps is None else eps
    if hasattr(fam, "curvature_step"):
        fam = fam.with_step(fam.curvature_step(eps, weights=Y0))
    Yx, Yxx = shapes(x, (0, 2))  # (nx, n)
    sx = static[0](x) if static is not None else np.zeros(len(x))
    sxx = static[2](x) if static is not None else np.zeros(len(x))
    ws = with_s.astype(float)  # (no,): whether each objective adds s(x)
    S, Sxx = ws[:, None] * sx, ws[:, None] * sxx  # (no, nx)
    s2 = static[3] if static is not None else 0.0
    s4 = static[4] if static is not None else 0.0
    W = window_size(B, n * max(len(x), 1), fam.lam.shape[1] if hasattr(fam, "lam") else 4)
    best = np.full((B, no), -np.inf)
    best_x, best_t = np.zeros((B, no)), np.zeros((B, no))
    scale = np.zeros((B, no))
    key = _group_keys(groups, B, no)
    cands = []
    hx = np.diff(x)
    # (the window's Q, (rows, n, W), is its largest array)
    for rows, sub, tau, Q, last, group_best in _scan_windows(fam, hi, key, W, 3 * n * (W + 1)):
        R = len(rows)
        # sum_j Y0_j sup|Q_j''|, and the same for Y2 |Q|, Y4 |Q|, Y2 |Q''| (each (R, W))
        Mtt, glob, x4, xtt = sub.field_bounds(tau, Y0, Y2, Y4)
        ht2 = (tau[:, 1:] - tau[:, :-1]) ** 2
        # the largest |f| over the x lines at each instant (compiled, one pass over the window)
        col, it, ix = kernels.field_columns(Yx, S, Q, last)
        val = np.take_along_axis(col, it[:, :, None], axis=2)[:, :, 0].T  # (R, no)
        better = val > best[rows]
        best[rows] = np.where(better, val, best[rows])
        best_x[rows] = np.where(better, x[ix.T], best_x[rows])
        best_t[rows] = np.where(better, tau[np.arange(R)[:, None], it.T], best_t[rows])
        scale[rows] = np.maximum(scale[rows], val)
        tol = (group_best(best) + PEAK_RTOL * scale[rows]).T  # (no, R)
        # then the rectangles that may hold a peak: the time intervals first, with the global bound
        # of f_xx (gxx), then the x intervals of those alone, with ever finer bounds of f_xx
        gxx = glob[None] + (ws * s2)[:, None, None]
        x4 = x4[None] + (ws * s4)[:, None, None]
        ints, reals = kernels.field_candidates(Yx, Yxx, S, Sxx, Q, col, last, tol, gxx, Mtt, x4, xtt, hx, ht2)
        if len(ints):
            o, r, j, i = ints.T
            cands.append(
                (
                    o,
                    rows[r],
                    x[i],
                    x[i + 1],
                    tau[r, j],
                    tau[r, j + 1],
                    *reals.T,
                    Mtt[r, j],
                    Yx[i],
                    Yx[i + 1],
                    S[o, i],
                    S[o, i + 1],
                    Q[r, :, j],
                    Q[r, :, j + 1],
                    ws[o],
                )
            )

    def shape_at(xs):
        """Y(x) and s(x) at the points xs (each distinct x once: splits share their x lines)."""
        u, inv = np.unique(xs, return_inverse=True)
        Y = shapes(u, (0,))[0][inv]
        return Y, (static[0](u)[inv] if static is not None else np.zeros(len(xs)))

    scale = _group_scale(scale, key)
    if cands:
        c = [np.concatenate(part) for part in zip(*cands)]
        local, boxes = None, None
        if getattr(fam, "smooth", False):
            knots = np.union1d([x[0], x[-1]], [] if kinks is None else kinks)

            def local(b, o, xs, ts):
                """Boxes around the maxima Newton reaches from (xs, ts) (the values it finds join best)."""
                xs, ts, val = _newton_2d(
                    fam, shapes, static, with_s[o], b, xs, ts, (x[0], x[-1]), hi, kinks, NEWTON_STEPS
                )
                _scatter_best(best, b, o, val, (best_x, xs), (best_t, ts))
                limit = _group_best(best, key)[b, o] + PEAK_RTOL * scale[b, o]
                return peak_boxes(fam, shapes, norms, static, with_s[o], knots, b, xs, ts, limit, hi)

            b, o = np.nonzero(_group_top(best, key) & np.isfinite(best))
            boxes = _no_boxes(best.shape)
            for table, v in zip(boxes, local(b, o, best_x[b, o], best_t[b, o])):
                table[b, o] = v
        _refine_2d(
            shape_at,
            fam.point_all,
            best,
            best_x,
            best_t,
            scale,
            key,
            (x[-1] - x[0]) * 1e-13,
            fam.step,
            c,
            boxes,
            local,
        )
    # every group's best, polished where it now lies (a position converges only on the gradient)
    top = _group_top(best, key)
    _polish_2d(fam, shapes, static, with_s, best, best_x, best_t, x[0], x[-1], hi, top, kinks)
    best[key < 0] = -np.inf
    return best, best_x, best_t


def _refine_2d(
    shape_at, q_at, best, best_x, best_t, scale, key, xtol, step, cands, boxes=None, local=None
) -> None:
    """Split candidate rectangles (across the larger error term) until none can beat its group's best.

    A rectangle carries Y and s at its x edges and Q at its time edges, so an x split evaluates the
    shapes at the new x alone and a time split the closed form at the new time alone. With
    ``boxes`` ((B, objectives) tables of :func:`peak_boxes` around each group's best value) and
    ``local`` (such boxes around the maxima Newton reaches from given points), a rectangle also
    carries a box in which nothing beats the group's best, and is dropped once inside it: first its
    row's box, then, for the rectangles still alive and outside theirs after :data:`BOX_LEVEL`
    splits (near another peak almost as high), one around the peak nearest them.
    """
    o, b, x0, x1, t0, t1, f00, f10, f01, f11, mxx, mtt, Y0, Y1, S0, S1, Q0, Q1, ws = cands
    box = None if boxes is None else [table[b, o] for table in boxes]
    for level in range(MAX_LEVELS):
        ex, et = (x1 - x0) ** 2 * mxx / 8, (t1 - t0) ** 2 * mtt / 8
        ub = np.maximum(np.maximum(f00, f10), np.maximum(f01, f11)) + ex + et
        keep = (ub > _group_best(best, key)[b, o] + PEAK_RTOL * scale[b, o]) & np.isfinite(ub)
        keep &= (x1 - x0 > xtol) | (t1 - t0 > TTOL * np.maximum(t1, step[b]))
        if box is not None:
            keep &= ~_inside(x0, x1, t0, t1, box)
            if level >= BOX_LEVEL and (level - BOX_LEVEL) % 2 == 0:
                # per row, a box around the peak nearest the highest corner of the rectangles alive
                # outside their box: those it holds are dropped, the others try again two levels on
                k = np.flatnonzero(keep & ((x1 < box[0]) | (x0 > box[1]) | (t1 < box[2]) | (t0 > box[3])))
                if len(k):
                    corners = np.stack([f00[k], f10[k], f01[k], f11[k]])
                    v = corners.max(axis=0)
                    _, which = np.unique(b[k] * best.shape[1] + o[k], return_inverse=True)
                    top = kernels.largest_by_key(which, v)  # one per row, in the order of ``which``
                    # the highest corner: 0 (x0, t0), 1 (x1, t0), 2 (x0, t1), 3 (x1, t1)
                    c = np.argmax(corners[:, top], axis=0)
                    j = k[top]
                    new = local(b[j], o[j], np.where(c % 2 == 0, x0[j], x1[j]), np.where(c < 2, t0[j], t1[j]))
                    new = [z[which] for z in new]
                    held = _inside(x0[k], x1[k], t0[k], t1[k], new)
                    for z, nz in zip(box, new):
                        z[k[held]] = nz[held]
                    keep[k[held]] = False
        if not keep.any():
            return
        sx = ex >= et  # split in x (else in time)
        X, T = np.flatnonzero(keep & sx), np.flatnonzero(keep & ~sx)
        # x split: the new x line at both time edges
        xm = 0.5 * (x0[X] + x1[X])
        Ym, Sm = shape_at(xm)
        Sm = Sm * ws[X]
        fa_x = np.abs(np.einsum("kn,kn->k", Ym, Q0[X]) + Sm)  # (xm, t0)
        fb_x = np.abs(np.einsum("kn,kn->k", Ym, Q1[X]) + Sm)  # (xm, t1)
        # time split: the new instant at both x edges
        tm = 0.5 * (t0[T] + t1[T])
        Qm = q_at(b[T], tm)
        fa_t = np.abs(np.einsum("kn,kn->k", Y0[T], Qm) + S0[T])  # (x0, tm)
        fb_t = np.abs(np.einsum("kn,kn->k", Y1[T], Qm) + S1[T])  # (x1, tm)
        _scatter_best(
            best,
            np.concatenate((b[X], b[X], b[T], b[T])),
            np.concatenate((o[X], o[X], o[T], o[T])),
            np.concatenate((fa_x, fb_x, fa_t, fb_t)),
            (best_x, np.concatenate((xm, xm, x0[T], x1[T]))),
            (best_t, np.concatenate((t0[X], t1[X], tm, tm))),
        )
        # children: x split left (x0, xm), right (xm, x1); time split low (t0, tm), high (tm, t1)
        p = np.concatenate((X, X, T, T))
        o, b, mxx, mtt, ws = o[p], b[p], mxx[p], mtt[p], ws[p]
        if box is not None:
            box = [z[p] for z in box]
        x0, x1 = np.concatenate((x0[X], xm, x0[T], x0[T])), np.concatenate((xm, x1[X], x1[T], x1[T]))
        t0, t1 = np.concatenate((t0[X], t0[X], t0[T], tm)), np.concatenate((t1[X], t1[X], tm, t1[T]))
        Y0, Y1 = np.concatenate((Y0[X], Ym, Y0[T], Y0[T])), np.concatenate((Ym, Y1[X], Y1[T], Y1[T]))
        S0, S1 = np.concatenate((S0[X], Sm, S0[T], S0[T])), np.concatenate((Sm, S1[X], S1[T], S1[T]))
        Q0, Q1 = np.concatenate((Q0[X], Q0[X], Q0[T], Qm)), np.concatenate((Q1[X], Q1[X], Qm, Q1[T]))
        f00, f10, f01, f11 = (
            np.concatenate((f00[X], fa_x, f00[T], fa_t)),
            np.concatenate((fa_x, f10[X], f10[T], fb_t)),
            np.concatenate((f01[X], fb_x, fa_t, f01[T])),
            np.concatenate((fb_x, f11[X], fb_t, f11[T])),
        )


def _no_boxes(shape) -> list[NDArray]:
    """Empty boxes (x_lo, x_hi, t_lo, t_hi) = (inf, -inf, inf, -inf): no rectangle lies inside one."""
    return [np.full(shape, v) for v in (np.inf, -np.inf, np.inf, -np.inf)]


def _inside(x0, x1, t0, t1, box) -> NDArray:
    """Rectangles [x0, x1] x [t0, t1] inside their boxes (x_lo, x_hi, t_lo, t_hi)."""
    return (x0 >= box[0]) & (x1 <= box[1]) & (t0 >= box[2]) & (t1 <= box[3])


def _polish_2d(
    fam, shapes, static, with_s, best, best_x, best_t, x_lo, x_hi, hi, wanted, knots=None, steps=3
) -> None:
    """2-D Newton on the gradient of |f| from each wanted maximum (see :func:`_newton_2d`)."""
    b, o = np.nonzero(wanted)
    xs, ts, val = _newton_2d(
        fam,
        shapes,
        static,
        with_s[o],
        b,
        best_x[b, o],
        best_t[b, o],
        (x_lo, x_hi),
        hi,
        knots,
        steps,
    )
    best[b, o] = val
    best_x[b, o] = xs
    best_t[b, o] = ts


_JET = ((0, 0), (1, 0), (2, 0), (0, 1), (0, 2), (1, 1))  # (x order, t order) of f, f_x, f_xx, f_t, f_tt, f_xt


def _field_jet(fam, shapes, static, ws, b, xs, ts, jet=True, size=False) -> list[NDArray]:
    """f = Y(x)^T Q(t) + ws s(x) at points (each (N,)); with ``jet`` also f_x, f_xx, f_t, f_tt, f_xt;
    with ``size`` (no jet) f and sum |Y_j Q_j| + |ws s|, the scale of f's roundoff."""
    orders = (0, 1, 2) if jet else (0,)
    Y = shapes(xs, orders)
    Q = fam.point_all_orders(b, ts, orders)
    out = [np.einsum("nj,nj->n", Y[i], Q[k]) for i, k in (_JET if jet else _JET[:1])]
    if size:
        out.append(np.einsum("nj,nj->n", np.abs(Y[0]), np.abs(Q[0])))
    if static is not None:
        for k in orders:
            sk = ws * static[k](xs)
            out[k] = out[k] + sk
            if size:
                out[-1] = out[-1] + np.abs(sk)
    return out


def _newton_2d(fam, shapes, static, ws, b, xs, ts, x_range, hi, knots, steps):
    """Newton on the gradient of |f| from (xs, ts), ``steps`` >= 1 steps, each kept unless it
    lowers |f| by more than the roundoff of its sum: (xs, ts, |f|); a point that a step leaves
    where it is takes no more (a fixed point). Near the peak a step gains less
    than that roundoff, so a strict test would stop at a random point sqrt(eps) wide; this one
    converges on the gradient. A point on a knot (where f may have a kink in x, as the moment under
    a carriage has) moves in time along it; one at an end of the time, in x along that edge."""
    on_knot = np.isin(xs, knots) if knots is not None else np.zeros(len(xs), bool)
    ws = np.broadcast_to(np.asarray(ws, float), np.shape(xs))
    capx = (x_range[1] - x_range[0]) / 64
    out_x, out_t, out_v = np.array(xs, float), np.array(ts, float), np.zeros(len(xs))
    live = np.arange(len(xs))  # the points that moved at the last step
    for _ in range(steps):
        if not len(live):
            break
        f, fx, fxx, ft, ftt, fxt = _field_jet(fam, shapes, static, ws, b, xs, ts)
        val = np.abs(f)  # (on the path the trial points take: the test compares like with like)
        sg = np.where(f >= 0, 1.0, -1.0)
        fx, fxx, ft, ftt, fxt = sg * fx, sg * fxx, sg * ft, sg * ftt, sg * fxt
        det = fxx * ftt - fxt**2
        ok = (fxx < 0) & (det > 0)
        safe = np.where(ok, det, 1.0)
        dx = np.where(ok, -(ftt * fx - fxt * ft) / safe, 0.0)
        dt = np.where(ok, -(fxx * ft - fxt * fx) / safe, 0.0)
        edge_t = (ts <= 0) | (ts >= hi[b])
        dt = np.where(edge_t, 0.0, dt)
        dx = np.where(edge_t & (fxx < 0), -fx / np.where(fxx < 0, fxx, -1.0), dx)
        dt = np.where(on_knot & ~edge_t & (ftt < 0), -ft / np.where(ftt < 0, ftt, -1.0), dt)
        dx = np.where(on_knot, 0.0, dx)
        xn = np.clip(xs + np.clip(dx, -capx, capx), *x_range)
        tn = np.clip(ts + np.clip(dt, -fam.step[b], fam.step[b]), 0.0, hi[b])
        vn, size = _field_jet(fam, shapes, static, ws, b, xn, tn, jet=False, size=True)
        vn = np.abs(vn)
        better = vn >= val - 8 * np.finfo(float).eps * size
        x1, t1 = np.where(better, xn, xs), np.where(better, tn, ts)
        out_x[live], out_t[live], out_v[live] = x1, t1, np.where(better, vn, val)
        # a point this step left where it was is a fixed point: every further step would take the
        # same values there (f is evaluated point by point), so it leaves the iteration as it is
        moved = (x1 != xs) | (t1 != ts)
        live, b, xs, ts, ws, on_knot = (z[moved] for z in (live, b, x1, t1, ws, on_knot))
    return out_x, out_t, out_v


#: Newton steps from a point before a box is built around the maximum it reaches
NEWTON_STEPS = 4
#: after this many splits, rectangles still alive away from their box get one around their own peak
BOX_LEVEL = 4
#: the box of a peak tries half-widths of its x piece and of the grid step over 2^0 .. 2^-(BOX_SCALES - 1)
BOX_SCALES = 8


def peak_boxes(fam, shapes, norms, static, ws, knots, b, x0, t0, limit, hi) -> list[NDArray]:
    """Boxes around local maxima of |f| in which |f| cannot exceed ``limit`` (the group's best plus
    the tolerance): the 2-D refinement drops every rectangle inside one, so it need not split the
    neighbourhood of a peak down to the tolerance (its h^2 bounds need ~20 splits there).

    On each side of the point p = (x0, t0) of row b (f0 = |f(p)|, sign s), up to the next knot, with
    d = (dx, dt) = (rx u, rt v), |u|, |v| <= 1, Taylor's theorem gives
        s f(p + d) <= f0 + g.d + d^T H d / 2 + R,   R <= sum_{a+b=3} C(3, a) M_ab |dx|^a |dt|^b / 6,
    M_ab = sum_j sup|Y_j^(a)| sup|Q_j^(b)| (+ sup|s^(3)| for a = 3) over the box. As |u|^3, u^2 |v|
    <= u^2 and |u| v^2, |v|^3 <= v^2, R <= alpha u^2 + gamma v^2, and a side is certain when
      (A) [[H_xx rx^2 / 2 + alpha, H_xt rx rt / 2], [., H_tt rt^2 / 2 + gamma]] is negative
          semidefinite and f0 + |g_x| rx + |g_t| rt <= limit (a smooth peak), or
      (B) s f falls away from x0 on that side, |g_x| rx >= max(H_xx rx^2 / 2 + alpha, 0)
          + |H_xt| rx rt, H_tt rt^2 / 2 + gamma <= 0 and f0 + |g_t| rt <= limit (a peak on a knot:
          the moment under a carriage).
    At a knot a side's derivatives are taken a hair (delta) inside it, and the sliver behind that
    point is charged to the limit. The box also keeps f's sign (its variation bound is below f0),
    so |f| = s f in it. Of a geometric ladder of (rx, rt), the largest box that passes is kept;
    M_ab are bounded once, over the grid step on either side of t0.
    Returns (x_lo, x_hi, t_lo, t_hi), each (P,); an empty box (inf, -inf, ...) where none passes.
    """
    P = len(b)
    out = _no_boxes(P)
    if not P:
        return out
    N0, N1, N2, N3, _ = norms
    n = len(N0)
    ws = np.asarray(ws, float)
    delta = 1e-9 * (knots[-1] - knots[0])
    near = np.argmin(np.abs(x0[:, None] - knots[None, :]), axis=1)
    at_knot = np.abs(x0 - knots[near]) <= 4 * delta
    x0 = np.where(at_knot, knots[near], x0)
    lo = np.searchsorted(knots, x0 - 4 * delta, side="right") - 1
    up = np.searchsorted(knots, x0 + 4 * delta, side="left")
    reach = np.stack(
        [
            np.where(lo >= 0, x0 - knots[np.maximum(lo, 0)], 0.0),
            np.where(up < len(knots), knots[np.minimum(up, len(knots) - 1)] - x0, 0.0),
        ],
        axis=1,
    )  # (P, 2): left, right
    side = np.array([-1.0, 1.0])
    dl = np.where(at_knot, delta, 0.0)[:, None] * np.ones(2)
    xs = (x0[:, None] + side * dl).ravel()
    jet = _field_jet(fam, shapes, static, np.repeat(ws, 2), np.repeat(b, 2), xs, np.repeat(t0, 2))
    f, fx, fxx, ft, ftt, fxt = (z.reshape(P, 2) for z in jet)
    sg = np.where(f >= 0, 1.0, -1.0)
    f, fx, fxx, ft, ftt, fxt = (sg * z for z in (f, fx, fxx, ft, ftt, fxt))
    room = limit[:, None] - f  # (P, 2)
    T0 = fam.step[b]
    tl, th = np.maximum(t0 - T0, 0.0), np.minimum(t0 + T0, hi[b])
    bb, jj = np.repeat(b, n), np.tile(np.arange(n), P)
    Qb = [fam.bound(bb, jj, np.repeat(tl, n), np.repeat(th, n), k).reshape(P, n) for k in range(4)]
    M30 = Qb[0] @ N3 + ws * (static[5] if static is not None else 0.0)
    M21, M12, M03 = Qb[1] @ N2, Qb[2] @ N1, Qb[3] @ N0
    # the ladder: per point, side and time half-width T0 lad[j], the widest x half-width reach lad[i]
    # that passes (A) or (B) and keeps the sign (compiled, one pass)
    lad = 0.5 ** np.arange(BOX_SCALES)
    R = kernels.box_widths(f, fx, fxx, ft, ftt, fxt, room, dl, reach, T0, M30, M21, M12, M03, lad)
    area = R.sum(axis=1) * lad[None, :]
    k = np.argmax(area, axis=1)
    i = np.flatnonzero(area[np.arange(P), k] > 0)
    k = k[i]
    out[0][i] = x0[i] - R[i, 0, k]
    out[1][i] = x0[i] + R[i, 1, k]
    out[2][i] = t0[i] - T0[i] * lad[k]
    out[3][i] = t0[i] + T0[i] * lad[k]
    return out
