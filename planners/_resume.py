"""A* that resumes its last search where a changed map first made a difference.

The scout asks grid A* the same question (same start, goal and heuristic field) on a
stream of maps that differ from one query to the next on a few hundred revealed cells.
A* is deterministic: popping a node reads only the heap, and expanding it reads the
costs of its 3x3 block (the neighbours and the corner cells of its diagonal steps), the
heuristic at the neighbours and the search's own state. So on the new map the search
repeats the old one pop for pop, bit for bit, up to the first popped node whose 3x3 block
holds a changed cell (the *divergence*): everything before it can be kept.

This module keeps the state of the last search (distances, parents, heap positions, the
pop order) and, every so often, a snapshot of its heap. A new query finds the divergence
from the pop index of the cells around the changed ones, restores the last snapshot
taken at or before it, and continues the loop there on the new map. The answer is the
one a fresh :func:`~planners._grid_search.astar` gives, to the last bit and with the
same path (the loop below is that search's loop, plus the bookkeeping); the tests check
it against a fresh search on random streams.

Restoring needs no undo log. At a snapshot taken after ``k`` pops, a node popped before
is final (its distance and parent never change again), and every other node the search
had touched is in the heap, whose entries hold its distance (the tie-break key); only
the parents of those entries are stored besides the heap. Cells first touched after the
snapshot are reset from the touched list. A snapshot is taken when at least
``max(_MIN_GAP, heap size)`` pops passed since the last one, so the snapshots of one
search hold no more entries than it made pops.
"""

from __future__ import annotations

import numba
import numpy as np

from ._grid_search import _CLOSED, _DI, _DJ, _NEW, SQRT2, _padded_step

_MIN_GAP = 1024  # pops between two snapshots at least

# Counters, st[-1]: indices (the last one is the state's minimum snapshot gap).
_NT, _NPOP, _SIZE, _NSNAP, _USED, _DONE, _GAP = 0, 1, 2, 3, 4, 5, 6


