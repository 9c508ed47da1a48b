"""Start and goal of a scene: checks, and defaults for maps that do not give them."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from scoutplan.errors import SceneError
from scoutplan.maps.grid import GridMap

__all__ = ["check_endpoints", "corner_pair", "endpoints"]


def check_endpoints(grid: GridMap, start: tuple[float, float],
                     goal: tuple[float, float]) -> None:
    grid.free_cell_of(*start, what="start")
    grid.free_cell_of(*goal, what="goal")


def corner_pair(grid: GridMap) -> tuple[tuple[float, float], tuple[float, float]]:
    """Traversable cell centres nearest the (xmin, ymin) and (xmax, ymax) corners.

    Both are taken from the largest 4-connected traversable region, so that a path
    between them exists whenever the map has any sizeable free region.
    """
    labels, n = ndimage.label(grid.traversable)
    if n == 0:
        raise SceneError("the map has no traversable cell")
    sizes = np.bincount(labels.ravel())[1:]
    ii, jj = np.nonzero(labels == 1 + int(np.argmax(sizes)))
    h, w = grid.shape
    a = int(np.argmin(ii**2 + jj**2))
    b = int(np.argmin((h - 1 - ii) ** 2 + (w - 1 - jj) ** 2))
    return grid.cell_center(ii[a], jj[a]), grid.cell_center(ii[b], jj[b])


def endpoints(grid: GridMap, start: tuple[float, float] | None,
              goal: tuple[float, float] | None
              ) -> tuple[tuple[float, float], tuple[float, float]]:
    """``(start, goal)`` with a missing one taken from :func:`corner_pair`, both checked."""
    if start is None or goal is None:
        s, g = corner_pair(grid)
        start = s if start is None else start
        goal = g if goal is None else goal
    check_endpoints(grid, start, goal)
    return start, goal
