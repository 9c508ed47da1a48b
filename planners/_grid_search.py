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

from scoutplan._arrays import sorted_unique

SQRT2 = math.sqrt(2.0)

# Neighbour offsets: 4 orthogonal first, then 4 diagonal (di, dj).
_DI = np.array([-1, 1, 0, 0, -1, -1, 1, 1], dtype=np.int64)
_DJ = np.array([0, 0, -1, 1, -1, 1, -1, 1], dtype=np.int64)

_NEW = -1  # never reached
_CLOSED = -2  # expanded

NO_FIELD = np.empty(0)  # "no heuristic field": use the octile distance


@numba.njit(cache=True, inline="always")
def _padded_step(pc, x, y, q, W, corner_cutting, half_r, diag_r):
    """Cost of the step from cell ``x`` to its neighbour ``y = x + off[q]`` on the
    padded flat grid ``pc`` (row width ``W``), both cells traversable; inf if the step is
    a diagonal past a blocked orthogonal cell and corners may not be cut. Inlined into
    the searches' hot loops, so it costs nothing over writing it out."""
    if q < 4:
        return half_r * (pc[x] + pc[y])
    # The two orthogonal cells beside a diagonal step.
    if not corner_cutting and (pc[y - _DI[q] * W] == np.inf or pc[x + _DI[q] * W] == np.inf):
        return np.inf
    return diag_r * (pc[x] + pc[y])


@numba.njit(cache=True, inline="always")
def _sift_up(hk, hn, pos, p, key, node):
    """Place ``node`` with ``key`` at heap slot ``p`` or above (insert or decrease)."""
    while p > 0:
        q = (p - 1) >> 1
        if key < hk[q]:
            hk[p] = hk[q]
            hn[p] = hn[q]
            pos[hn[p]] = p
            p = q
        else:
            break
    hk[p] = key
    hn[p] = node
    pos[node] = p


@numba.njit(cache=True, inline="always")
def _pop(hk, hn, pos, size, popped_mark):
    """Remove the heap's first node; mark it ``popped_mark`` in ``pos``. Returns
    ``(node, new size)``."""
    node = hn[0]
    pos[node] = popped_mark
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
    return node, size


@numba.njit(cache=True)
def _search(cost, si, sj, gi, gj, corner_cutting, resolution, h_cost, hfield, ws,
            fill=True):
    """Best-first search from (si, sj) in the workspace ``ws`` (see :func:`new_workspace`,
    all entries clear). Stops when (gi, gj) is expanded; gi < 0 floods every reachable
    cell (Dijkstra). The heuristic is ``hfield[k]`` on the padded index ``k`` when
    ``hfield`` is non-empty (inf prunes the cell: the goal is unreachable from it), else
    the octile distance times ``resolution * h_cost``. ``fill=False``: the workspace's
    padded cost already holds ``cost`` (see :func:`update_padded`). Returns
    ``(expansions, number of touched cells)``; the caller reads ``ws`` and then calls
    :func:`_clear`.
    """
    pc, g, parent, pos, hkg, hn, touched = ws
    h, w = cost.shape
    W = w + 2
    if fill:
        for i in range(h):
            for j in range(w):
                pc[(i + 1) * W + j + 1] = cost[i, j]
    use_field = hfield.size > 0
    off = np.empty(8, dtype=np.int64)
    for k in range(8):
        off[k] = _DI[k] * W + _DJ[k]
    start = (si + 1) * W + sj + 1
    goal = (gi + 1) * W + gj + 1 if gi >= 0 else -1
    gI = gi + 1
    gJ = gj + 1
    hs = resolution * h_cost if gi >= 0 else 0.0
    hd = hs * (SQRT2 - 1.0)
    half_r = 0.5 * resolution
    diag_r = half_r * SQRT2
    g[start] = 0.0
    hkg[0] = 0.0
    hkg[1] = 0.0
    hn[0] = start
    pos[start] = 0
    touched[0] = start
    n_touched = 1
    size = 1
    expansions = 0
    # The heap operations are written out here rather than calling _pop/_sift_up:
    # measured 20-30 % faster on whole-map searches (the hot loop of every query).
    # Heap slot p keeps its key at hkg[2p] and its tie-break g at hkg[2p + 1]: one
    # cache line per comparison instead of two.
    while size > 0:
        node = hn[0]
        pos[node] = _CLOSED
        size -= 1
        if size > 0:  # sift the last entry down from the root
            lk = hkg[2 * size]
            lg = hkg[2 * size + 1]
            ln = hn[size]
            k = 0
            while True:
                c = 2 * k + 1
                if c >= size:
                    break
                kc = hkg[2 * c]
                gc_ = hkg[2 * c + 1]
                if c + 1 < size:
                    kc1 = hkg[2 * c + 2]
                    gc1 = hkg[2 * c + 3]
                    if kc1 < kc or (kc1 == kc and gc1 > gc_):
                        c += 1
                        kc = kc1
                        gc_ = gc1
                if kc < lk or (kc == lk and gc_ > lg):
                    hkg[2 * k] = kc
                    hkg[2 * k + 1] = gc_
                    hn[k] = hn[c]
                    pos[hn[k]] = k
                    k = c
                else:
                    break
            hkg[2 * k] = lk
            hkg[2 * k + 1] = lg
            hn[k] = ln
            pos[ln] = k
        expansions += 1
        if node == goal:
            break
        gc = g[node]
        ci = node // W  # one division per expansion, not per neighbour
        cj = node - ci * W
        for k in range(8):
            nb = node + off[k]
            cn = pc[nb]
            if cn == np.inf:
                continue
            p = pos[nb]
            if p == _CLOSED:
                continue
            step = _padded_step(pc, node, nb, k, W, corner_cutting, half_r, diag_r)
            if step == np.inf:
                continue
            ng = gc + step
            if ng < g[nb]:
                if use_field:
                    hv = hfield[nb]
                    if hv == np.inf:
                        continue
                    f = ng + hv
                else:
                    a = abs(ci + _DI[k] - gI)
                    b = abs(cj + _DJ[k] - gJ)
                    f = ng + (hs * a + hd * b if a > b else hs * b + hd * a)
                if g[nb] == np.inf:
                    touched[n_touched] = nb
                    n_touched += 1
                g[nb] = ng
                parent[nb] = node
                if p == _NEW:
                    p = size
                    size += 1
                while p > 0:  # sift up (a new entry or a decreased key)
                    q = (p - 1) >> 1
                    kq = hkg[2 * q]
                    if f < kq or (f == kq and ng > hkg[2 * q + 1]):
                        hkg[2 * p] = kq
                        hkg[2 * p + 1] = hkg[2 * q + 1]
                        hn[p] = hn[q]
                        pos[hn[p]] = p
                        p = q
                    else:
                        break
                hkg[2 * p] = f
                hkg[2 * p + 1] = ng
                hn[p] = nb
                pos[nb] = p
    return expansions, n_touched


