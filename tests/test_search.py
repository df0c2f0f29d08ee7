"""The guaranteed searches on random exponential polynomials, checked against dense sampling.

A first root may not be later than the first sign change of a dense sample, and must be a root;
a maximum may not be below the largest dense sample, and must be a value the function takes.
The families mix slow large and fast small components, damped and undamped, with polynomial
parts: the situations in which a coarse grid without bounds would miss a crossing or a peak.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hoistdyn.engine.expoly import ExpPolyFamily
from hoistdyn.engine.peaks import hermite_max
from hoistdyn.engine.rise import first_rise, start_after_ties
from hoistdyn.engine.search import maximize, maximize_field


def random_family(rng, B, F, m=6, damped=True):
    w_freq = np.sort(rng.uniform(1.0, 600.0, (B, m)), axis=1)
    decay = rng.uniform(0.0, 3.0, (B, m)) * damped
    lam = -decay + 1j * w_freq
    # amplitudes fall with frequency, as in a structure; some fast terms relatively large
    amp = rng.lognormal(0.0, 1.0, (B, F, m)) / (1 + w_freq[:, None, :] / rng.uniform(20, 400, (B, F, 1)))
    w = amp * np.exp(1j * rng.uniform(0, 2 * np.pi, (B, F, m)))
    p = np.zeros((B, F, 3))
    p[:, :, 0] = rng.normal(0.0, 1.0, (B, F))
    p[:, :, 1] = rng.normal(0.0, 0.5, (B, F))
    p[:, :, 2] = rng.normal(0.0, 0.1, (B, F)) * (rng.uniform(size=(B, F)) < 0.3)
    duration = rng.uniform(0.3, 3.0, B)
    return ExpPolyFamily(lam, w, p, duration)


def dense(fam, n=100_001):
    t = np.linspace(0, 1, n)[None, :] * fam.duration[:, None]
    return t, fam.values(t, 0)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_maximum_is_never_below_a_dense_sample(seed):
    rng = np.random.default_rng(seed)
    fam = random_family(rng, 20, 5, damped=seed != 2)
    val, tau = maximize(fam)
    t, v = dense(fam)
    vmax = v.max(axis=2)
    scale = np.abs(v).max(axis=2)
    # the dense sample misses a peak by at most M2 dt^2 / 8: the search must be at least as high
    assert np.all(val >= vmax - 1e-7 * scale)
    # and it is a value the function takes, at the time reported
    B, F = val.shape
    b, f = np.repeat(np.arange(B), F), np.tile(np.arange(F), B)
    np.testing.assert_allclose(
        fam.point_values(b, f, tau.ravel(), 0), val.ravel(), rtol=0, atol=1e-12 * scale.max()
    )
    assert np.all((tau >= 0) & (tau <= fam.duration[:, None]))


@pytest.mark.parametrize("seed", [7, 8])
def test_maximum_of_piecewise_cubics_is_never_below_a_dense_sample(seed):
    """The RK4 solver's family (C1 cubic Hermite pieces between its steps, each case its own step
    and length) through the same compiled refinement and polish as the closed form's."""
    from hoistdyn.engine.rk4 import HermiteFamily

    rng = np.random.default_rng(seed)
    B, F = 6, 4
    knots, coefs = [], []
    for _ in range(B):
        n = int(rng.integers(3, 40))
        k = np.linspace(0.0, rng.uniform(0.2, 2.0), n + 1)
        h = np.diff(k)
        y, d = rng.normal(size=(F, n + 1)), rng.normal(size=(F, n + 1)) * 3
        dy = (y[:, 1:] - y[:, :-1]) / h
        c2 = (3 * dy - 2 * d[:, :-1] - d[:, 1:]) / h
        c3 = (d[:, :-1] + d[:, 1:] - 2 * dy) / h**2
        knots.append(k)
        coefs.append(np.stack([y[:, :-1], d[:, :-1], c2, c3], axis=2))
    fam = HermiteFamily(knots, coefs, np.array([k[-1] for k in knots]))
    val, tau = maximize(fam)
    t = np.linspace(0, 1, 20_001)[None, :] * fam.duration[:, None]
    v = fam.values(t, 0)
    scale = np.abs(v).max(axis=2)
    assert np.all(val >= v.max(axis=2) - 1e-7 * scale)
    b, f = np.repeat(np.arange(B), F), np.tile(np.arange(F), B)
    np.testing.assert_allclose(
        fam.point_values(b, f, tau.ravel(), 0), val.ravel(), rtol=0, atol=1e-12 * scale.max()
    )


@pytest.mark.parametrize("seed", [4, 5, 6])
def test_first_root_is_never_after_a_dense_sign_change(seed):
    rng = np.random.default_rng(seed)
    fam = random_family(rng, 40, 6, damped=seed != 5)
    # shift each function so that it starts negative and comes near zero a few times
    t, v = dense(fam)
    top = np.quantile(v, 0.97, axis=2)
    fam.p[:, :, 0] -= top + 1e-3 * np.abs(v).max(axis=2) - v[:, :, 0] * 0  # most rise above 0 briefly
    fam.p[:, :, 0] -= np.maximum(v[:, :, 0] - top, 0) + 1e-6  # negative at tau = 0
    pairs = np.repeat(np.arange(6), 2)  # events of one function: each listed twice
    ev = ExpPolyFamily(fam.lam, fam.w[:, pairs], fam.p[:, pairs], fam.duration)
    roots = first_rise(ev, np.zeros((40, 6)), fam.duration)
    t, v = dense(fam)
    crossed = v >= 0
    first = np.where(
        crossed.any(axis=2),
        np.take_along_axis(t[:, None, :], np.argmax(crossed, axis=2)[:, :, None], 2)[:, :, 0],
        np.inf,
    )
    dt = fam.duration[:, None] / 100_000
    # the first event of each case is exact; other events may be left out when later
    earliest = np.min(first, axis=1)
    assert np.all(np.min(roots, axis=1) <= earliest + 1e-12)
    found = np.isfinite(roots)
    assert np.all(roots[found] <= first[found] + dt.repeat(6, 1)[found])
    b, e = np.nonzero(found)
    g = fam.point_values(b, e, roots[found], 0)
    assert np.all(np.abs(g) <= 1e-9 * np.abs(v).max(axis=2)[found])
    # no root before the reported one (the dense sample is negative there)
    for bi, ei in zip(b, e):
        before = t[bi] < roots[bi, ei] - 1e-9
        assert np.all(v[bi, ei, before] < 0)


