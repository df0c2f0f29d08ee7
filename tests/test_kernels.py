"""The compiled exponential-polynomial kernels against the closed form written out here in NumPy.

g(tau) = p(tau) + Re sum_j w_j exp(lambda_j tau): its k-th derivative is p^(k)(tau) +
Re sum_j w_j lambda_j^k exp(lambda_j tau). The reference below evaluates that directly, one
exponential per term, with NumPy's polynomial class for p^(k); the kernels advance exponentials by
products and run Horner on the derivative's coefficients. Agreement is to roundoff: 1e-12 of the
function's size for points, 1e-11 on grids of 3,000 steps (the products' rounding grows as i eps).
"""

import cmath

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hoistdyn import _compiled
from hoistdyn._compiled import pieces_before
from hoistdyn.engine import kernels
from hoistdyn.engine.expoly import ExpPolyFamily


def _family(rng, B, F, m, P, damped):
    lam = -rng.uniform(0.0, 5.0, (B, m)) * damped + 1j * rng.uniform(0.5, 800.0, (B, m))
    w = rng.normal(size=(B, F, m)) + 1j * rng.normal(size=(B, F, m))
    p = rng.normal(size=(B, F, P))
    return lam, w, p


def _reference(lam, w, p, b, f, tau, k):
    osc = (w[b, f] * lam[b] ** k * np.exp(lam[b] * tau[:, None])).real.sum(axis=1)
    poly = np.array([np.polynomial.Polynomial(p[bi, fi]).deriv(k)(t) for bi, fi, t in zip(b, f, tau)])
    return osc + poly


def _size(lam, w, p, b, f, k):
    """|g^(k)|'s scale on [0, 1]: sum |w| |lambda|^k + sum |p^(k) coefficients|."""
    return (np.abs(w[b, f]) * np.abs(lam[b]) ** k).sum(axis=1) + np.abs(p[b, f]).sum(axis=1) * 24


@pytest.mark.parametrize("damped", [False, True])
@pytest.mark.parametrize("P", [1, 3, 5])
def test_points_equal_the_closed_form_for_every_order(damped, P):
    rng = np.random.default_rng(10 * P + damped)
    lam, w, p = _family(rng, 7, 4, 9, P, damped)
    N = 400
    b, f, tau = rng.integers(0, 7, N), rng.integers(0, 4, N), rng.uniform(0.0, 1.0, N)
    orders = (0, 1, 2, 3, 4)
    got = kernels.points(lam, w, p, b, f, tau, orders)
    every = kernels.points_all(lam, w, p, b, tau, orders)
    for q, k in enumerate(orders):
        ref = _reference(lam, w, p, b, f, tau, k)
        tol = 1e-12 * _size(lam, w, p, b, f, k)
        assert np.all(np.abs(got[q] - ref) <= tol)
        assert np.all(np.abs(every[q][np.arange(N), f] - ref) <= tol)


@pytest.mark.parametrize("damped", [False, True])
def test_grid_equals_the_closed_form(damped):
    rng = np.random.default_rng(3 + damped)
    B, F, count = 5, 3, 3001
    lam, w, p = _family(rng, B, F, 8, 3, damped)
    start, h = rng.uniform(0.0, 0.5, B), np.full(B, 1.0 / (count - 1)) * rng.uniform(0.2, 0.5, B)
    got = kernels.grid(lam, w, p, start, h, count)
    tau = start[:, None] + h[:, None] * np.arange(count)
    for bi in range(B):
        for fi in range(F):
            n = np.full(count, bi), np.full(count, fi)
            ref = _reference(lam, w, p, *n, tau[bi], 0)
            assert np.all(np.abs(got[bi, fi] - ref) <= 1e-11 * _size(lam, w, p, *n, 0))


