"""A run's time series: plain numpy arrays per pantograph, to Parquet or CSV and back.

File layout (one wide table, one row per recorded sample): the column ``t_s`` and, for
each pantograph named ``<name>``, the columns ``<name>/<channel>`` for every channel of
`CHANNELS` (units in the names). The Parquet schema metadata keeps the pantograph order
(key ``pancat.pantographs``) and, when given, how the run was made (key
``pancat.provenance``, JSON: `pancat.provenance.run_provenance`); every field carries its
unit as field metadata (``{"unit": "N"}``, `UNITS`; `parquet_units` reads them back). A
CSV is read back in column order.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pancat.errors import InputError

CHANNELS: tuple[str, ...] = (
    "x_m",  # pantograph position along the line [m]
    "force_raw_N",  # contact force from the contact law [N]
    "force_filtered_N",  # zero-phase low-passed contact force [N]
    "strip_height_m",  # contact strip height at the contact point [m]
    "contact_offset_m",  # contact point's position on the strip from its centre [m]
    "wire_uplift_m",  # contact wire uplift at the pantograph (from its static height) [m]
    "wind_m_per_s",  # lateral wind velocity seen by the pantograph [m/s]
)
UNITS: dict[str, str] = {
    "t_s": "s", "x_m": "m", "force_raw_N": "N", "force_filtered_N": "N",
    "strip_height_m": "m", "contact_offset_m": "m", "wire_uplift_m": "m",
    "wind_m_per_s": "m/s",
}
"""Unit of the time column and of each channel (SI; also the suffix of its name)."""
TIME_COLUMN = "t_s"
PARQUET_FILE = "timeseries.parquet"
CSV_FILE = "timeseries.csv"
_META_KEY = b"pancat.pantographs"
PROVENANCE_META_KEY = b"pancat.provenance"


@dataclass
class PantographSeries:
    """The channels of one pantograph; every array has shape (n,) (NaN = not computed).

    Attributes:
        name: pantograph name (e.g. "leading"); no "/" in it.
        x_m: position [m]; this and the other channels (`force_raw_N`,
            `force_filtered_N`, `strip_height_m`, `contact_offset_m`, `wire_uplift_m`,
            `wind_m_per_s`): see `CHANNELS` for meaning and units.
    """

    name: str
    x_m: np.ndarray
    force_raw_N: np.ndarray
    force_filtered_N: np.ndarray
    strip_height_m: np.ndarray
    contact_offset_m: np.ndarray
    wire_uplift_m: np.ndarray
    wind_m_per_s: np.ndarray
    extra: dict = field(default_factory=dict)  # more channels {name: (n,)}, e.g. per wire

    @classmethod
    def empty(cls, name: str, n: int) -> PantographSeries:
        """Preallocated channels of length n, filled with NaN."""
        return cls(name, *(np.full(n, np.nan) for _ in CHANNELS))  # type: ignore[arg-type]

    def truncated(self, n: int) -> PantographSeries:
        """The first n samples (views, not copies)."""
        return PantographSeries(self.name, *(getattr(self, c)[:n] for c in CHANNELS),
                                extra={c: v[:n] for c, v in self.extra.items()})  # type: ignore[misc]


@dataclass
class RunTimeSeries:
    """Time t [s], shape (n,), and the series of each pantograph (leading first)."""

    t_s: np.ndarray
    pantographs: list[PantographSeries] = field(default_factory=list)

    def __post_init__(self) -> None:
        n = np.shape(self.t_s)[0]
        for p in self.pantographs:
            if "/" in p.name:
                raise ValueError(f"pantograph name {p.name!r} must not contain '/'")
            for c in CHANNELS:
                if np.shape(getattr(p, c)) != (n,):
                    raise ValueError(f"{p.name}/{c} must have shape ({n},)")

    def __getitem__(self, name: str) -> PantographSeries:
        for p in self.pantographs:
            if p.name == name:
                return p
        raise KeyError(name)

    def columns(self) -> dict[str, np.ndarray]:
        """Wide-table columns: ``t_s`` and ``<name>/<channel>``, in file order."""
        cols = {TIME_COLUMN: np.asarray(self.t_s, float)}
        for p in self.pantographs:
            for c in CHANNELS:
                cols[f"{p.name}/{c}"] = np.asarray(getattr(p, c), float)
            for c, v in p.extra.items():
                cols[f"{p.name}/{c}"] = np.asarray(v, float)
        return cols

    @classmethod
    def from_columns(cls, cols: dict[str, np.ndarray], names: list[str] | None = None):
        """Inverse of `columns`; pantograph order from `names` or first appearance."""
        if TIME_COLUMN not in cols:
            raise ValueError(f"missing column {TIME_COLUMN!r}")
        if names is None:
            names = list(dict.fromkeys(k.split("/", 1)[0] for k in cols if "/" in k))
        pans = []
        for name in names:
            missing = [c for c in CHANNELS if f"{name}/{c}" not in cols]
            if missing:
                raise ValueError(f"pantograph {name!r}: missing columns {missing}")
            extra = {k.split("/", 1)[1]: np.asarray(v, float) for k, v in cols.items()
                     if k.startswith(f"{name}/") and k.split("/", 1)[1] not in CHANNELS}
            pans.append(PantographSeries(  # type: ignore[misc]
                name, *(np.asarray(cols[f"{name}/{c}"], float) for c in CHANNELS),  # type: ignore[arg-type]
                extra=extra))
        return cls(np.asarray(cols[TIME_COLUMN], float), pans)


def write_parquet(series: RunTimeSeries, path: str | Path,
                  provenance: Mapping[str, Any] | None = None) -> Path:
    """Write the series to a Parquet file (a folder gets `timeseries.parquet`).

    Args:
        series: the time series.
        path: the file or its folder.
        provenance: how the run was made (`pancat.provenance.run_provenance`), stored as
            JSON under the schema metadata key ``pancat.provenance``; None: not stored.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = _file_in(path, PARQUET_FILE)
    cols = series.columns()
    fields = [pa.field(name, pa.float64(), metadata={"unit": _unit(name)}) for name in cols]
    meta = {_META_KEY: json.dumps([p.name for p in series.pantographs]).encode()}
    if provenance is not None:
        from pancat.results.summary import json_ready

        meta[PROVENANCE_META_KEY] = json.dumps(json_ready(provenance),
                                               allow_nan=False).encode()
    table = pa.table(list(cols.values()), schema=pa.schema(fields, metadata=meta))
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(table, tmp)
    tmp.replace(path)
    return path


