"""Closed-form solution of a linear regime (``solver = "exact"``), batched over cases.

``M r'' + C r' + K r = f0 + f1 tau + f2 tau^2`` on the regime's free coordinates (z = T r). In the
M-orthonormal modes of (K, M) the payload's unrestrained directions (rigid-body modes: K phi = 0,
and then C phi = 0 too, since every damper sits on a spring) move as polynomials of degree <= 4;
the elastic modes, undamped, as ``c0 + c1 tau + c2 tau^2 + Re(a exp(i omega tau))``; damped
(modal girder damping, rope and ground dashpots: not proportional) by the complex eigenvalues of
the state-space matrix. No time-stepping error at all: the state is an exponential polynomial.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..model.regimes import Functional, RegimeSystem
from . import kernels
from .expoly import ExpPolyFamily, poly_derivative, poly_values
from .rise import first_rise, start_after_ties

P = 5  # polynomial coefficients: rigid-body motion under a quadratic load reaches tau^4


class DampingError(ValueError):
    """The damped regime has (nearly) repeated eigenvalues: critical damping of some mode."""


class ClosedForm:
    """z(tau) = poly(tau) + Re(Psi (amp exp(lam tau))) for B cases on [0, duration] (full coordinates).

    lam (B, m) complex, Psi (B, nz, m) complex, amp (B, m) complex, poly (B, nz, P) real.
    """

    def __init__(self, lam, Psi, amp, poly, duration):
        self.lam, self.Psi, self.amp, self.poly = lam, Psi, amp, poly
        self.duration = np.asarray(duration, float)

    @property
    def frequencies(self) -> NDArray:
        """|lambda| of the oscillating terms (B, m) [rad/s]."""
        return np.abs(self.lam)

    def family(self, fn: Functional, duration: NDArray | None = None) -> ExpPolyFamily:
        """The closed form of the read-outs ``fn``: g = E0 z + E1 z' + E2 z'' + D(tau)."""
        # (compiled, one pass per case: the products are of a few coordinates each)
        w, p = kernels.readouts(fn.packed, self.Psi, self.lam, self.amp, self.poly)
        return ExpPolyFamily(self.lam, w, p, self.duration if duration is None else duration)

    def state(self, tau: NDArray, order: int = 0) -> NDArray:
        """z^(order) at one time per case, tau (B,) -> (B, nz)."""
        tau = np.asarray(tau, float)
        e = (np.exp(self.lam * tau[:, None]) * self.lam**order * self.amp)[:, :, None]
        return (self.Psi.real @ e.real - self.Psi.imag @ e.imag)[:, :, 0] + poly_values(
            poly_derivative(self.poly, order), tau[:, None]
        )

    def states(self, tau: NDArray, order: int = 0) -> NDArray:
        """z^(order) at times tau (B, k) -> (B, k, nz)."""
        tau = np.asarray(tau, float)
        e = np.exp(self.lam[:, None, :] * tau[:, :, None]) * (self.lam**order * self.amp)[:, None, :]
        return np.einsum("bim,bkm->bki", self.Psi, e).real + poly_values(
            poly_derivative(self.poly, order)[:, None, :, :], tau[:, :, None]
        )

    def subset(self, rows) -> ClosedForm:
        return ClosedForm(
            self.lam[rows], self.Psi[rows], self.amp[rows], self.poly[rows], self.duration[rows]
        )


def _modes(Mr: NDArray, Kr: NDArray) -> tuple[NDArray, NDArray]:
    """(w2 (B, nr) ascending, Phi (B, nr, nr)): K_r Phi = M_r Phi diag(w2), Phi^T M_r Phi = I."""
    L = np.linalg.cholesky(Mr)
    Linv = np.linalg.inv(L)
    w2, U = np.linalg.eigh(Linv @ Kr @ np.swapaxes(Linv, 1, 2))
    return w2, np.swapaxes(Linv, 1, 2) @ U


def solve(system: RegimeSystem, z0: NDArray, zd0: NDArray, n_rigid: int, duration=np.inf) -> ClosedForm:
    """The closed form of ``system`` from the full-coordinate state (z0, z0') at tau = 0."""
    Mr, Cr, Kr, fr = system.reduced
    B, nr, _ = Mr.shape
    T = system.T
    # a case's modes in a regime, once per run (a chattering rope re-enters the same regimes)
    w2, Phi = system.per_case("modes", lambda s: _modes(Mr[s], Kr[s]))
    PhiT = np.swapaxes(Phi, 1, 2)
    r0, rd0 = system.project(z0), system.project(zd0)
    eta0 = np.einsum("bji,bj->bi", Phi, np.einsum("bij,bj->bi", Mr, r0))
    etad0 = np.einsum("bji,bj->bi", Phi, np.einsum("bij,bj->bi", Mr, rd0))
    g = PhiT @ fr  # modal loads (B, nr, 3)
    nR = int(n_rigid)
    poly = np.zeros((B, nr, P))  # in modal coordinates
    # rigid-body modes: eta'' = g(tau)
    poly[:, :nR, 0], poly[:, :nR, 1] = eta0[:, :nR], etad0[:, :nR]
    poly[:, :nR, 2], poly[:, :nR, 3], poly[:, :nR, 4] = g[:, :nR, 0] / 2, g[:, :nR, 1] / 6, g[:, :nR, 2] / 12
    we2 = w2[:, nR:]
    if np.any(we2 <= 0):
        raise ValueError("a regime's stiffness is not positive on its elastic modes")
    ge = g[:, nR:]
    if not system.damped:
        c2 = ge[:, :, 2] / we2
        c1 = ge[:, :, 1] / we2
        c0 = (ge[:, :, 0] - 2 * c2) / we2
        poly[:, nR:, 0], poly[:, nR:, 1], poly[:, nR:, 2] = c0, c1, c2
        w = np.sqrt(we2)
        lam = 1j * w
        amp = (eta0[:, nR:] - c0) - 1j * (etad0[:, nR:] - c1) / w
        modes = Phi[:, :, nR:].astype(complex)
    else:
        lam, modes, amp, part = _damped(system, Phi[:, :, nR:], Cr, we2, ge, eta0[:, nR:], etad0[:, nR:])
        poly[:, nR:, :3] = part
    Tphi = T @ Phi
    Psi = T @ modes
    return ClosedForm(lam, Psi, amp, np.einsum("bim,bmk->bik", Tphi, poly), np.broadcast_to(duration, (B,)))


