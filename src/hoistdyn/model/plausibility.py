"""Before any work: what a case will cost, and whether its numbers look like a unit slip.

:func:`work_estimate` bounds the effort from the case alone (closed forms, no modes solved): the
highest frequency in the model, the time to lift-off, so the oscillation cycles that every peak
search must cover, and the output samples a run with time histories stores. :func:`preflight`
refuses what exceeds the budget or cannot mean anything (a CaseError naming the field and what to
change), and returns the plausibility warnings: the unit slips a careless input makes, each
naming the input it suspects.
"""

from __future__ import annotations

import math
import warnings

from .case import Case, CaseError
from .crane import lift_off_bound, lift_off_stretch

#: oscillation cycles of the fastest mode over the simulated time that a run may cost (the paper
#: case: ~200; a 20 s run with 12 modes: ~2e4)
MAX_CYCLES = 1.0e6
#: values stored in a run's time histories (--out): 2.5e7 doubles are 200 MB
MAX_SAMPLES = 2.5e7
#: x points of the girder's stored fields (deflection, moment) besides the carriages' own
DATASET_POSITIONS = 81
#: RK4 steps a run may take (the paper's 5e-4 s: ~7,000 steps, ~1 s)
MAX_RK4_STEPS = 1.0e6


class PlausibilityWarning(UserWarning):
    """An input that looks like a unit slip (the message names it and says what it suspects)."""


def _g(v: float) -> str:
    return f"{v:.4g}"


def highest_frequency_hz(case: Case) -> float:
    """An upper bound of the model's highest frequency [Hz].

    The girder's modes lie below the bare beam's (added masses only lower them):
    f_n <= (n pi)^2 sqrt(EI / (rho A L^4)) / (2 pi). The payload on its ropes bounces at
    sqrt(sum k / m) and rocks at sqrt(sum k a_i^2 / J), below their sum with the girder's.
    """
    b = case.beam
    n = case.analysis.modes
    f_beam = (
        (n * math.pi) ** 2 * math.sqrt(b.bending_stiffness / (b.mass_per_length * b.span**4)) / (2 * math.pi)
    )
    ropes = [case.carriage[i].rope for i in case.roped_carriages]
    k = sum(r.spring_rate for r in ropes)
    l1, l2 = case.arms
    rock = sum(r.spring_rate * a * a for r, a in zip(ropes, (l1, l2)))
    f_pay = math.sqrt(k / case.payload.mass) + math.sqrt(rock / case.payload.rotary_inertia)
    f_ground = 0.0
    if case.ground.stiffness is not None:
        f_ground = math.sqrt(2 * case.ground.stiffness / case.payload.mass) * (
            1 + math.sqrt(case.payload.mass * max(l1, l2) ** 2 / case.payload.rotary_inertia)
        )
    return f_beam + (f_pay + f_ground) / (2 * math.pi)


def values_per_instant(case: Case) -> int:
    """Values the stored time histories (``to_xarray``) hold per instant: two girder fields on
    :data:`DATASET_POSITIONS` points and the carriages, one modal coordinate per mode, eight series
    per carriage (displacement, velocity, ... ) and six of the payload and hoist."""
    n = len(case.carriage)
    return 2 * (DATASET_POSITIONS + n) + case.analysis.modes + 8 * n + 6


def work_estimate(case: Case) -> dict:
    """The effort of one run: highest frequency, time to lift-off (bound), cycles, output samples."""
    f = highest_frequency_hz(case)
    bound = lift_off_bound(case)
    t1 = bound / 10  # the bound is ten times the statics' winding time, plus periods
    span = t1 + case.analysis.duration
    steps = span / case.analysis.time_step
    samples = steps * values_per_instant(case)
    return {
        "highest_frequency_hz": f,
        "lift_off_time_estimate": t1,
        "lift_off_bound": bound,
        "cycles": f * span,
        "steps": steps,
        "output_samples": samples,
        "memory_bytes": 8 * samples,
    }


