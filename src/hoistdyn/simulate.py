"""The one entry point: :func:`simulate` runs pre-tensing, lift-off and lifting for a case."""

from __future__ import annotations

import warnings
from functools import cached_property

import numpy as np

from .case import Case, CaseError
from .core.phases import CraneParameters, lifting, pretensing, weight_balance
from .metrics import summarize
from .modes import BeamModes, beam_modes
from .options import RK4, Exact, OutputGrid, Solver
from .solvers.exact import ExactPhaseSolution
from .solvers.rk4 import RK4PhaseSolution, UnstableStepError
from .trajectory import Trajectory


class AssumptionWarning(UserWarning):
    """A modelling assumption of the paper is violated (e.g. assumption 4, eq. 30)."""


def crane_parameters(case: Case, modes: BeamModes) -> CraneParameters:
    """The non-dimensional kernel data of eq. 2, 20 and 26 from a dimensional case."""
    b = case.beam
    rho_a = b.mass_per_length
    roped = case.roped_carriages
    l1, l2 = case.arms
    return CraneParameters(
        omega2=modes.angular_frequencies**2,
        rope_modes=modes.at_carriages[list(roped)],
        K=np.array([case.carriage[i].rope.spring_rate for i in roped]) / (rho_a * b.span),
        V0=case.hoist.speed / b.span,
        M=case.payload.mass / (rho_a * b.span),
        J=case.payload.rotary_inertia / (rho_a * b.span**3),
        arms=(l1 / b.span, l2 / b.span),
        Omega2=case.analysis.gravity / b.span,
    )


class SimulationResult:
    """Outcome of :func:`simulate`: ``summary`` (dict) and ``to_xarray()`` (labelled time histories)."""

    def __init__(self, trajectory: Trajectory, output: OutputGrid):
        self.trajectory = trajectory
        self.output = output

    @property
    def case(self) -> Case:
        return self.trajectory.case

    @property
    def modes(self) -> BeamModes:
        return self.trajectory.modes

    @property
    def lift_off_time(self) -> float:
        """t1, end of pre-tensing (eq. 22) [s]."""
        return self.trajectory.lift_off_time

    @cached_property
    def summary(self) -> dict:
        return summarize(self.trajectory)

    def to_xarray(self, positions: int = 81):
        from .dataset import to_dataset

        return to_dataset(self, positions)


def _solver_option(case: Case, solver: Solver | str | None) -> Solver:
    if solver is None:
        solver = case.analysis.solver
    if solver == "exact":
        return Exact()
    if solver == "rk4":
        return RK4(case.analysis.time_step)
    if isinstance(solver, Exact | RK4):
        return solver
    raise CaseError(f"solver must be 'exact', 'rk4', Exact() or RK4(step) (got {solver!r})")


def simulate(
    case: Case,
    *,
    solver: Solver | str | None = None,
    formulation: str | None = None,
    modes: int | None = None,
    output: OutputGrid | None = None,
) -> SimulationResult:
    """Pre-tensing from rest, lift-off at t1 (eq. 22), then ``case.analysis.duration`` of lifting.

    Options left as ``None`` come from the case's ``[analysis]`` table.
    """
    overrides = {k: v for k, v in (("formulation", formulation), ("modes", modes)) if v is not None}
    opt = _solver_option(case, solver)
    overrides["solver"] = "rk4" if isinstance(opt, RK4) else "exact"
    if isinstance(opt, RK4):
        overrides["time_step"] = opt.step
    if overrides:
        case = case.replace(analysis={**case.analysis.model_dump(), **overrides})
    a = case.analysis
    output = output or OutputGrid(a.time_step)
    bm = beam_modes(case)
    p = crane_parameters(case, bm)
    pre_phase = pretensing(p, a.formulation)
    event = weight_balance(pre_phase, p)
    z0 = np.zeros(p.n_modes)
    # a safe upper bound for t1: the payload weight carried by the ropes alone, stretched by a 10x margin
    t_max = 10 * (p.M * p.Omega2 / (p.K.sum() * p.V0)) + 1.0
    try:
        if isinstance(opt, Exact):
            pre = ExactPhaseSolution(pre_phase, z0, z0)
            t1 = pre.first_crossing(*event, tau_max=t_max)
            pre.duration = float(t1)  # the same closed form, now ending at lift-off
        else:
            pre = RK4PhaseSolution(pre_phase, z0, z0, opt.step, event=event)
            t1 = pre.duration
        zl, vl = pre.states(np.array([t1]))
        lift_phase = lifting(p, a.formulation, t1)
        zl0 = np.concatenate([zl[0], [0.0, 0.0]])
        vl0 = np.concatenate([vl[0], [0.0, 0.0]])
        if isinstance(opt, Exact):
            lift = ExactPhaseSolution(lift_phase, zl0, vl0, duration=a.duration)
        else:
            lift = RK4PhaseSolution(lift_phase, zl0, vl0, opt.step, duration=a.duration)
    except UnstableStepError as exc:
        raise CaseError(f"analysis.time_step: {exc}") from None
    traj = Trajectory(case, bm, p, pre, lift, float(t1))
    change = max(
        case.hoist.speed * traj.end_time / case.carriage[i].rope.length for i in case.roped_carriages
    )
    if change > 0.05:
        warnings.warn(
            f"rope length changes by {100 * change:.1f} % over the simulated {traj.end_time:.3g} s "
            "(v0 t / l_0, eq. 30); assumption 4 (constant rope stiffness) needs less than 5 %",
            AssumptionWarning,
            stacklevel=2,
        )
    return SimulationResult(traj, output)
