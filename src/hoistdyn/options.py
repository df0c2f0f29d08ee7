"""Small option objects for :func:`hoistdyn.simulate` (defaults come from the case's [analysis])."""

from __future__ import annotations

import math
from dataclasses import dataclass
from numbers import Integral, Real


def positive_number(name: str, value) -> float:
    """``value`` as a finite float > 0, or a ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value) or not value > 0:
        raise ValueError(f"{name} must be a finite number > 0 (got {value!r})")
    return float(value)


def count(name: str, value, low: int = 1, high: int = 50) -> int:
    """``value`` as an int in [low, high], or a ValueError naming ``name`` (3.0 passes, 2.7 does not)."""
    ok = not isinstance(value, bool) and (
        isinstance(value, Integral) or (isinstance(value, Real) and float(value).is_integer())
    )
    if not ok or not low <= int(value) <= high:
        raise ValueError(f"{name} must be a whole number in {low}..{high} (got {value!r})")
    return int(value)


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
