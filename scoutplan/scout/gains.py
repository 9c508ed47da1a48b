"""Gain strategies: how much a viewpoint is worth seeing from, by method name.

Every strategy scores a batch of camera footprints (cell windows) at once. Most gains are
sums of a per-cell weight over the footprint, done in O(1) per window with a summed-area
table, so re-scoring the whole tree after every flight segment costs one pass over the map.

Methods (the paper's Section V baselines; only the gain differs between them):

- ``path_aware`` (the paper's eq. 7): unexplored cells of the optimistic path in view.
- ``exploration`` (Schmid et al. 2020): unexplored cells in view.
- ``goal_aware`` (after Oleynikova et al. 2018): unexplored cells in view weighted by
  ``min(1 / d(cell, goal), 1 / d_cap)`` (the authors' capped inverse distance).
- ``cost_aware`` (after Delmerico et al. 2017): unexplored cells in view divided by the
  mean known follower cost in view (the global mean of known cost when none is in view).
- ``frontier_cost`` (after Zhang et al. 2022): frontier cells in view (unexplored cells
  8-adjacent to explored traversable ones) weighted by 1 / the cost of their cheapest
  explored neighbour.
"""

from __future__ import annotations

import abc
import difflib
from collections.abc import Callable
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy import ndimage

from ..errors import UnknownNameError
from ..knowledge import PartialMap

__all__ = [
    "GainContext",
    "GainStrategy",
    "Scorer",
    "summed_area",
    "list_methods",
    "make_gain",
    "register_method",
    "window_sums",
]


@dataclass
class GainContext:
    """What a gain strategy may look at.

    Attributes
    ----------
    partial : PartialMap
        Explored mask and the true map behind it (strategies read true cost only where
        explored).
    optimistic_cells : ndarray of int
        Flat indices ``i*W + j`` of the cells on the current optimistic path.
    goal : (float, float)
        Follower goal, world metres.
    """

    partial: PartialMap
    optimistic_cells: np.ndarray
    goal: tuple[float, float]


def summed_area(weight: np.ndarray) -> np.ndarray:
    """Zero-padded summed-area table ``S`` with ``S[i, j] = weight[:i, :j].sum()``."""
    s = np.zeros((weight.shape[0] + 1, weight.shape[1] + 1))
    np.cumsum(weight, axis=0, out=s[1:, 1:])
    np.cumsum(s[1:, 1:], axis=1, out=s[1:, 1:])
    return s


def window_sums(table: np.ndarray, windows: np.ndarray) -> np.ndarray:
    """Sums over half-open windows ``(i0, i1, j0, j1)`` (N, 4) from a summed-area table."""
    i0, i1, j0, j1 = windows.T
    return table[i1, j1] - table[i0, j1] - table[i1, j0] + table[i0, j0]


Scorer = Callable[[np.ndarray], np.ndarray]


class GainStrategy(abc.ABC):
    """Scores camera footprints. Subclasses implement :meth:`prepare`.

    The scout calls :meth:`prepare` once per planning step (the map and the optimistic
    path are fixed during a step), then scores many footprints with the returned scorer.
    """

    name: ClassVar[str]

    @abc.abstractmethod
    def prepare(self, ctx: GainContext) -> Scorer:
        """A scorer: ``(N, 4)`` windows ``(i0, i1, j0, j1)`` -> ``(N,)`` gains >= 0."""


class _WeightSum(GainStrategy):
    """A gain that is the sum of a per-cell weight over the footprint."""

    @abc.abstractmethod
    def weight(self, ctx: GainContext) -> np.ndarray:
        """Per-cell weight, shape (H, W)."""

    def prepare(self, ctx: GainContext) -> Scorer:
        table = summed_area(self.weight(ctx))
        return lambda windows: window_sums(table, windows)


