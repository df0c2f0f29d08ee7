"""Calibration: the case's parameters fitted to a lift measured on a real crane, with uncertainties
(docs/calibration.md).

The fit is nonlinear least squares (``scipy.optimize.least_squares``, trust-region reflective with
bounds) on the simulated minus the measured channels at the record's instants, each channel divided
by its noise level. Every evaluation is the one engine: the central-difference columns of a
Jacobian are one batch of cases. The parameters are fitted as multiples of their scale (the start
value), so that a stiffness of 1e6 N/m and a damping ratio of 0.03 weigh alike.

Uncertainties are the linearised ones at the optimum: cov = s² (JᵀJ)⁻¹ with the residual variance
s² = Σr² / (n − p); a 95 % interval is value ± t(0.975, n − p) · standard error.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ..model.case import Case, CaseError, case_from_dict
from ..model.channels import Channel, parse_channel
from ..results.record import Record, RecordError, read_record
from ..results.simulate import AssumptionWarning, SimulationError
from .sweeps import ParameterPathError, _set, parse_path

#: the fitted shift of the record's clock (``--fit-time-offset``): the drive starts at this record time
TIME_OFFSET = "time_offset"
#: the scale of the time offset [s]
TIME_OFFSET_SCALE = 0.01
#: central-difference step of the Jacobian, in units of each parameter's scale (the engine's closed
#: form is accurate to ~1e-13: truncation ~h² and roundoff ~1e-13/h balance near 1e-5)
DIFFERENCE_STEP = 1e-5
#: a pair of parameters correlated above this cannot be told apart by the record
CORRELATION_LIMIT = 0.98
#: the largest fit: rows x channels x (2 p + 1) x iterations of channel values
MAX_FIT_VALUES = 5e9
#: the robust losses of ``scipy.optimize.least_squares``
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")
#: a record's channel this many times larger or smaller than the model's is in another unit
UNIT_FACTOR = 30.0


class CalibrationError(ValueError):
    """A fit that cannot be set up (a parameter, a bound, a noise level); the message names it."""


@dataclass(frozen=True)
class Parameter:
    """A fitted quantity: a case path (or :data:`TIME_OFFSET`), its start, bounds and scale."""

    path: str
    keys: tuple
    initial: float
    lower: float
    upper: float
    scale: float
    start: float


@dataclass
class CalibrationResult:
    """Outcome of :func:`calibrate`; ``to_dict()`` is the JSON of ``hoistdyn calibrate``."""

    case: Case
    calibrated: Case
    record: Record
    parameters: list[Parameter]
    values: NDArray
    std_errors: NDArray
    ci95: NDArray
    correlation: NDArray
    #: simulated channels of the calibrated case at the record's instants (rows, channels)
    fitted: NDArray
    #: simulated channels of the start case there
    initial_fit: NDArray
    noise: NDArray
    iterations: int
    evaluations: int
    converged: bool
    message: str
    loss: str
    residual_variance: float
    warnings: list[str] = field(default_factory=list)

    @property
    def residuals(self) -> NDArray:
        """Simulated minus measured (rows, channels), in the channels' units."""
        return self.fitted - self.record.values

    @property
    def residual_rms(self) -> dict[str, float]:
        return {c.name: float(np.sqrt(np.mean(r**2))) for c, r in zip(self.record.channels, self.residuals.T)}

    def to_dict(self) -> dict:
        names = [p.path for p in self.parameters]
        return {
            "case": self.case.name,
            "record": {
                "source": self.record.source,
                "sha256": self.record.sha256,
                "rows": len(self.record.time),
                "channels": self.record.names,
                "time": [float(self.record.time[0]), float(self.record.time[-1])],
            },
            "parameters": {
                p.path: {
                    "initial": p.initial,
                    "value": float(v),
                    "std_error": _number(s),
                    "ci95": [_number(lo), _number(hi)],
                    "bounds": [_number(p.lower), _number(p.upper)],
                }
                for p, v, s, (lo, hi) in zip(self.parameters, self.values, self.std_errors, self.ci95)
            },
            "correlation": {
                a: dict(zip(names, map(_number, row))) for a, row in zip(names, self.correlation)
            },
            "residual_rms": {
                c.name: {"value": v, "unit": c.unit}
                for c, v in zip(self.record.channels, self.residual_rms.values())
            },
            "noise": {c.name: float(s) for c, s in zip(self.record.channels, self.noise)},
            "residual_variance": self.residual_variance,
            "loss": self.loss,
            "iterations": self.iterations,
            "evaluations": self.evaluations,
            "converged": self.converged,
            "message": self.message,
            "method": (
                "scipy.optimize.least_squares (trust-region reflective, bounds); Jacobian by central "
                "differences, one engine batch per iteration; cov = s^2 (J^T J)^-1, 95 % interval "
                "with Student's t(n - p)"
            ),
            "warnings": self.warnings,
        }