def new_resume_state(h: int, w: int, min_gap: int = _MIN_GAP) -> tuple:
    """The buffers of a resumable search on an (h, w) grid, clear.

    ``(pc, g, parent, pos, hkg, hn, touched, order, popidx, snap_key, snap_node,
    snap_parent, snap_meta, counters)`` on the padded index ``(i+1)*(w+2) + j+1``: the
    first seven as :func:`~planners._grid_search.new_workspace`; ``order`` the popped
    nodes in order and ``popidx`` each node's pop index (-1: not popped); the snapshot
    store (heap keys interleaved with their distances, nodes, parents) with room for
    half as many entries as cells; per snapshot ``(pops, touched, heap size, offset)``.
    ``min_gap`` (pops between snapshots at least) is for tests: small maps need small
    gaps to have more than one snapshot.
    """
    n = (h + 2) * (w + 2)
    cap = max(n // 2, 4 * min_gap)
    return (
        np.full(n, np.inf),
        np.full(n, np.inf),
        np.full(n, -1, dtype=np.int32),
        np.full(n, _NEW, dtype=np.int32),
        np.empty(2 * n),
        np.empty(n, dtype=np.int32),
        np.empty(n, dtype=np.int32),
        np.empty(n, dtype=np.int32),
        np.full(n, -1, dtype=np.int32),
        np.empty(2 * cap),
        np.empty(cap, dtype=np.int32),
        np.empty(cap, dtype=np.int32),
        np.empty((n // min_gap + 2, 4), dtype=np.int64),
        np.array([0, 0, 0, 0, 0, 0, min_gap], dtype=np.int64),
    )


@numba.njit(cache=True)
def resume_clear(st: tuple) -> None:
    """Forget the last search: the state is clear (as new) again."""
    _, g, parent, pos, _, _, touched, order, popidx, _, _, _, _, cnt = st
    nt = cnt[_NT]
    if 8 * nt > g.size:  # most of the map: a sequential fill is faster
        g[:] = np.inf
        parent[:] = -1
        pos[:] = _NEW
        popidx[:] = -1
    else:
        for k in range(nt):
            x = touched[k]
            g[x] = np.inf
            parent[x] = -1
            pos[x] = _NEW
            popidx[x] = -1  # a popped node was touched
    cnt[:_GAP] = 0


@numba.njit(cache=True)
def divergence(st: tuple, changed: np.ndarray, w: int) -> int:
    """The first pop of the last search whose 3x3 block holds one of the flat cells
    ``changed`` (``i*w + j``; repeats allowed), or its number of pops if none does."""
    popidx, cnt = st[8], st[13]
    W = w + 2
    best = cnt[_NPOP]
    for k in range(changed.size):
        c = changed[k]
        i = c // w
        x = (i + 1) * W + (c - i * w) + 1
        for di in range(-1, 2):
            for dj in range(-1, 2):
                v = popidx[x + di * W + dj]
                if v >= 0 and v < best:
                    best = v
    return best


@numba.njit(cache=True)
def resume_restore(st: tuple, k: int) -> int:
    """Put the state back to the last snapshot taken after at most ``k`` pops; returns
    that snapshot's number of pops (the pops kept)."""
    _, g, parent, pos, hkg, hn, touched, order, popidx, sk, sn, sp, meta, cnt = st
    s = cnt[_NSNAP] - 1
    while meta[s, 0] > k:  # snapshot 0 is taken before the first pop
        s -= 1
    npop, nt, size, o = meta[s, 0], meta[s, 1], meta[s, 2], meta[s, 3]
    for t in range(nt, cnt[_NT]):  # first touched after the snapshot
        x = touched[t]
        g[x] = np.inf
        parent[x] = -1
        pos[x] = _NEW
        popidx[x] = -1
    for q in range(npop, cnt[_NPOP]):  # popped after it (maybe touched before)
        popidx[order[q]] = -1
    for p in range(size):  # open at the snapshot: the heap as it was
        x = sn[o + p]
        hkg[2 * p] = sk[2 * (o + p)]
        hkg[2 * p + 1] = sk[2 * (o + p) + 1]
        hn[p] = x
        g[x] = sk[2 * (o + p) + 1]
        parent[x] = sp[o + p]
        pos[x] = p
    cnt[_NT] = nt
    cnt[_NPOP] = npop
    cnt[_SIZE] = size
    cnt[_NSNAP] = s + 1
    cnt[_USED] = o + size
    cnt[_DONE] = 0
    return npop


@numba.njit(cache=True)
def _snapshot(st: tuple) -> None:
    _, _, parent, _, hkg, hn, _, _, _, sk, sn, sp, meta, cnt = st
    size, o, s = cnt[_SIZE], cnt[_USED], cnt[_NSNAP]
    if o + size > sn.size or s >= meta.shape[0]:
        return  # the store is full: fewer restore points, still exact
    for p in range(size):
        sk[2 * (o + p)] = hkg[2 * p]
        sk[2 * (o + p) + 1] = hkg[2 * p + 1]
        sn[o + p] = hn[p]
        sp[o + p] = parent[hn[p]]
    meta[s, 0] = cnt[_NPOP]
    meta[s, 1] = cnt[_NT]
    meta[s, 2] = size
    meta[s, 3] = o
    cnt[_NSNAP] = s + 1
    cnt[_USED] = o + size


@numba.njit(cache=True)
def resume_start(st: tuple, si: int, sj: int, w: int) -> None:
    """Begin a search from (si, sj) on a clear state (the first snapshot is the start)."""
    _, g, _, pos, hkg, hn, touched, _, _, _, _, _, _, cnt = st
    start = (si + 1) * (w + 2) + sj + 1
    g[start] = 0.0
    hkg[0] = 0.0
    hkg[1] = 0.0
    hn[0] = start
    pos[start] = 0
    touched[0] = start
    cnt[_NT] = 1
    cnt[_SIZE] = 1
    _snapshot(st)


@numba.njit(cache=True)
def resume_search(
    cost: np.ndarray, gi: int, gj: int, corner_cutting: bool, resolution: float,
    h_cost: float, hfield: np.ndarray, st: tuple, stop_at: int = -1,
) -> float:
    """Continue the search in ``st`` (begun by :func:`resume_start`, maybe restored)
    until (gi, gj) is popped or the heap is empty; the state's padded cost must hold
    ``cost``. The loop is :func:`~planners._grid_search._search`'s (same heap, keys,
    tie-break and float expressions) with the pop order recorded and snapshots taken.
    Returns the goal's cost (inf if unreachable); the state keeps the search.
    ``stop_at >= 0`` stops once that many pops are made (for tests: the state a restore
    must reproduce)."""
    pc, g, parent, pos, hkg, hn, touched, order, popidx, _, _, _, meta, cnt = st
    h, w = cost.shape
    W = w + 2
    use_field = hfield.size > 0
    off = np.empty(8, dtype=np.int64)
    for k in range(8):
        off[k] = _DI[k] * W + _DJ[k]
    goal = (gi + 1) * W + gj + 1
    gI = gi + 1
    gJ = gj + 1
    hs = resolution * h_cost
    hd = hs * (SQRT2 - 1.0)
    half_r = 0.5 * resolution
    diag_r = half_r * SQRT2
    n_touched = cnt[_NT]
    size = cnt[_SIZE]
    npop = cnt[_NPOP]
    last = meta[cnt[_NSNAP] - 1, 0]
    gap = cnt[_GAP]
    while size > 0 and npop != stop_at:
        if npop - last >= max(gap, size):
            cnt[_NT] = n_touched
            cnt[_SIZE] = size
            cnt[_NPOP] = npop
            _snapshot(st)
            last = npop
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
        order[npop] = node
        popidx[node] = npop
        npop += 1
        if node == goal:
            break
        gc = g[node]
        ci = node // W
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
                while p > 0:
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
    cnt[_NT] = n_touched
    cnt[_SIZE] = size
    cnt[_NPOP] = npop
    if pos[goal] != _CLOSED:
        return np.inf
    cnt[_DONE] = 1
    return g[goal]


@numba.njit(cache=True)
def resume_path(st: tuple, si: int, sj: int, gi: int, gj: int, w: int) -> np.ndarray:
    """The cells (N, 2) from the start to the popped goal along the parents."""
    parent = st[2]
    W = w + 2
    start = (si + 1) * W + sj + 1
    goal = (gi + 1) * W + gj + 1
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
    return cells


@numba.njit(cache=True)
def fill_padded(st: tuple, cost: np.ndarray) -> None:
    """Copy the whole of ``cost`` into the state's padded cost (its border stays inf)."""
    pc = st[0]
    h, w = cost.shape
    W = w + 2
    for i in range(h):
        for j in range(w):
            pc[(i + 1) * W + j + 1] = cost[i, j]


def pops(st: tuple) -> int:
    """Pops (expansions) of the search in ``st`` so far, as a fresh search counts them."""
    return int(st[13][_NPOP])