def sine_modes(k):
    """Shapes sin(k_j x) with their x-derivatives, and their sup norms k_j^o over the span (o = 0..4)."""

    def shapes(x, orders=(0,)):
        return [np.sin(np.outer(np.asarray(x, float), k) + o * np.pi / 2) * k**o for o in orders]

    return shapes, tuple(k**o for o in range(5))


def test_field_maximum_is_never_below_a_dense_sample():
    """|sum_j Y_j(x) Q_j(t)| over a span with sine modes, against a dense (x, t) grid."""
    rng = np.random.default_rng(7)
    n, L = 4, 10.0
    fam = random_family(rng, 12, n)
    shapes, norms = sine_modes(np.arange(1, n + 1) * np.pi / L)
    x = np.linspace(0, L, 17)
    val, xs, ts = maximize_field(fam, shapes, norms, x, [False])
    tx = np.linspace(0, 1, 4001)[None, :] * fam.duration[:, None]
    Q = fam.values(tx, 0)  # (B, n, nt)
    xg = np.linspace(0, L, 801)
    field = np.abs(np.einsum("xn,bnt->bxt", shapes(xg)[0], Q))
    dmax = field.max(axis=(1, 2))
    assert np.all(val[:, 0] >= dmax - 1e-7 * dmax)
    again = np.abs(np.einsum("bn,bn->b", shapes(xs[:, 0])[0], fam.point_all(np.arange(12), ts[:, 0], 0)))
    np.testing.assert_allclose(again, val[:, 0], rtol=1e-12)


def test_a_field_maximum_lies_where_its_gradient_vanishes():
    """The reported (x, t) of a smooth interior peak is converged on the gradient, not only on the
    value: within sqrt(eps) of the peak the value cannot tell points apart, so a polish that keeps
    a step only if |f| rises stops at a random point there (positions then differ ~1e-8 between a
    batch and a single run). |f_x| L and |f_t| / max|lambda| must be below 1e-10 |f|."""
    rng = np.random.default_rng(17)
    n, L, B = 4, 10.0, 40
    fam = random_family(rng, B, n)
    shapes, norms = sine_modes(np.arange(1, n + 1) * np.pi / L)
    x = np.linspace(0, L, 17)
    val, xs, ts = maximize_field(fam, shapes, norms, x, [False])
    xs, ts, v = xs[:, 0], ts[:, 0], val[:, 0]
    b = np.arange(B)
    inner = (xs > 1e-6 * L) & (xs < L - 1e-6 * L) & (ts > 1e-6) & (ts < fam.duration * (1 - 1e-6))
    assert inner.sum() >= B // 2
    Y0, Y1 = shapes(xs, (0, 1))
    fx = np.einsum("nj,nj->n", Y1, fam.point_all(b, ts, 0))
    ft = np.einsum("nj,nj->n", Y0, fam.point_all(b, ts, 1))
    rate = np.abs(fam.lam).max(axis=1)
    assert np.all(np.abs(fx[inner]) * L <= 1e-10 * v[inner])
    assert np.all(np.abs(ft[inner]) / rate[inner] <= 1e-10 * v[inner])


def test_a_group_certifies_its_own_maximum_and_skips_the_rows_not_wanted():
    """Rows of one group are the regimes of one case: the group's maximum must equal the largest of
    the rows searched alone (each row's own maximum certified), a row marked -1 gives -inf, and the
    other rows report values they take (lower bounds of their own maxima)."""
    rng = np.random.default_rng(11)
    fam = random_family(rng, 24, 3)
    alone, _ = maximize(fam)
    groups = np.repeat(np.arange(8), 3)  # 8 cases of 3 regimes
    wanted = np.broadcast_to(groups[:, None], (24, 3)).copy()
    wanted[::5, 1] = -1  # a read-out that does not count in some regimes
    val, tau = maximize(fam, groups=wanted)
    assert np.all(np.isneginf(val[wanted < 0]))
    ref = np.where(wanted >= 0, alone, -np.inf).reshape(8, 3, 3).max(axis=1)
    got = val.reshape(8, 3, 3).max(axis=1)
    scale = np.abs(alone).reshape(8, 3, 3).max(axis=1)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * scale.max())
    b, f = np.nonzero(wanted >= 0)
    np.testing.assert_allclose(
        fam.point_values(b, f, tau[b, f], 0), val[b, f], rtol=0, atol=1e-12 * scale.max()
    )
    assert np.all(val[b, f] <= alone[b, f] + 1e-12 * scale.max())


