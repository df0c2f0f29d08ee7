"""The girder's closed-form statics: bending moments, deflections and rope forces of static loads.

Every formula is that of a simply supported Euler-Bernoulli span (independent of the modal
expansion): point loads P at positions a, the uniform self-weight q = rho A g, and the payload
hanging at rest on its ropes. Sign: sagging moment positive, deflection negative down.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PPoly

from .case import Case


def hanging_rope_forces(case: Case) -> NDArray:
    """Rope forces of the payload hanging at rest: F1 = m g l2 / (l1 + l2), F2 = m g l1 / (l1 + l2)."""
    l1, l2 = case.arms
    mg = case.payload.mass * case.analysis.gravity
    return np.array([mg * l2, mg * l1]) / (l1 + l2)


def point_load_moment(span: float, positions, loads, x: NDArray) -> tuple[NDArray, NDArray]:
    """M and dM/dx (the shear) at x [m], simply supported span, downward point loads P at ``positions``.

    M = P x (L - a) / L left of the load, P a (L - x) / L right of it (closed form).
    """
    x = np.asarray(x, float)
    M, V = np.zeros_like(x), np.zeros_like(x)
    for a, P in zip(positions, loads):
        left = x <= a
        M += P * np.where(left, x * (span - a), a * (span - x)) / span
        V += P * np.where(left, span - a, -a) / span
    return M, V


def self_weight_moment(case: Case):
    """The moment of the girder's own weight and the carriages' weight, as the field searches take it.

    Returns (M, M', M'', sup|M''|, sup|M''''|, sup|M'''|) with M'' = -q (q = rho A g) between the
    carriages (so M''' = M'''' = 0 there). M, M' and M'' are :class:`scipy.interpolate.PPoly`: M is
    the quadratic it is between the carriages, from the closed form (the searches evaluate it on a
    few points at a time, often).
    """
    L, q = case.beam.span, case.beam.mass_per_length * case.analysis.gravity
    pos = [c.position for c in case.carriage]
    loads = [c.mass * case.analysis.gravity for c in case.carriage]

    def moment(x):
        M, V = point_load_moment(L, pos, loads, x)
        x = np.asarray(x, float)
        return M + q * x * (L - x) / 2, V + q * (L - 2 * x) / 2

    # M is quadratic between the loads: its Taylor coefficients at each piece's start, the shear
    # there the right-hand one (V' = -q on the piece, so it follows from V at the piece's middle)
    br = np.union1d([0.0, L], [a for a in pos if 0.0 < a < L])
    x0, h = br[:-1], np.diff(br)
    shear = moment(x0 + h / 2)[1] + q * h / 2
    pp = PPoly(np.stack([np.full_like(x0, -q / 2), shear, moment(x0)[0]]), br)
    return (pp, pp.derivative(1), pp.derivative(2), q, 0.0, 0.0)


def largest_static_moment(span: float, positions, loads, q: float = 0.0) -> float:
    """max_x M(x) under point loads and a uniform load q [N/m], exactly.

    M is concave, piecewise quadratic; its largest value is at a load or where the shear is zero.
    """
    pos = np.asarray(positions, float)
    P = np.asarray(loads, float)
    # shear just right of x: reactions minus the loads up to x
    nodes = np.union1d([0.0, span], pos)
    R = q * span / 2 + np.sum(P * (span - pos)) / span
    V = np.array([R - q * x - P[pos <= x].sum() for x in nodes[:-1]])
    # within a loaded-free stretch V falls by q per metre: zero at x + V / q
    stat = nodes[:-1] + (np.clip(V / q, 0.0, np.diff(nodes)) if q > 0 else 0.0)
    x = np.union1d(nodes, stat)
    M = point_load_moment(span, pos, P, x)[0] + q * x * (span - x) / 2
    return float(M.max())


def static_design_moment(case: Case, phi2: float = 0.0) -> float:
    """max_x [M_self-weight(x) + phi2 M_payload(x)] [N m], exactly: the girder's and the carriages'
    weight, plus phi2 times the hanging payload's rope shares at the roped carriages (phi2 = 0: the
    self-weight alone)."""
    g = case.analysis.gravity
    loads = {c.position: c.mass * g for c in case.carriage}
    for i, F in zip(case.roped_carriages, hanging_rope_forces(case)):
        loads[case.carriage[i].position] += phi2 * F
    return largest_static_moment(
        case.beam.span, list(loads), list(loads.values()), case.beam.mass_per_length * g
    )


def point_load_peak(span: float, positions, loads) -> NDArray:
    """max_x M(x) under downward point loads alone, for many load sets (B, k) -> (B,), exactly.

    M is piecewise linear between the loads and 0 at the supports: its largest value is at a load.
    """
    a = np.asarray(positions, float)
    G = np.stack([point_load_moment(span, [ai], [1.0], a)[0] for ai in a])  # G[i, j] = g(a_j, a_i)
    return (np.atleast_2d(np.asarray(loads, float)) @ G).max(axis=1)


def static_deflection(case: Case, x: float, loads: NDArray) -> float:
    """Deflection [m] at ``x`` of the simply supported beam under downward point loads at the roped carriages.

    Closed form of the Euler-Bernoulli beam (independent of the modal expansion); negative is down.
    """
    positions = [case.carriage[i].position for i in case.roped_carriages]
    return float(
        point_load_deflection(case.beam.span, case.beam.bending_stiffness, positions, loads, np.array([x]))[
            0
        ][0]
    )


def point_load_deflection(span: float, ei: float, positions, loads, x: NDArray) -> tuple[NDArray, NDArray]:
    """w, w' at x [m] under downward point loads P at ``positions`` (simply supported, closed form);
    w'' is M / EI (:func:`hoistdyn.model.statics.point_load_moment`)."""
    x = np.asarray(x, float)
    xs = x[..., None]  # every load at once: (..., loads)
    a, P = np.asarray(positions, float), np.asarray(loads, float)
    left = xs <= a
    # mirror the right part so the formula of the left part serves both
    u = np.where(left, xs, span - xs)
    b = np.where(left, span - a, a)
    c = P * b / (6 * ei * span)
    w = -(c * u * (span**2 - b**2 - u**2)).sum(axis=-1)
    w1 = -(np.where(left, c, -c) * (span**2 - b**2 - 3 * u**2)).sum(axis=-1)
    return w, w1


def self_weight_deflection(case: Case):
    """Static deflection of the girder under its own weight and the carriages' weight.

    Returns (w, w', w'', sup|w''|, |w^(4)|, sup|w'''|): |w^(4)| is q / EI between the carriages, and
    |w'''| = |V| / EI is at most the whole load over EI. w, w', w'' are
    :class:`scipy.interpolate.PPoly` (w is the quartic it is between the carriages).

    Closed forms: uniform load q = rho A g, w = -q x (L^3 - 2 L x^2 + x^3) / (24 EI); point loads as above.
    """
    ei = case.beam.bending_stiffness
    q = case.beam.mass_per_length * case.analysis.gravity
    # w is quartic between the carriages: w'' = M / EI, w''' = M' / EI, w'''' = -q / EI there, so its
    # Taylor coefficients at each piece's start come from the moment's (a PPoly) and w, w' there
    moment = self_weight_moment(case)[0]
    w0, w1 = _static_slope(*_static_loads(case), moment.x[:-1])
    c = moment.c  # (-q / 2, M', M) per piece
    w = PPoly(np.stack([c[0] / (12 * ei), c[1] / (6 * ei), c[2] / (2 * ei), w1, w0]), moment.x)
    # w'' = M / EI >= 0 (every load is downward): its sup is the largest moment, exactly
    s2 = static_design_moment(case) / ei
    return (
        w,
        w.derivative(1),
        w.derivative(2),
        s2,
        q / ei,
        (q * case.beam.span + sum(c.mass for c in case.carriage) * case.analysis.gravity) / ei,
    )


def self_weight_slope(case: Case, x: NDArray, hanging: bool = False) -> tuple[NDArray, NDArray]:
    """w and w' [m, -] at x of the girder under its own weight and the carriages' (closed forms);
    ``hanging``: with the hanging payload's rope forces as well."""
    return _static_slope(*_static_loads(case, hanging), x)


def _static_loads(case: Case, hanging: bool = False):
    """(span, EI, q, load positions, loads) of :func:`self_weight_slope`."""
    g = case.analysis.gravity
    pos = [c.position for c in case.carriage]
    loads = [c.mass * g for c in case.carriage]
    if hanging:
        pos += [case.carriage[i].position for i in case.roped_carriages]
        loads += list(hanging_rope_forces(case))
    return case.beam.span, case.beam.bending_stiffness, case.beam.mass_per_length * g, pos, loads


def _static_slope(L, ei, q, pos, loads, x) -> tuple[NDArray, NDArray]:
    x = np.asarray(x, float)
    w, w1 = point_load_deflection(L, ei, pos, loads, x)
    w = w - q * x * (L**3 - 2 * L * x**2 + x**3) / (24 * ei)
    w1 = w1 - q * (L**3 - 6 * L * x**2 + 4 * x**3) / (24 * ei)
    return w, w1


def hanging_static_deflection(cases: Sequence[Case], x: NDArray) -> NDArray:
    """|y_s| at x (one per case) under the hanging payload's rope forces (eq. 32), vectorised over cases."""
    c0 = cases[0]
    roped = c0.roped_carriages
    pos = np.array([[cs.carriage[i].position for i in cs.roped_carriages] for cs in cases])
    loads = np.array([hanging_rope_forces(cs) for cs in cases])
    ei = np.array([cs.beam.bending_stiffness for cs in cases])
    L = np.array([cs.beam.span for cs in cases])
    x = np.where(np.isfinite(x), x, 0.0)
    w = np.zeros(len(cases))
    for k in range(len(roped)):
        a, P = pos[:, k], loads[:, k]
        left = x <= a
        u = np.where(left, x, L - x)
        b = np.where(left, L - a, a)
        w -= P * b * u * (L**2 - b**2 - u**2) / (6 * ei * L)
    return np.abs(w)
