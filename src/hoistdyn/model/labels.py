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


#: the SI unit of each case-file key (the last part of a path: beam.span, carriage[0].rope.stiffness)
UNITS = {
    "span": "m",
    "mass": "kg",
    "elastic_modulus": "Pa",
    "second_moment": "m⁴",
    "position": "m",
    "stiffness": "N/m",
    "length": "m",
    "diameter": "m",
    "rotary_inertia": "kg m²",
    "centre": "m",
    "speed": "m/s",
    "time_step": "s",
    "duration": "s",
    "gravity": "m/s²",
    "wire_lay_angle": "deg",
    "strand_lay_angle": "deg",
    "mass_per_length": "kg/m",
    "h": "m",
    "h1": "m",
    "h2": "m",
    "h3": "m",
    "h4": "m",
    "b": "m",
    "acceleration": "m/s²",
    "creep_speed": "m/s",
    "slack": "m",
    "damping": "N s/m",
    "supports": "m",
    "section_modulus": "m³",
    "release_time": "s",
    "creep_time": "s",
}


def path_label(path: str) -> str:
    """An axis label for a case path: the path and its unit, e.g. "hoist.speed (m/s)"."""
    key = path.split(".")[-1].split("[")[0]
    unit = UNITS.get(key)
    return f"{path} ({unit})" if unit else path
