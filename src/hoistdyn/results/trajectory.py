"""The solved motion of one case in physical units and global time t (0 at the start of hoisting).

A :class:`Trajectory` reads the engine's segments of one case: every quantity at any time is the
segment's closed form (or RK4 solution) evaluated there, so it costs nothing to sample finely.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..engine.loop import Run
from ..model.case import Case
from ..model.modes import BeamModes
from ..model.regimes import Regime, RegimeSystem


class Trajectory:
    """Hoisting from rest at t = 0, lift-off at ``lift_off_time``, lifting to ``end_time``."""

    def __init__(self, case: Case, modes: BeamModes, run: Run, index: int = 0):
        self.case, self.modes, self.run, self.index = case, modes, run, index
        self._segments = run.segments_of(index)
        self._t0 = np.array([s.t0[r] for s, r in self._segments])

    @property
    def lift_off_time(self) -> float:
        """t1: the first time no support (or hold) carries the payload [s]."""
        return float(self.run.lift_off_time[self.index])

    @property
    def end_time(self) -> float:
        return float(self.run.end_time[self.index])

    @property
    def model(self):
        return self.run.model[[self.index]]

    @cached_property
    def regimes(self) -> list[tuple[float, float, Regime]]:
        """(start, end, regime) of every segment, in time order."""
        return [(float(s.t0[r]), float(s.t0[r] + s.duration[r]), s.regime) for s, r in self._segments]

    def _pieces(self, t: ArrayLike):
        """(segment, row, mask, tau) for the times t that fall in each segment."""
        for j, sel, tau in self._piece_index(np.atleast_1d(np.asarray(t, dtype=float))):
            seg, row = self._segments[j]
            yield seg, row, sel, tau

    def read(self, t: ArrayLike, readout, order: int = 0) -> NDArray:
        """Values (nt, F) of ``readout(system) -> Functional`` at the times t (its ``order``-th time
        derivative; at a regime change, the one-sided value of the later regime)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        out = None
        for seg, row, sel, tau in self._pieces(t):
            fn = readout(seg.system).rows([row])
            v = seg.solution.subset([row]).family(fn).values(tau[None, :], order)[0].T
            if out is None:
                out = np.zeros((len(t), v.shape[1]))
            out[sel] = v
        return out

    def generalized(self, t: ArrayLike) -> tuple[NDArray, NDArray]:
        """Non-dimensional (q, eta, theta) and rates, shape (nt, n + 2); payload zero while held."""
        return self._states(t, 0), self._states(t, 1)

    def _states(self, t: ArrayLike, order: int) -> NDArray:
        """The ``order``-th time derivative of the non-dimensional (q, eta, theta), (nt, n + 2)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        z = np.zeros((len(t), self.modes.n + 2))
        for seg, row, sel, tau in self._pieces(t):
            z[sel] = seg.solution.subset([row]).states(tau[None, :], order)[0]
        return z

    def carriage_displacement(self, t: ArrayLike) -> tuple[NDArray, NDArray]:
        """Vertical displacement and velocity of each carriage (case order) [m, m/s]; up is positive."""
        z, v = self.generalized(t)
        n, lb = self.modes.n, self.case.beam.span
        return lb * z[:, :n] @ self.modes.at_carriages.T, lb * v[:, :n] @ self.modes.at_carriages.T

    def beam_deflection(self, x: ArrayLike, t: ArrayLike) -> NDArray:
        """y(x, t) = l_b Y(x / l_b)^T q(t) (eq. 15), shape (nt, nx) [m]."""
        z, _ = self.generalized(t)
        return self.case.beam.span * z[:, : self.modes.n] @ self.modes.shape(np.atleast_1d(x)).T

    def bending_moment(self, x: ArrayLike, t: ArrayLike, order: int = 0) -> NDArray:
        """M(x, t) of the ropes' loads [N m], sagging positive, shape (nt, nx); no self-weight.
        ``order``: its time derivative instead [N m / s^order].

        The modal moment EI y'' plus the static share of the modes left out (:mod:`hoistdyn.results.girder`).
        """
        return self.bending_moment_rates(x, t, (order,))[0]

    def bending_moment_rates(self, x: ArrayLike, t: ArrayLike, orders=(0,)) -> list[NDArray]:
        """:meth:`bending_moment` and its time derivatives of ``orders`` together, each (nt, nx)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        n = self.modes.n
        field = self._field_at(np.atleast_1d(np.asarray(x, float)))
        parts = [np.zeros((len(t), n + 2)) for _ in orders]
        for j, sel, tau in self._piece_index(t):
            sol, loads = self._moment_parts(j)
            for k, o in enumerate(orders):
                parts[k][sel, :n] = sol.states(tau[None, :], o)[0][:, :n]
                parts[k][sel, n:] = loads.values(tau[None, :], o)[0].T
        return [p @ field for p in parts]

    def _piece_index(self, t: NDArray):
        """(segment index, mask, tau) for the times t that fall in each segment."""
        k = np.clip(np.searchsorted(self._t0, t, side="right") - 1, 0, len(self._t0) - 1)
        for j in np.unique(k):
            seg, row = self._segments[j]
            sel = k == j
            yield j, sel, np.clip(t[sel] - seg.t0[row], 0.0, seg.duration[row])

    def _moment_parts(self, j: int):
        """Segment j's solution of this case and the closed form of its girder loads (cached: a
        fatigue count reads the moment many times)."""
        cache = self.__dict__.setdefault("_moment_cache", {})
        if j not in cache:
            seg, row = self._segments[j]
            sol = seg.solution.subset([row])
            cache[j] = (sol, sol.family(RegimeSystem.girder_load(seg.system).rows([row])))
        return cache[j]

    @cached_property
    def _moment_field(self):
        from .girder import moment_field

        return moment_field(self.modes, self.case, norms=False)[0]

    def _field_at(self, x: NDArray) -> NDArray:
        """Z(x)^T (n + 2, nx) of the moment field, cached per x (a fatigue count reads few x often)."""
        cache = self.__dict__.setdefault("_field_cache", {})
        key = x.tobytes()
        if key not in cache:
            if len(cache) > 64:
                cache.clear()
            cache[key] = self._moment_field(x)[0].T
        return cache[key]

    def rope_forces(self, t: ArrayLike) -> NDArray:
        """Rope forces F_1, F_2 (left, right roped carriage) [N], tension positive, 0 while slack."""
        f = self.read(t, RegimeSystem.rope_force)
        # tension-only: F = max(0, k s + c s'); below 0 only by roundoff at a slackening instant
        return np.maximum(f, 0.0) if self.run.model.tension_only else f

    def rope_stretch(self, t: ArrayLike) -> NDArray:
        """Rope stretch s_i [m] (negative: slack taken up by that much less)."""
        return self.read(t, RegimeSystem.rope_stretch)

    def support_reactions(self, t: ArrayLike) -> NDArray:
        """Ground reactions on supports a and b [N] (release model: the holding force, twice)."""
        return self.read(t, RegimeSystem.support_reaction)

    def payload_motion(self, t: ArrayLike) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """Payload rise y [m], its rate [m/s], rotation theta_c [rad] (clockwise, left end up), its rate."""
        z, v = self.generalized(t)
        n, lb = self.modes.n, self.case.beam.span
        return lb * z[:, n], lb * v[:, n], z[:, n + 1], v[:, n + 1]

    def hoist_speed(self, t: ArrayLike) -> NDArray:
        """du/dt [m/s]: the drive's speed (LIFT-OFF-PHYSICS, "Hoist drive")."""
        dr = self.run.drives[self.index]
        return dr.speed_at(np.atleast_1d(t), self.run.drive_switch[self.index]) * self.case.beam.span

    def search_step(self) -> float:
        """A time step fine enough to see every oscillation: 1/24 of the shortest period."""
        w = max(float(np.max(s.solution.subset([r]).frequencies)) for s, r in self._segments)
        w = max(w, float(self.modes.angular_frequencies[-1]))
        return 2 * np.pi / w / 24
