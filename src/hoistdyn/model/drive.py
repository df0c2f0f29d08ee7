"""The hoist drive: rope wound in, u(t) = integral of the hoist speed (LIFT-OFF-PHYSICS, "Hoist drive").

From rest at t = 0 the speed moves at a constant ``acceleration`` towards its target: the creep
speed until the creep ends, then the rated speed. Without an acceleration every change of target is
a jump (the paper: full speed from t = 0). The creep may end at a given time (HD2) or at lift-off
(HD3); the latter is only known while the motion is being solved, so the profile is built for a
switch time that the engine supplies once it knows it.

Unit-free: speeds may be in m/s or divided by the span, as long as they agree.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class DrivePiece:
    """u(t) = u0 + v0 (t - start) + acceleration (t - start)^2 / 2 on [start, next piece)."""

    start: float
    u0: float
    v0: float
    acceleration: float

    def at(self, t):
        s = np.asarray(t, float) - self.start
        return self.u0 + self.v0 * s + 0.5 * self.acceleration * s**2

    def speed(self, t):
        return self.v0 + self.acceleration * (np.asarray(t, float) - self.start)


@dataclass(frozen=True)
class Drive:
    """Hoist drive profile: ``speed`` (rated), optional ``acceleration`` and creep.

    ``creep_end``: a time [s], ``"lift-off"`` (the switch time comes from the engine) or None.
    """

    speed: float
    acceleration: float | None = None
    creep_speed: float | None = None
    creep_end: float | str | None = None

    @property
    def creeps_until_lift_off(self) -> bool:
        return self.creep_speed is not None and self.creep_end == "lift-off"

    def pieces(self, switch: float | None = None) -> tuple[DrivePiece, ...]:
        """The profile from t = 0 as polynomial pieces; the last one lasts for ever.

        ``switch``: the end of the creep when it is "lift-off" (None while not yet known: the drive
        then creeps for ever).
        """
        return _pieces(self, switch)

    def _build(self, switch: float | None) -> tuple[DrivePiece, ...]:
        if self.creep_speed is None:
            targets = [(0.0, self.speed)]
        else:
            end = switch if self.creep_end == "lift-off" else self.creep_end
            targets = [(0.0, self.creep_speed)] + ([] if end is None else [(float(end), self.speed)])
        out: list[DrivePiece] = []
        u, v, t = 0.0, 0.0, 0.0
        for k, (start, target) in enumerate(targets):
            stop = targets[k + 1][0] if k + 1 < len(targets) else np.inf
            if start > t:  # the previous piece reaches this target change
                u, v = float(out[-1].at(start)), float(out[-1].speed(start))
                t = start
            if self.acceleration is None:
                out.append(DrivePiece(t, u, target, 0.0))
                v = target
                continue
            if v == target:
                out.append(DrivePiece(t, u, v, 0.0))
                continue
            a = self.acceleration if target > v else -self.acceleration
            ramp_end = t + (target - v) / a
            out.append(DrivePiece(t, u, v, a))
            if ramp_end < stop:
                piece = out[-1]
                u, v, t = float(piece.at(ramp_end)), target, ramp_end
                out.append(DrivePiece(t, u, v, 0.0))
        return tuple(_merge(out))

    def breakpoints(self, switch: float | None = None) -> np.ndarray:
        """Start times of the pieces after t = 0 (where the hoist acceleration changes)."""
        return np.array([p.start for p in self.pieces(switch)[1:]])

    def piece_at(self, t: float, switch: float | None = None) -> tuple[DrivePiece, float]:
        """The piece in force at ``t`` and the start of the next one (inf for the last)."""
        ps = self.pieces(switch)
        for k in range(len(ps) - 1, -1, -1):
            if ps[k].start <= t:
                return ps[k], (ps[k + 1].start if k + 1 < len(ps) else np.inf)
        return ps[0], ps[1].start if len(ps) > 1 else np.inf

    def wound_in(self, t, switch: float | None = None) -> np.ndarray:
        """u(t) on an array of times."""
        return self._evaluate(t, switch, speed=False)

    def speed_at(self, t, switch: float | None = None) -> np.ndarray:
        """Hoist speed du/dt on an array of times (right-continuous at jumps)."""
        return self._evaluate(t, switch, speed=True)

    def _evaluate(self, t, switch, speed: bool) -> np.ndarray:
        t = np.asarray(t, float)
        ps = self.pieces(switch)
        starts = np.array([p.start for p in ps])
        k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(ps) - 1)
        out = np.empty(t.shape)
        for j, p in enumerate(ps):
            sel = k == j
            if np.any(sel):
                out[sel] = p.speed(t[sel]) if speed else p.at(t[sel])
        return out

    def time_to_wind(self, u: float, switch: float | None = None) -> float:
        """The first time at which ``u`` of rope has been wound in (inf if never)."""
        for k, p in enumerate(ps := self.pieces(switch)):
            end = ps[k + 1].start if k + 1 < len(ps) else np.inf
            u_end = float(p.at(end)) if np.isfinite(end) else np.inf
            if u_end >= u or not np.isfinite(end):
                if p.acceleration == 0:
                    return p.start + (u - p.u0) / p.v0 if p.v0 > 0 else np.inf
                a, b, c = 0.5 * p.acceleration, p.v0, p.u0 - u
                disc = b * b - 4 * a * c
                if disc < 0:
                    return np.inf
                roots = [(-b + s * np.sqrt(disc)) / (2 * a) for s in (1.0, -1.0)]
                good = [r for r in roots if r >= -1e-15]
                return p.start + min(good) if good else np.inf
        return np.inf


@lru_cache(maxsize=4096)
def _pieces(drive: Drive, switch: float | None) -> tuple[DrivePiece, ...]:
    """The engine asks for a case's pieces at every regime change: build them once."""
    return drive._build(switch)