def _number(v) -> float | None:
    """A float for JSON: None where it is not finite (an unbounded side, an unidentifiable error)."""
    return float(v) if np.isfinite(v) else None


def parse_fit(text: str) -> tuple[str, float | None, float | None]:
    """CLI form ``PATH`` or ``PATH=lo:hi`` (either side may be empty: ``beam.damping_ratio=0:``)."""
    path, _, spec = text.partition("=")
    path = path.strip()
    if not spec:
        return path, None, None
    lo, sep, hi = spec.partition(":")
    if not sep:
        raise CalibrationError(f"--fit '{text}': bounds are PATH=lo:hi (got '{spec}')")
    try:
        return path, float(lo) if lo.strip() else None, float(hi) if hi.strip() else None
    except ValueError:
        raise CalibrationError(f"--fit '{text}': the bounds must be numbers, PATH=lo:hi") from None


def _schema_bounds(keys) -> tuple[float, float]:
    """The case schema's own limits of the field at ``keys`` (e.g. 0 <= damping_ratio < 1), as
    (lower, upper); a field without limits: (-inf, inf)."""
    import typing

    import annotated_types as at
    from pydantic import BaseModel

    model, info = Case, None
    for k in keys:
        if isinstance(k, int):
            continue
        info = model.model_fields[k]
        stack, found = [info.annotation], None
        while stack:  # the table's model inside Optional[...] or list[...]
            a = stack.pop()
            if isinstance(a, type) and issubclass(a, BaseModel):
                found = a
            stack += list(typing.get_args(a))
        model = found or model
    metadata = list(info.metadata)
    stack = [info.annotation]
    while stack:  # limits of an Annotated[float, Field(gt=0)] inside Optional[...]
        a = stack.pop()
        for arg in typing.get_args(a):
            if hasattr(arg, "metadata"):
                metadata += list(arg.metadata)
            else:
                stack.append(arg)
    lo, hi = -math.inf, math.inf
    for m in metadata:
        if isinstance(m, at.Gt | at.Ge):
            lo = max(lo, float(m.gt if isinstance(m, at.Gt) else m.ge))
        if isinstance(m, at.Lt | at.Le):
            hi = min(hi, float(m.lt if isinstance(m, at.Lt) else m.le))
    return lo, hi


def _value(case: Case, keys) -> float:
    node = case
    for k in keys:
        node = node[k] if isinstance(k, int) else getattr(node, k)
    return node