def test_hermite_maximum_is_the_cubics_largest_value():
    """The interpolant's peak (the 1-D search's bound and split point) against a dense sample."""
    rng = np.random.default_rng(7)
    n = 300
    va, vc, da, dc = rng.normal(size=(4, n))
    da[: n // 4] = 0.0  # a vanishing cubic coefficient (a quadratic) and flat ends
    dc[: n // 8] = 0.0
    h = rng.uniform(1e-3, 2.0, n)
    s = np.linspace(0.0, 1.0, 100_001)[:, None]
    H = (
        (2 * s**3 - 3 * s**2 + 1) * va
        + (s**3 - 2 * s**2 + s) * h * da
        + (-2 * s**3 + 3 * s**2) * vc
        + (s**3 - s**2) * h * dc
    )
    top, at = hermite_max(va, vc, da, dc, h)
    scale = np.abs(H).max(axis=0)
    # never below the sample, above it by at most |H''| times the sample's spacing squared
    assert np.all(top >= H.max(axis=0) - 1e-14 * scale)
    assert np.all(top <= H.max(axis=0) + 1e-8 * scale)
    # and it is the interpolant's value where it says
    k = np.rint(at * 100_000).astype(int)
    np.testing.assert_allclose(H[k, np.arange(n)], top, rtol=0, atol=1e-8 * scale.max())
    assert np.all((at >= 0) & (at <= 1))


def test_first_rise_of_a_case_does_not_depend_on_its_batch():
    """The event search runs case by case on grids of each case's own step: a case's roots are the
    same, to the last bit, alone or among 40 others (a single run and a sweep row must agree)."""
    rng = np.random.default_rng(11)
    fam = random_family(rng, 40, 3)
    t, v = dense(fam, 20_001)
    fam.p[:, :, 0] -= np.quantile(v, 0.97, axis=2) + np.maximum(v[:, :, 0] - np.quantile(v, 0.97, axis=2), 0)
    fam.p[:, :, 0] -= 1e-6
    ev = ExpPolyFamily(fam.lam, fam.w[:, [0, 1, 2, 2]], fam.p[:, [0, 1, 2, 2]], fam.duration)
    lo = np.zeros((40, 2))
    together = first_rise(ev, lo, fam.duration)
    assert np.isfinite(together).any()
    for b in range(40):
        alone = first_rise(ev.subset([b]), lo[[b]], fam.duration[[b]])
        np.testing.assert_array_equal(alone[0], together[b])


@pytest.mark.parametrize("damped", [False, True])
def test_a_tied_event_starts_its_search_where_it_is_certainly_negative(damped):
    """Event functions that are 0 at tau = 0 (an element has just switched), some with g'(0) = 0 as
    well: the search may start at tau_s only if min(g_2e, g_2e+1) < 0 on all of (0, tau_s], checked
    on a dense sample; and tau_s > 0 wherever the first non-zero derivative of either is negative (one negative component makes the minimum negative)."""
    rng = np.random.default_rng(12)
    B, F = 30, 4
    fam = random_family(rng, B, F, damped=damped)
    b, f = np.repeat(np.arange(B), F), np.tile(np.arange(F), B)
    zero = np.zeros(B * F)
    fam.p[:, :, 0] -= fam.point_values(b, f, zero, 0).reshape(B, F)  # g(0) = 0
    flat = rng.uniform(size=(B, F)) < 0.5
    fam.p[:, :, 1] -= np.where(flat, fam.point_values(b, f, zero, 1).reshape(B, F), 0.0)  # and g'(0) = 0
    start = start_after_ties(fam)  # (B, 2)
    one, pair = np.zeros(2, int), np.arange(2)
    for r in range(B):
        sub = fam.subset([r])
        for e in range(2):
            fs = 2 * e + pair
            first = np.where(
                flat[r, fs], sub.point_values(one, fs, one * 0.0, 2), sub.point_values(one, fs, one * 0.0, 1)
            )
            if np.any(first < -1e-6 * np.abs(sub.w[0, fs]).sum()):
                assert start[r, e] > 0
            if start[r, e] > 0:
                t = np.linspace(0.0, 1.0, 2001)[1:] * start[r, e]
                v = sub.values(t[None, :], 0)[0, fs]
                assert np.all(v.min(axis=0) < 0)
    assert np.count_nonzero(start) > 10


def test_first_rise_of_a_pair_lingering_below_zero():
    """min(g_a, g_b) with g_a just below zero over many grid intervals before it rises: the first
    instant both are >= 0, against a dense sample and a bracketing root finder."""
    from scipy.optimize import brentq

    B = 30
    rng = np.random.default_rng(8)
    w1 = rng.uniform(20.0, 60.0, B)
    t_up = rng.uniform(0.5, 1.5, B)  # where g_a rises through zero
    # g_a = -1e-9 + 1e-3 (t - t_up) - 1e-6 sin(w1 t): nearly zero and flat for a long stretch;
    # g_b = sin(w1 t / 3) + 0.2: its own zeros interleave
    lam = np.stack([1j * w1, 1j * w1 / 3], axis=1)
    w = np.zeros((B, 2, 2), complex)
    w[:, 0, 0] = 1j * 1e-6  # Re(1j e^{i w t}) = -sin(w t)
    w[:, 1, 1] = -1j  # sin(w t / 3)
    p = np.zeros((B, 2, 2))
    p[:, 0, 0], p[:, 0, 1] = -1e-9 - 1e-3 * t_up, 1e-3
    p[:, 1, 0] = 0.2
    fam = ExpPolyFamily(lam, w, p, np.full(B, 3.0))
    roots = first_rise(fam, np.zeros((B, 1)), fam.duration)[:, 0]
    t = np.linspace(0.0, 3.0, 300_001)
    v = fam.values(np.broadcast_to(t, (B, len(t))), 0).min(axis=1)
    for b in range(B):
        k = np.argmax(v[b] >= 0)
        assert v[b, k] >= 0 and np.all(v[b, :k] < 0)

        # the sample's first non-negative point brackets the root with the point before it
        def g(tau, b=b):
            return fam.point_values(np.array([b, b]), np.array([0, 1]), np.full(2, tau), 0).min()

        exact = brentq(g, t[k - 1], t[k], xtol=1e-15, rtol=1e-15)
        assert roots[b] == pytest.approx(exact, rel=1e-12, abs=1e-14)


def _kinked_field(rng, B=16, n=3, L=10.0, a=3.7):
    """sum_j Y_j(x) Q_j(t) with n sine modes and a tent column (kink at x = a), as the moment field
    has under a carriage; the tent dominates in half the cases, so their peaks sit on the kink."""
    fam = random_family(rng, B, n + 1)
    fam.w[: B // 2, n] *= 6.0
    fam.p[: B // 2, n] *= 6.0
    sines, sine_norms = sine_modes(np.arange(1, n + 1) * np.pi / L)

    def shapes(x, orders=(0,)):
        x = np.asarray(x, float)
        out = []
        for o, sine in zip(orders, sines(x, orders)):
            tent = {
                0: np.where(x <= a, x * (L - a) / L, a * (L - x) / L),
                1: np.where(x < a, (L - a) / L, -a / L),
            }
            col = tent.get(o, np.zeros_like(x))
            out.append(np.concatenate([sine, col[:, None]], axis=1))
        return out

    tent_norms = [a * (L - a) / L, max(a, L - a) / L, 0.0, 0.0, 0.0]
    norms = tuple(np.r_[sine_norms[o], tent_norms[o]] for o in range(5))
    return fam, shapes, norms, L, a


def _field(fam, shapes, b, x, t):
    return np.abs(np.einsum("nj,nj->n", shapes(x)[0], fam.point_all(b, t, 0)))


def test_field_maximum_on_a_kink_is_never_below_a_dense_sample():
    rng = np.random.default_rng(21)
    fam, shapes, norms, L, a = _kinked_field(rng)
    x = np.union1d(np.linspace(0, L, 17), [a])
    val, xs, ts = maximize_field(fam, shapes, norms, x, [False], kinks=[a])
    tx = np.linspace(0, 1, 4001)[None, :] * fam.duration[:, None]
    xg = np.union1d(np.linspace(0, L, 801), [a])
    dmax = np.abs(np.einsum("xn,bnt->bxt", shapes(xg)[0], fam.values(tx, 0))).max(axis=(1, 2))
    assert np.all(val[:, 0] >= dmax - 1e-7 * dmax)
    np.testing.assert_allclose(_field(fam, shapes, np.arange(16), xs[:, 0], ts[:, 0]), val[:, 0], rtol=1e-12)
    assert np.sum(xs[:, 0] == a) >= 4  # the tent's cases peak on the kink


def test_a_peak_box_holds_no_higher_value():
    """peak_boxes at the maxima (and at arbitrary points): |f| sampled densely in each box, its
    edges and corners, never exceeds the limit the box was built for."""
    from hoistdyn.engine.search import _newton_2d, peak_boxes

    rng = np.random.default_rng(22)
    fam, shapes, norms, L, a = _kinked_field(rng)
    B = 16
    x = np.union1d(np.linspace(0, L, 17), [a])
    val, xs, ts = maximize_field(fam, shapes, norms, x, [False], kinks=[a])
    b = np.arange(B)
    limit = val[:, 0] * (1 + 1e-9)
    knots = np.array([0.0, a, L])
    at_peaks = peak_boxes(
        fam, shapes, norms, None, np.zeros(B), knots, b, xs[:, 0], ts[:, 0], limit, fam.duration
    )
    assert np.isfinite(at_peaks[0]).sum() >= 14  # a box at (nearly) every peak: the test is not vacuous
    # lower local maxima: Newton from the highest point of a dense sample of a late time window
    tw = (0.6 + 0.3 * np.linspace(0, 1, 1501))[None, :] * fam.duration[:, None]
    xw = np.union1d(np.linspace(0.5, L - 0.5, 101), [a])  # (a peak on the kink is found there)
    Fw = np.abs(np.einsum("xn,bnt->bxt", shapes(xw)[0], fam.values(tw, 0))).reshape(B, -1)
    ix, it = np.unravel_index(np.argmax(Fw, axis=1), (len(xw), tw.shape[1]))
    x1, t1 = xw[ix], tw[b, it]
    x1, t1, v1 = _newton_2d(
        fam,
        shapes,
        None,
        np.zeros(B),
        b,
        x1,
        t1,
        (0.0, L),
        fam.duration,
        [a],
        20,
    )
    # (each limit just above its own peak, so that a box reaching past the peak's hill would hold
    # higher values)
    lim1 = v1 * (1 + 1e-9)
    elsewhere = peak_boxes(fam, shapes, norms, None, np.zeros(B), knots, b, x1, t1, lim1, fam.duration)
    assert np.isfinite(elsewhere[0]).sum() >= 8
    for box, lim in ((at_peaks, limit), (elsewhere, lim1)):
        for i in np.flatnonzero(np.isfinite(box[0])):
            x_lo, x_hi, t_lo, t_hi = (
                box[0][i],
                box[1][i],
                max(box[2][i], 0.0),
                min(box[3][i], fam.duration[i]),
            )
            u = np.r_[
                rng.uniform(0, 1, 4000), 0, 0, 1, 1, np.linspace(0, 1, 200), np.zeros(100), np.ones(100)
            ]
            v = np.r_[
                rng.uniform(0, 1, 4000),
                0,
                1,
                0,
                1,
                rng.uniform(0, 1, 200),
                np.linspace(0, 1, 100),
                np.linspace(0, 1, 100),
            ]
            f = _field(fam, shapes, np.full(len(u), i), x_lo + u * (x_hi - x_lo), t_lo + v * (t_hi - t_lo))
            assert f.max() <= lim[i] + 1e-13 * lim[i]


def test_a_peak_box_stops_short_of_the_next_higher_ripple():
    """f = sin(pi x / L) (cos(t - 2.5) + 0.02 cos(40 (t - 2.5))): a slow peak carrying a fast
    ripple, whose crests are local maxima a little lower than their neighbours nearer t = 2.5 and
    closer together (0.157 s) than the grid step. A box around a crest, for a limit just above its
    value, must stop before the next higher crest (which its Taylor remainder terms make it do)."""
    from hoistdyn.engine.search import _newton_2d, peak_boxes

    L, c = 10.0, 2.5
    lam = np.array([[1j, 40j]])
    w = np.array([[[np.exp(-1j * c), 0.02 * np.exp(-40j * c)]]])
    fam = ExpPolyFamily(lam, w, np.zeros((1, 1, 1)), np.array([5.0]))
    shapes, norms = sine_modes(np.array([np.pi / L]))
    # the crests near the slow peak, from a dense sample along x = L / 2, then Newton
    t = np.linspace(1.5, 3.5, 20001)
    g = fam.values(t[None, :], 0)[0, 0]
    crest = t[1:-1][(g[1:-1] > g[:-2]) & (g[1:-1] > g[2:])]
    P = len(crest)
    b = np.zeros(P, int)
    xs, ts, val = _newton_2d(
        fam,
        shapes,
        None,
        np.zeros(P),
        b,
        np.full(P, L / 2),
        crest,
        (0.0, L),
        fam.duration,
        None,
        20,
    )
    assert P >= 10 and np.ptp(val) > 0
    limit = val * (1 + 1e-12)
    box = peak_boxes(
        fam, shapes, norms, None, np.zeros(P), np.array([0.0, L]), b, xs, ts, limit, fam.duration
    )
    assert np.all(np.isfinite(box[0]))
    rng = np.random.default_rng(3)
    for i in range(P):
        u, v = np.r_[rng.uniform(0, 1, 2000), 0.5, 0.5], np.r_[rng.uniform(0, 1, 2000), 0.0, 1.0]
        x_in = box[0][i] + u * (box[1][i] - box[0][i])
        t_in = np.clip(box[2][i] + v * (box[3][i] - box[2][i]), 0, 5)
        f = _field(fam, shapes, np.zeros(len(u), int), x_in, t_in)
        assert f.max() <= limit[i]
        # and no higher crest lies inside
        higher = ts[val > limit[i]]
        assert not np.any((higher >= box[2][i]) & (higher <= box[3][i]))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), a=st.floats(0.5, 9.5), damped=st.booleans())
def test_field_maxima_with_peak_boxes_are_never_below_a_dense_sample(seed, a, damped):
    """Random fields with a kink anywhere (as a carriage line), damped or not: the (x, t) search,
    which drops whatever lies in its peak boxes, never reports less than a dense sample finds, and
    reports a value the field takes where it says."""
    rng = np.random.default_rng(seed)
    fam, shapes, norms, L, a = _kinked_field(rng, B=6, a=a)
    if not damped:
        fam = ExpPolyFamily(1j * fam.lam.imag, fam.w, fam.p, fam.duration)
    x = np.union1d(np.linspace(0, L, 17), [a])
    val, xs, ts = maximize_field(fam, shapes, norms, x, [False], kinks=[a])
    tx = np.linspace(0, 1, 2001)[None, :] * fam.duration[:, None]
    xg = np.union1d(np.linspace(0, L, 401), [a])
    dmax = np.abs(np.einsum("xn,bnt->bxt", shapes(xg)[0], fam.values(tx, 0))).max(axis=(1, 2))
    assert np.all(val[:, 0] >= dmax * (1 - 1e-9))
    np.testing.assert_allclose(_field(fam, shapes, np.arange(6), xs[:, 0], ts[:, 0]), val[:, 0], rtol=1e-12)


def test_a_peak_box_stops_short_of_the_next_higher_ripple_along_the_span():
    """The same along x: f = sin(pi x / L) + 0.08 sin(12 pi x / L), constant in time, whose crests
    are local maxima a little lower than their neighbours nearer mid-span: a crest's box must stop
    before the next higher one (its x remainder terms alone make it do so)."""
    from hoistdyn.engine.search import peak_boxes

    L = 10.0
    k = np.array([np.pi / L, 12 * np.pi / L])
    amp = np.array([1.0, 0.08])
    fam = ExpPolyFamily(
        np.zeros((1, 0), complex), np.zeros((1, 2, 0), complex), amp[None, :, None], np.array([5.0])
    )

    shapes, norms = sine_modes(k)

    def g(x, o=0):
        return shapes(x, (o,))[0] @ amp

    x = np.linspace(0.5, L - 0.5, 20001)
    v = g(x)
    xs = x[1:-1][(v[1:-1] > v[:-2]) & (v[1:-1] > v[2:])]
    for _ in range(5):  # Newton on g' = 0
        xs = xs - g(xs, 1) / g(xs, 2)
    P = len(xs)
    val = g(xs)
    assert P >= 4 and np.ptp(val) > 0
    limit = val * (1 + 1e-12)
    b = np.zeros(P, int)
    box = peak_boxes(
        fam, shapes, norms, None, np.zeros(P), np.array([0.0, L]), b, xs, np.full(P, 2.5), limit, fam.duration
    )
    assert np.all(np.isfinite(box[0]))
    rng = np.random.default_rng(4)
    for i in range(P):
        u = np.r_[rng.uniform(0, 1, 4000), 0.0, 1.0]
        assert g(box[0][i] + u * (box[1][i] - box[0][i])).max() <= limit[i]
        higher = xs[val > limit[i]]
        assert not np.any((higher >= box[0][i]) & (higher <= box[1][i]))


@pytest.mark.parametrize("k", [0, 1, 2, 3, 5, 6])
def test_poly_derivative_is_numpy_s_polyder_zero_padded(k):
    """The k-th derivative's coefficients (ascending), the same length: NumPy's polyder, padded."""
    from numpy.polynomial import polynomial

    from hoistdyn.engine.expoly import poly_derivative

    p = np.random.default_rng(k).normal(size=(3, 2, 5))
    out = poly_derivative(p, k)
    assert out.shape == p.shape
    for i in np.ndindex(p.shape[:2]):
        want = polynomial.polyder(p[i], k) if k < 5 else np.zeros(0)
        np.testing.assert_allclose(out[i][: len(want)], want, rtol=1e-15)
        assert not out[i][len(want) :].any()


def test_families_of_unlike_sizes_concatenate_zero_padded():
    """concat: the exponents, weights and powers of each family, padded with zeros to the largest
    (a zero weight and a zero power add nothing), so that each function keeps its values."""
    rng = np.random.default_rng(3)

    def family(B, m, P):
        lam = rng.normal(size=(B, m)) + 1j * rng.normal(size=(B, m))
        w = rng.normal(size=(B, 2, m)) + 1j * rng.normal(size=(B, 2, m))
        return ExpPolyFamily(lam, w, rng.normal(size=(B, 2, P)), np.full(B, 1.0))

    parts = [family(2, 3, 2), family(1, 1, 4), family(3, 2, 1)]
    both = ExpPolyFamily.concat(parts)
    assert both.lam.shape == (6, 3) and both.w.shape == (6, 2, 3) and both.p.shape == (6, 2, 4)
    at = 0
    for f in parts:
        b, m, P = f.lam.shape[0], f.lam.shape[1], f.p.shape[2]
        np.testing.assert_array_equal(both.lam[at : at + b, :m], f.lam)
        np.testing.assert_array_equal(both.w[at : at + b, :, :m], f.w)
        np.testing.assert_array_equal(both.p[at : at + b, :, :P], f.p)
        assert not both.w[at : at + b, :, m:].any() and not both.p[at : at + b, :, P:].any()
        at += b


@settings(max_examples=100, deadline=None)
@given(
    sizes=st.lists(st.integers(1, 6), min_size=1, max_size=12),
    F=st.integers(1, 4),
    cells=st.integers(1, 40),
    budget=st.integers(1, 60),
    seed=st.integers(0, 2**32 - 1),
)
def test_scan_blocks_hold_each_wanted_row_once_and_whole_groups(sizes, F, cells, budget, seed):
    """The blocks a scan runs in: every row with a function wanted exactly once, none without; each
    group in one block; rows ascending in a block; a block over the budget only if it is one group;
    and rows whose functions belong to two groups keep every row in one block."""
    import hoistdyn.engine.search as search

    rng = np.random.default_rng(seed)
    groups = rng.permutation(np.repeat(np.arange(len(sizes)), sizes))  # segments of cases, interleaved
    G = np.broadcast_to(groups[:, None], (len(groups), F)).copy()
    G[rng.uniform(size=G.shape) < 0.3] = -1
    key = search._group_keys(G, len(groups), F)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(search, "BLOCK_CELLS", budget)
        blocks = search._blocks(key, cells)
        G2 = G.copy()
        if len(groups) > 1 and F > 1:
            G2[0, 0], G2[0, 1] = 0, 1  # one row of two groups: no cut is safe
            assert len(search._blocks(search._group_keys(G2, len(groups), F), cells)) == 1
    rows = np.concatenate(blocks) if blocks else np.zeros(0, int)
    np.testing.assert_array_equal(np.sort(rows), np.flatnonzero((G >= 0).any(axis=1)))
    for block in blocks:
        assert np.all(np.diff(block) > 0)
        assert len(block) * cells <= max(budget, cells) or len(np.unique(groups[block])) == 1
        for g in np.unique(groups[block]):  # the whole group is here
            assert set(np.flatnonzero((groups == g) & (G >= 0).any(axis=1))) <= set(block)


@pytest.mark.parametrize("damped", [False, True])
def test_searches_in_blocks_find_the_values_of_one_search_bit_for_bit(damped, monkeypatch):
    """The scans run in blocks of whole groups to keep their arrays in cache: a block per group and
    one block of every row must give the same maxima, places and times to the last bit, for the
    1-D search and the field search, with groups of interleaved rows and rows not wanted."""
    import hoistdyn.engine.search as search

    rng = np.random.default_rng(5)
    B, n, L = 30, 3, 10.0
    fam = random_family(rng, B, n, damped=damped)
    groups = rng.permutation(np.repeat(np.arange(10), 3))
    wanted = np.broadcast_to(groups[:, None], (B, n)).copy()
    wanted[::4, 1] = -1
    shapes, norms = sine_modes(np.arange(1, n + 1) * np.pi / L)
    x = np.linspace(0, L, 9)
    runs = []
    for budget in (1, 10**12):  # each group alone; all rows at once
        monkeypatch.setattr(search, "BLOCK_CELLS", budget)
        one = maximize(fam, groups=wanted)
        field = maximize_field(fam, shapes, norms, x, [False], groups=groups)
        runs.append((*one, *field))
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)


def _polished_maxima(fam, n=100_001, near=1e-4):
    """Each function's maximum to roundoff: every local maximum of a dense sample within ``near``
    of its top (of the function's scale), polished by bounded Brent (scipy) on its two grid cells."""
    from scipy.optimize import minimize_scalar

    t, v = dense(fam, n)
    B, F, _ = v.shape
    out = np.empty((B, F))
    for b in range(B):
        for f in range(F):
            g = v[b, f]
            scale = np.abs(g).max()
            k = np.flatnonzero(g >= g.max() - near * scale)
            best = g.max()
            for i in k:
                lo, hi = t[b, max(i - 1, 0)], t[b, min(i + 1, n - 1)]
                res = minimize_scalar(
                    lambda s, b=b, f=f: -fam.point_values(np.array([b]), np.array([f]), np.array([s]), 0)[0],
                    bounds=(lo, hi),
                    method="bounded",
                    options={"xatol": 1e-13},
                )
                best = max(best, -res.fun)
            out[b, f] = best
    return out, np.abs(v).max(axis=2)


@pytest.mark.parametrize("windows", ["one", "many"])
@pytest.mark.parametrize("seed", [1, 2])
def test_maximum_is_the_polished_peak_to_its_certified_tolerance(seed, windows, monkeypatch):
    """The 1-D search's maxima against each function's peaks polished by scipy's bounded Brent: never
    below by more than PEAK_RTOL of the function's scale (what the search certifies), never above by
    more than roundoff; with one scan window per row and with windows of 3 grid intervals (as large
    batches scan), so no interval between windows is skipped."""
    import hoistdyn.engine.search as search

    rng = np.random.default_rng(seed)
    fam = random_family(rng, 6, 4, damped=seed != 2)
    if windows == "many":
        monkeypatch.setattr(search, "window_size", lambda *args, **kwargs: 3)
    val, _ = maximize(fam)
    ref, scale = _polished_maxima(fam)
    assert np.all(val >= ref - search.PEAK_RTOL * scale)
    assert np.all(val <= ref + 1e-12 * scale)


def test_field_maxima_in_small_windows_equal_those_in_one(monkeypatch):
    """The field search scanning windows of 3 grid intervals (as a large batch does) finds the same
    maxima as with one window per row: no interval between windows is skipped."""
    import hoistdyn.engine.search as search

    rng = np.random.default_rng(9)
    n, L = 4, 10.0
    fam = random_family(rng, 8, n)
    shapes, norms = sine_modes(np.arange(1, n + 1) * np.pi / L)
    x = np.linspace(0, L, 17)
    one = maximize_field(fam, shapes, norms, x, [False])[0]
    monkeypatch.setattr(search, "window_size", lambda *args, **kwargs: 3)
    many = maximize_field(fam, shapes, norms, x, [False])[0]
    np.testing.assert_allclose(many, one, rtol=1e-10)


def test_the_refinement_shares_a_slope_only_within_one_function():
    """Neighbouring candidate intervals of one function share their common point's slope; two
    functions' intervals that meet at one time must not: the refinement gives the same maxima to
    the last bit whichever order the two come in."""
    import hoistdyn.engine.search as search

    rng = np.random.default_rng(4)
    fam = random_family(rng, 1, 2, damped=False)
    T = fam.duration[0]
    a = np.array([0.0, 0.5 * T])
    c = np.array([0.5 * T, T])
    b, f = np.zeros(2, int), np.array([0, 1])  # f0 on [0, T/2], then f1 on [T/2, T]
    runs = []
    for order in ([0, 1], [1, 0]):
        o = np.array(order)
        va = fam.point_values(b[o], f[o], a[o], 0)
        vc = fam.point_values(b[o], f[o], c[o], 0)
        best = np.full((1, 2), -np.inf)
        best[0, f[o]] = np.maximum(va, vc)
        best_t = np.zeros((1, 2))
        bd = fam.bound(b[o], f[o], a[o], c[o], 2)
        scale = np.abs(best) + 1.0
        key = search._group_keys(None, 1, 2)
        search._refine_1d(fam, best, best_t, scale, key, b[o], f[o], a[o], c[o], va, vc, bd)
        runs.append((best, best_t))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


@pytest.mark.parametrize("c", [5.0, -5.0])
def test_maximum_of_a_drifting_cosine_is_its_last_crest(c, monkeypatch):
    """c + cos(w t + phi) + d t has crests of nearly one height, the highest the last in [0, T] (or
    an end): at t_k = (2 pi k + asin(d / w) - phi) / w, of value c + sqrt(1 - (d / w)^2) + d t_k.
    With c = -5 every value is negative (a least force sought as the largest of its negative): the
    refinement's thresholds start from each group's best, not from 0.
    The 1-D search must find it to PEAK_RTOL of the scale with one scan window per row and with
    windows of 3 intervals (a crest in an interval the scan skipped would leave a lower crest,
    1e-7 below; the constant makes the scan's step no fraction of the period, so the grid meets
    each crest elsewhere)."""
    import hoistdyn.engine.search as search

    rng = np.random.default_rng(12)
    B, d = 60, 1e-5
    w, phi = rng.uniform(50.0, 300.0, B), rng.uniform(0.0, 2 * np.pi, B)
    T = rng.uniform(1.0, 3.0, B)
    poly = np.stack([np.full(B, c), np.full(B, d)], axis=1)[:, None]
    fam = ExpPolyFamily((1j * w)[:, None], np.exp(1j * phi)[:, None, None], poly, T)
    k = np.floor((w * T + phi - np.arcsin(d / w)) / (2 * np.pi))
    t_last = (2 * np.pi * k + np.arcsin(d / w) - phi) / w
    crest = c + np.sqrt(1 - (d / w) ** 2) + d * t_last
    ref = np.maximum.reduce([crest, c + np.cos(phi), c + np.cos(w * T + phi) + d * T])
    for windows in ("one", "many"):
        if windows == "many":
            monkeypatch.setattr(search, "window_size", lambda *args, **kwargs: 3)
        val, _ = maximize(fam)
        np.testing.assert_allclose(val[:, 0], ref, rtol=0, atol=6 * search.PEAK_RTOL)


def test_the_refinement_keeps_every_interval_its_first_level_keeps():
    """The 1-D refinement drops, before it starts, the intervals whose h^2 bound cannot beat their
    group's best: its maxima must equal, to the last bit, those of the compiled refinement given
    every interval, on a grid 16 times finer than the scan's (the intervals holding the peaks then
    have bounds of 1e-5 to 1e-4 of a function's scale above its best, near that threshold)."""
    import hoistdyn.engine.search as search
    from hoistdyn.engine import peaks

    rng = np.random.default_rng(13)
    fam = random_family(rng, 2, 2)
    fine = fam.with_step(fam.step / 16)
    n = np.ceil(fine.duration / fine.step).astype(int)
    B, F = fam.shape
    rows = [(b, f, j) for b in range(B) for f in range(F) for j in range(n[b])]
    b, f, j = (np.array(x) for x in zip(*rows))
    a = np.minimum(j * fine.step[b], fine.duration[b])
    c = np.minimum((j + 1) * fine.step[b], fine.duration[b])
    va, vc = fine.point_values(b, f, a, 0), fine.point_values(b, f, c, 0)
    bd = fine.bound(b, f, a, c, 2)
    key = search._group_keys(None, B, F)
    start = np.full((B, F), -np.inf)
    np.maximum.at(start, (b, f), np.maximum(va, vc))
    scale = np.abs(start) + 1e-300
    runs = []
    for direct in (False, True):
        best, best_t = start.copy(), np.zeros((B, F))
        if direct:  # every interval, as the refinement's first level sees them
            b4 = fine.bound(b, f, a, c, 4)
            args = (va, vc, bd, b4, True, search.PEAK_RTOL, search.TTOL, search.MAX_LEVELS)
            peaks.refine(fine, best, best_t, scale, key, b, f, a, c, *args)
        else:
            search._refine_1d(fine, best, best_t, scale, key, b, f, a, c, va, vc, bd)
        runs.append((best, best_t))
    np.testing.assert_array_equal(runs[0][0], runs[1][0])
    np.testing.assert_array_equal(runs[0][1], runs[1][1])


@settings(max_examples=20, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1), damped=st.booleans())
def test_the_refinement_shares_a_points_exponentials_and_finds_the_same_maxima(seed, damped):
    """The 1-D refinement takes an exponential polynomial's slopes at its intervals' ends point by
    point, the read-outs whose intervals meet at one instant sharing its exponentials. Its maxima
    and their times are those of the slopes taken interval by interval, to the bit: every grid
    interval of every function of every row a candidate (many meeting at one instant), some ends
    moved off the grid by a few ulps (the same grid point, another time: not shared)."""
    from hoistdyn._compiled import _index, _real
    from hoistdyn.engine import peaks, search

    rng = np.random.default_rng(seed)
    B, F, n = 4, 5, 24
    fam = random_family(rng, B, F, damped=damped)
    fam = fam.with_step(fam.duration / n)
    grid = fam.step[:, None] * np.arange(n + 1)
    b, f, j = (x.ravel() for x in np.meshgrid(np.arange(B), np.arange(F), np.arange(n), indexing="ij"))
    a, c = grid[b, j], grid[b, j + 1]
    moved = rng.random(len(a)) < 0.2
    a = np.where(moved, a * (1 + 4e-16 * rng.integers(1, 4, len(a))), a)
    va, vc = fam.point_values(b, f, a), fam.point_values(b, f, c)
    bd, b4 = fam.bound(b, f, a, c, 2), fam.bound(b, f, a, c, 4)
    key = search._group_keys(None, B, F)
    scale = np.abs(fam.w).sum(axis=2) + np.abs(fam.p).sum(axis=2)
    start = np.full((B, F), -np.inf)
    np.maximum.at(start, (b, f), np.maximum(va, vc))
    shared, shared_t = start.copy(), np.zeros((B, F))
    peaks.refine(fam, shared, shared_t, scale, key, b, f, a, c, va, vc, bd, b4, True, 1e-9, 1e-15, 200)
    alone, alone_t = start.copy(), np.zeros((B, F))
    peaks._refine(
        *peaks.family_arrays(fam),
        _real(fam.step),
        alone,
        alone_t,
        _real(scale),
        _index(key),
        _index(b),
        _index(f),
        *(_real(x) for x in (a, c, va, vc, bd, b4)),
        True,
        np.zeros(0, np.int64),
        1e-9,
        1e-15,
        200,
    )
    np.testing.assert_array_equal(shared, alone)
    np.testing.assert_array_equal(shared_t, alone_t)
    assert np.all(shared >= start) and np.any(shared > start)  # (the refinement did raise them)


