"""Cost kernels of the OMPL followers (numba) and cost-aware path shortcutting.

The one definition of "motion cost" and "motion validity" (a motion is valid iff its
cost is finite) used by both OMPL planners is :func:`scoutplan.maps.grid.segment_cost`, the
exact line integral of the piecewise-constant cost along one straight segment (the
same integral :func:`scoutplan.path_cost` sums). This module batches it for roadmap
edges (:func:`edge_costs`, :func:`point_costs`) and uses it to shortcut paths
(:func:`shortcut_path`; OMPL's own ``reduceVertices`` ignores the objective and can
raise the cost).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from scoutplan.maps.grid import _BORDER_EPS, GridMap, path_cost, segment_cost

__all__ = ["edge_costs", "point_costs", "segment_cost", "shortcut_path", "warm_kernels"]


@numba.njit(cache=True)
def edge_costs(
    cost: np.ndarray,
    uv: np.ndarray,
    ea: np.ndarray,
    eb: np.ndarray,
    idx: np.ndarray,
    eps: float,
    scale: float,
    out: np.ndarray,
) -> None:
    """``out[e] = scale * segment_cost(uv[ea[e]] -> uv[eb[e]])`` for every ``e`` in ``idx``."""
    for k in range(idx.shape[0]):
        e = idx[k]
        a = ea[e]
        b = eb[e]
        out[e] = scale * segment_cost(cost, uv[a, 0], uv[a, 1], uv[b, 0], uv[b, 1], eps)


@numba.njit(cache=True)
def point_costs(
    cost: np.ndarray, u: float, v: float, uv: np.ndarray, nb: np.ndarray, eps: float
) -> np.ndarray:
    """Cost (cell units) of the segments from ``(u, v)`` to ``uv[nb[k]]``."""
    out = np.empty(nb.shape[0])
    for k in range(nb.shape[0]):
        j = nb[k]
        out[k] = segment_cost(cost, u, v, uv[j, 0], uv[j, 1], eps)
    return out


@numba.njit(cache=True)
def _shortcut_dp(
    cost: np.ndarray, uv: np.ndarray, window: int, c_min: float, eps: float
) -> np.ndarray:
    """Cheapest sub-polyline of ``uv`` (keeping both ends), jumps of at most ``window``.

    The one-step jump from ``j - 1`` is scored first; then longer jumps, longest first,
    each skipped without integrating it when even the bound ``c_min * length`` cannot
    beat the best way to ``j`` so far. Among jumps that tie (to 1e-12, e.g. along a
    straight run of points) the longest wins, so the result has few vertices.
    """
    m = uv.shape[0]
    best = np.full(m, np.inf)
    prev = np.full(m, -1, dtype=np.int64)
    best[0] = 0.0
    for j in range(1, m):
        if best[j - 1] < np.inf:
            best[j] = best[j - 1] + segment_cost(
                cost, uv[j - 1, 0], uv[j - 1, 1], uv[j, 0], uv[j, 1], eps
            )
            prev[j] = j - 1
        for i in range(max(0, j - window), j - 1):
            if best[i] == np.inf:
                continue
            tol = 1e-12 * best[j] if best[j] < np.inf else 0.0
            d = math.hypot(uv[j, 0] - uv[i, 0], uv[j, 1] - uv[i, 1])
            if best[i] + c_min * d > best[j] + tol:
                continue
            c = best[i] + segment_cost(cost, uv[i, 0], uv[i, 1], uv[j, 0], uv[j, 1], eps)
            if c <= best[j] + tol:
                best[j] = c
                prev[j] = i
    n = 1
    k = m - 1
    while prev[k] >= 0:
        n += 1
        k = prev[k]
    keep = np.empty(n, dtype=np.int64)
    k = m - 1
    for q in range(n - 1, -1, -1):
        keep[q] = k
        k = prev[k]
    return keep


def _densify(uv: np.ndarray, step: float) -> np.ndarray:
    """Insert points so that no segment is longer than ``step`` (cell units)."""
    seg = np.diff(uv, axis=0)
    n = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / step).astype(np.int64))
    parts = [uv[:1]]
    for k in range(seg.shape[0]):
        t = (np.arange(1, n[k] + 1) / n[k])[:, None]
        parts.append(uv[k] + t * seg[k])
    out = np.concatenate(parts)
    out[-1] = uv[-1]  # keep the end bit-exact
    return out


def shortcut_path(
    grid: GridMap, path: np.ndarray, rounds: int = 2, step: float = 2.0, window: int = 32
) -> np.ndarray:
    """Cost-aware shortcutting of a world-coordinate polyline on ``grid``.

    Each round subdivides the path into pieces of at most ``step`` cells and keeps the
    cheapest sub-sequence of those points (dynamic programming over jumps of at most
    ``window`` points, each jump scored by the exact line integral). The ends are kept
    exactly. The result is accepted only if it is not more expensive than the input, so
    the cost never goes up.

    Parameters
    ----------
    grid : GridMap
    path : numpy.ndarray, shape (N, 2)
        World ``(x, y)``; a valid (finite-cost) path.
    rounds, step, window : int, float, int
        Subdivide-and-shortcut rounds, subdivision length (cells), longest jump (points).

    Returns
    -------
    numpy.ndarray, shape (M, 2)
    """
    p = np.ascontiguousarray(path, dtype=np.float64)
    if p.shape[0] < 3:
        return p
    r = grid.resolution
    ox, oy = grid.origin
    best = p
    best_cost = path_cost(grid, p)
    if not math.isfinite(best_cost):
        return p
    for _ in range(rounds):
        uv = np.column_stack(((best[:, 0] - ox) / r, (best[:, 1] - oy) / r))
        dense = _densify(uv, step)
        keep = _shortcut_dp(grid.cost, dense, window, grid.c_min, _BORDER_EPS)
        cand_uv = dense[keep]
        cand = np.column_stack((ox + cand_uv[:, 0] * r, oy + cand_uv[:, 1] * r))
        cand[0] = p[0]
        cand[-1] = p[-1]
        c = path_cost(grid, cand)
        if not c <= best_cost:
            break
        improved = c < best_cost * (1.0 - 1e-12)
        best, best_cost = cand, c
        if not improved:
            break
    return best



def warm_kernels() -> None:
    """Compile (or load from numba's cache) every kernel once."""
    c = np.ones((2, 2))
    uv = np.array([[0.5, 0.5], [1.5, 1.2]])
    segment_cost(c, 0.5, 0.5, 1.5, 1.5, _BORDER_EPS)
    out = np.empty(1)
    z = np.zeros(1, dtype=np.int64)
    edge_costs(c, uv, z, z + 1, z, _BORDER_EPS, 1.0, out)
    point_costs(c, 0.1, 0.1, uv, z, _BORDER_EPS)
    _shortcut_dp(c, uv, 4, 1.0, _BORDER_EPS)