def _parameter(case: Case, spec, time_scale: float) -> Parameter:
    if isinstance(spec, str):
        path, lo, hi = parse_fit(spec)
    else:
        try:
            path, lo, hi = spec
        except (TypeError, ValueError):
            raise CalibrationError(
                f"fit: give 'PATH', 'PATH=lo:hi' or (path, lo, hi) (got {spec!r})"
            ) from None
    if path == TIME_OFFSET:
        keys, initial, default_lo, scale = (), 0.0, -math.inf, time_scale
    else:
        try:
            keys = tuple(parse_path(path, case))
        except ParameterPathError as exc:
            raise CalibrationError(f"--fit: {exc}") from None
        initial = _value(case, keys)
        if initial is None:
            raise CalibrationError(f"--fit '{path}': the case leaves it unset; give it a start value")
        if isinstance(initial, bool | int):
            raise CalibrationError(f"--fit '{path}': a whole number, not a continuous parameter")
        default_lo, default_hi = _schema_bounds(keys)
        initial, scale = float(initial), abs(float(initial))
        if not math.isfinite(default_lo) and initial >= 0:
            default_lo = 0.0  # a physical size the schema leaves unbounded stays non-negative
    if path == TIME_OFFSET:
        default_hi = math.inf
    lower = default_lo if lo is None else float(lo)
    upper = default_hi if hi is None else float(hi)
    if not lower < upper:
        raise CalibrationError(f"--fit '{path}': the bounds need lo < hi (got {lower:g}:{upper:g})")
    if not lower <= initial <= upper:
        raise CalibrationError(
            f"--fit '{path}': the case's value {initial:g} lies outside the bounds {lower:g}:{upper:g}"
        )
    start = initial
    if scale == 0:
        if not math.isfinite(upper - lower):
            raise CalibrationError(
                f"--fit '{path}': it starts at 0 and has no scale; give its range, {path}=lo:hi"
            )
        scale = upper - lower
    # the trust region needs a start strictly inside the bounds: 1 % into the range (or the scale)
    if start == lower:
        start += 0.01 * (upper - lower if math.isfinite(upper) else scale)
    elif start == upper:
        start -= 0.01 * (upper - lower if math.isfinite(lower) else scale)
    return Parameter(path, keys, initial, lower, upper, scale, start)


class _Model:
    """The simulated channels at the record's instants for parameter vectors (in scale units),
    every vector of a call one batch through the engine."""

    def __init__(self, case: Case, record: Record, params: list[Parameter]):
        self.record, self.params = record, params
        self.data = case.model_dump(exclude_none=True)
        self.case_params = [(j, p) for j, p in enumerate(params) if p.path != TIME_OFFSET]
        self.offset = next((j for j, p in enumerate(params) if p.path == TIME_OFFSET), None)
        self.evaluations = 0
        #: the leading record rows fitted (a window grown stage by stage)
        self.rows = len(record.time)

    @property
    def measured(self) -> NDArray:
        return self.record.values[: self.rows]

    def physical(self, u: NDArray) -> NDArray:
        return np.array([p.scale * x for p, x in zip(self.params, u)])

    def case_at(self, u: NDArray, duration: float) -> Case:
        data = dict(self.data)
        for j, p in self.case_params:
            _set(data, list(p.keys), float(p.scale * u[j]))
        _set(data, ["analysis", "duration"], duration)
        return case_from_dict(data)

    def shift(self, u: NDArray) -> float:
        return 0.0 if self.offset is None else float(self.params[self.offset].scale * u[self.offset])

    def trajectories(self, points: Sequence[NDArray]):
        """The trajectory of each point (None where the case is invalid or the run fails) and why."""
        from ..engine.exact import ExactSolver
        from ..results.batch import groups, solve_group
        from ..results.trajectory import Trajectory

        out: list = [None] * len(points)
        why: list = [None] * len(points)
        cases: dict[int, Case] = {}
        for i, u in enumerate(points):
            end = float(self.record.time[self.rows - 1]) - self.shift(u)
            try:
                cases[i] = self.case_at(u, max(end, 1e-3) * 1.001 + 1e-3)
            except CaseError as exc:
                why[i] = str(exc).replace("invalid case:\n  ", "")
        order = list(cases)
        self.evaluations += len(order)
        for idx in groups([cases[i] for i in order]).values():
            group = [cases[order[k]] for k in idx]
            run, modes = solve_group(group, ExactSolver())
            for j, k in enumerate(idx):
                i = order[k]
                if run.errors[j] is None:
                    out[i] = Trajectory(group[j], modes, run, j)
                else:
                    why[i] = run.errors[j]
        return out, why

    def channels_at(self, traj, u: NDArray, channels: Sequence[Channel] | None = None) -> NDArray:
        from ..results.channels import channel_values

        channels = self.record.channels if channels is None else channels
        return channel_values(traj, channels, self.record.time[: self.rows] - self.shift(u))


