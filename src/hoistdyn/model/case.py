"""Case files: the dimensional input of one crane analysis, validated by pydantic.

A case is read from TOML (SI units). Unknown keys, missing values, non-physical
numbers and geometry that does not fit raise :class:`CaseError`, whose message
names the field and what is allowed.
"""

from __future__ import annotations

import math
import tomllib
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import AliasChoices, BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, model_validator

from .duty import Fatigue

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False, strict=True)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False, strict=True)]
Angle = Annotated[float, Field(ge=0, lt=90, allow_inf_nan=False, strict=True)]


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

    @property
    def section_modulus(self) -> float:
        """W = I / (h/2 + max(h3, h4)/2) [m^3]: eq. 29 puts the flanges' centres at +-h/2."""
        return self.second_moment / (self.h / 2 + max(self.h3, self.h4) / 2)


class Beam(_Strict):
    span: Positive
    mass: Positive
    elastic_modulus: Positive
    second_moment: Positive | None = None
    section: BoxSection | None = None
    #: elastic section modulus W = I / e [m^3] for the bending stress; a [beam.section] gives its own
    section_modulus: Positive | None = None
    #: modal damping ratio of every mode of the mass-loaded girder (steel: 0.01-0.04)
    damping_ratio: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False, strict=True)] = 0.0

    @model_validator(mode="after")
    def _one_inertia(self) -> Beam:
        if (self.second_moment is None) == (self.section is None):
            raise ValueError("give exactly one of beam.second_moment or [beam.section] (eq. 29)")
        if self.section is not None and self.section_modulus is not None:
            raise ValueError(
                "give beam.section_modulus only with beam.second_moment: [beam.section] sets its own "
                "(I over the distance of the outer flange face, h/2 + max(h3, h4)/2)"
            )
        return self

    @property
    def elastic_section_modulus(self) -> float | None:
        """W [m^3] for sigma = M / W: beam.section_modulus, or the box section's; None if neither."""
        return self.section.section_modulus if self.section is not None else self.section_modulus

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
    #: N s/m, acts while the rope is taut
    damping: NonNegative = 0.0
    #: m of rope to take up before the rope carries load (0: just taut at t = 0)
    slack: NonNegative = 0.0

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


class Release(_Strict):
    """Part of the payload let go in the air (grab or magnet; EN 13001-2 4.2.2.3, the phi3 event)."""

    #: kg let go; the rest keeps its centre, and its rotary inertia in proportion to its mass
    mass: Positive
    #: s after lift-off
    at: NonNegative


class Payload(_Strict):
    mass: Positive
    rotary_inertia: Positive
    centre: Positive
    release: Release | None = None

    @model_validator(mode="after")
    def _release_fits(self) -> Payload:
        if self.release is not None and not self.release.mass < self.mass:
            raise ValueError(
                f"payload.release.mass = {self.release.mass:g} kg must be below "
                f"payload.mass = {self.mass:g} kg"
            )
        return self


class Hoist(_Strict):
    """Hoist drive (LIFT-OFF-PHYSICS, "Hoist drive"): ``speed`` is the rated (target) speed."""

    speed: Positive
    #: m/s^2 of every speed change; absent: full speed from t = 0 (the paper)
    acceleration: Positive | None = None
    #: m/s; the drive creeps at this speed first (hoist drive classes HD2/HD3 of EN 13001-2)
    creep_speed: Positive | None = None
    #: "until-lift-off" (HD3, the default with creep_speed) or the end of the creep in s (HD2)
    creep: Literal["until-lift-off"] | Positive | None = None

    @model_validator(mode="after")
    def _creep(self) -> Hoist:
        if self.creep is not None and self.creep_speed is None:
            raise ValueError("hoist.creep needs hoist.creep_speed (the speed of the creep, m/s)")
        if self.creep_speed is not None and not self.creep_speed < self.speed:
            raise ValueError(
                f"hoist.creep_speed = {self.creep_speed:g} m/s must be below hoist.speed = {self.speed:g} m/s"
            )
        return self

    @property
    def creep_end(self) -> float | str | None:
        """End of the creep: a time [s], "lift-off", or None without creep."""
        if self.creep_speed is None:
            return None
        return "lift-off" if self.creep in (None, "until-lift-off") else float(self.creep)


