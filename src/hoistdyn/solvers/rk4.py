"""The paper's fixed-step classical fourth-order Runge-Kutta (``solver = "rk4"``, Section 6.1).

Dense output between steps is the cubic Hermite interpolant of the step values,
whose error is of the same order as the method's.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicHermiteSpline
from scipy.optimize import brentq

from ..core.phases import LinearPhase

#: |omega h| up to which RK4 is stable for an undamped oscillator
RK4_STABILITY_LIMIT = 2.0 * np.sqrt(2.0)


class UnstableStepError(ValueError):
    """The step exceeds the RK4 stability limit for the highest frequency of a phase."""

    def __init__(self, step: float, max_step: float, omega_max: float):
        self.step, self.max_step, self.omega_max = step, max_step, omega_max
        super().__init__(
            f"time step {step:g} s is unstable for RK4: the highest frequency of the system is "
            f"{omega_max / (2 * np.pi):.4g} Hz, so the step must be below {max_step:.4g} s "
            f"(|omega h| <= 2 sqrt 2); for accuracy use {0.1 * max_step:.2g} s or less"
        )


def highest_frequency(phase: LinearPhase) -> float:
    """Largest angular frequency of ``phase`` [rad/s]."""
    r = 1.0 / np.sqrt(phase.mass)
    return float(np.sqrt(np.linalg.eigvalsh(r[:, None] * phase.stiffness * r[None, :])[-1]))


def check_step(phase: LinearPhase, step: float) -> float:
    """Raise :class:`UnstableStepError` if ``step`` is unstable; return the highest frequency."""
    omega = highest_frequency(phase)
    if omega * step > RK4_STABILITY_LIMIT:
        raise UnstableStepError(step, RK4_STABILITY_LIMIT / omega, omega)
    return omega


def _event_fraction(g_of_fraction) -> float:
    """Fraction of the step at which the event function crosses zero."""
    return brentq(g_of_fraction, 0.0, 1.0, xtol=1e-14, rtol=1e-15)


class RK4PhaseSolution:
    """RK4 from ``z0, v0`` with step ``h`` up to ``duration`` or to the first root of an event.

    ``event = (c, d0, d1)`` stops at the first ``c.z + d0 + d1 tau = 0``, located
    inside the step by a partial RK4 step (Brent on the step fraction).
    """

    def __init__(
        self,
        phase: LinearPhase,
        z0: ArrayLike,
        v0: ArrayLike,
        step: float,
        duration: float = np.inf,
        event: tuple[NDArray, float, float] | None = None,
    ):
        self.frequencies = np.array([check_step(phase, step)])
        self.phase = phase
        n = phase.ndof
        y = np.concatenate([np.asarray(z0, float), np.asarray(v0, float)])
        taus, ys = [0.0], [y]

        def rhs(tau, y):
            return np.concatenate([y[n:], phase.acceleration(y[:n], tau)])

        def step_from(tau, y, h):
            k1 = rhs(tau, y)
            k2 = rhs(tau + h / 2, y + h / 2 * k1)
            k3 = rhs(tau + h / 2, y + h / 2 * k2)
            k4 = rhs(tau + h, y + h * k3)
            return y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

        def g(y, tau):
            c, d0, d1 = event
            return c @ y[:n] + d0 + d1 * tau

        nmax = int(np.ceil(duration / step - 1e-9)) if np.isfinite(duration) else 10**7
        tau = 0.0
        for _ in range(nmax):
            h = min(step, duration - tau) if np.isfinite(duration) else step
            ynew = step_from(tau, y, h)
            if event is not None and g(ynew, tau + h) >= 0:
                frac = _event_fraction(lambda s, t0=tau, y0=y, h=h: g(step_from(t0, y0, s * h), t0 + s * h))
                tau, y = tau + frac * h, step_from(tau, y, frac * h)
                taus.append(tau)
                ys.append(y)
                break
            tau, y = tau + h, ynew
            taus.append(tau)
            ys.append(y)
        else:
            if event is not None:
                raise RuntimeError("event not reached")
        self.tau = np.array(taus)
        self.y = np.array(ys)
        self.duration = float(self.tau[-1])
        acc = phase.acceleration(self.y[:, :n], self.tau)
        self._z = CubicHermiteSpline(self.tau, self.y[:, :n], self.y[:, n:], axis=0)
        self._v = CubicHermiteSpline(self.tau, self.y[:, n:], acc, axis=0)

    def states(self, tau: ArrayLike) -> tuple[NDArray, NDArray]:
        tau = np.asarray(tau, dtype=float)
        return self._z(tau), self._v(tau)
