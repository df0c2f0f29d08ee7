"""Labelled time histories of a simulation as an :class:`xarray.Dataset`."""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..model.plausibility import DATASET_POSITIONS
from ..model.statics import self_weight_moment
from .options import OutputGrid
from .trajectory import Trajectory


def output_times(t1: float, t_end: float, step: float, events=()) -> np.ndarray:
    """0, step, ... up to t1, then t1 itself, then t1 + step, ... up to t_end; plus the event times
    (each regime change, so that a rope going slack or a support opening shows where it happens)."""
    pre = np.arange(0.0, t1, step)
    n = int(np.floor((t_end - t1) / step + 1e-9))
    lift = t1 + step * np.arange(n + 1)
    if lift[-1] < t_end - 1e-12:
        lift = np.append(lift, t_end)
    return np.union1d(np.concatenate([pre, lift]), np.asarray(events, float))


def carriage_coords(case) -> dict:
    """Carriage and rope coordinates, 1-based: carriages in case order, ropes left to right."""
    roped = case.roped_carriages
    return {
        "carriage": (
            "carriage",
            np.arange(1, len(case.carriage) + 1),
            {"long_name": "carriage (case order)"},
        ),
        "carriage_position": (
            "carriage",
            np.array([c.position for c in case.carriage]),
            {"units": "m", "long_name": "carriage distance from the left support"},
        ),
        "rope": ("rope", np.array([1, 2]), {"long_name": "rope (1 left, 2 right)"}),
        "rope_carriage": ("rope", np.array(roped) + 1, {"long_name": "carriage the rope hangs from"}),
    }


def to_dataset(traj: Trajectory, output: OutputGrid, positions: int = DATASET_POSITIONS) -> xr.Dataset:
    case = traj.case
    t1 = traj.lift_off_time
    t = output_times(t1, traj.end_time, output.step, [a for a, _, _ in traj.regimes])
    x = np.union1d(np.linspace(0.0, case.beam.span, positions), traj.modes.carriage_positions)
    yc, vc = traj.carriage_displacement(t)
    forces = traj.rope_forces(t)
    py, pv, th, thd = traj.payload_motion(t)
    q, _ = traj.generalized(t)
    lifting = t >= t1
    ground = case.ground.kind
    starts = np.array([a for a, _, _ in traj.regimes])
    which = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(starts) - 1)
    # each regime with its ropes as the model acts on them (linear ropes, whose taut flags the engine
    # does not track, always taut), once per regime
    md = traj.run.model
    acting = [r._replace(**dict(zip(("taut_1", "taut_2"), md.taut(r)))) for _, _, r in traj.regimes]
    regimes = [acting[k] for k in which]
    taut = np.array([r.taut for r in regimes], bool)
    contact = np.array([(r.hold, r.hold) if ground == "release" else r.contact for r in regimes], bool)

    def var(dims, data, units, long_name):
        return (dims, data, {"units": units, "long_name": long_name})

    ds = xr.Dataset(
        {
            "carriage_displacement": var(
                ("time", "carriage"), yc, "m", "carriage vertical displacement (up +)"
            ),
            "carriage_velocity": var(("time", "carriage"), vc, "m/s", "carriage vertical velocity"),
            "beam_deflection": var(
                ("time", "position"), traj.beam_deflection(x, t), "m", "beam deflection y(x, t), eq. 15"
            ),
            "bending_moment": var(
                ("time", "position"),
                traj.bending_moment(x, t),
                "N m",
                "girder bending moment M(x, t) of the ropes' loads (sagging +, without the self-weight)",
            ),
            "self_weight_bending_moment": var(
                ("position",),
                self_weight_moment(case)[0](x),
                "N m",
                "girder bending moment of its own weight and the carriages' weight",
            ),
            "rope_force": var(("time", "rope"), forces, "N", "rope force (tension +)"),
            "rope_force_sum": var(("time",), forces.sum(axis=1), "N", "F1 + F2"),
            "payload_displacement": var(("time",), py, "m", "payload centre rise y(t), eq. 23"),
            "payload_velocity": var(("time",), pv, "m/s", "payload centre velocity"),
            "payload_angle": var(
                ("time",), np.degrees(th), "deg", "payload rotation theta_c (clockwise +, left end up)"
            ),
            "payload_angular_velocity": var(("time",), np.degrees(thd), "deg/s", "payload angular velocity"),
            "modal_coordinate": var(("time", "mode"), q[:, : traj.modes.n], "1", "q_j(t), eq. 15"),
            "phase": var(("time",), np.where(lifting, "lifting", "pre-tensing"), "", "phase"),
            "rope_stretch": var(("time", "rope"), traj.rope_stretch(t), "m", "rope stretch s_i (slack: < 0)"),
            "rope_taut": var(("time", "rope"), taut, "", "rope taut (carries load)"),
            "support_reaction": var(
                ("time", "support"),
                traj.support_reactions(t),
                "N",
                "ground reaction on the support (release model: the holding force m g - F1 - F2)",
            ),
            "support_contact": var(("time", "support"), contact, "", "support on the ground"),
            "hoist_speed": var(("time",), traj.hoist_speed(t), "m/s", "hoist speed du/dt"),
            "regime": var(("time",), np.array([r.label(ground) for r in regimes]), "", "regime"),
        },
        coords={
            "time": ("time", t, {"units": "s", "long_name": "time from the start of pre-tensing"}),
            "lifting_time": (
                "time",
                np.where(lifting, t - t1, np.nan),
                {"units": "s", "long_name": "time since lift-off"},
            ),
            "position": ("position", x, {"units": "m", "long_name": "distance from the left support"}),
            **carriage_coords(case),
            "mode": ("mode", np.arange(1, traj.modes.n + 1)),
            "support": (
                "support",
                np.array(["a", "b"]),
                {"long_name": "payload support on the ground (a left of the centre, b right)"},
            ),
            "frequency": ("mode", traj.modes.frequencies_hz, {"units": "Hz"}),
        },
        attrs={
            "case": case.name,
            "formulation": case.analysis.formulation,
            "solver": case.analysis.solver,
            "lift_off_time": t1,
            "payload_weight": case.payload.mass * case.analysis.gravity,
            "ground_model": ground,
            "support_lift_off_times": list(map(float, traj.run.support_lift_off_times[traj.index])),
            "tension_only_ropes": int(traj.run.model.tension_only),
            "source": "hoistdyn",
        },
    )
    from .provenance import derived_inputs, provenance

    ds.attrs.update(provenance(case))
    ds.attrs.update(derived_inputs(case))
    ds.attrs["case_json"] = case.model_dump_json(exclude_none=True)  # the whole case, to rebuild it
    return ds


