"""What the scout has seen: the explored mask over the true map, and the two views the
follower plans on (optimistic and feasible)."""

from __future__ import annotations

import sys
from collections.abc import Hashable

import numba
import numpy as np

from scoutplan.maps.grid import CellLog, GridMap, Lineage

__all__ = ["PartialMap"]


@numba.njit(cache=True)
def _slice_end(k: int, n: int) -> int:
    """Where a slice bound ``k`` falls on an axis of length ``n`` (Python's rule)."""
    if k < 0:
        k += n
    return min(max(k, 0), n)


@numba.njit(cache=True)
def _reveal_window(explored: np.ndarray, i0: int, i1: int, j0: int, j1: int
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Set ``explored[i0:i1, j0:j1]`` and return the cells that were not, in row-major
    order (``np.argwhere``'s), as (K, 2) ``(i, j)`` and as flat ``i * W + j`` indices.
    One pass over the window: the NumPy version (argwhere, offset, flat indices) cost
    about ten times more per camera frame."""
    h, w = explored.shape
    i0, i1 = _slice_end(i0, h), _slice_end(i1, h)
    j0, j1 = _slice_end(j0, w), _slice_end(j1, w)
    n = max(i1 - i0, 0) * max(j1 - j0, 0)
    new = np.empty((n, 2), dtype=np.int64)
    flat = np.empty(n, dtype=np.int64)
    k = 0
    for i in range(i0, i1):
        for j in range(j0, j1):
            if not explored[i, j]:
                explored[i, j] = True
                new[k, 0] = i
                new[k, 1] = j
                flat[k] = i * w + j
                k += 1
    return new[:k].copy(), flat[:k].copy()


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
    log : CellLog
        The flat cells of every non-empty :meth:`reveal`, one batch each: the views are
        built incrementally from it and carry a :class:`~scoutplan.maps.grid.Lineage` on it.

    Notes
    -----
    Every view is a read-only array nobody else holds (a follower may keep earlier ones
    to compare with), and the same map is returned while nothing new was revealed: the
    scout asks for views at every camera frame. A new view is built without a
    whole-map pass when it can be: the arrays of an older view of its kind that nothing
    outside this object references any more (Python's reference count says so) are
    brought forward by writing only the cells revealed since that view; only when every
    older array is still held is the previous view copied. On a 2560 x 1920 map a copy
    is ~45 MB per view and frame.
    """

    _MAX_SPARE = 4  # unreferenced view arrays kept for reuse, over all kinds

    def __init__(self, truth: GridMap) -> None:
        self.truth = truth
        self.explored = np.zeros(truth.shape, dtype=bool)
        self.n_explored = 0
        self.log = CellLog()
        # kind -> the latest view of that kind (its lineage says when it was built).
        self._views: dict[Hashable, GridMap] = {}
        # Arrays of views built so far, [kind, version, cost, traversable], oldest first;
        # one is reused once only this list references it (see _spare).
        self._pool: list[list] = []
        probe = [None, 0, np.empty(0), np.empty(0)]
        self._unheld = sys.getrefcount(probe[2])  # the count of an array only _pool holds

    @property
    def coverage(self) -> float:
        """Explored fraction of all cells, in [0, 1]."""
        return self.n_explored / self.explored.size

    @property
    def free_coverage(self) -> float:
        """Explored fraction of the follower-traversable cells, in [0, 1] (the paper's
        "explored free space" of the box scenes); 1 on a map without free cells."""
        free = self.truth.traversable
        n_free = int(free.sum())
        return float((self.explored & free).sum() / n_free) if n_free else 1.0

    def reveal(self, i0: int, i1: int, j0: int, j1: int) -> np.ndarray:
        """Mark the window ``[i0:i1, j0:j1]`` explored.

        Returns
        -------
        ndarray (K, 2)
            The ``(i, j)`` cells that were new.
        """
        new, flat = _reveal_window(self.explored, i0, i1, j0, j1)
        if new.size:
            self.n_explored += len(new)
            self.log.append(flat)
        return new

    def optimistic(self, c: float) -> GridMap:
        """The map completed with cost ``c`` on every unknown cell (unknown = traversable)."""
        return self._view(("optimistic", float(c)), float(c))

    def feasible(self) -> GridMap:
        """The map restricted to explored and traversable cells (unknown = blocked)."""
        return self._view(("feasible",), np.inf)

    def optimistic_bound(self, c: float, window: tuple[int, int, int, int],
                         c_low: float) -> GridMap:
        """:meth:`optimistic` with cost ``c_low`` (<= every true cost) on the unknown
        cells of ``window`` (i0, i1, j0, j1): a map that bounds from below every later
        ``optimistic(c)`` while only that window is revealed."""
        view = self.optimistic(c)
        i0, i1, j0, j1 = window
        w = self.truth.shape[1]
        ii, jj = np.nonzero(~self.explored[i0:i1, j0:j1])
        extra = (ii + i0) * w + (jj + j0)
        cost = view.cost.copy()
        cost.reshape(-1)[extra] = c_low
        lineage = Lineage(self.log, view.lineage.kind, view.lineage.version, extra)
        t = self.truth
        return GridMap._trusted(cost, view.traversable, t.resolution, t.origin, lineage)

    def _view(self, kind: Hashable, unknown_cost: float) -> GridMap:
        """The latest map of ``kind``: true costs on explored cells, ``unknown_cost`` on
        the others (traversable unless inf)."""
        last = self._views.get(kind)
        version = self.log.version
        if last is not None and last.lineage.version == version:
            return last
        t = self.truth
        entry = None if last is None else self._spare(kind)
        if last is None:
            cost = np.where(self.explored, t.cost, unknown_cost)
            trav = np.where(self.explored, t.traversable, unknown_cost != np.inf)
        elif entry is not None:
            # An older view's arrays that nobody holds: only the cells revealed since
            # that view differ from the new one (they now show the truth, inf where
            # blocked), in both arrays.
            cost, trav = entry[2], entry[3]
            cost.flags.writeable = trav.flags.writeable = True
            new = self.log.between(entry[1], version)
            cost.reshape(-1)[new] = t.cost.reshape(-1)[new]
            trav.reshape(-1)[new] = t.traversable.reshape(-1)[new]
        else:
            # Likewise from a copy of the last view (every older array is still held).
            new = self.log.between(last.lineage.version, version)
            cost = last.cost.copy()
            trav = last.traversable.copy()
            cost.reshape(-1)[new] = t.cost.reshape(-1)[new]
            trav.reshape(-1)[new] = t.traversable.reshape(-1)[new]
        if entry is None:
            entry = [kind, version, cost, trav]
        else:
            self._pool.remove(entry)
            entry[1] = version
        self._pool.append(entry)
        del cost, trav  # local references would make the arrays look held
        self._trim()
        view = GridMap._trusted(entry[2], entry[3], t.resolution, t.origin,
                                Lineage(self.log, kind, version))
        self._views[kind] = view
        return view

    def _unreferenced(self, entry: list) -> bool:
        return (sys.getrefcount(entry[2]) <= self._unheld
                and sys.getrefcount(entry[3]) <= self._unheld)

    def _spare(self, kind: Hashable) -> list | None:
        """The oldest pooled arrays of ``kind`` nothing outside the pool references."""
        for entry in self._pool:
            if entry[0] == kind and self._unreferenced(entry):
                return entry
        return None

    def _trim(self) -> None:
        """Drop the oldest unreferenced arrays beyond ``_MAX_SPARE`` (they are freed)."""
        spare = [e for e in self._pool if self._unreferenced(e)]
        for entry in spare[: max(len(spare) - self._MAX_SPARE, 0)]:
            self._pool.remove(entry)