#: a sweep in this process may follow at most this many cycles in all (~17 min here; Dask: no cap)
MAX_SWEEP_CYCLES = 3.0e8
#: measured: paper-on-ground sweeps at ~1,000 cases/s of ~300 cycles each on this project's
#: 2-core machine (bench/lift_off_throughput.py); the estimate is for the order of magnitude
SWEEP_CYCLES_PER_SECOND = 3.0e5


def sweep_estimate(case: Case, cases: int, *, distributed: bool = False) -> dict:
    """The effort of a sweep of ``cases`` cases like ``case``: cycles in all and the seconds they take
    here. Refuses (CaseError) an in-process sweep over :data:`MAX_SWEEP_CYCLES`, before any work."""
    per_case = work_estimate(case)["cycles"]
    cycles = cases * per_case
    seconds = cycles / SWEEP_CYCLES_PER_SECOND
    if not distributed and cycles > MAX_SWEEP_CYCLES:
        raise CaseError(
            f"a sweep of {cases:,} cases would follow ~{cycles:.3g} cycles of vibration (~{_g(seconds)} s, "
            f"{_g(seconds / 3600)} h on 2 cores); the budget of a sweep in this process is "
            f"{MAX_SWEEP_CYCLES:.0e} (~{MAX_SWEEP_CYCLES / per_case:,.0f} such cases). "
            "Coarsen the grid (fewer values per path), split it, or run it on a Dask cluster "
            "(--scheduler ADDRESS or --workers N; sweep(..., scheduler=...))"
        )
    return {"cases": cases, "cycles": cycles, "seconds": seconds}


def output_stride(case: Case) -> int:
    """Keep every k-th instant of the stored histories so that they fit :data:`MAX_SAMPLES`."""
    return max(1, math.ceil(work_estimate(case)["output_samples"] / MAX_SAMPLES))


def _mid_span_static_deflection(case: Case) -> float:
    """|static mid-span deflection| [m] under self-weight, carriages and the hanging payload."""
    from .statics import self_weight_slope

    return abs(float(self_weight_slope(case, case.beam.span / 2, hanging=True)[0]))


def _mid_span_flexibility(case: Case) -> float:
    """L^3 / (48 EI): the girder's static deflection at mid-span per unit load there [m/N]."""
    return case.beam.span**3 / (48 * case.beam.bending_stiffness)


def _girder_period(case: Case) -> float:
    """The girder's first period by Rayleigh [s]: the mid-span flexibility carrying half the girder's
    mass and the carriages."""
    moving = 0.5 * case.beam.mass + sum(c.mass for c in case.carriage)
    return 2 * math.pi * math.sqrt(moving * _mid_span_flexibility(case))


def _slowest_period(case: Case) -> float:
    """The longest period of the hanging payload [s]: bounce on the ropes in series with the girder,
    rocking on the ropes, and the girder's first mode (Rayleigh), whichever is slowest."""
    ropes = [case.carriage[i].rope for i in case.roped_carriages]
    flex = 1 / sum(r.spring_rate for r in ropes) + _mid_span_flexibility(case)
    l1, l2 = case.arms
    rock = sum(r.spring_rate * a * a for r, a in zip(ropes, (l1, l2)))
    return max(
        2 * math.pi * math.sqrt(case.payload.mass * flex),
        2 * math.pi * math.sqrt(case.payload.rotary_inertia / rock),
        _girder_period(case),
    )


def preflight(case: Case) -> list[str]:
    """Refuse (CaseError) what would exceed the budget or mean nothing; return the warnings.

    The stored time histories (``--out``) need no check: :func:`output_stride` thins them to
    :data:`MAX_SAMPLES`.
    """
    budget_checks(case)
    return crane_checks(case)


#: the sections :func:`crane_checks` reads (a sweep that varies none of them runs it once)
CRANE_SECTIONS = ("beam", "carriage", "payload", "analysis")


