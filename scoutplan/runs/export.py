"""Result folders (or one run's JSON) as tables: one row per run, the record's scalar
fields as columns.

Flattening (what a column is):

* a top-level scalar of the record (``scene``, ``status``, ``tau_first``, ...) is a
  column of the same name;
* a nested mapping is flattened with ``.`` between the keys, as ``pandas.json_normalize``
  does: ``timings.follower_s``, ``config.motion.v_max``, ``follower_options.time_limit``;
* lists (the history, paths, frames, path snapshots) are left out: a table holds one
  value per run and column;
* JSON's stand-ins are undone: ``"inf"``/``"-inf"`` become floats, ``null`` an empty cell.

Columns are the run fields of the contract first (``scene, method, follower, seed,
status, tau_first, tau_opt, tau_term, coverage, follower_cost, optimal_cost, sim_time_s,
wall_time_s``), then every other column in the order first met; a run without a column
has an empty cell there.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from scoutplan.errors import ScoutplanError
from scoutplan.runs.results_io import atomic_output

__all__ = ["CONTRACT_COLUMNS", "ExportInfo", "export_runs", "flatten_record", "runs_table"]

CONTRACT_COLUMNS = ("scene", "method", "follower", "seed", "status", "tau_first", "tau_opt",
                    "tau_term", "coverage", "follower_cost", "optimal_cost", "sim_time_s",
                    "wall_time_s")
FORMATS = (".csv", ".parquet")
Scalar = str | int | float | bool | None


@dataclass(frozen=True)
class ExportInfo:
    """What :func:`export_runs` wrote: the file, its rows and columns."""

    path: Path
    rows: int
    columns: tuple[str, ...]


def _scalar(v: Any) -> Scalar:
    if isinstance(v, str) and v in ("inf", "-inf"):
        return float(v)
    return v


def flatten_record(record: Mapping[str, Any], prefix: str = "") -> dict[str, Scalar]:
    """The scalar fields of a run record as one flat mapping (see the module docstring).

    Examples
    --------
    >>> flatten_record({"seed": 1, "follower_cost": "inf", "timings": {"gains_s": 0.5},
    ...                 "history": [{"t": 0}]})
    {'seed': 1, 'follower_cost': inf, 'timings.gains_s': 0.5}
    """
    out: dict[str, Scalar] = {}
    for key, v in record.items():
        name = f"{prefix}{key}"
        if isinstance(v, Mapping):
            out.update(flatten_record(v, prefix=f"{name}."))
        elif v is None or isinstance(v, (str, int, float, bool)):
            out[name] = _scalar(v)
    return out


def runs_table(runs: Iterable[Mapping[str, Any]]
               ) -> tuple[tuple[str, ...], list[dict[str, Scalar]]]:
    """Columns and rows (flattened records) of ``runs``."""
    rows = [flatten_record(r) for r in runs]
    seen: dict[str, None] = {}
    for row in rows:
        for k in row:
            seen.setdefault(k, None)
    first = [c for c in CONTRACT_COLUMNS if c in seen]
    rest = [c for c in seen if c not in CONTRACT_COLUMNS]
    return tuple(first + rest), rows


def _cell(v: Scalar) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        if math.isnan(v):
            return ""
        return repr(v)  # shortest text that reads back to the same float
    return str(v)


def _write_csv(path: str, columns: Sequence[str], rows: Sequence[Mapping[str, Scalar]]) -> None:
    with open(path, "w", encoding="utf-8", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for row in rows:
            w.writerow([_cell(row.get(c)) for c in columns])


def _write_parquet(path: str, columns: Sequence[str],
                   rows: Sequence[Mapping[str, Scalar]]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    arrays = []
    for c in columns:
        values = [row.get(c) for row in rows]
        try:
            arrays.append(pa.array(values))
        except (pa.ArrowInvalid, pa.ArrowTypeError):
            # mixed kinds in one column (a number here, text there): keep it as text
            arrays.append(pa.array([None if v is None else str(v) for v in values]))
    pq.write_table(pa.Table.from_arrays(arrays, names=list(columns)), path)


def export_runs(source: str | os.PathLike[str] | Sequence[Mapping[str, Any]],
                out: str | os.PathLike[str]) -> ExportInfo:
    """Write the runs of a result folder as a table: ``.csv``, or ``.parquet`` where
    pyarrow is installed.

    Parameters
    ----------
    source : path or sequence of records
        A result folder (read with :func:`scoutplan.load_runs`), one run's JSON file
        (``scoutplan run --out``; read with :func:`scoutplan.load_result`, one row), or
        the records.
    out : path
        The table; written to a temporary file beside it and renamed at the end, so no
        partial file is ever left.

    Returns
    -------
    ExportInfo

    Raises
    ------
    ScoutplanError
        An unknown extension, or ``.parquet`` without pyarrow.
    ValueError
        A folder that holds no runs, or a file that is not a run's JSON
        (:class:`~scoutplan.errors.ResultFileError`).
    """
    target = Path(out)
    suffix = target.suffix.lower()
    if suffix not in FORMATS:
        raise ScoutplanError(f"unknown table format {suffix or '(none)'!r} for {target}: use "
                             f"{' or '.join(FORMATS)}")
    if suffix == ".parquet":
        try:
            import pyarrow.parquet  # noqa: F401
        except ImportError:
            raise ScoutplanError("writing .parquet needs pyarrow (pip install pyarrow); "
                                 "write a .csv instead") from None
    if isinstance(source, (str, os.PathLike)):
        from scoutplan.runs.results_io import load_result, load_runs

        # One run's JSON (`scoutplan run --out`) is a table of one row.
        runs = [load_result(source)] if Path(source).is_file() else load_runs(source)
    else:
        runs = list(source)
    columns, rows = runs_table(runs)
    write = _write_csv if suffix == ".csv" else _write_parquet
    with atomic_output(target, keep_suffix=True) as tmp:
        write(tmp, columns, rows)
    return ExportInfo(target, len(rows), columns)
