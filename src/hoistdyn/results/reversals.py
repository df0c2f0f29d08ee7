"""The girder's bending moment at fixed positions as the sequence of its turning points in time:
the load history a rainflow count needs (FATIGUE.md, "One lift's stress history").

The closed form is sampled finely enough to see every oscillation (a 24th of the shortest period,
plus every regime change) with its exact time derivative. Each interval over which dM/dt changes
sign holds an extremum, which safeguarded Newton steps on dM/dt (bisection where a step leaves the
bracket) find to roundoff. A kink (a rope going slack, a landing: dM/dt jumps at a regime change)
is an interval's end, and the more extreme of the refined point and the ends is kept.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .trajectory import Trajectory

#: at most this many safeguarded Newton steps on dM/dt = 0 in each bracket (from 1/24 of a period:
#: quadratic convergence after a bisection or two; they stop when every step is at roundoff)
NEWTON_STEPS = 10
#: samples per shortest period of the motion
SAMPLES_PER_PERIOD = 24


def sample_times(traj: Trajectory, end: float | None = None) -> NDArray:
    """Times from 0 to ``end`` (default: the end of the run) that resolve every oscillation,
    with every regime change among them."""
    end = traj.end_time if end is None else min(float(end), traj.end_time)
    h = traj.search_step() * 24 / SAMPLES_PER_PERIOD
    t = np.linspace(0.0, end, max(int(np.ceil(end / h)), 2) + 1)
    bounds = [a for a, _, _ in traj.regimes if 0 < a < end]
    return np.union1d(t, bounds)


def moment_turning_points(traj: Trajectory, positions: ArrayLike, end: float | None = None):
    """For each position x, (times, M) of the moment's turning points from t = 0 to ``end`` [s, N m],
    the first and last instants included, and the samples they were found from, (t, M (nt, nx));
    M is the ropes' share, as ``Trajectory.bending_moment``."""
    x = np.atleast_1d(np.asarray(positions, float))
    t = sample_times(traj, end)
    m, d = traj.bending_moment_rates(x, t, (0, 1))
    s = np.sign(d)
    brackets = []  # per position: (ia, ib, is_max)
    for j in range(len(x)):
        nz = np.flatnonzero(s[:, j])
        flip = np.flatnonzero(s[nz[1:], j] != s[nz[:-1], j]) if len(nz) > 1 else np.zeros(0, int)
        ia, ib = nz[flip], nz[flip + 1]
        brackets.append((ia, ib, s[ia, j] > 0))
    # every position's brackets refined together: one read of the moment's rates per Newton step
    col = np.concatenate([np.full(len(b[0]), j) for j, b in enumerate(brackets)]).astype(int)
    ia = np.concatenate([b[0] for b in brackets]).astype(int)
    ib = np.concatenate([b[1] for b in brackets]).astype(int)
    is_max = np.concatenate([b[2] for b in brackets]).astype(bool)
    a, b = t[ia], t[ib]
    tn = 0.5 * (a + b)
    rows = np.arange(len(tn))
    act = rows  # the brackets still refining
    for _ in range(NEWTON_STEPS):
        if not len(act):
            break
        d1, d2 = (v[np.arange(len(act)), col[act]] for v in traj.bending_moment_rates(x, tn[act], (1, 2)))
        # keep the bracket: left of a maximum dM/dt > 0, left of a minimum < 0
        left = (d1 > 0) == is_max[act]
        a[act], b[act] = np.where(left, tn[act], a[act]), np.where(left, b[act], tn[act])
        with np.errstate(divide="ignore", invalid="ignore"):
            step = tn[act] - d1 / d2
        inside = np.isfinite(step) & (step >= a[act]) & (step <= b[act])
        new = np.where(inside, step, 0.5 * (a[act] + b[act]))
        moved = np.abs(new - tn[act]) > 1e-15 * np.maximum(np.abs(new), 1.0)
        tn[act] = new
        act = act[moved]
    mn = traj.bending_moment(x, tn)[rows, col] if len(tn) else np.zeros(0)
    vals = np.stack([mn, m[ia, col], m[ib, col]], axis=1)
    cand = np.stack([tn, t[ia], t[ib]], axis=1)
    pick = np.where(is_max, vals.argmax(axis=1), vals.argmin(axis=1))
    out = []
    for j in range(len(x)):
        sel = col == j
        times = np.r_[t[0], cand[sel, pick[sel]] if sel.any() else [], t[-1]]
        values = np.r_[m[0, j], vals[sel, pick[sel]] if sel.any() else [], m[-1, j]]
        out.append((times, values))
    return out, (t, m)
