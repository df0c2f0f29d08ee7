"""The girder's fields as modal expansions: the deflection's mode shapes and the bending moment M(x, t)
with its static correction (the closed-form statics are :mod:`hoistdyn.model.statics`).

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

from ..model.case import Case
from ..model.modes import BeamModes
from ..model.statics import point_load_moment


def moment_field(modes: BeamModes, case: Case, mode_shapes=None, norms: bool = True):
    """The shapes and sup norms of M(x, t) = Z(x)^T [q(t), F_1(t), F_2(t)] for :func:`maximize_field`.

    Columns: the n modal moments EI y_j''(x) and one static correction per roped carriage (see the
    module). Returns (shapes, norms) in the form of :func:`field_shapes`, whose result for ``modes``
    may be passed as ``mode_shapes``; ``norms=False``: (shapes, None), without the norms' grids.
    """
    L, ei = modes.span, case.beam.bending_stiffness
    if mode_shapes is None:
        mode_shapes = field_shapes(modes) if norms else (_physical_shapes(modes), None)
    shapes, sup = mode_shapes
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

    if not norms:
        return field, None
    s0, s1, s2, s3, s4 = sup
    # sup |EI y_j^(k+2)|, k = 0..4 (y^(k+4) = beta^4 y^(k) between the masses)
    m0, m1, m2, m3, m4 = ei * s2, ei * s3, ei * s4, ei * beta4 * s1, ei * beta4 * s2
    # the corrections' g' is a unit load's shear, at most 1; g'' = g''' = g'''' = 0 off the loads
    c1, c2, c3, c4 = 1.0 + np.abs(w) @ m1, np.abs(w) @ m2, np.abs(w) @ m3, np.abs(w) @ m4
    grid = np.union1d(np.linspace(0, L, 2001), modes.carriage_positions)
    h = float(np.max(np.diff(grid)))
    c0 = np.abs(field(grid)[0][:, len(m0) :]).max(axis=0) + h**2 / 8 * c2
    return field, tuple(np.r_[m, c] for m, c in ((m0, c0), (m1, c1), (m2, c2), (m3, c3), (m4, c4)))


def _physical_shapes(modes: BeamModes):
    """x -> [l_b Y_j^(k)(x / l_b) / l_b^k for k in orders]: the physical mode shapes' derivatives."""
    L = modes.span

    def shapes(x, orders=(0,)):
        parts = modes.shapes(np.asarray(x, float), tuple(orders))
        return [L * Y / L**k for Y, k in zip(parts, orders)]

    return shapes


def field_shapes(modes: BeamModes):
    """Physical mode shapes l_b Y_j(x / l_b) and x-derivatives, and their sup norms over the span.

    Returns (shapes, norms), norms = sup |Y_j^(k)| for k = 0..4, (n,) each. Those of Y and Y'', and
    of Y' and Y''', come from a fine grid plus the interpolation margin h^2/8 sup|f''|, with
    Y^(k+4) = beta^4 Y^(k) between the masses (eq. 4), each pair solved together so the margins are
    rigorous. Y''' jumps at a carriage: the grid holds both of its one-sided values there.
    """
    L = modes.span
    shapes = _physical_shapes(modes)
    a = modes.carriage_positions
    eps = 1e-12 * L
    grid = np.union1d(np.linspace(0, L, 2001), a)
    Y, Y1, Y2, Y3 = shapes(grid, (0, 1, 2, 3))
    # a carriage's own point gives the right-hand value of Y'''; just left of it, the left-hand one
    # (off by at most eps sup|Y''''|, added below)
    left = np.abs(shapes(np.clip(a - eps, 0, L), (3,))[0]).max(axis=0) if len(a) else 0.0
    h = float(np.max(np.diff(grid)))
    beta4 = (modes.beta / L) ** 4
    c1, c2 = h**2 / 8, h**2 / 8 * beta4

    def pair(low, high):
        """sup |g| and sup |g''| from their grid maxima, with g'''' = beta^4 g between the masses."""
        s_low = (low + c1 * high) / (1 - c1 * c2)
        return s_low, high + c2 * s_low

    s0, s2 = pair(np.abs(Y).max(axis=0), np.abs(Y2).max(axis=0))
    s1, s3 = pair(np.abs(Y1).max(axis=0), np.maximum(np.abs(Y3).max(axis=0), left))
    return shapes, (s0, s1, s2, s3 + eps * beta4 * s0, beta4 * s0)
