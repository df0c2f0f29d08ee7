"""Girder fatigue by simulation: every lift type of the duty through the one engine, its stress
history at each detail counted by rainflow, and the EN 13001-3-1 proof beside the codes' one range
per lift (FATIGUE.md; docs/fatigue.md).

A lift's history at a detail is σ(t) = M(x, t) / W from t = 0 (ropes unstretched) through
pre-tensing, lift-off and the hanging oscillation, between two unloaded instants (the load set down
quasi-statically). The self-weight's constant moment drops out of every range. The oscillation is
followed until its second half adds less than :data:`TAIL_SHARE` of the lift's damage, doubling the
simulated time up to :data:`MAX_FOLLOW`; an undamped model never gets there and says so.
"""

from __future__ import annotations

import os
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import rainflow

from ..model.case import Case, CaseError, case_from_dict
from ..model.duty import DEFAULT_PARTIAL_FACTOR, Detail
from ..model.statics import hanging_rope_forces, point_load_moment
from ..results.simulate import AssumptionWarning, SimulationError
from . import codes
from . import fatigue_codes as fc

#: the followed oscillation is long enough when its second half adds less than this share of the
#: lift's damage (at every detail)
TAIL_SHARE = 0.01
#: the longest oscillation followed after lift-off [s]
MAX_FOLLOW = 120.0
#: cycles below this fraction of a lift's largest range are dropped: numerically a steady hang
#: (each adds less than 1e-18 of the largest cycle's damage at m = 3)
RANGE_GATE = 1e-6
#: samples of each lift's history kept for its figure (the count uses the turning points)
DISPLAY_SAMPLES = 3000
#: the hoisting and drive classes of the codes' phi2 when the case's [design] names none
DEFAULT_CLASSES = ("HC2", "HD1")


@dataclass
class LiftResult:
    """One lift type of the spectrum: its case, the history at each detail and its counted cycles."""

    index: int
    case: Case
    share: float
    #: lifts of this type over the design life
    lifts: float
    drive: str
    lift_off_time: float
    #: seconds of the oscillation followed after lift-off
    followed: float
    #: whether the last half of ``followed`` added less than TAIL_SHARE of the damage
    settled: bool
    #: per detail: (times [s], stress [Pa]) of the turning points, unloaded ends included
    histories: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)
    #: per detail: (k, 3) [range Pa, mean Pa, count] of the rainflow cycles of one lift
    cycles: list[np.ndarray] = field(default_factory=list)
    #: per detail: Δσ of the hanging payload at rest (the static range of one lift) [Pa]
    static_range: list[float] = field(default_factory=list)
    #: the codes' phi2 for this lift (EN 13001-2)
    code_phi2: float = float("nan")
    #: (times [s], stress (nt, details) [Pa]) sampled for a figure of the history
    display: tuple[np.ndarray, np.ndarray] | None = None


@dataclass
class FatigueResult:
    """Outcome of :func:`fatigue`: per lift type and per detail; ``to_dict()`` is the JSON."""

    case: Case
    lifts: list[LiftResult]
    details: list[dict]
    classes: tuple[str, str]
    assumptions: list[str]
    warnings: list[str]

    def to_dict(self) -> dict:
        f = self.case.fatigue
        return {
            "case": self.case.name,
            "total_lifts": f.total_lifts,
            "lift_class": f.lift_class,
            "lift_types": [
                {
                    "mass": lr.case.payload.mass,
                    "share": lr.share,
                    "lifts": lr.lifts,
                    "centre": lr.case.payload.centre,
                    "speed": lr.case.hoist.speed,
                    "drive": lr.drive,
                    "lift_off_time": lr.lift_off_time,
                    "followed": lr.followed,
                    "settled": lr.settled,
                    "code_phi2": lr.code_phi2,
                }
                for lr in self.lifts
            ],
            "details": self.details,
            "code_classes": {"hoisting_class": self.classes[0], "drive_class": self.classes[1]},
            "clauses": dict(fc.CLAUSES),
            "unchecked": fc.UNCHECKED,
            "assumptions": self.assumptions,
            "warnings": self.warnings,
            "units": {"stress": "Pa", "time": "s", "position": "m", "mass": "kg"},
        }