class Ground(_Strict):
    """How the payload stands on the ground (LIFT-OFF-PHYSICS, "Ground").

    ``release``: held at both suspension points until F1 + F2 = m g, then free (the paper).
    ``supports``: standing on two points of its underside at x = supports[0] < centre < supports[1];
    rigid, or compliant (compression-only spring-dashpots) when ``stiffness`` is given.
    """

    model: Literal["release", "supports"] = "release"
    supports: (
        tuple[
            Annotated[float, Field(allow_inf_nan=False, strict=True)],
            Annotated[float, Field(allow_inf_nan=False, strict=True)],
        ]
        | None
    ) = None
    stiffness: Positive | None = None
    damping: NonNegative | None = None
    restitution: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False, strict=True)] | None = None

    @model_validator(mode="after")
    def _consistent(self) -> Ground:
        if self.model == "release":
            given = [
                k for k in ("supports", "stiffness", "damping", "restitution") if getattr(self, k) is not None
            ]
            if given:
                raise ValueError(
                    f'ground.{given[0]} needs ground.model = "supports" (the release model holds the '
                    "payload at its suspension points)"
                )
            return self
        if self.supports is None:
            raise ValueError('ground.model = "supports" needs ground.supports = [x_a, x_b] (m)')
        if not self.supports[0] < self.supports[1]:
            raise ValueError(
                f"ground.supports = [{self.supports[0]:g}, {self.supports[1]:g}] must be in increasing order"
            )
        if self.damping is not None and self.stiffness is None:
            raise ValueError("ground.damping needs ground.stiffness (a rigid ground has no dashpot)")
        if self.restitution is not None and self.stiffness is not None:
            raise ValueError(
                "ground.restitution applies to a rigid ground only; leave it out with ground.stiffness"
            )
        return self

    @property
    def kind(self) -> str:
        """ "release", "rigid" or "compliant"."""
        if self.model == "release":
            return "release"
        return "rigid" if self.stiffness is None else "compliant"


class Analysis(_Strict):
    formulation: Literal["consistent", "paper"] = "consistent"
    #: "tension-only" wire ropes (default) or "linear" springs that may push (the paper's)
    ropes: Literal["tension-only", "linear"] | None = None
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
        if self.formulation == "paper" and self.ropes == "tension-only":
            raise ValueError(
                'analysis.ropes = "tension-only" needs formulation = "consistent": the paper\'s printed '
                "lifting equations (eq. 27-28) start with the ropes in compression"
            )
        return self

    @property
    def tension_only(self) -> bool:
        """Ropes that cannot push: the default of the consistent formulation."""
        if self.ropes is None:
            return self.formulation == "consistent"
        return self.ropes == "tension-only"


StrictFloat = Annotated[float, Field(strict=True)]
Distribution = tuple[Literal["uniform", "normal"], StrictFloat, StrictFloat]


class Design(_Strict):
    """``[design]``: dynamic factors for the hoist drive classes of EN 13001-2 (``hoistdyn design``)."""

    #: HD1..HD5; absent: every class is simulated and tabled, none is checked
    drive_class: Literal["HD1", "HD2", "HD3", "HD4", "HD5"] | None = None
    #: the class the designer assumes; absent: the table shows all four and the class reached
    hoisting_class: Literal["HC1", "HC2", "HC3", "HC4"] | None = None
    #: v_h,max (m/s); absent: hoist.speed
    rated_speed: Positive | None = None
    #: v_h,cs (m/s) of HD2/HD3; absent: hoist.creep_speed, else a tenth of the rated speed
    creep_speed: Positive | None = None
    #: m/s^2 of the drive; absent: hoist.acceleration (absent too: every speed step is a jump)
    acceleration: Positive | None = None
    #: HD2: how long the operator creeps (s); absent: until the load has left the ground
    creep_time: Positive | None = None
    #: parameter path -> ["uniform", low, high] or ["normal", mean, std]: a Monte Carlo envelope
    uncertain: dict[str, Distribution] = {}
    samples: Annotated[int, Field(ge=1, le=1_000_000)] = 2000
    #: the percentile of the Monte Carlo sample taken as the design value
    percentile: Annotated[float, Field(gt=0, le=100, allow_inf_nan=False, strict=True)] = 95.0
    seed: Annotated[int, Field(ge=0)] = 0
    #: part of the payload let go after lift-off, for phi3 (EN 13001-2 4.2.2.3)
    release: Release | None = None
    #: beta3 of EN 13001-2 4.2.2.3: "slow" (0.5, grabs, slow-release devices) or "rapid" (1.0)
    release_rate: Literal["slow", "rapid"] = "rapid"

    @model_validator(mode="after")
    def _consistent(self) -> Design:
        if self.uncertain and self.drive_class is None:
            raise ValueError("design.uncertain needs design.drive_class (the class whose envelope is wanted)")
        for path, (dist, a, b) in self.uncertain.items():
            if not (math.isfinite(a) and math.isfinite(b)):
                raise ValueError(f"design.uncertain['{path}']: the two numbers must be finite")
            if dist == "uniform" and not a < b:
                raise ValueError(f"design.uncertain['{path}']: uniform needs low < high (got {a:g}, {b:g})")
            if dist == "normal" and not b > 0:
                raise ValueError(f"design.uncertain['{path}']: normal needs a std > 0 (got {b:g})")
        return self


