"""The girder's bending moment M(x, t): closed-form statics and the modal field with its static correction.

Sign: sagging positive (M = EI y'' with the deflection y negative down), so the moment of the payload
and of the self-weight are both positive.

The moment of a truncated modal expansion converges slowly (like 1/j^2 under point loads, against 1/j^4
for the deflection). The modes left out respond quasi-statically to the rope loads, so the field adds
their static share, ``sum_i F_i(t) [g(x, a_i) - g_n(x, a_i)]``: the exact influence line of a point load
minus that of the n modes kept (the mode-acceleration correction). The result is exact in statics
whatever n, and its dynamic part is that of the n modes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import PPoly

from .case import Case
from .modes import BeamModes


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
    from .metrics import hanging_rope_forces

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


def moment_field(modes: BeamModes, case: Case, field_shapes=None):
    """The shapes and sup norms of M(x, t) = Z(x)^T [q(t), F_1(t), F_2(t)] for :func:`maximize_field`.

    Columns: the n modal moments EI y_j''(x) and one static correction per roped carriage (see the
    module). Returns (shapes, norms) in the form of :func:`hoistdyn.metrics.field_shapes`, whose
    result for ``modes`` may be passed as ``field_shapes``.
    """
    if field_shapes is None:
        from .metrics import field_shapes as deflection_field

        field_shapes = deflection_field(modes)
    L, ei = modes.span, case.beam.bending_stiffness
    shapes, (s0, s1, s2, s3, s4) = field_shapes
    beta4 = (modes.beta / L) ** 4
    roped = list(case.roped_carriages)
    a = modes.carriage_positions[roped]
    # the n modes' static response to a unit downward load at carriage i:
    # q_j = -Y_j(xi_i) / (omega_j^2 rho A l^2)
    w = -modes.at_carriages[roped] / (modes.angular_frequencies**2 * case.beam.mass_per_length * L**2)

    def field(x, orders=(0,)):
        x = np.asarray(x, float)
        influence = [point_load_moment(L, [ai], [1.0], x) for ai in a]  # (g, g'); g'' = 0 off the load
        out = []
        for o, m in zip(orders, shapes(x, tuple(o + 2 for o in orders))):
            m = ei * m
            g = np.stack([gi[o] if o < 2 else np.zeros_like(x) for gi in influence], axis=-1)
            out.append(np.concatenate([m, g - m @ w.T], axis=-1))
        return out

    # sup |EI y_j^(k+2)|, k = 0..4 (y^(k+4) = beta^4 y^(k) between the masses)
    m0, m1, m2, m3, m4 = ei * s2, ei * s3, ei * s4, ei * beta4 * s1, ei * beta4 * s2
    # the corrections' g' is a unit load's shear, at most 1; g'' = g''' = g'''' = 0 off the loads
    c1, c2, c3, c4 = 1.0 + np.abs(w) @ m1, np.abs(w) @ m2, np.abs(w) @ m3, np.abs(w) @ m4
    grid = np.union1d(np.linspace(0, L, 2001), modes.carriage_positions)
    h = float(np.max(np.diff(grid)))
    c0 = np.abs(field(grid)[0][:, len(m0) :]).max(axis=0) + h**2 / 8 * c2
    return field, tuple(np.r_[m, c] for m, c in ((m0, c0), (m1, c1), (m2, c2), (m3, c3), (m4, c4)))