@pytest.mark.parametrize("damped", [False, True])
def test_the_1d_polish_ends_only_at_a_fixed_point(damped):
    """The Newton polish of the 1-D maxima stops once a step leaves t where it is (no step, or one not
    kept): its results are those of as many single steps taken one after the other, to the bit,
    from points at the peaks (most stop after one step), near them and anywhere."""
    from hoistdyn.engine.peaks import polish

    rng = np.random.default_rng(31)
    fam = random_family(rng, 12, 6, damped=damped)
    val, tau = maximize(fam)
    B, F = val.shape
    b, f = np.repeat(np.arange(B), F), np.tile(np.arange(F), B)
    starts = [
        tau,
        tau + rng.normal(0, 1e-3, tau.shape),
        rng.uniform(0, 1, tau.shape) * fam.duration[:, None],
    ]
    moved_late = 0
    for t0 in starts:
        t0 = np.clip(t0, 0, fam.duration[:, None])
        v0 = fam.point_values(b, f, t0.ravel(), 0).reshape(B, F)
        best, best_t = v0.copy(), t0.copy()
        polish(fam, best, best_t, fam.duration, b, f, 3)
        one, one_t = v0.copy(), t0.copy()
        for k in range(3):
            before = one_t.copy()
            polish(fam, one, one_t, fam.duration, b, f, 1)
            if k:
                moved_late += int(np.sum(one_t != before))
        np.testing.assert_array_equal(best_t, one_t)
        np.testing.assert_array_equal(best, one)
    assert moved_late > 10  # (some points move at the second or third step: the test is not vacuous)