def _noise_levels(record: Record, noise: Mapping[str, float] | None) -> tuple[NDArray, NDArray]:
    """Each channel's noise level (given, else its spread: refined from the residuals later) and
    whether it was given."""
    noise = dict(noise or {})
    for name, s in noise.items():
        if name not in record.names:
            raise CalibrationError(
                f"noise['{name}']: the record has no such channel; its channels are {', '.join(record.names)}"
            )
        if isinstance(s, bool) or not isinstance(s, int | float) or not (math.isfinite(s) and s > 0):
            raise CalibrationError(f"noise['{name}']: a noise level is a finite number > 0 (got {s!r})")
    spread = record.values.std(axis=0)
    spread = np.where(spread > 0, spread, np.maximum(np.abs(record.values).max(axis=0), 1.0))
    levels = np.array([float(noise.get(c, s)) for c, s in zip(record.names, spread)])
    return levels, np.array([c in noise for c in record.names])


def _unit_warnings(record: Record, simulated: NDArray) -> list[str]:
    out = []
    for c, meas, sim in zip(record.channels, record.values.T, simulated.T):
        m, s = float(np.max(np.abs(meas))), float(np.max(np.abs(sim)))
        if m == 0 or s == 0:
            continue
        ratio = m / s
        if ratio > UNIT_FACTOR or ratio < 1 / UNIT_FACTOR:
            hint = ""
            if 300 < ratio < 3000 or 1 / 3000 < ratio < 1 / 300:
                hint = " (a factor 1000: kN, mm or kN m instead of N, m and N m?)"
            out.append(
                f"record column '{c.name}' peaks at {m:.4g}, {ratio:.3g} times the start model's "
                f"{s:.4g} {c.unit}{hint}; a record is in SI units (docs/results.md)"
            )
    return out


def _jacobian_points(u: NDArray, params: list[Parameter], model: _Model):
    """The case points of a central-difference Jacobian at u (one-sided at a bound); the time
    offset's column needs no run (the base trajectory read at shifted instants)."""
    lb = np.array([p.lower / p.scale for p in params])
    ub = np.array([p.upper / p.scale for p in params])
    points, columns = [], []
    for j, _ in model.case_params:
        h = DIFFERENCE_STEP * max(1.0, abs(u[j]))
        plus, minus = u[j] + h <= ub[j], u[j] - h >= lb[j]
        up, down = u.copy(), u.copy()
        up[j] += h if plus else 0.0
        down[j] -= h if minus else 0.0
        columns.append((j, len(points), len(points) + 1, (h if plus else 0.0) + (h if minus else 0.0)))
        points += [up, down]
    return points, columns