def _state_modes(Phi_e, Cr, w2) -> tuple[NDArray, NDArray, NDArray]:
    """The elastic modes' first-order system x' = A x, x = (eta, eta'), and its eigenvalues and
    eigenvectors (A, lam, V); a DampingError where V is (nearly) singular."""
    B, me = w2.shape
    D = np.swapaxes(Phi_e, 1, 2) @ Cr @ Phi_e
    A = np.zeros((B, 2 * me, 2 * me))
    A[:, :me, me:] = np.eye(me)
    A[:, me:, :me] = -w2[:, :, None] * np.eye(me)
    A[:, me:, me:] = -D
    lam, V = np.linalg.eig(A)
    cond = np.linalg.cond(V)
    if np.any(~np.isfinite(cond) | (cond > 1e9)):
        raise DampingError(
            "a mode is (nearly) critically damped, where the closed form degenerates; change "
            "beam.damping_ratio or the rope/ground damping slightly"
        )
    return A, lam, V


def _damped(system, Phi_e, Cr, w2, g, eta0, etad0):
    """Elastic modes, non-proportionally damped: state-space eigenvalues and a polynomial particular part.

    Returns lam (B, 2 me), mode shapes in r (B, nr, 2 me), amplitudes (B, 2 me), particular
    solution in elastic modal coordinates (B, me, 3). The real solution is the real part of the
    full sum over all 2 me eigenvalues (conjugate pairs give twice the real part of one). The state
    matrix and its eigenvectors are formed once per case and regime in a run (``system.per_case``).
    """
    B, me = w2.shape
    A, lam, V = system.per_case("state modes", lambda s: _state_modes(Phi_e[s], Cr[s], w2[s]))
    H = np.zeros((B, 2 * me, 3))
    H[:, me:] = g
    # x_p = X0 + X1 tau + X2 tau^2 with A X2 = -H2, A X1 = 2 X2 - H1, A X0 = X1 - H0
    X2 = np.linalg.solve(A, -H[:, :, 2:3])[:, :, 0]
    X1 = np.linalg.solve(A, (2 * X2 - H[:, :, 1])[:, :, None])[:, :, 0]
    X0 = np.linalg.solve(A, (X1 - H[:, :, 0])[:, :, None])[:, :, 0]
    x0 = np.concatenate([eta0, etad0], axis=1) - X0
    c = np.linalg.solve(V, x0[:, :, None].astype(complex))[:, :, 0]
    modes = Phi_e.astype(complex) @ V[:, :me, :]
    part = np.stack([X0[:, :me], X1[:, :me], X2[:, :me]], axis=2)
    return lam, modes, c, part


def event_functions(system: RegimeSystem) -> tuple[Functional, list[str]]:
    """The regime's event functions as pairs of functionals (a single one listed twice) and their elements."""
    events = system.events()
    parts = [e.parts if e.parts.F == 2 else Functional.stack([e.parts, e.parts]) for e in events]
    B, nz = system.mass.shape
    fn = Functional.stack(parts) if parts else Functional.zeros(B, 0, nz)
    return fn, [e.element for e in events]


class ExactSolver:
    """The closed form of each regime with its first event found by the guaranteed search."""

    def advance(self, system: RegimeSystem, z0, zd0, n_rigid: int, tau_max):
        sol = solve(system, z0, zd0, n_rigid, duration=tau_max)
        fn, names = event_functions(system)
        tau_max = np.asarray(tau_max, float)
        B = len(tau_max)
        if not names:
            sol.duration = tau_max.copy()
            return sol, tau_max.copy(), np.full((B, 0), np.inf), names
        fam = sol.family(fn, duration=tau_max)
        lo = start_after_ties(fam)
        roots = first_rise(fam, lo, tau_max)
        tau_e = np.minimum(roots.min(axis=1), tau_max)
        sol.duration = tau_e
        return sol, tau_e, roots, names

    @staticmethod
    def state(sol: ClosedForm, tau) -> tuple[NDArray, NDArray]:
        return sol.state(tau, 0), sol.state(tau, 1)