def _damped(case: Case) -> bool:
    """Whether anything damps the hanging oscillation (the girder's modes or a rope's dashpot)."""
    ropes = [case.carriage[i].rope for i in case.roped_carriages]
    return case.beam.damping_ratio > 0 or any(r.damping > 0 for r in ropes)


def lift_cases(case: Case) -> list[tuple[Case, str]]:
    """The case of each lift type of ``case.fatigue.spectrum`` and a description of its drive.

    A lift type changes the payload's mass (its rotary inertia in proportion: the same shape of
    load), and where it gives them its centre, the rated speed, or a drive class of EN 13001-2 whose
    profile the lift follows (as the design study builds it, A1/B1). A payload release is left out.
    """
    from .design import design_inputs, drive_profile

    out = []
    for i, e in enumerate(case.fatigue.spectrum):
        data = case.model_dump(exclude_none=True)
        for key in ("fatigue", "design"):
            data.pop(key, None)
        p = data["payload"]
        p.pop("release", None)
        p["rotary_inertia"] = case.payload.rotary_inertia * e.mass / case.payload.mass
        p["mass"] = e.mass
        if e.centre is not None:
            p["centre"] = e.centre
        if e.speed is not None:
            data["hoist"]["speed"] = e.speed
        text = "the case's [hoist]"
        try:
            if e.drive_class is not None:
                inputs = design_inputs(case_from_dict({**data, "design": {}}))
                data["hoist"], text = drive_profile(inputs, e.drive_class, "A1/B1")
                text = f"{e.drive_class}: {text}"
            out.append((case_from_dict(data), text))
        except CaseError as exc:
            detail = str(exc).removeprefix("invalid case:\n  ")
            raise CaseError(f"invalid case:\n  fatigue.spectrum[{i}]: {detail}") from None
    return out


def detail_section_modulus(case: Case, d: Detail) -> float:
    """W at the detail [m^3]: its own, or the beam's."""
    return d.section_modulus if d.section_modulus is not None else case.beam.elastic_section_modulus


def _static_range(case: Case, x: float, w: float) -> float:
    """Δσ of one lift by statics: the hanging payload's moment at x over W [Pa]."""
    a = [case.carriage[i].position for i in case.roped_carriages]
    return float(point_load_moment(case.beam.span, a, hanging_rope_forces(case), np.array([x]))[0][0]) / w


def count_cycles(stress: np.ndarray) -> np.ndarray:
    """Rainflow cycles of one lift's history between unloaded ends: (k, 3) [range, mean, count]
    (ASTM E1049-85 by the ``rainflow`` package, residual half cycles as halves); cycles below
    :data:`RANGE_GATE` of the largest range are dropped."""
    seq = np.r_[0.0, stress, 0.0]
    cyc = np.array([c[:3] for c in rainflow.extract_cycles(seq)], float).reshape(-1, 3)
    if len(cyc):
        cyc = cyc[cyc[:, 0] > RANGE_GATE * cyc[:, 0].max()]
    return cyc


def _lift_damage(cycles: np.ndarray, slope: float) -> float:
    """Σ n Δσ^m of one lift (unscaled: only ratios of it are used)."""
    return float(np.sum(cycles[:, 2] * cycles[:, 0] ** slope)) if len(cycles) else 0.0