@settings(max_examples=40, deadline=None)
@given(
    B=st.integers(1, 6),
    F=st.integers(1, 5),
    m=st.integers(0, 10),
    P=st.integers(1, 5),
    N=st.integers(0, 30),
    seed=st.integers(0, 2**31),
)
def test_a_family_gives_the_same_values_at_points_on_grids_and_over_the_whole_family(B, F, m, P, N, seed):
    """Views, sub-families and index arrays of any integer type give what the closed form gives
    (the kernels copy to one layout and type; a wrong stride or dtype would read other numbers)."""
    rng = np.random.default_rng(seed)
    lam, w, p = _family(rng, B, F, m, P, True)
    fam = ExpPolyFamily(lam, w, p, np.ones(B)).subset(np.arange(B)[::-1])
    lam, w, p = lam[::-1], w[::-1], p[::-1]
    b = rng.integers(0, B, N).astype(np.int32)
    f = rng.integers(0, F, N).astype(np.uint8)
    tau = rng.uniform(0.0, 1.0, 2 * N)[::2]  # a strided view
    for k in range(3):
        ref = _reference(lam, w, p, b, f, tau, k)
        tol = 1e-12 * _size(lam, w, p, b, f, k) + 1e-300
        assert np.all(np.abs(fam.point_values(b, f, tau, k) - ref) <= tol)
        assert np.all(np.abs(fam.point_all(b, tau, k)[np.arange(N), f] - ref) <= tol)
    grid = fam.grid_values(np.zeros(B), np.full(B, 0.25), 5)
    for i, t in enumerate(np.arange(5) * 0.25):
        bb, ff = np.repeat(np.arange(B), F), np.tile(np.arange(F), B)
        ref = _reference(lam, w, p, bb, ff, np.full(B * F, t), 0)
        assert np.all(np.abs(grid[:, :, i].ravel() - ref) <= 1e-12 * _size(lam, w, p, bb, ff, 0) + 1e-300)


@settings(max_examples=60, deadline=None)
@given(
    R=st.integers(1, 6),
    F=st.integers(1, 4),
    W=st.integers(1, 40),
    ties=st.booleans(),
    nans=st.booleans(),
    seed=st.integers(0, 2**32 - 1),
)
def test_window_extremes_equal_numpy_over_the_points_up_to_each_end(R, F, W, ties, nans, seed):
    """The scan windows' one-pass reduction: argmax (first of equals, first NaN), max and min over
    the points 0 .. last of each row, as NumPy gives them on the masked window."""
    rng = np.random.default_rng(seed)
    V = rng.normal(size=(R, F, W))
    if ties:
        V = np.round(V)  # many equal values: the first must win
    if nans:
        V[rng.uniform(size=V.shape) < 0.05] = np.nan
    last = rng.integers(0, W, R)
    j, hi, lo = kernels.extremes(V, last)
    for r in range(R):
        part = V[r, :, : last[r] + 1]
        np.testing.assert_array_equal(j[r], np.argmax(part, axis=1))
        np.testing.assert_array_equal(hi[r], np.max(part, axis=1))
        np.testing.assert_array_equal(lo[r], np.min(part, axis=1))


def _field_window_reference(Y, Yxx, S, Sxx, Q, last, tol, gxx, Mtt, x4, xtt, hx, ht2):
    """The field search's scan window in NumPy, as ``maximize_field`` screened it before the kernels:
    the column maxima over the x lines, then the time intervals, x intervals and f_xx bounds."""
    no, R, T = S.shape[0], Q.shape[0], Q.shape[2]
    base = np.einsum("xn,bnt->bxt", Y, Q)
    pts = np.arange(T)[None, :] <= last[:, None]
    valid = np.arange(T - 1)[None, :] < last[:, None]
    cols, its, ixs, cands = [], [], [], []
    hx2max = float(np.max(hx)) ** 2 if len(hx) else 0.0
    for o in range(no):
        A = np.abs(base + S[o][None, :, None])
        col = np.where(pts, A.max(axis=1), 0.0)
        it = np.argmax(col, axis=1)
        cols.append(col)
        its.append(it)
        ixs.append(np.argmax(A[np.arange(R), :, it], axis=1))
        screen = np.maximum(col[:, :-1], col[:, 1:]) + (hx2max * gxx[o] + ht2 * Mtt) / 8
        r, j = np.nonzero(valid & (screen > tol[o][:, None]))
        corner = np.maximum(A[r, :, j], A[r, :, j + 1])
        corner = np.maximum(corner[:, :-1], corner[:, 1:])
        rough = corner + (hx[None, :] ** 2 * gxx[o, r, j][:, None] + (ht2[r, j] * Mtt[r, j])[:, None]) / 8
        k, i = np.nonzero(rough > tol[o, r][:, None])
        r, j, corner = r[k], j[k], corner[k, i]
        cxx = np.zeros(len(r))
        for di, dj in ((0, 0), (1, 0), (0, 1), (1, 1)):
            cxx = np.maximum(
                cxx, np.abs(np.einsum("kn,kn->k", Yxx[i + di], Q[r, :, j + dj]) + Sxx[o, i + di])
            )
        h2x, h2t = hx[i] ** 2, ht2[r, j]
        mxx = np.minimum(cxx + (h2x * x4[o, r, j] + h2t * xtt[r, j]) / 8, gxx[o, r, j])
        keep = corner + (h2x * mxx + h2t * Mtt[r, j]) / 8 > tol[o, r]
        r, j, i, mxx = r[keep], j[keep], i[keep], mxx[keep]
        corners = [A[r, i, j], A[r, i + 1, j], A[r, i, j + 1], A[r, i + 1, j + 1]]
        cands.append((np.full(len(r), o), r, j, i, *corners, mxx))
    return np.stack(cols), np.stack(its), np.stack(ixs), [np.concatenate(c) for c in zip(*cands)]