@numba.njit(cache=True)
def update_padded(ws: tuple, cost: np.ndarray, cells: np.ndarray) -> None:
    """Copy ``cost`` into the workspace's padded cost on the flat cells ``i*W + j`` only
    (the padded cost held a map equal to ``cost`` elsewhere): a query map that differs
    from the last one on a few revealed cells need not be copied whole."""
    pc = ws[0]
    w = cost.shape[1]
    flat = cost.reshape(-1)
    for k in range(cells.size):
        x = cells[k]
        i = x // w
        pc[(i + 1) * (w + 2) + (x - i * w) + 1] = flat[x]


@numba.njit(cache=True)
def _clear(ws, n_touched):
    """Reset the cells a search touched, leaving ``ws`` clear for the next one."""
    _, g, parent, pos, _, _, touched = ws
    if 8 * n_touched > g.size:  # most of the map: a sequential fill is faster
        g[:] = np.inf
        parent[:] = -1
        pos[:] = _NEW
        return
    for k in range(n_touched):
        x = touched[k]
        g[x] = np.inf
        parent[x] = -1
        pos[x] = _NEW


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
    hfield: np.ndarray,
    ws: tuple,
    fill: bool = True,
) -> tuple[float, np.ndarray, int]:
    """A* from cell (si, sj) to (gi, gj) on a cost grid (inf = blocked).

    Heuristic: ``hfield`` when non-empty, a flat field on the padded index
    ``(i+1)*(W+2) + j+1`` (see :func:`padded_cost_to_go`) that must be consistent, e.g.
    the exact cost-to-goal on a map whose costs are elementwise <= ``cost``; else
    ``resolution * h_cost * octile(cell, goal)`` with ``h_cost`` at most the grid's
    smallest cost (c_min), admissible and consistent because every edge costs at least
    ``resolution * d * c_min``. ``h_cost = 0`` gives Dijkstra. ``ws`` is a clear
    workspace from :func:`new_workspace` for this grid's shape; it is clear again on
    return. ``fill=False`` trusts the workspace's padded cost to hold ``cost`` already
    (kept from the last query and brought up to date by :func:`update_padded`).

    Returns ``(cost, path cells (N, 2) as (i, j), expansions)``; cost is inf and the
    path empty when the goal is unreachable.
    """
    expansions, n_touched = _search(
        cost, si, sj, gi, gj, corner_cutting, resolution, h_cost, hfield, ws, fill
    )
    _, g, parent, pos, _, _, _ = ws
    W = cost.shape[1] + 2
    start = (si + 1) * W + sj + 1
    goal = (gi + 1) * W + gj + 1
    if pos[goal] != _CLOSED:
        _clear(ws, n_touched)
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
    total = g[goal]
    _clear(ws, n_touched)
    return total, cells, expansions


