"""The one naming scheme of the reported peaks, used by the CLI, the report, the plots and the warnings.

Carriages are numbered 1, 2, ... in case order (their peaks D1, D2, ...), ropes 1 and 2 left to right
(by position), the girder's largest deflection is D_girder (the paper's D3, which it only is with two
carriages) and its largest bending moment M_max.
"""

from __future__ import annotations

GIRDER = "D_girder"
MOMENT = "M_max"


def carriage(i: int, position: float | None = None) -> str:
    """ "carriage 2 (x = 5.7 m)" for the 0-based index ``i``."""
    where = f" (x = {position:.4g} m)" if position is not None else ""
    return f"carriage {i + 1}{where}"


def carriage_peak(i: int) -> str:
    """D1, D2, ...: the largest |displacement| of carriage i + 1."""
    return f"D{i + 1}"


def rope(i: int) -> str:
    """ "rope 1 (left)" for the ropes in the model's order, left to right."""
    return f"rope {i + 1} ({('left', 'right')[i]})"
