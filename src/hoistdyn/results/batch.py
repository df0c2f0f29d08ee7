"""Many cases through the one engine: grouped by girder (shared modes) and solved as batches.

:func:`solve_cases` runs the engine; :func:`summary_columns` and :func:`summaries` give the
summary quantities of every case (the sweeps' rows); ``simulate`` is the same path with one case.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from ..engine.loop import Run, run
from ..model.case import Case
from ..model.crane import crane_model, drive, lift_off_bound, model_key
from ..model.modes import BeamModes, beam_modes, with_bending_stiffness
from .metrics import CARRIAGE_KEYS, column_row
from .metrics import summary_columns as _columns

_MODES_CACHE: dict[tuple, tuple[float, BeamModes]] = {}


def girder_modes(case: Case) -> BeamModes:
    """The girder modes of a case (cached by the girder, carriages and mode count; EI rescales them)."""
    b = case.beam
    # EI is not in the key: it scales the frequencies only (a calibration or sweep of EI reuses
    # the kernel's roots and shapes)
    key = (b.span, b.mass, tuple((c.position, c.mass) for c in case.carriage), case.analysis.modes)
    if len(_MODES_CACHE) > 256:  # bounded: a sweep over carriage positions makes one entry per position
        _MODES_CACHE.clear()
    if key not in _MODES_CACHE:
        _MODES_CACHE[key] = (b.bending_stiffness, beam_modes(case))
    stiffness, modes = _MODES_CACHE[key]
    return modes if stiffness == b.bending_stiffness else with_bending_stiffness(modes, case)


def groups(cases: Sequence[Case]) -> dict[tuple, list[int]]:
    """Indices of the cases that can share one batch (same girder modes, ground model, ropes)."""
    out: dict[tuple, list[int]] = {}
    for i, c in enumerate(cases):
        out.setdefault(model_key(c), []).append(i)
    return out


def solve_group(
    cases: Sequence[Case], solver, modes: BeamModes | None = None, bounds: NDArray | None = None
) -> tuple[Run, BeamModes]:
    """One engine run for cases of one group (``bounds``: their :func:`lift_off_bound`, if known)."""
    modes = modes or girder_modes(cases[0])
    model = crane_model(cases, modes)
    drives = [drive(c) for c in cases]
    durations = np.array([c.analysis.duration for c in cases])
    bounds = np.array([lift_off_bound(c) for c in cases]) if bounds is None else np.asarray(bounds, float)
    if hasattr(solver, "prepare"):
        solver.prepare(model)
    return run(model, drives, durations, bounds, solver, _releases(cases, model)), modes


def _releases(cases: Sequence[Case], model) -> NDArray | None:
    """(B, 3) [delay s, M, J after the release] in the model's units; None when no case lets go."""
    if all(c.payload.release is None for c in cases):
        return None
    out = np.full((len(cases), 3), np.nan)
    for b, c in enumerate(cases):
        rel = c.payload.release
        if rel is not None:
            keep = 1.0 - rel.mass / c.payload.mass
            out[b] = (rel.at, model.M[b] * keep, model.J[b] * keep)
    return out


def summary_columns(
    cases: Sequence[Case], solver=None, quantities: str = "all", bounds: NDArray | None = None
) -> tuple[dict[str, NDArray], list]:
    """Summary quantities of ``cases`` as arrays in case order, and each case's error (or None).

    ``quantities``: "all", or "phi2" for the hoist load alone (:data:`hoistdyn.results.metrics.PHI2_KEYS`).
    ``bounds``: each case's :func:`hoistdyn.model.crane.lift_off_bound`, when the caller has it already.
    """
    from ..engine.exact import ExactSolver

    solver = solver or ExactSolver()
    parts = []
    errors: list = [None] * len(cases)
    for idx in groups(cases).values():
        group = [cases[i] for i in idx]
        r, modes = solve_group(group, solver, bounds=None if bounds is None else np.asarray(bounds)[idx])
        parts.append((idx, _columns(r, group, modes, quantities)))
        for i, e in zip(idx, r.errors):
            errors[i] = e
    out: dict[str, NDArray] = {}
    for name in parts[0][1] if parts else ():
        # groups may differ in mode or carriage count: narrower rows are padded with NaN
        width = max(np.shape(cols[name])[1:] for _, cols in parts)
        out[name] = np.full((len(cases), *width), np.nan)
        for idx, cols in parts:
            v = np.asarray(cols[name], float)
            out[name][(np.array(idx), *[slice(0, w) for w in v.shape[1:]])] = v
    return out, errors


def summaries(cases: Sequence[Case]) -> list[dict]:
    """``simulate(case).summary`` for every case (exact solver), batched over cases sharing modes."""
    cols, errors = summary_columns(cases)
    out = []
    for b, cs in enumerate(cases):
        d = {"case": cs.name, "formulation": cs.analysis.formulation, "solver": "exact"}
        d.update(column_row(cols, b))
        for key in CARRIAGE_KEYS:  # rows padded to the widest group
            d[key] = d[key][: len(cs.carriage)]
        d["error"] = errors[b]
        out.append(d)
    return out