#: the girder positions of ``histories.csv`` besides the carriages': quarter, mid and three-quarter span
HISTORY_SPAN_FRACTIONS = (0.25, 0.5, 0.75)


def histories_table(ds: xr.Dataset):
    """The run's time histories as one flat table (a :class:`pandas.DataFrame`), one row per stored
    instant, SI units: ``time`` (s from the start of hoisting), ``rope_force_1/2`` and
    ``rope_force_sum`` (N, tension +), ``carriage_displacement_K`` (m, up +, case order),
    ``support_reaction_1/2`` (N), and ``beam_deflection@X`` (m) and ``bending_moment@X`` (N m) at
    each carriage and at the quarter, mid and three-quarter span (X in m as stored). The columns are
    the channels a measured record may hold (``histories.csv``)."""
    import pandas as pd

    cols = {"time": ds["time"].values}
    for r in ds["rope"].values:
        cols[f"rope_force_{r}"] = ds["rope_force"].sel(rope=r).values
    cols["rope_force_sum"] = ds["rope_force_sum"].values
    for c in ds["carriage"].values:
        cols[f"carriage_displacement_{c}"] = ds["carriage_displacement"].sel(carriage=c).values
    for k, s in enumerate(ds["support"].values):
        cols[f"support_reaction_{k + 1}"] = ds["support_reaction"].sel(support=s).values
    x = ds["position"].values
    span = float(x[-1])
    wanted = [*ds["carriage_position"].values, *(f * span for f in HISTORY_SPAN_FRACTIONS)]
    at = sorted({float(x[np.argmin(np.abs(x - w))]) for w in wanted})
    for name in ("beam_deflection", "bending_moment"):
        for xi in at:
            cols[f"{name}@{xi:g}"] = ds[name].sel(position=xi).values
    return pd.DataFrame(cols)
