"""OMPL problem pieces for a cost map: state space, validity, motion validator, objective.

Built lazily inside the worker process (see :mod:`scoutplan.planners.ompl_guard`) so that
merely importing a planner does not import OMPL: a 2D real-vector state space over the
map's world bounds, a state validity checker on the traversable mask, a motion validator
that checks a whole motion with one compiled :func:`~scoutplan.maps.segment_cost` call,
and an optimization objective whose ``motionCost`` is that same integral, with the
admissible cost-to-go heuristic ``distance * c_min``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from scoutplan.maps import _BORDER_EPS, segment_cost

from .ompl_options import ompl_seed

__all__ = ["MapProblem", "inline_seed", "make_map_problem", "ompl_modules"]

_OMPL: dict[str, Any] = {}


def ompl_modules() -> tuple[Any, Any, Any]:
    """``(ompl.base, ompl.geometric, ompl.util)``, imported on first use, Info logs off."""
    if not _OMPL:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou

        ou.setLogLevel(ou.LogLevel.LOG_WARN)
        _OMPL.update(ob=ob, og=og, ou=ou)
    return _OMPL["ob"], _OMPL["og"], _OMPL["ou"]


@dataclass
class MapProblem:
    """OMPL objects of one planning problem on a cost map (worker side).

    Attributes
    ----------
    space, si, pdef, objective
        The real-vector state space over the map's world bounds, its space information
        (validity from ``traversable``, motions checked by :func:`segment_cost`), the
        problem definition (start, goal) and the line-integral objective.
    keep : list
        Python objects OMPL holds raw pointers to; kept alive with the problem.
    """

    space: Any
    si: Any
    pdef: Any | None
    objective: Any | None
    keep: list[Any] = field(default_factory=list)


def make_map_problem(
    cost: np.ndarray,
    traversable: np.ndarray,
    resolution: float,
    origin: tuple[float, float],
    start: tuple[float, float] | None,
    goal: tuple[float, float] | None,
    *,
    map_validity: bool = True,
    cell_units: bool = False,
) -> MapProblem:
    """Build the OMPL space, validity, motion validator and objective for a cost map.

    Parameters
    ----------
    cost, traversable, resolution, origin
        The map's arrays and geometry (``cost`` is inf on blocked cells).
    start, goal : (float, float) or None
        World coordinates; both None builds a space without a problem definition.
    map_validity : bool
        False installs OMPL's C++ all-valid checker instead of the map's (a purely
        geometric roadmap, weighted by the caller; no Python callbacks at all).
    cell_units : bool
        State coordinates in cells (``u = (x - ox) / r``, ``v = (y - oy) / r``) instead
        of metres; ``start`` and ``goal`` are still given in metres. Costs stay in
        cost * metres. The callbacks then pass states to :func:`segment_cost` as they
        are: on map_112 that made each motion-cost callback ~40 % cheaper (4.7 -> 2.6 µs),
        and the callbacks are most of RRT*'s time.
    """
    ob, _, _ = ompl_modules()
    h, w = cost.shape
    r = float(resolution)
    ox, oy = float(origin[0]), float(origin[1])
    cost = np.ascontiguousarray(cost, dtype=np.float64)
    trav = np.ascontiguousarray(traversable, dtype=np.bool_)
    eps = _BORDER_EPS
    c_min = float(cost.min())

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    if cell_units:
        bounds.setLow(0, 0.0)
        bounds.setHigh(0, float(w))
        bounds.setLow(1, 0.0)
        bounds.setHigh(1, float(h))
    else:
        bounds.setLow(0, ox)
        bounds.setHigh(0, ox + w * r)
        bounds.setLow(1, oy)
        bounds.setHigh(1, oy + h * r)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    keep: list[Any] = [bounds]

    if not map_validity:
        checker = ob.AllValidStateValidityChecker(si)
        si.setStateValidityChecker(checker)
        keep.append(checker)
        si.setup()
        return MapProblem(space, si, None, None, keep)

    def is_valid(s: Any) -> bool:
        # Cell lookup; the sampler's upper bound x = ox + w*r is outside the half-open map.
        j = math.floor((s[0] - ox) / r)
        i = math.floor((s[1] - oy) / r)
        return 0 <= i < h and 0 <= j < w and bool(trav[i, j])

    # checkMotion and motionCost below spell out the same segment_cost call on purpose:
    # they run once per motion inside OMPL's loop, and a shared Python helper measured
    # 50-70 ms slower per 3000-iteration RRT* plan (one more Python frame per motion).
    class MapMotionValidator(ob.MotionValidator):
        """A motion is valid iff its line integral is finite: one compiled call."""

        def checkMotion(self, s1: Any, s2: Any) -> bool:  # noqa: N802 (OMPL's name)
            return (
                segment_cost(
                    cost,
                    (s1[0] - ox) / r,
                    (s1[1] - oy) / r,
                    (s2[0] - ox) / r,
                    (s2[1] - oy) / r,
                    eps,
                )
                < math.inf
            )

    gx, gy = goal if goal is not None else (ox, oy)

    class LineIntegralObjective(ob.OptimizationObjective):
        """Q_F: the exact integral of the piecewise-constant cost along each motion."""

        def stateCost(self, s: Any) -> Any:  # noqa: N802
            j = min(max(math.floor((s[0] - ox) / r), 0), w - 1)
            i = min(max(math.floor((s[1] - oy) / r), 0), h - 1)
            return ob.Cost(float(cost[i, j]))

        def motionCost(self, s1: Any, s2: Any) -> Any:  # noqa: N802
            return ob.Cost(
                r
                * segment_cost(
                    cost,
                    (s1[0] - ox) / r,
                    (s1[1] - oy) / r,
                    (s2[0] - ox) / r,
                    (s2[1] - oy) / r,
                    eps,
                )
            )

        def isSymmetric(self) -> bool:  # noqa: N802
            # The integral does not depend on direction; saying so lets RRT* reuse each
            # neighbour's motion cost when rewiring (it halves the Python callbacks).
            return True

        def motionCostHeuristic(self, s1: Any, s2: Any) -> Any:  # noqa: N802
            return ob.Cost(c_min * math.hypot(s1[0] - s2[0], s1[1] - s2[1]))

        def costToGo(self, s: Any, g: Any) -> Any:  # noqa: N802
            return ob.Cost(c_min * math.hypot(s[0] - gx, s[1] - gy))

    if cell_units:
        return _cell_problem(ob, space, si, keep, cost, trav, r, ox, oy, c_min, start, goal)
    si.setStateValidityChecker(is_valid)
    mv = MapMotionValidator(si)
    si.setMotionValidator(mv)
    si.setup()
    keep += [is_valid, mv]
    pdef = None
    obj = LineIntegralObjective(si)
    if start is not None and goal is not None:
        pdef = ob.ProblemDefinition(si)
        s0 = space.allocState()
        s0[0], s0[1] = float(start[0]), float(start[1])
        s1 = space.allocState()
        s1[0], s1[1] = float(goal[0]), float(goal[1])
        # The default threshold (machine epsilon) means only the exact goal state ends a
        # path, so paths end exactly at the goal; RRT*'s goal bias samples it.
        pdef.setStartAndGoalStates(s0, s1)
        pdef.setOptimizationObjective(obj)
        keep += [s0, s1]
    keep.append(obj)
    return MapProblem(space, si, pdef, obj, keep)





def _cell_problem(ob: Any, space: Any, si: Any, keep: list[Any], cost: np.ndarray,
                  trav: np.ndarray, r: float, ox: float, oy: float, c_min: float,
                  start: tuple[float, float] | None, goal: tuple[float, float] | None
                  ) -> MapProblem:
    """The callbacks of :func:`make_map_problem` for states in cell units."""
    h, w = cost.shape
    eps = _BORDER_EPS

    def is_valid(s: Any) -> bool:
        j = math.floor(s[0])
        i = math.floor(s[1])
        return 0 <= i < h and 0 <= j < w and bool(trav[i, j])

    class MapMotionValidator(ob.MotionValidator):
        def checkMotion(self, s1: Any, s2: Any) -> bool:  # noqa: N802 (OMPL's name)
            return segment_cost(cost, s1[0], s1[1], s2[0], s2[1], eps) < math.inf

    gu, gv = ((goal[0] - ox) / r, (goal[1] - oy) / r) if goal is not None else (0.0, 0.0)
    cr = c_min * r

    class LineIntegralObjective(ob.OptimizationObjective):
        def stateCost(self, s: Any) -> Any:  # noqa: N802
            j = min(max(math.floor(s[0]), 0), w - 1)
            i = min(max(math.floor(s[1]), 0), h - 1)
            return ob.Cost(float(cost[i, j]))

        def motionCost(self, s1: Any, s2: Any) -> Any:  # noqa: N802
            return ob.Cost(r * segment_cost(cost, s1[0], s1[1], s2[0], s2[1], eps))

        def isSymmetric(self) -> bool:  # noqa: N802
            return True

        def motionCostHeuristic(self, s1: Any, s2: Any) -> Any:  # noqa: N802
            return ob.Cost(cr * math.hypot(s1[0] - s2[0], s1[1] - s2[1]))

        def costToGo(self, s: Any, g: Any) -> Any:  # noqa: N802
            return ob.Cost(cr * math.hypot(s[0] - gu, s[1] - gv))

    si.setStateValidityChecker(is_valid)
    mv = MapMotionValidator(si)
    si.setMotionValidator(mv)
    si.setup()
    keep += [is_valid, mv]
    obj = LineIntegralObjective(si)
    pdef = None
    if start is not None and goal is not None:
        pdef = ob.ProblemDefinition(si)
        s0 = space.allocState()
        s0[0], s0[1] = (float(start[0]) - ox) / r, (float(start[1]) - oy) / r
        s1 = space.allocState()
        s1[0], s1[1] = gu, gv
        pdef.setStartAndGoalStates(s0, s1)
        pdef.setOptimizationObjective(obj)
        keep += [s0, s1]
    keep.append(obj)
    return MapProblem(space, si, pdef, obj, keep)


_inline_seeded: list[int] = []


def inline_seed(seed: int) -> None:
    """Seed OMPL in this process (inline mode), once: OMPL ignores (and complains about)
    any later ``setSeed``, so later calls keep the first seed's stream."""
    _, _, ou = ompl_modules()
    if not _inline_seeded:
        ou.RNG.setSeed(ompl_seed(seed))
        _inline_seeded.append(seed)

