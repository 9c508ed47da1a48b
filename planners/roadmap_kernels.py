"""Compiled kernels of the PRM* follower (:mod:`~scoutplan.planners.ompl_prmstar`).

* :func:`prmstar_edges`: PRM*'s roadmap edges for milestones in insertion order, the rule
  of OMPL's ``PRMstar`` (each milestone joined to its ``ceil((e + e/2) ln n)`` nearest
  predecessors, ``n`` counting the milestone itself) with exact nearest neighbours;
* :func:`csr_adjacency`: the symmetric adjacency of an edge list;
* the block -> edge incidence (:func:`block_incidence`, :func:`edges_of_blocks`) that
  finds the edges over changed cells;
* :func:`roadmap_astar`: the query.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from scoutplan.maps.grid import segment_cost

__all__ = [
    "K_PRM",
    "block_incidence",
    "cost_to_goal",
    "csr_adjacency",
    "edge_weights",
    "edges_of_blocks",
    "prmstar_edges",
    "roadmap_astar",
    "segment_blocks",
    "uniform_blocks",
]

# PRM*'s neighbour constant in 2D: k = ceil(K_PRM * ln n) (OMPL's KStarStrategy).
K_PRM = math.e + math.e / 2.0

@numba.njit(cache=True)
def segment_blocks(
    u0: float, v0: float, u1: float, v1: float, nbw: int, nbh: int, out: np.ndarray, k: int
) -> int:
    """Write the blocks a segment (in block units) passes through to ``out[k:]``.

    A superset of the cells whose cost the segment's integral reads: the block of every
    piece's midpoint, and the neighbour block too when the piece runs along a block line.
    Returns the new fill position; with ``out`` empty it only counts.
    """
    du = u1 - u0
    dv = v1 - v0
    if du == 0.0 and dv == 0.0:
        return k
    lo_u = math.ceil(min(u0, u1))
    nu = max(int(math.floor(max(u0, u1)) - lo_u) + 1, 0) if du != 0.0 else 0
    lo_v = math.ceil(min(v0, v1))
    nv = max(int(math.floor(max(v0, v1)) - lo_v) + 1, 0) if dv != 0.0 else 0
    su = lo_u if du > 0.0 else lo_u + nu - 1
    stu = 1.0 if du > 0.0 else -1.0
    sv = lo_v if dv > 0.0 else lo_v + nv - 1
    stv = 1.0 if dv > 0.0 else -1.0
    iu = 0
    iv = 0
    prev = 0.0
    fill = out.shape[0] > 0
    while True:
        tu = (su + stu * iu - u0) / du if iu < nu else 2.0
        tv = (sv + stv * iv - v0) / dv if iv < nv else 2.0
        if tu <= tv:
            t = tu
            iu += 1
        else:
            t = tv
            iv += 1
        t = min(max(t, 0.0), 1.0)
        if t > prev:
            tm = 0.5 * (prev + t)
            um = u0 + tm * du
            vm = v0 + tm * dv
            ju = int(math.floor(um))
            iw = int(math.floor(vm))
            on_u = abs(um - round(um)) < 1e-6
            on_v = abs(vm - round(vm)) < 1e-6
            for di in range(-1 if on_v else 0, 1):
                for dj in range(-1 if on_u else 0, 1):
                    bi = (int(round(vm)) if on_v else iw) + di
                    bj = (int(round(um)) if on_u else ju) + dj
                    if 0 <= bi < nbh and 0 <= bj < nbw:
                        if fill:
                            out[k] = bi * nbw + bj
                        k += 1
            prev = t
        if t >= 1.0:
            break
    return k


@numba.njit(cache=True, inline="always")
def _edge_blocks(uv: np.ndarray, a: int, b: int, block: float, nbw: int, nbh: int,
                 out: np.ndarray) -> int:
    """:func:`segment_blocks` of the roadmap edge between milestones ``a`` and ``b``
    (``uv`` in cells), written to ``out[0:]``; with ``out`` empty it only counts."""
    return segment_blocks(uv[a, 0] / block, uv[a, 1] / block, uv[b, 0] / block,
                           uv[b, 1] / block, nbw, nbh, out, 0)


@numba.njit(cache=True)
def block_incidence(
    uv: np.ndarray, ea: np.ndarray, eb: np.ndarray, block: float, nbw: int, nbh: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The blocks of every edge and the edges of every block, both as CSR.

    Returns ``(ptr, edges, eptr, eblocks)``: block ``q`` is under the edges
    ``edges[ptr[q]:ptr[q+1]]`` and edge ``e`` over the blocks
    ``eblocks[eptr[e]:eptr[e+1]]`` (:func:`segment_blocks`).
    """
    m = ea.shape[0]
    empty = np.empty(0, dtype=np.int64)
    eptr = np.zeros(m + 1, dtype=np.int64)
    for e in range(m):
        eptr[e + 1] = eptr[e] + _edge_blocks(uv, ea[e], eb[e], block, nbw, nbh, empty)
    eblocks = np.empty(eptr[m], dtype=np.int32)
    scratch = np.empty(4096, dtype=np.int64)
    counts = np.zeros(nbw * nbh + 1, dtype=np.int64)
    for e in range(m):
        n = eptr[e + 1] - eptr[e]
        if n > scratch.shape[0]:
            scratch = np.empty(2 * n, dtype=np.int64)
        _edge_blocks(uv, ea[e], eb[e], block, nbw, nbh, scratch)
        for q in range(n):
            eblocks[eptr[e] + q] = scratch[q]
            counts[scratch[q] + 1] += 1
    ptr = np.cumsum(counts)
    pos = ptr[:-1].copy()
    edges = np.empty(ptr[-1], dtype=np.int32)
    for e in range(m):
        for q in range(eptr[e], eptr[e + 1]):
            blk = eblocks[q]
            edges[pos[blk]] = e
            pos[blk] += 1
    return ptr, edges, eptr, eblocks


