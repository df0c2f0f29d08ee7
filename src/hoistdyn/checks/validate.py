"""The analytical model beside the independent Exudyn model (as the paper's Tables 4 and 6)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.case import Case
from ..results.simulate import SimulationResult, simulate
from .multibody import MultibodyOptions, MultibodyResult, simulate_multibody

#: summary keys compared, in the order of the paper's Tables 4-6
COMPARED = (
    "frequencies_hz",
    "lift_off_time",
    "support_lift_off_times",
    "carriage_displacement_at_lift_off",
    "carriage_velocity_at_lift_off",
    "max_carriage_displacement",
    "max_beam_deflection",
    "max_beam_deflection_position",
    "max_bending_moment",
    "max_bending_moment_position",
    "max_rope_force_sum",
    "phi1",
    "phi2",
    "payload_velocity_range",
    "payload_angle_range_deg",
    "payload_angle_mean_deg",
)


def relative_error_percent(analytical: dict, multibody: dict) -> dict:
    """100 |multibody - analytical| / |analytical| per key (element-wise for lists), as in Table 6."""
    out = {}
    for k in COMPARED:
        a, b = np.asarray(analytical[k], float), np.asarray(multibody[k], float)
        with np.errstate(divide="ignore", invalid="ignore"):
            err = 100 * np.abs(b - a) / np.abs(a)
        out[k] = err.tolist() if err.ndim else float(err)
    return out


@dataclass
class Validation:
    analytical: SimulationResult
    multibody: MultibodyResult

    @property
    def relative_error_percent(self) -> dict:
        return relative_error_percent(self.analytical.summary, self.multibody.summary)

    def to_dict(self) -> dict:
        return {
            "analytical": self.analytical.summary,
            "multibody": self.multibody.summary,
            "relative_error_percent": self.relative_error_percent,
        }


def validate(case: Case, options: MultibodyOptions | None = None, progress: bool = False) -> Validation:
    """Run both models on ``case`` (the analytical one with the case's own [analysis] settings)."""
    return Validation(simulate(case), simulate_multibody(case, options, progress=progress))