@numba.njit(cache=True)
def new_workspace(h: int, w: int) -> tuple:
    """Search buffers for an (h, w) grid, reusable across :func:`astar` calls.

    ``(pc, g, parent, pos, hkg, hn, touched)`` on the padded index (i+1)*(w+2)+j+1:
    the padded cost (border inf), distances (inf), parents (-1), heap positions (_NEW),
    the heap's keys and tie-breaks (interleaved), its nodes, and the list of cells a
    search touched, which it resets afterwards. Reusing them spares every query
    allocating and clearing a few whole-map arrays, which dominated short queries; the
    indices are int32 (half the memory traffic of int64; a grid has < 2**31 cells).
    """
    n = (h + 2) * (w + 2)
    return (
        np.full(n, np.inf),
        np.full(n, np.inf),
        np.full(n, -1, dtype=np.int32),
        np.full(n, _NEW, dtype=np.int32),
        np.empty(2 * n),
        np.empty(n, dtype=np.int32),
        np.empty(n, dtype=np.int32),
    )


#: :func:`new_workspace` run by NumPy (its Python function), for callers in Python (grid
#: A*'s path repair): the same arrays (dtypes, fills), without loading that compiled
#: function from numba's cache in a process that never needed it (~5-30 ms, once).
new_workspace_py = new_workspace.py_func


@numba.njit(cache=True, nogil=True)  # nogil: grid A* floods hints in a worker thread
def padded_cost_to_go(
    cost: np.ndarray, gi: int, gj: int, corner_cutting: bool, resolution: float
) -> np.ndarray:
    """Exact cost from every cell to (gi, gj) as a flat array on the padded index
    ``(i+1)*(W+2) + j+1`` (inf on the border and where unreachable): the layout
    :func:`astar` reads its heuristic field in, one load per neighbour.

    Edge costs and the corner rule are symmetric, so one Dijkstra flood from the goal
    gives it. On any map whose costs are elementwise >= ``cost`` (blocked cells included)
    this field is a consistent A* heuristic: every edge there costs at least as much, and
    every diagonal allowed there is allowed here.

    The flood runs on a bucket queue (:func:`_bucket_flood`) when the cost range allows,
    else on the binary heap; both give the same field to the last bit (see there).
    """
    return padded_cost_to_go_in(np.empty(0), cost, gi, gj, corner_cutting, resolution)


@numba.njit(cache=True, nogil=True)  # likewise
def padded_cost_to_go_in(scratch: np.ndarray, cost: np.ndarray, gi: int, gj: int,
                         corner_cutting: bool, resolution: float) -> np.ndarray:
    """:func:`padded_cost_to_go`, with the bucket flood's working layout in ``scratch``
    when it has the size (``2 * (H + 2) * (W + 2)``; its content is overwritten): grid A*
    keeps one between its hints, as a fresh whole-map buffer costs page faults every
    time (measured up to a sixth of a 2560 x 1920 flood). The same field."""
    h, w = cost.shape
    d = _bucket_flood_in(scratch, cost, gi, gj, corner_cutting, resolution, _CHUNK, -1)
    if d.size:
        return d
    ws = new_workspace(h, w)
    _search(cost, gi, gj, -1, -1, corner_cutting, resolution, 0.0, NO_FIELD, ws)
    return ws[1]


@numba.njit(cache=True)
def cost_to_go(
    cost: np.ndarray, gi: int, gj: int, corner_cutting: bool, resolution: float
) -> np.ndarray:
    """Exact cost from every cell to (gi, gj), shape (H, W) (inf where unreachable);
    see :func:`padded_cost_to_go`."""
    h, w = cost.shape
    return unpad(padded_cost_to_go(cost, gi, gj, corner_cutting, resolution), h, w)


@numba.njit(cache=True)
def unpad(flat: np.ndarray, h: int, w: int) -> np.ndarray:
    """The (h, w) interior of a flat array on the padded index."""
    W = w + 2
    out = np.empty((h, w), dtype=flat.dtype)
    for i in range(h):
        for j in range(w):
            out[i, j] = flat[(i + 1) * W + j + 1]
    return out



_MAX_BUCKETS = 1 << 12  # beyond this cost ratio the heap flood is the cheaper one
_CHUNK = 128  # queue entries per chunk of a bucket


@numba.njit(cache=True)
def _bucket_flood(cost, gi, gj, corner_cutting, resolution, chunk=_CHUNK, capacity=-1):
    """:func:`_bucket_flood_in` into a new layout."""
    return _bucket_flood_in(np.empty(0), cost, gi, gj, corner_cutting, resolution, chunk,
                            capacity)