@numba.njit(cache=True, inline="always")
def _edge_weight(
    e: int,
    cost: np.ndarray,
    uniform: np.ndarray,
    uv: np.ndarray,
    ea: np.ndarray,
    eb: np.ndarray,
    eptr: np.ndarray,
    eblocks: np.ndarray,
    eps: float,
    scale: float,
) -> float:
    """The weight of edge ``e`` (see :func:`edge_weights`)."""
    a = ea[e]
    b = eb[e]
    c = uniform[eblocks[eptr[e]]] if eptr[e + 1] > eptr[e] else math.nan
    for q in range(eptr[e] + 1, eptr[e + 1]):
        if not uniform[eblocks[q]] == c:  # NaN never equals: not uniform
            c = math.nan
            break
    if c == c:
        return scale * c * math.hypot(uv[b, 0] - uv[a, 0], uv[b, 1] - uv[a, 1])
    return scale * segment_cost(cost, uv[a, 0], uv[a, 1], uv[b, 0], uv[b, 1], eps)


@numba.njit(cache=True)
def edge_weights(
    cost: np.ndarray,
    uv: np.ndarray,
    ea: np.ndarray,
    eb: np.ndarray,
    idx: np.ndarray,
    eptr: np.ndarray,
    eblocks: np.ndarray,
    uniform: np.ndarray,
    eps: float,
    scale: float,
    out: np.ndarray,
) -> None:
    """``out[e] = scale *`` the line integral of ``cost`` along edge ``e``, for ``e`` in
    ``idx``.

    ``uniform[q]`` is the cost of every cell of block ``q`` when they all have the same
    finite cost, else NaN. An edge whose blocks (a superset of the cells its integral
    reads, :func:`segment_blocks`) are all uniform at one cost ``c`` costs ``c`` times its
    length: the integral itself, without walking its cells (most edges over a scout's
    unknown ground, which is uniform at c_min or c_max). Otherwise
    :func:`~scoutplan.maps.grid.segment_cost`, the integral ``path_cost`` sums. Either way the
    weight is a function of the cells under the edge's blocks alone, so re-weighting the
    edges over changed blocks gives what weighting all would.
    """
    for k in range(idx.shape[0]):
        e = idx[k]
        out[e] = _edge_weight(e, cost, uniform, uv, ea, eb, eptr, eblocks, eps, scale)


