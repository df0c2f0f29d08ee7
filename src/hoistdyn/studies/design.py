"""The design check: phi2 (and phi3) by simulation for the hoist drive classes, beside the codes.

EN 13001-2 and ISO 8686-1 let the dynamic factors be found by calculation instead of their
formulas. :func:`design` runs that calculation on the one engine: each hoist drive class and load
combination becomes the drive profile the class describes (:func:`drive_profile`), every profile
of every class is solved as one batch, an uncertain case becomes a Monte Carlo sample (the same
engine through :func:`hoistdyn.studies.sweeps.sample`), and the results sit beside the codes' formulas
(:mod:`hoistdyn.studies.codes`).

Names: the paper's phi1 (eq. 32, dynamic over static girder deflection) is called the *deflection
amplification* here, never phi1: EN 13001-2's phi1 is the self-weight excitation factor.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.case import Case, CaseError, Design, case_from_dict
from ..model.statics import (
    hanging_rope_forces,
    point_load_deflection,
    self_weight_deflection,
    static_design_moment,
)
from . import codes

COMBINATIONS = ("A1/B1", "C1")
#: HD5 picks the load up "at v_h = 0": the model needs a speed, this fraction of the rated one
HD5_PICKUP = 0.01
#: without a creep speed anywhere, HD2/HD3 creep at this fraction of the rated speed
DEFAULT_CREEP = 0.1


@dataclass(frozen=True)
class DesignInputs:
    """The resolved ``[design]`` inputs, with what was assumed for those left out."""

    drive_class: str | None
    hoisting_class: str | None
    rated_speed: float
    creep_speed: float
    acceleration: float | None
    creep_time: float | None
    assumptions: tuple[str, ...]


def design_inputs(case: Case) -> DesignInputs:
    """``case.design`` (or its defaults) with every speed resolved."""
    d = case.design or Design()  # every key has a default
    notes = []
    rated = d.rated_speed or case.hoist.speed
    if d.rated_speed is None:
        notes.append(f"rated speed v_h,max = hoist.speed = {rated:.4g} m/s")
    creep = d.creep_speed or case.hoist.creep_speed
    if creep is None:
        creep = DEFAULT_CREEP * rated
        if d.drive_class in (None, "HD2", "HD3"):
            notes.append(f"no creep speed given: v_h,cs = {DEFAULT_CREEP:g} v_h,max = {creep:.4g} m/s")
    acc = d.acceleration or case.hoist.acceleration
    if acc is None:
        notes.append("no drive acceleration given: the drive starts at its speed (the paper's start)")
    notes.append(
        "after lift-off the drive keeps its speed: accelerating the hanging load is EN 13001-2's phi5 "
        "(4.2.3.1), which phi2 does not contain"
    )
    if d.drive_class in (None, "HD5"):
        notes.append(
            f"HD5 in A1/B1 (v_h = 0): the load is picked up creeping at {HD5_PICKUP:g} v_h,max = "
            f"{HD5_PICKUP * rated:.4g} m/s (a speed is needed to lift at all)"
        )
    if case.ground.model == "release":
        notes.append(
            'ground.model = "release" (the paper): the payload is let go with unbalanced rope forces, '
            'which adds to phi2 at any speed; a standing load needs ground.model = "supports"'
        )
    return DesignInputs(d.drive_class, d.hoisting_class, rated, creep, acc, d.creep_time, tuple(notes))


def drive_profile(inputs: DesignInputs, drive_class: str, combination: str) -> tuple[dict, str]:
    """The ``[hoist]`` table that ``drive_class`` describes in ``combination``, and its description.

    The drive keeps the speed at which it lifts off: accelerating the hanging load afterwards is
    EN 13001-2's phi5 (4.2.3.1), not phi2. Only HD2 with ``creep_time`` switches to the rated speed
    at a set time, which may come before lift-off (the operator's risk that HD2 carries).
    """
    v, vc, a = inputs.rated_speed, inputs.creep_speed, inputs.acceleration
    ramp = {} if a is None else {"acceleration": a}
    start = "ramps to {:.4g} m/s at " + f"{a:g} m/s²" if a is not None else "starts at {:.4g} m/s"
    if drive_class == "HD2" and combination == "A1/B1" and inputs.creep_time is not None:
        hoist = {"speed": v, **ramp, "creep_speed": vc, "creep": inputs.creep_time}
        text = f"creeps at {vc:.4g} m/s for {inputs.creep_time:g} s (operator), then " + start.format(v)
        return hoist, text
    rule = codes.CHARACTERISTIC_SPEED[drive_class][combination]
    if rule.of == "zero":  # HD5, A1/B1
        speed = HD5_PICKUP * v
        return {"speed": speed, **ramp}, start.format(speed) + " (automatic pick-up)"
    speed = rule.speed(v, vc)
    why = {
        ("HD2", "A1/B1"): " (operator's creep until lift-off)",
        ("HD3", "A1/B1"): " (creep until lift-off, by the control)",
        ("HD4", "A1/B1"): " (half the rated speed, stepless)",
    }.get((drive_class, combination), "")
    if combination == "C1" and drive_class != "HD1":
        why = " (C1: lift-off at the speed the class allows in exceptional use)"
    return {"speed": speed, **ramp}, start.format(speed) + why


#: why a load case has no peak over the whole drive profile
NO_PROFILE_WITHOUT_RAMP = (
    "no [hoist] acceleration: the change from the lift-off speed to the rated speed would be a jump "
    "(an infinite acceleration), which the model cannot size; give hoist.acceleration"
)


def whole_profile(inputs: DesignInputs, hoist: dict) -> tuple[dict | None, str]:
    """The ``[hoist]`` table of the whole drive profile of a load case: its lift-off speed held until
    lift-off, then the ramp to the rated speed (EN 13001-2 HD2/HD3: the creep, then full speed).
    Returns (None, why) where there is none: no acceleration given, or a profile already at the
    rated speed (then its phi2 is the whole profile's peak)."""
    v, a = inputs.rated_speed, inputs.acceleration
    lift = hoist.get("creep_speed", hoist["speed"]) if "creep" in hoist else hoist["speed"]
    if "creep" in hoist and not isinstance(hoist["creep"], str):  # HD2 with a creep time: as given
        return None, "the profile switches to the rated speed at the operator's time: phi2 is its peak"
    if lift >= v:
        return None, "the drive lifts off at the rated speed: phi2 is the peak of the whole profile"
    if a is None:
        return None, NO_PROFILE_WITHOUT_RAMP
    return {"speed": v, "acceleration": a, "creep_speed": lift, "creep": "until-lift-off"}, (
        f"{lift:.4g} m/s until lift-off, then ramps to {v:.4g} m/s at {a:g} m/s²"
    )


def profile_case(case: Case, hoist: dict, release: dict | None = None) -> Case:
    """``case`` with the drive ``hoist`` (and a payload release), without its ``[design]`` table."""
    data = case.model_dump(exclude_none=True)
    data.pop("design", None)
    data["hoist"] = hoist
    if release is not None:
        data["payload"] = {**data["payload"], "release": release}
    return case_from_dict(data)


@dataclass
class LoadCase:
    """One drive class in one load combination: the simulated factors beside EN 13001-2's."""

    drive_class: str
    combination: str
    characteristic_speed: float  # v_h [m/s]
    speed_rule: str  # "v_h,cs", "0.5 v_h,max", ...
    drive: str  # the profile in words
    summary: dict  # hoistdyn run --json of the profile
    en_phi2: dict[str, float]  # hoisting class -> EN 13001-2 phi2 at v_h
    reached_class: str
    monte_carlo: dict | None = None
    #: peak hoist load / (m g) over the whole drive profile (lift-off speed, then the ramp to the
    #: rated speed), and the profile in words or why there is no such value
    profile_phi2: float | None = None
    profile: str = ""

    @property
    def phi2(self) -> float:
        """The design value: the Monte Carlo percentile when there is a sample, else the single run."""
        return self.monte_carlo["design_value"] if self.monte_carlo else self.summary["phi2"]

    def to_dict(self) -> dict:
        keys = (
            "lift_off_time",
            "phi2",
            "phi1",
            "max_beam_deflection",
            "total_max_beam_deflection",
            "total_max_bending_moment",
            "max_bending_stress",
            "max_rope_force_sum",
            "max_rope_force",
            "slack_events",
            "landings",
        )
        sim = {("deflection_amplification" if k == "phi1" else k): self.summary[k] for k in keys}
        return {
            "drive_class": self.drive_class,
            "load_combination": self.combination,
            "characteristic_speed": self.characteristic_speed,
            "speed_rule": self.speed_rule,
            "drive": self.drive,
            "simulated": sim,
            "design_phi2": self.phi2,
            "en13001_phi2": self.en_phi2,
            "hoisting_class_reached": self.reached_class,
            "profile_phi2": self.profile_phi2,
            "profile": self.profile,
            "monte_carlo": None
            if self.monte_carlo is None
            else {k: v for k, v in self.monte_carlo.items() if k != "samples"},
        }


@dataclass
class DesignResult:
    """What ``hoistdyn design`` reports: load cases, checks, phi3, the other codes, assumptions."""

    case: Case
    inputs: DesignInputs
    load_cases: list[LoadCase]
    checks: list[dict]
    other_codes: dict[str, float]
    phi3: dict | None = None
    percentile: float = 95.0
    errors: list[str] = field(default_factory=list)

    def of_class(self, drive_class: str) -> list[LoadCase]:
        return [lc for lc in self.load_cases if lc.drive_class == drive_class]

    @property
    def profile_exceeds_class(self) -> list[LoadCase]:
        """The load cases whose lift-off stays within the assumed hoisting class's phi2 but whose
        whole drive profile does not: the acceleration after lift-off is EN 13001-2:2014's phi5
        (4.2.3.1), which must cover it."""
        hc = self.inputs.hoisting_class
        if hc is None:
            return []
        return [
            lc
            for lc in self.load_cases
            if lc.profile_phi2 is not None
            and lc.profile_phi2 > lc.en_phi2[hc]
            and lc.summary["phi2"] <= lc.en_phi2[hc]
        ]

    def to_dict(self) -> dict:
        return {
            "case": self.case.name,
            "drive_class": self.inputs.drive_class,
            "hoisting_class": self.inputs.hoisting_class,
            "rated_speed": self.inputs.rated_speed,
            "creep_speed": self.inputs.creep_speed,
            "acceleration": self.inputs.acceleration,
            "assumptions": list(self.inputs.assumptions),
            "load_cases": [lc.to_dict() for lc in self.load_cases],
            "checks": self.checks,
            "profile_exceeds_class": [
                f"{lc.drive_class} {lc.combination}" for lc in self.profile_exceeds_class
            ],
            "phi3": self.phi3,
            "other_codes_at_rated_speed": self.other_codes,
            "errors": self.errors,
        }


def _stats(values: np.ndarray, percentile: float) -> dict:
    v = values[np.isfinite(values)]
    return {
        "samples": v,
        "valid": int(v.size),
        "mean": float(v.mean()),
        "p95": float(np.percentile(v, 95)),
        "p99": float(np.percentile(v, 99)),
        "max": float(v.max()),
        "percentile": percentile,
        "design_value": float(np.percentile(v, percentile)),
    }


def _design_deflection(case: Case, phi2: float) -> float:
    """max_x |w_self-weight(x) + phi2 w_payload(x)|: the static design deflection the codes imply [m]."""
    L = case.beam.span
    x = np.union1d(np.linspace(0, L, 2001), [c.position for c in case.carriage])
    w_sw = self_weight_deflection(case)[0](x)
    pos = [case.carriage[i].position for i in case.roped_carriages]
    w_p = point_load_deflection(L, case.beam.bending_stiffness, pos, hanging_rope_forces(case), x)[0]
    return float(np.abs(w_sw + phi2 * w_p).max())


def design(case: Case, *, scheduler=None, progress=None) -> DesignResult:
    """phi2 by simulation for the drive classes of ``case.design`` (all five when none is chosen).

    Every profile is one engine batch; with ``design.uncertain`` the chosen class's load
    combinations are Monte Carlo samples of ``design.samples`` cases (reproducible by
    ``design.seed``; on Dask with ``scheduler``). Raises :class:`CaseError` for bad inputs.
    """
    from ..results.batch import summaries
    from .sweeps import ParameterPathError, parse_path, sample

    spec = case.design or Design()
    inputs = design_inputs(case)
    for path in spec.uncertain:
        try:
            parse_path(path, case)
        except ParameterPathError as exc:
            raise CaseError(f"invalid case:\n  design.uncertain: {exc}") from None
    classes = [inputs.drive_class] if inputs.drive_class else list(codes.DRIVE_CLASSES)
    if inputs.drive_class:  # the other classes too, for the figure and the table beside
        classes += [c for c in codes.DRIVE_CLASSES if c != inputs.drive_class]
    plan = []
    for dc in classes:
        for comb in COMBINATIONS:
            hoist, text = drive_profile(inputs, dc, comb)
            plan.append((dc, comb, hoist, text))
    cases = [profile_case(case, hoist) for _, _, hoist, _ in plan]
    from ..model.plausibility import preflight, warn

    warn(preflight(cases[0]))  # the budget and the unit slips, before any work
    for pc in cases[1:]:
        preflight(pc)
    # the whole drive profile of each load case that lifts off below the rated speed: the ramp after
    # lift-off raises the hoist load, which phi2 (the lift-off alone) does not see; same engine batch
    wholes = [whole_profile(inputs, hoist) for _, _, hoist, _ in plan]
    ramps = {j: profile_case(case, h) for j, (h, _) in enumerate(wholes) if h is not None}
    for j, pc in ramps.items():  # time to reach the rated speed, then the case's own duration
        ramp_time = (inputs.rated_speed - wholes[j][0]["creep_speed"]) / inputs.acceleration
        ramps[j] = pc.replace(analysis={"duration": pc.analysis.duration + ramp_time})
    all_rows = summaries(cases + list(ramps.values()))
    rows, profile_rows = all_rows[: len(cases)], dict(zip(ramps, all_rows[len(cases) :]))
    errors = [f"{dc} {comb}: {r['error']}" for (dc, comb, _, _), r in zip(plan, rows) if r["error"]]
    load_cases = []
    for (dc, comb, _, text), pc, row in zip(plan, cases, rows):
        rule = codes.CHARACTERISTIC_SPEED[dc][comb]
        vh = rule.speed(inputs.rated_speed, inputs.creep_speed)
        en = {hc: float(codes.en13001_phi2(vh, hc, dc, comb)) for hc in codes.HOISTING_CLASSES}
        lc = LoadCase(dc, comb, vh, str(rule), text, row, en, "")
        j = len(load_cases)
        lc.profile = wholes[j][1]
        if j in profile_rows:
            pr = profile_rows[j]
            if pr["error"]:
                lc.profile = f"{lc.profile}: {pr['error']}"
            else:
                lc.profile_phi2 = pr["phi2"]
        elif wholes[j][1] != NO_PROFILE_WITHOUT_RAMP and not row["error"]:
            lc.profile_phi2 = row["phi2"]  # the run is the whole profile already
        if dc == inputs.drive_class and spec.uncertain and not row["error"]:
            df = sample(
                pc,
                spec.uncertain,
                spec.samples,
                spec.seed,
                scheduler=scheduler,
                progress=progress,
                quantities="phi2",
            )
            if df["error"].notna().all():  # nothing to take a percentile of
                raise CaseError(
                    f"design.uncertain: all {len(df)} Monte Carlo samples of {dc} {comb} are invalid "
                    f"cases (the distributions reach values a case cannot have); the first: "
                    f"{df['error'].iloc[0]}"
                )
            lc.monte_carlo = _stats(df["phi2"].to_numpy(float), spec.percentile)
            lc.monte_carlo["failed"] = int(df["error"].notna().sum())
            # what was sampled, so that the envelope can be reproduced from the note alone
            lc.monte_carlo["distributions"] = {p: list(d) for p, d in spec.uncertain.items()}
            lc.monte_carlo["seed"] = spec.seed
            lc.monte_carlo["requested"] = spec.samples
        if not row["error"]:
            lc.reached_class = codes.hoisting_class_of(lc.phi2, vh, dc, comb)
        load_cases.append(lc)
    result = DesignResult(
        case,
        inputs,
        load_cases,
        [],
        codes.code_table(inputs.rated_speed),
        percentile=spec.percentile,
        errors=errors,
    )
    result.checks = _checks(result)
    if spec.release is not None:
        result.phi3 = _phi3(case, inputs, spec)
        result.checks += _phi3_checks(result.phi3)
    return result


def _check(check: str, simulated: float, limit: float, clause: str, unit: str = "1") -> dict:
    """One verdict of the design note: the simulated value against its limit [unit], with the clause."""
    return {
        "check": check,
        "simulated": simulated,
        "limit": limit,
        "unit": unit,
        "ok": bool(simulated <= limit),
        "clause": clause,
    }


def _checks(result: DesignResult) -> list[dict]:
    """Simulated phi2 <= the assumed class's phi2; girder deflection and moment within phi2 x static."""
    hc, dc = result.inputs.hoisting_class, result.inputs.drive_class
    if hc is None or dc is None:
        return []
    out = []
    tag = f"{codes.EN13001} 4.2.2.2, Tables 2A/2B"
    static = f"<= self-weight + {hc} phi2 x payload (static)"
    for lc in result.of_class(dc):
        if lc.summary["error"]:
            continue
        code, name = lc.en_phi2[hc], f"{dc} {lc.combination}"
        s = lc.summary  # the nominal case: the Monte Carlo samples the hoist load only
        out += [
            _check(f"{name}: simulated phi2 <= {hc} phi2 at {lc.speed_rule}", lc.phi2, code, tag),
            _check(
                f"{name}: girder deflection amplification (paper eq. 32) <= {hc} phi2",
                s["phi1"],
                code,
                f"{tag}; paper eq. 32",
            ),
            _check(
                f"{name}: girder deflection with self-weight {static}",
                s["total_max_beam_deflection"],
                _design_deflection(result.case, code),
                f"{tag}; self-weight with phi1 = 1",
                "m",
            ),
            _check(
                f"{name}: girder bending moment with self-weight {static}",
                s["total_max_bending_moment"],
                static_design_moment(result.case, code),
                f"{tag}; self-weight with phi1 = 1",
                "N m",
            ),
        ]
    return out


def _phi3(case: Case, inputs: DesignInputs, spec) -> dict:
    """phi3 by simulation: the chosen class's A1/B1 profile (HD1 if none) with the release."""
    from ..results.batch import summaries

    dc = inputs.drive_class or "HD1"
    hoist, text = drive_profile(inputs, dc, "A1/B1")
    rel = spec.release.model_dump()
    row = summaries([profile_case(case, hoist, rel)])[0]
    m = case.payload.mass
    return {
        "drive_class": dc,
        "drive": text,
        "released_mass": spec.release.mass,
        "after_lift_off": spec.release.at,
        "release_time": row["release_time"],
        "simulated": row["phi3"],
        "min_rope_force_sum_after_release": row["min_rope_force_sum_after_release"],
        "release_rate": spec.release_rate,
        "beta3": codes.BETA3[spec.release_rate],
        "en13001_phi3": codes.en13001_phi3(spec.release.mass, m, spec.release_rate),
        "error": row["error"],
    }


def _phi3_checks(phi3: dict) -> list[dict]:
    if phi3["error"]:
        return []
    return [
        {
            "check": "least hoist load after the release >= EN 13001-2 phi3 x m g",
            "simulated": phi3["simulated"],
            "limit": phi3["en13001_phi3"],
            "unit": "1",
            "ok": bool(phi3["simulated"] >= phi3["en13001_phi3"]),
            "clause": f"{codes.EN13001} 4.2.2.3",
        }
    ]
