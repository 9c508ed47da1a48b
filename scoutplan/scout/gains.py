"""Gain strategies: how much a viewpoint is worth seeing from, by method name.

Every strategy scores a batch of camera footprints (cell windows) at once. Most gains are
sums of a per-cell weight over the footprint, done in O(1) per window with a summed-area
table, so re-scoring the whole tree after every flight segment costs one pass over the map.

Methods (the paper's Section V baselines; only the gain differs between them):

- ``path_aware`` (the paper's eq. 7): unexplored cells of the optimistic path in view;
  by our default, cells deep inside a long unexplored stretch of the path count 0.1 (see
  :class:`PathAware`; the scout option ``horizon=inf``, set by ``preset=paper``, turns
  that off). ``path_aware_eq7`` counts every such cell 1, as eq. 7 is written.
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
import inspect
import math
import weakref
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numba
import numpy as np
from scipy import ndimage

from scoutplan._text import did_you_mean
from scoutplan.core.knowledge import PartialMap
from scoutplan.errors import PlanningError, UnknownNameError

__all__ = [
    "GainConfig",
    "GainContext",
    "GainStrategy",
    "Scorer",
    "gain_parameters",
    "summed_area",
    "unexplored_table",
    "list_methods",
    "make_gain",
    "path_samples",
    "register_method",
    "window_sums",
]


@dataclass(frozen=True)
class GainConfig:
    """The gain parameters a scout configuration carries (flat scout options of the same
    names). Each method takes the ones its factory accepts (:func:`gain_parameters`).

    Attributes
    ----------
    horizon : float
        ``path_aware``: unexplored path cells farther than this (m, along the path) from
        every explored path point weigh ``far_weight`` (see :class:`PathAware`). ``inf``
        is eq. 7 as written. 40 m (one footprint) is our default, not the paper's.
    far_weight : float
        ``path_aware``: the weight of those far cells, in (0, 1].
    d_cap : float
        ``goal_aware``: distances below this (m) count as ``d_cap``.
    """

    horizon: float = 40.0
    far_weight: float = 0.1
    d_cap: float = 1.0

    def __post_init__(self) -> None:
        if not (isinstance(self.horizon, (int, float)) and self.horizon > 0):
            raise PlanningError(f"horizon must be > 0 (inf: eq. 7), got {self.horizon!r}")
        if not (isinstance(self.far_weight, (int, float)) and 0 < self.far_weight <= 1):
            raise PlanningError(f"far_weight must be in (0, 1], got {self.far_weight!r}")
        if not (isinstance(self.d_cap, (int, float)) and math.isfinite(self.d_cap)
                and self.d_cap > 0):
            raise PlanningError(f"d_cap must be a finite number > 0, got {self.d_cap!r}")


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
    optimistic_path : ndarray (N, 2) or None
        The optimistic path itself (world metres, start to goal), for gains that care
        where along it a cell lies. None: not known (such gains fall back to eq. 7).
    start : (float, float) or None
        Follower start, world metres (None: not given; proof-aware gains then act as
        path-aware).
    upper_bound : float
        Cost of the feasible path (inf while none exists).
    c_min : float
        The follower's a-priori lowest cost (what unknown cells cost on the optimistic
        map that bounds from below).
    """

    partial: PartialMap
    optimistic_cells: np.ndarray
    goal: tuple[float, float]
    optimistic_path: np.ndarray | None = None
    start: tuple[float, float] | None = None
    upper_bound: float = math.inf
    c_min: float = 0.0