@settings(max_examples=60, deadline=None)
@given(
    R=st.integers(1, 5),
    n=st.integers(1, 6),
    nx=st.integers(2, 12),
    W=st.integers(1, 30),
    no=st.integers(1, 3),
    ties=st.booleans(),
    loose=st.floats(0.0, 1.0),
    seed=st.integers(0, 2**32 - 1),
)
def test_field_window_kernels_equal_the_numpy_screening(R, n, nx, W, no, ties, loose, seed):
    """The field search's compiled scan window: column maxima, where the largest is (first of
    equals) and the rectangles kept, with their corners and f_xx bounds, in order, as the NumPy
    screening gives them (the tolerances spread from none to every rectangle kept)."""
    rng = np.random.default_rng(seed)
    Y, Yxx = rng.normal(size=(nx, n)), rng.normal(size=(nx, n))
    Q = rng.normal(size=(R, n, W + 1))
    if ties:  # equal column maxima and corners: the first must win
        Y, Q = np.round(Y), np.round(Q)
    S, Sxx = rng.normal(size=(no, nx)) * (rng.uniform(size=(no, 1)) < 0.5), rng.normal(size=(no, nx))
    last = rng.integers(0, W + 1, R)
    gxx, x4 = rng.uniform(0.0, 2.0, (no, R, W)), rng.uniform(0.0, 2.0, (no, R, W))
    Mtt, xtt, ht2 = (
        rng.uniform(0.0, 2.0, (R, W)),
        rng.uniform(0.0, 2.0, (R, W)),
        rng.uniform(0.0, 0.3, (R, W)),
    )
    hx = rng.uniform(0.1, 1.0, nx - 1)
    size = np.abs(Y).sum(axis=1).max() * np.abs(Q).max() + np.abs(S).max()
    tol = rng.uniform(0.0, 2.0, (no, R)) * size * (1 - loose)
    args = (Y, Yxx, S, Sxx, Q)
    col, it, ix = kernels.field_columns(Y, S, Q, last)
    ints, reals = kernels.field_candidates(*args, col, last, tol, gxx, Mtt, x4, xtt, hx, ht2)
    ref_col, ref_it, ref_ix, ref = _field_window_reference(*args, last, tol, gxx, Mtt, x4, xtt, hx, ht2)
    np.testing.assert_allclose(col, ref_col, rtol=1e-14, atol=1e-14 * size)
    np.testing.assert_array_equal(it, ref_it)  # (rounded data sum exactly: its ties are real)
    np.testing.assert_array_equal(ix, ref_ix)
    np.testing.assert_array_equal(ints, np.stack(ref[:4], axis=1).reshape(-1, 4))
    np.testing.assert_allclose(reals, np.stack(ref[4:], axis=1).reshape(-1, 5), rtol=1e-14, atol=1e-14 * size)


@settings(max_examples=60, deadline=None)
@given(
    R=st.integers(1, 6),
    F=st.integers(1, 4),
    W=st.integers(1, 40),
    constant=st.booleans(),
    nans=st.booleans(),
    seed=st.integers(0, 2**32 - 1),
)
def test_intervals_above_equal_numpy_over_each_rows_intervals(R, F, W, constant, nans, seed):
    """The 1-D scan's candidate intervals: max(g_j, g_j+1) + M_2 h^2 / 8 > thr on the intervals
    before each row's end, in NumPy's order, with a bound that is a broadcast view (undamped) or
    varies over the window, and NaN values never kept."""
    rng = np.random.default_rng(seed)
    V = rng.normal(size=(R, F, W + 1))
    if nans:
        V[rng.uniform(size=V.shape) < 0.05] = np.nan
    bnd = rng.uniform(0.0, 3.0, (R, F, 1 if constant else W))
    bnd = np.broadcast_to(bnd, (R, F, W)) if constant else bnd
    hw = rng.uniform(0.1, 1.0, (R, W))
    thr = rng.normal(size=(R, F))
    last = rng.integers(0, W + 1, R)
    got = kernels.intervals_above(V, last, bnd, hw, thr)
    ub = np.maximum(V[:, :, :-1], V[:, :, 1:]) + bnd * hw[:, None, :] ** 2 / 8
    valid = np.arange(W)[None, None, :] < last[:, None, None]
    np.testing.assert_array_equal(got, np.argwhere((ub > thr[:, :, None]) & valid).reshape(-1, 3))


