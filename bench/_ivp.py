"""The baseline for the benchmarks: simulate() with both phases integrated by scipy's DOP853."""

from __future__ import annotations

import numpy as np

import hoistdyn as hd
from hoistdyn.core.phases import lifting, pretensing, weight_balance
from hoistdyn.simulate import SimulationResult, crane_parameters
from hoistdyn.solvers.ivp import IVPPhaseSolution
from hoistdyn.trajectory import Trajectory


def simulate_ivp(case: hd.Case, rtol: float = 1e-8) -> SimulationResult:
    """Both phases by DOP853 with lift-off as an event; same metrics as simulate()."""
    modes = hd.beam_modes(case)
    p = crane_parameters(case, modes)
    form = case.analysis.formulation
    pre_phase = pretensing(p, form)
    z = np.zeros(p.n_modes)
    pre = IVPPhaseSolution(pre_phase, z, z, 100.0, rtol, event=weight_balance(pre_phase, p))
    t1 = pre.duration
    q, qd = pre.states(t1)
    lift = IVPPhaseSolution(
        lifting(p, form, t1), np.r_[q[0], 0, 0], np.r_[qd[0], 0, 0], case.analysis.duration, rtol
    )
    return SimulationResult(Trajectory(case, modes, p, pre, lift, t1), hd.OutputGrid(case.analysis.time_step))
