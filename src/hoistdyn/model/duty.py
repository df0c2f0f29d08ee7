"""``[fatigue]``: the crane's duty over its design life and the girder details whose fatigue is proved.

The duty is a number of lifts (or a class U of EN 13001-1 / ISO 4301-1) shared among lift types (a
payload mass, optionally its centre, speed or drive class). SI units as every other key: the detail
category Δσ_c is in Pa. The fatigue study is :mod:`hoistdyn.studies.fatigue`; its formulas
:mod:`hoistdyn.studies.fatigue_codes`; the definitions FATIGUE.md (docs/fatigue.md).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AliasChoices, BaseModel, ConfigDict, Field, model_validator

_Positive = Annotated[float, Field(gt=0, allow_inf_nan=False, strict=True)]

#: EN 13001-1:2015 Table 2 (ISO 4301-1:2016 Table 1): class U -> upper bound of the total number of
#: working cycles (lifts) over the design life. U9 has no upper bound: give ``lifts`` for it.
LIFT_CLASSES = {
    "U0": 1.6e4,
    "U1": 3.15e4,
    "U2": 6.3e4,
    "U3": 1.25e5,
    "U4": 2.5e5,
    "U5": 5.0e5,
    "U6": 1.0e6,
    "U7": 2.0e6,
    "U8": 4.0e6,
}
#: a spectrum's shares must sum to 1 within this
SHARE_TOLERANCE = 1e-6
#: EN 13001-3-1 Table 3, gamma_mf for a detail accessible for inspection, not fail-safe, whose
#: failure endangers persons, as widely quoted (the standard's text could not be checked)
DEFAULT_PARTIAL_FACTOR = 1.15


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, populate_by_name=True)


class LiftType(_Strict):
    """One entry of the spectrum: a kind of lift and its share of all lifts."""

    #: payload mass, kg; its rotary inertia scales with it (the same shape of load)
    mass: _Positive
    #: fraction of all lifts (the shares sum to 1)
    share: Annotated[float, Field(gt=0, le=1, allow_inf_nan=False, strict=True)]
    #: x of the payload's centre, m (absent: payload.centre)
    centre: _Positive | None = None
    #: rated hoisting speed, m/s (absent: hoist.speed)
    speed: _Positive | None = None
    #: EN 13001-2 hoist drive class whose profile the lift follows (absent: the case's [hoist])
    drive_class: Literal["HD1", "HD2", "HD3", "HD4", "HD5"] | None = None


class Detail(_Strict):
    """A constructional detail of the girder (EN 13001-3-1 Annex D / H) at one position."""

    name: str
    #: m from the left support
    position: _Positive
    #: Δσ_c, Pa: the characteristic fatigue strength at N_ref = 2e6 cycles (the detail category)
    category: _Positive
    #: m, the slope of the S-N curve: 3 (welded details, normal stress) or 5 (base material, shear)
    slope: Literal[3, 5] = 3
    #: W at the detail, m^3 (absent: the beam's section modulus)
    section_modulus: _Positive | None = None
    #: gamma_mf of EN 13001-3-1 Table 3 (absent: DEFAULT_PARTIAL_FACTOR, stated in the output)
    partial_factor: Annotated[float, Field(ge=1, le=2, allow_inf_nan=False, strict=True)] | None = None


class Fatigue(_Strict):
    """``[fatigue]``: lifts over the design life (or ``class``), the spectrum and the details."""

    lifts: _Positive | None = None
    lift_class: Literal["U0", "U1", "U2", "U3", "U4", "U5", "U6", "U7", "U8"] | None = Field(
        default=None, validation_alias=AliasChoices("class", "lift_class")
    )
    spectrum: Annotated[list[LiftType], Field(min_length=1, max_length=10_000)]
    detail: Annotated[list[Detail], Field(min_length=1, max_length=100)]

    @model_validator(mode="after")
    def _consistent(self) -> Fatigue:
        if (self.lifts is None) == (self.lift_class is None):
            raise ValueError(
                "give exactly one of fatigue.lifts (the number of lifts over the design life) or "
                f"fatigue.class (one of {', '.join(LIFT_CLASSES)}, EN 13001-1 / ISO 4301-1)"
            )
        total = sum(e.share for e in self.spectrum)
        if abs(total - 1.0) > SHARE_TOLERANCE:
            raise ValueError(
                f"fatigue.spectrum: the shares sum to {total:.6g}; they must sum to 1 "
                "(each share is the fraction of all lifts of that type)"
            )
        names = [d.name for d in self.detail]
        for n in names:
            if names.count(n) > 1:
                raise ValueError(f"fatigue.detail: the name {n!r} is used twice; give each detail its own")
        return self

    @property
    def total_lifts(self) -> float:
        """N over the design life: ``lifts``, or the upper bound of the class U."""
        return float(self.lifts) if self.lifts is not None else LIFT_CLASSES[self.lift_class]