def _box_widths_reference(f, fx, fxx, ft, ftt, fxt, room, dl, reach, T0, M30, M21, M12, M03, lad):
    """The peak boxes' ladder as NumPy computed it before the kernel (search.peak_boxes)."""
    rx = reach[:, :, None, None] * lad[None, None, :, None]
    rt = T0[:, None, None, None] * lad[None, None, None, :]

    def ps(z):
        return z[:, :, None, None]

    def pp(z):
        return z[:, None, None, None]

    side = np.array([-1.0, 1.0])
    a, c, e = ps(fxx) * rx**2, np.abs(ps(fxt)) * rx * rt, ps(ftt) * rt**2
    alpha = (pp(M30) * rx**3 + 3 * pp(M21) * rx**2 * rt) / 6
    gamma = (3 * pp(M12) * rx * rt**2 + pp(M03) * rt**3) / 6
    A11, A22 = a / 2 + alpha, e / 2 + gamma
    gx, gt = np.abs(ps(fx)), np.abs(ps(ft))
    with np.errstate(divide="ignore", invalid="ignore"):
        smooth = (A11 <= 0) & (A22 <= 0) & (A11 * A22 >= c**2 / 4) & (gx * rx + gt * rt <= ps(room))
        sliver = gx * ps(dl) + (np.abs(a) / 2 + alpha + c) * ps(dl) / rx
        falls = ps(side * fx < 0) & (np.maximum(A11, 0) + c <= gx * rx) & (A22 <= 0)
        falls &= gt * rt + sliver <= ps(room)
    keeps_sign = gx * rx + gt * rt + (np.abs(a) + 2 * c + np.abs(e)) / 2 + alpha + gamma <= ps(f)
    good = (smooth | falls) & keeps_sign & (rx > 2 * ps(dl)) & (ps(room) > 0)
    return np.where(good, rx, 0.0).max(axis=2)


@settings(max_examples=60, deadline=None)
@given(P=st.integers(1, 30), knots=st.booleans(), seed=st.integers(0, 2**32 - 1))
def test_peak_box_ladder_equals_the_numpy_ladder(P, knots, seed):
    """The widest passing x half-width of every rung of the peak boxes' ladder, as NumPy found it:
    peaks (f'' < 0) and points on a knot (one side falling, a sliver behind), boxes at the edge
    of the span (no reach on one side) and rungs that fail."""
    rng = np.random.default_rng(seed)
    f = rng.uniform(0.5, 2.0, (P, 1)) * np.ones(2)
    fx = rng.normal(0.0, 1.0, (P, 2)) * (1.0 if knots else 1e-3)
    fxx, ftt = -rng.uniform(0.0, 4.0, (P, 2)), -rng.uniform(0.0, 4.0, (P, 2))
    ft, fxt = rng.normal(0.0, 0.1, (P, 2)), rng.normal(0.0, 0.5, (P, 2))
    room = rng.uniform(-0.01, 0.05, (P, 2))
    dl = np.where(rng.uniform(size=(P, 1)) < 0.5, 1e-9, 0.0) * np.ones(2) if knots else np.zeros((P, 2))
    reach = rng.uniform(0.0, 1.0, (P, 2)) * (rng.uniform(size=(P, 2)) < 0.9)
    T0 = rng.uniform(0.01, 0.5, P)
    M = [rng.uniform(0.0, 2.0, P) for _ in range(4)]
    lad = 0.5 ** np.arange(8)
    args = (f, fx, fxx, ft, ftt, fxt, room, dl, reach, T0, *M, lad)
    got = kernels.box_widths(*args)
    np.testing.assert_array_equal(got, _box_widths_reference(*args))
    assert got.shape == (P, 2, 8)


