"""Lifelong Planning A* (Koenig, Likhachev, Furcy 2004) on the 8-connected cost grid.

The same graph as :mod:`._grid_search` (edge a->b costs ``r * d * (C[a] + C[b]) / 2``,
``d`` in {1, sqrt(2)}, the same corner rule), with the start and goal fixed and the
cell costs changing between queries. After a change only the cells whose distance from
the start can matter to the goal are searched again, instead of a fresh A* from scratch.

Why it is exact:

* ``rhs(u) = min_p g(p) + c(p, u)`` holds for every cell at all times: a changed cell's
  3x3 block holds the head of every edge whose cost it changes (a diagonal's corner
  cells are neighbours of both of its ends), and a cell's ``rhs`` is recomputed whenever
  a predecessor's ``g`` rises, or lowered whenever one falls.
* Cells leave the heap in order of the key ``(min(g, rhs) + h, min(g, rhs))``, with a
  consistent heuristic ``h`` (the exact cost-to-goal on a map the query map dominates,
  the field grid A* keeps). At the end the goal is locally consistent and every cell on
  the traced path is, too: a locally inconsistent predecessor would have a key below the
  goal's (its first component is at most the goal's, by consistency of ``h``, and its
  second is smaller), so it would have been taken first.
* Distances are the same floating-point sums ``g(p) + c(p, u)`` as Dijkstra's, and with
  positive edges their fixed point is unique: the cost is the fresh A*'s to the bit. The
  returned path may be another one of equal cost (ties are broken differently).

The path is traced from the goal back to the start through a predecessor with
``g(p) + c(p, u) == g(u)``; if that ever fails the kernel says so, and the caller
answers with a fresh A* (it never has in the tests).
"""

from __future__ import annotations

import numba
import numpy as np

from ._grid_search import _DI, _DJ, SQRT2, _padded_step

_NEW = -1  # not in the heap


@numba.njit(cache=True)
def new_lpa_state(h: int, w: int) -> tuple:
    """Buffers of one LPA* instance for an (h, w) grid, on the padded index
    ``(i+1)*(w+2) + j+1`` (a one-cell inf border: no bounds checks).

    ``(pc, g, rhs, pos, hk, hn, meta)``: padded cost, distance estimates, one-step
    look-ahead values, heap positions (``_NEW``: not queued), the heap's two keys
    interleaved, its nodes; ``meta`` holds (start, goal, heap size). Fill with
    :func:`lpa_reset` before the first query.
    """
    n = (h + 2) * (w + 2)
    return (
        np.full(n, np.inf),
        np.full(n, np.inf),
        np.full(n, np.inf),
        np.full(n, _NEW, dtype=np.int32),
        np.empty(2 * n),
        np.empty(n, dtype=np.int32),
        np.zeros(3, dtype=np.int64),
    )


@numba.njit(cache=True, inline="always")
def _less(hk, a, b):
    """Heap slot ``a``'s key below slot ``b``'s (lexicographic)."""
    ka = hk[2 * a]
    kb = hk[2 * b]
    return ka < kb or (ka == kb and hk[2 * a + 1] < hk[2 * b + 1])


@numba.njit(cache=True)
def _swap(hk, hn, pos, a, b):
    t0 = hk[2 * a]
    t1 = hk[2 * a + 1]
    hk[2 * a] = hk[2 * b]
    hk[2 * a + 1] = hk[2 * b + 1]
    hk[2 * b] = t0
    hk[2 * b + 1] = t1
    na = hn[a]
    hn[a] = hn[b]
    hn[b] = na
    pos[hn[a]] = a
    pos[hn[b]] = b


@numba.njit(cache=True)
def _sift(hk, hn, pos, p, size):
    """Restore the heap order around slot ``p`` (its key rose or fell)."""
    while p > 0:
        q = (p - 1) >> 1
        if _less(hk, p, q):
            _swap(hk, hn, pos, p, q)
            p = q
        else:
            break
    while True:
        c = 2 * p + 1
        if c >= size:
            break
        if c + 1 < size and _less(hk, c + 1, c):
            c += 1
        if _less(hk, c, p):
            _swap(hk, hn, pos, p, c)
            p = c
        else:
            break


