"""PRM* on the cost map: roadmap grown by OMPL, queried and re-weighted here.

Registered as ``ompl_prmstar``.

Why the roadmap is geometric
----------------------------
OMPL's ``PRMstar.solve`` deadlocks when any callback is written in Python (its second
thread needs the GIL the calling thread holds), so OMPL only *grows* the roadmap
(``growRoadmap``) and the query is our own A* over the extracted graph. The roadmap is
grown over the map's rectangle with OMPL's C++ all-valid checker: it depends on the
geometry only (bounds, seed, size), never on costs or validity. The map enters through
the edge weights, the exact line integral of the cost along each edge, infinite through
a blocked cell. So when a scout reveals cells between two calls, nothing is rebuilt: the
edges whose cells changed are re-weighted (a sparse block -> edge incidence, built once,
finds them), whether the cells became more or less expensive, blocked or free. A roadmap
grown only in free space could not follow cells that become free.

Reuse is exact: the weights after an incremental update equal the weights computed from
scratch, so a plan on a map depends only on the map and the roadmap, not on the history
of calls.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import numba
import numpy as np
from scipy.spatial import cKDTree

from scoutplan.followers import Capabilities
from scoutplan.maps import _BORDER_EPS, GridMap

from .ompl_base import OMPLFollower
from .ompl_kernels import edge_costs, point_costs, segment_cost
from .ompl_options import OMPLOptions, check_bool, check_int, ompl_seed
from .ompl_problem import make_map_problem, ompl_modules

__all__ = ["OMPLPRMStar", "PRMStarOptions", "Roadmap"]

# PRM*'s neighbour constant in 2D: k = ceil(K_PRM * ln n) (OMPL's KStarStrategy).
K_PRM = math.e + math.e / 2.0

# Side, in cells, of the blocks of the block -> edge incidence. Coarser blocks mean fewer
# incidence entries (memory ~ edges * mean edge length / block) but more edges
# re-weighted per changed cell.
_BLOCK = 8

# Above this fraction of edges to re-weight, recompute all of them (no gather).
_FULL_REWEIGHT_FRACTION = 0.5

# Wall-time model of everything after OMPL's growth, used to stop growing in time:
# copying the roadmap out of OMPL (PlannerData: superlinear, ~kappa * E^1.5) and the
# per-edge work here (extraction, transfer, weights, incidence: ~lam * E). Measured on
# the development machine (2 cores): 1.6 M edges copy in ~5.2 s. Constant on purpose:
# refitting it after each build made a time-limited roadmap depend on the builds that
# came before it in the process (issue 11).
_KAPPA0 = 3.0e-9
# Safety factor on the predicted post-growth time: the copy is memory-bound and slows
# down more than growth when other processes share the machine.
_MODEL_MARGIN = 1.25
_COST_MODEL: Mapping[str, float] = MappingProxyType({"kappa": _KAPPA0, "lam": 1.5e-6})


@dataclass(frozen=True)
class PRMStarOptions(OMPLOptions):
    """Options of :class:`OMPLPRMStar`.

    Inherits ``seed``, ``simplify``, ``guard`` and ``guard_timeout`` from
    :class:`~scoutplan.planners.ompl_options.OMPLOptions`, with these meanings for the budgets:

    Attributes
    ----------
    time_limit : float or None
        Seconds to build a roadmap: OMPL grows it until the elapsed time plus the
        predicted time to copy it out of OMPL and weight it reaches ``time_limit``.
        Only calls that build a roadmap spend it; calls that reuse one do not.
    iterations : int or None
        Milestones of a new roadmap (a deterministic budget).
    reuse : bool
        Keep the roadmap between calls on maps of the same geometry (shape, resolution,
        origin) and re-weight only the edges whose cells changed. Default True. False
        builds a new roadmap for every call.
    max_milestones : int
        Hard cap on the roadmap size (memory; OMPL's PlannerData copy is superlinear).
        Default 60000.
    connect_k : int or None
        Roadmap neighbours tried when connecting the start and the goal; at least this
        many are tried and every one with a finite-cost straight motion is kept. None:
        PRM*'s own ``ceil((e + e/2) ln n)``.
    weight_cache : int
        Weight vectors kept for the most recent maps (>= 1). A new map is diffed against
        the closest one, so alternating between, e.g., a scout's feasible and optimistic
        maps stays incremental. Default 3.
    """

    reuse: bool = True
    max_milestones: int = 60_000
    connect_k: int | None = None
    weight_cache: int = 3

    def __post_init__(self) -> None:
        super().__post_init__()
        check_bool("reuse", self.reuse)
        check_int("max_milestones", self.max_milestones, low=2, none_ok=False)
        check_int("connect_k", self.connect_k, low=1, none_ok=True)
        check_int("weight_cache", self.weight_cache, low=1, none_ok=False)


# ======================================================================================
# Kernels
# ======================================================================================
@numba.njit(cache=True)
def _segment_blocks(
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
    """:func:`_segment_blocks` of the roadmap edge between milestones ``a`` and ``b``
    (``uv`` in cells), written to ``out[0:]``; with ``out`` empty it only counts."""
    return _segment_blocks(uv[a, 0] / block, uv[a, 1] / block, uv[b, 0] / block,
                           uv[b, 1] / block, nbw, nbh, out, 0)


@numba.njit(cache=True)
def _block_incidence(
    uv: np.ndarray, ea: np.ndarray, eb: np.ndarray, block: float, nbw: int, nbh: int
) -> tuple[np.ndarray, np.ndarray]:
    """CSR ``(ptr, edges)``: for block ``q``, the edges ``edges[ptr[q]:ptr[q+1]]``."""
    m = ea.shape[0]
    empty = np.empty(0, dtype=np.int64)
    scratch = np.empty(4096, dtype=np.int64)
    counts = np.zeros(nbw * nbh + 1, dtype=np.int64)
    for e in range(m):
        a = ea[e]
        b = eb[e]
        n = _edge_blocks(uv, a, b, block, nbw, nbh, empty)
        if n > scratch.shape[0]:
            scratch = np.empty(2 * n, dtype=np.int64)
        _edge_blocks(uv, a, b, block, nbw, nbh, scratch)
        for q in range(n):
            counts[scratch[q] + 1] += 1
    ptr = np.cumsum(counts)
    pos = ptr[:-1].copy()
    edges = np.empty(ptr[-1], dtype=np.int32)
    for e in range(m):
        a = ea[e]
        b = eb[e]
        n = _edge_blocks(uv, a, b, block, nbw, nbh, scratch)
        for q in range(n):
            blk = scratch[q]
            edges[pos[blk]] = e
            pos[blk] += 1
    return ptr, edges


@numba.njit(cache=True)
def _edges_of_blocks(ptr: np.ndarray, edges: np.ndarray, blocks: np.ndarray, m: int) -> np.ndarray:
    mark = np.zeros(m, dtype=np.bool_)
    for q in range(blocks.shape[0]):
        b = blocks[q]
        for k in range(ptr[b], ptr[b + 1]):
            mark[edges[k]] = True
    return np.flatnonzero(mark)


@numba.njit(cache=True)
def _heap_push(
    hk: np.ndarray, hv: np.ndarray, size: int, key: float, v: int
) -> tuple[np.ndarray, np.ndarray, int]:
    if size == hk.shape[0]:
        hk2 = np.empty(2 * size)
        hv2 = np.empty(2 * size, dtype=np.int64)
        hk2[:size] = hk
        hv2[:size] = hv
        hk, hv = hk2, hv2
    i = size
    while i > 0:
        p = (i - 1) >> 1
        if hk[p] <= key:
            break
        hk[i] = hk[p]
        hv[i] = hv[p]
        i = p
    hk[i] = key
    hv[i] = v
    return hk, hv, size + 1


@numba.njit(cache=True)
def _heap_pop(hk: np.ndarray, hv: np.ndarray, size: int) -> tuple[float, int, int]:
    key = hk[0]
    v = hv[0]
    size -= 1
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
        i = cm
    if size > 0:
        hk[i] = lk
        hv[i] = lv
    return key, v, size


@numba.njit(cache=True)
def _roadmap_astar(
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
) -> tuple[float, np.ndarray, int]:
    """A* from a virtual start (joined to ``s_nb`` at ``s_w``) to a virtual goal.

    ``g_w[v]`` is the cost of the goal connection at vertex ``v`` (inf if none) and
    ``direct`` that of the straight start -> goal motion. The heuristic
    ``hscale * |v - goal|`` with ``hscale = c_min`` is consistent (every weight is at
    least ``c_min`` times its length, and so is every goal connection), so a vertex is
    final when popped and the search stops once the smallest key reaches the best
    complete path found. Returns ``(cost, vertices from the start side to the goal
    side, expansions)``.
    """
    n = indptr.shape[0] - 1
    g = np.full(n, np.inf)
    par = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    hk = np.empty(max(64, 4 * s_nb.shape[0]))
    hv = np.empty(hk.shape[0], dtype=np.int64)
    size = 0
    best = direct
    best_v = -1
    expansions = 0
    for q in range(s_nb.shape[0]):
        v = s_nb[q]
        if s_w[q] < g[v]:
            g[v] = s_w[q]
            par[v] = -2
            key = g[v] + hscale * math.hypot(xy[v, 0] - gx, xy[v, 1] - gy)
            hk, hv, size = _heap_push(hk, hv, size, key, v)
    while size > 0:
        f, u, size = _heap_pop(hk, hv, size)
        if f >= best:
            break
        if closed[u]:
            continue
        closed[u] = True
        expansions += 1
        gu = g[u]
        if gu + g_w[u] < best:
            best = gu + g_w[u]
            best_v = u
        for q in range(indptr[u], indptr[u + 1]):
            v = nbr[q]
            if closed[v]:
                continue
            we = w[eid[q]]
            if we == np.inf:
                continue
            nd = gu + we
            if nd < g[v]:
                g[v] = nd
                par[v] = u
                key = nd + hscale * math.hypot(xy[v, 0] - gx, xy[v, 1] - gy)
                hk, hv, size = _heap_push(hk, hv, size, key, v)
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


# ======================================================================================
# The roadmap
# ======================================================================================
@dataclass
class Roadmap:
    """A PRM* roadmap over a map's rectangle, with cached weights for recent maps.

    Attributes
    ----------
    xy : numpy.ndarray, shape (n, 2)
        Milestones, world ``(x, y)``, in OMPL's order (insertion order, up to the first
        three).
    ea, eb : numpy.ndarray of int32, shape (m,)
        Undirected edges ``ea[e] < eb[e]``.
    geometry : tuple
        ``(shape, resolution, origin)`` of the maps it serves.
    build : dict
        How it was built (seed, sizes, seconds per stage).
    """

    xy: np.ndarray
    ea: np.ndarray
    eb: np.ndarray
    geometry: tuple[Any, ...]
    build: dict[str, Any]
    uv: np.ndarray = field(init=False, repr=False)
    indptr: np.ndarray = field(init=False, repr=False)
    nbr: np.ndarray = field(init=False, repr=False)
    eid: np.ndarray = field(init=False, repr=False)
    inc_ptr: np.ndarray = field(init=False, repr=False)
    inc_edges: np.ndarray = field(init=False, repr=False)
    tree: Any = field(init=False, repr=False)
    snapshots: list[tuple[np.ndarray, np.ndarray]] = field(init=False, repr=False)
    nbw: int = field(init=False, repr=False)
    nbh: int = field(init=False, repr=False)

    def __post_init__(self) -> None:
        (h, w), r, (ox, oy) = self.geometry
        self.uv = np.column_stack(((self.xy[:, 0] - ox) / r, (self.xy[:, 1] - oy) / r))
        n = self.xy.shape[0]
        m = self.ea.shape[0]
        # Symmetric CSR adjacency holding edge ids, so one weight vector serves both ways.
        src = np.concatenate((self.ea, self.eb))
        dst = np.concatenate((self.eb, self.ea))
        ids = np.concatenate((np.arange(m, dtype=np.int32), np.arange(m, dtype=np.int32)))
        order = np.argsort(src, kind="stable")
        self.nbr = dst[order].astype(np.int32)
        self.eid = ids[order]
        self.indptr = np.concatenate(([0], np.cumsum(np.bincount(src, minlength=n))))
        self.nbw = -(-w // _BLOCK)
        self.nbh = -(-h // _BLOCK)
        self.inc_ptr, self.inc_edges = _block_incidence(
            self.uv, self.ea, self.eb, float(_BLOCK), self.nbw, self.nbh
        )
        self.tree = cKDTree(self.xy)
        self.snapshots = []

    @property
    def n(self) -> int:
        """Number of milestones."""
        return int(self.xy.shape[0])

    @property
    def m(self) -> int:
        """Number of undirected edges."""
        return int(self.ea.shape[0])

    def full_weights(self, grid: GridMap) -> np.ndarray:
        """Every edge's cost on ``grid`` (cost * m; inf through blocked cells)."""
        w = np.empty(self.m)
        edge_costs(
            grid.cost, self.uv, self.ea, self.eb, np.arange(self.m), _BORDER_EPS, grid.resolution, w
        )
        return w

    def weights(self, grid: GridMap, keep: int) -> tuple[np.ndarray, dict[str, Any]]:
        """Edge weights on ``grid``, updated from the closest cached map.

        Returns the weights and ``{"changed_cells", "reweighted_edges", "weights_time"}``.
        """
        t0 = time.perf_counter()
        cost = grid.cost
        best_k, best_diff = -1, None
        for k, (c, _) in enumerate(self.snapshots):
            if c is cost:
                best_k, best_diff = k, np.empty(0, dtype=np.int64)
                break
            diff = np.flatnonzero(c.ravel() != cost.ravel())
            if best_diff is None or diff.size < best_diff.size:
                best_k, best_diff = k, diff
        if best_diff is None:
            w = self.full_weights(grid)
            changed, redone = int(cost.size), self.m
        else:
            base = self.snapshots.pop(best_k)
            self.snapshots.append(base)  # most recently used last
            changed = int(best_diff.size)
            if changed == 0:
                return base[1], {
                    "changed_cells": 0,
                    "reweighted_edges": 0,
                    "weights_time": time.perf_counter() - t0,
                }
            wcells = grid.shape[1]
            ci, cj = np.divmod(best_diff, wcells)
            blocks = np.unique((ci // _BLOCK) * self.nbw + cj // _BLOCK)
            idx = _edges_of_blocks(self.inc_ptr, self.inc_edges, blocks, self.m)
            if idx.size > _FULL_REWEIGHT_FRACTION * self.m:
                w = self.full_weights(grid)
                redone = self.m
            else:
                w = base[1].copy()
                edge_costs(cost, self.uv, self.ea, self.eb, idx, _BORDER_EPS, grid.resolution, w)
                redone = int(idx.size)
        self.snapshots.append((cost, w))
        del self.snapshots[:-keep]
        return w, {
            "changed_cells": changed,
            "reweighted_edges": redone,
            "weights_time": time.perf_counter() - t0,
        }

    def connect(
        self, grid: GridMap, p: tuple[float, float], k: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Milestones joined to ``p`` by a finite-cost straight motion, and those costs.

        Tries the ``4 k`` nearest milestones; if none of them can be joined, tries more
        (x4 each time, up to 4096 or all).
        """
        r = grid.resolution
        ox, oy = grid.origin
        u, v = (p[0] - ox) / r, (p[1] - oy) / r
        kq = min(4 * k, self.n)
        while True:
            _, nb = self.tree.query(p, k=kq)
            nb = np.atleast_1d(nb).astype(np.int64)
            c = point_costs(grid.cost, u, v, self.uv, nb, _BORDER_EPS) * r
            ok = np.isfinite(c)
            if ok.any() or kq >= min(self.n, 4096):
                return nb[ok], c[ok]
            kq = min(4 * kq, self.n, 4096)

    def query(
        self,
        grid: GridMap,
        w: np.ndarray,
        start: tuple[float, float],
        goal: tuple[float, float],
        k: int,
    ) -> tuple[np.ndarray | None, dict[str, Any]]:
        """Cheapest path start -> roadmap -> goal under weights ``w`` (world polyline)."""
        r = grid.resolution
        ox, oy = grid.origin
        s_nb, s_w = self.connect(grid, start, k)
        g_nb, g_wc = self.connect(grid, goal, k)
        g_w = np.full(self.n, np.inf)
        np.minimum.at(g_w, g_nb, g_wc)
        direct = r * segment_cost(
            grid.cost,
            (start[0] - ox) / r,
            (start[1] - oy) / r,
            (goal[0] - ox) / r,
            (goal[1] - oy) / r,
            _BORDER_EPS,
        )
        cost, verts, expansions = _roadmap_astar(
            self.indptr,
            self.nbr,
            self.eid,
            w,
            self.xy,
            s_nb,
            s_w,
            g_w,
            float(goal[0]),
            float(goal[1]),
            grid.c_min,
            direct,
        )
        info = {
            "graph_cost": float(cost),
            "expansions": int(expansions),
            "start_links": int(s_nb.size),
            "goal_links": int(g_nb.size),
        }
        if not math.isfinite(cost):
            return None, info
        path = np.vstack(
            (np.asarray(start, float)[None], self.xy[verts], np.asarray(goal, float)[None])
        )
        return path, info


# ======================================================================================
# The follower
# ======================================================================================
class OMPLPRMStar(OMPLFollower):
    """PRM* (Karaman & Frazzoli 2011) with OMPL's roadmap (Sucan, Moll & Kavraki 2012).

    OMPL's PRMstar grows a roadmap over the map's rectangle (uniform samples, each joined
    to its ``ceil((e + e/2) ln n)`` nearest predecessors) in a guarded worker process;
    the roadmap is copied out once, its edges are weighted by the exact line integral of
    the cost (:func:`scoutplan.path_cost` on each edge, infinite through blocked cells),
    and queries run A* over it, with the start and goal joined to their nearest
    milestones by finite-cost straight motions. Between calls on maps of the same
    geometry the roadmap is kept and only the edges over changed cells are re-weighted
    (see the module docstring). Asymptotically optimal, not complete.

    Parameters
    ----------
    **options
        See :class:`PRMStarOptions`.

    Notes
    -----
    ``info`` holds ``seed`` (of the roadmap), ``roadmap_reused``, ``milestones``,
    ``edges``, ``build`` (per-stage seconds of the build, when this call built it),
    ``changed_cells``, ``reweighted_edges``, ``weights_time``, ``query_time``,
    ``graph_cost`` (the roadmap path's cost, before shortcutting) and ``expansions``.

    An instance holds its roadmap cache and is not thread-safe: use one per thread
    (OMPL stages are serialised per process anyway, see
    :func:`~scoutplan.planners.ompl_guard.run_guarded`).
    """

    name = "ompl_prmstar"
    capabilities = Capabilities(
        optimal=False, complete=False, deterministic=False, anytime=True, reuses_work=True
    )
    options_class = PRMStarOptions

    def __init__(self, **options: Any) -> None:
        self.options: PRMStarOptions = PRMStarOptions(**options)
        self._roadmap: Roadmap | None = None

    # -- roadmap ----------------------------------------------------------------------
    @property
    def roadmap(self) -> Roadmap | None:
        """The cached roadmap (None before the first call or after :meth:`clear`)."""
        return self._roadmap

    def clear(self) -> None:
        """Forget the cached roadmap; the next call builds a new one."""
        self._roadmap = None

    def build_roadmap(self, grid: GridMap, seed: int | None = None) -> Roadmap | dict[str, Any]:
        """Grow a roadmap for ``grid``'s geometry with OMPL (guarded).

        Returns the :class:`Roadmap`, or the NOT_FOUND info dict if the OMPL stage timed
        out or crashed. Does not touch the cache.
        """
        seed = self._call_seed() if seed is None else seed
        o = self.options
        payload = {
            "shape": grid.shape,
            "resolution": grid.resolution,
            "origin": grid.origin,
            "seed": seed,
            "seed_in_worker": o.guard == "subprocess",
            "time_limit": o.time_limit,
            "iterations": o.iterations,
            "max_milestones": o.max_milestones,
            "model": dict(_COST_MODEL),
        }
        t0 = time.perf_counter()
        outcome = self._guarded("scoutplan.planners.ompl_prmstar:roadmap_job", payload)
        if not outcome.ok:
            return {**self._failure(outcome)[1], "seed": seed}
        res = outcome.value
        t1 = time.perf_counter()
        geometry = (grid.shape, grid.resolution, grid.origin)
        build = {
            "seed": seed,
            "grow_time": res["grow_time"],
            "copy_time": res["copy_time"],
            "worker_time": outcome.seconds,
            "trace": res["trace"],
        }
        rm = Roadmap(res["xy"], res["ea"], res["eb"], geometry, build)
        t2 = time.perf_counter()
        build["index_time"] = t2 - t1
        build["build_time"] = t2 - t0
        return rm

    def _roadmap_for(self, grid: GridMap) -> tuple[Roadmap | None, dict[str, Any]]:
        geometry = (grid.shape, grid.resolution, grid.origin)
        rm = self._roadmap
        if self.options.reuse and rm is not None and rm.geometry == geometry:
            return rm, {"roadmap_reused": True}
        built = self.build_roadmap(grid)
        if not isinstance(built, Roadmap):
            return None, built
        if self.options.reuse:
            self._roadmap = built
        info = {k: v for k, v in built.build.items() if k not in ("seed", "trace")}
        return built, {"roadmap_reused": False, "build": info}

    # -- planning ---------------------------------------------------------------------
    def _plan(
        self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float]
    ) -> tuple[np.ndarray | None, Mapping[str, Any]]:
        rm, info = self._roadmap_for(grid)
        if rm is None:
            return None, info
        info.update(seed=rm.build["seed"], milestones=rm.n, edges=rm.m)
        w, winfo = rm.weights(grid, self.options.weight_cache)
        info.update(winfo)
        k = self.options.connect_k or max(1, math.ceil(K_PRM * math.log(max(rm.n, 2))))
        t0 = time.perf_counter()
        path, qinfo = rm.query(grid, w, start, goal, k)
        info.update(qinfo, query_time=time.perf_counter() - t0)
        if path is None:
            info["reason"] = (
                f"start and goal are not connected through the roadmap's {rm.n} "
                "milestones on this map"
            )
            return None, info
        return self._finish_path(grid, path), info


def roadmap_job(p: dict[str, Any]) -> dict[str, Any]:
    """The OMPL stage of :class:`OMPLPRMStar`: grow and copy out a roadmap (worker)."""
    ob, og, ou = ompl_modules()
    if p["seed_in_worker"]:
        ou.RNG.setSeed(ompl_seed(p["seed"]))
    h, w = p["shape"]
    prob = make_map_problem(
        np.ones((h, w)),
        np.ones((h, w), dtype=bool),
        p["resolution"],
        p["origin"],
        None,
        None,
        map_validity=False,
    )
    pdef = ob.ProblemDefinition(prob.si)
    planner = og.PRMstar(prob.si)
    planner.setProblemDefinition(pdef)
    planner.setup()
    limit = p["time_limit"] if p["time_limit"] is not None else math.inf
    cap = min(p["iterations"] or p["max_milestones"], p["max_milestones"])
    kappa, lam = p["model"]["kappa"], p["model"]["lam"]
    trace: list[list[float]] = []
    t0 = time.perf_counter()
    next_sample = [t0]

    def done() -> bool:
        n = planner.milestoneCount()
        if n >= cap:
            return True
        now = time.perf_counter()
        if now >= next_sample[0]:
            next_sample[0] = now + 0.01
            trace.append([now - t0, n])
        # planner.edgeCount() is O(edges) in this build (std::list::size of the old C++
        # ABI), so estimate it: sum of ceil(K ln i) over milestones, +-1%.
        e = max(n * (K_PRM * (math.log(n) - 1.0) + 0.5), 0.0) if n > 1 else 0.0
        return now - t0 + _MODEL_MARGIN * (kappa * e**1.5 + lam * e) >= limit

    planner.growRoadmapPtc(ob.PlannerTerminationCondition(done))
    t1 = time.perf_counter()
    trace.append([t1 - t0, planner.milestoneCount()])
    pd = ob.PlannerData(prob.si)
    planner.getPlannerData(pd)
    nv = pd.numVertices()
    xy = np.empty((nv, 2))
    deg = np.empty(nv, dtype=np.int64)
    nbrs: list[int] = []
    for i in range(nv):
        s = pd.getVertex(i).getState()
        xy[i, 0] = s[0]
        xy[i, 1] = s[1]
        e = pd.getEdges(i)
        deg[i] = len(e)
        nbrs.extend(e)
    src = np.repeat(np.arange(nv, dtype=np.int32), deg)
    dst = np.asarray(nbrs, dtype=np.int32)
    keep = src < dst
    return {
        "xy": xy,
        "ea": np.ascontiguousarray(src[keep]),
        "eb": np.ascontiguousarray(dst[keep]),
        "grow_time": t1 - t0,
        "copy_time": time.perf_counter() - t1,
        "trace": trace,
    }


def native_solve_job(p: dict[str, Any]) -> str:
    """OMPL's own ``PRMstar.solve`` with the map's Python callbacks (worker; diagnostic).

    Not used for planning: with Python callbacks this call deadlocks in OMPL 2.0.1's
    bindings (PRM's growing thread waits for the GIL the solving thread holds). Kept so
    that the guard's tests and the benchmark can show that the deadlock is contained.
    """
    _, og, _ = ompl_modules()
    prob = make_map_problem(
        p["cost"], p["traversable"], p["resolution"], p["origin"], p["start"], p["goal"]
    )
    planner = og.PRMstar(prob.si)
    planner.setProblemDefinition(prob.pdef)
    planner.setup()
    return str(planner.solve(float(p["time_limit"])))