@settings(max_examples=40, deadline=None)
@given(
    B=st.integers(1, 5),
    F=st.integers(1, 6),
    nz=st.integers(1, 8),
    m=st.integers(0, 10),
    P=st.integers(3, 5),
    seed=st.integers(0, 2**32 - 1),
)
def test_readouts_of_a_closed_form_equal_the_numpy_products(B, F, nz, m, P, seed):
    """w = (E0 Psi + E1 Psi lam + E2 Psi lam^2) amp and p = sum_d E_d poly^(d) + D, as the closed
    form's read-outs were formed with NumPy's products (complex Psi: damped modes)."""
    from hoistdyn.engine.expoly import poly_derivative

    rng = np.random.default_rng(seed)
    E0, E1, E2 = (rng.normal(size=(B, F, nz)) for _ in range(3))
    D = rng.normal(size=(B, F, 3))
    psi = rng.normal(size=(B, nz, m)) + 1j * rng.normal(size=(B, nz, m))
    lam = -rng.uniform(0, 2, (B, m)) + 1j * rng.uniform(1, 100, (B, m))
    amp = rng.normal(size=(B, m)) + 1j * rng.normal(size=(B, m))
    poly = rng.normal(size=(B, nz, P))
    w, p = kernels.readouts(np.concatenate((E0, E1, E2, D), axis=2), psi, lam, amp, poly)
    X = np.einsum("bfk,bkj->bfj", np.concatenate((E0, E1, E2), axis=1), psi)
    ref_w = (X[:, :F] + lam[:, None] * X[:, F : 2 * F] + lam[:, None] ** 2 * X[:, 2 * F :]) * amp[:, None]
    Pz = np.concatenate([poly_derivative(poly, k) for k in range(3)], axis=1)
    ref_p = np.concatenate((E0, E1, E2), axis=2) @ Pz
    ref_p[:, :, :3] += D
    size = (np.abs(psi).sum(axis=1).max() if m else 1.0) * 1e4 * (np.abs(amp).max() if m else 1.0)
    np.testing.assert_allclose(w, ref_w, rtol=0, atol=1e-13 * size)
    np.testing.assert_allclose(p, ref_p, rtol=0, atol=1e-13 * (np.abs(ref_p).max() + 1) * 10)


def test_each_kernel_is_compiled_for_one_argument_type_only():
    """The wrappers hand every kernel one dtype and layout (``hoistdyn._compiled``): a family of pure
    decays, whose exponents are real, and read-only arrays (``np.broadcast_to``) give the kernels the
    types every other call gives them. Numba compiles a version per argument type, 5 to 11 s each
    for the event search's kernels, so a second type would double a first run's compile time.
    Checked over every version this process has compiled or loaded so far (in a full run, those of
    all the tests before it on this worker)."""
    import hoistdyn.engine.peaks as peaks
    import hoistdyn.engine.rise as rise
    import hoistdyn.model.beam as beam
    from hoistdyn._compiled import _complex, _index, _real

    fixed = np.arange(3.0)
    fixed.flags.writeable = False
    for wrap in (_index, _real, _complex):
        assert wrap(fixed).flags.writeable and wrap(np.broadcast_to(fixed, (2, 3))).flags.writeable
    B = 2
    decay = -np.array([[1.0, 3.0]] * B)  # real exponents, as NumPy gives them for real input
    w = np.ones((B, 2, 2), complex)
    fam = ExpPolyFamily(decay, w, np.broadcast_to(np.array([-0.5, 0.0]), (B, 2, 2)), np.ones(B))
    rise.first_rise(fam, np.zeros((B, 1)), np.ones(B))
    fam.point_values(np.zeros(1, int), np.zeros(1, int), np.zeros(1), 0)
    # (the nested functions too: an int literal or an array view where others pass an array would
    # compile one of them once more; _compiled._0, _1, _2 and views stand in for those)
    seen = 0
    for module in (rise, kernels, peaks, _compiled, beam):
        for name, f in vars(module).items():
            if not isinstance(f, numba.core.registry.CPUDispatcher):
                continue
            seen += len(f.signatures)
            args = [a for sig in f.signatures for a in sig if isinstance(a, numba.types.Array)]
            assert not [a for a in args if not a.mutable], (name, f.signatures)
            if name != "_grown":  # (grown for int64 and float64 tables alike)
                assert len(f.signatures) <= 1, (name, f.signatures)
    assert seen >= 2  # (first_rise and points ran above)


