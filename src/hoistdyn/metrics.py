"""Reported quantities: D1, D2, D3, F, phi1 (eq. 32), phi2 (eq. 33) and the payload ranges.

Maxima are taken on a grid finer than the shortest period and then refined locally
on the continuous solution, so they do not depend on the output time step.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize, minimize_scalar

from .case import Case
from .trajectory import Trajectory


def static_deflection(case: Case, x: float, loads: NDArray) -> float:
    """Deflection [m] at ``x`` of the simply supported beam under downward point loads at the roped carriages.

    Closed form of the Euler-Bernoulli beam (independent of the modal expansion); negative is down.
    """
    lb, ei = case.beam.span, case.beam.bending_stiffness
    w = 0.0
    for i, P in zip(case.roped_carriages, loads):
        a = case.carriage[i].position
        lo, hi = (x, a) if x <= a else (lb - x, lb - a)  # mirror so that lo <= hi
        b = lb - hi
        w -= P * b * lo * (lb**2 - b**2 - lo**2) / (6 * ei * lb)
    return w


def hanging_rope_forces(case: Case) -> NDArray:
    """Rope forces of the payload hanging at rest: F1 = m g l2 / (l1 + l2), F2 = m g l1 / (l1 + l2)."""
    l1, l2 = case.arms
    mg = case.payload.mass * case.analysis.gravity
    return np.array([mg * l2, mg * l1]) / (l1 + l2)


def _grid(t0: float, t1: float, step: float) -> NDArray:
    n = max(int(np.ceil((t1 - t0) / step)), 2)
    return np.linspace(t0, t1, n + 1)


def time_extremum(
    f: Callable[[NDArray], NDArray], t0: float, t1: float, step: float, kind: str = "max", candidates: int = 4
) -> tuple[float, float]:
    """(t, value) of the largest (or smallest) value of scalar ``f(t)`` on [t0, t1]."""
    sign = 1.0 if kind == "max" else -1.0
    t = _grid(t0, t1, step)
    v = sign * f(t)
    best_t, best_v = t[np.argmax(v)], float(v.max())
    for k in np.argsort(v)[::-1][:candidates]:
        lo, hi = t[max(k - 1, 0)], t[min(k + 1, len(t) - 1)]
        res = minimize_scalar(
            lambda s: -sign * float(f(np.array([s]))[0]),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-10},
        )
        if -res.fun > best_v:
            best_t, best_v = float(res.x), float(-res.fun)
    return best_t, sign * best_v


def max_beam_deflection(traj: Trajectory, step: float, nx: int = 97) -> tuple[float, float, float]:
    """D3: largest |y(x, t)| over the span and the whole time, with its (x, t)."""
    lb = traj.case.beam.span
    x = np.union1d(np.linspace(0, lb, nx), traj.modes.carriage_positions)
    t = _grid(0.0, traj.end_time, step)
    y = np.abs(traj.beam_deflection(x, t))
    flat = np.argpartition(y, -6, axis=None)[-6:]  # the six largest samples: starting points
    it0, ix0 = np.unravel_index(int(flat[np.argmax(y.ravel()[flat])]), y.shape)
    best = (float(y[it0, ix0]), float(x[ix0]), float(t[it0]))

    def neg(p):
        xx, tt = np.clip(p[0], 0, lb), np.clip(p[1], 0, traj.end_time)
        return -abs(float(traj.beam_deflection(np.array([xx]), np.array([tt]))[0, 0]))

    for k in flat:
        it, ix = np.unravel_index(k, y.shape)
        res = minimize(
            neg,
            [x[ix], t[it]],
            method="Nelder-Mead",
            options={
                "xatol": 1e-9,
                "fatol": 1e-16,
                "initial_simplex": [[x[ix], t[it]], [x[ix] + lb / nx / 2, t[it]], [x[ix], t[it] + step / 2]],
            },
        )
        if -res.fun > best[0]:
            best = (
                float(-res.fun),
                float(np.clip(res.x[0], 0, lb)),
                float(np.clip(res.x[1], 0, traj.end_time)),
            )
    return best


def summarize(traj: Trajectory) -> dict:
    """The summary of ``hoistdyn run --json`` (SI units), as defined in the reading notes."""
    case, t1, tend = traj.case, traj.lift_off_time, traj.end_time
    h = traj.search_step()
    ncar = len(case.carriage)
    y0, v0 = traj.carriage_displacement(np.array([t1]))
    dmax = [
        max(
            abs(time_extremum(lambda t, i=i: traj.carriage_displacement(t)[0][:, i], 0.0, tend, h, k)[1])
            for k in ("min", "max")
        )
        for i in range(ncar)
    ]
    d3, x3, t3 = max_beam_deflection(traj, h)
    _, fmax = time_extremum(lambda t: traj.rope_forces(t).sum(axis=1), t1, tend, h)
    _, fmin_each = zip(
        *(time_extremum(lambda t, i=i: traj.rope_forces(t)[:, i], 0.0, tend, h, "min") for i in range(2))
    )
    vel = [time_extremum(lambda t: traj.payload_motion(t)[1], t1, tend, h, k)[1] for k in ("min", "max")]
    ang = [time_extremum(lambda t: traj.payload_motion(t)[2], t1, tend, h, k)[1] for k in ("min", "max")]
    tg = _grid(t1, tend, h / 4)
    ang_mean = float(np.trapezoid(traj.payload_motion(tg)[2], tg) / (tend - t1))
    ys = static_deflection(case, x3, hanging_rope_forces(case))
    weight = case.payload.mass * case.analysis.gravity
    return {
        "case": case.name,
        "formulation": case.analysis.formulation,
        "solver": case.analysis.solver,
        "modes": traj.modes.n,
        "frequencies_hz": traj.modes.frequencies_hz.tolist(),
        "lift_off_time": float(t1),
        "carriage_displacement_at_lift_off": y0[0].tolist(),
        "carriage_velocity_at_lift_off": v0[0].tolist(),
        "max_carriage_displacement": dmax,
        "max_beam_deflection": d3,
        "max_beam_deflection_position": x3,
        "max_beam_deflection_time": t3,
        "static_deflection": abs(ys),
        "max_rope_force_sum": fmax,
        "min_rope_force": [float(f) for f in fmin_each],
        "phi1": d3 / abs(ys),
        "phi2": fmax / weight,
        "payload_velocity_range": vel,
        "payload_angle_range_deg": np.degrees(ang).tolist(),
        "payload_angle_mean_deg": float(np.degrees(ang_mean)),
        "rope_length_change": max(
            case.hoist.speed * tend / case.carriage[i].rope.length for i in case.roped_carriages
        ),
    }