class Case(_Strict):
    """One crane analysis. ``carriage`` lists lumped masses; exactly two carry the payload's ropes."""

    name: str = "case"
    beam: Beam
    carriage: Annotated[list[Carriage], Field(min_length=2)]
    payload: Payload
    hoist: Hoist
    ground: Ground = Ground()
    analysis: Analysis = Analysis()
    design: Design | None = None
    fatigue: Fatigue | None = None
    #: (where the case was read from, SHA-256 of that text); None when built in code
    _origin: tuple[str, str] | None = PrivateAttr(default=None)

    def __eq__(self, other: object) -> bool:  # equal content, wherever it was read from
        return isinstance(other, Case) and self.model_dump() == other.model_dump()

    def __hash__(self) -> int:
        return hash(self.model_dump_json())

    @property
    def origin(self) -> tuple[str, str] | None:
        """(source, SHA-256 of its text) of a case read from TOML; None otherwise (e.g. after replace)."""
        return self._origin

    @model_validator(mode="after")
    def _geometry(self) -> Case:
        span = self.beam.span
        for i, c in enumerate(self.carriage):
            _inside_span(f"carriage[{i}].position", c.position, span)
        xs = sorted(c.position for c in self.carriage)
        for a, b in zip(xs, xs[1:]):
            if b - a <= 1e-7 + 1e-12 * span:  # below 0.1 um (or 1e-12 of the span) they are one
                raise ValueError(f"two carriages at the same position {a:.6g} m (closer than 0.1 um)")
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
        if self.ground.supports is not None:
            xa, xb = self.ground.supports
            if not 0 < xa < self.payload.centre < xb < span:
                raise ValueError(
                    f"ground.supports = [{xa:g}, {xb:g}] m must lie inside the span (0, {span:g}) and on "
                    f"either side of payload.centre = {self.payload.centre:g} m"
                )
        self._physics_fits_formulation()
        self._design_fits()
        self._fatigue_fits()
        rel = self.payload.release
        if rel is not None and not rel.at < self.analysis.duration:
            raise ValueError(
                f"payload.release.at = {rel.at:g} s must fall within analysis.duration = "
                f"{self.analysis.duration:g} s after lift-off"
            )
        for i in roped:
            if self.carriage[i].rope.slack > 0 and not self.analysis.tension_only:
                raise ValueError(
                    f"carriage[{i}].rope.slack = {self.carriage[i].rope.slack:g} m needs tension-only ropes "
                    '(analysis.ropes = "linear" would push the payload at t = 0)'
                )
        return self

    def _design_fits(self) -> None:
        d = self.design
        if d is None:
            return
        rated = d.rated_speed or self.hoist.speed
        creep = d.creep_speed or self.hoist.creep_speed
        if creep is not None and not creep < rated:
            raise ValueError(
                f"design.creep_speed = {creep:g} m/s must be below the rated speed {rated:g} m/s "
                "(design.rated_speed, or hoist.speed)"
            )
        if d.creep_time is not None and d.drive_class not in (None, "HD2"):
            raise ValueError(f"design.creep_time applies to HD2 (the operator's creep), not {d.drive_class}")
        if d.release is not None:
            if not d.release.mass < self.payload.mass:
                raise ValueError(
                    f"design.release.mass = {d.release.mass:g} kg must be below "
                    f"payload.mass = {self.payload.mass:g} kg"
                )
            if not d.release.at < self.analysis.duration:
                raise ValueError(
                    f"design.release.at = {d.release.at:g} s must fall within analysis.duration = "
                    f"{self.analysis.duration:g} s after lift-off"
                )
        if self.analysis.formulation == "paper":
            raise ValueError(
                'design: the design study runs the lift-off physics; use formulation = "consistent"'
            )

    def _fatigue_fits(self) -> None:
        f = self.fatigue
        if f is None:
            return
        span = self.beam.span
        for i, d in enumerate(f.detail):
            _inside_span(f"fatigue.detail[{i}].position", d.position, span)
            if d.section_modulus is None and self.beam.elastic_section_modulus is None:
                raise ValueError(
                    f"fatigue.detail[{i}] ({d.name!r}) needs its section_modulus (m^3), or the beam's "
                    "(beam.section_modulus or [beam.section])"
                )
        left, right = (self.carriage[i].position for i in self.roped_carriages)
        for i, e in enumerate(f.spectrum):
            if e.centre is not None and not left < e.centre < right:
                raise ValueError(
                    f"fatigue.spectrum[{i}].centre = {e.centre:g} m must lie strictly between the roped "
                    f"carriages at {left:g} m and {right:g} m"
                )
        if self.analysis.formulation == "paper":
            raise ValueError(
                'fatigue: the fatigue study runs the lift-off physics; use formulation = "consistent"'
            )

    def _physics_fits_formulation(self) -> None:
        """The paper formulation is the printed eq. 21, 27-28: none of the lift-off physics applies."""
        if self.analysis.formulation != "paper":
            return
        new = []
        if self.beam.damping_ratio > 0:
            new.append("beam.damping_ratio")
        for i, c in enumerate(self.carriage):
            if c.rope is not None and c.rope.damping > 0:
                new.append(f"carriage[{i}].rope.damping")
            if c.rope is not None and c.rope.slack > 0:
                new.append(f"carriage[{i}].rope.slack")
        if self.ground.model != "release":
            new.append("ground.model")
        if self.payload.release is not None:
            new.append("payload.release")
        for k in ("acceleration", "creep_speed"):
            if getattr(self.hoist, k) is not None:
                new.append(f"hoist.{k}")
        if new:
            raise ValueError(
                f"{new[0]}: the paper formulation is the printed eq. 21 and 27-28 (rigid release, "
                'linear undamped ropes, full speed from t = 0); use formulation = "consistent" for the '
                "lift-off physics"
            )

    @cached_property
    def roped_carriages(self) -> tuple[int, ...]:
        """Indices of the carriages with a rope, left one first."""
        idx = [i for i, c in enumerate(self.carriage) if c.rope is not None]
        return tuple(sorted(idx, key=lambda i: self.carriage[i].position))

    @cached_property
    def arms(self) -> tuple[float, float]:
        """(l1, l2): horizontal distances of the payload centre from the left and right rope [m]."""
        left, right = (self.carriage[i].position for i in self.roped_carriages)
        return self.payload.centre - left, right - self.payload.centre

    def replace(self, **changes: Any) -> Case:
        """A validated copy with top-level sections changed; a dict is merged into its table.

        ``case.replace(beam={"span": 30})`` keeps the other beam keys; a list (``carriage``) or a
        number replaces the value.
        """
        data = self.model_dump(exclude_none=True)
        for key, value in changes.items():
            if isinstance(value, dict) and isinstance(data.get(key), dict):
                data[key] = _merged(data[key], value)
            else:
                data[key] = value
        return case_from_dict(data)


