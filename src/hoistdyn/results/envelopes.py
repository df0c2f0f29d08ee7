"""The girder's envelopes along the span: the extremes over time of the deflection and bending moment at
every x, beside the static references (the payload hanging at rest, the self-weight).

The envelopes are those of the run's sampled instants (a search-step grid); the summary's peaks
(``max_beam_deflection``, ``total_max_bending_moment``) come from the guaranteed searches instead.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..model.statics import hanging_rope_forces, point_load_moment, self_weight_moment, static_deflection
from .trajectory import Trajectory


def span_points(case) -> np.ndarray:
    """x along the span for the envelopes: a fine grid with the carriages (where the kinks are)."""
    return np.union1d(np.linspace(0, case.beam.span, 201), [c.position for c in case.carriage])


def girder_envelopes(traj: Trajectory) -> xr.Dataset:
    """Envelopes and static references along the span (dimension ``x``), SI units.

    Variables: ``deflection_min/max`` [m, up +] and ``moment_min/max`` [N m, sagging +] over the
    run's instants; ``hanging_deflection`` (y_s of eq. 32) and ``hanging_moment`` of the payload at
    rest on its ropes, and ``self_weight_moment`` of the girder and carriages (closed forms).
    """
    case = traj.case
    x = span_points(case)
    t = np.linspace(0, traj.end_time, int(traj.end_time / traj.search_step()) + 1)
    w = traj.beam_deflection(x, t)
    M = traj.bending_moment(x, t)
    loads = hanging_rope_forces(case)
    pos = [case.carriage[i].position for i in case.roped_carriages]
    m = {"units": "m"}
    nm = {"units": "N m"}
    return xr.Dataset(
        {
            "deflection_min": ("x", w.min(axis=0), {**m, "long_name": "least girder deflection (up +)"}),
            "deflection_max": ("x", w.max(axis=0), {**m, "long_name": "largest girder deflection (up +)"}),
            "moment_min": ("x", M.min(axis=0), {**nm, "long_name": "least bending moment of the ropes"}),
            "moment_max": ("x", M.max(axis=0), {**nm, "long_name": "largest bending moment of the ropes"}),
            "hanging_deflection": (
                "x",
                np.array([static_deflection(case, xi, loads) for xi in x]),
                {**m, "long_name": "payload hanging at rest (y_s, eq. 32)"},
            ),
            "hanging_moment": (
                "x",
                point_load_moment(case.beam.span, pos, loads, x)[0],
                {**nm, "long_name": "payload hanging at rest"},
            ),
            "self_weight_moment": (
                "x",
                self_weight_moment(case)[0](x),
                {**nm, "long_name": "self-weight (girder, carriages)"},
            ),
        },
        coords={"x": ("x", x, {"units": "m", "long_name": "position along the span"})},
    )