@numba.njit
def _pieces_before(knots, lo, hi, t):
    return pieces_before(knots, lo, hi, t)  # (a nested kernel: Python calls it through this)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.sampled_from([-2.0, 0.0, 0.5, 1.0, 1.0, 3.0, 1e300]), max_size=9),
    st.integers(0, 9),
    st.integers(0, 9),
    st.sampled_from([-np.inf, -3.0, 0.0, 0.25, 0.5, 1.0, 2.0, 3.0, 1e300, np.inf, np.nan]),
)
def test_pieces_before_is_searchsorted_right_less_one(knots, lo, hi, t):
    """The bisection that replaced np.searchsorted(side="right") - 1 in the kernels (a fifth of a
    second of compiling in every process): on sorted knots with repeats, any sub-range, t at a knot,
    between, beyond either end, infinite or NaN."""
    knots = np.sort(np.array(knots, float))
    lo, hi = min(lo, len(knots)), min(max(lo, hi), len(knots))
    want = np.searchsorted(knots[lo:hi], t, side="right") - 1
    assert _pieces_before(knots, np.int64(lo), np.int64(hi), t) == want


def _largest_by_key_reference(keys, values):
    """The NumPy code the kernel replaced: a stable sort by key, then value, each key's largest last."""
    order = np.lexsort((values, keys))
    k = keys[order]
    return order[np.append(k[1:] != k[:-1], True)] if len(k) else order


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 6), st.sampled_from([0.0, 1.0, -1.0, 2.5, np.inf, -np.inf, np.nan])),
        max_size=60,
    )
)
def test_largest_by_key_equals_a_stable_sort(pairs):
    """Each key's largest value, the last of equals, NaN above every number: as the stable lexsort
    it replaced, on keys with gaps, ties, infinities and NaN."""
    keys = np.array([k for k, _ in pairs], np.int64)
    values = np.array([v for _, v in pairs], float)
    np.testing.assert_array_equal(
        kernels.largest_by_key(keys, values), _largest_by_key_reference(keys, values)
    )


def test_largest_by_key_by_hand():
    keys = np.array([3, 1, 3, 1, 3, 5])
    values = np.array([2.0, 7.0, 9.0, 7.0, np.nan, -np.inf])
    # key 1: the later of the two 7s; key 3: the NaN; key 5: its only value
    assert kernels.largest_by_key(keys, values).tolist() == [3, 4, 5]


def _group_max_reference(values, keys, elsewhere):
    """The NumPy code the kernel replaced."""
    ok = keys >= 0
    top = np.full(int(keys.max()) + 1 if ok.any() else 1, -np.inf)
    with np.errstate(invalid="ignore"):  # (NaN: np.maximum warns)
        np.maximum.at(top, keys[ok], values[ok])
    return np.where(ok, top[np.maximum(keys, 0)], elsewhere)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(-1, 5), st.sampled_from([0.0, 1.0, -3.0, np.inf, -np.inf, np.nan])),
        min_size=1,
        max_size=40,
    ),
    st.sampled_from([np.inf, 7.0]),
)
def test_group_max_equals_numpy_maximum_at(pairs, elsewhere):
    """Each group's largest value (NaN if any is), the rows of no group given ``elsewhere``: as the
    np.maximum.at it replaced, in 2-D as the searches call it."""
    keys = np.array([k for k, _ in pairs], np.int64)
    values = np.array([v for _, v in pairs], float)
    other = np.arange(len(keys), dtype=float) if elsewhere == 7.0 else elsewhere
    got = kernels.group_max(values.reshape(1, -1), keys.reshape(1, -1), other)
    np.testing.assert_array_equal(got[0], _group_max_reference(values, keys, other))


def _poly_abs_bound_reference(p, lo, hi):
    """The NumPy sum the kernel replaced (expoly.poly_abs_bound): sup |p| on [lo, hi] <=
    sum_i |p^(i)(lo)| / i! (hi - lo)^i, p zero-padded (ascending powers, last axis)."""
    from math import factorial

    from hoistdyn.engine.expoly import poly_derivative, poly_values

    h = hi - lo
    out = np.zeros(np.broadcast_shapes(p.shape[:-1], np.shape(lo)))
    for i in range(p.shape[-1]):
        c = poly_values(poly_derivative(p, i), lo) / factorial(i)
        out = out + np.abs(c) * h**i
    return out