def budget_checks(case: Case) -> dict:
    """Refuse (CaseError) a run that would exceed the budget: cycles and RK4 steps.
    Returns the :func:`work_estimate` it checked."""
    est = work_estimate(case)
    a = case.analysis
    if not math.isfinite(est["cycles"]) or est["cycles"] > MAX_CYCLES:
        if est["lift_off_time_estimate"] > 10 * a.duration:
            parts = lift_off_stretch(case)
            key = max(parts, key=parts.get)  # what makes the stretch long: name it first
            share = parts[key] / sum(parts.values())
            raise CaseError(
                f"invalid case:\n  hoist.speed = {_g(case.hoist.speed)} m/s: the hoist would need "
                f"~{_g(est['lift_off_time_estimate'])} s to wind in the stretch that lifts the load "
                f"({est['cycles']:.3g} cycles of the fastest vibration; the budget is {MAX_CYCLES:.0e}); "
                f"{100 * share:.0f} % of that stretch comes from {key}: check it first (units: N/m, m, "
                "m^4), then hoist.speed (m/s) and payload.mass"
            )
        raise CaseError(
            f"invalid case:\n  analysis: this run would follow {est['cycles']:.3g} cycles of its fastest "
            f"vibration ({_g(est['highest_frequency_hz'])} Hz over ~{_g(est['lift_off_time_estimate'])} s to "
            f"lift-off + analysis.duration = {_g(a.duration)} s); the budget is {MAX_CYCLES:.0e}. "
            "Shorten analysis.duration, lower analysis.modes, or check the units of beam.second_moment, "
            "beam.elastic_modulus, payload.rotary_inertia and the rope stiffness"
        )
    if a.solver == "rk4" and est["steps"] > MAX_RK4_STEPS:
        raise CaseError(
            f"invalid case:\n  analysis.time_step = {_g(a.time_step)} s: RK4 would take "
            f"{est['steps']:.3g} steps "
            f"(~{_g(est['lift_off_time_estimate'])} s to lift-off + {_g(a.duration)} s; the budget is "
            f'{MAX_RK4_STEPS:.0e}); take a larger step, or solver = "exact", which needs none'
        )
    return est


#: the distance I / W from a girder's neutral axis to its stressed fibre [m]: 1 cm to 5 m
MIN_FIBRE, MAX_FIBRE = 0.01, 5.0


