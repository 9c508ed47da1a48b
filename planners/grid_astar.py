"""Grid A*: the exact 8-connected optimum between cell centres."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from scoutplan.errors import PlanningError
from scoutplan.followers import Capabilities, FollowerPlanner
from scoutplan.maps import GridMap

from ._grid_search import astar

__all__ = ["GridAStar", "GridAStarOptions"]


@dataclass(frozen=True)
class GridAStarOptions:
    """Options of :class:`GridAStar`.

    Attributes
    ----------
    corner_cutting : bool
        Allow a diagonal step past a blocked orthogonal neighbour. Default False: a
        diagonal needs both orthogonal neighbours traversable (the MovingAI rule).
    """

    corner_cutting: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.corner_cutting, bool):
            raise PlanningError(
                f"corner_cutting must be True or False, got {self.corner_cutting!r}"
            )


class GridAStar(FollowerPlanner):
    """A* over the 8-connected grid of cell centres (Hart, Nilsson, Raphael 1968).

    Edge a->b costs ``r * d * (C[a] + C[b]) / 2``, ``d`` in {1, sqrt(2)}; the heuristic is
    the octile distance times the map's smallest cost, admissible and consistent, so the
    first expansion of the goal is optimal. Complete: NOT_FOUND means the goal cell is
    unreachable on the 8-connected graph.

    Parameters
    ----------
    corner_cutting : bool
        See :class:`GridAStarOptions`.
    """

    name = "grid_astar"
    capabilities = Capabilities(optimal=True, complete=True, deterministic=True)

    def __init__(self, corner_cutting: bool = False) -> None:
        self.options = GridAStarOptions(corner_cutting=corner_cutting)

    def _plan(
        self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float]
    ) -> tuple[np.ndarray | None, Mapping[str, Any]]:
        si, sj = grid.cell_of(*start)
        gi, gj = grid.cell_of(*goal)
        cost, cells, expansions = astar(
            grid.cost, si, sj, gi, gj, self.options.corner_cutting, grid.resolution, grid.c_min
        )
        info = {"expansions": int(expansions), "graph_cost": float(cost)}
        if not np.isfinite(cost):
            return None, {**info, "reason": "goal unreachable on the 8-connected grid"}
        return grid.cells_to_world(cells), info

    def __repr__(self) -> str:
        return f"GridAStar(corner_cutting={self.options.corner_cutting})"
