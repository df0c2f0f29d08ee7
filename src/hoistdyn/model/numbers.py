"""Checks of plain-number arguments (a count, a positive number) that name the argument in the error."""

from __future__ import annotations

import math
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