def _unit(column: str) -> str:
    return UNITS[column.rsplit("/", 1)[-1]]


def parquet_units(path: str | Path) -> dict[str, str]:
    """Column -> unit, read from the fields' metadata of a file written by `write_parquet`."""
    import pyarrow.parquet as pq

    schema = pq.read_schema(_file_in(path, PARQUET_FILE, create=False))
    return {f.name: (f.metadata or {}).get(b"unit", b"").decode() for f in schema}


def parquet_provenance(path: str | Path) -> dict[str, Any] | None:
    """The provenance block stored by `write_parquet`, or None."""
    import pyarrow.parquet as pq

    raw = (pq.read_schema(_file_in(path, PARQUET_FILE, create=False)).metadata
           or {}).get(PROVENANCE_META_KEY)
    return None if raw is None else json.loads(raw)


def read_parquet(path: str | Path) -> RunTimeSeries:
    """Read a file written by `write_parquet`."""
    import pyarrow.parquet as pq

    table = pq.read_table(_file_in(path, PARQUET_FILE, create=False))
    raw = (table.schema.metadata or {}).get(_META_KEY)
    names = json.loads(raw) if raw else None
    cols = {n: table.column(n).to_numpy() for n in table.column_names}
    return RunTimeSeries.from_columns(cols, names)


def write_csv(series: RunTimeSeries, path: str | Path) -> Path:
    """Write the series as CSV with a header row (a folder gets `timeseries.csv`).

    Floats are written with 17 significant digits so that they read back bit for bit.
    """
    path = _file_in(path, CSV_FILE)
    cols = series.columns()
    data = np.column_stack(list(cols.values()))
    tmp = path.with_name(f".{path.name}.tmp")
    np.savetxt(tmp, data, delimiter=",", header=",".join(cols), comments="", fmt="%.17g")
    tmp.replace(path)
    return path


def read_csv(path: str | Path) -> RunTimeSeries:
    """Read a file written by `write_csv`."""
    path = _file_in(path, CSV_FILE, create=False)
    with path.open(encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return RunTimeSeries.from_columns({h: data[:, i] for i, h in enumerate(header)})


def _file_in(path: str | Path, default_name: str, create: bool = True) -> Path:
    path = Path(path)
    if path.is_dir() or not path.suffix:
        path = path / default_name
    if create:
        path.parent.mkdir(parents=True, exist_ok=True)
    elif not path.is_file():
        raise InputError(str(path), None, "file not found")
    return path

