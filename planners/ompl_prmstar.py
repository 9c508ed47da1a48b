"""PRM* on the cost map: roadmap grown by OMPL, queried and re-weighted here.

Registered as ``ompl_prmstar``.

Why the roadmap is geometric
----------------------------
OMPL's ``PRMstar.solve`` deadlocks when any callback is written in Python (its second
thread needs the GIL the calling thread holds), so OMPL only *grows* the roadmap
(``growRoadmap``) and the query is our own A* over the extracted graph. The roadmap is
grown over the map's rectangle with OMPL's C++ all-valid checker: it depends on the
geometry only (bounds, seed, size), never on costs or validity. With every motion valid,
PRMstar's edges follow from its milestones (each joined to its ``ceil((e + e/2) ln n)``
nearest predecessors), so only the milestones are copied out of OMPL and the edges are
derived here (:func:`~scoutplan.planners.roadmap_kernels.prmstar_edges`; a test checks
them against OMPL's own PRMstar graph). The map enters through the edge weights, the
exact line integral of the cost along each edge, infinite through a blocked cell. So
when a scout reveals cells between two calls, nothing is rebuilt: the edges whose cells
changed are re-weighted (a sparse block -> edge incidence, built once, finds them),
whether the cells became more or less expensive, blocked or free. A roadmap grown only
in free space could not follow cells that become free.

Reuse is exact: the weights after an incremental update equal the weights computed from
scratch, so a plan on a map depends only on the map and the roadmap, not on the history
of calls.

Speed inside a scouting episode
-------------------------------
* one build per episode: a roadmap built under an iteration budget is a function of the
  geometry, seed and budget, and the last one is shared with the next instance that
  would build the same (an episode's known-map reference and its follower);
* edges over blocks of one cost (a scout's unknown ground) are weighted by length
  alone (:func:`~scoutplan.planners.roadmap_kernels.edge_weights`);
* lazy weights: the edges over changed cells are only marked, and a search weighs an
  edge when it first reaches it (the weight is the same function of the map either
  way), so edges far from the searched region are never integrated;
* :meth:`OMPLPRMStar.hint_lower_bound`: the scout's lower-bound map becomes an exact
  cost-to-goal field (one Dijkstra over the roadmap), the A* heuristic of every later
  query whose map bounds it from above. The answers are those of the plain A*; only
  the expansions drop (from most of the roadmap to a few hundred or thousand).
"""

from __future__ import annotations

import copy
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np
from scipy.spatial import cKDTree

from scoutplan.followers import Capabilities
from scoutplan.maps import _BORDER_EPS, GridMap

from .ompl_base import OMPLFollower
from .ompl_kernels import point_costs, segment_cost, shortcut_path
from .ompl_options import OMPLOptions, check_bool, check_int, ompl_seed
from .ompl_problem import make_map_problem, ompl_modules
from .roadmap_kernels import (
    K_PRM,
    block_incidence,
    cost_to_goal,
    csr_adjacency,
    edge_weights,
    edges_of_blocks,
    prmstar_edges,
    roadmap_astar,
    uniform_blocks,
)

__all__ = ["OMPLPRMStar", "PRMStarOptions", "Roadmap"]

# Side, in cells, of the blocks of the block -> edge incidence. Coarser blocks mean fewer
# incidence entries (memory ~ edges * mean edge length / block) but more edges
# re-weighted per changed cell.
_BLOCK = 8

# A cost-to-goal field whose last search expanded more than this fraction of the
# milestones is replaced by the next hinted map. A new field costs one Dijkstra over the
# whole roadmap and serves the few queries until the next hint (two per flight segment
# with a sampling follower), so it pays only once the old one's searches near a full one.
_LOOSE_FIELD = 0.3

