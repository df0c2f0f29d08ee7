"""Closed-form solution of one linear phase by modal decomposition (``solver = "exact"``).

``diag(m) z'' + K z = f0 + f1 tau`` has constant coefficients and a load linear in
time, so in the modes of ``(K, diag(m))`` every coordinate is
``p0 + p1 tau + A cos(W tau) + B sin(W tau)``: no time-stepping error at all.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import eigh
from scipy.optimize import brentq, minimize_scalar

from ..core.phases import LinearPhase


class ExactPhaseSolution:
    """Closed form of ``phase`` from ``z(0) = z0``, ``z'(0) = v0``, valid for 0 <= tau <= duration."""

    def __init__(self, phase: LinearPhase, z0: ArrayLike, v0: ArrayLike, duration: float = np.inf):
        self.phase = phase
        self.duration = float(duration)
        r = 1.0 / np.sqrt(phase.mass)
        w2, phi = eigh(r[:, None] * phase.stiffness * r[None, :])
        if w2[0] <= 0:
            raise ValueError("phase stiffness is not positive definite")
        self.frequencies = np.sqrt(w2)  # rad/s, of the coupled system in this phase
        self._to_z = r[:, None] * phi  # z = _to_z @ eta
        self._to_eta = phi.T * np.sqrt(phase.mass)[None, :]
        self._p0 = (phi.T @ (r * phase.load0)) / w2
        self._p1 = (phi.T @ (r * phase.load1)) / w2
        self._a = self._to_eta @ np.asarray(z0, float) - self._p0
        self._b = (self._to_eta @ np.asarray(v0, float) - self._p1) / self.frequencies

    def _modal(self, tau: NDArray) -> tuple[NDArray, NDArray]:
        wt = np.multiply.outer(tau, self.frequencies)
        c, s = np.cos(wt), np.sin(wt)
        eta = self._p0 + np.multiply.outer(tau, self._p1) + self._a * c + self._b * s
        etad = self._p1 + self.frequencies * (self._b * c - self._a * s)
        return eta, etad

    def states(self, tau: ArrayLike) -> tuple[NDArray, NDArray]:
        """Displacements and velocities, each of shape ``(*tau.shape, ndof)``."""
        eta, etad = self._modal(np.asarray(tau, dtype=float))
        return eta @ self._to_z.T, etad @ self._to_z.T

    def first_crossing(self, c: NDArray, d0: float, d1: float, tau_max: float) -> float:
        """First tau > 0 with ``c.z(tau) + d0 + d1 tau = 0``, starting from a negative value.

        Grid scan at 1/32 of the shortest period; an interval with both ends negative is searched
        too when the closed form's curvature bound (g <= chord + max|g''| h^2 / 8) says it could
        hold a root, so no crossing is missed.
        """
        e = self._to_z.T @ c
        curv = float(np.sum(np.abs(e) * self.frequencies**2 * np.hypot(self._a, self._b)))

        def g(tau):
            return self.states(tau)[0] @ c + d0 + d1 * np.asarray(tau)

        h = 2 * np.pi / self.frequencies[-1] / 32
        start = 0.0
        while start < tau_max:
            t = start + h * np.arange(513)
            v = g(t)
            for k in np.flatnonzero((v[1:] >= 0) | (np.maximum(v[:-1], v[1:]) + curv * h**2 / 8 >= 0)):
                lo, hi = t[k], t[k + 1]
                if v[k + 1] < 0:  # both ends negative: look for a hidden excursion above zero
                    res = minimize_scalar(
                        lambda x: -g(x), bounds=(lo, hi), method="bounded", options={"xatol": 1e-14}
                    )
                    if -res.fun < 0:
                        continue
                    hi = res.x
                return brentq(g, lo, hi, xtol=1e-15, rtol=1e-15)
            start = t[-1]
        raise RuntimeError(f"no crossing before tau = {tau_max}")