@numba.njit(cache=True)
def _bucket_flood_in(scratch, cost, gi, gj, corner_cutting, resolution, chunk, capacity):
    """Dijkstra distances from (gi, gj), flat on the padded index, with a bucket queue
    (Dial).

    Buckets are ``width`` = half the smallest edge cost wide, so a node in the lowest
    non-empty bucket can be improved by no other unsettled node (that would add an
    edge of at least two bucket widths): it is final when taken, in any order within
    its bucket. Every settled distance is then ``min`` over its neighbours ``m`` of
    ``d[m] + edge`` in the same floating-point expression as the heap search, and with
    positive edges that fixed point is unique: the field equals the heap flood's bit
    for bit, at O(1) per queue operation instead of O(log frontier).

    Why this layout (measured 1.3-2x faster than a doubly linked list per bucket with
    decrease-key on 640 x 480 to 2560 x 1920 maps, ``experiments/dev/bench_flood.py``): a
    decrease does not unlink the node but appends it again (lazy deletion: an entry
    is stale when its node's distance now falls in a lower bucket, and a node taken
    twice from one bucket relaxes nothing the second time). Entries go into chunks of
    ``chunk`` cells from a small recycled pool, so the queue's memory is written in
    order and stays in cache; each cell's cost and distance sit side by side, so one
    cache line serves both when a neighbour is relaxed. The buckets are circular (an
    edge spans fewer than ``k`` of them, ``k`` a power of two).

    ``scratch``, when it has ``2 * (H + 2) * (W + 2)`` entries, is used (overwritten)
    for that layout instead of a new array.

    Returns an empty array when the cost range would need more than ``_MAX_BUCKETS``
    buckets (then the heap is cheaper), or when its pool of about ``capacity`` entries
    (default: every entry there can be on small maps, half the cells on large ones) runs
    out; the caller then floods on the heap.
    """
    h, w = cost.shape
    W = w + 2
    n = (h + 2) * W
    # pd[2y] is cell y's cost, pd[2y + 1] its distance ("scratch" when it has the size).
    pd, lo, hi = interleaved_in(scratch, cost)
    half_r = 0.5 * resolution
    diag_r = half_r * SQRT2
    width = 0.5 * resolution * lo  # the smallest edge, r * (c + c) / 2, is 2 widths
    span = int(diag_r * 2.0 * hi / width) + 3  # buckets an edge can span, plus slack
    if span > _MAX_BUCKETS:
        return np.empty(0)
    k = 1
    while k < span:
        k *= 2
    mask = k - 1
    inv = 1.0 / width  # bucket = int(d * inv): monotone in d, so the invariant holds
    off = np.empty(8, dtype=np.int64)
    for q in range(8):
        off[q] = _DI[q] * W + _DJ[q]
    if capacity < 0:  # each cell is queued at most once per neighbour
        capacity = 8 * n if n <= 1 << 16 else n // 2
    n_chunks = capacity // chunk + min(k, capacity) + 1  # + one partial chunk per bucket
    entry = np.empty(n_chunks * chunk, dtype=np.int32)
    chain = np.empty(n_chunks, dtype=np.int32)  # next chunk of a bucket, or of the free list
    fill = np.zeros(n_chunks, dtype=np.int32)
    for c in range(n_chunks - 1):
        chain[c] = c + 1
    chain[n_chunks - 1] = -1
    head = np.full(k, -1, dtype=np.int32)  # each bucket's newest chunk
    src = (gi + 1) * W + gj + 1
    pd[2 * src + 1] = 0.0
    head[0] = 0
    free = chain[0]
    chain[0] = -1
    fill[0] = 1
    entry[0] = src
    n_buckets = 1  # non-empty buckets
    b = 0  # absolute index of the bucket being emptied
    while n_buckets > 0:
        c = head[b & mask]
        if c < 0:
            b += 1
            continue
        head[b & mask] = -1  # relaxations land two buckets up or more: it stays empty
        n_buckets -= 1
        while c >= 0:
            base = c * chunk
            for e in range(fill[c]):
                x = entry[base + e]
                gx = pd[2 * x + 1]
                if int(gx * inv) != b:
                    continue  # stale: x was taken from a lower bucket
                cx = pd[2 * x]
                for q in range(8):
                    y = x + off[q]
                    cy = pd[2 * y]
                    if cy == np.inf:
                        continue
                    if q < 4:  # the expressions of _padded_step, on this layout
                        step = half_r * (cx + cy)
                    else:
                        if not corner_cutting and (pd[2 * (y - _DI[q] * W)] == np.inf
                                                   or pd[2 * (x + _DI[q] * W)] == np.inf):
                            continue
                        step = diag_r * (cx + cy)
                    ng = gx + step
                    if ng < pd[2 * y + 1]:  # never true for a settled y
                        pd[2 * y + 1] = ng
                        s = int(ng * inv) & mask
                        t = head[s]
                        if t < 0 or fill[t] == chunk:
                            if free < 0:
                                return np.empty(0)  # the pool is used up
                            nc = free
                            free = chain[nc]
                            chain[nc] = t
                            fill[nc] = 0
                            if t < 0:
                                n_buckets += 1
                            head[s] = nc
                            t = nc
                        entry[t * chunk + fill[t]] = y
                        fill[t] += 1
            nxt = chain[c]
            chain[c] = free  # the chunk is done: back to the pool
            free = c
            c = nxt
        b += 1
    d = np.empty(n)
    for y in range(n):
        d[y] = pd[2 * y + 1]
    return d


