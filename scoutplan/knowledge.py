"""What the scout has seen: the explored mask over the true map, and the two views the
follower plans on (optimistic and feasible)."""

from __future__ import annotations

import numpy as np

from .maps import GridMap

__all__ = ["PartialMap"]


class PartialMap:
    """The explored part of a true map.

    Parameters
    ----------
    truth : GridMap
        The scene's true map; only cells in :attr:`explored` are ever read from it by
        the planning views.

    Attributes
    ----------
    explored : ndarray of bool, shape (H, W)
        Cells observed so far (the set S^E). Only grows.
    """

    def __init__(self, truth: GridMap) -> None:
        self.truth = truth
        self.explored = np.zeros(truth.shape, dtype=bool)
        self.n_explored = 0

    @property
    def coverage(self) -> float:
        """Explored fraction of all cells, in [0, 1]."""
        return self.n_explored / self.explored.size

    def reveal(self, i0: int, i1: int, j0: int, j1: int) -> np.ndarray:
        """Mark the window ``[i0:i1, j0:j1]`` explored.

        Returns
        -------
        ndarray (K, 2)
            The ``(i, j)`` cells that were new.
        """
        win = self.explored[i0:i1, j0:j1]
        new = np.argwhere(~win)
        if new.size:
            win[...] = True
            new += (i0, j0)
            self.n_explored += len(new)
        return new

    def optimistic(self, c: float) -> GridMap:
        """The map completed with cost ``c`` on every unknown cell (unknown = traversable)."""
        cost = np.where(self.explored, self.truth.cost, c)
        trav = ~self.explored | self.truth.traversable
        return GridMap._trusted(cost, trav, self.truth.resolution, self.truth.origin)

    def feasible(self) -> GridMap:
        """The map restricted to explored and traversable cells (unknown = blocked)."""
        trav = self.explored & self.truth.traversable
        cost = np.where(trav, self.truth.cost, np.inf)
        return GridMap._trusted(cost, trav, self.truth.resolution, self.truth.origin)