@settings(max_examples=80, deadline=None)
@given(
    B=st.integers(1, 8),
    F=st.integers(1, 6),
    P=st.integers(1, 8),
    order=st.integers(0, 4),
    seed=st.integers(0, 2**32 - 1),
)
def test_poly_bound_is_the_taylor_sum_and_bounds_the_polynomial(B, F, P, order, seed):
    """The scan windows' bound of a closed form's polynomial part (its order-th derivative on each
    case's [lo, hi]; the event search's bound, compiled once) equals the NumPy sum it replaced to
    roundoff, and it bounds |p^(order)| at points of the interval (numpy.polynomial)."""
    rng = np.random.default_rng(seed)
    p = rng.normal(size=(B, F, P)) * 10.0 ** rng.uniform(-6, 6, (B, F, P))
    lo = rng.uniform(0.0, 3.0, B)
    hi = lo + rng.uniform(0.0, 2.0, B) * 10.0 ** rng.uniform(-6, 0, B)
    from hoistdyn.engine.expoly import poly_derivative

    got = kernels.poly_bound(p, lo, hi, order)
    ref = _poly_abs_bound_reference(poly_derivative(p, order), lo[:, None], hi[:, None])
    np.testing.assert_allclose(got, ref, rtol=1e-14, atol=0)
    t = lo[:, None] + (hi - lo)[:, None] * np.linspace(0.0, 1.0, 11)[None, :]
    for b in range(B):
        for f in range(F):
            d = np.polynomial.polynomial.polyder(p[b, f], order) if order < P else np.zeros(1)
            v = np.abs(np.polynomial.polynomial.polyval(t[b], d))
            assert np.all(v <= got[b, f] * (1 + 1e-12) + 1e-300)


@settings(max_examples=40, deadline=None)
@given(
    B=st.integers(1, 6),
    n=st.integers(1, 5),
    m=st.integers(1, 6),
    P=st.integers(1, 4),
    W=st.integers(1, 12),
    damped=st.sampled_from(["none", "all", "some"]),
    seed=st.integers(0, 2**32 - 1),
)
def test_field_bounds_are_the_grid_bounds_weighted_by_the_shapes_norms(B, n, m, P, W, damped, seed):
    """The field scan's four time bounds in one compiled pass equal the family's interval bounds
    (grid_bound, orders 0 and 2) weighted by the shapes' norms (the einsums they replace), for
    undamped rows (one value per row), damped rows and batches mixing both; and each bounds the
    weighted |Q''| it stands for at points of every interval."""
    rng = np.random.default_rng(seed)
    lam, w, p = _family(rng, B, n, m, P, damped != "none")
    if damped == "some":
        lam[::2] = 1j * lam[::2].imag
    fam = ExpPolyFamily(lam, w, p, np.full(B, 2.0))
    tau = np.sort(rng.uniform(0.0, 2.0, (B, W + 1)), axis=1)
    Y0, Y2, Y4 = (rng.uniform(0.0, 3.0, n) for _ in range(3))
    got = fam.field_bounds(tau, Y0, Y2, Y4)
    Qa, Q2 = fam.grid_bound(tau, 0), fam.grid_bound(tau, 2)
    ref = [np.einsum("n,bnw->bw", Y, Q) for Y, Q in ((Y0, Q2), (Y2, Qa), (Y4, Qa), (Y2, Q2))]
    for g, r in zip(got, ref):
        np.testing.assert_allclose(g, r, rtol=1e-13, atol=0)
    s = tau[:, :-1, None] + (tau[:, 1:] - tau[:, :-1])[:, :, None] * np.linspace(0.0, 1.0, 7)
    q2 = np.abs(fam.values(s.reshape(B, -1), 2)).reshape(B, n, W, 7)
    assert np.all(np.einsum("n,bnwk->bwk", Y0, q2) <= got[0][:, :, None] * (1 + 1e-12))


def _bound_reference(fam, b, f, lo, hi, order):
    """The NumPy bound the kernel replaced (ExpPolyFamily.bound before it): the oscillating terms'
    magnitudes, grown at the interval's worse end, and the polynomial part's Taylor sum."""
    from hoistdyn.engine.expoly import poly_derivative

    mag = (np.abs(fam.w) * (np.abs(fam.lam) ** order)[:, None, :])[b, f]
    if np.any(fam.lam.real != 0):
        lr = fam.lam.real[b]
        mag = mag * np.exp(np.maximum(lr * lo[:, None], lr * hi[:, None]))
    return mag.sum(axis=1) + _poly_abs_bound_reference(poly_derivative(fam.p, order)[b, f], lo, hi)


