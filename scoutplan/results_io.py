"""Result files: JSON encoding of records, atomic writes, and reading run files back.

The one place where scoutplan writes and reads result JSON (``scoutplan run``'s file,
a sweep's ``DIR/config.json`` and ``DIR/runs/*.json``, ``DIR/runs.jsonl``), used by the
CLI, the sweep and the plotting.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ._text import one_line
from .errors import ResultFileError

__all__ = [
    "FAILED",
    "atomic_output",
    "failed_runs",
    "finished_runs",
    "is_failed",
    "load_result",
    "load_runs",
    "read_run_file",
    "to_jsonable",
    "write_json_atomic",
]


def to_jsonable(obj: Any) -> Any:
    """``obj`` with NumPy types made plain and non-finite floats made JSON-safe.

    ``inf``/``-inf`` become the strings ``"inf"``/``"-inf"`` (as ``EpisodeResult`` writes
    costs) and NaN becomes ``None``, so that the file is strict JSON.
    """
    if isinstance(obj, Mapping):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return to_jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        if math.isnan(x):
            return None
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return x
    if isinstance(obj, Path):
        return str(obj)
    return obj


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str], *, keep_suffix: bool = False
                  ) -> Iterator[str]:
    """A temporary file beside ``path`` that becomes ``path`` when the block succeeds.

    Every file scoutplan writes (result JSON, figures, tables, animations) goes through
    here, so that no partial file ever exists at ``path``. The temporary file ends in
    ``.tmp``, so that a killed writer's leftover never matches ``runs/*.json``; with
    ``keep_suffix`` it ends in the target's suffix instead (for writers that choose the
    format by it). It gets the mode a plain ``open`` would give (``mkstemp``'s own is
    private) and is renamed over ``path`` (``os.replace`` is atomic on POSIX and
    Windows); on any error it is removed.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    suffix = (target.suffix or ".tmp") if keep_suffix else ".tmp"
    fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=suffix)
    os.close(fd)
    try:
        yield tmp
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json_atomic(path: str | os.PathLike[str], obj: Any) -> Path:
    """Write ``obj`` as JSON to ``path`` so that no partial file ever exists there
    (see :func:`atomic_output`); the text is flushed to disk before the rename."""
    text = json.dumps(to_jsonable(obj), indent=1, allow_nan=False)
    with atomic_output(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
        f.write("\n")
        f.flush()
        os.fsync(f.fileno())
    return Path(path)


def read_run_file(path: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The run record in ``path``, or None if it is unreadable or not a complete record
    (a complete record is a JSON object with a ``status``)."""
    try:
        with open(path, encoding="utf-8") as f:
            d = json.load(f)
    except (OSError, ValueError):
        return None
    return d if isinstance(d, dict) and "status" in d else None


def load_result(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The run record of one episode's JSON file (``scoutplan run --out``, a sweep's
    ``runs/*.json``).

    Raises
    ------
    ResultFileError
        With one line, if the file is missing, unreadable, or not a run record.
    """
    src = Path(path)
    if not src.is_file():
        raise ResultFileError(f"no such result file {src}")
    try:
        record = json.loads(src.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as e:
        raise ResultFileError(f"{src}: not a readable JSON result ({one_line(e)})") from None
    if not isinstance(record, dict) or "scene" not in record:
        raise ResultFileError(f"{src}: not a scoutplan run result (no 'scene')")
    return record


FAILED = "FAILED"
"""``status`` of a sweep run that ended without a result (error, timeout or crash)."""


def is_failed(record: Mapping[str, Any]) -> bool:
    """True for the record of a failed sweep run (``status: "FAILED"``)."""
    return record.get("status") == FAILED


def finished_runs(runs_dir: str | os.PathLike[str]) -> set[str]:
    """Stems of the complete run files in ``runs_dir`` (an unreadable one, or the record
    of a failed run, does not count)."""
    return {p.stem for p in Path(runs_dir).glob("*.json")
            if (d := read_run_file(p)) is not None and not is_failed(d)}


def failed_runs(runs_dir: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """Stem -> record of the failed runs in ``runs_dir``."""
    return {p.stem: d for p in Path(runs_dir).glob("*.json")
            if (d := read_run_file(p)) is not None and is_failed(d)}


def load_runs(out_dir: str | os.PathLike[str], *,
              include_failed: bool = False) -> list[dict[str, Any]]:
    """Every complete run record of a result folder (``runs/*.json`` and ``runs.jsonl``).

    Parameters
    ----------
    include_failed : bool
        Also return the records of failed runs (``status: "FAILED"``, no measurements).

    Raises
    ------
    ResultFileError
        If the folder holds no runs.
    """
    out = Path(out_dir)
    runs = [d for p in sorted((out / "runs").glob("*.json"))
            if (d := read_run_file(p)) is not None and (include_failed or not is_failed(d))]
    jsonl = out / "runs.jsonl"
    if jsonl.is_file():
        for line in jsonl.read_text(encoding="utf-8").splitlines():
            try:
                d = json.loads(line)
            except ValueError:
                continue  # a torn last line of a killed writer
            if isinstance(d, dict) and "status" in d and (include_failed or not is_failed(d)):
                runs.append(d)
    if not runs:
        raise ResultFileError(f"{out} holds no run results (expected {out / 'runs'}/*.json)")
    return runs
