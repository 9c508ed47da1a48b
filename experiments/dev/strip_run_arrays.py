"""Shrink committed sweep folders in place: drop the per-run arrays and thin the history.

Each ``DIR/runs/*.json`` loses ``follower_path``, ``optimistic_path``, ``scout_path``,
``frames`` and ``path_snapshots``, its history is thinned as a sweep without arrays
writes it (:func:`scoutplan.core.compact.thin_history`: UB, LB and mode exact, coverage within
0.5 %), and it is marked ``"arrays": false``; ``DIR/config.json`` gets ``arrays: false``
so that re-running the sweep command completes the folder in the same form. Every
scalar of a record stays as it was. Files are rewritten atomically; running the script
again changes nothing.

    python experiments/dev/strip_run_arrays.py results/sweeps/*
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from scoutplan.core.compact import thin_history
from scoutplan.runs.results_io import write_json_atomic

ARRAY_KEYS = ("follower_path", "optimistic_path", "scout_path", "frames", "path_snapshots")


def strip_record(record: dict) -> dict:
    """The record without arrays and with a thinned history (idempotent)."""
    out = {k: v for k, v in record.items() if k not in ARRAY_KEYS}
    out["history"] = thin_history(record.get("history") or [])
    out["arrays"] = False
    return out


def strip_folder(folder: Path) -> tuple[int, int, int]:
    """(runs, bytes before, bytes after) of one sweep folder."""
    before = after = n = 0
    for p in sorted((folder / "runs").glob("*.json")):
        before += p.stat().st_size
        record = json.loads(p.read_text(encoding="utf-8"))
        stripped = strip_record(record)
        if stripped != record:
            write_json_atomic(p, stripped)
        after += p.stat().st_size
        n += 1
    cfg = folder / "config.json"
    if cfg.is_file():
        c = json.loads(cfg.read_text(encoding="utf-8"))
        if c.get("arrays") is not False:
            c["arrays"] = False
            write_json_atomic(cfg, c)
    return n, before, after


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path, metavar="DIR")
    a = ap.parse_args(argv)
    for d in a.folders:
        if not (d / "runs").is_dir():
            print(f"error: {d} is not a sweep folder (no runs/)", file=sys.stderr)
            return 2
    total_b = total_a = 0
    for d in a.folders:
        n, b, after = strip_folder(d)
        total_b, total_a = total_b + b, total_a + after
        print(f"{d}: {n} runs, {b / 1e6:.1f} MB -> {after / 1e6:.1f} MB")
    print(f"total: {total_b / 1e6:.1f} MB -> {total_a / 1e6:.1f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
