"""The measurable channels of a solved lift at any instants (:mod:`hoistdyn.model.channels`),
read from the trajectory's closed form: what a record's columns are compared with."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..model.channels import Channel
from .trajectory import Trajectory


def channel_values(traj: Trajectory, channels: Sequence[Channel], t: ArrayLike) -> NDArray:
    """Values (nt, len(channels)) in SI units at the times ``t`` [s from the drive's start]; before
    t = 0 the crane is at rest as at t = 0."""
    t = np.maximum(np.atleast_1d(np.asarray(t, dtype=float)), 0.0)
    out = np.empty((len(t), len(channels)))
    kinds = {c.kind for c in channels}
    forces = traj.rope_forces(t) if kinds & {"rope_force", "rope_force_sum"} else None
    carriages = traj.carriage_displacement(t)[0] if "carriage_displacement" in kinds else None
    supports = traj.support_reactions(t) if "support_reaction" in kinds else None
    at = sorted({c.position for c in channels if c.position is not None})
    deflection = traj.beam_deflection(at, t) if "beam_deflection" in kinds else None
    moment = traj.bending_moment(at, t) if "bending_moment" in kinds else None
    for j, c in enumerate(channels):
        if c.kind == "rope_force":
            out[:, j] = forces[:, c.index]
        elif c.kind == "rope_force_sum":
            out[:, j] = forces.sum(axis=1)
        elif c.kind == "carriage_displacement":
            out[:, j] = carriages[:, c.index]
        elif c.kind == "support_reaction":
            out[:, j] = supports[:, c.index]
        elif c.kind == "beam_deflection":
            out[:, j] = deflection[:, at.index(c.position)]
        else:
            out[:, j] = moment[:, at.index(c.position)]
    return out
