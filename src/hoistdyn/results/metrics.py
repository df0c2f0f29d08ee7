"""Reported quantities: D1, D2, D3, F, phi1 (eq. 32), phi2 (eq. 33), ranges, and the lift-off physics' own.

One implementation for one case or many: every quantity is a maximum (or minimum) over the
engine's segments of a read-out of the closed form (or of the RK4 solution), found by the
guaranteed searches of :mod:`hoistdyn.engine.search`, so no peak is missed whatever the output step.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..engine.loop import Run
from ..engine.search import maximize, maximize_field
from ..model.case import Case
from ..model.modes import BeamModes
from ..model.regimes import Functional
from ..model.statics import (
    hanging_rope_forces,
    hanging_static_deflection,
    point_load_peak,
    self_weight_deflection,
    self_weight_moment,
    static_design_moment,
)
from .girder import field_shapes, moment_field


class _Peak:
    """Running extremum of a quantity over segments, per case: value and the time it occurs."""

    def __init__(self, shape, sign: float):
        self.sign = sign
        self.value = np.full(shape, -np.inf)
        self.time = np.full(shape, np.nan)
        self.where = np.full(shape, np.nan)

    def merge(self, cases, value, time, where=None):
        better = value > self.value[cases]
        self.value[cases] = np.where(better, value, self.value[cases])
        self.time[cases] = np.where(better, time, self.time[cases])
        if where is not None:
            self.where[cases] = np.where(better, where, self.where[cases])

    @property
    def result(self) -> NDArray:
        v = self.sign * self.value
        return np.where(np.isfinite(self.value), v, np.nan)


#: the girder's peak search starts from x lines this many per mode, at least FIELD_LINES (and the
#: carriages): they set its cost, not its result (bench/search_settings.py)
FIELD_LINES_PER_MODE, FIELD_LINES = 4, 17


def _field_x(modes: BeamModes) -> NDArray:
    """Initial x lines for the girder's peak search: ends, carriages, and an even grid."""
    lines = max(FIELD_LINES, FIELD_LINES_PER_MODE * modes.n + 1)
    return np.union1d(np.linspace(0.0, modes.span, lines), modes.carriage_positions)


def _rope_force_sum(sys) -> Functional:
    """F1 + F2 (eq. 33's hoist load) as one read-out."""
    return sys.rope_force().summed()


#: what ``quantities="phi2"`` reports: the hoist load alone (a Monte Carlo of phi2 needs no more)
PHI2_KEYS = ("lift_off_time", "max_rope_force_sum", "phi2")


