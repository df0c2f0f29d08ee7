"""The solved motion over both phases, in physical units and global time t (0 at the start of pre-tensing)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .case import Case
from .core.phases import CraneParameters, LinearPhase
from .modes import BeamModes


class PhaseSolution(Protocol):
    phase: LinearPhase
    duration: float

    def states(self, tau: ArrayLike) -> tuple[NDArray, NDArray]: ...


@dataclass(frozen=True)
class Trajectory:
    """Pre-tensing on [0, t1], lifting on [t1, t1 + duration]."""

    case: Case
    modes: BeamModes
    parameters: CraneParameters
    pretensing: PhaseSolution
    lifting: PhaseSolution
    lift_off_time: float

    @property
    def end_time(self) -> float:
        return self.lift_off_time + self.lifting.duration

    def _split(self, t: ArrayLike):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        lifting = t >= self.lift_off_time
        return t, lifting

    def generalized(self, t: ArrayLike) -> tuple[NDArray, NDArray]:
        """Non-dimensional (q, eta, theta) and rates, shape (nt, n + 2); payload zero while pre-tensing."""
        t, lifting = self._split(t)
        n = self.modes.n
        z = np.zeros((len(t), n + 2))
        v = np.zeros_like(z)
        pre = ~lifting
        if pre.any():
            zp, vp = self.pretensing.states(t[pre])
            z[pre, :n], v[pre, :n] = zp, vp
        if lifting.any():
            z[lifting], v[lifting] = self.lifting.states(t[lifting] - self.lift_off_time)
        return z, v

    def carriage_displacement(self, t: ArrayLike) -> tuple[NDArray, NDArray]:
        """Vertical displacement and velocity of each carriage (case order) [m, m/s]; up is positive."""
        z, v = self.generalized(t)
        n, lb = self.modes.n, self.case.beam.span
        return lb * z[:, :n] @ self.modes.at_carriages.T, lb * v[:, :n] @ self.modes.at_carriages.T

    def beam_deflection(self, x: ArrayLike, t: ArrayLike) -> NDArray:
        """y(x, t) = l_b Y(x / l_b)^T q(t) (eq. 15), shape (nt, nx) [m]."""
        z, _ = self.generalized(t)
        return self.case.beam.span * z[:, : self.modes.n] @ self.modes.shape(np.atleast_1d(x)).T

    def rope_forces(self, t: ArrayLike) -> NDArray:
        """Rope forces F_1, F_2 (left, right roped carriage) [N], tension positive, shape (nt, 2)."""
        t, lifting = self._split(t)
        k = np.array([self.case.carriage[i].rope.spring_rate for i in self.case.roped_carriages])
        s = np.empty((len(t), 2))
        for sel, sol, t0 in ((~lifting, self.pretensing, 0.0), (lifting, self.lifting, self.lift_off_time)):
            if sel.any():
                tau = t[sel] - t0
                s[sel] = sol.phase.stretch(sol.states(tau)[0], tau)
        return k * self.case.beam.span * s

    def payload_motion(self, t: ArrayLike) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """Payload rise y [m], its rate [m/s], rotation theta_c [rad] (clockwise, left end up), its rate."""
        z, v = self.generalized(t)
        n, lb = self.modes.n, self.case.beam.span
        return lb * z[:, n], lb * v[:, n], z[:, n + 1], v[:, n + 1]

    def search_step(self) -> float:
        """A time step fine enough to see every peak: 1/24 of the shortest period of either phase."""
        w = [getattr(s, "frequencies", None) for s in (self.pretensing, self.lifting)]
        wmax = max(
            (float(np.max(f)) for f in w if f is not None),
            default=float(self.modes.angular_frequencies[-1]),
        )
        return 2 * np.pi / wmax / 24
