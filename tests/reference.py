"""Outside references for the tests, written independently of scoutplan's kernels.

:func:`line_integral` is a plain NumPy re-implementation of the exact line integral of
a piecewise-constant cost map along a polyline, from the documented rule of
:func:`scoutplan.path_cost` (not from its code): each straight piece is cut at every
grid line it crosses, and each part is charged the cost of the cell holding its
midpoint times its length; a part that runs along a cell border is charged the mean of
the map cells on either side; a part in a blocked cell (or outside the map) makes the
integral infinite. It loops in Python and sorts all crossings at once: slow, obvious,
and sharing no code with the numba kernels it checks.
"""

from __future__ import annotations

import math

import numpy as np

_ON_LINE = 1e-9  # cells: a midpoint this close to a grid line is on it (the documented rule)


def line_integral(cost: np.ndarray, traversable: np.ndarray, resolution: float,
                  origin: tuple[float, float], path: np.ndarray) -> float:
    """Cost * metres of the world polyline ``path`` (N, 2) on a cost map."""
    h, w = cost.shape
    r = float(resolution)
    ox, oy = float(origin[0]), float(origin[1])
    uv = (np.asarray(path, dtype=np.float64) - (ox, oy)) / r  # (col, row) in cells
    total = 0.0
    for (u0, v0), (u1, v1) in zip(uv[:-1], uv[1:], strict=True):
        length = math.hypot(u1 - u0, v1 - v0)
        if length == 0.0:
            continue
        ts = [0.0, 1.0]
        for a0, a1 in ((u0, u1), (v0, v1)):
            if a1 != a0:
                lo, hi = sorted((a0, a1))
                for k in range(math.ceil(lo), math.floor(hi) + 1):
                    ts.append((k - a0) / (a1 - a0))
        ts = np.unique(np.clip(ts, 0.0, 1.0))
        for ta, tb in zip(ts[:-1], ts[1:], strict=True):
            piece = (tb - ta) * length
            if piece <= _ON_LINE:
                continue
            tm = 0.5 * (ta + tb)
            um, vm = u0 + tm * (u1 - u0), v0 + tm * (v1 - v0)
            cols = _sides(um)
            rows = _sides(vm)
            if len(cols) == 2 and len(rows) == 2:
                continue  # centred on a grid corner: a rounding sliver, no length
            vals = []
            for i in rows:
                for j in cols:
                    if 0 <= i < h and 0 <= j < w:
                        vals.append(cost[i, j] if traversable[i, j] else math.inf)
            if not vals:
                return math.inf
            total += piece * float(np.mean(vals))
            if math.isinf(total):
                return math.inf
    return total * r


def _sides(x: float) -> list[int]:
    """Cell indices whose closure holds coordinate ``x``: one, or two on a grid line."""
    k = round(x)
    if abs(x - k) < _ON_LINE:
        return [k - 1, k]
    return [math.floor(x)]


def grid_line_integral(grid, path: np.ndarray) -> float:
    """:func:`line_integral` on a :class:`scoutplan.GridMap`."""
    return line_integral(np.asarray(grid.cost), np.asarray(grid.traversable),
                         grid.resolution, grid.origin, path)
