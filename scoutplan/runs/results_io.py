"""Result files: JSON encoding of records, atomic writes, and reading run files back.

The one place where scoutplan writes and reads result JSON (``scoutplan run``'s file,
a sweep's ``DIR/config.json`` and ``DIR/runs/*.json``, ``DIR/runs.jsonl``, and the packed
``DIR/runs.jsonl.gz``), used by the CLI, the sweep and the plotting.

A sweep writes one file per run, so that a killed sweep loses nothing and resumes.
A finished folder can be *packed* (:func:`pack_runs`, ``scoutplan pack DIR``): every run
file goes into one gzip'd JSON-lines file, about ten times smaller, which is how the
committed studies under ``results/sweeps/`` are stored. A packed folder reads and resumes
like an unpacked one; a loose run file wins over a packed record of the same run (a run
retried after packing).
"""

from __future__ import annotations

import contextlib
import gzip
import json
import math
import os
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from scoutplan._text import one_line
from scoutplan.errors import ResultFileError

__all__ = [
    "FAILED",
    "atomic_output",
    "is_failed",
    "load_result",
    "load_runs",
    "pack_runs",
    "read_run_file",
    "run_records",
    "to_jsonable",
    "write_json_atomic",
    "write_text_atomic",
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


def write_text_atomic(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` so that no partial file ever exists there (see
    :func:`atomic_output`): the reports' summaries and tables."""
    with atomic_output(path) as tmp:
        Path(tmp).write_text(text, encoding="utf-8")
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


PACKED = "runs.jsonl.gz"
"""File name of a folder's packed runs (see :func:`pack_runs`)."""

FAILED = "FAILED"
"""``status`` of a sweep run that ended without a result (error, timeout or crash)."""


def is_failed(record: Mapping[str, Any]) -> bool:
    """True for the record of a failed sweep run (``status: "FAILED"``)."""
    return record.get("status") == FAILED


def _packed(out_dir: Path) -> dict[str, dict[str, Any]]:
    """Run key -> record of ``out_dir``'s packed runs (none if it has no pack).

    Raises
    ------
    ResultFileError
        If the pack exists but cannot be read: it is written atomically, so a damaged
        one is not a killed writer's leftover and must not be taken as "no runs".
    """
    path = out_dir / PACKED
    if not path.is_file():
        return {}
    records: dict[str, dict[str, Any]] = {}
    try:
        with gzip.open(path, "rt", encoding="utf-8") as f:
            for n, line in enumerate(f, start=1):
                d = json.loads(line)
                if not isinstance(d, dict) or "status" not in d or "run_key" not in d:
                    raise ValueError(f"line {n} is not a run record with a run_key")
                records[str(d["run_key"])] = d
    except (OSError, EOFError, UnicodeDecodeError, ValueError) as e:
        raise ResultFileError(f"{path}: cannot read the packed runs ({one_line(e)})") from None
    return records


def run_records(out_dir: str | os.PathLike[str]) -> dict[str, dict[str, Any]]:
    """Run key -> record of every readable run of a sweep folder, failed ones included:
    the packed runs (``runs.jsonl.gz``) overlaid by the loose ``runs/*.json`` files."""
    out = Path(out_dir)
    records = _packed(out)
    for p in sorted((out / "runs").glob("*.json")):
        if (d := read_run_file(p)) is not None:
            records[p.stem] = d
    return dict(sorted(records.items()))


def pack_runs(out_dir: str | os.PathLike[str]) -> tuple[int, int, int]:
    """Pack a sweep folder's run files into ``DIR/runs.jsonl.gz`` and remove them.

    Records are merged with an existing pack (a loose file wins), sorted by run key and
    written as compact JSON lines, gzip'd with a zero timestamp: packing the same runs
    twice gives the same bytes, so a committed pack changes only when its runs do. The
    pack is complete on disk before any run file is removed, so a kill at any point
    loses nothing. The caller keeps sweeps off the folder (``scoutplan pack`` takes the
    sweep's lock).

    Returns
    -------
    (runs, bytes before, bytes after)
        How many records the pack holds, and the size of the run files plus the old
        pack before and of the new pack after.

    Raises
    ------
    ResultFileError
        If the folder holds no runs, or its pack cannot be read.
    """
    out = Path(out_dir)
    loose = sorted((out / "runs").glob("*.json"))
    records = run_records(out)
    if not records:
        raise ResultFileError(f"{out} holds no run results to pack "
                              f"(expected {out / 'runs'}/*.json)")
    pack = out / PACKED
    before = sum(p.stat().st_size for p in loose) + (pack.stat().st_size if pack.is_file()
                                                     else 0)
    lines = "".join(json.dumps(to_jsonable({**d, "run_key": k}), separators=(",", ":"),
                               allow_nan=False) + "\n" for k, d in records.items())
    data = gzip.compress(lines.encode("utf-8"), compresslevel=9, mtime=0)
    with atomic_output(pack) as tmp, open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    for p in loose:
        if read_run_file(p) is not None:  # unreadable leftovers stay for a human to see
            p.unlink()
    return len(records), before, len(data)


def load_runs(out_dir: str | os.PathLike[str], *,
              include_failed: bool = False) -> list[dict[str, Any]]:
    """Every complete run record of a result folder (``runs/*.json``, ``runs.jsonl.gz``
    and ``runs.jsonl``), in run-key order.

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
    runs = [d for d in run_records(out).values() if include_failed or not is_failed(d)]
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
        raise ResultFileError(f"{out} holds no run results (expected {out / 'runs'}/*.json "
                              f"or {out / PACKED})")
    return runs