@numba.njit(cache=True)
def _remove(hk, hn, pos, x, size):
    """Take node ``x`` out of the heap; returns the new size."""
    p = pos[x]
    pos[x] = _NEW
    size -= 1
    if p != size:
        hk[2 * p] = hk[2 * size]
        hk[2 * p + 1] = hk[2 * size + 1]
        hn[p] = hn[size]
        pos[hn[p]] = p
        _sift(hk, hn, pos, p, size)
    return size


@numba.njit(cache=True)
def _queue(state, hfield, x, size):
    """Put ``x`` in the heap with its key if it is locally inconsistent, else take it
    out; returns the new heap size. Cells with ``h = inf`` are queued too (with an
    infinite key, never taken before the goal): a later heuristic may make them
    finite (:func:`lpa_rekey`), and the heap must then hold every inconsistent cell."""
    _, g, rhs, pos, hk, hn, _ = state
    m = min(g[x], rhs[x])
    if g[x] == rhs[x]:
        if pos[x] != _NEW:
            size = _remove(hk, hn, pos, x, size)
        return size
    p = pos[x]
    if p == _NEW:
        p = size
        size += 1
        hn[p] = x
        pos[x] = p
    hk[2 * p] = m + hfield[x]
    hk[2 * p + 1] = m
    _sift(hk, hn, pos, p, size)
    return size


@numba.njit(cache=True)
def _best_pred(pc, g, x, W, corner_cutting, half_r, diag_r):
    """``min_p g(p) + c(p, x)`` over the 8 neighbours (edges are symmetric, and so is
    the float sum ``pc[p] + pc[x]``), and the first neighbour giving it (-1 if none)."""
    best = np.inf
    bp = -1
    if pc[x] == np.inf:
        return best, bp
    for q in range(8):
        p = x + _DI[q] * W + _DJ[q]
        gp = g[p]
        if gp == np.inf:
            continue
        step = _padded_step(pc, x, p, q, W, corner_cutting, half_r, diag_r)
        if step == np.inf:
            continue
        v = gp + step
        if v < best:
            best = v
            bp = p
    return best, bp


@numba.njit(cache=True)
def _update(state, hfield, x, W, corner_cutting, half_r, diag_r, size):
    """Recompute ``rhs(x)`` from its neighbours and re-queue it."""
    pc, g, rhs, _, _, _, meta = state
    if x != meta[0]:
        rhs[x] = _best_pred(pc, g, x, W, corner_cutting, half_r, diag_r)[0]
    return _queue(state, hfield, x, size)


@numba.njit(cache=True)
def lpa_reset(state, cost, si, sj, gi, gj, hfield):
    """Start a new instance: the map ``cost``, start (si, sj), goal (gi, gj), the
    heuristic ``hfield`` (flat on the padded index, consistent on every map the instance
    will see), nothing searched yet. One whole-map pass, as a fresh A*'s copy."""
    pc, g, rhs, pos, _, _, meta = state
    h, w = cost.shape
    W = w + 2
    for i in range(h):
        for j in range(w):
            pc[(i + 1) * W + j + 1] = cost[i, j]
    g[:] = np.inf
    rhs[:] = np.inf
    pos[:] = _NEW
    start = (si + 1) * W + sj + 1
    meta[0] = start
    meta[1] = (gi + 1) * W + gj + 1
    rhs[start] = 0.0
    meta[2] = _queue(state, hfield, start, 0)