@settings(max_examples=40, deadline=None)
@given(
    B=st.integers(1, 5),
    F=st.integers(1, 4),
    m=st.integers(1, 6),
    P=st.integers(1, 5),
    order=st.integers(0, 4),
    damped=st.booleans(),
    seed=st.integers(0, 2**32 - 1),
)
def test_bounds_of_single_functions_equal_the_numpy_sum_and_hold(B, F, m, P, order, damped, seed):
    """The bound of |g^(order)| on an interval per (case, function) (the 1-D refinement's h^4 term,
    the peak boxes' Taylor terms): the NumPy sum it replaced, to roundoff (NumPy's exp and pow differ
    from libm's in the last bit); and never below |g^(order)| at points of the interval."""
    rng = np.random.default_rng(seed)
    lam, w, p = _family(rng, B, F, m, P, damped)
    fam = ExpPolyFamily(lam, w, p, np.full(B, 2.0))
    N = 30
    b, f = rng.integers(0, B, N), rng.integers(0, F, N)
    lo = rng.uniform(0.0, 1.5, N)
    hi = lo + rng.uniform(0.0, 0.5, N)
    got = fam.bound(b, f, lo, hi, order)
    np.testing.assert_allclose(got, _bound_reference(fam, b, f, lo, hi, order), rtol=1e-14, atol=0)
    for s in np.linspace(0.0, 1.0, 9):
        v = np.abs(fam.point_values(b, f, lo + s * (hi - lo), order))
        assert np.all(v <= got * (1 + 1e-12))


def _innermost_loops(node):
    """The loops under ``node`` (an AST) whose bodies hold no loop of their own."""
    import ast

    loops = [n for n in ast.walk(node) if isinstance(n, ast.For | ast.While)]
    return [
        lp
        for lp in loops
        if not any(isinstance(n, ast.For | ast.While) for b in lp.body for n in ast.walk(b))
    ]


def test_no_kernel_allocates_or_grows_an_array_in_an_innermost_loop():
    """An array created or grown inside a kernel's innermost loop (an output list that doubles when
    full) has its reference count kept at every pass of that loop: _intervals_above spent 15 ns per
    grid point on it against 0.5 for its test (docs/speed.md). The kernels count first, or grow
    once per row; this keeps a new kernel from bringing the pattern back."""
    import ast
    import inspect
    import textwrap

    from conftest import compiled_functions

    makers = {"_grown", "empty", "zeros", "concatenate", "copy", "array"}
    functions, found = compiled_functions(), {}
    for name, f in functions.items():
        tree = ast.parse(textwrap.dedent(inspect.getsource(f)))
        for loop in _innermost_loops(tree):
            for n in (n for b in loop.body for n in ast.walk(b)):
                if isinstance(n, ast.Call):
                    called = n.func.attr if isinstance(n.func, ast.Attribute) else getattr(n.func, "id", "")
                    if called in makers:
                        found.setdefault(name, []).append((n.lineno, called))
    assert len(functions) >= 41
    assert found == {}


def test_the_argument_conversions_pass_a_fit_array_through_and_copy_any_other():
    """A kernel's arguments: a C-contiguous, writeable array of the kernel's dtype passes as itself
    (no copy); a strided, read-only or other-typed one comes back as np.require's copy, equal to it."""
    from hoistdyn._compiled import _complex, _index, _real

    a = np.arange(12.0).reshape(3, 4)
    assert _real(a) is a
    frozen = a.copy()
    frozen.flags.writeable = False
    for other, convert, dtype in [
        (a[:, ::2], _real, np.float64),
        (a.T, _real, np.float64),
        (frozen, _real, np.float64),
        (a.astype(np.float32), _real, np.float64),
        (np.arange(5, dtype=np.int32), _index, np.int64),
        ([1, 2], _index, np.int64),
        (a, _complex, np.complex128),
    ]:
        got = convert(other)
        assert got is not other and got.dtype == dtype and got.flags.c_contiguous and got.flags.writeable
        np.testing.assert_array_equal(got, np.asarray(other))


@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    re=st.one_of(st.just(0.0), st.just(-0.0), st.floats(-50, 50)),
    im=st.floats(-1e8, 1e8, allow_nan=False, allow_infinity=False),
)
def test_the_exponential_of_a_mode_is_cmaths_to_the_last_bit(re, im):
    """An undamped mode's exponent is imaginary: its exponential is taken as cos and sin alone, the
    very number cmath.exp gives (exp(0) = 1); any other exponent goes to cmath.exp."""
    a, b = _both_exponentials(complex(re, im))
    assert (a.real, a.imag) == (b.real, b.imag)


@numba.njit
def _both_exponentials(z):
    return cmath.exp(z), kernels._exp(z)