def _histories(traj, positions, moduli):
    """Each detail's (times, stress) of its turning points, and the samples (t, stress (nt, nd))
    thinned to :data:`DISPLAY_SAMPLES` for a figure."""
    from ..results.reversals import moment_turning_points

    turning, (t, m) = moment_turning_points(traj, positions)
    w = np.asarray(moduli, float)
    keep = np.unique(np.linspace(0, len(t) - 1, min(len(t), DISPLAY_SAMPLES)).round().astype(int))
    return [(tp, mp / wk) for (tp, mp), wk in zip(turning, w)], (t[keep], m[keep] / w[None, :])


def _truncated(history, end: float, at: float):
    """The history up to ``end`` (the turning points before it, and its value ``at`` there)."""
    t, s = history
    keep = t < end
    return np.r_[t[keep], end], np.r_[s[keep], at]


def _follow(lift_cases_: list[Case], positions, moduli, slopes, durations):
    """Run the lifts for ``durations`` after lift-off and count them; returns per lift
    (trajectory-derived history, cycles, settled)."""
    from ..engine.exact import ExactSolver
    from ..results.batch import groups, solve_group
    from ..results.trajectory import Trajectory

    cases = [c.replace(analysis={"duration": float(d)}) for c, d in zip(lift_cases_, durations)]
    out: list = [None] * len(cases)
    for idx in groups(cases).values():
        group = [cases[i] for i in idx]
        run, modes = solve_group(group, ExactSolver())
        for j, i in enumerate(idx):
            if run.errors[j] is not None:
                raise SimulationError(f"fatigue.spectrum[{i}]: {run.errors[j]}")

        def count(j, run=run, modes=modes, group=group, idx=idx):
            i = idx[j]
            traj = Trajectory(group[j], modes, run, j)
            hist, show = _histories(traj, positions, moduli)
            cyc = [count_cycles(s) for _, s in hist]
            half = traj.lift_off_time + durations[i] / 2
            at_half = traj.bending_moment(positions, [half])[0] / np.asarray(moduli)
            settled = True
            for k, (h, m) in enumerate(zip(hist, slopes)):
                full = _lift_damage(cyc[k], m)
                early = _lift_damage(count_cycles(_truncated(h, half, at_half[k])[1]), m)
                if full - early > TAIL_SHARE * full:
                    settled = False
            out[i] = (traj, hist, cyc, settled, show)

        # the lifts' counts are independent; NumPy and the compiled kernels release the GIL
        with ThreadPoolExecutor(max_workers=min(len(idx), os.cpu_count() or 1)) as pool:
            list(pool.map(count, range(len(idx))))
    return out