@numba.njit(cache=True)
def bucket_flood_tree(scratch, cost, gi, gj, corner_cutting, resolution, chunk, capacity,
                      par):
    """:func:`_bucket_flood`'s field (see there why it is exact) and its layout at the
    end (see :func:`interleaved_in`, written into ``scratch`` when it has the size);
    with a non-empty ``par`` (int8, one per padded cell, filled with -1), its
    shortest-path tree: ``par[y] = q`` when ``y`` was last improved from ``y - off[q]``
    (``off[q] = _DI[q] * (W + 2) + _DJ[q]``), -1 for the root and the cells never reached
    (see :mod:`._field_repair`, which repairs the field with it, in the layout). It runs
    on :func:`bucket_run`'s queue, which the repair shares; :func:`_bucket_flood` keeps a
    loop of its own because, without the tree's writes and the sources' feed, it measured
    about 14 % faster on the scout's hint maps (``experiments/dev/bench_flood.py``, five
    alternating rounds at 640 x 480 and 1280 x 960). Returns two empty arrays when the
    bucket queue cannot take the map (as :func:`_bucket_flood`).
    """
    h, w = cost.shape
    W = w + 2
    n = (h + 2) * W
    pd, lo, hi = interleaved_in(scratch, cost)
    src = (gi + 1) * W + gj + 1
    pd[2 * src + 1] = 0.0
    if capacity < 0:  # each cell is queued at most once per neighbour
        capacity = 8 * n if n <= 1 << 16 else n // 2
    one = np.zeros(1, dtype=np.int32)
    status = bucket_run(pd, W, corner_cutting, resolution, lo, hi, chunk, capacity, par,
                        np.full(1, src, dtype=np.int32), np.full(1, -1, dtype=np.int32),
                        one, 0)
    if status != 1:
        return np.empty(0), np.empty(0)
    return distances(pd), pd


@numba.njit(cache=True)
def interleaved(cost: np.ndarray) -> tuple[np.ndarray, float, float]:
    """:func:`interleaved_in` into a new array."""
    return interleaved_in(np.empty(0), cost)


@numba.njit(cache=True)
def interleaved_in(scratch: np.ndarray, cost: np.ndarray) -> tuple[np.ndarray, float, float]:
    """:func:`bucket_run`'s layout of ``cost`` (H, W): ``pd[2y]`` cell ``y``'s cost on
    the padded index (inf on the one-cell border), ``pd[2y + 1]`` its distance (inf);
    and the smallest and largest finite cost. Written into ``scratch`` when it has the
    size (``2 * (H + 2) * (W + 2)``), else into a new array."""
    h, w = cost.shape
    W = w + 2
    n2 = 2 * (h + 2) * W
    pd = scratch if scratch.size == n2 else np.empty(n2)
    pd[:] = np.inf
    lo = np.inf
    hi = 0.0
    for i in range(h):
        for j in range(w):
            c = cost[i, j]
            pd[2 * ((i + 1) * W + j + 1)] = c
            if c != np.inf:
                lo = min(lo, c)
                hi = max(hi, c)
    return pd, lo, hi


@numba.njit(cache=True)
def distances(pd: np.ndarray) -> np.ndarray:
    """The distances of the interleaved layout of :func:`bucket_run`, flat on the padded
    index."""
    n = pd.size // 2
    d = np.empty(n)
    for y in range(n):
        d[y] = pd[2 * y + 1]
    return d


