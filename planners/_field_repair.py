"""Exact repair of a cost-to-go field after some cell costs changed.

The grid A* follower keeps the cost from every cell to the goal on a hinted map (see
:func:`._grid_search.padded_cost_to_go`) as its heuristic. The scout hints a new map at
each flight segment; in c_min mode that map is the last one with the cells revealed
since raised to their true cost. Instead of a new whole-map flood, :func:`repair_field`
brings the last field up to the new map, touching only the cells whose distance can
change (the dynamic shortest-path method of Ramalingam and Reps, 1996):

1. Every cell whose shortest-path tree branch runs through a changed edge loses its
   distance: the cells in the 3 x 3 block of a changed cell (which holds the ends of
   every edge whose cost or corner rule it changes) whose parent edge no longer gives
   their distance, and all their descendants in the tree.
2. The cells that kept their distance beside a lost cell, or in a changed cell's 3 x 3
   block (one end of every edge a change made cheaper), are the sources of the flood's
   bucket queue (:func:`._grid_search.bucket_run`), which settles the lost cells again
   and lowers any cell a cheaper edge improves.

Why the result is the fresh flood's to the last bit: the kept cells keep a tree branch
of unchanged edges, so their old distance is still achieved (and, when costs only
rose, nothing got shorter); the queue then makes every other distance the minimum over
neighbours of ``d[m] + edge`` in the flood's own floating-point expressions. With
positive edges that fixed point is unique, so it is the flood's field whatever order
the cells are settled in. The tree's parents may differ from a fresh flood's where two
neighbours give the same distance; they only steer later repairs.

The repair gives up (returns an empty array, and the caller floods instead) when more
than ``max_cells`` cells would lose their distance: a change near the goal moves the
distance of nearly every cell, and then a flood is cheaper.
"""

from __future__ import annotations

import numba
import numpy as np

from ._grid_search import (
    _CHUNK,
    _DI,
    _DJ,
    SQRT2,
    bucket_flood_tree,
    bucket_run,
    distances,
    interleaved,
)