def fatigue(case: Case) -> FatigueResult:
    """The fatigue of the girder's details over the crane's duty (``case.fatigue``).

    Raises :class:`CaseError` without a ``[fatigue]`` table or for a lift type that is not a valid
    case, :class:`SimulationError` for a lift the model cannot carry through.
    """
    from ..model.plausibility import fatigue_checks, preflight, warn
    from .design import design_inputs

    f = case.fatigue
    if f is None:
        raise CaseError(
            "the case has no [fatigue] table: give lifts (or class), spectrum and [[fatigue.detail]] "
            "(docs/fatigue.md; `hoistdyn case paper-fatigue` prints an example)"
        )
    messages = preflight(case) + fatigue_checks(case)
    warn(messages)
    details = list(f.detail)
    positions = [d.position for d in details]
    moduli = [detail_section_modulus(case, d) for d in details]
    slopes = [float(d.slope) for d in details]
    gammas = [d.partial_factor or DEFAULT_PARTIAL_FACTOR for d in details]
    pairs = lift_cases(case)
    cases = [c for c, _ in pairs]
    damped = [_damped(c) for c in cases]
    durations = np.array([c.analysis.duration for c in cases])
    results: list = [None] * len(cases)
    todo = list(range(len(cases)))
    while todo:
        part = _follow([cases[i] for i in todo], positions, moduli, slopes, durations[todo])
        nxt = []
        for i, r in zip(todo, part):
            results[i] = r
            if not r[3] and damped[i] and durations[i] * 2 <= MAX_FOLLOW:
                nxt.append(i)
        durations[nxt] *= 2
        todo = nxt

    # the codes' phi2 for each lift type: the design check's EN 13001-2 value
    spec = case.design
    hc = (spec and spec.hoisting_class) or DEFAULT_CLASSES[0]
    dc_case = (spec and spec.drive_class) or DEFAULT_CLASSES[1]
    inputs = design_inputs(case)
    lifts: list[LiftResult] = []
    for i, (c, text) in enumerate(pairs):
        e = f.spectrum[i]
        traj, hist, cyc, settled, show = results[i]
        dc = e.drive_class or dc_case
        rated = e.speed or inputs.rated_speed
        v_h = codes.CHARACTERISTIC_SPEED[dc]["A1/B1"].speed(rated, inputs.creep_speed)
        lifts.append(
            LiftResult(
                index=i,
                case=c,
                share=e.share,
                lifts=f.total_lifts * e.share,
                drive=text,
                lift_off_time=traj.lift_off_time,
                followed=float(durations[i]),
                settled=settled,
                histories=hist,
                cycles=cyc,
                static_range=[_static_range(c, x, w) for x, w in zip(positions, moduli)],
                code_phi2=float(codes.en13001_phi2(v_h, hc, dc)),
                display=show,
            )
        )
    out_details = [_detail(k, d, moduli[k], gammas[k], lifts) for k, d in enumerate(details)]
    assumptions = _assumptions(hc, dc_case, spec, gammas, details)
    warns = _warnings(lifts, damped)
    for w in warns:
        warnings.warn(w, AssumptionWarning, stacklevel=2)
    return FatigueResult(case, lifts, out_details, (hc, dc_case), assumptions, messages + warns)


def _detail(k: int, d: Detail, w: float, gamma: float, lifts: list[LiftResult]) -> dict:
    m = float(d.slope)
    ranges = np.concatenate([lr.cycles[k][:, 0] for lr in lifts])
    counts = np.concatenate([lr.cycles[k][:, 2] * lr.lifts for lr in lifts])
    hist = fc.stress_history(ranges, counts, m)
    rd = fc.limit_stress_range(d.category, gamma, hist["s_m"], m)
    util = hist["max_stress_range"] / rd
    damage = fc.miner_damage(ranges, counts, d.category, gamma, m)
    by_type = [
        fc.miner_damage(lr.cycles[k][:, 0], lr.cycles[k][:, 2] * lr.lifts, d.category, gamma, m)
        for lr in lifts
    ]
    code = {}
    for name, factor in (("phi2", lambda p: p), ("phi_fat", fc.phi_fat)):
        r = np.array([factor(lr.code_phi2) * lr.static_range[k] for lr in lifts])
        n = np.array([lr.lifts for lr in lifts])
        dmg = fc.miner_damage(r, n, d.category, gamma, m)
        code[name] = {
            "damage": dmg,
            "ratio": damage / dmg if dmg > 0 else None,
            "stress_ranges": r.tolist(),
            "clause": fc.CLAUSES["phi2" if name == "phi2" else "phi_fat"],
        }
    return {
        "name": d.name,
        "position": d.position,
        "section_modulus": w,
        "category": d.category,
        "slope": d.slope,
        "partial_factor": gamma,
        "s_m": hist["s_m"],
        "k_m": hist["k_m"],
        "nu": hist["nu"],
        "total_cycles": hist["total_cycles"],
        "S_class": fc.s_class(hist["s_m"]),
        "max_stress_range": hist["max_stress_range"],
        "limit_stress_range": rd if np.isfinite(rd) else None,
        "utilisation": util,
        "ok": bool(util <= 1.0),
        "damage": damage,
        "damage_by_lift_type": by_type,
        "cycles_per_lift": [float(lr.cycles[k][:, 2].sum()) for lr in lifts],
        #: each lift type's rainflow cycles of one lift: [range Pa, mean Pa, count]
        "cycles_by_lift_type": [lr.cycles[k].tolist() for lr in lifts],
        "static_stress_range": [lr.static_range[k] for lr in lifts],
        "code_damage": code,
        "rainflow_matrix": _matrix(lifts, k),
    }


