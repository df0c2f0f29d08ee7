"""Case files: the dimensional input of one crane analysis, validated by pydantic.

A case is read from TOML (SI units). Unknown keys, missing values, non-physical
numbers and geometry that does not fit raise :class:`CaseError`, whose message
names the field and what is allowed.
"""

from __future__ import annotations

import math
import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
Angle = Annotated[float, Field(ge=0, lt=90, allow_inf_nan=False)]


class CaseError(ValueError):
    """A case that cannot be analysed; ``str()`` is the message for the user."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)


class BoxSection(_Strict):
    """Box girder of Fig. 4; second moment of area by eq. 29 [m]."""

    h: Positive
    h1: Positive
    h2: Positive
    h3: Positive
    h4: Positive
    b: Positive

    @property
    def second_moment(self) -> float:
        """Eq. 29: I = [(h1 + h2) h^3 + (h3^3 + h4^3) b] / 12 + b (h3 + h4) (h / 2)^2."""
        return ((self.h1 + self.h2) * self.h**3 + (self.h3**3 + self.h4**3) * self.b) / 12 + self.b * (
            self.h3 + self.h4
        ) * (self.h / 2) ** 2


class Beam(_Strict):
    span: Positive
    mass: Positive
    elastic_modulus: Positive
    second_moment: Positive | None = None
    section: BoxSection | None = None

    @model_validator(mode="after")
    def _one_inertia(self) -> Beam:
        if (self.second_moment is None) == (self.section is None):
            raise ValueError("give exactly one of beam.second_moment or [beam.section] (eq. 29)")
        return self

    @property
    def bending_stiffness(self) -> float:
        """EI [N m^2]."""
        inertia = self.second_moment if self.second_moment is not None else self.section.second_moment
        return self.elastic_modulus * inertia

    @property
    def mass_per_length(self) -> float:
        """rho A [kg/m]."""
        return self.mass / self.span


class Rope(_Strict):
    """A wire rope as a linear spring: ``stiffness`` or the construction data of eq. 31."""

    length: Positive
    stiffness: Positive | None = None
    diameter: Positive | None = None
    elastic_modulus: Positive | None = None
    wire_lay_angle: Angle | None = None
    strand_lay_angle: Angle | None = None
    #: kg/m; used only by the multibody model's segmented ropes (the analytical ropes are massless)
    mass_per_length: Positive | None = None

    @model_validator(mode="after")
    def _stiffness_or_construction(self) -> Rope:
        construction = (self.diameter, self.elastic_modulus, self.wire_lay_angle, self.strand_lay_angle)
        given = [v is not None for v in construction]
        if self.stiffness is not None and any(given):
            raise ValueError("give either rope.stiffness or the construction data of eq. 31, not both")
        if self.stiffness is None and not all(given):
            raise ValueError(
                "give rope.stiffness, or all of diameter, elastic_modulus, wire_lay_angle, "
                "strand_lay_angle (degrees) for eq. 31"
            )
        return self

    @property
    def spring_rate(self) -> float:
        """k [N/m]; eq. 31 k = pi D^2 E cos^4(a1) cos^4(a2) / (4 l_k) from construction data."""
        if self.stiffness is not None:
            return self.stiffness
        c1 = math.cos(math.radians(self.wire_lay_angle))
        c2 = math.cos(math.radians(self.strand_lay_angle))
        return math.pi * self.diameter**2 * self.elastic_modulus * c1**4 * c2**4 / (4 * self.length)


class Carriage(_Strict):
    position: Positive
    mass: Positive
    rope: Rope | None = None


class Payload(_Strict):
    mass: Positive
    rotary_inertia: Positive
    centre: Positive


class Hoist(_Strict):
    speed: Positive


class Analysis(_Strict):
    formulation: Literal["consistent", "paper"] = "consistent"
    modes: Annotated[int, Field(ge=1, le=50)] = 3
    solver: Literal["exact", "rk4"] = "exact"
    time_step: Positive = 5.0e-4
    duration: Positive = 3.0
    gravity: Positive = 9.81

    @model_validator(mode="after")
    def _step_fits(self) -> Analysis:
        if self.time_step >= self.duration:
            raise ValueError(
                f"analysis.time_step ({self.time_step:g} s) must be smaller than analysis.duration"
            )
        return self


class Case(_Strict):
    """One crane analysis. ``carriage`` lists lumped masses; exactly two carry the payload's ropes."""

    name: str = "case"
    beam: Beam
    carriage: Annotated[list[Carriage], Field(min_length=2)]
    payload: Payload
    hoist: Hoist
    analysis: Analysis = Analysis()

    @model_validator(mode="after")
    def _geometry(self) -> Case:
        span = self.beam.span
        for i, c in enumerate(self.carriage):
            if not 0 < c.position < span:
                raise ValueError(
                    f"carriage[{i}].position = {c.position:g} m must lie strictly inside "
                    f"the span (0, {span:g})"
                )
        xs = sorted(c.position for c in self.carriage)
        for a, b in zip(xs, xs[1:]):
            if b - a <= 1e-9 * span:
                raise ValueError(f"two carriages at the same position {a:g} m")
        roped = self.roped_carriages
        if len(roped) != 2:
            raise ValueError(
                f"the payload hangs from exactly two roped carriages; this case has {len(roped)} "
                "carriage(s) with a rope"
            )
        left, right = (self.carriage[i].position for i in roped)
        if not left < self.payload.centre < right:
            raise ValueError(
                f"payload.centre = {self.payload.centre:g} m must lie strictly between the roped "
                f"carriages at {left:g} m and {right:g} m"
            )
        return self

    @property
    def roped_carriages(self) -> tuple[int, ...]:
        """Indices of the carriages with a rope, left one first."""
        idx = [i for i, c in enumerate(self.carriage) if c.rope is not None]
        return tuple(sorted(idx, key=lambda i: self.carriage[i].position))

    @property
    def arms(self) -> tuple[float, float]:
        """(l1, l2): horizontal distances of the payload centre from the left and right rope [m]."""
        left, right = (self.carriage[i].position for i in self.roped_carriages)
        return self.payload.centre - left, right - self.payload.centre

    def replace(self, **changes: Any) -> Case:
        """A validated copy with top-level sections replaced (dicts are merged)."""
        data = self.model_dump(exclude_none=True)
        data.update(changes)
        return case_from_dict(data)