@numba.njit(cache=True)
def bucket_run(pd, W, corner_cutting, resolution, lo, hi, chunk, capacity, par,
               src_node, src_next, src_head, src_first):
    """The bucket-queue Dijkstra of :func:`bucket_flood_tree` on the interleaved layout
    ``pd`` (``pd[2y]`` cost, ``pd[2y + 1]`` distance, padded index, row width ``W``),
    from sources whose distances ``pd`` already holds: those of absolute bucket
    ``src_first + b`` (bucket = ``int(d / width)``) are ``src_node[t]`` for ``t`` on the
    chain ``src_head[b]``, ``src_next[t]`` (-1 ends it). Each source joins the queue when
    the queue reaches its bucket; cells only get shorter distances. ``lo`` and ``hi``:
    the smallest and largest finite cell cost. With a non-empty ``par``, records the
    tree as :func:`bucket_flood_tree` says.

    Returns 1 when done, 0 when the pool of about ``capacity`` entries ran out or the
    cost range needs more than ``_MAX_BUCKETS`` buckets.
    """
    record = par.size > 0
    half_r = 0.5 * resolution
    diag_r = half_r * SQRT2
    width = 0.5 * resolution * lo  # the smallest edge, r * (c + c) / 2, is 2 widths
    span = int(diag_r * 2.0 * hi / width) + 3  # buckets an edge can span, plus slack
    if span > _MAX_BUCKETS:
        return 0
    k = 1
    while k < span:
        k *= 2
    mask = k - 1
    inv = 1.0 / width  # bucket = int(d * inv): monotone in d, so the invariant holds
    off = np.empty(8, dtype=np.int64)
    for q in range(8):
        off[q] = _DI[q] * W + _DJ[q]
    n_chunks = capacity // chunk + min(k, capacity) + 1  # + one partial chunk per bucket
    entry = np.empty(n_chunks * chunk, dtype=np.int32)
    chain = np.empty(n_chunks, dtype=np.int32)  # next chunk of a bucket, or of the free list
    fill = np.zeros(n_chunks, dtype=np.int32)
    for c in range(n_chunks - 1):
        chain[c] = c + 1
    chain[n_chunks - 1] = -1
    free = 0
    head = np.full(k, -1, dtype=np.int32)  # each bucket's newest chunk
    n_buckets = 0  # non-empty buckets
    n_src = src_head.size
    b = src_first  # absolute index of the bucket being emptied
    while True:
        sb = b - src_first
        if 0 <= sb < n_src:  # this bucket's sources join the queue
            t = src_head[sb]
            while t >= 0:
                y = src_node[t]
                t = src_next[t]
                s = b & mask
                h0 = head[s]
                if h0 < 0 or fill[h0] == chunk:
                    if free < 0:
                        return 0
                    nc = free
                    free = chain[nc]
                    chain[nc] = h0
                    fill[nc] = 0
                    if h0 < 0:
                        n_buckets += 1
                    head[s] = nc
                    h0 = nc
                entry[h0 * chunk + fill[h0]] = y
                fill[h0] += 1
        c = head[b & mask]
        if c < 0:
            if n_buckets == 0:  # nothing queued: on to the next bucket with sources
                sb += 1
                while sb < n_src and src_head[sb] < 0:
                    sb += 1
                if sb >= n_src:
                    return 1
                b = src_first + sb
            else:
                b += 1
            continue
        head[b & mask] = -1  # relaxations land two buckets up or more: it stays empty
        n_buckets -= 1
        while c >= 0:
            base = c * chunk
            for e in range(fill[c]):
                x = entry[base + e]
                gx = pd[2 * x + 1]
                if int(gx * inv) != b:
                    continue  # stale: x was taken from a lower bucket
                cx = pd[2 * x]
                for q in range(8):
                    y = x + off[q]
                    cy = pd[2 * y]
                    if cy == np.inf:
                        continue
                    if q < 4:  # the expressions of _padded_step, on this layout
                        step = half_r * (cx + cy)
                    else:
                        if not corner_cutting and (pd[2 * (y - _DI[q] * W)] == np.inf
                                                   or pd[2 * (x + _DI[q] * W)] == np.inf):
                            continue
                        step = diag_r * (cx + cy)
                    ng = gx + step
                    if ng < pd[2 * y + 1]:  # never true for a settled y
                        pd[2 * y + 1] = ng
                        if record:
                            par[y] = q
                        s = int(ng * inv) & mask
                        t = head[s]
                        if t < 0 or fill[t] == chunk:
                            if free < 0:
                                return 0  # the pool is used up
                            nc = free
                            free = chain[nc]
                            chain[nc] = t
                            fill[nc] = 0
                            if t < 0:
                                n_buckets += 1
                            head[s] = nc
                            t = nc
                        entry[t * chunk + fill[t]] = y
                        fill[t] += 1
            nxt = chain[c]
            chain[c] = free  # the chunk is done: back to the pool
            free = c
            c = nxt
        b += 1