def calibrate(
    case: Case,
    record,
    fit: Sequence,
    *,
    time_offset: bool = False,
    noise: Mapping[str, float] | None = None,
    loss: str = "linear",
    max_iterations: int = 50,
    grow_window: bool = True,
) -> CalibrationResult:
    """Fit ``fit`` (case paths, ``"PATH=lo:hi"`` or ``(path, lo, hi)``) to ``record`` (a path, a
    DataFrame or a Dataset with ``time`` and channels named as ``histories.csv``).

    ``time_offset``: also fit the record time at which the drive starts. ``noise``: channel -> noise
    level in its unit (default: from the residuals). ``loss``: a robust loss of
    ``least_squares``. ``grow_window``: fit the record's start first and grow the window to all of
    it (a start far from the optimum; False when it is near). Raises :class:`CalibrationError`,
    :class:`RecordError` or :class:`CaseError` before any work when the input is wrong.
    """
    from scipy.optimize import least_squares
    from scipy.stats import t as student_t

    from ..model.numbers import count
    from ..model.plausibility import budget_checks, preflight

    if case.analysis.solver != "exact":
        raise CaseError('analysis.solver: a calibration runs the exact solver; set solver = "exact"')
    if loss not in LOSSES:
        raise CalibrationError(f"loss must be one of {', '.join(LOSSES)} (got {loss!r})")
    max_iterations = count("max_iterations", max_iterations, 1, 1000)
    rec = record if isinstance(record, Record) else read_record(record, case)
    if isinstance(fit, str):  # one path, or several comma-separated as on the command line
        fit = [p for p in fit.split(",") if p.strip()]
    specs = list(fit) + ([TIME_OFFSET] if time_offset and TIME_OFFSET not in list(fit) else [])
    if not specs:
        raise CalibrationError(
            "fit: name at least one parameter to fit (a case path such as beam.second_moment)"
        )
    step = float(np.median(np.diff(rec.time)))
    params = [_parameter(case, s, max(TIME_OFFSET_SCALE, step)) for s in specs]
    names = [p.path for p in params]
    if len(set(names)) != len(names):
        raise CalibrationError(f"fit: '{next(n for n in names if names.count(n) > 1)}' is named twice")
    n_res = rec.values.size
    if n_res <= len(params):
        raise CalibrationError(
            f"the record has {n_res} values for {len(params)} parameters; a fit needs more values"
        )
    work = n_res * (2 * len(params) + 1) * max_iterations
    if work > MAX_FIT_VALUES:
        raise CalibrationError(
            f"the fit would evaluate about {work:.3g} channel values ({len(rec.time)} rows x "
            f"{len(rec.channels)} channels x {2 * len(params) + 1} runs x {max_iterations} iterations), "
            f"more than {MAX_FIT_VALUES:.0e}; resample the record or fit fewer parameters"
        )
    model = _Model(case, rec, params)
    u0 = np.array([p.start / p.scale for p in params])
    start_case = model.case_at(u0, float(rec.time[-1]) + 1e-3)
    budget_checks(start_case)
    messages = [*rec.warnings, *preflight(start_case)]
    (traj0,), (why0,) = model.trajectories([u0])
    if traj0 is None:
        raise SimulationError(f"the start case cannot be run: {why0}")
    end = float(rec.time[-1]) - model.shift(u0)
    if end < traj0.lift_off_time:
        raise RecordError(
            f"record {rec.source}: it ends at {rec.time[-1]:g} s, before the start case lifts off "
            f"(t1 = {traj0.lift_off_time:.4g} s); a calibration needs the lift itself"
        )
    initial_fit = model.channels_at(traj0, u0)
    messages += _unit_warnings(rec, initial_fit)
    sigma, given = _noise_levels(rec, noise)
    cache: dict[bytes, tuple] = {}

    def simulated(u):
        key = u.tobytes()
        if key not in cache:
            (traj,), (why,) = model.trajectories([u])
            cache.clear()
            cache[key] = (traj, None if traj is None else model.channels_at(traj, u), why)
        return cache[key]

    def residual(u):
        traj, sim, _ = simulated(u)
        if sim is None:  # an invalid or failed trial point: a cost the trust region steps back from
            return np.full(model.measured.size, 1e6)
        return ((sim - model.measured) / sigma).ravel()

    def jacobian(u):
        traj, _, _ = simulated(u)
        sens = _sensitivities(model, u, traj, model.record.channels, strict=True)
        return (sens / sigma[None, :, None]).reshape(-1, len(params))

    lb = np.array([p.lower / p.scale for p in params])
    ub = np.array([p.upper / p.scale for p in params])
    njev = 0

    def fit_once(u_start, tol):
        nonlocal njev
        sol = least_squares(
            residual,
            u_start,
            jac=jacobian,
            bounds=(lb, ub),
            method="trf",
            loss=loss,
            xtol=tol,
            ftol=tol,
            gtol=tol,
            max_nfev=max_iterations,
        )
        njev += sol.njev
        return sol

    # the record's window grows from the pre-tensing and the first swings to the whole lift, each
    # stage starting from the last: a start far off in frequency is not caught in a wrong phase
    u = u0
    for rows in _windows(rec, traj0) if grow_window else [len(rec.time)]:
        model.rows = rows
        cache.clear()
        sol = fit_once(u, WINDOW_TOLERANCE if rows < len(rec.time) else FIT_TOLERANCE)
        u = sol.x
    if not given.all() and len(rec.channels) > 1:
        # the weights of the channels without a given noise level from their own residuals, then
        # refit (a lone channel's weight would only scale the cost)
        _, sim, _ = simulated(u)
        if sim is not None:
            rms = np.sqrt(np.mean((sim - rec.values) ** 2, axis=0))
            sigma = np.where(given, sigma, np.maximum(rms, 1e-12 * sigma))
            cache.clear()
            sol = fit_once(u, FIT_TOLERANCE)
            u = sol.x
    traj, sim, why = simulated(u)
    if sim is None:
        raise SimulationError(f"the fitted case cannot be run: {why}")
    J = jacobian(u)
    r = ((sim - rec.values) / sigma).ravel()
    dof = n_res - len(params)
    s2 = float(r @ r / dof)
    cov, corr, alike = _covariance(J, s2, np.array([p.scale for p in params]))
    se = np.sqrt(np.diag(cov))
    values = model.physical(u)
    tq = float(student_t.ppf(0.975, dof))
    ci = np.column_stack([values - tq * se, values + tq * se])
    duration = case.analysis.duration
    calibrated = model.case_at(u, duration)
    if given.all() and not 1 / 3 < s2 < 3:
        messages.append(
            f"the residuals are {math.sqrt(s2):.3g} times the given noise levels: the model does not "
            "fit the record to the noise (a parameter not fitted, or the noise levels understated)"
        )
    messages += _identifiability(params, values, se, corr, alike, model, u, traj, J, sigma)
    if not sol.success or sol.status == 0:
        messages.append(
            f"the fit stopped after {sol.nfev} evaluations without converging ({sol.message}); "
            "raise max_iterations or start nearer"
        )
    for m in messages:
        warnings.warn(m, AssumptionWarning, stacklevel=2)
    return CalibrationResult(
        case=case,
        calibrated=calibrated,
        record=rec,
        parameters=params,
        values=values,
        std_errors=se,
        ci95=ci,
        correlation=corr,
        fitted=sim,
        initial_fit=initial_fit,
        noise=sigma,
        iterations=njev,
        evaluations=model.evaluations,
        converged=bool(sol.status > 0),
        message=str(sol.message),
        loss=loss,
        residual_variance=s2,
        warnings=messages,
    )