def _inside_span(key: str, x: float, span: float) -> None:
    if not 0 < x < span:
        raise ValueError(f"{key} = {x:g} m must lie strictly inside the span (0, {span:g})")


def _merged(old: dict, new: dict) -> dict:
    out = dict(old)
    for k, v in new.items():
        out[k] = _merged(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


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
    return [_key(name, f) for name, f in model.model_fields.items()]


def _key(name: str, field) -> str:
    """The key a case file uses for a field (its first validation alias, e.g. fatigue.class)."""
    alias = field.validation_alias
    return alias.choices[0] if isinstance(alias, AliasChoices) else name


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
    except UnicodeDecodeError as exc:
        raise CaseError(
            f"{path}: not a text file (byte {exc.start} is not UTF-8); a case file is TOML text, "
            "e.g. from `hoistdyn case paper-on-ground`"
        ) from None
    return loads_case(text, source=str(path))


def loads_case(text: str, source: str = "<string>") -> Case:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"{source}: not valid TOML: {exc}") from None
    case = case_from_dict(data)
    import hashlib

    case._origin = (source, hashlib.sha256(text.encode()).hexdigest())
    return case


#: the case files that ship with hoistdyn (``hoistdyn case NAME``)
BUILTIN_CASES = ("paper", "paper-on-ground", "paper-fatigue")


def builtin_case_text(name: str) -> str:
    """A built-in case file as TOML text."""
    if name not in BUILTIN_CASES:
        raise CaseError(f"no built-in case {name!r}; the built-in cases are {', '.join(BUILTIN_CASES)}")
    return resources.files("hoistdyn.model.cases").joinpath(f"{name}.toml").read_text(encoding="utf-8")


def builtin_case(name: str) -> Case:
    """A built-in case: "paper" (Section 6), "paper-on-ground" (the same crane, load on two supports)
    or "paper-fatigue" (that crane damped, with a duty for `hoistdyn fatigue`)."""
    return loads_case(builtin_case_text(name), source=f"built-in case {name}")


def paper_case_text() -> str:
    """The built-in paper case as TOML text (``hoistdyn case paper``)."""
    return builtin_case_text("paper")


def paper_case() -> Case:
    """The paper's numerical example (Section 6), the canonical reference case."""
    return builtin_case("paper")
