"""Compact forms of an episode's per-update records for result files.

* **Path snapshots** (written only in results "with arrays"): the optimistic and feasible
  paths each time they changed. A path is stored without its collinear interior points
  (lossless for the polyline), coordinates rounded to 1 mm, and as a difference to the
  previous snapshot of its kind: ``{"t", "head", "tail", "path"}`` means "the first
  ``head`` and the last ``tail`` points of the previous path, with ``path`` between".
  Consecutive optimistic paths mostly share long stretches; on map_112 this takes 232
  snapshots from 171 673 points to 2 334.
* **Thinned history** (results without arrays): the entries where UB, LB or the mode
  change, the first and last, and one whenever coverage has grown by
  :data:`COVERAGE_STEP` since the last kept entry. Read as a right-continuous step
  function (as the plots do), UB, LB and mode are exact and coverage is low by less than
  :data:`COVERAGE_STEP`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

__all__ = [
    "COVERAGE_STEP",
    "decode_path_snapshots",
    "encode_path_snapshots",
    "simplify_path",
    "thin_history",
]

COVERAGE_STEP = 0.005
"""Coverage resolution of a thinned history (fraction of the scene)."""

_DECIMALS = 3  # 1 mm: far below any map's cell


def simplify_path(path: np.ndarray) -> np.ndarray:
    """``path`` (N, 2) without the interior points that lie on the straight segment
    between their neighbours in the same direction (the drawn polyline is unchanged)."""
    p = np.asarray(path, dtype=np.float64).reshape(-1, 2)
    if len(p) < 3:
        return p
    d = np.diff(p, axis=0)
    cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    dot = np.einsum("ij,ij->i", d[:-1], d[1:])
    scale = np.hypot(*d[:-1].T) * np.hypot(*d[1:].T)
    keep = np.ones(len(p), dtype=bool)
    keep[1:-1] = ~((np.abs(cross) <= 1e-12 * np.maximum(scale, 1e-300)) & (dot > 0))
    return p[keep]


def encode_path_snapshots(snapshots: Sequence[tuple[float, np.ndarray]]) -> list[dict[str, Any]]:
    """The compact JSON form of ``[(t, path), ...]`` (see the module docstring)."""
    out: list[dict[str, Any]] = []
    prev: list[list[float]] = []
    for t, path in snapshots:
        p = np.round(simplify_path(path), _DECIMALS).tolist()
        n = min(len(p), len(prev))
        head = 0
        while head < n and p[head] == prev[head]:
            head += 1
        tail = 0
        while tail < n - head and p[-1 - tail] == prev[-1 - tail]:
            tail += 1
        out.append({"t": float(t), "head": head, "tail": tail,
                    "path": p[head: len(p) - tail]})
        prev = p
    return out


def decode_path_snapshots(encoded: Sequence[Mapping[str, Any]]
                          ) -> list[tuple[float, np.ndarray]]:
    """``[(t, path), ...]`` from :func:`encode_path_snapshots`' output.

    Raises
    ------
    ValueError
        If an entry is malformed (a head or tail longer than the previous path).
    """
    out: list[tuple[float, np.ndarray]] = []
    prev: list[list[float]] = []
    for k, e in enumerate(encoded):
        head, tail = int(e.get("head", 0)), int(e.get("tail", 0))
        if head < 0 or tail < 0 or head + tail > len(prev):
            raise ValueError(f"path snapshot {k}: head {head} + tail {tail} exceed the "
                             f"previous path's {len(prev)} points")
        mid = [list(map(float, q)) for q in e.get("path", [])]
        p = prev[:head] + mid + (prev[len(prev) - tail:] if tail else [])
        out.append((float(e["t"]), np.asarray(p, dtype=np.float64).reshape(-1, 2)))
        prev = p
    return out


def thin_history(history: Sequence[Mapping[str, Any]], coverage_step: float = COVERAGE_STEP
                 ) -> list[dict[str, Any]]:
    """The entries of ``history`` a step-function reading needs (see the module
    docstring): UB, LB and mode exact, coverage within ``coverage_step``."""
    out: list[dict[str, Any]] = []
    last: Mapping[str, Any] | None = None
    n = len(history)
    for i, e in enumerate(history):
        if (
            last is None
            or i == n - 1
            or any(e.get(k) != last.get(k) for k in ("ub", "lb", "mode"))
            or float(e.get("coverage") or 0.0) - float(last.get("coverage") or 0.0)
            >= coverage_step
        ):
            out.append(dict(e))
            last = e
    return out