def _matrix(lifts: list[LiftResult], k: int, bins: int = 20) -> dict:
    """The rainflow matrix of the whole life at detail k: cycles by range and mean [Pa]."""
    c = np.concatenate([np.c_[lr.cycles[k][:, :2], lr.cycles[k][:, 2] * lr.lifts] for lr in lifts])
    if not len(c):
        return {"range_edges": [], "mean_edges": [], "cycles": []}
    r_edges = np.linspace(0.0, c[:, 0].max(), bins + 1)
    m_edges = np.linspace(c[:, 1].min(), c[:, 1].max(), bins + 1)
    if m_edges[-1] == m_edges[0]:
        m_edges = m_edges[0] + np.linspace(-0.5, 0.5, bins + 1)
    counts, _, _ = np.histogram2d(c[:, 0], c[:, 1], bins=(r_edges, m_edges), weights=c[:, 2])
    return {"range_edges": r_edges.tolist(), "mean_edges": m_edges.tolist(), "cycles": counts.tolist()}


def _assumptions(hc, dc, spec, gammas, details) -> list[str]:
    out = [
        "each lift is counted from the unloaded girder (ropes unstretched) through pre-tensing, "
        "lift-off and the hanging oscillation, closed by the unloaded state: the load is set down "
        "quasi-statically (lowering is not simulated)",
        "no cycles from travel, traverse or other motions: the hoisting of each lift alone",
        f"each lift's oscillation is followed from analysis.duration after lift-off, doubled until "
        f"its second half adds less than {100 * TAIL_SHARE:g} % of the lift's damage (at most "
        f"{MAX_FOLLOW:g} s)",
        "the drive keeps its speed while the oscillation is followed; the ropes' stiffness stays "
        "that of the case (assumption 4)",
        "the self-weight's constant moment drops out of every range",
        f"cycles below {RANGE_GATE:g} of a lift's largest range are not counted",
        f"the one-slope S-N curve of {fc.EN13001_3_1} (no knee, no cut-off), N_ref = {fc.N_REF:g}",
        "stress ranges with partial load factor 1 (fatigue), γ_mf on the resistance",
    ]
    if not (spec and spec.hoisting_class and spec.drive_class):
        out.append(f"the codes' φ2: no [design] hoisting_class/drive_class given, {hc} and {dc} assumed")
    for d, g in zip(details, gammas):
        if d.partial_factor is None:
            out.append(
                f"detail {d.name!r}: γ_mf = {g:g} ({fc.CLAUSES['partial_factor']}: accessible detail, "
                "not fail-safe, failure endangers persons; give partial_factor for another)"
            )
    return out


def _warnings(lifts: list[LiftResult], damped: list[bool]) -> list[str]:
    out = []
    for lr, dmp in zip(lifts, damped):
        if lr.settled:
            continue
        where = f"fatigue.spectrum[{lr.index}] ({lr.case.payload.mass:g} kg)"
        if not dmp:
            ropes = ", ".join(f"carriage[{i}].rope.damping" for i in lr.case.roped_carriages)
            out.append(
                f"{where}: nothing damps the hanging oscillation (beam.damping_ratio and {ropes} are 0), "
                f"so its cycles never end and the damage grows with the time followed; counted over "
                f"{lr.followed:g} s after lift-off (analysis.duration). Give the damping inputs"
            )
        else:
            out.append(
                f"{where}: the hanging oscillation still adds more than {100 * TAIL_SHARE:g} % of the "
                f"lift's damage after {lr.followed:g} s (the cap); the damage is a lower bound. "
                "More damping (beam.damping_ratio, rope.damping) ends it sooner"
            )
    return out