def _merge(pieces: list[DrivePiece]) -> list[DrivePiece]:
    """Drop zero-length pieces (a target change at the very moment a ramp ends)."""
    out: list[DrivePiece] = []
    for p in pieces:
        if out and p.start <= out[-1].start:
            out[-1] = p
        else:
            out.append(p)
    return out


class PieceTable:
    """The drive pieces of many cases side by side (start, u0, v0, acceleration: (B, P + 1) each,
    padded with pieces that start at inf), so that the piece in force is found for all cases at once.
    """

    def __init__(self, drives: list[Drive], switches: list):
        self.drives = drives
        self.start = np.full((len(drives), 1), np.inf)  # (update widens it to the most pieces + 1)
        self.coef = np.zeros((3, len(drives), 1))  # u0, v0, acceleration
        for b, s in enumerate(switches):
            self.update(b, s)

    def update(self, b: int, switch: float | None) -> None:
        """Case b's pieces for its creep end ``switch`` (grows the table if they are more)."""
        ps = self.drives[b].pieces(switch)
        if len(ps) >= self.start.shape[1]:
            grow = len(ps) + 1 - self.start.shape[1]
            self.start = np.pad(self.start, ((0, 0), (0, grow)), constant_values=np.inf)
            self.coef = np.pad(self.coef, ((0, 0), (0, 0), (0, grow)))
        self.start[b] = np.inf
        self.start[b, : len(ps)] = [p.start for p in ps]
        self.coef[:, b, : len(ps)] = np.array([(p.u0, p.v0, p.acceleration) for p in ps]).T

    def at(self, rows: NDArray, t: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
        """For cases ``rows`` at times t: the piece in force (its start, u0, v0, acceleration) and
        the start of the next one (inf after the last), as :meth:`Drive.piece_at` gives them."""
        start = self.start[rows]
        k = np.maximum(np.sum(start <= t[:, None], axis=1) - 1, 0)
        u0, v0, a = (c[rows, k] for c in self.coef)
        return start[np.arange(len(rows)), k], u0, v0, a, start[np.arange(len(rows)), k + 1]
