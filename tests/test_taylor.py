"""The compiled Taylor series and tie signs of the engine against the same algebra in NumPy, and
the series against the closed form of a regime's motion.

The series differentiates M r'' + C r' + K r = f0 + f1 t + f2 t^2 at an instant; the reference below
runs the same recurrence with NumPy's stacked products, and the closed form (the exact solver's
family, differentiated) checks both. The tie signs are the first non-zero coefficient of
g^(k) = sum_d E_d z^(k + d) + k! D_k, written out here with NumPy reductions.
"""

from math import factorial

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from hoistdyn.engine import taylor


def _reference_series(Minv, Kr, Cr, fr, r0, r1, t, order, T):
    r = [r0, r1]
    fk = [fr[:, :, 0] + fr[:, :, 1] * t[:, None] + fr[:, :, 2] * t[:, None] ** 2]
    fk += [fr[:, :, 1] + 2 * fr[:, :, 2] * t[:, None], 2 * fr[:, :, 2]]
    for k in range(order - 1):
        load = fk[k] if k < 3 else 0.0
        rhs = load - np.einsum("bij,bj->bi", Kr, r[k]) - np.einsum("bij,bj->bi", Cr, r[k + 1])
        r.append(np.einsum("bij,bj->bi", Minv, rhs))
    return np.einsum("bmj,bkj->bkm", T, np.stack(r, axis=1))


def _reference_signs(E0, E1, E2, D, series, K, tau, rtol, rtol0=None):
    R, F, _ = E0.shape
    g = np.zeros((R, F, K + 1))
    mag = np.zeros((R, F, K + 1))
    for d, E in enumerate((E0, E1, E2)):
        zk = series[:, d : d + K + 1]  # (R, K + 1, nz)
        g += np.einsum("bfm,bkm->bfk", E, zk)
        mag += np.einsum("bfm,bkm->bfk", np.abs(E), np.abs(zk))
    n = min(3, K + 1)
    dk = D[:, :, :n] * np.array([1.0, 1.0, 2.0])[:n]
    g[:, :, :n] += dk
    mag[:, :, :n] += np.abs(dk)
    weight = tau[:, None] ** np.arange(K + 1) / np.array([factorial(k) for k in range(K + 1)])
    contrib = np.abs(g) * weight[:, None, :]
    cancel = np.full((R, F, K + 1), rtol)
    if rtol0 is not None:
        cancel[:, :, 0] = rtol0
    nonzero = (np.abs(g) > cancel * mag + 1e-300) & (contrib > rtol * contrib.max(axis=2, keepdims=True))
    first = np.argmax(nonzero, axis=2)
    sign = np.sign(np.take_along_axis(g, first[:, :, None], axis=2)[:, :, 0])
    return np.where(nonzero.any(axis=2), sign, 0.0)


def _system(rng, B, nr, nz):
    A = rng.normal(size=(B, nr, nr))
    Mr = A @ np.swapaxes(A, 1, 2) + nr * np.eye(nr)
    Kr = rng.normal(size=(B, nr, nr))
    Kr = Kr @ np.swapaxes(Kr, 1, 2)
    Cr = 0.1 * rng.normal(size=(B, nr, nr))
    return Mr, Kr, Cr, rng.normal(size=(B, nr, 3)), rng.normal(size=(B, nz, nr))


@settings(max_examples=50, deadline=None)
@given(
    B=st.integers(1, 6),
    nr=st.integers(1, 7),
    extra=st.integers(0, 3),
    order=st.integers(0, 7),
    seed=st.integers(0, 2**32 - 1),
)
def test_series_is_the_recurrence_of_the_equations_of_motion(B, nr, extra, order, seed):
    rng = np.random.default_rng(seed)
    Mr, Kr, Cr, fr, T = _system(rng, B, nr, nr + extra)
    r0, r1, t = rng.normal(size=(B, nr)), rng.normal(size=(B, nr)), rng.uniform(0, 2, B)
    Minv = np.linalg.inv(Mr)
    got = taylor.series(Minv, Kr, Cr, fr, r0, r1, t, order, T)
    ref = _reference_series(Minv, Kr, Cr, fr, r0, r1, t, order, T)
    assert got.shape == ref.shape == (B, max(order, 1) + 1, nr + extra)
    scale = np.abs(ref).max(axis=(0, 2), keepdims=True) + 1.0
    assert np.all(np.abs(got - ref) <= 1e-12 * scale)


