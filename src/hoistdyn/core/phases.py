"""Equations of motion of the two phases as linear systems (eq. 21-22, 27-28).

Each phase is ``diag(mass) z'' + stiffness z = load0 + load1 tau`` in the phase's
own time ``tau`` and non-dimensional coordinates: modal coordinates q (eq. 15),
then, while lifting, payload rise ``eta = y / l_b`` and rotation ``theta``.
Everything is divided by ``rho A l_b^3`` so that the beam block is ``q'' + Lambda_w^2 q``.
Rope stretch (divided by l_b) is reported as ``stretch_matrix z + stretch0 + stretch1 tau``.

Every array may carry leading batch dimensions (many cases at once, as the sweeps use them);
a single case has none.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

Formulation = Literal["consistent", "paper"]


@dataclass(frozen=True)
class CraneParameters:
    """Non-dimensional crane data (eq. 2, 5, 20, 26).

    omega2: squared eigenfrequencies of the mass-loaded beam, Lambda_w^2 [1/s^2];
    rope_modes: Y(xi_i) at the left and right roped carriage, shape (2, n);
    K: rope stiffness ratios K_i = k_i / (rho A l_b) [1/s^2]; V0 = v0 / l_b [1/s];
    M: payload mass ratio m / (rho A l_b); J: J_c / (rho A l_b^3);
    arms: (l1, l2) / l_b; Omega2 = g / l_b [1/s^2].
    """

    omega2: NDArray
    rope_modes: NDArray
    K: NDArray
    V0: float | NDArray
    M: float | NDArray
    J: float | NDArray
    arms: tuple[float, float] | NDArray
    Omega2: float | NDArray

    @property
    def n_modes(self) -> int:
        return np.shape(self.omega2)[-1]

    @property
    def payload_arms(self) -> NDArray:
        """Rows alpha_i: rise of suspension point i per (eta, theta); theta > 0 lifts the left point."""
        a = np.asarray(self.arms, float)
        one = np.ones_like(a[..., 0])
        return np.stack([np.stack([one, a[..., 0]], -1), np.stack([one, -a[..., 1]], -1)], -2)


@dataclass(frozen=True)
class LinearPhase:
    """``diag(mass) z'' + stiffness z = load0 + load1 tau`` with rope stretch read-out."""

    mass: NDArray
    stiffness: NDArray
    load0: NDArray
    load1: NDArray
    stretch_matrix: NDArray
    stretch0: NDArray
    stretch1: NDArray

    @property
    def ndof(self) -> int:
        return self.mass.shape[-1]

    def __getitem__(self, i) -> LinearPhase:
        """Case ``i`` of a batch of phases."""
        return LinearPhase(*(getattr(self, f)[i] for f in self.__dataclass_fields__))

    def stretch(self, z: NDArray, tau: NDArray) -> NDArray:
        """Rope stretch / l_b, shape (nt, 2), for states ``z`` of shape (nt, ndof)."""
        tau = np.asarray(tau, dtype=float)
        return z @ self.stretch_matrix.T + self.stretch0 + np.multiply.outer(tau, self.stretch1)

    def acceleration(self, z: NDArray, tau: NDArray) -> NDArray:
        tau = np.asarray(tau, dtype=float)
        f = self.load0 + np.multiply.outer(tau, self.load1)
        return (f - z @ self.stiffness.T) / self.mass


def _assemble(
    mass: NDArray,
    base_stiffness: NDArray,
    p: CraneParameters,
    S: NDArray,
    s0: NDArray,
    s1: NDArray,
    gravity: NDArray,
    rope_stiffness: bool = True,
) -> LinearPhase:
    """Rope potential 1/2 sum K_i s_i^2 with s = S z + s0 + s1 tau.

    ``rope_stiffness=False`` keeps only the rope load (the S^T K S term dropped), as eq. 21 does.
    """
    KS = np.asarray(p.K)[..., :, None] * S
    return LinearPhase(
        mass=mass,
        stiffness=base_stiffness + (np.einsum("...ij,...ik->...jk", S, KS) if rope_stiffness else 0.0),
        load0=-np.einsum("...ij,...i->...j", KS, s0) + gravity,
        load1=-np.einsum("...ij,...i->...j", KS, s1),
        stretch_matrix=S,
        stretch0=s0,
        stretch1=s1,
    )


def _diag(omega2: NDArray, size: int) -> NDArray:
    """diag(omega2) padded with zeros to size x size, batched."""
    n = omega2.shape[-1]
    out = np.zeros((*omega2.shape[:-1], size, size))
    out[..., np.arange(n), np.arange(n)] = omega2
    return out


def pretensing(p: CraneParameters, formulation: Formulation) -> LinearPhase:
    """Payload on the ground, hoist winding in from t = 0 (eq. 21; consistent form keeps k_i in the beam)."""
    n = p.n_modes
    Y = np.asarray(p.rope_modes)
    batch = Y.shape[:-2]
    s1 = np.asarray(p.V0, float)[..., None] * np.ones(2)
    # eq. 21 drives the beam with -k_i v0 t only; eq. 22 still reads the full stretch
    return _assemble(
        np.ones((*batch, n)),
        _diag(np.asarray(p.omega2), n),
        p,
        Y,
        np.zeros((*batch, 2)),
        s1,
        np.zeros((*batch, n)),
        rope_stiffness=formulation == "consistent",
    )


def lifting(p: CraneParameters, formulation: Formulation, lift_off_time: float) -> LinearPhase:
    """Beam, carriages, ropes and free payload (eq. 27-28).

    consistent: continuous time (tau = t - t1), rope stretch reached at t1 carried over,
    payload weight acting. paper: time restarted (tau = t - t1 with zero stretch offset)
    and no gravity, as printed.
    """
    n = p.n_modes
    Y = np.asarray(p.rope_modes)
    batch = Y.shape[:-2]
    S = np.concatenate([Y, -p.payload_arms], axis=-1)
    M, J = (np.broadcast_to(np.asarray(v, float), batch)[..., None] for v in (p.M, p.J))
    mass = np.concatenate([np.ones((*batch, n)), M, J], axis=-1)
    base = _diag(np.asarray(p.omega2), n + 2)
    v0 = np.asarray(p.V0, float)[..., None] * np.ones(2)
    gravity = np.zeros((*batch, n + 2))
    if formulation == "consistent":
        s0 = v0 * np.asarray(lift_off_time, float)[..., None]
        gravity[..., n] = -np.asarray(p.M) * np.asarray(p.Omega2)
    else:
        s0 = np.zeros((*batch, 2))
    return _assemble(mass, base, p, S, s0, v0, gravity)


def weight_balance(
    phase: LinearPhase, p: CraneParameters
) -> tuple[NDArray, float | NDArray, float | NDArray]:
    """Eq. 22 as ``c . z + d0 + d1 tau`` (zero at lift-off): sum K_i s_i - M Omega^2."""
    K = np.asarray(p.K)
    c = np.einsum("...i,...ij->...j", K, phase.stretch_matrix)
    d0 = np.sum(K * phase.stretch0, -1) - np.asarray(p.M) * np.asarray(p.Omega2)
    d1 = np.sum(K * phase.stretch1, -1)
    if K.ndim == 1:
        return c, float(d0), float(d1)
    return c, d0, d1
