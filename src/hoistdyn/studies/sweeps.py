"""Design studies: parameter grids, random samples and sensitivities, in-process or on Dask.

Parameter paths name numeric case fields the way they read in the case file, with 0-based
carriage indices: ``"hoist.speed"``, ``"payload.centre"``, ``"carriage[1].position"``,
``"carriage[0].rope.stiffness"``, ``"beam.second_moment"``.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import os
import re
import types
import typing
from collections.abc import Callable, Iterable, Mapping, Sequence
from numbers import Real
from typing import TYPE_CHECKING

import numpy as np
from pydantic import BaseModel

from ..model.case import Case, CaseError, case_from_dict
from .workers import WorkerDied, collector_frozen, run_tasks

if TYPE_CHECKING:  # pandas loads on first use: `import hoistdyn` and a single run do without it
    import pandas as pd
    from numpy.typing import NDArray

#: the most cases per task, the unit of work in-process and on Dask alike, so results are identical
#: (a larger batch spreads the engine's per-round Python work over more cases: on the paper sweep
#: 1,000 run ~5 % faster than 500, 500 ~15 % faster than 250)
CHUNK = 1000
#: the fewest cases per task where a sweep is split to keep every core busy
MIN_CHUNK = 250
#: the cores a sweep's tasks are cut for (the machine's; fixed, so WORKERS does not change the rows)
CORES = max(1, os.cpu_count() or 1)
#: lanes for in-process sweeps (the machine has 2 cores): this process and WORKERS - 1 forked
#: processes where the platform forks (Linux; they start with the package, its kernels and the base
#: case's girder modes, which the sweep loads before it forks them), threads elsewhere
WORKERS = max(1, min(4, os.cpu_count() or 1))
#: "processes" (forked, where available) or "threads": threads share the interpreter lock, which a
#: quarter of a case's work holds (the engine's regime loop, the metrics' peak searches)
POOL = "processes"

_TOKEN = re.compile(r"^([A-Za-z_]\w*)(?:\[(\d+)\])?$")


class ParameterPathError(ValueError):
    """A parameter path that does not name a numeric field of the case."""


def _field_model(model: type[BaseModel], name: str):
    ann = model.model_fields[name].annotation
    args = typing.get_args(ann)
    if typing.get_origin(ann) in (typing.Union, types.UnionType):
        ann = next(a for a in args if a is not type(None))
        args = typing.get_args(ann)
    if typing.get_origin(ann) is list:
        return "list", args[0]
    if typing.get_origin(ann) is typing.Annotated:
        ann = args[0]
    return "value", ann


def parse_path(path: str, case: Case) -> list[str | int]:
    """Split and check ``path`` against the case schema; raises :class:`ParameterPathError`."""
    keys: list[str | int] = []
    model: type[BaseModel] | None = Case
    node = case  # the value at the path so far (a nested list's length is read there)
    for part in path.split("."):
        m = _TOKEN.match(part)
        if not m or model is None:
            raise ParameterPathError(f"parameter path '{path}': cannot read '{part}'")
        name, index = m.group(1), m.group(2)
        if name not in model.model_fields:
            raise ParameterPathError(
                f"parameter path '{path}': '{name}' is not a field here; allowed: "
                f"{', '.join(model.model_fields)}"
            )
        kind, ann = _field_model(model, name)
        keys.append(name)
        if kind == "list":
            if index is None:
                raise ParameterPathError(f"parameter path '{path}': '{name}' needs an index, e.g. {name}[0]")
            items = getattr(node, name, None) or []
            if int(index) >= len(items):
                raise ParameterPathError(
                    f"parameter path '{path}': index {index} out of range ({len(items)} {name}s)"
                )
            keys.append(int(index))
            node = items[int(index)]
        elif index is not None:
            raise ParameterPathError(f"parameter path '{path}': '{name}' is not a list")
        else:
            node = getattr(node, name, None)
            if node is None and isinstance(ann, type) and issubclass(ann, BaseModel):
                raise ParameterPathError(
                    f"parameter path '{path}': the case has no [{'.'.join(map(str, keys))}] table"
                )
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            model = ann
        else:
            if ann not in (float, int):
                raise ParameterPathError(f"parameter path '{path}': '{name}' is not a numeric field")
            model = None
    if model is not None:
        raise ParameterPathError(
            f"parameter path '{path}' names a table, not a number; pick one of "
            f"{', '.join(model.model_fields)}"
        )
    return keys


class _Row(Mapping):
    """Row j of the summary columns, read in place (the warnings read a few of its keys)."""

    def __init__(self, cols: dict, j: int):
        self._cols, self._j = cols, j

    def __getitem__(self, key):
        return self._cols[key][self._j]

    def __iter__(self):
        return iter(self._cols)

    def __len__(self) -> int:
        return len(self._cols)


def _set(data: dict, keys: list[str | int], value) -> None:
    """Set a nested value, copying only the containers on the path (the rest stays shared)."""
    node = data
    for k in keys[:-1]:
        child = node.get(k, {}) if isinstance(node, dict) else node[k]
        child = dict(child) if isinstance(child, dict) else list(child)
        node[k] = child
        node = child
    node[keys[-1]] = value


def run_combinations(
    base: dict, paths: Sequence[str], keys: Sequence[list], combos: Sequence[tuple], quantities: str = "all"
) -> pd.DataFrame:
    """Rows for explicit value combinations (one task; picklable for Dask)."""
    import warnings

    import pandas as pd

    from ..model.plausibility import CRANE_SECTIONS, after_run, budget_checks, crane_checks
    from ..results.batch import summary_columns

    valid, cases, errors, notes, bounds = [], [], [], [], []
    # the crane's own checks once per distinct value of the paths they read (a hoist sweep: once)
    crane = [j for j, k in enumerate(keys) if k[0] in CRANE_SECTIONS]
    checked: dict[tuple, list[str] | str] = {}
    # the sections no path touches enter as the base case's validated models, which pydantic takes
    # as they are: only the swept sections and the case's own cross-checks are validated per row
    touched = {k[0] for k in keys}
    valid_base = case_from_dict(base)
    template = {name: v if name in touched else getattr(valid_base, name) for name, v in base.items()}
    for i, combo in enumerate(combos):
        data = dict(template)
        for k, v in zip(keys, combo):
            _set(data, k, float(v))  # pydantic takes 3.0 for an int field and refuses 3.5
        try:
            case = case_from_dict(data)
            # the budget and the meaningless inputs: an error row, not a hang
            est = budget_checks(case)
            key = tuple(combo[j] for j in crane)
            if key not in checked:
                try:
                    checked[key] = crane_checks(case)
                except CaseError as exc:
                    checked[key] = str(exc)
            if isinstance(checked[key], str):
                raise CaseError(checked[key])
            notes.append(checked[key])
            bounds.append(est["lift_off_bound"])
            cases.append(case)
            valid.append(i)
            errors.append(None)  # None (NaN in a CSV read back): a good row in every output
        except CaseError as exc:
            errors.append(str(exc).replace("invalid case:\n  ", "").replace("\n  ", "; "))
    table = {p: [c[j] for c in combos] for j, p in enumerate(paths)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the eq. 30 check is a column here (rope_length_change)
        cols, failed = summary_columns(cases, quantities=quantities, bounds=bounds) if cases else ({}, [])
    for i, msg in zip(valid, failed):
        if msg is not None:
            errors[i] = msg
    warned = [""] * len(combos)
    if quantities == "all":  # the validity warnings read the full summary
        for j, (i, case) in enumerate(zip(valid, cases)):
            warned[i] = "; ".join(notes[j] + after_run(_Row(cols, j), case))
    for name, v in cols.items():  # lists become _1, _2, ... columns
        full = np.full((len(combos), *v.shape[1:]), np.nan)
        full[valid] = v
        if full.ndim == 1:
            table[name] = full
        else:
            for j in range(full.shape[1]):
                table[f"{name}_{j + 1}"] = full[:, j]
    if "modes" in table:
        table["modes"] = pd.array(np.where(np.isnan(table["modes"]), pd.NA, table["modes"]), dtype="Int64")
    table["warnings"] = warned
    table["error"] = errors
    return pd.DataFrame(table)


def _client(scheduler):
    if scheduler is None:
        return None
    from dask.distributed import Client

    if isinstance(scheduler, Client):
        return scheduler
    try:
        return Client(scheduler, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise OSError(f"cannot reach the Dask scheduler at {scheduler!r}: {exc}") from None


def _chunks(combos: list[tuple]) -> tuple[list[list[tuple]], NDArray]:
    """The combinations in n chunks, chunk i holding every n-th from the i-th, and the combination
    each row of the chunks' tables (concatenated) comes from.

    n: as few as :data:`CHUNK` allows, raised to a multiple of :data:`CORES` (so that the cores end
    together) or, for a small sweep, to one per core while a chunk keeps :data:`MIN_CHUNK` cases.
    Neighbouring grid points cost alike (a fast hoist's chattering ropes, an off-centre load), so
    strided chunks take about the same time each; consecutive ones left a worker with the costliest
    fifth of the paper sweep alone at the end (0.69 s against 0.5).
    """
    n = -(-len(combos) // CHUNK)
    if n >= CORES:
        n = -(-n // CORES) * CORES
    else:
        n = max(n, min(CORES, len(combos) // MIN_CHUNK))
    order = np.array([j for i in range(n) for j in range(i, len(combos), n)], int)
    return [combos[i::n] for i in range(n)], order


def _run(
    case: Case,
    paths: Sequence[str],
    combos: list[tuple],
    scheduler=None,
    progress: Callable[[int], None] | None = None,
    quantities: str = "all",
) -> pd.DataFrame:
    import pandas as pd

    if case.analysis.solver != "exact":
        raise CaseError(
            'analysis.solver: sweeps run the batched exact solver; set solver = "exact" '
            "(an RK4 sweep would only add time-stepping error)"
        )
    keys = [parse_path(p, case) for p in paths]
    base = case.model_dump(exclude_none=True)
    chunks, order = _chunks(combos)
    client = _client(scheduler)
    try:
        # (in-process lanes only: a Dask cluster's workers are processes of their own)
        with collector_frozen() if client is None else contextlib.nullcontext():
            frames = _run_chunks(client, base, paths, keys, chunks, progress, quantities)
    finally:
        if client is not None and client is not scheduler:  # we opened it from an address
            client.close()
    if frames:
        df = pd.concat(frames, ignore_index=True).iloc[np.argsort(order)].reset_index(drop=True)
    else:
        df = pd.DataFrame(columns=list(paths))
    cols = list(paths) + [c for c in df.columns if c not in paths and c != "error"] + ["error"]
    return df[cols]


def _forks() -> bool:
    """The in-process workers are forked processes (:data:`POOL`, and the platform can fork)."""
    from ..engine.precompile import can_fork

    return POOL == "processes" and can_fork()


def _before_forking(base: dict) -> None:
    """What every worker would load or compute again, here before they fork, so that each starts
    with it: the kernels (from Numba's cache, or compiled on every core where it lacks them, once
    after installing) and the base case's girder modes. Forked from a process that had run no case,
    each worker of each sweep loaded every kernel from the cache again (0.25 s) and computed the
    modes again: a script's sweeps of 1,000 cases ran at half the rate of a warm one's
    (bench/script_sweeps.py). With both here already (every later sweep), this costs nothing."""
    from ..engine.precompile import compile_kernels
    from ..results.batch import girder_modes

    compile_kernels()  # (what the cache lacks, on every core; nothing when all are here)
    compile_kernels(workers=1)  # (and the helpers' from the cache, here)
    try:
        girder_modes(case_from_dict(base))
    except Exception:  # noqa: BLE001 (a head start only: the workers compute and report as before)
        pass


def _run_chunks(client, base, paths, keys, chunks, progress, quantities="all") -> list[pd.DataFrame]:
    """The chunks' tables in chunk order: in this process alone (one chunk, or :data:`WORKERS` = 1),
    in this process and :data:`WORKERS` - 1 forked workers or threads, or as tasks on ``client``;
    the same rows every way."""

    def run(i: int) -> pd.DataFrame:
        return run_combinations(base, paths, keys, chunks[i], quantities)

    def done(i: int) -> None:
        if progress:
            progress(len(chunks[i]))

    if client is None and (len(chunks) < 2 or WORKERS < 2):
        frames = []
        for i in range(len(chunks)):
            frames.append(run(i))
            done(i)
        return frames
    if client is None:
        forks = _forks()
        if forks:
            _before_forking(base)
        try:
            return run_tasks(run, len(chunks), WORKERS, forks, done)
        except WorkerDied as exc:
            raise RuntimeError(
                f"sweep: a worker process ended without its results (killed, or out of memory: {exc}); "
                "set hoistdyn.studies.sweeps.WORKERS = 1 to run the sweep in this process"
            ) from None
    from dask.distributed import as_completed

    futures = {
        client.submit(run_combinations, base, paths, keys, ch, quantities, pure=False): i
        for i, ch in enumerate(chunks)
    }
    frames = {}
    try:
        for fut in as_completed(futures):
            frames[futures[fut]] = fut.result()
            done(futures[fut])
    except BaseException:  # Ctrl-C: cancel every task on the cluster
        client.cancel(list(futures))
        raise
    return [frames[i] for i in range(len(chunks))]


def sweep(
    case: Case,
    vary: Mapping[str, Iterable[float]],
    *,
    scheduler=None,
    progress: Callable[[int], None] | None = None,
) -> pd.DataFrame:
    """Run the full grid product of ``vary`` (path -> values); one row per combination.

    Columns: one per varied path (named as the path), one per scalar summary quantity of
    ``hoistdyn run --json`` (lists as ``_1``, ``_2``, ...), and ``error`` (empty, or why the
    combination is not a valid case). ``scheduler``: a ``dask.distributed.Client`` or its address.
    """
    if not vary:
        raise ValueError("sweep(vary): give at least one path -> values")
    from ..model.plausibility import sweep_estimate

    paths = list(vary)
    values = [_values(p, vary[p]) for p in paths]
    sweep_estimate(case, math.prod(len(v) for v in values), distributed=scheduler is not None)
    combos = list(itertools.product(*values))
    return _run(case, paths, combos, scheduler, progress)


def _values(path: str, values) -> list[float]:
    """The grid values of ``path``: a non-empty flat list of finite numbers (else a ValueError naming it)."""
    if isinstance(values, str) or any(
        isinstance(v, str | bool) for v in np.ravel(np.asarray(values, dtype=object))
    ):
        raise ValueError(f"sweep(vary['{path}']): give numbers, not strings or booleans (got {values!r})")
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"sweep(vary['{path}']): the values must be numbers (got {values!r})") from None
    arr = np.atleast_1d(arr)
    if arr.ndim != 1:
        raise ValueError(f"sweep(vary['{path}']): give a flat list of numbers (got shape {arr.shape})")
    if arr.size == 0:
        raise ValueError(f"sweep(vary['{path}']): the list of values is empty")
    if not np.isfinite(arr).all():
        raise ValueError(f"sweep(vary['{path}']): every value must be finite")
    return list(arr)


def sample(
    case: Case,
    ranges: Mapping[str, tuple],
    n: int,
    seed: int = 0,
    *,
    scheduler=None,
    progress: Callable[[int], None] | None = None,
    quantities: str = "all",
) -> pd.DataFrame:
    """``n`` random cases; ``ranges``: path -> ``("uniform", low, high)`` or ``("normal", mean, std)``.

    ``quantities = "phi2"`` reports only the hoist load (lift_off_time, max_rope_force_sum, phi2).
    """
    from ..model.numbers import count
    from ..model.plausibility import sweep_estimate

    n = count("sample(n)", n, 1, 10**7)
    sweep_estimate(case, n, distributed=scheduler is not None)
    if not ranges:
        raise ValueError("sample(ranges): give at least one path -> (distribution, a, b)")
    rng = np.random.default_rng(seed)
    paths = list(ranges)
    cols = []
    for p in paths:
        spec = ranges[p]
        if isinstance(spec, str) or len(spec) != 3:
            raise ValueError(
                f"sample(ranges['{p}']): give ('uniform', low, high) or ('normal', mean, std) (got {spec!r})"
            )
        dist, a, b = spec
        if not all(isinstance(v, Real) and not isinstance(v, bool) and np.isfinite(v) for v in (a, b)):
            raise ValueError(
                f"sample(ranges['{p}']): the two numbers must be finite numbers (got {a!r}, {b!r})"
            )
        if dist == "uniform":
            if not a < b:
                raise ValueError(f"{p}: uniform range needs low < high (got {a}, {b})")
            cols.append(rng.uniform(a, b, n))
        elif dist == "normal":
            if not b > 0:
                raise ValueError(f"{p}: normal needs std > 0 (got {b})")
            cols.append(rng.normal(a, b, n))
        else:
            raise ValueError(f"{p}: distribution must be 'uniform' or 'normal' (got {dist!r})")
    return _run(case, paths, list(zip(*cols)), scheduler, progress, quantities)


def sensitivity(
    df: pd.DataFrame, inputs: Sequence[str], outputs: Sequence[str] = ("phi2", "max_beam_deflection")
) -> pd.DataFrame:
    """Spearman rank correlation of each input with each output (valid rows), strongest first."""
    import pandas as pd
    from scipy.stats import spearmanr

    missing = [c for c in [*inputs, *outputs] if c not in df.columns]
    if missing:
        raise ValueError(
            f"sensitivity(df): no column {missing[0]!r} (the frame has {len(df.columns)} columns)"
        )
    ok = df[df["error"].isna()] if "error" in df else df
    if len(ok) < 3:
        raise ValueError(f"sensitivity(df): needs at least 3 valid rows (got {len(ok)})")
    rows = []
    for i in inputs:
        row = {"input": i}
        for o in outputs:
            row[o] = float(spearmanr(ok[i], ok[o]).statistic)
        rows.append(row)
    out = pd.DataFrame(rows)
    return out.reindex(out[list(outputs)].abs().max(axis=1).sort_values(ascending=False).index).reset_index(
        drop=True
    )


def parse_vary(text: str) -> tuple[str, np.ndarray]:
    """CLI form ``path=start:stop:num`` (inclusive linspace) or ``path=v1,v2,...``."""
    if "=" not in text:
        raise ValueError(f"--vary '{text}': expected path=start:stop:num or path=v1,v2,...")
    path, spec = text.split("=", 1)
    try:
        if ":" in spec:
            a, b, n = spec.split(":")
            if not 1 <= int(n) <= 10**7:
                raise ValueError
            return path.strip(), np.linspace(float(a), float(b), int(n))
        return path.strip(), np.array([float(v) for v in spec.split(",")])
    except ValueError:
        raise ValueError(
            f"--vary '{text}': values must be start:stop:num (1 <= num <= 10^7) or a comma list"
        ) from None


#: the outputs a sweep's summary table and map report (when present)
SWEEP_OUTPUTS = (
    ("phi2", "φ2"),
    ("phi1", "φ1 (eq. 32)"),
    ("max_rope_force_sum", "F (N)"),
    ("max_beam_deflection", "D_girder (m)"),
    ("total_max_bending_moment", "M with self-weight (N m)"),
    ("max_bending_stress", "σ with self-weight (Pa)"),
    ("lift_off_time", "t1 (s)"),
)


def sweep_summary(df, inputs: list[str]) -> pd.DataFrame:
    """Min and max of each output over the good rows, with the inputs where each occurs."""
    import pandas as pd

    ok = df[df["error"].isna()]
    rows = []
    for key, _ in SWEEP_OUTPUTS:
        if key not in ok or ok[key].isna().all():
            continue
        for which, idx in (("min", ok[key].idxmin()), ("max", ok[key].idxmax())):
            row = {"output": key, "extreme": which, "value": float(ok.at[idx, key])}
            row.update({p: float(ok.at[idx, p]) for p in inputs})
            rows.append(row)
    return pd.DataFrame(rows)