@numba.njit(cache=True, nogil=True)  # nogil: grid A* computes hint fields in a thread
def flood_with_tree(cost: np.ndarray, gi: int, gj: int, corner_cutting: bool,
                    resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """:func:`._grid_search.padded_cost_to_go` and its shortest-path tree (see
    :func:`._grid_search.bucket_flood_tree`), or an empty field when the bucket queue
    cannot take the map's cost range (the caller then floods without a tree)."""
    d, par, _ = flood_with_state(cost, gi, gj, corner_cutting, resolution, np.empty(0))
    return d, par


@numba.njit(cache=True, nogil=True)  # likewise
def flood_with_state(cost: np.ndarray, gi: int, gj: int, corner_cutting: bool,
                     resolution: float, scratch: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`flood_with_tree`, and the flood's interleaved layout at its end (``pd[2y]``
    cell ``y``'s cost, ``pd[2y + 1]`` its distance: the field), which
    :func:`repair_field_in` repairs in place; the layout is written into ``scratch``
    when it has the size (see :func:`._grid_search.interleaved_in`). Empty arrays when
    the bucket queue cannot take the map."""
    h, w = cost.shape
    par = np.full((h + 2) * (w + 2), -1, dtype=np.int8)
    d, pd = bucket_flood_tree(scratch, cost, gi, gj, corner_cutting, resolution, _CHUNK,
                              -1, par)
    return d, par, pd


@numba.njit(cache=True, inline="always")
def _step(pd, x, y, q, W, cc, half_r, diag_r):
    """The edge x -> y = x + off[q] on the interleaved layout (``pd[2y]`` cost), in
    :func:`._grid_search.bucket_run`'s expressions; inf past a blocked corner."""
    if q < 4:
        return half_r * (pd[2 * x] + pd[2 * y])
    if not cc and (pd[2 * (y - _DI[q] * W)] == np.inf or pd[2 * (x + _DI[q] * W)] == np.inf):
        return np.inf
    return diag_r * (pd[2 * x] + pd[2 * y])


@numba.njit(cache=True, nogil=True)  # likewise
def repair_field(cost: np.ndarray, old: np.ndarray, par: np.ndarray, changed: np.ndarray,
                 goal: int, corner_cutting: bool, resolution: float,
                 max_cells: int) -> np.ndarray:
    """The field of the map ``cost`` (H, W), repaired from ``old`` and its tree ``par``
    (padded, as from :func:`flood_with_tree` on the old map). ``changed``: padded
    indices of every cell whose cost differs between the two maps (others, and repeats,
    may be included); ``goal``: the goal's padded index, whose cost must not change.

    Returns the new field (padded, ``old`` is left as it was) and brings ``par`` up to
    it in place; or an empty array, with ``par`` left undefined, when more than
    ``max_cells`` cells would lose their distance or the bucket queue cannot take the
    map. (Where costs only rose, as on the scout's c_min hints, the queue then settles
    no other cells; where some fell, it also lowers the cells they improve, uncapped.)
    """
    # The flood's layout of the new map, with the old distances.
    pd, _, _ = interleaved(cost)
    for y in range(old.size):
        pd[2 * y + 1] = old[y]
    return repair_field_in(pd, cost, par, changed, goal, corner_cutting, resolution,
                           max_cells)


@numba.njit(cache=True, nogil=True)  # likewise
def repair_field_in(pd: np.ndarray, cost: np.ndarray, par: np.ndarray,
                    changed: np.ndarray, goal: int, corner_cutting: bool,
                    resolution: float, max_cells: int) -> np.ndarray:
    """:func:`repair_field` on the interleaved layout ``pd`` of the old map and its field
    (as :func:`flood_with_state` or an earlier repair left it), in place: the changed
    cells' costs are copied in from ``cost``, the field is repaired, and ``pd`` is the
    new map's layout and field at the end, ready for the next repair. This spares the
    two whole-map passes :func:`repair_field` makes to build the layout (at 2560 x 1920
    most of a small repair's time). Returns the new field as :func:`repair_field`; when
    it gives up (an empty array) ``pd`` is left undefined too."""
    h, w = cost.shape
    W = w + 2
    n = (h + 2) * W
    half_r = 0.5 * resolution
    diag_r = half_r * SQRT2
    cc = corner_cutting
    off = np.empty(8, dtype=np.int64)
    for q in range(8):
        off[q] = _DI[q] * W + _DJ[q]
    flat = cost.reshape(-1)
    for t in range(changed.size):
        x = changed[t]
        i = x // W - 1
        pd[2 * x] = flat[i * w + (x - (i + 1) * W - 1)]
    # The new map's cost range sets the bucket width, as in the flood.
    lo = np.inf
    hi = 0.0
    for y in range(flat.size):
        c = flat[y]
        if c != np.inf:
            lo = min(lo, c)
            hi = max(hi, c)
    if lo == np.inf:
        return np.empty(0)

    # 1. The cells that lose their distance: roots in the changed cells' 3 x 3 blocks,
    # then their descendants in the tree.
    lost = np.zeros(n, dtype=np.bool_)
    order = np.empty(min(max_cells, n) + 1, dtype=np.int32)
    n_lost = 0
    for t in range(changed.size):
        x = changed[t]
        for q in range(9):
            u = x if q == 8 else x + off[q]
            du = pd[2 * u + 1]
            if lost[u] or u == goal or du == np.inf:
                continue
            pq = par[u]
            p = u - off[pq]
            if pd[2 * p + 1] + _step(pd, p, u, pq, W, cc, half_r, diag_r) == du:
                continue  # its branch still gives its distance (unless p loses its own)
            if n_lost == max_cells:
                return np.empty(0)
            lost[u] = True
            order[n_lost] = u
            n_lost += 1
    head = 0
    while head < n_lost:
        x = order[head]
        head += 1
        for q in range(8):
            y = x + off[q]
            if par[y] == q and not lost[y] and pd[2 * y + 1] != np.inf:
                if n_lost == max_cells:
                    return np.empty(0)
                lost[y] = True
                order[n_lost] = y
                n_lost += 1
    for t in range(n_lost):
        pd[2 * order[t] + 1] = np.inf
        par[order[t]] = -1

    # 2. Sources: the cells that kept their distance beside a lost cell (the lost cells
    # are reached from them) or in a changed cell's 3 x 3 block (they hold one end of
    # every edge a change made cheaper), each queued once, at its own distance.
    src = np.empty(8 * n_lost + 9 * changed.size, dtype=np.int32)
    queued = np.zeros(n, dtype=np.bool_)
    n_src = 0
    for t in range(n_lost):
        x = order[t]
        for q in range(8):
            y = x + off[q]
            if not lost[y] and not queued[y] and pd[2 * y + 1] != np.inf:
                queued[y] = True
                src[n_src] = y
                n_src += 1
    for t in range(changed.size):
        x = changed[t]
        for q in range(9):
            u = x if q == 8 else x + off[q]
            if not lost[u] and not queued[u] and pd[2 * u + 1] != np.inf:
                queued[u] = True
                src[n_src] = u
                n_src += 1

    # 3. The flood's bucket queue from those sources.
    if n_src:
        inv = 1.0 / (0.5 * resolution * lo)  # bucket_run's bucket width
        first = np.int64(1) << 62
        last = np.int64(-1)
        for t in range(n_src):
            sb = int(pd[2 * src[t] + 1] * inv)
            first = min(first, sb)
            last = max(last, sb)
        src_head = np.full(last - first + 1, -1, dtype=np.int32)
        src_next = np.empty(n_src, dtype=np.int32)
        for t in range(n_src):
            sb = int(pd[2 * src[t] + 1] * inv) - first
            src_next[t] = src_head[sb]
            src_head[sb] = t
        # The pool holds the queue's live entries (chunks return to it as they are
        # emptied), about a frontier's worth: as in the flood, half the cells is plenty.
        capacity = min(n // 2, 2 * (n_lost + n_src)) + (1 << 12)
        status = bucket_run(pd, W, cc, resolution, lo, hi, 128, capacity, par,
                            src[:n_src], src_next, src_head, first)
        if status != 1:
            return np.empty(0)
    return distances(pd)
