"""Proof-aware scouting: gains that target what can still hide a path cheaper than the
best one found, and a clairvoyant reference that knows the true map.

Background. On the c_min optimistic map (true cost on explored cells, ``c_min`` on the
others) the cheapest path through a cell ``c`` costs ``b(c) = d_s(c) + d_g(c)``, the
start- and goal-rooted costs-to-go. The c_min optimistic path costs ``min b`` (the lower
bound, LB); a feasible path costs UB. Revealing cells only raises costs on that map, so
every ``b`` only rises. Termination (the c_min optimistic path lies in explored space)
needs every unexplored cell to have ``b >= UB`` = the optimum:

* an unexplored cell with ``b < UB`` (the *threat set*) can still hide a cheaper path;
* an unexplored cell with ``b >= UB`` can be ignored for good.

:class:`ProofAware` weights the threat set; :class:`Oracle` knows the truth and weights
a small set of cells whose exploration proves the optimum; :func:`must_see_cells`
gives a set every scout must see and, from it, a lower bound on any scout's tau_inf
(:func:`scoutplan.scout.limit.proof_lower_bound` is the public bound built on it).

The fields are exact on the 8-connected grid (the grid A* follower's metric, corners not
cut). For a follower in the continuum (RRT*, PRM*) they are a heuristic: its paths can be
a few per cent shorter than grid paths. The gain only guides the scout; the verdict and
its guarantees stay the follower side's (:mod:`scoutplan.core.verdict`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numba
import numpy as np

from scoutplan.core.knowledge import PartialMap
from scoutplan.errors import PlanningError
from scoutplan.planners._grid_search import (
    cost_to_go,
    flood_from,
    support_flat,
    walk_parents,
)
from scoutplan.scout.gains import GainContext, PathAware, Scorer, window_sums

__all__ = ["BoundFields", "Oracle", "ProofAware", "ProofBound", "footprint_proof_set",
           "must_see_cells", "sufficient_set", "threat_set", "time_from_rest",
           "time_lower_bound"]

# Relative tolerance of "b < UB": the fields and the follower's path cost are sums of the
# same steps in different orders, and a tie (a second path of the optimum's cost through
# unknown ground) is no threat (the optimistic-path term of the gains covers ties).
_TIE_RTOL = 1e-9


class BoundFields:
    """Start- and goal-rooted cost-to-go on the c_min optimistic map, kept per map.

    Parameters
    ----------
    start_cell, goal_cell : (int, int)
    block : int
        1: exact fields on the map's grid. ``k > 1``: on a grid of ``k x k`` blocks, each
        costing the cheapest of its cells (blocked only when all are), at ``k`` times the
        resolution; every cell then takes its block's value. About ``k**2`` times less
        work per flood and close to the exact bound (within about a block's crossing),
        but not a bound in the strict sense: what it decides is only a gain weight.

    Notes
    -----
    Recomputed (two bucket floods) only when cells were revealed since the last call,
    and only when asked for: a planning step asks once. ``seconds`` and ``n_floods`` count
    the work for the episode's timing split.
    """

    def __init__(self, start_cell: tuple[int, int], goal_cell: tuple[int, int],
                 block: int = 1) -> None:
        if not (isinstance(block, (int, np.integer)) and block >= 1):
            raise PlanningError(f"block must be an integer >= 1, got {block!r}")
        self.start_cell, self.goal_cell, self.block = start_cell, goal_cell, int(block)
        self._version: object = None
        self._bound: np.ndarray | None = None
        self.seconds = 0.0
        self.n_floods = 0

    def bound(self, partial: PartialMap, c_min: float) -> np.ndarray:
        """``d_s + d_g`` (H, W) on ``partial``'s c_min optimistic map (inf where no path
        passes)."""
        grid = partial.optimistic(c_min)
        version = (grid.lineage.kind, grid.lineage.version) if grid.lineage else id(grid)
        if self._bound is None or version != self._version:
            t0 = time.perf_counter()
            self._bound = self._compute(grid.cost, grid.resolution)
            self._version = version
            self.seconds += time.perf_counter() - t0
            self.n_floods += 2
        return self._bound

    def _compute(self, cost: np.ndarray, r: float) -> np.ndarray:
        k = self.block
        (si, sj), (gi, gj) = self.start_cell, self.goal_cell
        if k == 1:
            return (cost_to_go(cost, si, sj, False, r) + cost_to_go(cost, gi, gj, False, r))
        h, w = cost.shape
        coarse = _block_min(cost, k)
        b = (cost_to_go(coarse, si // k, sj // k, False, k * r)
             + cost_to_go(coarse, gi // k, gj // k, False, k * r))
        return np.repeat(np.repeat(b, k, axis=0), k, axis=1)[:h, :w]


@numba.njit(cache=True)
def _block_min(cost: np.ndarray, k: int) -> np.ndarray:
    """The smallest cost of each ``k x k`` block (the last row and column of blocks may
    be cut short by the map's edge), inf where all are blocked. One pass: NumPy's
    blockwise ``min`` over a reshaped array cost ten times more here."""
    h, w = cost.shape
    hb, wb = -(-h // k), -(-w // k)
    out = np.full((hb, wb), np.inf)
    for i in range(h):
        bi = i // k
        for j in range(w):
            c = cost[i, j]
            if c < out[bi, j // k]:
                out[bi, j // k] = c
    return out


def threat_set(bound: np.ndarray, explored: np.ndarray, upper_bound: float) -> np.ndarray:
    """Unexplored cells through which a path cheaper than ``upper_bound`` may still run."""
    return ~explored & (bound < upper_bound * (1.0 - _TIE_RTOL))


@numba.njit(cache=True)
def _add_threat_weights(w: np.ndarray, bound: np.ndarray, explored: np.ndarray,
                        upper_bound: float, weight: float, squared: bool) -> bool:
    """``w += ProofAware.threat_weights`` in place for ``power`` 2 (``squared``) or 0,
    in two passes over the map instead of a dozen NumPy ones; False (``w`` untouched)
    if there is no threat cell. The expressions are threat_weights' per cell (``u**2``
    is NumPy's ``u * u``), and ``w + 0.0`` off the threat set changes no bit, so ``w``
    gets the same bits as ``w + threat_weights(...)``."""
    thr = upper_bound * (1.0 - _TIE_RTOL)
    b, ex, out = bound.reshape(-1), explored.reshape(-1), w.reshape(-1)
    lb = np.inf
    found = False
    for k in range(b.size):
        if not ex[k] and b[k] < thr:
            found = True
            if b[k] < lb:
                lb = b[k]
    if not found:
        return False
    den = max(upper_bound - lb, 1e-12 * upper_bound)
    for k in range(b.size):
        if not ex[k] and b[k] < thr:
            if squared:
                u = (upper_bound - b[k]) / den
                out[k] = out[k] + weight * (u * u)
            else:
                out[k] = out[k] + weight * 1.0
    return True


@numba.njit(cache=True)
def _band_table_into(bound: np.ndarray, explored: np.ndarray, limit: float,
                     upper_bound: float, s: np.ndarray) -> None:
    """``summed_area`` of the unexplored cells with ``bound < limit`` and, for a finite
    ``upper_bound``, in its threat set, into ``s`` ((H + 1, W + 1)): the band scorers'
    table without the whole-map masks and float cast. Adding 1.0 only where a cell
    counts gives summed_area's bits (its ``+ 0.0`` elsewhere changes none). An infinite
    ``upper_bound`` cuts nothing: ``thr`` is then inf, and every cell below ``limit``
    has a finite bound."""
    h, w = bound.shape
    thr = upper_bound * (1.0 - _TIE_RTOL)
    col = np.zeros(w)
    s[0, :] = 0.0
    for i in range(h):
        s[i + 1, 0] = 0.0
        r = 0.0
        for j in range(w):
            c = bound[i, j]
            if not explored[i, j] and c < limit and c < thr:
                col[j] += 1.0
            r += col[j]
            s[i + 1, j + 1] = r


def band_table(bound: np.ndarray, explored: np.ndarray, limit: float,
               upper_bound: float = math.inf) -> np.ndarray:
    """``summed_area(~explored & (bound < limit) [& threat_set(bound, explored,
    upper_bound)])``, the threat set only for a finite ``upper_bound``."""
    s = np.empty((bound.shape[0] + 1, bound.shape[1] + 1))
    ub = float(upper_bound) if math.isfinite(upper_bound) else math.inf
    _band_table_into(np.ascontiguousarray(bound, dtype=np.float64),
                     np.ascontiguousarray(explored, dtype=np.bool_), float(limit), ub, s)
    return s


class ProofAware(PathAware):
    """Path-aware until a feasible path exists; then the threat set as well.

    The weight of a cell is its path-aware weight (:class:`PathAware`: unexplored cells of
    the optimistic path) plus, once a feasible path gives UB, ``threat_weight * u**power``
    on every threat cell, ``u = (UB - b) / (UB - LB)`` in (0, 1] its undercut of UB
    relative to the deepest one (the optimistic path has u = 1).

    Parameters
    ----------
    threat_weight : float
        Weight of the deepest threat cell relative to an optimistic-path cell (> 0).
    power : float
        Exponent of the undercut (>= 0; 0 counts every threat cell alike, larger values
        favour the cells that undercut UB most).
    horizon, far_weight : float
        Of the path-aware part, see :class:`PathAware`.
    block : int
        Cell blocks of the bound fields (see :class:`BoundFields`; 1 = exact).
    gap : float
        The threat part acts only once the bounds are this close: ``(UB - LB) / UB <=
        gap`` (LB the c_min optimistic path's cost). Far apart, the feasible path is
        most likely not the optimum yet and the optimistic path is the best lead; ``inf``
        (default) always.
    band : float
        The band that route ``"band"`` (proof_aware's default) sweeps first: the
        unexplored cells whose bound is below ``band`` times LB, on the map as it is at
        each step (>= 1; 1: none, legs from the start; ``inf``: every unexplored cell a
        path can reach).

    Notes
    -----
    Why it ends the proof sooner: the verdict waits until no unexplored cell undercuts UB.
    The path-aware gain sees only the current optimistic path, which after each reveal
    jumps to another homotopy class, often far away; the scout flies back and forth. The
    threat set holds all of them at once, so the scout sweeps what is near and never
    flies to ground that can no longer matter (the threat set only shrinks). On the
    study's maps a proof needs most of the map seen all the same, so by default the scout
    first sweeps the band (:meth:`band_scorer`, route ``"band"``) lane by lane, which sees
    it at full speed with few stops, and the weight above steers the legs that finish
    the proof (on the study's maps it mostly ends within the band: a proof phase of
    about 2 s).
    """

    name = "proof_aware"
    # Flown on route "band": first a sweep of the lanes over the band (cells whose bound
    # is within 10 % of LB), then legs (the gain seen along each straight flight) at a
    # stiffer reveal penalty than our default 2. Chosen on the tuning scenes mars:21-26
    # (seeds 0-2; experiments/dev/proof_tune.py, results/proof/tuning.txt), held out from the
    # study: tau_inf / path_aware's 0.86x on direct routes, 0.72x on legs at penalty 8
    # (coverage 0.76), 0.445x with the band 1.1 first (coverage 0.83; band 1.05: 0.50x,
    # 1.2: 0.47x; the lawnmower 0.48x, 0.91).
    scout_defaults = {"route": "band", "reveal_penalty": 8.0}

    def __init__(self, threat_weight: float = 0.05, power: float = 2.0,
                 horizon: float = 40.0, far_weight: float = 0.1, block: int = 4,
                 gap: float = math.inf, band: float = 1.1) -> None:
        super().__init__(horizon, far_weight)
        self.block = int(block)
        if not gap > 0:
            raise PlanningError(f"gap must be > 0, got {gap!r}")
        self.gap = float(gap)
        if not band >= 1.0:
            raise PlanningError(f"band must be >= 1, got {band!r}")
        self.band = float(band)
        if not (math.isfinite(threat_weight) and threat_weight > 0):
            raise PlanningError(f"threat_weight must be > 0, got {threat_weight!r}")
        if not (math.isfinite(power) and power >= 0):
            raise PlanningError(f"power must be >= 0, got {power!r}")
        self.threat_weight, self.power = float(threat_weight), float(power)
        self.fields: BoundFields | None = None

    def _fields(self, ctx: GainContext) -> BoundFields:
        truth = ctx.partial.truth
        cells = (truth.cell_of(*ctx.start), truth.cell_of(*ctx.goal))
        if self.fields is None or (self.fields.start_cell, self.fields.goal_cell) != cells:
            self.fields = BoundFields(*cells, block=self.block)
        return self.fields

    def threat_weights(self, ctx: GainContext, among: np.ndarray | None = None
                       ) -> np.ndarray | None:
        """The threat part of the weight (H, W), or None before a feasible path; only
        cells in ``among`` (bool, H, W) count when given."""
        b = self._threat_bound(ctx)
        if b is None:
            return None
        ub = ctx.upper_bound
        threat = threat_set(b, ctx.partial.explored, ub)
        if among is not None:
            threat &= among
        if not threat.any():
            return None
        lb = float(b[threat].min())
        u = np.zeros(b.shape)
        u[threat] = (ub - b[threat]) / max(ub - lb, 1e-12 * ub)
        return self.threat_weight * (u**self.power if self.power else threat)

    def weight(self, ctx: GainContext) -> np.ndarray:
        w = super().weight(ctx)  # a new array: ours to add to
        if self.power not in (0.0, 2.0) or type(self).threat_weights is not (
                ProofAware.threat_weights):
            extra = self.threat_weights(ctx)
            return w if extra is None else w + extra
        # threat_weights added in place by one kernel (the default power 2, and 0):
        # the same bits as w + threat_weights(ctx).
        b = self._threat_bound(ctx)
        if b is None:
            return w
        _add_threat_weights(w, np.ascontiguousarray(b), np.ascontiguousarray(
            ctx.partial.explored), float(ctx.upper_bound), self.threat_weight,
            self.power == 2.0)
        return w

    def _threat_bound(self, ctx: GainContext) -> np.ndarray | None:
        """The bound field the threat weights are drawn from, or None when they are
        off: before a feasible path, without a start, or while the gap between the
        bounds is wider than ``gap`` times UB."""
        ub = ctx.upper_bound
        if not math.isfinite(ub) or ctx.start is None:
            return None
        b = self._fields(ctx).bound(ctx.partial, ctx.c_min)
        if (ub - float(b.min())) > self.gap * ub:
            return None
        return b

    def band_scorer(self, ctx: GainContext) -> Scorer | None:
        """The unexplored cells whose bound is below ``band`` times LB, counted.

        Why: the cheapest paths the scout cannot yet rule out run there, and on maps
        where the proof needs most of the map seen (``results/sweeps/proof/summary.md``)
        a sweep sees it at full speed with few stops; the threat-weighted legs then
        finish what the band left. None without a start (no bound)."""
        if ctx.start is None:
            return None
        b = self._fields(ctx).bound(ctx.partial, ctx.c_min)
        table = band_table(b, ctx.partial.explored, self.band * float(b.min()))
        return lambda windows: window_sums(table, windows)


# -- the clairvoyant reference ---------------------------------------------------------


@dataclass
class ProofBound:
    """What every scout must see on a scene, and the least time that takes.

    Attributes
    ----------
    optimum : float
        The optimum on the true map (grid metric; inf if start and goal are not
        connected).
    must_see : ndarray of bool (H, W)
        Cells every scout must explore before an exact follower can prove the optimum:
        the optimal path, and every cell whose bound stays below the optimum with all
        other cells known (see :func:`must_see_cells`).
    path_cells : ndarray (N, 2)
        The optimal path's cells (none if infeasible).
    undercut : ndarray of bool (H, W)
        ``must_see`` without the optimal path: the cells that must be seen whichever
        optimal path the follower finds (with several optima, the returned path's cells
        need not all be seen; these do). All of ``must_see`` when infeasible.
    """

    optimum: float
    must_see: np.ndarray
    path_cells: np.ndarray
    undercut: np.ndarray


_OFFSETS = [(-1, 0), (1, 0), (0, -1), (0, 1), (-1, -1), (-1, 1), (1, -1), (1, 1)]


def _through_one(dist: np.ndarray, cost: np.ndarray, c_min: float, r: float) -> np.ndarray:
    """For every cell c: ``min_a dist[a] + step(a -> c)`` over its 8 neighbours a, with c
    itself at cost ``c_min`` (traversable) and the others as in ``cost`` (inf blocked);
    a diagonal step needs both orthogonal cells beside it traversable (no corner cut)."""
    h, w = cost.shape
    pd = np.full((h + 2, w + 2), np.inf)
    pd[1:-1, 1:-1] = dist
    pc = np.full((h + 2, w + 2), np.inf)
    pc[1:-1, 1:-1] = cost
    best = np.full((h, w), np.inf)
    for di, dj in _OFFSETS:
        a_d = pd[1 + di:h + 1 + di, 1 + dj:w + 1 + dj]
        a_c = pc[1 + di:h + 1 + di, 1 + dj:w + 1 + dj]
        if di and dj:
            side1 = pc[1 + di:h + 1 + di, 1:w + 1]  # (i+di, j)
            side2 = pc[1:h + 1, 1 + dj:w + 1 + dj]  # (i, j+dj)
            ok = np.isfinite(side1) & np.isfinite(side2)
            step = np.where(ok, 0.5 * r * math.sqrt(2.0) * (a_c + c_min), np.inf)
        else:
            step = 0.5 * r * (a_c + c_min)
        np.minimum(best, a_d + step, out=best)
    return best


def must_see_cells(partial: PartialMap, start: tuple[float, float],
                   goal: tuple[float, float], c_min: float) -> ProofBound:
    """A set of cells every scout must see before an exact follower proves the optimum.

    A cell ``c`` must be seen if the cheapest path through it, with ``c`` at ``c_min`` and
    every other cell at its true cost, undercuts the optimum: at termination the optimistic
    map is at most that map elementwise (unknown cells at ``c_min``), so ``c`` unexplored
    would leave an optimistic path cheaper than the optimum, which cannot be a verdict.
    The true-map fields ``D_s``, ``D_g`` give an estimate from above of that cheapest
    path, ``min_a D_s(a) + step(a, c) + min_b step(c, b) + D_g(b)``, so the test never
    marks a cell that need not be seen. An optimal path must be seen too (the returned
    one stands for it; with several optima the bound uses this one).
    """
    truth = partial.truth
    r = truth.resolution
    cost = truth.cost
    si, sj = truth.cell_of(*start)
    gi, gj = truth.cell_of(*goal)
    d_s, parent = flood_from(cost, si, sj, False, r)
    d_g = cost_to_go(cost, gi, gj, False, r)
    optimum = float(d_s[gi, gj])
    est = _through_one(d_s, cost, c_min, r) + _through_one(d_g, cost, c_min, r)
    if math.isinf(optimum):
        # Infeasible: a blocked cell that would join the start's and the goal's parts
        # must be seen (unseen, it would leave an optimistic path).
        joins = np.isfinite(est)
        return ProofBound(optimum, joins, np.empty((0, 2), np.int64), joins)
    undercut = est < optimum * (1.0 - _TIE_RTOL)
    must = undercut.copy()
    path = walk_parents(parent, si, sj, gi, gj)
    must[path[:, 0], path[:, 1]] = True
    return ProofBound(optimum, must, path, undercut)


def time_lower_bound(bound: ProofBound, partial: PartialMap, start: tuple[float, float],
                     footprint: float, v_max: float, a_max: float,
                     frame_rate: float) -> tuple[float, float]:
    """Lower bounds (s) on any scout's tau_inf from the must-see cells not yet seen in
    ``partial`` (the first frame): ``(t_reach, t_sweep)``.

    The camera sees a cell only from within ``footprint / 2`` of it (Chebyshev), so the
    farthest must-see cell is reached no sooner than the flight from rest over that
    distance less the half side; and a frame adds at most ``footprint * (|dx| + |dy|) <=
    sqrt(2) * footprint * v_max / frame_rate`` of new ground.
    """
    truth = partial.truth
    r = truth.resolution
    unseen = bound.must_see & ~partial.explored
    ii, jj = np.nonzero(unseen)
    if not ii.size:
        return 0.0, 0.0
    x = truth.origin[0] + (jj + 0.5) * r
    y = truth.origin[1] + (ii + 0.5) * r
    cheb = np.maximum(np.abs(x - start[0]), np.abs(y - start[1]))
    d = max(float(cheb.max()) - 0.5 * footprint, 0.0)
    t_reach = time_from_rest(d, v_max, a_max)
    per_frame = math.sqrt(2.0) * footprint * v_max / frame_rate / r**2
    t_sweep = max(math.ceil(ii.size / per_frame) - 1, 0) / frame_rate
    return t_reach, t_sweep


def time_from_rest(d: float, v_max: float, a_max: float) -> float:
    """Least time to cover ``d`` from rest (no stop at the end) at ``a_max``, ``v_max``."""
    d_acc = v_max**2 / (2.0 * a_max)
    if d <= d_acc:
        return math.sqrt(2.0 * d / a_max)
    return v_max / a_max + (d - d_acc) / v_max


def sufficient_set(partial: PartialMap, bound: ProofBound, start: tuple[float, float],
                   goal: tuple[float, float], c_min: float, rounds: int = 30,
                   step: float = 0.2) -> np.ndarray:
    """A set of cells (bool, H, W) whose exploration (with what ``partial`` has seen)
    proves the optimum; greedy, not minimal.

    Start from the explored cells, the must-see set and the optimal path (``E``). Each
    round computes the bound ``b`` on the map "true on E, c_min elsewhere" and adds to
    ``E`` the cells dearer than c_min (or blocked) whose bound lies in the lowest
    ``step`` of the gap between that map's lower bound and the optimum (revealing them
    raises the bounds behind them, so later rounds need fewer cells). Then every dearer
    cell whose bound still undercuts the optimum is added, until none is left.

    That is not yet enough: a path cheaper than the optimum may be left whose unseen
    cells are all at c_min, if it takes a diagonal step past an unseen blocked corner
    cell (illegal in truth, legal on the optimistic map, and the corner cell's own bound
    can lie above the optimum). So the last loop also adds the unseen blocked corner
    cells of the optimistic path while it undercuts the optimum. When it stops, no
    optimistic path undercuts the optimum: one that did would be a real path (all its
    unseen cells at c_min, no blocked corner cut), cheaper than the optimum. Cells at
    c_min need not be seen.

    The set also holds what the optimal path depends on (``bound.path_cells`` and the
    two cells beside each of its diagonal steps: corners are not cut), so that a path
    through explored cells costs the optimum: the follower's upper bound, the other half
    of the proof. The rounds above need not add those corner cells (at ``step`` 0.05 on
    ``mars:21`` they did not, and no feasible path was left).
    """
    truth = partial.truth
    r = truth.resolution
    si, sj = truth.cell_of(*start)
    gi, gj = truth.cell_of(*goal)
    chosen = bound.must_see.copy()
    if len(bound.path_cells):
        chosen.reshape(-1)[support_flat(bound.path_cells, truth.shape[1])] = True
    known = partial.explored | chosen
    dearer = ~(truth.cost <= c_min)  # blocked cells (inf) included
    target = bound.optimum * (1.0 - _TIE_RTOL)  # inf: until no optimistic path is left
    for _ in range(rounds):
        cost = np.where(known, truth.cost, c_min)
        b = cost_to_go(cost, si, sj, False, r) + cost_to_go(cost, gi, gj, False, r)
        open_ = ~known & dearer & (b < target)
        if not open_.any():
            break
        lb = float(b[open_].min())
        if math.isfinite(target):
            open_ &= b <= lb + step * (target - lb)
        else:  # infeasible: the cheapest part of what still joins them
            open_ &= b <= lb * (1.0 + step)
        known |= open_
        chosen |= open_
    while True:  # each pass adds a cell, so this ends
        cost = np.where(known, truth.cost, c_min)
        b = cost_to_go(cost, si, sj, False, r) + cost_to_go(cost, gi, gj, False, r)
        open_ = ~known & dearer & (b < target)
        if not open_.any():
            open_ = _cut_corners(cost, truth.cost, known, si, sj, gi, gj, r, target)
            if not open_.any():
                return chosen
        known |= open_
        chosen |= open_


def _cut_corners(cost: np.ndarray, true_cost: np.ndarray, known: np.ndarray, si: int,
                 sj: int, gi: int, gj: int, r: float, target: float) -> np.ndarray:
    """The unseen, truly blocked corner cells of the diagonal steps of the optimistic
    path (on ``cost``) if that path undercuts ``target``; else none."""
    out = np.zeros(cost.shape, dtype=bool)
    d_s, parent = flood_from(cost, si, sj, False, r)
    if not d_s[gi, gj] < target:
        return out
    path = walk_parents(parent, si, sj, gi, gj)
    for (a, b), (c, d) in zip(path[:-1], path[1:], strict=True):
        if a != c and b != d:
            for i, j in ((a, d), (c, b)):
                if not known[i, j] and math.isinf(true_cost[i, j]):
                    out[i, j] = True
    return out


def footprint_proof_set(partial: PartialMap, start: tuple[float, float],
                        goal: tuple[float, float], c_min: float, footprint: int
                        ) -> np.ndarray:
    """What a clairvoyant camera sees when it proves the optimum by eliminating paths:
    cells (bool, H, W), ``partial``'s explored ones included.

    Each round takes the c_min optimistic path on the map "true where seen, c_min
    elsewhere"; while it undercuts the optimum, it holds unseen cells dearer than c_min
    (or an unseen blocked corner cell it cuts: see :func:`sufficient_set`), and the
    round adds ``footprint`` x ``footprint`` cell squares centred on them, one every
    ``footprint`` cells along the path (squares tile the path, as the camera's views
    tile a flight). So it sees what a scout that knew the map would fly over to cut
    every cheaper path, greedily; not minimal, and with no tour behind it. ``footprint``
    is the camera's side in cells (>= 1).
    """
    if not (isinstance(footprint, (int, np.integer)) and footprint >= 1):
        raise PlanningError(f"footprint must be an integer >= 1, got {footprint!r}")
    truth = partial.truth
    r = truth.resolution
    si, sj = truth.cell_of(*start)
    gi, gj = truth.cell_of(*goal)
    true_cost = truth.cost
    optimum = float(flood_from(true_cost, si, sj, False, r)[0][gi, gj])
    target = optimum * (1.0 - _TIE_RTOL)  # inf: until no optimistic path is left
    seen = partial.explored.copy()
    dearer = ~(true_cost <= c_min)  # blocked cells (inf) included
    lo, hi = footprint // 2, footprint - footprint // 2
    h, w = truth.shape
    while True:
        cost = np.where(seen, true_cost, c_min)
        d_s, parent = flood_from(cost, si, sj, False, r)
        if not d_s[gi, gj] < target:
            return seen
        path = walk_parents(parent, si, sj, gi, gj)
        new = path[~seen[path[:, 0], path[:, 1]] & dearer[path[:, 0], path[:, 1]]]
        if not new.size:  # only a cut corner makes it cheaper
            new = np.argwhere(_cut_corners(cost, true_cost, seen, si, sj, gi, gj, r,
                                           target))
        if not new.size:  # a real path cheaper than the optimum: cannot be
            raise AssertionError("an optimistic path undercuts the optimum on seen cells")
        for i, j in new[::footprint]:
            seen[max(i - lo, 0):min(i + hi, h), max(j - lo, 0):min(j + hi, w)] = True


class Oracle(ProofAware):
    """The clairvoyant reference (a limit to compare with, not a method for users).

    Knows the true map: the optimum and its path from the first frame on, and which
    unexplored cells are dearer than c_min. Its gain is :class:`ProofAware`'s with what a
    scout can only learn by flying put in from the truth: UB is the optimum from the
    start; the optimal path's unexplored cells weigh 1 (they must be seen); and only
    threat cells dearer than c_min count (seeing a cell at c_min raises no bound). So
    at every step its target set is the optimal path plus the dearer cells that still
    undercut the optimum (nearly :func:`sufficient_set`, which also adds the blocked
    corner cells an optimistic path cuts: exploring that proves the optimum), and the
    scout flies a greedy tour over them (legs: best set cells seen per flight second).
    :func:`must_see_cells` and :func:`time_lower_bound` bound what any scout, this
    one included, can do.
    """

    name = "oracle"
    # A greedy clairvoyant tour: legs at reveal penalty 8 (proof_aware's route before it
    # swept its band first). Sweeping the oracle's own proof (footprint_proof_set) lane
    # by lane instead was no faster on the tuning scenes (mars:21, 22 seed 0: 192.5 s
    # and 219.5 s, the lawnmower's 209 s and 219.5 s): its lanes' extents span the map.
    scout_defaults = {"route": "legs", "reveal_penalty": 8.0}

    def __init__(self, **options: float) -> None:
        super().__init__(**options)
        self._optimum: float | None = None
        self._path_mask: np.ndarray | None = None
        self._dearer: np.ndarray | None = None

    def _truth(self, ctx: GainContext) -> None:
        truth = ctx.partial.truth
        si, sj = truth.cell_of(*ctx.start)
        gi, gj = truth.cell_of(*ctx.goal)
        d_s, parent = flood_from(truth.cost, si, sj, False, truth.resolution)
        self._optimum = float(d_s[gi, gj])
        self._path_mask = np.zeros(truth.shape, dtype=bool)
        if math.isfinite(self._optimum):
            path = walk_parents(parent, si, sj, gi, gj)
            self._path_mask[path[:, 0], path[:, 1]] = True
        self._dearer = ~(truth.cost <= ctx.c_min)

    def weight(self, ctx: GainContext) -> np.ndarray:
        if ctx.start is None:  # no problem to be clairvoyant about: path-aware
            return PathAware.weight(self, ctx)
        if self._optimum is None:
            self._truth(ctx)
        assert self._path_mask is not None and self._dearer is not None
        w = PathAware.weight(self, ctx)  # the optimistic path: decides ties
        w = w + (self._path_mask & ~ctx.partial.explored)
        if math.isfinite(self._optimum):
            known = replace(ctx, upper_bound=self._optimum)
            extra = self.threat_weights(known, self._dearer)
            if extra is not None:
                w = w + extra
        return w