class PathAware(_WeightSum):
    """Unexplored cells of the optimistic path in view (Rockenbauer et al., eq. 7)."""

    name = "path_aware"

    def weight(self, ctx: GainContext) -> np.ndarray:
        w = np.zeros(ctx.partial.explored.shape)
        flat = w.reshape(-1)
        cells = ctx.optimistic_cells
        flat[cells] = ~ctx.partial.explored.reshape(-1)[cells]
        return w


class Exploration(_WeightSum):
    """Unexplored cells in view (Schmid et al. 2020)."""

    name = "exploration"

    def weight(self, ctx: GainContext) -> np.ndarray:
        return (~ctx.partial.explored).astype(np.float64)


class GoalAware(_WeightSum):
    """Unexplored cells in view, weighted by the capped inverse distance to the goal.

    Parameters
    ----------
    d_cap : float
        Distances below this (m) count as ``d_cap``, so the weight is bounded.
    """

    name = "goal_aware"

    def __init__(self, d_cap: float = 1.0) -> None:
        self.d_cap = d_cap
        self._inv_dist: np.ndarray | None = None

    def weight(self, ctx: GainContext) -> np.ndarray:
        if self._inv_dist is None:  # the map geometry is fixed for an episode
            grid = ctx.partial.truth
            h, w = grid.shape
            r = grid.resolution
            x = grid.origin[0] + (np.arange(w) + 0.5) * r
            y = grid.origin[1] + (np.arange(h) + 0.5) * r
            d = np.hypot(x[None, :] - ctx.goal[0], y[:, None] - ctx.goal[1])
            self._inv_dist = 1.0 / np.maximum(d, self.d_cap)
        return self._inv_dist * ~ctx.partial.explored


class CostAware(GainStrategy):
    """Unexplored cells in view over the mean known follower cost in view."""

    name = "cost_aware"

    def prepare(self, ctx: GainContext) -> Scorer:
        p = ctx.partial
        known = p.explored & p.truth.traversable
        known_cost = np.where(known, p.truth.cost, 0.0)
        t_unexplored = summed_area((~p.explored).astype(np.float64))
        t_known = summed_area(known.astype(np.float64))
        t_cost = summed_area(known_cost)
        total = known.sum()
        fallback = known_cost.sum() / total if total else p.truth.c_min

        def score(windows: np.ndarray) -> np.ndarray:
            n_known = window_sums(t_known, windows)
            mean = np.where(
                n_known > 0, window_sums(t_cost, windows) / np.maximum(n_known, 1), fallback
            )
            return window_sums(t_unexplored, windows) / mean

        return score


class FrontierCost(_WeightSum):
    """Frontier cells in view, each weighted by 1 / cost of its cheapest explored neighbour."""

    name = "frontier_cost"

    def weight(self, ctx: GainContext) -> np.ndarray:
        p = ctx.partial
        known = p.explored & p.truth.traversable
        inv = np.where(known, 1.0 / np.where(known, p.truth.cost, 1.0), 0.0)
        # Largest 1/cost among the 8 neighbours = 1 / cheapest explored neighbour.
        best = ndimage.maximum_filter(inv, size=3, mode="constant", cval=0.0)
        return np.where(~p.explored, best, 0.0)


_METHODS: dict[str, Callable[[], GainStrategy]] = {
    cls.name: cls for cls in (PathAware, Exploration, GoalAware, CostAware, FrontierCost)
}


def list_methods() -> list[str]:
    """Names of the registered scout methods, sorted."""
    return sorted(_METHODS)


def register_method(name: str, factory: Callable[[], GainStrategy]) -> None:
    """Add a gain strategy under ``name`` (e.g. a new baseline); replaces an existing one."""
    _METHODS[name] = factory


def make_gain(name: str) -> GainStrategy:
    """The gain strategy of method ``name``.

    Raises
    ------
    UnknownNameError
        For an unknown name, with a "did you mean" suggestion.
    """
    if name not in _METHODS:
        close = difflib.get_close_matches(str(name), list(_METHODS), n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise UnknownNameError(
            f"unknown method {name!r}{hint} (known: {', '.join(list_methods())})"
        )
    return _METHODS[name]()