def summary_columns(
    run: Run, cases: Sequence[Case], modes: BeamModes, quantities: str = "all"
) -> dict[str, NDArray]:
    """The summary quantities of the cases of ``run`` as arrays over the cases (NaN where a case failed).

    ``quantities = "phi2"``: only :data:`PHI2_KEYS`, by the same read-out and peak search (about
    four times faster: no girder field, no other read-outs).
    """
    if quantities == "phi2":
        return _phi2_columns(run)
    md = run.model
    B, n = md.B, md.n
    ncar = md.carriage_modes.shape[1]
    peaks = {
        "disp": _Peak((B, ncar), 1.0),  # |carriage displacement|
        "rope_max": _Peak((B, 2), 1.0),
        "rope_min": _Peak((B, 2), -1.0),  # after lift-off
        "fsum": _Peak(B, 1.0),
        "react": _Peak((B, 2), 1.0),
        "vmin": _Peak(B, -1.0),
        "vmax": _Peak(B, 1.0),
        "amin": _Peak(B, -1.0),
        "amax": _Peak(B, 1.0),
        "d3": _Peak(B, 1.0),
        "total": _Peak(B, 1.0),
        "fsum_min": _Peak(B, -1.0),  # after a release
        "ymin": _Peak(B, -1.0),  # payload rise after lift-off
        "moment": _Peak(B, 1.0),  # |M(x, t)| of the ropes' loads
        "moment_total": _Peak(B, 1.0),  # with the self-weight
    }
    angle_integral = np.zeros(B)
    paper = md.formulation == "paper"
    shapes, norms = field_shapes(modes)
    static = self_weight_deflection(cases[0])
    mshapes, mnorms = moment_field(modes, cases[0], (shapes, norms))
    x_lines = _field_x(modes)
    knots = modes.carriage_positions  # where the fields' x-derivatives may jump
    released = run.release_time if run.release_time is not None else np.full(B, np.nan)
    first_slack = np.full((B, 2), np.nan)
    # every segment's read-outs in one family, so each search runs once over all of them
    fams, qfams, mfams, offsets, wanted = [], [], [], [0], []
    for seg in run.segments:
        sys, sol = seg.system, seg.solution
        cd = sys.carriage_displacement()
        F = sys.rope_force()
        fsum = _rope_force_sum(sys)
        vel = sys.coordinate(n, 1, md.length[seg.cases])
        rise = sys.coordinate(n, 0, md.length[seg.cases])
        ang = sys.coordinate(n + 1, 0, 1.0)
        # each read-out with the regimes in which it counts (elsewhere it is not searched: -inf)
        lift, every = seg.lifting, np.ones(len(seg.cases), bool)
        after_release = seg.t0 >= released[seg.cases]  # NaN (no release): False
        use_f = lift if paper else every  # eq. 33 of the paper form: the lifting phase
        reads = [
            (cd, every),
            (-cd, every),
            (F, every),
            (-F, lift),
            (fsum, use_f),
            (sys.support_reaction(), every),
            (-vel, lift),
            (vel, lift),
            (-ang, lift),
            (ang, lift),
            (-fsum, after_release),
            (-rise, lift),
        ]
        fams.append(sol.family(Functional.stack([r for r, _ in reads])))
        wanted.append(np.concatenate([np.repeat(when[:, None], r.F, axis=1) for r, when in reads], axis=1))
        qfams.append(sol.family(sys.coordinate_block(n)))
        mfams.append(sol.family(Functional.stack([sys.coordinate_block(n), sys.girder_load()])))
        offsets.append(offsets[-1] + len(seg.cases))
        angle_integral[seg.cases] += np.where(seg.lifting, sol.family(ang).integral()[:, 0], 0.0)
    if run.segments:
        kind = type(fams[0])
        groups = np.concatenate([seg.cases for seg in run.segments])
        val_all, tau_all = maximize(
            kind.concat(fams), groups=np.where(np.concatenate(wanted), groups[:, None], -1)
        )
        fv_all, fx_all, ft_all = maximize_field(
            kind.concat(qfams), shapes, norms, x_lines, [False, True], static, groups=groups, kinks=knots
        )
        mv_all, mx_all, mt_all = maximize_field(
            kind.concat(mfams),
            mshapes,
            mnorms,
            x_lines,
            [False, True],
            self_weight_moment(cases[0]),
            groups=groups,
            kinks=knots,
        )
    for k, seg in enumerate(run.segments):
        rows, lift = seg.cases, seg.lifting
        part = slice(offsets[k], offsets[k + 1])
        val, t = val_all[part], seg.t0[:, None] + tau_all[part]
        d = np.maximum(val[:, :ncar], val[:, ncar : 2 * ncar])
        dt = np.where(val[:, :ncar] >= val[:, ncar : 2 * ncar], t[:, :ncar], t[:, ncar : 2 * ncar])
        peaks["disp"].merge(rows, d, dt)
        c = 2 * ncar
        # (a read-out that does not count in this regime comes back as -inf)
        peaks["rope_max"].merge(rows, val[:, c : c + 2], t[:, c : c + 2])
        peaks["rope_min"].merge(rows, val[:, c + 2 : c + 4], t[:, c + 2 : c + 4])
        peaks["fsum"].merge(rows, val[:, c + 4], t[:, c + 4])
        peaks["react"].merge(rows, val[:, c + 5 : c + 7], t[:, c + 5 : c + 7])
        for i, name in enumerate(("vmin", "vmax", "amin", "amax")):
            peaks[name].merge(rows, val[:, c + 7 + i], t[:, c + 7 + i])
        for i, taut in enumerate(md.taut(seg.regime)):  # (linear ropes: always taut)
            if not taut:  # the first instant each rope is slack after lift-off
                first_slack[rows, i] = np.where(
                    lift, np.fmin(first_slack[rows, i], seg.t0), first_slack[rows, i]
                )
        peaks["fsum_min"].merge(rows, val[:, c + 11], t[:, c + 11])
        peaks["ymin"].merge(rows, val[:, c + 12], t[:, c + 12])
        # the girder: largest |y(x, t)|, dynamic and with the self-weight
        fv, fx, ft = fv_all[part], fx_all[part], ft_all[part]
        peaks["d3"].merge(rows, fv[:, 0], seg.t0 + ft[:, 0], fx[:, 0])
        peaks["total"].merge(rows, fv[:, 1], seg.t0 + ft[:, 1], fx[:, 1])
        mv, mx, mt = mv_all[part], mx_all[part], mt_all[part]
        peaks["moment"].merge(rows, mv[:, 0], seg.t0 + mt[:, 0], mx[:, 0])
        peaks["moment_total"].merge(rows, mv[:, 1], seg.t0 + mt[:, 1], mx[:, 1])
    t1 = run.lift_off_time
    tend = run.end_time
    z1 = run.lift_off_state[:, 0, :n]
    zd1 = run.lift_off_state[:, 1, :n]
    lb = md.length[:, None]
    weight = md.M * md.Omega2 * md.force
    d3 = peaks["d3"].result
    x3 = peaks["d3"].where
    ys = hanging_static_deflection(cases, x3)
    fmax = peaks["fsum"].result
    rope_min, rope_max = peaks["rope_min"].result, peaks["rope_max"].result
    if md.tension_only:  # F = max(0, k s + c s'): only roundoff at a slackening instant is below 0
        rope_min, rope_max = np.maximum(rope_min, 0.0), np.maximum(rope_max, 0.0)
    wound = np.array(
        [float(dr.piece_at(te, sw)[0].at(te)) for dr, te, sw in zip(run.drives, tend, run.drive_switch)]
    )
    l0 = np.array([[cs.carriage[i].rope.length for i in cs.roped_carriages] for cs in cases])
    ok = np.array([e is None for e in run.errors])
    fmin_rel = peaks["fsum_min"].result
    if md.tension_only:
        fmin_rel = np.maximum(fmin_rel, 0.0)
    cols = {
        "modes": np.full(B, n),
        "frequencies_hz": np.broadcast_to(modes.frequencies_hz, (B, n)),
        "carriage_positions": np.broadcast_to(modes.carriage_positions, (B, ncar)),
        "lift_off_time": t1,
        "carriage_displacement_at_lift_off": lb * z1 @ modes.at_carriages.T,
        "carriage_velocity_at_lift_off": lb * zd1 @ modes.at_carriages.T,
        "max_carriage_displacement": peaks["disp"].result,
        "max_beam_deflection": d3,
        "max_beam_deflection_position": x3,
        "max_beam_deflection_time": peaks["d3"].time,
        "total_max_beam_deflection": peaks["total"].result,
        "static_deflection": ys,
        # the girder's bending moment (sagging positive) and stress, see hoistdyn.results.girder
        "max_bending_moment": peaks["moment"].result,
        "max_bending_moment_position": peaks["moment"].where,
        "max_bending_moment_time": peaks["moment"].time,
        "static_bending_moment": point_load_peak(
            modes.span,
            modes.carriage_positions[list(cases[0].roped_carriages)],
            np.array([hanging_rope_forces(cs) for cs in cases]),
        ),
        # (a batch shares girder, carriages and gravity)
        "self_weight_bending_moment": np.full(B, static_design_moment(cases[0])),
        "total_max_bending_moment": peaks["moment_total"].result,
        "total_max_bending_moment_position": peaks["moment_total"].where,
        "total_max_bending_moment_time": peaks["moment_total"].time,
        "max_bending_stress": peaks["moment_total"].result / _section_moduli(cases),
        "max_rope_force_sum": fmax,
        "max_rope_force_sum_time": peaks["fsum"].time,
        "max_rope_force": rope_max,
        "max_rope_force_time": peaks["rope_max"].time,
        # each hoist sized on its own rope: its largest force over its share of the hanging load
        "phi2_per_rope": rope_max / np.array([hanging_rope_forces(cs) for cs in cases]),
        "min_rope_force": rope_min,
        # a slack rope's least force, 0, lasts an interval: its time is the first slack instant
        "min_rope_force_time": np.where(
            md.tension_only & (rope_min <= 0) & np.isfinite(first_slack), first_slack, peaks["rope_min"].time
        ),
        # a slack flag per rope: it went slack after lift-off (tension-only ropes)
        "rope_went_slack": np.isfinite(first_slack).astype(float),
        "phi1": d3 / ys,
        "phi2": fmax / weight,
        # (the payload's centre, from its rest on the ground; below 0: through the ground)
        "min_payload_rise": peaks["ymin"].result,
        "payload_velocity_range": np.stack([peaks["vmin"].result, peaks["vmax"].result], axis=1),
        "payload_angle_range_deg": np.degrees(np.stack([peaks["amin"].result, peaks["amax"].result], axis=1)),
        "payload_angle_mean_deg": np.degrees(angle_integral / (tend - t1)),
        "support_lift_off_times": run.support_lift_off_times,
        "landings": run.landings.astype(float),
        "first_landing_time": run.first_landing_time,
        "slack_events": run.slack_events.astype(float),
        "max_support_reaction": np.max(peaks["react"].result, axis=1),
        "release_time": released,
        "min_rope_force_sum_after_release": fmin_rel,
        # EN 13001-2 4.2.2.3: the least hoist load after the release over the whole payload's weight
        "phi3": fmin_rel / weight,
        "rope_length_change": np.max(wound[:, None] * md.length[:, None] / l0, axis=1),
    }
    for k, v in cols.items():
        v = np.array(v, float)
        v[~ok] = np.nan
        cols[k] = v
    return cols


