"""The baseline for the benchmarks: the same phase equations integrated by scipy's solve_ivp."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

import hoistdyn as hd
from hoistdyn.core.phases import lifting, pretensing, weight_balance
from hoistdyn.simulate import SimulationResult, crane_parameters
from hoistdyn.trajectory import Trajectory


class IVPPhaseSolution:
    """One phase by solve_ivp (dense output), optionally ending at the lift-off event."""

    def __init__(self, phase, z0, v0, t_end, rtol, event=None):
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
            np.concatenate([z0, v0]),
            method="DOP853",
            rtol=rtol,
            atol=rtol * 1e-6,
            dense_output=True,
            events=events,
        )
        self.phase, self.n, self.sol, self.nfev = phase, n, sol.sol, sol.nfev
        self.duration = float(sol.t_events[0][0]) if event is not None else float(t_end)

    def states(self, tau):
        y = self.sol(np.atleast_1d(np.asarray(tau, float))).T
        return y[:, : self.n], y[:, self.n :]


def simulate_ivp(case: hd.Case, rtol: float = 1e-8) -> SimulationResult:
    """simulate() with both phases integrated by DOP853 and lift-off as an event."""
    modes = hd.beam_modes(case)
    p = crane_parameters(case, modes)
    form = case.analysis.formulation
    pre_phase = pretensing(p, form)
    z = np.zeros(p.n_modes)
    pre = IVPPhaseSolution(pre_phase, z, z, 100.0, rtol, weight_balance(pre_phase, p))
    t1 = pre.duration
    q, qd = pre.states(t1)
    lift = IVPPhaseSolution(
        lifting(p, form, t1), np.r_[q[0], 0, 0], np.r_[qd[0], 0, 0], case.analysis.duration, rtol
    )
    return SimulationResult(Trajectory(case, modes, p, pre, lift, t1), hd.OutputGrid(case.analysis.time_step))
