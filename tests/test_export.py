"""``export``: a result folder as a table, one row per run; the round trip gives back
the run records' scalar fields."""

from __future__ import annotations

import csv
import gzip
import json
import math
import shutil
import sys
from pathlib import Path

import pytest

from scoutplan.errors import ScoutplanError
from scoutplan.runs.export import CONTRACT_COLUMNS, export_runs, flatten_record

REPO = Path(__file__).resolve().parents[1]
BOX = REPO / "results" / "sweeps" / "box"


def _records(folder: Path) -> list[dict]:
    """The folder's run records read by hand: the packed ones (the committed studies are
    packed, one JSON record a gzip'd line) and any loose run files."""
    packed = folder / "runs.jsonl.gz"
    records = []
    if packed.is_file():
        with gzip.open(packed, "rt", encoding="utf-8") as f:
            records = [json.loads(line) for line in f]
    return records + [json.loads(p.read_text(encoding="utf-8"))
                      for p in sorted((folder / "runs").glob("*.json"))]


def _expected(record: dict, prefix: str = "") -> dict:
    """The record's scalars by walking it independently of ``flatten_record``."""
    out = {}
    for k, v in record.items():
        if isinstance(v, dict):
            out.update(_expected(v, f"{prefix}{k}."))
        elif not isinstance(v, list):
            out[f"{prefix}{k}"] = v
    return out


def _same(cell, value) -> bool:
    if value is None:
        return cell is None or (isinstance(cell, float) and math.isnan(cell))
    if value in ("inf", "-inf"):
        return cell == float(value)
    if isinstance(value, bool):
        return bool(cell) == value and str(cell) in ("True", "False")
    if isinstance(value, (int, float)):
        return float(cell) == float(value)
    return cell == value


def _parse(text: str):
    """A CSV cell back to a value: empty -> None, numbers and booleans as written."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return float(text)
    except ValueError:
        return text


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    out = tmp_path / "sweep"
    shutil.copytree(BOX, out, ignore=shutil.ignore_patterns("figures"))
    return out


def test_csv_round_trip_equals_the_records(folder: Path, tmp_path: Path):
    records = _records(folder)
    info = export_runs(folder, tmp_path / "runs.csv")
    assert info.rows == len(records) > 0
    assert info.columns[: len(CONTRACT_COLUMNS)] == CONTRACT_COLUMNS
    with open(info.path, encoding="utf-8", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(records)
    by_key = {r["run_key"]: r for r in rows}
    for rec in records:
        row = by_key[rec["run_key"]]
        exp = _expected(rec)
        assert set(row) == set(info.columns) and set(exp) <= set(row)
        for col, value in exp.items():
            assert _same(_parse(row[col]), value), (col, row[col], value)
        assert all(row[c] == "" for c in set(row) - set(exp))  # nothing made up


def test_pandas_reads_the_same(folder: Path, tmp_path: Path):
    pd = pytest.importorskip("pandas")
    records = _records(folder)
    info = export_runs(folder, tmp_path / "runs.csv")
    df = pd.read_csv(info.path)
    assert list(df.columns) == list(info.columns) and len(df) == len(records)
    assert df["seed"].dtype.kind == "i" and df["coverage"].dtype.kind == "f"
    for rec in records:
        row = df[df["run_key"] == rec["run_key"]].iloc[0]
        for col, value in _expected(rec).items():
            assert _same(row[col], value), (col, row[col], value)


def test_parquet_round_trip(folder: Path, tmp_path: Path):
    # pyarrow is in the test extra: without it this fails here instead of skipping.
    import pyarrow.parquet as pq

    records = _records(folder)
    info = export_runs(folder, tmp_path / "runs.parquet")
    assert info.rows == len(records) > 0
    table = pq.read_table(info.path)
    assert table.column_names == list(info.columns)
    table = table.to_pylist()
    for rec, row in zip(sorted(records, key=lambda r: r["run_key"]),
                        sorted(table, key=lambda r: r["run_key"]), strict=True):
        for col, value in _expected(rec).items():
            assert _same(row[col], value), (col, row[col], value)


def test_flatten():
    rec = {"scene": "s", "follower_cost": "inf", "tau_opt": None, "ok": True,
           "config": {"motion": {"v_max": 10.0}, "budget": None},
           "history": [{"t": 0.0}], "frames": [[0, 1, 2]]}
    assert flatten_record(rec) == {"scene": "s", "follower_cost": math.inf, "tau_opt": None,
                                   "ok": True, "config.motion.v_max": 10.0,
                                   "config.budget": None}


def test_bad_input(folder: Path, tmp_path: Path):
    with pytest.raises(ScoutplanError, match="unknown table format '.xlsx'"):
        export_runs(folder, tmp_path / "t.xlsx")
    with pytest.raises(ValueError, match="holds no run results"):
        export_runs(tmp_path / "empty", tmp_path / "t.csv")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep"]


def test_parquet_without_pyarrow_is_a_clear_error(folder: Path, tmp_path: Path,
                                                  monkeypatch: pytest.MonkeyPatch):
    # pyarrow is installed with the test extra: hide it (None in sys.modules makes the
    # import fail) to check what a user without it sees.
    monkeypatch.setitem(sys.modules, "pyarrow", None)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    with pytest.raises(ScoutplanError, match="needs pyarrow"):
        export_runs(folder, tmp_path / "t.parquet")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sweep"]