def _section_moduli(cases: Sequence[Case]) -> NDArray:
    """W [m^3] per case; NaN where the case gives none (then no stress is reported)."""
    return np.array([np.nan if (w := cs.beam.elastic_section_modulus) is None else w for cs in cases])


def _phi2_columns(run: Run) -> dict[str, NDArray]:
    md = run.model
    peak = _Peak(md.B, 1.0)
    if run.segments:
        fams = [seg.solution.family(_rope_force_sum(seg.system)) for seg in run.segments]
        groups = np.concatenate([seg.cases for seg in run.segments])
        if md.formulation == "paper":  # eq. 33 of the paper form: the lifting phase
            groups = np.where(np.concatenate([seg.lifting for seg in run.segments]), groups, -1)
        val_all, tau_all = maximize(type(fams[0]).concat(fams), groups=groups)
        start = 0
        for seg in run.segments:  # (the regimes left out above come back as -inf)
            part = slice(start, start + len(seg.cases))
            start = part.stop
            peak.merge(seg.cases, val_all[part, 0], seg.t0 + tau_all[part, 0])
    fmax = peak.result
    ok = np.array([e is None for e in run.errors])
    cols = {
        "lift_off_time": run.lift_off_time,
        "max_rope_force_sum": fmax,
        "phi2": fmax / (md.M * md.Omega2 * md.force),
    }
    return {k: np.where(ok, np.asarray(v, float), np.nan) for k, v in cols.items()}