# Longest shortcut jump of the returned path, in points 2 cells apart (shortcut_path's
# default is 32). On map_112's known-map path 16 takes 55 % of the time of 32 for a cost
# 0.02 % higher (0.9622 vs 0.9620 of the exact optimum); in an episode the shortcut was
# the dearest part of a call once the search had a cost-to-goal field.
_SHORTCUT_WINDOW = 16

# Above this fraction of edges to re-weight, recompute all of them (no gather).
_FULL_REWEIGHT_FRACTION = 0.5

# Wall-time model of everything after OMPL's growth, used to stop growing in time: the
# per-edge work here (deriving the edges, adjacency, incidence, k-d tree, one full set of
# weights), ~per_edge * E. Measured on the development machine (2 cores, loaded):
# 574k edges in ~2.2 s. Constant on purpose: refitting it after each build made a
# time-limited roadmap depend on the builds that came before it in the process (issue 11).
# Safety factor on the predicted post-growth time: the per-edge work is memory-bound and
# slows down more than growth when other processes share the machine.
_MODEL_MARGIN = 1.25
_COST_MODEL: Mapping[str, float] = MappingProxyType({"per_edge": 3.8e-6})


def _prmstar_edge_count(n: int) -> float:
    """PRM*'s edge count for ``n`` milestones, sum of ceil(K ln i), to about 1 %."""
    return max(n * (K_PRM * (math.log(n) - 1.0) + 0.5), 0.0) if n > 1 else 0.0


