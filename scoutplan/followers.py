"""The follower interface and the registry of follower planners.

A follower planner turns ``(map, start, goal)`` into a :class:`PlanResult`. Implementations
live outside this module (``planners/`` for the built-in ones, any package through the
``scoutplan.followers`` entry point group) and are found by name, lazily, so that OMPL is
imported only when an OMPL follower is asked for.
"""

from __future__ import annotations

import abc
import enum
import importlib
import inspect
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Any, ClassVar

import numpy as np

from scoutplan._text import did_you_mean
from scoutplan.errors import FollowerOutputError, PlanningError, UnknownNameError
from scoutplan.maps.grid import GridMap, path_cells, path_cost

__all__ = [
    "Capabilities",
    "FollowerPlanner",
    "PlanResult",
    "PlanStatus",
    "list_followers",
    "make_follower",
    "register_follower",
]

ENTRY_POINT_GROUP = "scoutplan.followers"


class PlanStatus(enum.Enum):
    """Outcome of one planning request."""

    FOUND = "found"
    """A path from start to goal was found; ``cost`` is finite."""
    NOT_FOUND = "not_found"
    """No path: proven unreachable (complete planners) or none found within the budget."""


@dataclass(frozen=True)
class PlanResult:
    """What a follower returns.

    Attributes
    ----------
    status : PlanStatus
    cost : float
        ``path_cost(map, path)``: line integral of the cost along ``path`` (cost * m);
        ``math.inf`` when NOT_FOUND.
    path : numpy.ndarray, shape (N, 2)
        World ``(x, y)`` from start to goal; shape (0, 2) when NOT_FOUND.
    planning_time : float
        Wall seconds spent in :meth:`FollowerPlanner.plan`.
    info : Mapping
        Planner-specific facts (expansions, iterations, the reason for NOT_FOUND, ...).
    """

    status: PlanStatus
    cost: float
    path: np.ndarray
    planning_time: float = 0.0
    info: Mapping[str, Any] = field(default_factory=dict)

    @property
    def found(self) -> bool:
        """True if a path was found."""
        return self.status is PlanStatus.FOUND

    @classmethod
    def not_found(cls, reason: str, **info: Any) -> PlanResult:
        """A NOT_FOUND result with ``info["reason"] = reason``."""
        return cls(
            PlanStatus.NOT_FOUND, math.inf, np.empty((0, 2)), info={"reason": reason, **info}
        )


@dataclass(frozen=True)
class Capabilities:
    """What a follower planner promises, as data the scout and experiments can read.

    Attributes
    ----------
    optimal : bool
        Returns the exact optimum of its own problem (e.g. grid A*); False for
        asymptotically optimal planners (RRT*, PRM*).
    complete : bool
        NOT_FOUND is a proof that no path exists (not just an exhausted budget).
    deterministic : bool
        The same input gives the same path without a seed.
    anytime : bool
        Improves its answer with more time (takes ``time_limit``/``iterations``).
    reuses_work : bool
        Keeps state between calls on maps of the same geometry (e.g. a roadmap).
    """

    optimal: bool
    complete: bool
    deterministic: bool
    anytime: bool = False
    reuses_work: bool = False


