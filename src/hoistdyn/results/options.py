"""Small option objects for :func:`hoistdyn.simulate` (defaults come from the case's [analysis])."""

from __future__ import annotations

from dataclasses import dataclass

from ..model.numbers import positive_number


@dataclass(frozen=True)
class Exact:
    """Closed-form modal solution of each phase; lift-off by a bracketed root (default)."""


@dataclass(frozen=True)
class RK4:
    """The paper's fixed-step fourth-order Runge-Kutta with step ``step`` [s]."""

    step: float = 5.0e-4

    def __post_init__(self):
        positive_number("RK4.step", self.step)


@dataclass(frozen=True)
class OutputGrid:
    """Time step [s] of the sampled results (``to_xarray``); maxima are found independently of it."""

    step: float = 5.0e-4

    def __post_init__(self):
        positive_number("OutputGrid.step", self.step)


Solver = Exact | RK4