@dataclass(frozen=True)
class PRMStarOptions(OMPLOptions):
    """Options of :class:`OMPLPRMStar`.

    Inherits ``seed``, ``simplify``, ``guard`` and ``guard_timeout`` from
    :class:`~scoutplan.planners.ompl_options.OMPLOptions`, with these meanings for the budgets:

    Attributes
    ----------
    time_limit : float or None
        Opt-in: seconds to build a roadmap: OMPL grows it until the elapsed time plus
        the predicted time to join, index and weight it reaches ``time_limit``.
        Only calls that build a roadmap spend it; calls that reuse one do not. How big
        the roadmap gets then depends on the machine's speed and load (``reproducible``
        is False). Default None.
    iterations : int or None
        Milestones of a new roadmap (a deterministic budget). Default 16000
        (:attr:`default_iterations`) when neither budget is given: one roadmap per
        episode, the budget of the follower study.
    reuse : bool
        Keep the roadmap between calls on maps of the same geometry (shape, resolution,
        origin) and re-weight only the edges whose cells changed; with an iteration
        budget, also take the roadmap another instance just built with the same seed
        and budget (it is the same roadmap). Default True. False builds a new roadmap
        for every call.
    max_milestones : int
        Hard cap on the roadmap size (memory: about 40 edges per milestone).
        Default 60000.
    connect_k : int or None
        Roadmap neighbours tried when connecting the start and the goal; at least this
        many are tried and every one with a finite-cost straight motion is kept. None:
        PRM*'s own ``ceil((e + e/2) ln n)``.
    weight_cache : int
        Weight vectors kept for recent maps (>= 1). A new map is diffed against the
        closest one, so alternating between, e.g., a scout's feasible and optimistic
        maps stays incremental; when the cache is full the new map takes the closest
        one's place. Default 3.
    """

    default_iterations: ClassVar[int] = 16_000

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
# The roadmap
# ======================================================================================
@dataclass
class Roadmap:
    """A PRM* roadmap over a map's rectangle, with cached weights for recent maps.

    Attributes
    ----------
    xy : numpy.ndarray, shape (n, 2)
        Milestones, world ``(x, y)``, in OMPL's insertion order.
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
    edge_ptr: np.ndarray = field(init=False, repr=False)
    edge_blocks: np.ndarray = field(init=False, repr=False)
    tree: Any = field(init=False, repr=False)
    # (cost array, weights, uniform blocks) of recent maps, most recently used last.
    snapshots: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = field(init=False, repr=False)
    nbw: int = field(init=False, repr=False)
    nbh: int = field(init=False, repr=False)

    def __post_init__(self) -> None:
        (h, w), r, (ox, oy) = self.geometry
        self.uv = np.column_stack(((self.xy[:, 0] - ox) / r, (self.xy[:, 1] - oy) / r))
        n = self.xy.shape[0]
        # Symmetric CSR adjacency holding edge ids, so one weight vector serves both ways.
        self.indptr, self.nbr, self.eid = csr_adjacency(n, self.ea, self.eb)
        self.nbw = -(-w // _BLOCK)
        self.nbh = -(-h // _BLOCK)
        self.inc_ptr, self.inc_edges, self.edge_ptr, self.edge_blocks = block_incidence(
            self.uv, self.ea, self.eb, float(_BLOCK), self.nbw, self.nbh
        )
        self.tree = cKDTree(self.xy)
        self.snapshots = []

    def serves(self, grid: GridMap) -> bool:
        """Whether ``grid`` has this roadmap's geometry."""
        return self.geometry == (grid.shape, grid.resolution, grid.origin)

    def share(self) -> Roadmap:
        """The same graph (arrays shared, read-only use) with an empty weight cache."""
        twin = copy.copy(self)
        twin.snapshots = []
        return twin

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
        self._weigh(grid, np.arange(self.m), w, uniform_blocks(grid.cost, _BLOCK))
        return w

    def _weigh(self, grid: GridMap, idx: np.ndarray, out: np.ndarray,
               uniform: np.ndarray) -> None:
        edge_weights(grid.cost, self.uv, self.ea, self.eb, idx, self.edge_ptr,
                     self.edge_blocks, uniform, _BORDER_EPS, grid.resolution, out)

    def weights(self, grid: GridMap, keep: int) -> tuple[np.ndarray, dict[str, Any]]:
        """Edge weights on ``grid``, updated from the closest cached map.

        Returns the weights and ``{"changed_cells", "reweighted_edges", "weights_time"}``.
        """
        w, _, info = self.lazy_weights(grid, keep, lazy=False)
        return w, info

    def lazy_weights(self, grid: GridMap, keep: int, lazy: bool = True
                     ) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
        """Edge weights on ``grid`` from the closest cached map, NaN where not computed.

        With ``lazy`` the edges over changed cells are only marked NaN, for the searches
        to weigh when they first reach them (:func:`roadmap_astar`); the searches store
        what they compute in the returned vector, which the cache holds for the next
        map. Returns ``(weights, uniform blocks of grid, info)``; ``info["reweighted_edges"]``
        counts the edges marked or weighed.
        """
        t0 = time.perf_counter()
        cost = grid.cost
        best_k, best_diff = -1, None
        for k, snap in enumerate(self.snapshots):
            if snap[0] is cost:
                best_k, best_diff = k, np.empty(0, dtype=np.int64)
                break
            diff = np.flatnonzero(snap[0].ravel() != cost.ravel())
            if best_diff is None or diff.size < best_diff.size:
                best_k, best_diff = k, diff
        if best_diff is not None and best_diff.size == 0:
            self.snapshots.append(self.snapshots.pop(best_k))  # most recently used last
            _, w, uniform = self.snapshots[-1]
            if not lazy:
                self._weigh(grid, np.flatnonzero(np.isnan(w)), w, uniform)
            return w, uniform, {"changed_cells": 0, "reweighted_edges": 0,
                                "weights_time": time.perf_counter() - t0}
        uniform = uniform_blocks(cost, _BLOCK)
        if best_diff is None:
            changed = int(cost.size)
            idx = np.arange(self.m)
            w = np.full(self.m, np.nan)
        else:
            changed = int(best_diff.size)
            ci, cj = np.divmod(best_diff, grid.shape[1])
            blocks = np.unique((ci // _BLOCK) * self.nbw + cj // _BLOCK)
            idx = edges_of_blocks(self.inc_ptr, self.inc_edges, blocks, self.m)
            # Copied, not updated in place: a caller may still hold the old vector.
            w = self.snapshots[best_k][1].copy()
            if len(self.snapshots) >= keep:
                # The cache is full: the new map takes its closest map's place (a scout's
                # maps of one kind follow each other). Evicting the oldest instead would
                # drop a map of another kind.
                del self.snapshots[best_k]
        if lazy:
            w[idx] = np.nan
        else:
            if idx.size > _FULL_REWEIGHT_FRACTION * self.m:
                idx = np.arange(self.m)
            else:  # and what the base itself had left to compute
                idx = np.union1d(idx, np.flatnonzero(np.isnan(w)))
            self._weigh(grid, idx, w, uniform)
        self.snapshots.append((cost, w, uniform))
        del self.snapshots[:-keep]
        return w, uniform, {
            "changed_cells": changed,
            "reweighted_edges": int(idx.size),
            "weights_time": time.perf_counter() - t0,
        }

    def _lazy_args(self, grid: GridMap, uniform: np.ndarray | None) -> tuple[Any, ...]:
        """The trailing arguments the searches need to weigh NaN edges on ``grid``."""
        if uniform is None:
            uniform = uniform_blocks(grid.cost, _BLOCK)
        return (grid.cost, uniform, self.uv, self.ea, self.eb, self.edge_ptr,
                self.edge_blocks, _BORDER_EPS, grid.resolution)

    def connect(
        self, grid: GridMap, p: tuple[float, float], k: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Milestones joined to ``p`` by a finite-cost straight motion, and those costs.

        Tries the ``4 k`` nearest milestones; if none of them can be joined, tries more
        (x4 each time, up to 4096 or all).
        """
        nb, c, _ = self._connect(grid, p, k)
        return nb, c

    def _connect(
        self, grid: GridMap, p: tuple[float, float], k: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`connect`, and every candidate tried (joinable or not)."""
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
                return nb[ok], c[ok], nb
            kq = min(4 * kq, self.n, 4096)

    def cost_to_goal(self, grid: GridMap, w: np.ndarray, goal: tuple[float, float],
                     k: int, uniform: np.ndarray | None = None) -> CostToGoal:
        """The exact cost from every milestone to ``goal`` on ``grid`` (weights ``w``,
        NaN ones computed and stored, see :meth:`lazy_weights`)."""
        g_nb, g_wc, tried = self._connect(grid, goal, k)
        h, expansions = cost_to_goal(self.indptr, self.nbr, self.eid, w, g_nb, g_wc,
                                     *self._lazy_args(grid, uniform))
        return CostToGoal(grid.cost, (float(goal[0]), float(goal[1])), h, np.sort(tried),
                          expansions)

    def query(
        self,
        grid: GridMap,
        w: np.ndarray,
        start: tuple[float, float],
        goal: tuple[float, float],
        k: int,
        field: CostToGoal | None = None,
        uniform: np.ndarray | None = None,
    ) -> tuple[np.ndarray | None, dict[str, Any]]:
        """Cheapest path start -> roadmap -> goal under weights ``w`` (world polyline;
        NaN weights are computed and stored, see :meth:`lazy_weights`).

        ``field``, if given, must come from a map whose every cost is at most ``grid``'s
        (the caller checks); it is used as the A* heuristic when it also covers this
        query's goal connections (they are among the milestones it was joined to).
        """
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
        # A goal connection the field was not joined to could undercut it.
        use = field is not None and bool(np.isin(g_nb, field.joined, assume_unique=True).all())
        cost, verts, expansions = roadmap_astar(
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
            field.h if use and field is not None else _NO_FIELD,
            *self._lazy_args(grid, uniform),
        )
        info = {
            "graph_cost": float(cost),
            "expansions": int(expansions),
            "start_links": int(s_nb.size),
            "goal_links": int(g_nb.size),
            "heuristic": "cost_to_goal" if use else "c_min_distance",
        }
        if not math.isfinite(cost):
            return None, info
        path = np.vstack(
            (np.asarray(start, float)[None], self.xy[verts], np.asarray(goal, float)[None])
        )
        return path, info


_NO_FIELD = np.empty(0)


@dataclass
class CostToGoal:
    """A lower bound of the cost to the goal per milestone, for the A* of later queries.

    Attributes
    ----------
    cost : numpy.ndarray
        The cost array of the map it is exact on; valid for any query map whose costs
        are elementwise at least these (segment integrals only grow with cell costs).
    goal : (float, float)
    h : numpy.ndarray, shape (n,)
        Cost from each milestone to the goal on that map (inf: cannot reach it).
    joined : numpy.ndarray
        Sorted milestones the goal was tried to be joined to.
    expansions : int
        Dijkstra expansions it took.
    searches : int
        Queries that used it; ``last_expansions`` those of the last one.
    """

    cost: np.ndarray
    goal: tuple[float, float]
    h: np.ndarray
    joined: np.ndarray
    expansions: int
    searches: int = 0
    last_expansions: int = 0

    roadmap: Any = None

    def bounds(self, grid: GridMap, goal: tuple[float, float]) -> bool:
        """Whether it is a lower bound for queries on ``grid`` towards ``goal``."""
        return goal == self.goal and self.dominates(grid, self.cost)

    @staticmethod
    def dominates(grid: GridMap, cost: np.ndarray) -> bool:
        """Whether every cell of ``grid`` costs at least what it costs in ``cost``."""
        c = grid.cost
        return c.shape == cost.shape and (c is cost or bool((c >= cost).all()))


# ======================================================================================
# The follower
# ======================================================================================
# The last deterministic roadmap built in this process, by (geometry, seed, iterations,
# max_milestones). With an iteration budget a roadmap is a function of these alone, so an
# instance whose first build has the same key (an episode's known-map reference and the
# episode's own follower: same options, same seed) takes it instead of growing the same
# roadmap again; each instance keeps its own weights (Roadmap.share).
_SHARED: dict[tuple[Any, ...], Roadmap] = {}


class OMPLPRMStar(OMPLFollower):
    """PRM* (Karaman & Frazzoli 2011) with OMPL's roadmap (Sucan, Moll & Kavraki 2012).

    OMPL's PRMstar grows a roadmap over the map's rectangle (uniform samples, each joined
    to its ``ceil((e + e/2) ln n)`` nearest predecessors) in a guarded worker process;
    its milestones are copied out once and its edges derived from them, the edges are
    weighted by the exact line integral of the cost (:func:`scoutplan.path_cost` on each
    edge, infinite through blocked cells), and queries run A* over it, with the start
    and goal joined to their nearest milestones by finite-cost straight motions. Between
    calls on maps of the same geometry the roadmap is kept and only the edges over
    changed cells are re-weighted (see the module docstring). Asymptotically optimal,
    not complete.

    Parameters
    ----------
    **options
        See :class:`PRMStarOptions`.

    Notes
    -----
    ``info`` holds ``seed`` (of the roadmap), ``roadmap_reused``, ``roadmap_shared``
    (taken from another instance's identical build), ``milestones``, ``edges``,
    ``build`` (per-stage seconds of the build, when this call got a new roadmap),
    ``changed_cells``, ``reweighted_edges``, ``weights_time``, ``field_made`` (and
    ``field_time``, ``field_expansions`` when a hint became a cost-to-goal field),
    ``heuristic`` ("cost_to_goal" or "c_min_distance"), ``query_time``, ``graph_cost``
    (the roadmap path's cost, before shortcutting) and ``expansions``; ``repeated`` is
    True when the call was on the very map (the same read-only cost array) the last one
    answered, whose answer it returns again. ``reweighted_edges`` counts the edges over
    changed cells, which the searches weigh when they first reach them.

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
        # The cost-to-goal field in use and the latest hinted map not yet turned into one.
        self._field: CostToGoal | None = None
        self._hint: tuple[GridMap, tuple[float, float]] | None = None
        # The last answer: (roadmap, cost array, (start, goal), path, info).
        self._last: tuple[Any, ...] | None = None
        # The cost arrays of the latest hint and the one before it (see _field_for).
        self._latest_hint: np.ndarray | None = None
        self._older_hint: np.ndarray | None = None

    # -- roadmap ----------------------------------------------------------------------
    @property
    def roadmap(self) -> Roadmap | None:
        """The cached roadmap (None before the first call or after :meth:`clear`)."""
        return self._roadmap

    def clear(self) -> None:
        """Forget the cached roadmap; the next call builds a new one."""
        self._roadmap = None
        self._last = None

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
        xmin, ymin, xmax, ymax = grid.bounds
        # OMPL's PRMstar joins each milestone to its k nearest predecessors with every
        # motion valid here, so its edges follow from the milestones alone; computed
        # here they cost a fraction of copying them out of OMPL (tests compare the two).
        ea, eb = prmstar_edges(res["xy"], xmin, ymin, xmax, ymax, K_PRM)
        t2 = time.perf_counter()
        build = {
            "seed": seed,
            "grow_time": res["grow_time"],
            "copy_time": res["copy_time"],
            "worker_time": outcome.seconds,
            "edges_time": t2 - t1,
            "trace": res["trace"],
        }
        rm = Roadmap(res["xy"], ea, eb, geometry, build)
        t3 = time.perf_counter()
        build["index_time"] = t3 - t2
        build["build_time"] = t3 - t0
        return rm

    def _roadmap_for(self, grid: GridMap) -> tuple[Roadmap | None, dict[str, Any]]:
        geometry = (grid.shape, grid.resolution, grid.origin)
        rm = self._roadmap
        if self.options.reuse and rm is not None and rm.geometry == geometry:
            return rm, {"roadmap_reused": True}
        seed = self._call_seed()
        key = self._shared_key(geometry, seed)
        shared = _SHARED.get(key) if key is not None else None
        if shared is not None:
            built = shared.share()
        else:
            made = self.build_roadmap(grid, seed)
            if not isinstance(made, Roadmap):
                return None, made
            built = made
            if key is not None:
                _SHARED.clear()
                _SHARED[key] = built
        if self.options.reuse:
            self._roadmap = built
        info = {k: v for k, v in built.build.items() if k not in ("seed", "trace")}
        return built, {"roadmap_reused": False, "roadmap_shared": shared is not None,
                       "build": info}

    def _shared_key(self, geometry: tuple[Any, ...], seed: int) -> tuple[Any, ...] | None:
        """The key of a roadmap other instances may share, or None if its build is not
        deterministic (a time limit, or OMPL seeded in this process)."""
        o = self.options
        if not o.reuse or o.time_limit is not None or o.guard != "subprocess":
            return None  # reuse=False promises a build per call (timing experiments)
        return (geometry, seed, o.iterations, o.max_milestones)

    # -- planning ---------------------------------------------------------------------
    def _finish_path(self, grid: GridMap, path: np.ndarray) -> np.ndarray:
        if not self.options.simplify:
            return path
        return shortcut_path(grid, path, window=_SHORTCUT_WINDOW)

    # -- lower-bound hints --------------------------------------------------------------
    def hint_lower_bound(self, grid: GridMap, goal: tuple[float, float]) -> None:
        """Keep ``grid`` to turn into a cost-to-goal heuristic (see :meth:`_field_for`).

        Nothing is computed here: the field is made at the first query whose map bounds
        ``grid`` from above (checked cell by cell, so a broken promise costs time, never
        optimality), and only when the field in use does not serve that query well.
        """
        self._older_hint, self._latest_hint = self._latest_hint, grid.cost
        self._hint = (grid, (float(goal[0]), float(goal[1])))

    def _field_for(self, rm: Roadmap, grid: GridMap, goal: tuple[float, float], k: int
                   ) -> tuple[CostToGoal | None, dict[str, Any]]:
        """The cost-to-goal field for a query on ``grid``, made from the hint if needed.

        The field in use is kept while it bounds the queries (a scout's c_min maps only
        rise) and its searches stay small; a hinted map replaces it when the field no
        longer bounds the query, or when its last search expanded more than
        :data:`_LOOSE_FIELD` of the milestones (the costs revealed since made it loose),
        provided the hints rise too (the query bounds the hint before the latest from
        above as well). A field costs one Dijkstra over the roadmap on the hinted map.
        """
        goal = (float(goal[0]), float(goal[1]))
        f = self._field
        if f is not None and (f.roadmap is not rm or not f.bounds(grid, goal)):
            f = self._field = None
        hint = self._hint
        # Hints whose predecessor this query undercuts (a scout in c_max mode: each hint
        # bounds only the maps of one flight segment) make fields that serve a query or
        # two for the price of a full search: skip them.
        rising = self._older_hint is None or CostToGoal.dominates(grid, self._older_hint)
        if hint is not None and rising and (
                f is None or f.last_expansions > _LOOSE_FIELD * rm.n):
            hg, hgoal = hint
            if hgoal == goal and rm.serves(hg) and CostToGoal.dominates(grid, hg.cost):
                self._hint = None
                t0 = time.perf_counter()
                hw, hu, _ = rm.lazy_weights(hg, self.options.weight_cache)
                f = self._field = rm.cost_to_goal(hg, hw, goal, k, hu)
                f.roadmap = rm
                return f, {"field_made": True, "field_time": time.perf_counter() - t0,
                           "field_expansions": f.expansions}
        return f, {"field_made": False}

    # -- planning ---------------------------------------------------------------------
    def _plan(
        self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float]
    ) -> tuple[np.ndarray | None, Mapping[str, Any]]:
        rm, info = self._roadmap_for(grid)
        if rm is None:
            return None, info
        last = self._last
        if (last is not None and last[0] is rm and last[1] is grid.cost
                and last[2] == (start, goal)):
            # The same (read-only) map again, e.g. the reference's check that a second
            # call does not improve: the answer is a function of the map and the roadmap.
            path = None if last[3] is None else last[3].copy()
            again = {k: v for k, v in last[4].items()
                     if k not in ("build", "roadmap_shared") and not k.startswith("field_")}
            return path, {**again, "roadmap_reused": True, "changed_cells": 0,
                          "reweighted_edges": 0, "field_made": False, "repeated": True}
        path, info = self._query(rm, grid, start, goal, info)
        if self.options.reuse:
            self._last = (rm, grid.cost, (start, goal), path, info)
        return (None if path is None else path.copy()), info

    def _query(self, rm: Roadmap, grid: GridMap, start: tuple[float, float],
               goal: tuple[float, float], info: dict[str, Any]
               ) -> tuple[np.ndarray | None, dict[str, Any]]:
        info.update(seed=rm.build["seed"], milestones=rm.n, edges=rm.m)
        k = self.options.connect_k or max(1, math.ceil(K_PRM * math.log(max(rm.n, 2))))
        field, finfo = self._field_for(rm, grid, goal, k)
        info.update(finfo)
        w, uniform, winfo = rm.lazy_weights(grid, self.options.weight_cache)
        info.update(winfo)
        t0 = time.perf_counter()
        path, qinfo = rm.query(grid, w, start, goal, k, field, uniform)
        info.update(qinfo, query_time=time.perf_counter() - t0)
        if field is not None and qinfo["heuristic"] == "cost_to_goal":
            field.searches += 1
            field.last_expansions = qinfo["expansions"]
        if path is None:
            info["reason"] = (
                f"start and goal are not connected through the roadmap's {rm.n} "
                "milestones on this map"
            )
            return None, info
        return self._finish_path(grid, path), info


def _all_valid_space(p: dict[str, Any]) -> Any:
    h, w = p["shape"]
    return make_map_problem(
        np.ones((h, w)),
        np.ones((h, w), dtype=bool),
        p["resolution"],
        p["origin"],
        None,
        None,
        map_validity=False,
    )


def _milestones(pd: Any) -> np.ndarray:
    xy = np.empty((pd.numVertices(), 2))
    for i in range(xy.shape[0]):
        s = pd.getVertex(i).getState()
        xy[i, 0] = s[0]
        xy[i, 1] = s[1]
    return xy


def roadmap_job(p: dict[str, Any]) -> dict[str, Any]:
    """The OMPL stage of :class:`OMPLPRMStar`: grow a roadmap, copy out its milestones.

    OMPL's ``PRM`` joined to one nearest neighbour grows the same milestones, in the
    same order, as ``PRMstar`` (the sampler's draws do not depend on the connection
    strategy, and every state is valid), and its ``getPlannerData`` lists each milestone
    at its first edge, i.e. in insertion order. PRMstar's own 40-odd edges per milestone
    would make ``getPlannerData`` (superlinear in the edges, 3 s for 16000 milestones
    here) the dearest part of a build; :func:`prmstar_edges` derives them instead.
    """
    ob, og, ou = ompl_modules()
    if p["seed_in_worker"]:
        ou.RNG.setSeed(ompl_seed(p["seed"]))
    prob = _all_valid_space(p)
    pdef = ob.ProblemDefinition(prob.si)
    planner = og.PRM(prob.si)
    planner.setMaxNearestNeighbors(1)
    planner.setProblemDefinition(pdef)
    planner.setup()
    limit = p["time_limit"] if p["time_limit"] is not None else math.inf
    cap = min(p["iterations"] or p["max_milestones"], p["max_milestones"])
    per_edge = p["model"]["per_edge"]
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
        return now - t0 + _MODEL_MARGIN * per_edge * _prmstar_edge_count(n) >= limit

    planner.growRoadmapPtc(ob.PlannerTerminationCondition(done))
    t1 = time.perf_counter()
    n = planner.milestoneCount()
    trace.append([t1 - t0, n])
    pd = ob.PlannerData(prob.si)
    planner.getPlannerData(pd)
    xy = _milestones(pd)
    if xy.shape[0] != n and n > 1:
        raise RuntimeError(f"PlannerData lists {xy.shape[0]} of {n} milestones")
    return {"xy": xy, "grow_time": t1 - t0, "copy_time": time.perf_counter() - t1,
            "trace": trace}


def native_roadmap_job(p: dict[str, Any]) -> dict[str, Any]:
    """OMPL's own ``PRMstar`` roadmap with its edges, copied out (worker; diagnostic).

    Not used for planning (see :func:`roadmap_job`); the tests check that
    :func:`prmstar_edges` on :func:`roadmap_job`'s milestones gives exactly this graph.
    """
    ob, og, ou = ompl_modules()
    ou.RNG.setSeed(ompl_seed(p["seed"]))
    prob = _all_valid_space(p)
    planner = og.PRMstar(prob.si)
    planner.setProblemDefinition(ob.ProblemDefinition(prob.si))
    planner.setup()
    cap = int(p["iterations"])
    planner.growRoadmapPtc(ob.PlannerTerminationCondition(lambda: planner.milestoneCount() >= cap))
    pd = ob.PlannerData(prob.si)
    planner.getPlannerData(pd)
    edges = [(i, int(j)) for i in range(pd.numVertices()) for j in pd.getEdges(i) if i < j]
    return {"xy": _milestones(pd), "edges": np.asarray(edges, dtype=np.int64).reshape(-1, 2)}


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