def summed_area(weight: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """Zero-padded summed-area table ``S`` with ``S[i, j] = weight[:i, :j].sum()``.

    The sums are those of ``cumsum`` down the columns, then along the rows (the same
    floating-point additions in the same order, so the same bits), in one compiled pass
    over the map instead of four (allocate, two cumsums, and the caller's cast).

    ``out``, a C-contiguous (H + 1, W + 1) float64 array, receives the table instead of
    a new one (every entry is written); one of another shape or type is left alone.
    """
    w = np.ascontiguousarray(weight, dtype=np.float64)
    if w.ndim != 2:
        raise PlanningError(f"summed_area needs a 2D weight, got shape {w.shape}")
    shape = (w.shape[0] + 1, w.shape[1] + 1)
    s = out if _fits(out, shape) else np.empty(shape)
    _summed_area_into(w, s)
    return s


def _fits(out: np.ndarray | None, shape: tuple[int, int]) -> bool:
    """True if ``out`` can receive a float64 table of ``shape``."""
    return (out is not None and out.shape == shape and out.dtype == np.float64
            and out.flags.c_contiguous and out.flags.writeable)


def unexplored_table(explored: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``summed_area`` of the unexplored indicator (1.0 where ``explored`` is False),
    without building the float weight map (counts are exact in float64).

    ``out``, a C-contiguous (H + 1, W + 1) float64 array, receives the table instead of
    a new one (the scout's planner keeps one between its steps: a new whole-map array
    costs its page faults every time); one of another shape or type is left alone."""
    shape = (explored.shape[0] + 1, explored.shape[1] + 1)
    if not _fits(out, shape):
        out = np.empty(shape)
    _unexplored_into(np.ascontiguousarray(explored), out)
    return out


@numba.njit(cache=True)
def _summed_area_into(weight: np.ndarray, s: np.ndarray) -> None:
    # col[j] runs down column j as cumsum(axis=0) does; r along row i as cumsum(axis=1)
    # does on those column sums. 0.0 + x == x, so starting from zero changes no bit.
    h, w = weight.shape
    col = np.zeros(w)
    s[0, :] = 0.0
    for i in range(h):
        s[i + 1, 0] = 0.0
        r = 0.0
        for j in range(w):
            col[j] += weight[i, j]
            r += col[j]
            s[i + 1, j + 1] = r


@numba.njit(cache=True)
def _unexplored_into(explored: np.ndarray, s: np.ndarray) -> None:
    h, w = explored.shape
    col = np.zeros(w)
    s[0, :] = 0.0
    for i in range(h):
        s[i + 1, 0] = 0.0
        r = 0.0
        for j in range(w):
            if not explored[i, j]:
                col[j] += 1.0
            r += col[j]
            s[i + 1, j + 1] = r


def window_sums(table: np.ndarray, windows: np.ndarray) -> np.ndarray:
    """Sums over half-open windows ``(i0, i1, j0, j1)`` (N, 4) from a summed-area table."""
    i0, i1, j0, j1 = windows.T
    return table[i1, j1] - table[i0, j1] - table[i1, j0] + table[i0, j0]


Scorer = Callable[[np.ndarray], np.ndarray]


def path_samples(path: np.ndarray, origin: tuple[float, float], resolution: float,
                 shape: tuple[int, int]
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Points every half cell or closer along a world polyline (any follower's path:
    grid steps or long straight segments; its vertices kept), with their arc length
    and their cells (clipped to the map): ``(points (N, 2), arc (N,), i (N,), j (N,))``.
    """
    seg = np.diff(path, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    n_per = np.maximum(np.ceil(length / (0.5 * resolution)).astype(np.int64), 1)
    k = np.repeat(np.arange(len(seg)), n_per)
    frac = (np.arange(k.size) - np.repeat(np.cumsum(n_per) - n_per, n_per)) / n_per[k]
    pts = np.vstack([path[:-1][k] + seg[k] * frac[:, None], path[-1:]])
    arc = np.concatenate([[0.0], np.cumsum(length)])
    s = np.append(arc[:-1][k] + length[k] * frac, arc[-1])
    ij = np.floor((pts - np.asarray(origin)) / resolution).astype(np.int64)
    h, w = shape
    return pts, s, np.clip(ij[:, 1], 0, h - 1), np.clip(ij[:, 0], 0, w - 1)


class GainStrategy(abc.ABC):
    """Scores camera footprints. Subclasses implement :meth:`prepare`.

    The scout calls :meth:`prepare` once per planning step (the map and the optimistic
    path are fixed during a step), then scores many footprints with the returned scorer.

    A method that is a flight pattern as much as a gain (the lawnmower) names its route
    in ``route`` (a :class:`~scoutplan.scout.tree.TreeConfig` route); it then replaces
    the scout's ``route`` option. None (the default): the option decides.

    A method that flies best with other scout options than the toolkit's defaults names
    them in ``scout_defaults`` (flat scout options, e.g. ``{"route": "legs"}``):
    :func:`scoutplan.scout` takes them under the default preset, below every option the
    caller gives (``preset="paper"`` or an explicit option wins; a whole ``config=`` is
    taken as it is). The episode's recorded configuration shows the values flown.
    """

    name: ClassVar[str]
    route: ClassVar[str | None] = None
    scout_defaults: ClassVar[Mapping[str, Any]] = {}

    @abc.abstractmethod
    def prepare(self, ctx: GainContext) -> Scorer:
        """A scorer: ``(N, 4)`` windows ``(i0, i1, j0, j1)`` -> ``(N,)`` gains >= 0."""

    def band_scorer(self, ctx: GainContext) -> Scorer | None:
        """What route ``"band"`` sweeps first, as a scorer like :meth:`prepare`'s, or
        None: no band (the route then flies legs). Called once per planning step until
        the band's sweep is over. The default has no band."""
        return None


class _WeightSum(GainStrategy):
    """A gain that is the sum of a per-cell weight over the footprint."""

    @abc.abstractmethod
    def weight(self, ctx: GainContext) -> np.ndarray:
        """Per-cell weight, shape (H, W)."""

    def prepare(self, ctx: GainContext) -> Scorer:
        table = summed_area(self.weight(ctx))
        return lambda windows: window_sums(table, windows)


class PathAware(_WeightSum):
    """Unexplored cells of the optimistic path in view (Rockenbauer et al., eq. 7), the
    far parts of long unexplored stretches discounted.

    Parameters
    ----------
    horizon : float
        Unexplored path cells farther than this (m, along the path) from every explored
        point of the path weigh ``far_weight`` instead of 1. ``inf`` gives eq. 7 exactly.
    far_weight : float
        Weight of those far cells, in (0, 1]. It stays above zero so that every unexplored
        path cell still has gain (the completeness argument of Prop. 5 needs that).

    Notes
    -----
    Why the discount: in an unexplored stretch of the optimistic path only the cells next
    to explored space decide whether the path survives; once they are seen, the path
    usually moves, and a view of the stretch's far middle is wasted flight and coverage.
    Measured (``results/ablation/ablation_scout.txt``, direct routes, grid A*): mean coverage on
    map_115 (10 seeds) 0.295 with the discount vs 0.301 without, and with the reveal
    penalty 2, 0.288 vs 0.307; on map_112 (5 seeds) 0.557 vs 0.646, and 0.551 vs 0.673.
    """

    name = "path_aware"

    def __init__(self, horizon: float = GainConfig.horizon,
                 far_weight: float = GainConfig.far_weight) -> None:
        if not horizon > 0:
            raise PlanningError(f"horizon must be > 0, got {horizon!r}")
        if not 0 < far_weight <= 1:
            raise PlanningError(f"far_weight must be in (0, 1], got {far_weight!r}")
        self.horizon, self.far_weight = float(horizon), float(far_weight)
        self._zeros: np.ndarray | None = None  # all zero between calls (see prepare)
        self._painted: np.ndarray | None = None  # likewise, flat
        # The last table prepare() made and its scorer, weakly (see _spare_table).
        self._table: np.ndarray | None = None
        self._scorer: weakref.ref | None = None

    def weight(self, ctx: GainContext) -> np.ndarray:
        w = np.zeros(ctx.partial.explored.shape)
        cells, values = self._sparse_weight(ctx)
        w.reshape(-1)[cells] = values
        return w

    def prepare(self, ctx: GainContext) -> Scorer:
        if type(self).weight is not PathAware.weight:
            # A subclass with a weight of its own (proof_aware, oracle): the fast path
            # below sums only the path's cells and would leave the rest of it out.
            return super().prepare(ctx)
        # The weight is zero off the path: write it into a zero map kept between steps
        # and clear those cells again, instead of allocating a whole map per step.
        shape = ctx.partial.explored.shape
        if self._zeros is None or self._zeros.shape != shape:
            self._zeros = np.zeros(shape)
        cells, values = self._sparse_weight(ctx)
        flat = self._zeros.reshape(-1)
        flat[cells] = values
        table = summed_area(self._zeros, out=self._spare_table())
        flat[cells] = 0.0

        def scorer(windows: np.ndarray) -> np.ndarray:
            return window_sums(table, windows)

        self._table, self._scorer = table, weakref.ref(scorer)
        return scorer

    def __getstate__(self) -> dict[str, Any]:
        # The kept table is a working buffer, and a weak reference does not pickle.
        state = self.__dict__.copy()
        state["_table"] = state["_scorer"] = None
        return state

    def _spare_table(self) -> np.ndarray | None:
        """The last step's table to write this one into, if no scorer that reads it is
        left (the scout drops each step's scorer before the next step): a new whole-map
        table per step costs its page faults (measured: 4.2 of 10.5 s of the gains' time
        in a 2560 x 1920 episode). A caller that keeps a scorer keeps its table."""
        if self._scorer is None or self._scorer() is not None:
            return None
        return self._table

    def _sparse_weight(self, ctx: GainContext) -> tuple[np.ndarray, np.ndarray]:
        """The nonzero part of :meth:`weight`: flat cells (no repeats) and their weights."""
        cells = ctx.optimistic_cells
        unexplored = ~ctx.partial.explored.reshape(-1)[cells]
        path = ctx.optimistic_path
        if math.isinf(self.horizon) or path is None or len(path) < 2 or not unexplored.any():
            return cells, unexplored.astype(np.float64)
        return cells, unexplored * self._cell_weights(ctx.partial, path, cells)

    def _cell_weights(self, partial: PartialMap, path: np.ndarray,
                      cells: np.ndarray) -> np.ndarray:
        """Weight of each cell of ``cells``: 1 near explored parts of the path, else
        ``far_weight``."""
        t = partial.truth
        h, w = t.shape
        # Points along the path, their arc length and whether they are explored.
        _, s, i, j = path_samples(path, t.origin, t.resolution, t.shape)
        seen = partial.explored[i, j]
        # Distance along the path to the nearest explored point, forwards and backwards.
        before = np.maximum.accumulate(np.where(seen, s, -np.inf))
        after = np.minimum.accumulate(np.where(seen, s, np.inf)[::-1])[::-1]
        near = np.minimum(s - before, after - s) <= self.horizon
        if self._painted is None or self._painted.size != h * w:
            self._painted = np.zeros(h * w)
        painted = self._painted
        at = i * w + j
        np.maximum.at(painted, at, np.where(near, 1.0, self.far_weight))
        # Cells the path only touches (beside a diagonal step) take their neighbours'.
        ci, cj = np.divmod(cells, w)
        around = np.zeros(cells.size)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                ni, nj = np.clip(ci + di, 0, h - 1), np.clip(cj + dj, 0, w - 1)
                around = np.maximum(around, painted[ni * w + nj])
        own = painted[cells]
        painted[at] = 0.0  # all zero again for the next call
        best = np.where(own > 0, own, around)
        return np.where(best > 0, best, self.far_weight)


class Exploration(_WeightSum):
    """Unexplored cells in view (Schmid et al. 2020)."""

    name = "exploration"

    def weight(self, ctx: GainContext) -> np.ndarray:
        return (~ctx.partial.explored).astype(np.float64)

    def prepare(self, ctx: GainContext) -> Scorer:
        table = unexplored_table(ctx.partial.explored)
        return lambda windows: window_sums(table, windows)


class Lawnmower(Exploration):
    """The coverage baseline every survey is measured against: a boustrophedon sweep
    (lanes one footprint apart along the map's longer side, ``route="lanes"``) over
    whatever is unexplored, blind to costs and paths.

    Not in the paper. On 320 x 240 m maps with a 40 m footprint it sees 85-95 % of the
    map in about 200 s, and the proof comes as it does: a sweep sees more new ground per
    second than short rest-to-rest flights between viewpoints. Measured
    (``results/sweeps/proof/summary.md``, ``results/sweeps/lawnmower_motion/summary.md``):
    it proves the optimum sooner than path_aware under our motion model (tau_inf 0.56x)
    and still when stops cost nothing (0.86x at a_max 100), but it finds the first path
    and the optimum later when stops cost nothing (tau* 1.23x).
    """

    name = "lawnmower"
    route = "lanes"


class GoalAware(_WeightSum):
    """Unexplored cells in view, weighted by the capped inverse distance to the goal.

    Parameters
    ----------
    d_cap : float
        Distances below this (m) count as ``d_cap``, so the weight is bounded.
    """

    name = "goal_aware"

    def __init__(self, d_cap: float = GainConfig.d_cap) -> None:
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
        t_unexplored = unexplored_table(p.explored)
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
    cls.name: cls
    for cls in (PathAware, Exploration, Lawnmower, GoalAware, CostAware, FrontierCost)
}
# The paper's eq. 7 as written: every unexplored optimistic-path cell in view counts 1.
_METHODS["path_aware_eq7"] = lambda: PathAware(horizon=math.inf)
# (no parameters: the scout's ``horizon`` option does not reach it, eq. 7 stays eq. 7)


class _LateClass:
    """The factory of a gain class in a module that imports this one (so it is loaded
    at the first call). Its parameters are the class's own, less the scout options
    ``horizon`` and ``far_weight``: those never reached these gains (their path-aware
    part keeps its own 40 m), so that the scout options still leave them as they were."""

    _SCOUT_OPTIONS = ("horizon", "far_weight")
    late_class = True  # for scoutplan.describe: the class itself, not a preset of it

    def __init__(self, module: str, attr: str) -> None:
        self.module, self.attr = module, attr

    def _cls(self) -> type:
        import importlib

        return getattr(importlib.import_module(self.module), self.attr)

    @property
    def __signature__(self) -> inspect.Signature:
        sig = inspect.signature(self._cls())
        return sig.replace(parameters=[p for p in sig.parameters.values()
                                       if p.name not in self._SCOUT_OPTIONS])

    def __call__(self, **options: Any) -> GainStrategy:
        return self._cls()(**options)


# Beyond the paper (scoutplan.scout.proof): the threat-set gain, and the clairvoyant
# reference (a limit, not a method for users); the anytime scout.
_METHODS["proof_aware"] = _LateClass("scoutplan.scout.proof", "ProofAware")
_METHODS["oracle"] = _LateClass("scoutplan.scout.proof", "Oracle")
_METHODS["anytime"] = _LateClass("scoutplan.scout.anytime", "Anytime")


def list_methods() -> list[str]:
    """Names of the registered scout methods, sorted."""
    return sorted(_METHODS)


def register_method(name: str, factory: Callable[[], GainStrategy]) -> None:
    """Add a gain strategy under ``name`` (e.g. a new baseline); replaces an existing one."""
    _METHODS[name] = factory


def gain_parameters(name: str) -> tuple[str, ...]:
    """The keyword parameters the factory of method ``name`` takes (e.g. ``path_aware``:
    ``horizon``, ``far_weight``); the scout passes its options of those names on.

    Raises
    ------
    UnknownNameError
        For an unknown name.
    """
    factory = _factory(name)
    try:
        sig = inspect.signature(factory)
    except (TypeError, ValueError):  # a builtin or C callable: takes nothing we know of
        return ()
    kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    return tuple(p.name for p in sig.parameters.values() if p.kind in kinds)


def _factory(name: str) -> Callable[..., GainStrategy]:
    if name not in _METHODS:
        raise UnknownNameError(
            f"unknown method {name!r}{did_you_mean(name, _METHODS)} "
            f"(known: {', '.join(list_methods())})"
        )
    return _METHODS[name]


def method_scout_options(name: str, options: Mapping[str, Any]) -> dict[str, Any]:
    """Flat scout ``options`` with method ``name``'s :attr:`GainStrategy.scout_defaults`
    beneath them, unless they name a preset other than ``"default"``.

    Raises
    ------
    UnknownNameError
        For an unknown method name.
    """
    return with_scout_defaults(getattr(make_gain(name), "scout_defaults", {}), options)


def with_scout_defaults(defaults: Mapping[str, Any], options: Mapping[str, Any]
                        ) -> dict[str, Any]:
    """Flat scout ``options`` over a method's scout ``defaults``, unless they name a
    preset other than ``"default"`` (a preset sets those options itself)."""
    if not defaults or options.get("preset", "default") != "default":
        return dict(options)
    return {**defaults, **options}


def make_gain(name: str, **params: Any) -> GainStrategy:
    """The gain strategy of method ``name``, built with ``params``.

    Parameters
    ----------
    name : str
        A registered method (see :func:`list_methods`).
    **params
        Passed to the method's factory where it takes a parameter of that name (see
        :func:`gain_parameters`); the others are ignored, so one set of scout options
        can serve every method (``horizon`` means nothing to ``exploration``).

    Raises
    ------
    UnknownNameError
        For an unknown name, with a "did you mean" suggestion.
    """
    factory = _factory(name)
    accepted = set(gain_parameters(name))
    return factory(**{k: v for k, v in params.items() if k in accepted})