def test_the_2d_newton_drops_only_the_points_at_a_fixed_point():
    """The girder field's Newton takes no more steps at a point that a step left where it was: its
    results are those of single steps taken one after the other, to the bit (on a kinked field, from
    its maxima, near them and anywhere)."""
    from hoistdyn.engine.search import _newton_2d

    rng = np.random.default_rng(32)
    fam, shapes, norms, L, a = _kinked_field(rng)
    B = 16
    x = np.union1d(np.linspace(0, L, 17), [a])
    _, xs, ts = maximize_field(fam, shapes, norms, x, [False], kinks=[a])
    b = np.tile(np.arange(B), 3)
    x0 = np.r_[xs[:, 0], np.clip(xs[:, 0] + rng.normal(0, 0.05, B), 0, L), rng.uniform(0, L, B)]
    t0 = np.r_[ts[:, 0], ts[:, 0] + rng.normal(0, 1e-3, B), rng.uniform(0, 1, B) * fam.duration]
    t0 = np.clip(t0, 0, fam.duration[b])
    args = (fam, shapes, None, np.zeros(len(b)), b)
    got = _newton_2d(*args, x0, t0, (0.0, L), fam.duration, [a], 4)
    xk, tk = x0, t0
    moved_late = 0
    for k in range(4):
        x1, t1, v1 = _newton_2d(*args, xk, tk, (0.0, L), fam.duration, [a], 1)
        if k:
            moved_late += int(np.sum((x1 != xk) | (t1 != tk)))
        xk, tk = x1, t1
    for g, ref in zip(got, (xk, tk, v1)):
        np.testing.assert_array_equal(g, ref)
    assert moved_late > 5