@numba.njit(cache=True)
def uniform_blocks(cost: np.ndarray, block: int) -> np.ndarray:
    """Per ``block`` x ``block`` block (row-major, partial blocks at the high ends): the
    cost of its cells if they all have the same finite cost, else NaN. One pass."""
    h, w = cost.shape
    nbh = -(-h // block)
    nbw = -(-w // block)
    out = np.empty(nbh * nbw)
    for bi in range(nbh):
        for bj in range(nbw):
            c = cost[bi * block, bj * block]
            ok = c < math.inf
            i = bi * block
            while ok and i < min(h, (bi + 1) * block):
                for j in range(bj * block, min(w, (bj + 1) * block)):
                    if cost[i, j] != c:
                        ok = False
                        break
                i += 1
            out[bi * nbw + bj] = c if ok else math.nan
    return out


@numba.njit(cache=True)
def edges_of_blocks(ptr: np.ndarray, edges: np.ndarray, blocks: np.ndarray, m: int) -> np.ndarray:
    """Sorted ids of the edges listed for any of ``blocks`` in the CSR ``(ptr, edges)``."""
    mark = np.zeros(m, dtype=np.bool_)
    for q in range(blocks.shape[0]):
        b = blocks[q]
        for k in range(ptr[b], ptr[b + 1]):
            mark[edges[k]] = True
    return np.flatnonzero(mark)


@numba.njit(cache=True, inline="always")
def _sift_up(hk: np.ndarray, hv: np.ndarray, pos: np.ndarray, i: int, key: float,
             v: int) -> None:
    """Place ``v`` with ``key`` at or above slot ``i`` of the indexed min-heap."""
    while i > 0:
        p = (i - 1) >> 1
        if hk[p] <= key:
            break
        hk[i] = hk[p]
        hv[i] = hv[p]
        pos[hv[i]] = i
        i = p
    hk[i] = key
    hv[i] = v
    pos[v] = i


@numba.njit(cache=True, inline="always")
def _push_or_decrease(hk: np.ndarray, hv: np.ndarray, pos: np.ndarray, state: np.ndarray,
                      size: int, key: float, v: int) -> int:
    """Insert ``v`` (state 0 -> 1) or lower its key (its key only falls); returns the size.
    One slot per vertex: the heap never holds more than the open vertices."""
    if state[v] == 0:
        state[v] = 1
        _sift_up(hk, hv, pos, size, key, v)
        return size + 1
    _sift_up(hk, hv, pos, pos[v], key, v)
    return size


@numba.njit(cache=True, inline="always")
def _pop_min(hk: np.ndarray, hv: np.ndarray, pos: np.ndarray, size: int) -> int:
    """Remove the root of the indexed min-heap; returns the new size."""
    size -= 1
    if size > 0:
        lk = hk[size]
        lv = hv[size]
        i = 0
        while True:
            c1 = 2 * i + 1
            if c1 >= size:
                break
            c2 = c1 + 1
            cm = c2 if (c2 < size and hk[c2] < hk[c1]) else c1
            if hk[cm] >= lk:
                break
            hk[i] = hk[cm]
            hv[i] = hv[cm]
            pos[hv[i]] = i
            i = cm
        hk[i] = lk
        hv[i] = lv
        pos[lv] = i
    return size


@numba.njit(cache=True)
def roadmap_astar(
    indptr: np.ndarray,
    nbr: np.ndarray,
    eid: np.ndarray,
    w: np.ndarray,
    xy: np.ndarray,
    s_nb: np.ndarray,
    s_w: np.ndarray,
    g_w: np.ndarray,
    gx: float,
    gy: float,
    hscale: float,
    direct: float,
    field: np.ndarray,
    cost: np.ndarray,
    uniform: np.ndarray,
    uv: np.ndarray,
    ea: np.ndarray,
    eb: np.ndarray,
    eptr: np.ndarray,
    eblocks: np.ndarray,
    eps: float,
    scale: float,
) -> tuple[float, np.ndarray, int]:
    """A* from a virtual start (joined to ``s_nb`` at ``s_w``) to a virtual goal.

    ``g_w[v]`` is the cost of the goal connection at vertex ``v`` (inf if none) and
    ``direct`` that of the straight start -> goal motion. The heuristic is
    ``hscale * |v - goal|`` with ``hscale = c_min`` (consistent: every weight is at least
    ``c_min`` times its length, and so is every goal connection), or, when ``field`` is
    not empty, the larger of that and ``field[v]``, a consistent lower bound of the cost
    to the goal (:func:`cost_to_goal` on a map every weight here is at least). A vertex
    is final when popped and the search stops once the smallest key reaches the best
    complete path found. Returns ``(cost, vertices from the start side to the goal
    side, expansions)``.

    A NaN weight is "not computed on this map yet": it is computed when the search
    first relaxes the edge (:func:`edge_weights`, from ``cost``, ``uniform`` and the edge
    geometry ``uv, ea, eb, eptr, eblocks``) and stored in ``w``, so edges the search
    never reaches are never integrated.
    """
    n = indptr.shape[0] - 1
    use_field = field.shape[0] == n
    g = np.full(n, np.inf)
    par = np.full(n, -1, dtype=np.int64)
    state = np.zeros(n, dtype=np.int8)  # 0 unseen, 1 open, 2 closed
    pos = np.empty(n, dtype=np.int64)
    hk = np.empty(n)
    hv = np.empty(n, dtype=np.int64)
    size = 0
    best = direct
    best_v = -1
    expansions = 0
    for q in range(s_nb.shape[0]):
        v = s_nb[q]
        if s_w[q] < g[v]:
            g[v] = s_w[q]
            par[v] = -2
            hv_ = hscale * math.hypot(xy[v, 0] - gx, xy[v, 1] - gy)
            if use_field and field[v] > hv_:
                hv_ = field[v]
            if hv_ < math.inf:
                size = _push_or_decrease(hk, hv, pos, state, size, g[v] + hv_, v)
    while size > 0:
        f = hk[0]
        u = hv[0]
        if f >= best:
            break
        size = _pop_min(hk, hv, pos, size)
        state[u] = 2
        expansions += 1
        gu = g[u]
        if gu + g_w[u] < best:
            best = gu + g_w[u]
            best_v = u
        for q in range(indptr[u], indptr[u + 1]):
            v = nbr[q]
            if state[v] == 2:
                continue
            e = eid[q]
            we = w[e]
            if we != we:
                we = _edge_weight(e, cost, uniform, uv, ea, eb, eptr, eblocks, eps, scale)
                w[e] = we
            if we == np.inf:
                continue
            nd = gu + we
            if nd < g[v]:
                g[v] = nd
                par[v] = u
                hv_ = hscale * math.hypot(xy[v, 0] - gx, xy[v, 1] - gy)
                if use_field and field[v] > hv_:
                    hv_ = field[v]
                key = nd + hv_
                if key < best:  # a key at or above the best can never be expanded
                    size = _push_or_decrease(hk, hv, pos, state, size, key, v)
    if best_v < 0:
        return best, np.empty(0, dtype=np.int64), expansions
    cnt = 0
    v = best_v
    while v >= 0:
        cnt += 1
        v = par[v]
    out = np.empty(cnt, dtype=np.int64)
    v = best_v
    for q in range(cnt - 1, -1, -1):
        out[q] = v
        v = par[v]
    return best, out, expansions


@numba.njit(cache=True)
def cost_to_goal(
    indptr: np.ndarray,
    nbr: np.ndarray,
    eid: np.ndarray,
    w: np.ndarray,
    g_nb: np.ndarray,
    g_w: np.ndarray,
    cost: np.ndarray,
    uniform: np.ndarray,
    uv: np.ndarray,
    ea: np.ndarray,
    eb: np.ndarray,
    eptr: np.ndarray,
    eblocks: np.ndarray,
    eps: float,
    scale: float,
) -> tuple[np.ndarray, int]:
    """Exact cost from every vertex to a virtual goal joined to ``g_nb`` at ``g_w``
    (Dijkstra; inf where the goal cannot be reached). Returns ``(cost, expansions)``.

    On a map whose every weight and goal connection is at most those of a later query,
    this is a consistent heuristic for the query's :func:`roadmap_astar`: ``h(u) <= w(u,
    v) + h(v)`` holds for the smaller weights, hence for the query's. NaN weights are
    computed as in :func:`roadmap_astar`.
    """
    n = indptr.shape[0] - 1
    d = np.full(n, np.inf)
    state = np.zeros(n, dtype=np.int8)  # 0 unseen, 1 open, 2 closed
    pos = np.empty(n, dtype=np.int64)
    hk = np.empty(n)
    hv = np.empty(n, dtype=np.int64)
    size = 0
    expansions = 0
    for q in range(g_nb.shape[0]):
        v = g_nb[q]
        if g_w[q] < d[v]:
            d[v] = g_w[q]
            size = _push_or_decrease(hk, hv, pos, state, size, d[v], v)
    while size > 0:
        du = hk[0]
        u = hv[0]
        size = _pop_min(hk, hv, pos, size)
        state[u] = 2
        expansions += 1
        for q in range(indptr[u], indptr[u + 1]):
            v = nbr[q]
            if state[v] == 2:
                continue
            e = eid[q]
            we = w[e]
            if we != we:
                we = _edge_weight(e, cost, uniform, uv, ea, eb, eptr, eblocks, eps, scale)
                w[e] = we
            nd = du + we
            if nd < d[v]:
                d[v] = nd
                size = _push_or_decrease(hk, hv, pos, state, size, nd, v)
    return d, expansions


@numba.njit(cache=True)
def _knn_offer(hd: np.ndarray, hi: np.ndarray, size: int, k: int, d: float, j: int) -> int:
    """Offer candidate ``j`` at squared distance ``d`` to the bounded max-heap ``(hd, hi)``
    of the ``k`` nearest so far; returns the new size."""
    if size < k:
        t = size
        size += 1
        while t > 0:
            p = (t - 1) >> 1
            if hd[p] >= d:
                break
            hd[t] = hd[p]
            hi[t] = hi[p]
            t = p
        hd[t] = d
        hi[t] = j
    elif d < hd[0]:
        t = 0
        while True:
            c1 = 2 * t + 1
            if c1 >= size:
                break
            c2 = c1 + 1
            cm = c2 if (c2 < size and hd[c2] > hd[c1]) else c1
            if hd[cm] <= d:
                break
            hd[t] = hd[cm]
            hi[t] = hi[cm]
            t = cm
        hd[t] = d
        hi[t] = j
    return size


@numba.njit(cache=True)
def prmstar_edges(
    xy: np.ndarray, x0: float, y0: float, x1: float, y1: float, kconst: float
) -> tuple[np.ndarray, np.ndarray]:
    """PRM*'s edges for milestones ``xy`` in insertion order, within ``[x0, x1] x [y0, y1]``.

    Milestone ``i`` is joined to its ``min(i, ceil(kconst ln(i + 1)))`` nearest
    predecessors (Euclidean, exact): OMPL's ``PRMstar`` with every motion valid, whose
    ``KStarStrategy`` takes ``k`` from the milestone count including the new milestone.
    Milestones are inserted one by one into a bucket grid (about two per bucket at the
    end) and each query searches rings of buckets until no unsearched bucket can hold a
    point nearer than the ``k``-th found.

    Returns ``(ea, eb)``, int32, ``ea[e] < eb[e]``, grouped by ``eb`` ascending and, within
    a group, by ``ea`` ascending.
    """
    n = xy.shape[0]
    side = math.sqrt(2.0 * max((x1 - x0) * (y1 - y0), 1e-300) / max(n, 1))
    nbx = max(1, int(math.ceil((x1 - x0) / side)))
    nby = max(1, int(math.ceil((y1 - y0) / side)))
    head = np.full(nbx * nby, -1, dtype=np.int64)
    nxt = np.full(n, -1, dtype=np.int64)
    m = 0
    for i in range(1, n):
        m += min(i, int(math.ceil(kconst * math.log(i + 1))))
    ea = np.empty(m, dtype=np.int32)
    eb = np.empty(m, dtype=np.int32)
    kmax = int(math.ceil(kconst * math.log(n + 1))) + 1
    hd = np.empty(kmax)
    hi = np.empty(kmax, dtype=np.int64)
    rmax = max(nbx, nby)
    pos = 0
    for i in range(n):
        px = xy[i, 0]
        py = xy[i, 1]
        bx = min(max(int((px - x0) / side), 0), nbx - 1)
        by = min(max(int((py - y0) / side), 0), nby - 1)
        k = min(i, int(math.ceil(kconst * math.log(i + 1)))) if i > 0 else 0
        size = 0
        ring = 0
        while k > 0 and ring <= rmax:
            for cy in range(max(by - ring, 0), min(by + ring, nby - 1) + 1):
                # Inner rows of the ring: only its two end columns are new.
                step = 1 if (cy == by - ring or cy == by + ring) else max(2 * ring, 1)
                cx = bx - ring
                while cx <= bx + ring:
                    if 0 <= cx < nbx:
                        j = head[cy * nbx + cx]
                        while j >= 0:
                            d = (xy[j, 0] - px) ** 2 + (xy[j, 1] - py) ** 2
                            size = _knn_offer(hd, hi, size, k, d, j)
                            j = nxt[j]
                    cx += step
            # Every point outside the searched square is at least this far away.
            lo = min(px - (x0 + (bx - ring) * side), x0 + (bx + ring + 1) * side - px,
                     py - (y0 + (by - ring) * side), y0 + (by + ring + 1) * side - py)
            if size == k and lo > 0.0 and lo * lo >= hd[0]:
                break
            ring += 1
        hs = np.sort(hi[:size])
        for q in range(size):
            ea[pos] = hs[q]
            eb[pos] = i
            pos += 1
        b = by * nbx + bx
        nxt[i] = head[b]
        head[b] = i
    return ea[:pos], eb[:pos]


@numba.njit(cache=True)
def csr_adjacency(
    n: int, ea: np.ndarray, eb: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Symmetric CSR adjacency ``(indptr, nbr, eid)`` of undirected edges ``ea[e] - eb[e]``.

    The neighbours of ``v`` are ``nbr[indptr[v]:indptr[v + 1]]``, reached by the edges
    ``eid[...]`` (so one weight vector serves both directions), in the order of edge ids:
    a counting sort, the same order as a stable sort of the directed edge list.
    """
    m = ea.shape[0]
    indptr = np.zeros(n + 1, dtype=np.int64)
    for e in range(m):
        indptr[ea[e] + 1] += 1
        indptr[eb[e] + 1] += 1
    for v in range(n):
        indptr[v + 1] += indptr[v]
    fill = indptr[:-1].copy()
    nbr = np.empty(2 * m, dtype=np.int32)
    eid = np.empty(2 * m, dtype=np.int32)
    # First every edge from its ea end, then from its eb end: the order a stable argsort
    # of concatenate((ea, eb)) gives.
    for e in range(m):
        a = ea[e]
        nbr[fill[a]] = eb[e]
        eid[fill[a]] = e
        fill[a] += 1
    for e in range(m):
        b = eb[e]
        nbr[fill[b]] = ea[e]
        eid[fill[b]] = e
        fill[b] += 1
    return indptr, nbr, eid
