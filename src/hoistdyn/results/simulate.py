"""The one entry point: :func:`simulate` runs one case through the engine (a batch of one)."""

from __future__ import annotations

import warnings
from functools import cached_property

from ..model.case import Case, CaseError
from ..model.modes import BeamModes
from ..model.plausibility import DATASET_POSITIONS
from .metrics import column_row, summary_columns
from .options import RK4, Exact, OutputGrid, Solver
from .trajectory import Trajectory


class AssumptionWarning(UserWarning):
    """A modelling assumption of the paper is violated (e.g. assumption 4, eq. 30)."""


class SimulationError(RuntimeError):
    """The case is valid but cannot be carried to its end; the message says why."""


class SimulationResult:
    """Outcome of :func:`simulate`: ``summary`` (dict) and ``to_xarray()`` (labelled time histories)."""

    def __init__(self, trajectory: Trajectory, output: OutputGrid, warnings: list[str] | None = None):
        self.trajectory = trajectory
        self.output = output
        #: the messages of the warnings the run gave (plausibility, assumptions), in order
        self.warnings: list[str] = list(warnings or [])

    @property
    def case(self) -> Case:
        return self.trajectory.case

    @property
    def modes(self) -> BeamModes:
        return self.trajectory.modes

    @property
    def lift_off_time(self) -> float:
        """t1: the first time the ground carries no part of the payload [s]."""
        return self.trajectory.lift_off_time

    @cached_property
    def summary(self) -> dict:
        tr = self.trajectory
        cols = summary_columns(tr.run, [tr.case], tr.modes)
        a = tr.case.analysis
        return {"case": tr.case.name, "formulation": a.formulation, "solver": a.solver, **column_row(cols, 0)}

    @cached_property
    def girder_envelopes(self):
        """The girder's deflection and moment envelopes along the span beside the static references
        (:func:`hoistdyn.results.envelopes.girder_envelopes`), an :class:`xarray.Dataset`."""
        from .envelopes import girder_envelopes  # xarray loads here, not with `import hoistdyn`

        return girder_envelopes(self.trajectory)

    def to_xarray(self, positions: int = DATASET_POSITIONS):
        from .dataset import to_dataset

        return to_dataset(self.trajectory, self.output, positions)


def solver_for(case: Case):
    """The engine's solver for the case's [analysis] (closed form, or the paper's RK4)."""
    from ..engine.exact import ExactSolver
    from ..engine.rk4 import RK4Solver

    a = case.analysis
    return RK4Solver(a.time_step) if a.solver == "rk4" else ExactSolver()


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
    """Hoisting from rest, the lift-off, then ``case.analysis.duration`` of lifting.

    Options left as ``None`` come from the case's ``[analysis]`` table.
    """
    from ..engine.rk4 import UnstableStepError
    from ..model.numbers import count
    from .batch import solve_group

    if modes is not None:
        modes = count("simulate(modes)", modes)
    overrides = {k: v for k, v in (("formulation", formulation), ("modes", modes)) if v is not None}
    opt = _solver_option(case, solver)
    overrides["solver"] = "rk4" if isinstance(opt, RK4) else "exact"
    if isinstance(opt, RK4):
        overrides["time_step"] = opt.step
    if overrides:
        changed = case.replace(analysis=overrides)
        if changed.model_dump() == case.model_dump():  # the options restate the case: same provenance
            changed._origin = case.origin
        case = changed
    a = case.analysis
    output = output or OutputGrid(a.time_step)
    from ..model.plausibility import after_run, preflight, warn

    messages = preflight(case)
    warn(messages)
    try:
        run, bm = solve_group([case], solver_for(case))
    except UnstableStepError as exc:
        raise CaseError(f"analysis.time_step: {exc}") from None
    if run.errors[0] is not None:
        raise SimulationError(run.errors[0])
    traj = Trajectory(case, bm, run, 0)
    result = SimulationResult(traj, output)
    change = result.summary["rope_length_change"]
    if change > 0.05:
        message = (
            f"rope length changes by {100 * change:.4g} % over the simulated {traj.end_time:.4g} s "
            "(u / l_0, eq. 30); assumption 4 (constant rope stiffness) needs less than 5 %"
        )
        messages.append(message)
        warnings.warn(message, AssumptionWarning, stacklevel=2)
    after = after_run(result.summary, case)
    warn(after)
    result.warnings = messages + after
    return result
