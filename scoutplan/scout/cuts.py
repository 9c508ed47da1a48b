"""Walks from start to goal that every proof of infeasibility must block.

An INFEASIBLE verdict needs the follower to find no path on the c_min optimistic map,
where only the *seen* blocked cells are blocked. A 4-connected walk from the start to
the goal has no diagonal step, so it is a path on that map (corner rule or not) unless
one of its cells is a blocked cell the scout has seen. So every walk's blocked cells
form a *group* of which the scout must see at least one before the verdict; any family
of walks gives valid groups, and :mod:`scoutplan.scout.limit` bounds the flight through
one cell of each.

The family here is built to spread its groups around what encloses either end: from
each end, rays in ``n`` directions, each followed across the first run of blocked cells
it meets (or to the map's edge), then the walk through the fewest blocked cells from
there to the other end. Rays from the start see the walls around the start; rays from
the goal, those around the goal.
"""

from __future__ import annotations

import math

import numba
import numpy as np

__all__ = ["blocking_groups"]

_FAR = np.iinfo(np.int64).max // 4  # "not reached yet" in the 0-1 search


@numba.njit(cache=True)
def _fewest_blocked(blocked: np.ndarray, si: int, sj: int) -> tuple[np.ndarray, np.ndarray]:
    """For every cell, the fewest blocked cells (itself included) on a 4-connected walk
    from it to (si, sj), and the next cell of such a walk (flat index; -1 at the source).

    A 0-1 breadth-first search by layers of that count: a cell's count is final the
    first time it is set (a smaller one would come from an earlier layer), so each
    cell is queued once and the parents form a tree rooted at the source."""
    h, w = blocked.shape
    n = h * w
    flat = blocked.reshape(-1)
    count = np.full(n, _FAR, dtype=np.int64)
    parent = np.full(n, -1, dtype=np.int64)
    cur = np.empty(n, dtype=np.int64)
    nxt = np.empty(n, dtype=np.int64)
    src = si * w + sj
    count[src] = np.int64(flat[src])
    cur[0] = src
    n_cur = 1
    while n_cur > 0:
        head = 0
        n_nxt = 0
        while head < n_cur:
            u = cur[head]
            head += 1
            ui = u // w
            uj = u - ui * w
            for k in range(4):
                vi = ui + (1 if k == 0 else -1 if k == 1 else 0)
                vj = uj + (1 if k == 2 else -1 if k == 3 else 0)
                if vi < 0 or vj < 0 or vi >= h or vj >= w:
                    continue
                v = vi * w + vj
                c = count[u] + np.int64(flat[v])
                if c < count[v]:
                    count[v] = c
                    parent[v] = u
                    if flat[v]:
                        nxt[n_nxt] = v
                        n_nxt += 1
                    else:
                        cur[n_cur] = v  # same layer: cur never holds a cell twice
                        n_cur += 1
        cur, nxt = nxt, cur
        n_cur = n_nxt
    return count.reshape(h, w), parent


@numba.njit(cache=True)
def _ray_blocked(blocked: np.ndarray, parent: np.ndarray, si: int, sj: int,
                 dx: float, dy: float) -> np.ndarray:
    """Blocked cells (flat, with repeats) of the walk: the ray from the centre of cell
    (si, sj) along (dx, dy) (columns, rows), cell by cell through every cell it crosses
    (so 4-connected), until the first free cell after a blocked one or the map's edge;
    then along ``parent`` to its root."""
    h, w = blocked.shape
    flat = blocked.reshape(-1)
    out = np.empty(h * w + h + w + 2, dtype=np.int64)
    n_out = 0
    i, j = si, sj
    step_i = 1 if dy > 0 else -1
    step_j = 1 if dx > 0 else -1
    # Amanatides & Woo: the ray parameter at the next row and column boundary.
    t_i = (0.5 / abs(dy)) if dy != 0 else np.inf
    t_j = (0.5 / abs(dx)) if dx != 0 else np.inf
    d_i = (1.0 / abs(dy)) if dy != 0 else np.inf
    d_j = (1.0 / abs(dx)) if dx != 0 else np.inf
    met = False
    while True:
        x = i * w + j
        if flat[x]:
            met = True
            out[n_out] = x
            n_out += 1
        elif met:
            break
        if t_j <= t_i:
            nj = j + step_j
            if nj < 0 or nj >= w:
                break
            j = nj
            t_j += d_j
        else:
            ni = i + step_i
            if ni < 0 or ni >= h:
                break
            i = ni
            t_i += d_i
    x = parent[i * w + j]
    while x >= 0:
        if flat[x]:
            out[n_out] = x
            n_out += 1
        x = parent[x]
    return out[:n_out].copy()


def blocking_groups(blocked: np.ndarray, seen: np.ndarray, start: tuple[int, int],
                    goal: tuple[int, int], rays: int) -> list[np.ndarray]:
    """Groups of blocked cells (flat indices, sorted, unique) of which every proof of
    infeasibility sees at least one cell each: the walks described in the module
    docstring, ``rays`` directions from each end.

    Parameters
    ----------
    blocked : ndarray of bool, shape (H, W)
        The true map's blocked cells.
    seen : ndarray of bool, shape (H, W)
        Cells already seen (the first frame): a walk with a seen blocked cell is blocked
        from the start and gives no group.
    start, goal : (int, int)
        The end cells (row, column).
    rays : int
        Directions per end, evenly spread from angle 0.

    Returns
    -------
    list of ndarray of int64
        One group per walk that a seen cell does not already block (none if a
        4-connected walk of free cells joins the ends: then nothing needs blocking).
    """
    blocked = np.ascontiguousarray(blocked)
    seen_flat = seen.reshape(-1)
    groups: list[np.ndarray] = []
    for here, there in ((start, goal), (goal, start)):
        count, parent = _fewest_blocked(blocked, *there)
        if count[here] == 0:
            return []  # a free walk joins the ends: there is nothing to block
        for k in range(rays):
            a = 2.0 * math.pi * k / rays
            cells = np.unique(_ray_blocked(blocked, parent, *here, math.cos(a), math.sin(a)))
            if cells.size and not seen_flat[cells].any():
                groups.append(cells)
    return groups