class FollowerPlanner(abc.ABC):
    """Base class of every follower planner.

    Subclasses implement :meth:`_plan` and set :attr:`capabilities`. :meth:`plan` checks
    the request (start and goal inside the map, on traversable cells), times the call,
    and scores the returned path with :func:`scoutplan.path_cost`, so every follower's
    cost means the same thing.
    """

    name: ClassVar[str] = "follower"
    capabilities: ClassVar[Capabilities]
    options_class: ClassVar[type | None] = None
    """Optional frozen dataclass of the planner's options; :func:`make_follower` checks
    option names against its fields (with a "did you mean")."""

    def plan(
        self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float]
    ) -> PlanResult:
        """Minimum-cost path from ``start`` to ``goal`` (world metres) on ``grid``.

        What :meth:`_plan` returns is checked before it becomes a FOUND result (see
        :meth:`check_path`): an episode's bounds and verdicts rest on it, so a follower
        that breaks its contract raises instead of producing a false proof.

        Raises
        ------
        PlanningError
            If ``grid`` is not a GridMap, or start/goal lie outside it or on blocked cells.
        FollowerOutputError
            If the follower returned a path that is not a valid path of this request
            (one line naming the follower and the fault).
        """
        if not isinstance(grid, GridMap):
            raise PlanningError(f"grid must be a GridMap, got {type(grid).__name__}")
        sx, sy = _point(start, "start")
        gx, gy = _point(goal, "goal")
        start_cell = grid.free_cell_of(sx, sy, "start")
        goal_cell = grid.free_cell_of(gx, gy, "goal")
        t0 = time.perf_counter()
        raw, info = self._plan(grid, (sx, sy), (gx, gy))
        elapsed = time.perf_counter() - t0
        if raw is None:
            return PlanResult(
                PlanStatus.NOT_FOUND, math.inf, np.empty((0, 2)), elapsed, dict(info)
            )
        cost = self._known_cost(grid, raw)  # before any copy: it may match by identity
        path = self.check_path(grid, raw, start_cell, goal_cell)
        if cost is None:
            cost = path_cost(grid, path)
        if not (isinstance(cost, (float, int)) and math.isfinite(cost) and cost >= 0):
            raise self._fault(f"a path of cost {cost!r} (a FOUND path costs a finite "
                              "amount >= 0; inf means it crosses a blocked cell or leaves "
                              "the map)")
        return PlanResult(PlanStatus.FOUND, float(cost), path, elapsed, dict(info))

    def check_path(self, grid: GridMap, path: Any, start_cell: tuple[int, int],
                   goal_cell: tuple[int, int]) -> np.ndarray:
        """``path`` as a contiguous (N, 2) float array if it is a path of this follower
        on ``grid`` from ``start_cell`` to ``goal_cell``; else :class:`FollowerOutputError`.

        Checked: an (N, 2) array of finite numbers, N >= 1; every vertex inside the
        map's closed extent (so every segment is); ``path[0]`` in the start cell and
        ``path[-1]`` in the goal cell; every cell of :meth:`support_cells` traversable on
        ``grid`` (the follower's own motion rules, grid A*'s corner rule among them).
        :meth:`plan` adds that its cost is finite, which holds exactly when no piece of
        positive length runs through a blocked cell. The support cells of the last
        checked path are kept, so that a follower returning the same path again (grid
        A*, while nothing on it changed) is checked without recomputing them.
        """
        try:
            p = np.ascontiguousarray(path, dtype=np.float64)
        except (TypeError, ValueError):
            raise self._fault(f"a path that is not an array of numbers ({type(path).__name__})"
                              ) from None
        if p.ndim != 2 or p.shape[1] != 2 or p.shape[0] < 1:
            raise self._fault(f"a path of shape {p.shape}, not (N, 2) with N >= 1")
        if not np.isfinite(p).all():
            raise self._fault("a path with NaN or infinite coordinates")
        xmin, ymin, xmax, ymax = grid.bounds
        outside = ((p[:, 0] < xmin) | (p[:, 0] > xmax) | (p[:, 1] < ymin) | (p[:, 1] > ymax))
        if outside.any():
            k = int(np.argmax(outside))
            raise self._fault(f"a path whose vertex {k} ({p[k, 0]:g}, {p[k, 1]:g}) lies "
                              f"outside the map [{xmin:g}, {xmax:g}] x [{ymin:g}, {ymax:g}]")
        for end, want, what in ((0, start_cell, "start"), (-1, goal_cell, "goal")):
            got = _cell_clamped(grid, p[end])
            if got != tuple(want):
                raise self._fault(
                    f"a path whose {'first' if end == 0 else 'last'} vertex "
                    f"({p[end, 0]:g}, {p[end, 1]:g}) is in cell {list(got)}, not in the "
                    f"{what} cell {list(want)}")
        _check_cells(self, grid, self._support_of(grid, p, raw=path))
        return p

    def _support_of(self, grid: GridMap, p: np.ndarray, raw: Any = None) -> np.ndarray:
        """:meth:`support_cells` of ``p``, kept for the last path checked: a follower
        that returns the same path again (grid A*, while nothing on it changed), and the
        episode asking for the cells of the path just checked, do not recompute them.
        A kept entry is used only for the same array, unchanged, on the same geometry."""
        geometry = (grid.shape, grid.resolution, grid.origin)
        memo = self._checked_memo
        if (memo is not None and (p is memo[1] or (raw is not None and raw is memo[0]))
                and memo[3] == geometry and np.array_equal(memo[2], p)):
            return memo[4]
        cells = np.asarray(self.support_cells(grid, p), dtype=np.int64).reshape(-1)
        self._checked_memo = (raw, p, p.copy(), geometry, cells)
        return cells

    _checked_memo: tuple[Any, np.ndarray, np.ndarray, tuple[Any, ...], np.ndarray] | None = None

    def _fault(self, what: str) -> FollowerOutputError:
        return FollowerOutputError(f"follower {self.name!r} ({type(self).__module__}."
                                   f"{type(self).__qualname__}) returned {what}")

    @property
    def reproducible(self) -> bool:
        """True if this follower's answers depend only on its inputs, options and seed,
        never on the machine's speed or load (no wall-clock budget, no timeout that can
        change a result). Run records copy it into ``reproducible``. The default is
        True; a follower with a wall-clock budget in force says False."""
        return True

    def support_cells(self, grid: GridMap, path: np.ndarray) -> np.ndarray:
        """Flat indices ``i*W + j`` of the cells whose cost and traversability a path of
        this follower depends on: the cells it runs through, plus any cell its motion
        rules look at (grid A* without corner cutting: both cells beside a diagonal step).

        The scout declares a path feasible only when all of these are explored.
        """
        return path_cells(grid, path)

    def repair_path(self, grid: GridMap, path: np.ndarray) -> np.ndarray | None:
        """Optional: a path of this follower's motion model on ``grid`` that keeps
        ``path`` where it is still valid and goes around where it is not, or None. The
        scout uses it to keep a cheap witness (see ``hold`` in
        :class:`scoutplan.core.verdict.FollowerSide`) instead of re-planning; it need not be
        optimal, only valid. The default repairs nothing."""
        return None

    def hint_lower_bound(self, grid: GridMap, goal: tuple[float, float]) -> None:
        """Optional speed hint: later query maps will likely have costs elementwise >=
        ``grid``'s (same geometry, same goal). A follower may precompute from it (grid A*
        keeps the exact cost-to-goal as its heuristic) but must still return the optimum
        of each query if the promise fails. The default ignores the hint."""
        return None

    def _known_cost(self, grid: GridMap, path: np.ndarray) -> float | None:
        """Optional: ``path_cost(grid, path)`` for the path :meth:`_plan` just returned,
        if the follower knows it to the last bit without the line integral (grid A*
        returning its last path again, on cells whose costs did not change); None lets
        :meth:`plan` compute it. The default knows nothing."""
        return None

    @abc.abstractmethod
    def _plan(
        self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float]
    ) -> tuple[np.ndarray | None, Mapping[str, Any]]:
        """Return ``(path or None, info)``; start and goal are already validated."""


