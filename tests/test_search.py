"""The guaranteed searches on random exponential polynomials, checked against dense sampling.

A first root may not be later than the first sign change of a dense sample, and must be a root;
a maximum may not be below the largest dense sample, and must be a value the function takes.
The families mix slow large and fast small components, damped and undamped, with polynomial
parts: the situations in which a coarse grid without bounds would miss a crossing or a peak.
"""

import numpy as np
import pytest

from hoistdyn.core.expoly import ExpPolyFamily
from hoistdyn.core.search import first_rise, hermite_max, maximize, maximize_field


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


def test_field_maximum_is_never_below_a_dense_sample():
    """|sum_j Y_j(x) Q_j(t)| over a span with sine modes, against a dense (x, t) grid."""
    rng = np.random.default_rng(7)
    n, L = 4, 10.0
    fam = random_family(rng, 12, n)
    k = np.arange(1, n + 1) * np.pi / L

    def shapes(x, orders=(0,)):
        x = np.asarray(x, float)
        return [np.sin(np.outer(x, k) + o * np.pi / 2) * k**o for o in orders]

    norms = (np.ones(n), k**2, k**4)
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