#: summary keys with one entry per carriage, in case order (D1, D2, ... are 1-based)
CARRIAGE_KEYS = (
    "carriage_positions",
    "max_carriage_displacement",
    "carriage_displacement_at_lift_off",
    "carriage_velocity_at_lift_off",
)
#: summary keys that are counts (ints in the JSON), flags (bools) and ones that may be absent (None)
INTEGER_KEYS = ("modes", "landings", "slack_events")
BOOL_KEYS = ("rope_went_slack",)
OPTIONAL_KEYS = (
    "first_landing_time",
    "release_time",
    "min_rope_force_sum_after_release",
    "phi3",
    "max_bending_stress",
)


def column_row(cols: dict[str, NDArray], b: int) -> dict:
    """Case ``b`` of summary columns as the dict of ``hoistdyn run --json``."""
    out = {}
    for name, v in cols.items():
        x = v[b]
        if np.ndim(x) and name in BOOL_KEYS:
            out[name] = [None if np.isnan(e) else bool(e) for e in x]
        elif np.ndim(x):
            out[name] = (
                [float(e) for e in x[~np.isnan(x)]] if name == "frequencies_hz" else [float(e) for e in x]
            )
        elif name in INTEGER_KEYS:
            out[name] = None if np.isnan(x) else int(x)
        elif name in OPTIONAL_KEYS and np.isnan(x):
            out[name] = None
        else:
            out[name] = float(x)
    return out