def crane_checks(case: Case) -> list[str]:
    """Refuse (CaseError) a crane that means nothing and return the warnings on unit slips: its
    statics, periods, masses and ropes. Reads only the sections :data:`CRANE_SECTIONS`."""
    a = case.analysis
    out = []
    b = case.beam
    defl = _mid_span_static_deflection(case)
    if defl > b.span / 10:
        raise CaseError(
            f"invalid case:\n  beam: the static deflection would be {_g(defl)} m on a {_g(b.span)} m span "
            f"(EI = {_g(b.bending_stiffness)} N m²): linear beam theory means nothing there. "
            f"beam.elastic_modulus = {_g(b.elastic_modulus)} Pa — did you enter MPa? "
            f"beam.second_moment in m⁴ — did you enter cm⁴? beam.span = {_g(b.span)} m — did you enter mm?"
        )
    if defl > b.span / 100:
        out.append(
            f"beam: static mid-span deflection {_g(defl)} m exceeds span/100 = {_g(b.span / 100)} m; "
            f"beam.elastic_modulus = {_g(b.elastic_modulus)} Pa (MPa entered?), beam.second_moment "
            f"(cm⁴ entered?) or beam.span = {_g(b.span)} m (mm entered?)"
        )
    slow = _slowest_period(case)
    if a.duration < slow:
        out.append(
            f"analysis.duration = {_g(a.duration)} s is shorter than the slowest period of the lifting phase "
            f"(~{_g(slow)} s): the peaks of a longer lift may be missed"
        )
    f1 = 1 / _girder_period(case)
    if f1 < 0.1:
        out.append(
            f"beam: first natural frequency ~{_g(f1)} Hz is below 0.1 Hz; beam.span = {_g(b.span)} m "
            "(mm entered?) or beam.second_moment"
        )
    if f1 > 1000:
        second = b.second_moment if b.second_moment is not None else b.section.second_moment
        out.append(
            f"beam: first natural frequency ~{_g(f1)} Hz is above 1 kHz; "
            f"beam.second_moment = {_g(second)} m⁴ (mm⁴ entered?)"
        )
    if b.section_modulus is not None and b.second_moment is not None:
        # I / W is the distance from the neutral axis to the fibre where sigma = M / W is taken
        fibre = b.second_moment / b.section_modulus
        if not MIN_FIBRE <= fibre <= MAX_FIBRE:
            out.append(
                f"beam.section_modulus = {_g(b.section_modulus)} m³ puts the stressed fibre at "
                f"I / W = {_g(fibre)} m from the neutral axis (beam.second_moment = {_g(b.second_moment)} "
                f"m⁴); a girder's lies within {_g(MIN_FIBRE)}-{_g(MAX_FIBRE)} m "
                "(cm³ or mm³ entered? 1 cm³ = 1e-6 m³)"
            )
    ratio = case.payload.mass / b.mass
    if ratio > 100 or ratio <= 1e-3:
        out.append(
            f"payload.mass = {_g(case.payload.mass)} kg is {_g(ratio)} times the girder's "
            f"{_g(b.mass)} kg (tonnes entered as kg, or kg as g?)"
        )
    l1, l2 = case.arms
    shares = (case.payload.mass * a.gravity * l2 / (l1 + l2), case.payload.mass * a.gravity * l1 / (l1 + l2))
    for i, share in zip(case.roped_carriages, shares):
        r = case.carriage[i].rope
        if r.diameter is not None and r.diameter > 0.2:
            out.append(
                f"carriage[{i}].rope.diameter = {_g(r.diameter)} m: a wire rope of over 20 cm (mm entered?)"
            )
        stretch = share / r.spring_rate
        if stretch > 0.05 * r.length:
            hint = (
                "rope.diameter (mm entered as m?)"
                if r.stiffness is None
                else "rope.stiffness (N/mm entered?)"
            )
            out.append(
                f"carriage[{i}].rope: the hanging load stretches it by {_g(stretch)} m, over 5 % of its "
                f"{_g(r.length)} m length; check {hint}"
            )
    return out


#: lifts over a design life beyond which the number looks like a slip (1e8: 3,000 a day for 90 years)
MAX_PLAUSIBLE_LIFTS = 1.0e8


#: stress samples a fatigue study may take (lift types x samples of each lift: about 15 min here)
MAX_FATIGUE_SAMPLES = 1.0e8


def fatigue_estimate(case: Case) -> dict:
    """The effort of ``hoistdyn fatigue`` before it starts: each lift type is sampled at 24 points
    per period of the fastest mode over its lift (the oscillation followed first for
    analysis.duration; a damped one may be followed longer)."""
    f = case.fatigue
    est = work_estimate(case)
    per_lift = 24 * est["cycles"]
    details = len(f.detail) if f is not None else 0
    lift_types = len(f.spectrum) if f is not None else 0
    return {"lift_types": lift_types, "details": details, "samples": per_lift * lift_types * max(details, 1)}


