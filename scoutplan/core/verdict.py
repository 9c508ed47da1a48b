"""The follower side of an episode: optimistic and feasible paths, bounds, mode switch and
the termination verdict (the paper's Section IV and the checks of Alg. 1)."""

from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from scoutplan.core.knowledge import PartialMap
from scoutplan.errors import CostBoundError
from scoutplan.followers import FollowerPlanner, PlanResult
from scoutplan.maps.grid import GridMap, path_cost

__all__ = ["FollowerSide", "Mode", "Verdict"]

# A held path must undercut the feasible cost by this relative margin: a path that lies in
# explored space costs at least the feasible optimum up to the rounding of two float sums
# (the follower's and path_cost's), far below this.
_WITNESS_MARGIN = 1e-9


class Mode(enum.Enum):
    """What unknown cells cost in the optimistic map."""

    C_MAX = "c_max"  # find *a* feasible path first: unknown is expensive
    C_MIN = "c_min"  # then prove optimality: the optimistic cost is a lower bound


class Verdict(enum.Enum):
    OPTIMAL = "optimal"
    INFEASIBLE = "infeasible"


@dataclass
class FollowerSide:
    """Keeps the optimistic and feasible paths current as cells are revealed.

    Parameters
    ----------
    partial : PartialMap
    start, goal : (float, float)
    follower : FollowerPlanner
        Plans both problems; its maps change little from one update to the next, and a
        follower that keeps work between calls (grid A*, PRM*) profits from that.
    c_min, c_max : float
        The a-priori bounds of the follower cost (the paper's C_F range).
    switch_rule : {"paper", "goal_seen"}
        When to switch from c_max to c_min: when the c_max optimistic path lies in
        explored space (the paper), or when the goal cell is first seen (the authors' code).
    defer_c_max : bool
        In c_max mode, when the revealed cells leave the current path as it is (its cells
        unchanged) and are only cheaper elsewhere, keep the path until :meth:`refresh`
        (the scout calls it before planning its next segment) instead of re-planning at
        once. See Notes.
    lazy : bool
        Re-plan at the scout's planning steps (:meth:`refresh`) instead of at every frame
        (for sampling followers, whose calls are dear). At a frame the paths at hand are
        still checked: a revealed cell that changes the optimistic path marks it stale
        (no verdict until it is re-planned), and an optimistic path found to lie in
        explored space is adopted as the feasible path when it is cheaper. No verdict
        is taken on a path planned on an older map than the cells it depends on.
    hold : bool
        With an exactly optimal follower and per-frame re-planning: when revealed cells
        change the optimistic path, keep it instead of re-planning while it is still a
        *witness* (valid on the map of now, cheaper than the feasible path, not all
        explored), re-checked at every frame, and re-plan at :meth:`refresh` or as soon
        as it is no witness (a cut path is first repaired by the follower,
        :meth:`FollowerPlanner.repair_path`, and kept if the repair is a witness). For
        the same flight, every verdict and switch comes at the frame it would with a
        re-plan at every frame (the switch exactly so without ``defer_c_max``; see
        Notes); the lower bound between two re-plans is the last one planned (it stays a
        lower bound), and the path at hand is the last one planned or its repair.

    Notes
    -----
    Re-planning is skipped when the revealed cells cannot change the answer; this is exact
    for an optimal follower:

    * optimistic: a revealed cell changes the optimistic map only if its true cost differs
      from ``c``. A cell dearer than ``c`` (or blocked) off the current path cannot make
      another path better than the current one, whose cost is unchanged; only a cell
      cheaper than ``c`` anywhere, or a changed cell on the path, can change the optimum.
      In c_min mode no cell is cheaper than c_min.
    * feasible: the feasible map changes only when a traversable cell is revealed, and no
      feasible path exists while the start or goal cell is unexplored.

    With ``defer_c_max`` the c_max path may, between two planning steps, be a valid but
    no longer cheapest path. That costs no guarantee: in c_max mode the path only guides
    the scout and decides the switch, and a valid path that lies in explored space is a
    feasible path, which is all the switch needs; the bounds and both verdicts come from
    the feasible path and from c_min mode, which is re-planned exactly at every frame.
    On map_112 about 30 % of the c_max re-plans were of this kind.

    Why ``hold`` changes no decision: a path in explored space is a path of the feasible
    map, so it costs at least the feasible optimum, the upper bound UB. A witness is a
    valid path of the optimistic map of now costing less than UB, so the exact optimum of
    that map costs less than UB too and is not in explored space: a re-plan at this frame
    would neither switch nor find OPTIMAL, and since a path exists, not INFEASIBLE. As
    soon as the held path is no witness (its cost reached UB, a revealed cell blocked it,
    UB fell below it, or it became explored), the optimum is planned at that frame, as
    without ``hold``. The scout plans its segments on a path planned at :meth:`refresh`,
    the exact optimum of the same map; only where several paths are optimal can it be
    another one than a re-plan per frame would have kept (the grid follower's heuristic
    fields depend on when it last re-planned), and the episode then goes another way.
    The same holds for the c_max switch when ``defer_c_max`` is off; with it, a side
    that re-plans per frame itself keeps c_max paths that may no longer be the
    cheapest, so there the switch can also come at another frame.
    """

    partial: PartialMap
    start: tuple[float, float]
    goal: tuple[float, float]
    follower: FollowerPlanner
    c_min: float
    c_max: float
    switch_rule: str = "paper"
    defer_c_max: bool = True
    lazy: bool = False
    hold: bool = False
    mode: Mode = Mode.C_MAX
    optimistic: PlanResult | None = None
    optimistic_cells: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))
    feasible: PlanResult | None = None
    n_optimistic_plans: int = 0
    n_feasible_plans: int = 0
    n_hints: int = 0
    n_held: int = 0
    n_repaired: int = 0
    plan_time: float = 0.0
    _hinted_mode: Mode | None = field(default=None, init=False, repr=False)
    _stale: bool = field(default=False, init=False, repr=False)
    _deferred: bool = field(default=False, init=False, repr=False)
    _held: bool = field(default=False, init=False, repr=False)  # a witness held (hold)
    _feasible_dirty: bool = field(default=False, init=False, repr=False)
    _anticipated: bool = field(default=False, init=False, repr=False)  # see anticipate
    # The last path_cost of a path at hand on the optimistic map: (path, c, cost). It
    # holds while no revealed cell of another cost than c touches the path's support
    # cells (update drops it when one does): the costs it integrates are unchanged.
    _cost_memo: tuple[np.ndarray, float, float] | None = field(
        default=None, init=False, repr=False)
    # optimistic_cells as a flat mask: "does a revealed cell touch the path" per frame.
    _on_path: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        truth = self.partial.truth
        self._start_cell = truth.cell_of(*self.start)
        self._goal_cell = truth.cell_of(*self.goal)
        self._on_path = np.zeros(truth.cost.size, dtype=bool)

    @property
    def c(self) -> float:
        """Cost of unknown cells in the optimistic map now."""
        return self.c_max if self.mode is Mode.C_MAX else self.c_min

    @property
    def upper_bound(self) -> float:
        """Cost of the feasible path (inf while none exists)."""
        return self.feasible.cost if self.feasible is not None and self.feasible.found else math.inf

    @property
    def lower_bound(self) -> float | None:
        """Cost of the c_min optimistic path (None in c_max mode, where it bounds nothing)."""
        if self.mode is Mode.C_MIN and self.optimistic is not None:
            return self.optimistic.cost
        return None

    # -- planning -----------------------------------------------------------------------
    def _plan(self, grid: GridMap) -> PlanResult:
        t0 = time.perf_counter()
        res = self.follower.plan(grid, self.start, self.goal)
        self.plan_time += time.perf_counter() - t0
        return res

    def prepare(self, window: tuple[int, int, int, int]) -> None:
        """Before a flight segment whose camera can only reveal cells in ``window``
        (i0, i1, j0, j1): give the follower a map that bounds the coming query maps from
        below (:meth:`FollowerPlanner.hint_lower_bound`), so it can speed them up.

        In c_max mode that is the c_max map with the unknown cells of the window at
        c_min; in c_min mode the c_min map itself bounds every later map (costs only
        rise as cells are revealed), so it is re-hinted only when the last search needed
        many expansions, i.e. when the revealed costs made the old bound loose.
        """
        if self.mode is Mode.C_MAX:
            self._hint(self.partial.optimistic_bound(self.c_max, window, self.c_min))
        elif self._anticipated:
            self._anticipated = False  # decided by anticipate() for this segment
        else:
            self._hint_c_min_if_stale()

    def anticipate(self) -> None:
        """Before the scout plans its next segment (after :meth:`refresh`): in c_min
        mode, give now the hint that :meth:`prepare` would give at the segment's start.
        It does not depend on the segment's window, and nothing in between changes the
        map or the paths, so it is the same hint; a follower that computes its hints in
        a worker thread (grid A*) then has the scout's planning time as a head start.
        The next :meth:`prepare` leaves the c_min hint alone."""
        if self.mode is Mode.C_MIN:
            self._hint_c_min_if_stale()
            self._anticipated = True

    def _hint_c_min_if_stale(self) -> None:
        if self._cmin_hint_stale():
            self._hint(self.partial.optimistic(self.c_min))

    def _hint(self, grid: GridMap) -> None:
        t0 = time.perf_counter()
        self.follower.hint_lower_bound(grid, self.goal)
        self.plan_time += time.perf_counter() - t0
        self.n_hints += 1
        self._hinted_mode = self.mode

    def _cmin_hint_stale(self) -> bool:
        if self._hinted_mode is not Mode.C_MIN or self.optimistic is None:
            return True
        expansions = self.optimistic.info.get("expansions")
        return expansions is not None and expansions > 20 * max(len(self.optimistic.path), 50)

    def _replan_optimistic(self) -> None:
        grid = self.partial.optimistic(self.c)
        res = self._plan(grid)
        self.n_optimistic_plans += 1
        self._stale = self._deferred = self._held = False
        if res.found:
            self.optimistic = res
            # The cells plan() checked the path on (the same geometry as the truth's).
            self._set_optimistic_cells(self.follower._support_of(self.partial.truth, res.path))
        elif self.follower.capabilities.complete or _disconnected(
            grid.traversable, self._start_cell, self._goal_cell
        ):
            # Proven: a complete follower found none, or no chain of traversable cells
            # (8-connected, corners allowed: a superset of every follower's moves) joins
            # start and goal. Either way no path can exist (Prop. 2).
            self.optimistic = res
            self._set_optimistic_cells(np.empty(0, np.int64))
        else:
            # An incomplete follower (RRT*, PRM*) missed a path that may exist: not a
            # proof. Keep the last path to guide the scout, and re-plan next time.
            self._stale = True
            if self.optimistic is None:
                self.optimistic = res

    def _set_optimistic_cells(self, cells: np.ndarray) -> None:
        self._on_path[self.optimistic_cells] = False
        self.optimistic_cells = cells
        self._on_path[cells] = True

    def _replan_feasible(self) -> None:
        ex = self.partial.explored
        if not (ex[self._start_cell] and ex[self._goal_cell]):
            return  # no feasible path can exist yet
        res = self._plan(self.partial.feasible())
        self.n_feasible_plans += 1
        # A sampling-based follower may return a worse path than it found before on a
        # smaller explored set; the old path stays feasible, so keep the better one.
        if res.found and (self.feasible is None or res.cost < self.upper_bound):
            self.feasible = res
        elif self.feasible is None:
            self.feasible = res

    def _optimistic_change(self, new_cells: np.ndarray, flat: np.ndarray | None = None,
                           costs: np.ndarray | None = None) -> str:
        """What the revealed cells can do to the optimistic path: "none", "elsewhere"
        (only cells cheaper than ``c`` off the path: the path stays valid at its cost, a
        cheaper one may exist) or "path" (a cell of the path changed). ``flat`` and
        ``costs``: the cells' flat indices and true costs, when the caller has them."""
        if self.optimistic is None:
            return "path"
        if new_cells.size == 0:
            return "none"
        c = self.c
        if flat is None or costs is None:
            flat, costs = self._flat_costs(new_cells)
        changed = costs != c
        if not changed.any():
            return "none"
        if self._on_path[flat[changed]].any():
            return "path"
        return "elsewhere" if (costs < c).any() else "none"

    def update(self, new_cells: np.ndarray) -> Verdict | None:
        """Take the newly revealed ``(i, j)`` cells into account; return a verdict or None.

        Follows Alg. 1: no optimistic path -> INFEASIBLE (Prop. 2); the optimistic path
        lies in explored space -> switch c_max to c_min, or OPTIMAL (Cor. 1) in c_min mode.
        A follower that is not complete proves nothing by NOT_FOUND: INFEASIBLE then needs
        start and goal to be disconnected on the optimistic map.
        """
        truth = self.partial.truth
        flat = costs = None
        if new_cells.size:
            # Flat indices and true costs once for the three looks below (a flat gather
            # is several times cheaper than a 2D one, at every camera frame).
            flat, costs = self._flat_costs(new_cells)
            self._check_c_min(new_cells, costs)
        if new_cells.size and truth.traversable.reshape(-1)[flat].any():
            if self.lazy:
                self._feasible_dirty = True
            else:
                self._replan_feasible()
        change = "path" if self._stale else self._optimistic_change(new_cells, flat, costs)
        if change == "path":
            self._cost_memo = None
        if (change == "elsewhere" and self.mode is Mode.C_MAX and self.defer_c_max
                and not self._held):
            self._deferred = True
        elif change != "none" or self._held:  # a held path is re-checked at every frame
            if self.lazy and self.optimistic is not None:
                self._stale = True  # re-planned at the next planning step
            elif self.hold and self._is_witness():
                self._held = self._deferred = True  # re-planned at the next planning step
                self.n_held += 1
            else:
                self._replan_optimistic()
        if self.lazy:
            self._adopt_optimistic()
        return self._check()

    def _is_witness(self) -> bool:
        """True if the optimistic path at hand, or the follower's repair of it where a
        revealed cell cut it, is a witness on the optimistic map of now (see ``hold`` in
        the class notes)."""
        opt = self.optimistic
        cells = self.optimistic_cells
        if opt is None or not opt.found or cells.size == 0:
            return False
        grid = self.partial.optimistic(self.c)
        if np.isfinite(grid.cost.reshape(-1)[cells]).all():
            return self._undercuts(grid, opt.path, cells)
        return self._repair_witness(grid)

    def _undercuts(self, grid: GridMap, path: np.ndarray, cells: np.ndarray) -> bool:
        """True if ``path`` (valid on ``grid``, depending on ``cells``) has a cell
        unexplored and costs less on ``grid`` than the feasible path."""
        if self.partial.explored.reshape(-1)[cells].all():
            return False  # implied by the cost test below, up to rounding
        memo = self._cost_memo
        if memo is not None and memo[0] is path and memo[1] == self.c:
            cost = memo[2]
        else:
            cost = path_cost(grid, path)
            self._cost_memo = (path, self.c, cost)
        return cost < self.upper_bound * (1 - _WITNESS_MARGIN)

    def _repair_witness(self, grid: GridMap) -> bool:
        """The held path is cut: take the follower's repair of it (a detour around the
        cut, :meth:`FollowerPlanner.repair_path`) as the path at hand if that is a
        witness. The path keeps the cost and facts of its last plan: that cost is the
        lower bound, which a detour does not change."""
        opt = self.optimistic
        path = self.follower.repair_path(grid, opt.path)
        if path is None:
            return False
        # A repair is follower output like a plan: checked as one (start and goal
        # cells, on the map, through traversable cells only) before it is held.
        path = self.follower.check_path(grid, path, self._start_cell, self._goal_cell)
        cells = self.follower._support_of(grid, path)
        if not self._undercuts(grid, path, cells):
            return False
        self.optimistic = PlanResult(opt.status, opt.cost, path, 0.0,
                                     {**opt.info, "repaired": True})
        self._set_optimistic_cells(cells)
        self.n_repaired += 1
        return True

    def _flat_costs(self, new_cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The (K, 2) cells' flat indices and true costs (inf where blocked)."""
        truth = self.partial.truth
        flat = new_cells[:, 0] * truth.shape[1] + new_cells[:, 1]
        return flat, truth.cost.reshape(-1)[flat]

    def _check_c_min(self, new_cells: np.ndarray, costs: np.ndarray | None = None) -> None:
        """Raise if a revealed cell is cheaper than ``c_min``: the lower bound (and with it
        every verdict and the re-planning shortcuts above) would not hold. ``costs``: the
        cells' true costs, when the caller has them."""
        if costs is None:
            costs = self._flat_costs(new_cells)[1]
        k = int(np.argmin(costs))
        if costs[k] < self.c_min:
            i, j = (int(v) for v in new_cells[k])
            raise CostBoundError(
                f"cell ({i}, {j}) costs {float(costs[k]):g}, below c_min = {self.c_min:g}: "
                "c_min must not exceed the cheapest follower cost of the map (leave it "
                "unset to take it from the map)")

    def refresh(self) -> Verdict | None:
        """Before the scout plans its next segment: re-plan what was left for it (a c_max
        path kept by ``defer_c_max``; with ``lazy``, a stale optimistic path and the
        feasible path); returns a verdict if that settles one (as :meth:`update`)."""
        replanned = False
        if self._feasible_dirty:
            self._feasible_dirty = False
            self._replan_feasible()
            replanned = True
        if self._deferred or (self.lazy and self._stale):
            self._replan_optimistic()
            replanned = True
        if not replanned:
            return None
        if self.lazy:
            self._adopt_optimistic()
        return self._check()

    def _adopt_optimistic(self) -> None:
        """A current optimistic path that lies in explored space is feasible: take it as
        the feasible path if it is cheaper (its cost on the true map, which agrees with
        the feasible map on every cell it depends on)."""
        opt = self.optimistic
        if self._stale or opt is None or not opt.found or self.optimistic_cells.size == 0:
            return
        if not self.partial.explored.reshape(-1)[self.optimistic_cells].all():
            return
        cost = path_cost(self.partial.truth, opt.path)
        if cost < self.upper_bound:
            self.feasible = PlanResult(opt.status, cost, opt.path, opt.planning_time,
                                       {**opt.info, "adopted": "optimistic"})

    def _check(self) -> Verdict | None:
        """The checks of Alg. 1 on the paths at hand: switch, or a verdict."""
        if (
            self.mode is Mode.C_MAX
            and self.switch_rule == "goal_seen"
            and self.partial.explored[self._goal_cell]
        ):
            self._switch_to_c_min()
        while True:
            if self._stale:
                return None  # the path at hand is from an older map: it proves nothing
            if not self.optimistic.found:
                return Verdict.INFEASIBLE
            if not self.partial.explored.reshape(-1)[self.optimistic_cells].all():
                return None
            if self.mode is Mode.C_MAX:
                self._switch_to_c_min()
                continue
            # The c_min optimistic path is fully explored, hence feasible and optimal.
            if self.optimistic.cost < self.upper_bound:
                self.feasible = self.optimistic
            return Verdict.OPTIMAL

    def _switch_to_c_min(self) -> None:
        self.mode = Mode.C_MIN
        self._hint(self.partial.optimistic(self.c_min))
        self._replan_optimistic()


def _disconnected(traversable: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """True if no 8-connected chain of traversable cells joins cells ``a`` and ``b``."""
    labels, _ = ndimage.label(traversable, structure=np.ones((3, 3), dtype=bool))
    return labels[a] == 0 or labels[a] != labels[b]