def _format_error(err: dict[str, Any], model: type[BaseModel]) -> str:
    loc = err["loc"]
    path = ""
    for part in loc:
        path += f"[{part}]" if isinstance(part, int) else (f".{part}" if path else str(part))
    kind = err["type"]
    if kind == "extra_forbidden":
        allowed = _allowed_keys(model, loc[:-1])
        return f"{path}: unknown key; allowed here: {', '.join(allowed)}"
    if kind == "missing":
        return f"{path}: required value is missing"
    given = err.get("input")
    msg = err["msg"].removeprefix("Value error, ")
    if kind in ("value_error", "assertion_error") or not path:
        return f"{path + ': ' if path else ''}{msg}"
    return f"{path}: {msg} (got {given!r})"


def _allowed_keys(model: type[BaseModel], loc: tuple) -> list[str]:
    for part in loc:
        if isinstance(part, int):
            continue
        ann = model.model_fields[part].annotation
        model = _model_in(ann)
    return list(model.model_fields)


def _model_in(ann: Any) -> type[BaseModel]:
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return ann
    for arg in getattr(ann, "__args__", ()):
        try:
            return _model_in(arg)
        except TypeError:
            continue
    raise TypeError(ann)


def case_from_dict(data: dict[str, Any]) -> Case:
    """Validate a case given as a dict (as parsed from TOML)."""
    try:
        return Case.model_validate(data)
    except ValidationError as exc:
        lines = [_format_error(e, Case) for e in exc.errors()]
        raise CaseError("invalid case:\n  " + "\n  ".join(lines)) from None


def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise CaseError(f"cannot read case file {path}: {exc.strerror}") from None
    return loads_case(text, source=str(path))


def loads_case(text: str, source: str = "<string>") -> Case:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{source}: not valid TOML: {exc}") from None
    return case_from_dict(data)


def paper_case_text() -> str:
    """The built-in paper case as TOML text (``hoistdyn case paper``)."""
    return resources.files("hoistdyn.cases").joinpath("paper.toml").read_text(encoding="utf-8")


def paper_case() -> Case:
    """The paper's numerical example (Section 6), the canonical reference case."""
    return loads_case(paper_case_text(), source="paper.toml")
