"""Compiled 8-connected grid search (A*), shared by the grid follower and the scout.

Edge a->b between neighbouring cell centres costs ``r * d * (C[a] + C[b]) / 2`` with
``d`` in {1, sqrt(2)}: the exact line integral of the piecewise-constant cost along the
centre-to-centre segment. Blocked cells carry ``inf`` cost.

Why this shape: a binary heap with decrease-key (each cell in the heap at most once,
its position tracked) measured about 3x faster than a lazy-deletion heap here, because
the heap stays at frontier size; a one-cell inf border removes all bounds checks.
"""

from __future__ import annotations

import math

import numba
import numpy as np

SQRT2 = math.sqrt(2.0)

# Neighbour offsets: 4 orthogonal first, then 4 diagonal (di, dj).
_DI = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
_DJ = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)

_NEW = -1  # never reached
_CLOSED = -2  # expanded


@numba.njit(cache=True)
def astar(
    cost: np.ndarray,
    si: int,
    sj: int,
    gi: int,
    gj: int,
    corner_cutting: bool,
    resolution: float,
    h_cost: float,
) -> tuple[float, np.ndarray, int]:
    """A* from cell (si, sj) to (gi, gj) on a cost grid (inf = blocked).

    ``h_cost`` must not exceed the smallest cost per metre on the grid (c_min); the
    heuristic ``resolution * h_cost * octile(cell, goal)`` is then admissible and
    consistent, because every edge costs at least ``resolution * d * c_min``. With
    ``h_cost = 0`` this is Dijkstra's algorithm.

    Returns ``(cost, path cells (N, 2) as (i, j), expansions)``; cost is inf and the
    path empty when the goal is unreachable.
    """
    h, w = cost.shape
    W = w + 2
    n = (h + 2) * W
    pc = np.full(n, np.inf)
    for i in range(h):
        for j in range(w):
            pc[(i + 1) * W + j + 1] = cost[i, j]
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    pos = np.full(n, _NEW, dtype=np.int64)  # heap index, or _NEW / _CLOSED
    off = np.empty(8, dtype=np.int64)
    for k in range(8):
        off[k] = _DI[k] * W + _DJ[k]
    hk = np.empty(n)  # heap keys f = g + h
    hn = np.empty(n, dtype=np.int64)  # heap nodes
    start = (si + 1) * W + sj + 1
    goal = (gi + 1) * W + gj + 1
    gI = gi + 1
    gJ = gj + 1
    hs = resolution * h_cost
    hd = hs * (SQRT2 - 1.0)
    half_r = 0.5 * resolution
    diag_r = half_r * SQRT2
    g[start] = 0.0
    hk[0] = 0.0
    hn[0] = start
    pos[start] = 0
    size = 1
    expansions = 0
    while size > 0:
        node = hn[0]
        pos[node] = _CLOSED
        size -= 1
        if size > 0:  # move the last entry to the root and sift it down
            lk = hk[size]
            ln = hn[size]
            k = 0
            while True:
                c = 2 * k + 1
                if c >= size:
                    break
                if c + 1 < size and hk[c + 1] < hk[c]:
                    c += 1
                if hk[c] < lk:
                    hk[k] = hk[c]
                    hn[k] = hn[c]
                    pos[hn[k]] = k
                    k = c
                else:
                    break
            hk[k] = lk
            hn[k] = ln
            pos[ln] = k
        expansions += 1
        if node == goal:
            break
        gc = g[node]
        cc = pc[node]
        for k in range(8):
            nb = node + off[k]
            cn = pc[nb]
            if cn == np.inf:
                continue
            p = pos[nb]
            if p == _CLOSED:
                continue
            if k < 4:
                ng = gc + half_r * (cc + cn)
            else:
                # The two orthogonal cells beside a diagonal step.
                if not corner_cutting and (
                    pc[nb - _DI[k] * W] == np.inf or pc[node + _DI[k] * W] == np.inf
                ):
                    continue
                ng = gc + diag_r * (cc + cn)
            if ng < g[nb]:
                g[nb] = ng
                parent[nb] = node
                ni = nb // W
                nj = nb - ni * W
                a = abs(ni - gI)
                b = abs(nj - gJ)
                f = ng + (hs * a + hd * b if a > b else hs * b + hd * a)
                if p == _NEW:
                    p = size
                    size += 1
                while p > 0:  # sift up (new entry or decreased key)
                    q = (p - 1) >> 1
                    if f < hk[q]:
                        hk[p] = hk[q]
                        hn[p] = hn[q]
                        pos[hn[p]] = p
                        p = q
                    else:
                        break
                hk[p] = f
                hn[p] = nb
                pos[nb] = p
    if pos[goal] != _CLOSED:
        return np.inf, np.empty((0, 2), dtype=np.int64), expansions
    length = 1
    node = goal
    while node != start:
        node = parent[node]
        length += 1
    cells = np.empty((length, 2), dtype=np.int64)
    node = goal
    for k in range(length - 1, -1, -1):
        cells[k, 0] = node // W - 1
        cells[k, 1] = node % W - 1
        node = parent[node]
    return g[goal], cells, expansions
