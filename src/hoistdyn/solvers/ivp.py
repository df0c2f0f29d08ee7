"""A reference solver: the same phase equations integrated by scipy's ``solve_ivp`` (DOP853).

Not used by :func:`hoistdyn.simulate`; the tests and benchmarks use it as the independent
time integrator the closed form and RK4 are checked and timed against.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.integrate import solve_ivp

from ..core.phases import LinearPhase


class IVPPhaseSolution:
    """One phase by DOP853 with dense output, to ``t_end`` or to the first root of ``event``.

    ``event = (c, d0, d1)`` stops at the first upward crossing of ``c.z + d0 + d1 tau = 0``.
    """

    def __init__(
        self,
        phase: LinearPhase,
        z0: ArrayLike,
        v0: ArrayLike,
        t_end: float,
        rtol: float = 1e-8,
        atol: float | None = None,
        event: tuple[NDArray, float, float] | None = None,
    ):
        n = phase.ndof

        def rhs(t, y):
            return np.concatenate([y[n:], phase.acceleration(y[:n], t)])

        events = None
        if event is not None:
            c, d0, d1 = event

            def hit(t, y):
                return c @ y[:n] + d0 + d1 * t

            hit.terminal, hit.direction = True, 1
            events = hit
        sol = solve_ivp(
            rhs,
            (0.0, t_end),
            np.concatenate([np.asarray(z0, float), np.asarray(v0, float)]),
            method="DOP853",
            rtol=rtol,
            atol=rtol * 1e-6 if atol is None else atol,
            dense_output=True,
            events=events,
        )
        if event is not None and not len(sol.t_events[0]):
            raise RuntimeError("event not reached")
        self.phase, self._n, self._sol, self.nfev = phase, n, sol.sol, sol.nfev
        self.duration = float(sol.t_events[0][0]) if event is not None else float(t_end)

    def states(self, tau: ArrayLike) -> tuple[NDArray, NDArray]:
        y = self._sol(np.atleast_1d(np.asarray(tau, float))).T
        return y[:, : self._n], y[:, self._n :]
