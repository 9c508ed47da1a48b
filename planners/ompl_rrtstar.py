"""RRT* on the cost map through OMPL (registered as ``ompl_rrtstar``).

Inside a scouting episode
-------------------------
The default budget is an iteration count per call (``iterations=4000``, no clock), so
one seed gives one episode on any machine under any load. What a call costs, measured
(issue 30; 2 loaded cores, ``experiments/bench_followers.py`` has the in-episode figures):

* OMPL's RRT* calls back into Python for every motion it checks or costs (about 36
  motion-cost callbacks per added vertex with the radius rewiring): on an all-free
  640 x 480 map 260 µs per iteration with the Python objective against 50 µs with
  OMPL's C++ path-length objective, i.e. ~80 % of a solve is the callbacks. States are
  in cell units so that each callback hands them to the compiled
  :func:`~scoutplan.maps.segment_cost` as they are (4.7 -> 2.6 µs per callback).
  The bindings offer no way to install a compiled objective or validity checker, nor a
  state sampler, nor to insert states into a tree.
* Every call grows a fresh tree in a fresh worker (OMPL's RRTstar cannot re-cost its
  tree when cells change, and the guard forks a worker per call). What is kept between
  calls is the answers: the last few are re-scored on the new map and the cheapest
  valid one competes with OMPL's new path (``reuse``), and a tree that has no path yet
  keeps growing for up to ``persist`` more rounds.
* A map whose start and goal cells no chain of traversable cells joins (an episode's
  feasible map before the scout has seen a way through) is answered without OMPL.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from scipy import ndimage

from scoutplan.followers import Capabilities
from scoutplan.maps import GridMap, path_cost

from .ompl_base import OMPLFollower
from .ompl_kernels import shortcut_path
from .ompl_options import OMPLOptions, check_bool, check_int, check_number, ompl_seed
from .ompl_problem import make_map_problem, ompl_modules

__all__ = ["OMPLRRTStar", "RRTStarOptions"]

# How often (s) the termination condition samples the best cost for info["trace"]
# (a report only: the clock never decides when the planner stops without a time_limit).
_TRACE_PERIOD = 0.01
# Earlier answers kept as candidates (the optimistic and feasible maps of an episode
# take turns, so one per kind of map and a spare).
_ANSWERS = 4
# OMPL's raw path dearer than this times the best earlier answer is not shortcut (it
# cannot catch up; shortcutting lowered raw RRT* paths by a few per cent).
_SHORTCUT_GAIN = 1.1
# Longest shortcut jump, in points 2 cells apart (as planners/rrtstar.py).
_SHORTCUT_WINDOW = 16


@dataclass(frozen=True)
class RRTStarOptions(OMPLOptions):
    """Options of :class:`OMPLRRTStar`; names follow OMPL's RRTstar parameters.

    Inherits ``time_limit`` (s, opt-in), ``iterations``, ``seed``, ``simplify``,
    ``guard`` and ``guard_timeout`` from
    :class:`~scoutplan.planners.ompl_options.OMPLOptions`. The default budget is
    ``iterations=DEFAULT`` per call (:attr:`default_iterations`), no clock.

    Attributes
    ----------
    persist : int
        While OMPL's tree has no path, it grows for up to ``persist`` more rounds of
        ``iterations`` (>= 0), also when an earlier answer is at hand (which may be an
        old, dear path). Default 7: a call stops at the end of the first round in which
        its tree reached the goal, after at most 8x ``iterations``.
    reuse : bool
        Keep the last answers (up to 4, on maps of the same geometry, start and goal) as
        candidates: each is re-scored on the new map and the cheapest valid one competes
        with OMPL's new path. OMPL's tree itself is not kept: every call runs in a fresh
        worker process (see Notes of :class:`OMPLRRTStar`). Default True.
    range : float or None
        Longest motion added to the tree, metres (> 0). None: OMPL's default, 20% of the
        diagonal of the map's bounds.
    goal_bias : float
        Probability in [0, 1] of sampling the goal state. Default 0.05 (OMPL's).
    rewire_factor : float
        Multiplier (> 0) of the rewiring radius or neighbour count over its theoretical
        minimum. Default 1.1 (OMPL's).
    use_k_nearest : bool
        Rewire among the k nearest (OMPL's default, with the conservative
        ``k = 2^(d+1) e (1 + 1/d) log n``) instead of within a radius. Default False: on
        the paper's 640x480 map with 10 s the radius version ran ~6x more iterations per
        second (each neighbour costs one Python callback) and found its first path ~7x
        sooner, ending at a lower cost.
    delay_collision_checking : bool
        Check motions only for the neighbour being connected (OMPL's default, True).
    informed : bool
        Use InformedRRTstar (Gammell et al. 2014): after the first solution, sample only
        where a better path can lie (by rejection on the ``distance * c_min``
        heuristic). Default False (plain RRT*).
    """

    default_iterations: ClassVar[int] = 4000

    persist: int = 7
    reuse: bool = True
    range: float | None = None
    goal_bias: float = 0.05
    rewire_factor: float = 1.1
    use_k_nearest: bool = False
    delay_collision_checking: bool = True
    informed: bool = False

    def __post_init__(self) -> None:
        super().__post_init__()
        check_int("persist", self.persist, low=0, none_ok=False)
        check_bool("reuse", self.reuse)
        check_number("range", self.range, low=0.0, low_open=True, none_ok=True)
        check_number("goal_bias", self.goal_bias, low=0.0, low_open=False, none_ok=False)
        if self.goal_bias > 1.0:
            from scoutplan.errors import PlanningError

            raise PlanningError(f"goal_bias must be in [0, 1], got {self.goal_bias!r}")
        check_number("rewire_factor", self.rewire_factor, low=0.0, low_open=True, none_ok=False)
        check_bool("use_k_nearest", self.use_k_nearest)
        check_bool("delay_collision_checking", self.delay_collision_checking)
        check_bool("informed", self.informed)


class OMPLRRTStar(OMPLFollower):
    """RRT* (Karaman & Frazzoli 2011) from OMPL (Sucan, Moll & Kavraki 2012) on a cost map.

    The state space is the map's world rectangle; a state is valid on a traversable cell;
    a motion is valid iff the line integral of the cost along it is finite, and its cost
    is that integral (the same function :func:`scoutplan.path_cost` computes, evaluated
    by one compiled call per motion); the cost-to-go heuristic is straight-line
    distance times the map's smallest cost. So the cost OMPL minimises is the cost the
    result reports (before the optional shortcutting, which only lowers it).

    Every call runs OMPL in a fresh worker process (see :mod:`scoutplan.planners.ompl_guard`):
    a hang or crash returns NOT_FOUND with ``info["guard"]`` (or the earlier answer, if
    one is valid on the map), and the same seed with an iteration budget (the default)
    gives the same sequence of paths in any process. The cheaper of OMPL's path and the
    earlier answers is returned (see ``reuse``), so on one map the cost never rises from
    call to call. Asymptotically optimal, not complete: NOT_FOUND means no path was
    found within the budget, or start and goal are not joined by traversable cells.

    Parameters
    ----------
    **options
        See :class:`RRTStarOptions`.

    Notes
    -----
    ``info`` holds ``seed``, ``iterations``, ``tree_size`` (vertices of the final tree),
    ``solve_time`` (s), ``ompl_cost`` (the cost
    of OMPL's path, before shortcutting), ``first_solution_time`` (s, or None) and
    ``trace``: ``[[t, best_cost], ...]`` whenever the best cost improved (the times
    are reports only), ``last_cost`` (the best earlier answer's cost on this map, or
    None) and ``source`` ("ompl" or "last": which candidate was returned).
    """

    name = "ompl_rrtstar"
    capabilities = Capabilities(optimal=False, complete=False, deterministic=False, anytime=True)
    options_class = RRTStarOptions

    def __init__(self, **options: Any) -> None:
        self.options: RRTStarOptions = RRTStarOptions(**options)
        # (geometry, start, goal) the kept answers are for, and the answers, newest first.
        self._answers_key: tuple[Any, ...] | None = None
        self._answers: list[np.ndarray] = []

    def clear(self) -> None:
        """Forget the kept answers (the call count goes on)."""
        self._answers_key = None
        self._answers = []

    def _earlier_answer(self, grid: GridMap, start: tuple[float, float],
                        goal: tuple[float, float]) -> tuple[np.ndarray | None, float]:
        """The cheapest kept answer on ``grid`` and its cost (None, inf if none is valid)."""
        key = ((grid.shape, grid.resolution, grid.origin), start, goal)
        if not self.options.reuse or self._answers_key != key:
            self._answers_key = key
            self._answers = []
            return None, math.inf
        best, best_c = None, math.inf
        for p in self._answers:
            c = path_cost(grid, p)
            if c < best_c:
                best, best_c = p, c
        return best, best_c

    def _keep(self, path: np.ndarray) -> None:
        if not self.options.reuse:
            return
        rest = [p for p in self._answers if p is not path]
        self._answers = [path, *rest][:_ANSWERS]

    def _plan(
        self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float]
    ) -> tuple[np.ndarray | None, Mapping[str, Any]]:
        seed = self._call_seed()
        if _disconnected(grid, start, goal):
            # No chain of traversable cells, even corner to corner, joins them: no finite
            # straight motion does either (a proof), so spend no budget (an episode's
            # feasible map stays like this until the scout has seen a way through).
            return None, {"seed": seed, "iterations": 0,
                          "reason": "start and goal are not connected by traversable cells"}
        last, last_cost = self._earlier_answer(grid, start, goal)
        known = math.isfinite(last_cost)
        payload = {
            "cost": grid.cost,
            "traversable": grid.traversable,
            "resolution": grid.resolution,
            "origin": grid.origin,
            "start": start,
            "goal": goal,
            "seed": seed,
            "seed_in_worker": self.options.guard == "subprocess",
            "options": self.options.as_dict(),
            # Grow until OMPL's own tree has a path, for at most 1 + persist rounds, even
            # with an earlier answer at hand: that answer may be an old, dear path that
            # only wins because a small tree found none (seen on mars:1, where it then
            # ended the episode OPTIMAL at 1.56x the exact optimum).
            "rounds": 1 + self.options.persist,
        }
        outcome = self._guarded("scoutplan.planners.ompl_rrtstar:rrtstar_job", payload)
        if not outcome.ok:
            path, info = self._failure(outcome)
            if known:  # the earlier answer is still a valid path on this map
                return last.copy(), {**info, "seed": seed, "source": "last"}
            return path, {**info, "seed": seed}
        res = outcome.value
        info: dict[str, Any] = {
            "seed": seed,
            "iterations": res["iterations"],
            "tree_size": res["tree_size"],
            "solve_time": res["solve_time"],
            "first_solution_time": res["first_solution_time"],
            "ompl_cost": res["best_cost"],
            "range": res["range"],
            "trace": res["trace"],
            "worker_time": outcome.seconds,
            "last_cost": last_cost if known else None,
        }
        if outcome.log:
            info["ompl_log"] = outcome.log
        path, source = self._choose(grid, res["path"], last, last_cost)
        if path is None:
            info["reason"] = (
                f"no path found within the budget ({res['iterations']} iterations)"
            )
            return None, info
        info["source"] = source
        self._keep(path)
        return path.copy(), info

    def _choose(self, grid: GridMap, raw: np.ndarray | None, last: np.ndarray | None,
                last_cost: float) -> tuple[np.ndarray | None, str]:
        """The cheaper of OMPL's path (shortcut) and the earlier answer; OMPL's on a tie."""
        if raw is not None:
            raw_cost = path_cost(grid, raw)
            if raw_cost <= _SHORTCUT_GAIN * last_cost:
                p = self._finish_path(grid, raw)
                if path_cost(grid, p) <= last_cost:
                    return p, "ompl"
        if last is not None and math.isfinite(last_cost):
            return last, "last"
        return None, ""

    def _finish_path(self, grid: GridMap, path: np.ndarray) -> np.ndarray:
        if not self.options.simplify:
            return path
        return shortcut_path(grid, path, window=_SHORTCUT_WINDOW)


def _disconnected(grid: GridMap, start: tuple[float, float], goal: tuple[float, float]) -> bool:
    """True if no 8-connected chain of traversable cells joins the start and goal cells.

    A finite-cost straight motion runs through traversable cells that join edge to edge
    or corner to corner, so a path of them is such a chain: without one, none exists.
    """
    labels, _ = ndimage.label(grid.traversable, structure=np.ones((3, 3), dtype=bool))
    a = labels[grid.cell_of(*start)]
    return a == 0 or a != labels[grid.cell_of(*goal)]


def rrtstar_job(p: dict[str, Any]) -> dict[str, Any]:
    """The OMPL stage of :class:`OMPLRRTStar` (runs in the guarded worker)."""
    ob, og, ou = ompl_modules()
    if p["seed_in_worker"]:
        ou.RNG.setSeed(ompl_seed(p["seed"]))
    o = p["options"]
    # States in cell units: the callbacks hand them to segment_cost as they are.
    prob = make_map_problem(
        p["cost"], p["traversable"], p["resolution"], p["origin"], p["start"], p["goal"],
        cell_units=True,
    )
    r = float(p["resolution"])
    ox, oy = (float(v) for v in p["origin"])
    planner = og.InformedRRTstar(prob.si) if o["informed"] else og.RRTstar(prob.si)
    planner.setProblemDefinition(prob.pdef)
    if o["range"] is not None:
        planner.setRange(float(o["range"]) / r)
    planner.setGoalBias(float(o["goal_bias"]))
    planner.setRewireFactor(float(o["rewire_factor"]))
    planner.setKNearest(bool(o["use_k_nearest"]))
    planner.setDelayCC(bool(o["delay_collision_checking"]))
    planner.setup()

    per_round = o["iterations"] if o["iterations"] is not None else math.inf
    rounds = int(p.get("rounds", 1))
    limit = o["time_limit"] if o["time_limit"] is not None else math.inf
    trace: list[list[float]] = []
    t0 = time.perf_counter()
    deadline = t0 + limit
    next_sample = [t0]
    # The iteration count of the next round's end: the stop is decided by iteration
    # counts and the tree alone (never by the clock unless a time_limit is set).
    round_end = [per_round]

    def done() -> bool:
        now = time.perf_counter()
        if now >= next_sample[0]:
            next_sample[0] = now + _TRACE_PERIOD
            c = planner.bestCost().value()
            if math.isfinite(c) and (not trace or c < trace[-1][1]):
                trace.append([now - t0, c])
        if now >= deadline:
            return True
        n = planner.numIterations()
        if n < round_end[0]:
            return False
        # (RRTstar hands its path to the problem definition only when solve returns; its
        # best cost is finite as soon as the tree reaches the goal.)
        if n >= per_round * rounds or math.isfinite(planner.bestCost().value()):
            return True
        round_end[0] += per_round
        return False

    planner.solve(ob.PlannerTerminationCondition(done))
    solve_time = time.perf_counter() - t0
    best = planner.bestCost().value()
    if math.isfinite(best) and (not trace or best < trace[-1][1]):
        trace.append([solve_time, best])
    pd = ob.PlannerData(prob.si)
    planner.getPlannerData(pd)  # ~0.07 s for a 40k-vertex tree: cheap enough to report
    tree_size = int(pd.numVertices())
    path = None
    if prob.pdef.hasExactSolution():
        sol = prob.pdef.getSolutionPath()
        n = sol.getStateCount()
        path = np.empty((n, 2))
        for i in range(n):
            s = sol.getState(i)
            path[i, 0] = ox + s[0] * r
            path[i, 1] = oy + s[1] * r
        path[0] = p["start"]  # the ends exactly, not through the cell-unit round trip
        path[-1] = p["goal"]
    return {
        "path": path,
        "iterations": int(planner.numIterations()),
        "tree_size": tree_size,
        "solve_time": solve_time,
        "best_cost": best if path is not None else math.inf,
        "first_solution_time": trace[0][0] if trace else None,
        "range": float(planner.getRange()) * r,
        "trace": trace,
    }