def test_series_are_the_derivatives_of_the_closed_form():
    """A single degree of freedom, m r'' + k r = f0 + f2 t^2: the series at t0 equals the exact
    solution's derivatives there (r = a cos w t + b sin w t + particular, differentiated)."""
    m, k, f0, f2 = 2.0, 50.0, 3.0, 0.7
    w = np.sqrt(k / m)
    a, b = 0.2, -0.1

    def deriv(t, n):
        # particular solution p = c0 + c2 t^2 with k c2 = f2, 2 m c2 + k c0 = f0
        c2 = f2 / k
        c0 = (f0 - 2 * m * c2) / k
        hom = w**n * (a * np.cos(w * t + n * np.pi / 2) + b * np.sin(w * t + n * np.pi / 2))
        poly = [c0 + c2 * t**2, 2 * c2 * t, 2 * c2][n] if n < 3 else 0.0
        return hom + poly

    t0 = 0.37
    got = taylor.series(
        np.array([[[1 / m]]]),
        np.array([[[k]]]),
        np.zeros((1, 1, 1)),
        np.array([[[f0, 0.0, f2]]]),
        np.array([[deriv(t0, 0)]]),
        np.array([[deriv(t0, 1)]]),
        np.array([t0]),
        6,
        np.ones((1, 1, 1)),
    )
    ref = [deriv(t0, n) for n in range(7)]
    np.testing.assert_allclose(got[0, :, 0], ref, rtol=1e-12, atol=1e-12 * w**6)


@settings(max_examples=60, deadline=None)
@given(
    R=st.integers(1, 6),
    F=st.integers(1, 4),
    nz=st.integers(1, 6),
    K=st.integers(0, 5),
    zeros=st.booleans(),
    seed=st.integers(0, 2**32 - 1),
)
def test_first_signs_equal_the_numpy_reductions(R, F, nz, K, zeros, seed):
    """Signs of the first non-zero coefficient, with coefficients that cancel exactly (zeros):
    both must skip them and agree on the next order."""
    rng = np.random.default_rng(seed)
    E = [rng.normal(size=(R, F, nz)) for _ in range(3)]
    D = rng.normal(size=(R, F, 3))
    series = rng.normal(size=(R, K + 3, nz))
    if zeros:  # the low orders vanish: E z cancels D exactly, and some rows are all 0
        E = [np.round(e) for e in E]
        series = np.round(series)
        g0 = sum(np.einsum("bfm,bm->bf", E[d], series[:, d]) for d in range(3))
        D[:, :, 0] = -g0
        series[rng.uniform(size=R) < 0.3] = 0.0
    tau = rng.uniform(0.01, 2.0, R)
    got = taylor.first_signs(np.concatenate((*E, D), axis=2), series, K, tau, 1e-9)
    np.testing.assert_array_equal(got, _reference_signs(*E, D, series, K, tau, 1e-9))


@settings(max_examples=60, deadline=None)
@given(
    R=st.integers(1, 6),
    F=st.integers(1, 4),
    K=st.integers(1, 4),
    seed=st.integers(0, 2**32 - 1),
)
def test_a_value_at_a_located_root_counts_as_zero_below_its_own_tolerance(R, F, K, seed):
    """g(0) left at 1e-7 of its terms (a root's roundoff on a stiff girder): with the order-0
    tolerance 1e-6 of an event that has just fired, the next order decides; with the ordinary 1e-9,
    the residual does. Per functional, as the NumPy reductions."""
    rng = np.random.default_rng(seed)
    nz = 4
    E = [rng.normal(size=(R, F, nz)) for _ in range(3)]
    D = rng.normal(size=(R, F, 3))
    series = rng.normal(size=(R, K + 3, nz))
    g0 = sum(np.einsum("bfm,bm->bf", E[d], series[:, d]) for d in range(3))
    mag0 = sum(np.einsum("bfm,bm->bf", np.abs(E[d]), np.abs(series[:, d])) for d in range(3))
    residual = 1e-7 * mag0 * rng.choice([-1.0, 1.0], (R, F))
    D[:, :, 0] = -g0 + residual
    tau = rng.uniform(0.01, 2.0, R)
    rtol0 = np.where(rng.uniform(size=(R, F)) < 0.5, 1e-6, 1e-9)
    got = taylor.first_signs(np.concatenate((*E, D), axis=2), series, K, tau, 1e-9, rtol0)
    np.testing.assert_array_equal(got, _reference_signs(*E, D, series, K, tau, 1e-9, rtol0))
    ordinary = rtol0 == 1e-9
    np.testing.assert_array_equal(got[ordinary], np.sign(residual)[ordinary])