def fatigue_checks(case: Case) -> list[str]:
    """Warnings on the ``[fatigue]`` table's unit slips: a detail category that looks like MPa, a
    detail's section modulus in cm³, a number of lifts beyond any crane's life."""
    f = case.fatigue
    if f is None:
        return []
    est = fatigue_estimate(case)
    if est["samples"] > MAX_FATIGUE_SAMPLES:
        raise CaseError(
            f"invalid case:\n  fatigue: {est['lift_types']} lift types x {est['details']} details would "
            f"take ~{_g(est['samples'])} stress samples (the limit is {_g(MAX_FATIGUE_SAMPLES)}, about 15 "
            "minutes); use fewer lift types in fatigue.spectrum (a spectrum of 10-100 types describes "
            "a duty), fewer details, or a shorter analysis.duration"
        )
    out = []
    for i, d in enumerate(f.detail):
        if d.category < 1.0e6:
            out.append(
                f"fatigue.detail[{i}].category = {_g(d.category)} Pa: a detail category is 36e6-180e6 Pa "
                f"(MPa entered? {_g(d.category)} MPa is {_g(d.category * 1e6)} Pa)"
            )
        elif d.category > 1.0e9:
            out.append(
                f"fatigue.detail[{i}].category = {_g(d.category)} Pa is above any steel's detail category "
                "(kPa or N/m² mixed up?)"
            )
        second = case.beam.second_moment
        if d.section_modulus is not None and second is not None:
            fibre = second / d.section_modulus
            if not MIN_FIBRE <= fibre <= MAX_FIBRE:
                out.append(
                    f"fatigue.detail[{i}].section_modulus = {_g(d.section_modulus)} m³ puts the detail at "
                    f"I / W = {_g(fibre)} m from the neutral axis; a girder's fibres lie within "
                    f"{_g(MIN_FIBRE)}-{_g(MAX_FIBRE)} m (cm³ entered? 1 cm³ = 1e-6 m³)"
                )
    if f.total_lifts > MAX_PLAUSIBLE_LIFTS:
        out.append(
            f"fatigue.lifts = {_g(f.total_lifts)}: more than {_g(MAX_PLAUSIBLE_LIFTS)} lifts (3,000 a day "
            "for 90 years); the lifts are those of the whole design life"
        )
    return out


def after_run(summary, case: Case) -> list[str]:
    """Warnings on a run's results: factors so large that an input is suspect, and physics that
    leaves the model's validity (a rope that pushes, a payload through the ground)."""
    import numpy as np

    out = []
    for key, name in (("phi1", "phi1 (eq. 32)"), ("phi2", "phi2 (eq. 33)")):
        v = summary.get(key)
        if v is not None and math.isfinite(v) and v > 5:
            out.append(
                f"{name} = {_g(v)} is above 5: check hoist.speed and the rope stiffness (a dynamic factor "
                "of a crane lies near 1-2)"
            )
    fmin = np.asarray(summary.get("min_rope_force", []), float)
    # tension-only ropes need the consistent formulation (the case refuses them with "paper")
    remedy = (
        'analysis.ropes = "tension-only" lets it go slack'
        if case.analysis.formulation == "consistent"
        else 'formulation = "consistent" with analysis.ropes = "tension-only" lets it go slack (the '
        "paper's printed equations have linear ropes only)"
    )
    for i, f in zip(case.roped_carriages, fmin):
        if np.isfinite(f) and f < 0:
            out.append(
                f"carriage[{i}].rope pushes the payload (least force {_g(f / 1e3)} kN after lift-off): "
                f"a wire rope cannot; {remedy}"
            )
    # an undamped model's peaks grow with the time simulated: one at the end may not be the largest
    t1, end = summary.get("lift_off_time"), None
    if t1 is not None and np.isfinite(t1):
        end = t1 + case.analysis.duration
        for key, name in (
            ("max_beam_deflection_time", "D_girder (girder deflection)"),
            ("max_bending_moment_time", "M_max (girder bending moment)"),
            ("max_rope_force_sum_time", "F (hoist load)"),
        ):
            t = summary.get(key)
            if t is not None and np.isfinite(t) and t > end - 0.1 * case.analysis.duration:
                out.append(
                    f"the peak of {name} lies at {_g(t)} s, in the last 10 % of the simulated time (to "
                    f"{_g(end)} s): a longer analysis.duration may find a larger one"
                )
    rise = summary.get("min_payload_rise")
    if rise is not None and np.isfinite(rise) and rise < -1e-3:
        out.append(
            f"the payload sinks {_g(-rise)} m below its place on the ground after lift-off; the release "
            'model has no ground under it: ground.model = "supports" keeps it up'
        )
    return out


def warn(messages: list[str]) -> None:
    for m in messages:
        warnings.warn(m, PlausibilityWarning, stacklevel=3)
