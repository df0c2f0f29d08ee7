"""From dimensional cases to the non-dimensional kernel data (eq. 2, 5, 20, 26; LIFT-OFF-PHYSICS).

:func:`crane_model` stacks many cases that share the girder (and so its modes) into one
:class:`~hoistdyn.model.regimes.CraneModel`; :func:`drive` gives each case's hoist profile.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import lru_cache

import numpy as np

from .case import Case
from .drive import Drive
from .modes import BeamModes
from .regimes import CraneModel


def crane_model(cases: Sequence[Case], modes: BeamModes) -> CraneModel:
    """The kernel data of ``cases`` (same girder, carriages, ground model, formulation) as one batch."""
    c0 = cases[0]
    lb = c0.beam.span
    rho_a = c0.beam.mass_per_length
    fs = rho_a * lb**2  # force unit
    B = len(cases)
    roped = [cs.roped_carriages for cs in cases]
    ropes = [[cs.carriage[i].rope for i in r] for cs, r in zip(cases, roped)]
    k = np.array([[r.spring_rate for r in rs] for rs in ropes])
    c = np.array([[r.damping for r in rs] for rs in ropes])
    slack = np.array([[r.slack for r in rs] for rs in ropes])
    arms = np.array([cs.arms for cs in cases])
    g = np.array([cs.analysis.gravity for cs in cases])
    m = np.array([cs.payload.mass for cs in cases])
    J = np.array([cs.payload.rotary_inertia for cs in cases])
    kind = c0.ground.kind
    extra = {}
    if kind != "release":
        xs = np.array([cs.ground.supports for cs in cases])
        xc = np.array([cs.payload.centre for cs in cases])
        extra["support_arms"] = (xc[:, None] - xs) / lb
        # static reactions of the payload standing on its supports: lever rule
        ra = m * g * (xs[:, 1] - xc) / (xs[:, 1] - xs[:, 0])
        react = np.stack([ra, m * g - ra], axis=1)
        if kind == "compliant":
            kg = np.array([cs.ground.stiffness for cs in cases])
            extra["Kg"] = kg / (rho_a * lb)
            extra["Cg"] = np.array([cs.ground.damping or 0.0 for cs in cases]) / (rho_a * lb)
            extra["delta0"] = react / kg[:, None] / lb
        else:
            extra["restitution"] = np.array([cs.ground.restitution or 0.0 for cs in cases])
    rope_idx = [list(r) for r in roped]
    at = modes.at_carriages
    return CraneModel(
        omega=np.broadcast_to(modes.angular_frequencies, (B, modes.n)).copy(),
        zeta=np.array([cs.beam.damping_ratio for cs in cases]),
        rope_modes=np.stack([at[r] for r in rope_idx]),
        carriage_modes=np.broadcast_to(at, (B, *at.shape)).copy(),
        K=k / (rho_a * lb),
        C=c / (rho_a * lb),
        slack=slack / lb,
        M=m / (rho_a * lb),
        J=J / (rho_a * lb**3),
        Omega2=g / lb,
        arms=arms / lb,
        length=np.full(B, lb),
        force=np.full(B, fs),
        ground=kind,
        tension_only=c0.analysis.tension_only,
        formulation=c0.analysis.formulation,
        **extra,
    )


def drive(case: Case) -> Drive:
    """The hoist profile of ``case``, speeds divided by the span (the kernel's length unit)."""
    h, lb = case.hoist, case.beam.span
    return Drive(
        speed=h.speed / lb,
        acceleration=None if h.acceleration is None else h.acceleration / lb,
        creep_speed=None if h.creep_speed is None else h.creep_speed / lb,
        creep_end=h.creep_end,
    )


def model_key(case: Case) -> tuple:
    """Cases with equal keys can share one batch: same girder and carriages (so modes), ground, ropes."""
    b = case.beam
    return (
        b.span,
        b.mass,
        b.bending_stiffness,
        tuple((c.position, c.mass) for c in case.carriage),
        case.roped_carriages,
        case.analysis.modes,
        case.analysis.formulation,
        case.analysis.tension_only,
        case.ground.kind,
        case.analysis.gravity,  # the self-weight's deflection and moment are the batch's
    )


def lift_off_bound(case: Case) -> float:
    """A time by which the payload must have left the ground [s], from the statics of the lift.

    The hoist must wind in the slack, then stretch the ropes in series with the girder's flexibility
    at the carriages (and lift the payload off a compliant ground) until they carry the weight: with
    every load on the stiffest path that is at most m g (1/k_min + sum_j |delta_ij|) per rope. Ten
    times that, wound in by the drive, plus ten of the slowest periods, cannot pass without lift-off.
    """
    roped = case.roped_carriages
    ropes = [case.carriage[i].rope for i in roped]
    L, ei = case.beam.span, case.beam.bending_stiffness
    u = sum(lift_off_stretch(case).values())
    t_wind = drive(case).time_to_wind(u / L)
    k_sum = sum(r.spring_rate for r in ropes)
    slow = 2 * np.pi * np.sqrt(case.payload.mass / k_sum) + 2 * np.pi * np.sqrt(
        case.beam.mass * L**3 / (np.pi**4 * ei)
    )
    return float(t_wind + 10 * slow + 1.0)


def lift_off_stretch(case: Case) -> dict[str, float]:
    """The hoist travel [m] that :func:`lift_off_bound` allows for, by what it winds in: the slack
    (``carriage[i].rope.slack``), ten times the weight's stretch of the softest rope
    (``rope.stiffness``), of the girder at the carriages (``beam.second_moment``) and of a compliant
    ground (``ground.stiffness``)."""
    roped = case.roped_carriages
    ropes = [case.carriage[i].rope for i in roped]
    mg = case.payload.mass * case.analysis.gravity
    flex = _flexibility(
        case.beam.span, case.beam.bending_stiffness, tuple(case.carriage[i].position for i in roped)
    )
    out = {
        "carriage[i].rope.slack": max(r.slack for r in ropes),
        "carriage[i].rope.stiffness": 10 * mg / min(r.spring_rate for r in ropes),
        "beam.second_moment": 10 * mg * flex,
    }
    if case.ground.kind == "compliant":
        out["ground.stiffness"] = 10 * mg / case.ground.stiffness
    return out


@lru_cache(maxsize=1024)
def _flexibility(span: float, ei: float, positions: tuple[float, ...]) -> float:
    """max_i sum_j |delta_ij|: the girder's static deflection at a roped carriage per unit loads [m/N]."""
    from .statics import point_load_deflection

    x = np.array(positions)
    return float(
        max(np.sum([np.abs(point_load_deflection(span, ei, [a], [1.0], x)[0]) for a in positions], axis=0))
    )