#: least_squares' xtol, ftol and gtol on the whole record (scipy's default; a noise-free record
#: comes back to ~1e-12)
FIT_TOLERANCE = 1e-8
#: and on the growing windows before it (they only bring the start near)
WINDOW_TOLERANCE = 1e-4
#: the fitted windows: the record up to lift-off plus these multiples of the slowest period, then all
WINDOW_PERIODS = (0.5, 2.0, 8.0)


def _windows(rec: Record, traj) -> list[int]:
    """Row counts of the growing windows (each with more rows than the last; the last is all)."""
    t1 = traj.lift_off_time
    period = _slowest_period(traj)
    out = []
    for k in WINDOW_PERIODS:
        rows = int(np.searchsorted(rec.time, t1 + k * period, side="right"))
        if rows >= 8 * len(rec.channels) and (not out or rows > out[-1]) and rows < len(rec.time):
            out.append(rows)
    return [*out, len(rec.time)]


def _slowest_period(traj) -> float:
    """The longest period of the lifted crane's regimes [s]."""
    w = [float(np.min(s.solution.subset([r]).frequencies)) for s, r in traj._segments]
    w = [x for x in w if x > 0]
    return 2 * np.pi / min(w) if w else float(traj.end_time)


#: a singular value of the weighted Jacobian below this share of the largest is a direction the
#: record does not see
SINGULAR = 1e-10


