"""The names of the measurable channels of a lift: the columns of ``histories.csv`` and of a
measured record (``hoistdyn calibrate``), with their SI units.

``rope_force_1``, ``rope_force_2`` (N, tension +, left and right rope), ``rope_force_sum`` (N),
``carriage_displacement_K`` (m, up +, carriage K in case order, 1-based), ``support_reaction_1``,
``support_reaction_2`` (N, payload supports a and b), ``beam_deflection@X`` (m, up +) and
``bending_moment@X`` (N m, sagging +, without the self-weight) at X m from the left support.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from .case import Case

#: the unit of each kind of channel (SI, as ``histories.csv`` and ``docs/results.md`` give them)
UNITS = {
    "rope_force": "N",
    "rope_force_sum": "N",
    "carriage_displacement": "m",
    "support_reaction": "N",
    "beam_deflection": "m",
    "bending_moment": "N m",
}

_INDEXED = re.compile(r"^(rope_force|carriage_displacement|support_reaction)_(\d+)$")
_AT = re.compile(r"^(beam_deflection|bending_moment)@(.+)$")


@dataclass(frozen=True)
class Channel:
    """One measurable time history: ``kind`` (a key of :data:`UNITS`), the 0-based ``index`` of the
    rope, carriage or support, or the girder ``position`` [m]."""

    name: str
    kind: str
    index: int | None = None
    position: float | None = None

    @property
    def unit(self) -> str:
        return UNITS[self.kind]


def allowed_channels(case: Case) -> list[str]:
    """The channel names a record of ``case`` may hold (X: any position on the girder, in m)."""
    n = len(case.carriage)
    return [
        "rope_force_1",
        "rope_force_2",
        "rope_force_sum",
        *(f"carriage_displacement_{k}" for k in range(1, n + 1)),
        "support_reaction_1",
        "support_reaction_2",
        "beam_deflection@X",
        "bending_moment@X",
    ]


def parse_channel(name: str, case: Case) -> Channel:
    """The channel ``name`` of ``case``; a ValueError naming it and the allowed names otherwise."""
    name = str(name).strip()
    if name == "rope_force_sum":
        return Channel(name, "rope_force_sum")
    counts = {"rope_force": 2, "carriage_displacement": len(case.carriage), "support_reaction": 2}
    m = _INDEXED.match(name)
    if m and 1 <= int(m.group(2)) <= counts[m.group(1)]:
        return Channel(name, m.group(1), index=int(m.group(2)) - 1)
    m = _AT.match(name)
    if m:
        try:
            x = float(m.group(2))
        except ValueError:
            x = float("nan")
        span = case.beam.span
        if not 0.0 <= x <= span:
            raise ValueError(
                f"channel '{name}': the position after '@' must be a number of metres in [0, {span:g}] "
                f"(the girder's span; got {m.group(2)!r})"
            )
        return Channel(name, m.group(1), position=x)
    raise ValueError(
        f"'{name}' is not a channel of this crane; allowed: {', '.join(allowed_channels(case))} "
        "(X in m from the left support; units in docs/results.md)"
    )