def _cell_clamped(grid: GridMap, xy: np.ndarray) -> tuple[int, int]:
    """The cell holding a point of the map's closed extent (the far borders belong to
    the last row and column, as in :meth:`GridMap.cell_of`)."""
    h, w = grid.shape
    r = grid.resolution
    j = min(int((xy[0] - grid.origin[0]) // r), w - 1)
    i = min(int((xy[1] - grid.origin[1]) // r), h - 1)
    return i, j


def _check_cells(follower: FollowerPlanner, grid: GridMap, cells: np.ndarray) -> None:
    """Raise if a support cell is off the map or not traversable on ``grid``."""
    h, w = grid.shape
    if cells.size and (cells.min() < 0 or cells.max() >= h * w):
        raise follower._fault("support cells outside the map (support_cells)")
    blocked = ~grid.traversable.reshape(-1)[cells]
    if blocked.any():
        i, j = divmod(int(cells[int(np.argmax(blocked))]), w)
        raise follower._fault(f"a path through cell [{i}, {j}], which is not traversable "
                              "on the map it was given")


def _point(p: Any, what: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in p)
    except (TypeError, ValueError):
        raise PlanningError(f"{what} must be a pair of numbers (x, y), got {p!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise PlanningError(f"{what} ({x}, {y}) is not finite")
    return x, y


# -- registry ---------------------------------------------------------------------------
Factory = Callable[..., FollowerPlanner]

# name -> factory or "module:attribute" (imported on first use).
_REGISTRY: dict[str, Factory | str] = {
    "grid_astar": "scoutplan.planners.grid_astar:GridAStar",
    "ompl_rrtstar": "scoutplan.planners.ompl_rrtstar:OMPLRRTStar",
    "ompl_prmstar": "scoutplan.planners.ompl_prmstar:OMPLPRMStar",
    "rrtstar": "scoutplan.planners.rrtstar:RRTStar",
}
_entry_points_loaded = False


def _load_entry_points() -> None:
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        _REGISTRY.setdefault(ep.name, ep.value)


def register_follower(name: str, factory: Factory | str, *, overwrite: bool = False) -> None:
    """Make a follower planner available to :func:`make_follower` under ``name``.

    Parameters
    ----------
    name : str
        lower_snake name, e.g. ``"my_dstar"``.
    factory : callable or str
        ``factory(**options) -> FollowerPlanner`` (a class works), or a lazy
        ``"package.module:attribute"`` string imported on first use.
    overwrite : bool
        Replace an existing registration instead of raising.

    Raises
    ------
    PlanningError
        If the name is malformed or taken (and ``overwrite`` is False).
    """
    if not isinstance(name, str) or not name.isidentifier() or name.lower() != name:
        raise PlanningError(f"follower name must be a lower_snake identifier, got {name!r}")
    if not (callable(factory) or (isinstance(factory, str) and ":" in factory)):
        raise PlanningError(
            f"factory for {name!r} must be callable or a 'module:attribute' string"
        )
    _load_entry_points()
    if name in _REGISTRY and not overwrite:
        raise PlanningError(f"follower {name!r} is already registered (pass overwrite=True)")
    _REGISTRY[name] = factory


def list_followers() -> list[str]:
    """Names of every registered follower (built-in and entry points), sorted."""
    _load_entry_points()
    return sorted(_REGISTRY)


def _resolve(name: str) -> Factory:
    _load_entry_points()
    if name not in _REGISTRY and is_import_path(name):
        # "package.module:Class": a follower used without registering it (sweep configs,
        # --follower); imported here like a lazy registration.
        _REGISTRY[name] = name
    if name not in _REGISTRY:
        raise UnknownNameError(
            f"unknown follower {name!r}{did_you_mean(name, _REGISTRY)} "
            f"(known: {', '.join(sorted(_REGISTRY))})"
        )
    factory = _REGISTRY[name]
    if isinstance(factory, str):
        module_name, _, attr = factory.partition(":")
        try:
            factory = getattr(importlib.import_module(module_name), attr)
        except (ImportError, AttributeError) as e:
            raise PlanningError(f"follower {name!r} cannot be loaded from {factory!r}: {e}") from e
        _REGISTRY[name] = factory
    return factory


def is_import_path(name: Any) -> bool:
    """``"package.module:attribute"`` (dotted identifiers on both sides of one colon)."""
    if not isinstance(name, str) or name.count(":") != 1:
        return False
    module, attr = name.split(":")
    return all(p.isidentifier() for p in module.split(".")) and attr.isidentifier()


def _check_option_names(name: str, factory: Factory, options: dict[str, Any]) -> None:
    """Name an unknown option (with a suggestion) before the factory's own TypeError."""
    fields = getattr(getattr(factory, "options_class", None), "__dataclass_fields__", None)
    if fields is not None:
        known = list(fields)
    else:
        try:
            params = inspect.signature(factory).parameters
        except (TypeError, ValueError):  # not introspectable: leave it to the factory
            return
        if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
            return
        known = [k for k, p in params.items() if p.kind is not inspect.Parameter.VAR_POSITIONAL]
    for key in options:
        if key not in known:
            raise PlanningError(
                f"unknown option {key!r} for follower {name!r}{did_you_mean(key, known)} "
                f"(options: {', '.join(known) or 'none'})"
            )


def make_follower(name: str, **options: Any) -> FollowerPlanner:
    """Build the follower registered as ``name`` with its options.

    ``name`` may also be an import path ``"package.module:Class"`` of an unregistered
    follower (a factory or FollowerPlanner subclass); it is imported on first use.

    Raises
    ------
    UnknownNameError
        For an unregistered name, with a "did you mean" suggestion.
    PlanningError
        For options the planner rejects (unknown names or bad values).

    Examples
    --------
    >>> f = make_follower("grid_astar", corner_cutting=False)
    >>> f.capabilities.optimal
    True
    """
    factory = _resolve(name)
    _check_option_names(name, factory, options)
    try:
        follower = factory(**options)
    except TypeError as e:
        raise PlanningError(f"bad options for follower {name!r}: {e}") from None
    if not isinstance(follower, FollowerPlanner):
        raise PlanningError(f"factory for {name!r} returned {type(follower).__name__}, "
                            "not a FollowerPlanner")
    return follower
