"""The mass-loaded beam (eq. 1-17) against closed forms and an independent FE model."""

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.special import roots_legendre

import hoistdyn as hd
from fe_beam import betas as fe_betas
from fe_beam import modes as fe_modes
from hoistdyn.model import krylov
from hoistdyn.model.beam import MassLoadedBeam, clamped_count


def test_bare_beam_is_j_pi():
    beam = MassLoadedBeam.from_arrays([], [])
    np.testing.assert_allclose(beam.roots(20), np.pi * np.arange(1, 21), rtol=1e-14)


def test_mass_at_mid_span_leaves_even_modes_unchanged():
    beam = MassLoadedBeam.from_arrays([0.5], [0.8])
    b = beam.roots(10)
    np.testing.assert_allclose(b[1::2], 2 * np.pi * np.arange(1, 6), rtol=1e-13)
    assert np.all(b[0::2] < np.pi * np.arange(1, 11, 2))  # odd modes are lowered


@pytest.mark.parametrize("M", [0.05, 0.3, 1.0, 4.0])
def test_central_mass_closed_form(M):
    # symmetric modes of a central mass: M beta (tan(beta/2) - tanh(beta/2)) = 4 (half-beam derivation)
    def f(b):
        return M * b * (np.tan(b / 2) - np.tanh(b / 2)) - 4

    ref = [brentq(f, 2 * k * np.pi + 1e-9, (2 * k + 1) * np.pi - 1e-9, xtol=1e-15) for k in range(5)]
    b = MassLoadedBeam.from_arrays([0.5], [M]).roots(10)
    np.testing.assert_allclose(b[0::2], ref, rtol=1e-12)


def test_clamped_count_matches_cos_cosh_roots():
    roots = [
        brentq(lambda x: np.cos(x) * np.cosh(x) - 1, (k + 0.5) * np.pi - 0.2, (k + 0.5) * np.pi + 0.2)
        for k in range(1, 8)
    ]
    lam = np.linspace(0.1, 25, 3000)
    np.testing.assert_array_equal(clamped_count(lam), np.searchsorted(roots, lam))


def test_random_configurations_against_fe(rng):
    """40 random beams with 1-4 masses: the first 8 roots agree with a fine Hermite FE model.

    FE eigenvalue error of cubic Hermite elements is O((beta h)^4): with h <= 1/240 and
    beta <= 8 pi it stays below 1e-7 relative in beta, so 1e-6 leaves room but would catch a
    missed or spurious root (those shift every later root by a whole slot).
    """
    for _ in range(40):
        n = int(rng.integers(1, 5))
        xi = np.sort(rng.uniform(0.03, 0.97, n))
        if np.any(np.diff(xi) < 0.01):
            continue
        M = rng.uniform(0.01, 3.0, n)
        ours = MassLoadedBeam.from_arrays(xi, M).roots(8)
        ref = fe_betas(xi, M, 8)
        np.testing.assert_allclose(ours, ref, rtol=1e-6)
        assert np.all(np.diff(ours) > 0)


def test_count_matches_number_of_roots():
    beam = MassLoadedBeam.from_arrays([0.1, 0.37, 0.8], [0.5, 2.0, 0.2])
    roots = beam.roots(12)
    probes = np.linspace(0.5, roots[-1] - 1e-6, 400)
    counts = [beam.count_below(b) for b in probes]
    np.testing.assert_array_equal(counts, np.searchsorted(roots, probes))


@pytest.mark.parametrize(
    "xi, M, n",
    [
        ([2 / 19.5, 5.7 / 19.5], [0.2, 0.2], 4),  # the paper's carriages
        ([0.2, 0.45, 0.7], [0.4, 1.1, 0.3], 3),  # three masses: the corrected W recursion of eq. 10
    ],
)
def test_paper_krylov_determinant_has_the_same_roots(xi, M, n):
    """Eq. 11 (scaled Krylov form) vanishes at the stable kernel's roots for the low modes."""
    xi, M = np.array(xi), np.array(M)
    for r in MassLoadedBeam.from_arrays(xi, M).roots(n):
        k = brentq(lambda b: krylov.frequency_determinant(b, xi, M), r * 0.999, r * 1.001, xtol=1e-14)
        assert k == pytest.approx(r, rel=1e-10)


def test_krylov_determinant_does_not_overflow():
    """Unscaled, eq. 11 would hold terms of e^(2 beta) ~ 1e136 at beta = 157; scaled they stay O(1)."""
    xi, M = np.array([0.2, 0.45, 0.7]), np.array([0.4, 1.1, 0.3])
    values = [krylov.frequency_determinant(b, xi, M) for b in np.linspace(100, 400, 7)]
    assert np.all(np.isfinite(values)) and max(abs(v) for v in values) < 1e3


def test_krylov_mode_shape_equals_stable_shape():
    xi, M = np.array([0.15, 0.6]), np.array([0.7, 0.3])
    beam = MassLoadedBeam.from_arrays(xi, M)
    x = np.linspace(0, 1, 41)
    for b in beam.roots(3):
        y = beam.evaluate(b, beam.shape_coefficients(b), x)
        yk = krylov.mode_shape(x, b, xi, M)
        yk *= y[10] / yk[10]
        np.testing.assert_allclose(y, yk, atol=1e-9)


