"""A measured record of a lift: its time column and channels, read and checked
(CSV, Parquet or netCDF; ``histories.csv`` and ``results.nc`` of ``hoistdyn run --out`` are records).

Every defect is a :class:`RecordError` that names the column, the row and the value; nothing is
fitted to a record that did not pass.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..model.case import Case
from ..model.channels import Channel, allowed_channels, parse_channel

if TYPE_CHECKING:  # pandas loads when a record is read, not with `import hoistdyn`
    import pandas as pd

#: the longest record read (rows): a fit evaluates every channel at every row each iteration
MAX_RECORD_ROWS = 2_000_000

SUFFIXES = {".csv": "csv", ".txt": "csv", ".parquet": "parquet", ".pq": "parquet", ".nc": "netcdf"}


class RecordError(ValueError):
    """A record that cannot be fitted: the message names the column, row or value."""


@dataclass
class Record:
    """Measured channels at the instants ``time`` [s from the drive's start, on the record's clock]."""

    source: str
    time: NDArray
    channels: list[Channel]
    #: (rows, channels) in SI units
    values: NDArray
    #: SHA-256 of the file read (None for a table given in memory)
    sha256: str | None = None
    warnings: list[str] = field(default_factory=list)

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.channels]


def read_record(source, case: Case) -> Record:
    """The record in ``source`` (a path, a :class:`pandas.DataFrame` or an :class:`xarray.Dataset`)
    for the crane ``case``; raises :class:`RecordError`."""
    import pandas as pd
    import xarray as xr

    digest = None
    if isinstance(source, pd.DataFrame):
        name, table = "<table>", source
    elif isinstance(source, xr.Dataset):
        name, table = "<dataset>", _from_dataset(source, "<dataset>")
    else:
        path = Path(source)
        name = str(path)
        kind = SUFFIXES.get(path.suffix.lower())
        if kind is None:
            raise RecordError(
                f"record {path}: unknown file type '{path.suffix}'; give a .csv, .parquet or .nc file"
            )
        try:
            raw = path.read_bytes()
        except OSError as exc:
            raise RecordError(f"cannot read record {path}: {exc.strerror}") from None
        digest = hashlib.sha256(raw).hexdigest()
        table = _read_file(path, kind)
    return _checked(table, case, name, digest)


def _read_file(path: Path, kind: str) -> pd.DataFrame:
    import pandas as pd
    import xarray as xr

    try:
        if kind == "csv":
            # as text first, so that a cell that is not a number can be named
            return pd.read_csv(path, dtype=str, skipinitialspace=True, comment="#", keep_default_na=False)
        if kind == "parquet":
            try:
                return pd.read_parquet(path)
            except ImportError:
                raise RecordError(
                    f"record {path}: reading Parquet needs pyarrow (pip install pyarrow), or give a CSV"
                ) from None
        with xr.open_dataset(path) as ds:
            return _from_dataset(ds.load(), str(path))
    except RecordError:
        raise
    except (ValueError, OSError, pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise RecordError(f"record {path}: cannot be read as {kind}: {exc}") from None


def _from_dataset(ds, name: str) -> pd.DataFrame:
    """A hoistdyn ``results.nc`` as its ``histories.csv`` table; another dataset: its 1-D variables
    along ``time``."""
    import pandas as pd

    if ds.attrs.get("source") == "hoistdyn" and "rope_force" in ds:
        from .dataset import histories_table

        return histories_table(ds)
    if "time" not in ds.coords and "time" not in ds:
        raise RecordError(f"record {name}: the dataset has no 'time' coordinate")
    cols = {"time": np.asarray(ds["time"].values)}
    for v in ds.data_vars:
        if ds[v].dims == ("time",):
            cols[str(v)] = np.asarray(ds[v].values)
    return pd.DataFrame(cols)


def _checked(table: pd.DataFrame, case: Case, name: str, digest: str | None) -> Record:
    import pandas as pd

    cols = [str(c).strip() for c in table.columns]
    if "time" not in cols:
        raise RecordError(
            f"record {name}: no 'time' column (s from the drive's start); the columns are {', '.join(cols)}"
        )
    if len(set(cols)) != len(cols):
        dup = next(c for c in cols if cols.count(c) > 1)
        raise RecordError(f"record {name}: the column '{dup}' appears twice")
    channels = []
    for c in cols:
        if c == "time":
            continue
        try:
            channels.append(parse_channel(c, case))
        except ValueError as exc:
            raise RecordError(f"record {name}: column {exc}") from None
    if not channels:
        raise RecordError(
            f"record {name}: no measured channel besides 'time'; allowed: {', '.join(allowed_channels(case))}"
        )
    if len(table) < 2:
        raise RecordError(f"record {name}: {len(table)} data rows; a record needs at least 2")
    if len(table) > MAX_RECORD_ROWS:
        raise RecordError(
            f"record {name}: {len(table)} rows is more than {MAX_RECORD_ROWS:,}; resample it "
            "(a few samples per period of the highest mode are enough)"
        )
    table = table.set_axis(cols, axis=1)
    numbers = {}
    for c in ["time", *[ch.name for ch in channels]]:
        raw = table[c]
        v = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(v)
        if bad.any():
            i = int(np.argmax(bad))
            given = raw.iloc[i]
            what = (
                "is empty"
                if given is None
                or (isinstance(given, float) and np.isnan(given))
                or (isinstance(given, str) and not given.strip())
                else f"is {given!r}, not a finite number"
            )
            raise RecordError(
                f"record {name}: column '{c}', data row {i + 1}: the value {what} "
                f"({int(bad.sum())} such row{'s' if bad.sum() > 1 else ''}); remove or fill the row"
            )
        numbers[c] = v
    t = numbers.pop("time")
    step = np.diff(t)
    if (step <= 0).any():
        i = int(np.argmax(step <= 0)) + 1
        raise RecordError(
            f"record {name}: 'time' must increase row by row; data row {i + 1} has t = {t[i]:g} s "
            f"after t = {t[i - 1]:g} s in row {i}"
        )
    values = np.column_stack([numbers[ch.name] for ch in channels])
    return Record(name, t, channels, values, digest)