@numba.njit(cache=True)
def flood_from(
    cost: np.ndarray, si: int, sj: int, corner_cutting: bool, resolution: float
) -> tuple[np.ndarray, np.ndarray]:
    """Exact cost from (si, sj) to every cell and the shortest-path parents (flat
    indices ``i*W + j``, -1 at the start and on unreached cells), both shape (H, W)."""
    h, w = cost.shape
    ws = new_workspace(h, w)
    _search(cost, si, sj, -1, -1, corner_cutting, resolution, 0.0, NO_FIELD, ws)
    g, parent = ws[1], ws[2]
    W = w + 2
    dist = np.empty((h, w))
    par = np.full((h, w), -1, dtype=np.int64)
    for i in range(h):
        for j in range(w):
            k = (i + 1) * W + j + 1
            dist[i, j] = g[k]
            p = parent[k]
            if p >= 0:
                par[i, j] = (p // W - 1) * w + (p % W - 1)
    return dist, par


@numba.njit(cache=True)
def _edge(cost, i, j, ni, nj, corner_cutting, half_r, diag_r):
    """Cost of the step (i, j) -> (ni, nj) between 8-neighbours (inf if not allowed)."""
    h, w = cost.shape
    if ni < 0 or nj < 0 or ni >= h or nj >= w:
        return np.inf
    a = cost[i, j]
    b = cost[ni, nj]
    if a == np.inf or b == np.inf:
        return np.inf
    if i != ni and j != nj:
        if not corner_cutting and (cost[i, nj] == np.inf or cost[ni, j] == np.inf):
            return np.inf
        return diag_r * (a + b)
    return half_r * (a + b)


@numba.njit(cache=True)
def repair_decrease(
    cost: np.ndarray,
    dist: np.ndarray,
    parent: np.ndarray,
    changed: np.ndarray,
    corner_cutting: bool,
    resolution: float,
    ws: tuple,
) -> int:
    """Update an exact start-rooted field in place after cell costs *decreased*.

    ``dist``/``parent`` (from :func:`flood_from` or an earlier repair) were exact on a map
    whose costs were elementwise >= ``cost``; ``changed`` (K, 2) lists the cells whose
    cost went down (newly traversable included). Only decreases propagate, so Dijkstra
    seeded with the changed cells and their neighbours, relaxing outwards, visits just
    the cells whose distance improves (Ramalingam & Reps 1996, insertion case). A cell
    becoming traversable can also enable a diagonal between two of its neighbours; both
    ends are seeds, so that edge is relaxed too. ``ws`` is a clear workspace from
    :func:`new_repair_workspace` for this shape, clear again on return (a repair is
    often far smaller than the map: it must not pay for whole-map buffers). Returns the
    number of improved cells.
    """
    h, w = cost.shape
    half_r = 0.5 * resolution
    diag_r = half_r * SQRT2
    pos, hk, hn = ws  # heap positions (all _NEW), keys (the distance itself), nodes
    seen = np.empty(9 * changed.shape[0], dtype=np.int64)
    n_seen = 0
    size = 0
    flat = dist.reshape(-1)
    par = parent.reshape(-1)
    # Seeds: changed cells and their neighbours, with the best distance over any edge.
    for c in range(changed.shape[0]):
        ci, cj = changed[c, 0], changed[c, 1]
        for di in range(-1, 2):
            for dj in range(-1, 2):
                xi, xj = ci + di, cj + dj
                if xi < 0 or xj < 0 or xi >= h or xj >= w or cost[xi, xj] == np.inf:
                    continue
                x = xi * w + xj
                if pos[x] != _NEW:
                    continue
                best = flat[x]
                bp = -1
                for k in range(8):
                    yi, yj = xi + _DI[k], xj + _DJ[k]
                    if yi < 0 or yj < 0 or yi >= h or yj >= w:
                        continue
                    gy = flat[yi * w + yj]
                    # Edges cost >= 0, so gy + e < best needs gy < best (this also
                    # skips gy == inf): the edge is only priced for a neighbour that
                    # can improve x.
                    if not gy < best:
                        continue
                    e = _edge(cost, yi, yj, xi, xj, corner_cutting, half_r, diag_r)
                    if gy + e < best:
                        best = gy + e
                        bp = yi * w + yj
                pos[x] = -3  # seen as a seed
                seen[n_seen] = x
                n_seen += 1
                if bp >= 0:
                    flat[x] = best
                    par[x] = bp
                    _sift_up(hk, hn, pos, size, best, x)
                    size += 1
    for k in range(n_seen):  # seeds that did not improve are ordinary again
        if pos[seen[k]] == -3:
            pos[seen[k]] = _NEW
    improved = 0
    while size > 0:
        x, size = _pop(hk, hn, pos, size, _NEW)  # final: never improves again
        improved += 1
        xi = x // w
        xj = x - xi * w
        gx = flat[x]
        cx = cost[xi, xj]
        if cx == np.inf:
            continue
        for k in range(8):
            zi, zj = xi + _DI[k], xj + _DJ[k]
            if zi < 0 or zj < 0 or zi >= h or zj >= w:
                continue
            z = zi * w + zj
            fz = flat[z]
            # Edges cost >= 0: a neighbour already at gx or below cannot improve, and
            # most neighbours of a popped cell are (its parent side of the front). The
            # expressions below are _edge's, with the popped cell's cost read once.
            if not gx < fz:
                continue
            cz = cost[zi, zj]
            if cz == np.inf:
                continue
            if k < 4:
                e = half_r * (cx + cz)
            else:
                if not corner_cutting and (cost[xi, zj] == np.inf or cost[zi, xj] == np.inf):
                    continue
                e = diag_r * (cx + cz)
            ng = gx + e
            if ng < fz:
                flat[z] = ng
                par[z] = x
                p = pos[z]
                if p == _NEW:
                    p = size
                    size += 1
                _sift_up(hk, hn, pos, p, ng, z)
    return improved


def new_repair_workspace(h: int, w: int) -> tuple:
    """Buffers for :func:`repair_decrease` on an (h, w) grid: heap positions (all
    _NEW), keys and nodes."""
    n = h * w
    return np.full(n, _NEW, dtype=np.int64), np.empty(n), np.empty(n, dtype=np.int64)


def support_flat(cells: np.ndarray, width: int) -> np.ndarray:
    """Flat indices (sorted, unique) of the cells a grid path (N, 2) depends on when
    corners are not cut: its own cells and the two beside every diagonal step (a
    diagonal is valid only while both are traversable)."""
    flat = cells[:, 0] * width + cells[:, 1]
    if len(cells) > 1:
        a, b = cells[:-1], cells[1:]
        diag = (a[:, 0] != b[:, 0]) & (a[:, 1] != b[:, 1])
        a, b = a[diag], b[diag]
        flat = np.concatenate((flat, a[:, 0] * width + b[:, 1], b[:, 0] * width + a[:, 1]))
    return sorted_unique(flat)


@numba.njit(cache=True)
def walk_parents(parent: np.ndarray, si: int, sj: int, gi: int, gj: int) -> np.ndarray:
    """Cells (N, 2) from the start to (gi, gj) along a parent field (flat indices)."""
    w = parent.shape[1]
    par = parent.reshape(-1)
    start = si * w + sj
    node = gi * w + gj
    length = 1
    while node != start:
        node = par[node]
        length += 1
    cells = np.empty((length, 2), dtype=np.int64)
    node = gi * w + gj
    for k in range(length - 1, -1, -1):
        cells[k, 0] = node // w
        cells[k, 1] = node % w
        node = par[node]
    return cells


@numba.njit(cache=True)
def decreased_cells(base: np.ndarray, cost: np.ndarray, max_changed: int) -> np.ndarray:
    """Cells (K, 2) where ``cost < base``, if no cell has ``cost > base`` and at most
    ``max_changed`` fell; else an array of shape (0, 3) as the "no" answer. One pass,
    stopping at the first rise (the scout asks this of every query)."""
    h, w = cost.shape
    out = np.empty((max_changed, 2), dtype=np.int64)
    k = 0
    for i in range(h):
        for j in range(w):
            c = cost[i, j]
            b = base[i, j]
            if c > b:
                return np.empty((0, 3), dtype=np.int64)
            if c < b:
                if k == max_changed:
                    return np.empty((0, 3), dtype=np.int64)
                out[k, 0] = i
                out[k, 1] = j
                k += 1
    return out[:k].copy()


@numba.njit(cache=True)
def dominates(cost: np.ndarray, base: np.ndarray) -> bool:
    """True if ``cost >= base`` everywhere (stops at the first cell where it is not)."""
    h, w = cost.shape
    for i in range(h):
        for j in range(w):
            if cost[i, j] < base[i, j]:
                return False
    return True


@numba.njit(cache=True)
def mostly_open(cost: np.ndarray, fraction: float) -> bool:
    """``np.isfinite(cost).mean() > fraction``, stopping as soon as the answer is
    certain (the scout asks this of every optimistic map, which is mostly open). The
    cells are counted in blocks: a test per cell would cost more than it saves."""
    flat = cost.reshape(-1)
    n = flat.size
    count = 0
    block = 8192
    for b0 in range(0, n, block):
        b1 = min(b0 + block, n)
        c = 0
        for k in range(b0, b1):  # a branch-free count, which the compiler vectorises
            c += np.int64(flat[k] < np.inf)
        count += c
        if count / n > fraction:
            return True
        if (count + n - b1) / n <= fraction:
            return False
    return count / n > fraction