def _orthogonality(beam, roots, quad=4000):
    # (scipy's Gauss-Legendre rule: numpy's leggauss solves a companion eigenproblem, 60 s at 6000)
    x, w = roots_legendre(quad)
    nodes = np.concatenate([[0.0], beam.xi, [1.0]])
    G = np.zeros((len(roots), len(roots)))
    H = np.zeros_like(G)
    coeffs = [beam.shape_coefficients(b) for b in roots]
    for a, c in zip(nodes[:-1], nodes[1:]):  # integrate each segment separately: Y''' jumps at masses
        s = a + (c - a) * (x + 1) / 2
        Y = np.array([beam.evaluate(b, k, s) for b, k in zip(roots, coeffs)])
        Y2 = np.array([beam.evaluate(b, k, s, derivative=2) for b, k in zip(roots, coeffs)])
        G += (Y * w * (c - a) / 2) @ Y.T
        H += (Y2 * w * (c - a) / 2) @ Y2.T
    Yi = np.array([beam.evaluate(b, k, np.array(beam.xi)) for b, k in zip(roots, coeffs)])
    G += (Yi * np.array(beam.M)) @ Yi.T
    return G, H


def test_eq16_eq17_orthonormality():
    beam = MassLoadedBeam.from_arrays([0.1026, 0.2923], [0.2, 0.2])
    roots = beam.roots(8)
    G, H = _orthogonality(beam, roots)
    np.testing.assert_allclose(G, np.eye(8), atol=1e-10)
    np.testing.assert_allclose(H, np.diag(roots**4), atol=1e-8 * roots[-1] ** 4)


def test_fifty_modes_stay_finite_and_orthonormal():
    """beta_50 ~ 157: the Krylov form would lose ~136 digits; the bounded basis loses none."""
    beam = MassLoadedBeam.from_arrays([0.3, 0.55, 0.9], [1.0, 0.5, 2.0])
    roots = beam.roots(50)
    assert np.all(np.isfinite(roots)) and np.all(np.diff(roots) > 0)
    # FE converges onto these roots at its h^4 rate: error ratio (720/480)^4 = 5.06
    e480 = fe_betas([0.3, 0.55, 0.9], [1.0, 0.5, 2.0], 50, 480)[-5:] / roots[-5:] - 1
    e720 = fe_betas([0.3, 0.55, 0.9], [1.0, 0.5, 2.0], 50, 720)[-5:] / roots[-5:] - 1
    assert np.all(e720 < 1e-6)
    np.testing.assert_allclose(e480 / e720, 1.5**4, rtol=0.03)
    G, _ = _orthogonality(beam, roots[[0, 24, 49]], quad=6000)
    np.testing.assert_allclose(G, np.eye(3), atol=1e-9)


def test_mode_shapes_match_fe():
    xi, M = np.array([0.25, 0.7]), np.array([0.5, 1.5])
    beam = MassLoadedBeam.from_arrays(xi, M)
    x, _, shapes, _ = fe_modes(xi, M, 4)
    for j, b in enumerate(beam.roots(4)):
        y = beam.evaluate(b, beam.shape_coefficients(b), x)
        s = shapes[:, j] * np.sign(shapes[:, j] @ y)
        np.testing.assert_allclose(y, s, atol=1e-5)


def test_beam_modes_api(paper):
    m = hd.beam_modes(paper, 4)
    assert m.frequencies_hz.shape == (4,)
    # eq. 5: omega = beta^2 sqrt(EI / (rho A l^4))
    b = paper.beam
    np.testing.assert_allclose(
        m.angular_frequencies, m.beta**2 * np.sqrt(b.bending_stiffness / (b.mass_per_length * b.span**4))
    )
    np.testing.assert_allclose(m.shape(np.array([2.0, 5.7])), m.at_carriages, atol=1e-14)
    assert m.shape(np.linspace(0, 19.5, 11)).shape == (11, 4)


@pytest.mark.parametrize(
    "xi, M",
    [
        ([0.1, 0.2922], [0.12, 0.08]),  # the paper's carriages
        ([0.02, 0.5], [0.5, 1.0]),  # a short segment at a support: the Krylov basis
        ([0.3, 0.33, 0.9], [0.2, 0.2, 2.0]),  # a short segment between masses
        ([], []),
    ],
)
def test_all_modes_at_once_equal_each_mode_alone(xi, M):
    """The compiled evaluation of every mode and order at once equals the NumPy basis of each mode
    alone (orders 0..3, at the masses, inside the segments and clamped outside [0, 1]), and its
    4th derivative is beta^4 Y between the masses (eq. 4)."""
    beam = MassLoadedBeam.from_arrays(xi, M)
    roots = beam.roots(8)
    coeffs = np.stack([beam.shape_coefficients(b) for b in roots])
    s = np.concatenate([[-0.1, 0.0, 1.0, 1.1], xi, np.linspace(0.0, 1.0, 97)])
    got = beam.evaluate_modes(roots, coeffs, s.reshape(-1, 1), (0, 1, 2, 3, 4))
    for j, (b, c) in enumerate(zip(roots, coeffs)):
        ref = beam.evaluate(b, c, np.clip(s, 0, 1), (0, 1, 2, 3))
        for o in range(4):
            scale = b**o * np.abs(ref[0]).max() + 1e-300
            np.testing.assert_allclose(got[o][:, 0, j], ref[o], rtol=0, atol=1e-13 * scale)
        np.testing.assert_allclose(got[4][:, 0, j], b**4 * ref[0], rtol=0, atol=1e-12 * b**4)
