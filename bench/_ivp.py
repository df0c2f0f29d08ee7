"""The baseline for the benchmarks: the same engine and regimes with every regime integrated by DOP853."""

from __future__ import annotations

import hoistdyn as hd
from hoistdyn.engine.ivp import IVPSolver
from hoistdyn.results.batch import solve_group
from hoistdyn.results.simulate import SimulationResult
from hoistdyn.results.trajectory import Trajectory


def simulate_ivp(case: hd.Case, rtol: float = 1e-8) -> SimulationResult:
    """simulate() with solve_ivp (DOP853, events located by solve_ivp) instead of the closed form."""
    run, modes = solve_group([case], IVPSolver(rtol=rtol))
    if run.errors[0]:
        raise hd.SimulationError(run.errors[0])
    return SimulationResult(Trajectory(case, modes, run, 0), hd.OutputGrid(case.analysis.time_step))