def _covariance(J: NDArray, s2: float, scales: NDArray) -> tuple[NDArray, NDArray, NDArray]:
    """cov = s² (JᵀJ)⁻¹ in physical units, the correlation (from (JᵀJ)⁻¹, so that it means the
    same for a noise-free record) and |cos| between the Jacobian's columns. A parameter in a
    direction the record does not see has an infinite variance (and no correlation)."""
    p = J.shape[1]
    _, S, Vt = np.linalg.svd(J, full_matrices=False)
    tiny = S <= S[0] * SINGULAR if S.size and S[0] > 0 else np.ones(p, bool)
    seen = ~tiny
    inner = (Vt[seen].T / S[seen] ** 2) @ Vt[seen]
    blind = (np.abs(Vt[tiny]) > 1e-6).any(axis=0) if tiny.any() else np.zeros(p, bool)
    inner[blind, :] = np.nan
    inner[:, blind] = np.nan
    inner[blind, blind] = np.inf
    d = np.sqrt(np.diag(inner))
    with np.errstate(invalid="ignore"):
        corr = inner / np.outer(d, d)
    corr[blind, blind] = 1.0
    cov = s2 * inner * np.outer(scales, scales)
    cov[blind, blind] = np.inf  # (also when s² = 0: a noise-free record)
    norms = np.linalg.norm(J, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        alike = np.abs(J.T @ J) / np.outer(norms, norms)
    return cov, corr, alike


def _candidate_channels(case: Case, recorded: list[str]) -> list[Channel]:
    span = case.beam.span
    names = ["rope_force_1", "rope_force_2", "rope_force_sum"]
    names += [f"carriage_displacement_{k + 1}" for k in range(len(case.carriage))]
    if case.ground.kind != "release":  # (the load stands on two supports, rigid or compliant)
        names += ["support_reaction_1", "support_reaction_2"]
    names += [f"{q}@{f * span:g}" for q in ("beam_deflection", "bending_moment") for f in (0.25, 0.5, 0.75)]
    return [parse_channel(n, case) for n in names if n not in recorded]


def _identifiability(params, values, se, corr, alike, model: _Model, u, traj, J, sigma) -> list[str]:
    """Warnings in words: a parameter the record does not see, a standard error above the value, a
    pair correlated above the limit, with the unrecorded channel that, recorded too, would
    correlate the pair least (:func:`_correlations_with`)."""
    out = []
    idle = ~np.isfinite(np.diag(alike))  # a Jacobian column of zeros
    for p, v, s, no in zip(params, values, se, idle):
        if no:
            out.append(f"{p.path} has no effect on the recorded channels: this record cannot fit it")
        elif not np.isfinite(s) or s > abs(v):
            out.append(
                f"{p.path} is not identifiable from this record: its standard error "
                f"({s:.3g}) is larger than its value ({v:.4g})"
            )
    pairs = [
        (a, b)
        for a in range(len(params))
        for b in range(a + 1, len(params))
        if not (idle[a] or idle[b])
        and (
            abs(corr[a, b]) > CORRELATION_LIMIT
            if np.isfinite(corr[a, b])
            else alike[a, b] > CORRELATION_LIMIT
        )
    ]
    if not pairs:
        return out
    candidates = _candidate_channels(traj.case, model.record.names) if traj else []
    # each candidate's correlation matrix, once for all the pairs
    with_each = _correlations_with(model, u, traj, candidates, J, sigma) if candidates else []
    for a, b in pairs:
        pa, pb = params[a].path, params[b].path
        if np.isfinite(corr[a, b]):
            text = f"{pa} and {pb} are correlated {corr[a, b]:+.3f} in this record"
        else:  # (a direction the record does not see: no correlation, their effects alike)
            text = f"{pa} and {pb} act alike on this record (|cos| {alike[a, b]:.3f} of their effects)"
        text += ": it cannot tell them apart"
        best = None
        for c, corr_c in zip(candidates, with_each):
            r = float(corr_c[a, b])
            if np.isfinite(r) and (best is None or abs(r) < abs(best[1])):
                best = (c.name, r)
        if best is not None and abs(best[1]) < CORRELATION_LIMIT:
            text += (
                f"; a record of {best[0]} too would (correlation {best[1]:+.2f}, with its noise the "
                "same share of its spread as the recorded channels')"
            )
        else:
            text += "; no other channel of this lift separates them: record another lift (load or speed)"
        out.append(text)
    return out


def _correlations_with(model: _Model, u, traj, candidates, J, sigma) -> list[NDArray]:
    """The parameters' correlation matrix were each candidate channel recorded too: the weighted
    Jacobian ``J`` of the record stacked with the channel's sensitivities over its noise level,
    taken as the same share of its spread over the record as the recorded channels' (their median
    σ / spread). All NaN for a channel that does not move."""
    sens = _sensitivities(model, u, traj, candidates)
    spread = model.channels_at(traj, u, candidates).std(axis=0)
    share = float(np.median(sigma / np.maximum(model.record.values.std(axis=0), 1e-300)))
    out = []
    for k, level in enumerate(share * spread):
        if not level > 0:
            out.append(np.full((J.shape[1], J.shape[1]), np.nan))
            continue
        _, corr, _ = _covariance(np.vstack([J, sens[:, k, :] / level]), 1.0, np.ones(J.shape[1]))
        out.append(corr)
    return out


def _sensitivities(
    model: _Model, u: NDArray, traj, channels: Sequence[Channel], *, strict: bool = False
) -> NDArray:
    """d(channel)/d(parameter in scale units) at the record's instants, shape (instant, channel,
    parameter), by central differences (one-sided at a bound) in one engine batch; the time
    offset's column is the base trajectory read at shifted instants. A failed run raises when
    `strict` (the fit's Jacobian), else leaves its column zero (the candidate channels)."""
    params = model.params
    points, columns = _jacobian_points(u, params, model)
    trajs, why = model.trajectories(points)
    out = np.zeros((model.rows, len(channels), len(params)))
    for j, a, b, width in columns:
        failed = [k for k in (a, b) if trajs[k] is None]
        if failed and strict:
            k = failed[0]
            raise SimulationError(
                f"the Jacobian's run at {params[j].path} = {params[j].scale * points[k][j]:.6g} "
                f"failed: {why[k]}; bound the parameter ({params[j].path}=lo:hi)"
            )
        if failed or width == 0:
            continue
        diff = model.channels_at(trajs[a], points[a], channels) - model.channels_at(
            trajs[b], points[b], channels
        )
        out[:, :, j] = diff / width
    if model.offset is not None and traj is not None:
        j, h = model.offset, DIFFERENCE_STEP
        up, down = u.copy(), u.copy()
        up[j] += h
        down[j] -= h
        diff = model.channels_at(traj, up, channels) - model.channels_at(traj, down, channels)
        out[:, :, j] = diff / (2 * h)
    return out


__all__ = ["CalibrationError", "CalibrationResult", "RecordError", "calibrate", "parse_fit"]