@numba.njit(cache=True)
def lpa_rekey(state, hfield):
    """Switch the instance to another consistent heuristic: re-key the queued cells and
    restore the heap order (O(queue)). ``g`` and ``rhs`` do not depend on the heuristic,
    which only orders the work, so the distances found so far are kept."""
    _, g, rhs, pos, hk, hn, meta = state
    size = meta[2]
    for p in range(size):
        x = hn[p]
        m = min(g[x], rhs[x])
        hk[2 * p] = m + hfield[x]
        hk[2 * p + 1] = m
    for p in range(size // 2 - 1, -1, -1):  # bottom-up heapify
        _sift(hk, hn, pos, p, size)


@numba.njit(cache=True)
def lpa_change(state, cost, cells, hfield, corner_cutting, resolution):
    """Bring the instance to the map ``cost`` on the flat cells ``i*W + j`` (where it can
    differ from the last map; repeats allowed): the changed cells' costs are written and
    the ``rhs`` of every cell in their 3x3 blocks is recomputed. Returns the number of
    cells whose cost changed."""
    pc, _, _, _, _, _, meta = state
    w = cost.shape[1]
    W = w + 2
    half_r = 0.5 * resolution
    diag_r = half_r * SQRT2
    flat = cost.reshape(-1)
    changed = np.empty(cells.size, dtype=np.int64)
    n = 0
    for k in range(cells.size):
        c = cells[k]
        i = c // w
        x = (i + 1) * W + (c - i * w) + 1
        v = flat[c]
        if pc[x] != v:  # written first: every rhs below must see all the new costs
            pc[x] = v
            changed[n] = x
            n += 1
    size = meta[2]
    for k in range(n):
        x = changed[k]
        for di in range(-1, 2):
            for dj in range(-1, 2):
                y = x + di * W + dj
                if pc[y] == np.inf and state[1][y] == np.inf and state[2][y] == np.inf:
                    continue  # border or blocked and never reached: nothing to update
                size = _update(state, hfield, y, W, corner_cutting, half_r, diag_r, size)
    meta[2] = size
    return n


@numba.njit(cache=True)
def lpa_search(state, hfield, w, corner_cutting, resolution):
    """Run LPA*'s ComputeShortestPath until the goal is settled; returns
    ``(cost, path cells (N, 2), expansions, ok)``. Cost inf and an empty path: the goal
    is unreachable. ``ok`` False: tracing the path failed (see the module docstring)."""
    pc, g, rhs, pos, hk, hn, meta = state
    W = w + 2
    half_r = 0.5 * resolution
    diag_r = half_r * SQRT2
    start = meta[0]
    goal = meta[1]
    size = meta[2]
    expansions = 0
    while size > 0:
        mg = min(g[goal], rhs[goal])
        k1 = mg + hfield[goal]
        top1 = hk[0]
        if not (top1 < k1 or (top1 == k1 and hk[1] < mg)) and rhs[goal] == g[goal]:
            break
        u = hn[0]
        size = _remove(hk, hn, pos, u, size)
        expansions += 1
        if g[u] > rhs[u]:  # over-consistent: settle it, and offer it to its neighbours
            g[u] = rhs[u]
            gu = g[u]
            for q in range(8):
                s = u + _DI[q] * W + _DJ[q]
                if pc[s] == np.inf or s == start:
                    continue
                step = _padded_step(pc, u, s, q, W, corner_cutting, half_r, diag_r)
                if step == np.inf:
                    continue
                v = gu + step
                if v < rhs[s]:
                    rhs[s] = v
                    size = _queue(state, hfield, s, size)
        else:  # under-consistent: forget it; it and its neighbours look again
            g[u] = np.inf
            size = _update(state, hfield, u, W, corner_cutting, half_r, diag_r, size)
            for q in range(8):
                s = u + _DI[q] * W + _DJ[q]
                if s == start or (pc[s] == np.inf and g[s] == np.inf and rhs[s] == np.inf):
                    continue
                size = _update(state, hfield, s, W, corner_cutting, half_r, diag_r, size)
    meta[2] = size
    total = g[goal]
    if total == np.inf or rhs[goal] != total:
        return np.inf, np.empty((0, 2), dtype=np.int64), expansions, rhs[goal] == g[goal]
    return _trace(pc, g, start, goal, W, corner_cutting, half_r, diag_r, total, expansions)


@numba.njit(cache=True)
def _trace(pc, g, start, goal, W, corner_cutting, half_r, diag_r, total, expansions):
    """Path from the start to the goal through predecessors with
    ``g(p) + c(p, u) == g(u)`` exactly (so its float cost is ``total``)."""
    # Walk twice (count, then write) rather than buffer: a whole-map buffer per query
    # would cost what the incremental search saves.
    n = g.size
    x = goal
    length = 1
    while x != start:
        if length >= n:
            return total, np.empty((0, 2), dtype=np.int64), expansions, False
        best, bp = _best_pred(pc, g, x, W, corner_cutting, half_r, diag_r)
        if bp < 0 or best != g[x] or not g[bp] < g[x]:
            return total, np.empty((0, 2), dtype=np.int64), expansions, False
        x = bp
        length += 1
    cells = np.empty((length, 2), dtype=np.int64)
    x = goal
    for k in range(length - 1, -1, -1):
        cells[k, 0] = x // W - 1
        cells[k, 1] = x % W - 1
        if k > 0:
            x = _best_pred(pc, g, x, W, corner_cutting, half_r, diag_r)[1]
    return total, cells, expansions, True
