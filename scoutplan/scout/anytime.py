"""The anytime scout: straight along the optimistic path to the first feasible path, then a
sweep of what can still hide a cheaper one.

See :class:`Anytime`.
"""

from __future__ import annotations

import math

from scoutplan.errors import PlanningError
from scoutplan.scout.corridor import CORRIDOR_REACH, CORRIDOR_SHARE
from scoutplan.scout.gains import GainContext, PathAware, Scorer, window_sums
from scoutplan.scout.proof import ProofAware, band_table
from scoutplan.scout.tree import ROUTES

__all__ = ["Anytime"]


class Anytime(ProofAware):
    """Fly straight from start to goal to the first feasible path, then sweep what can
    still hide a cheaper one on lanes parallel to that line, from the middle out.

    Two phases, one episode:

    1. **Feasibility.** While the follower side has no feasible path (``upper_bound``
       infinite, the episode in ``c_max`` mode), the gain is :class:`PathAware`'s and the
       scout flies route ``first_route``. The default, ``"beeline"``: straight along the
       line from start to goal (the middle lane of
       :class:`~scoutplan.scout.aligned.AlignedLanes`, bending along the map's edge where
       the line runs out), then route ``"corridor"``
       (:func:`~scoutplan.scout.corridor.corridor_target`: straight flights along the
       optimistic path, each to the farthest point of it, up to ``reach`` m away and
       ``share`` of the way to the goal, that keeps the path in view on the way) until
       the first path. When start and goal lie less than four footprints apart there is
       no beeline: the corridor from the start. ``first_route="corridor"`` flies the
       corridor from the start; ``first_route=None`` the episode's own route and reveal
       penalty (our defaults: ``direct``, 2): then, up to the first path, exactly the
       targets ``path_aware`` flies with the same seed.
    2. **Proof.** From the first planning step that has a feasible path on, the gain is
       :class:`ProofAware`'s (the threat set weighted) and the route becomes
       ``then_route`` at reveal penalty ``then_penalty`` (default: ``aligned``, 8): a
       sweep of the threat set (the unexplored cells through which a path cheaper than
       the feasible one may still run, :func:`~scoutplan.scout.proof.threat_set`) on the
       lanes parallel to the line from start to goal, from the middle out (each lane
       over its extent that holds threat cells, the next one always beside the lanes
       flown), then threat-weighted legs until the proof. ``then_route="band"`` sweeps
       axis lanes instead, lane by lane from the scout's position (the previous
       default, as proof_aware flies).

    Parameters
    ----------
    first_route : {"beeline", "corridor", "direct", "tree", "lanes", "legs", "band", \
"aligned"} or None
        The route of the feasibility phase (None: the episode's ``route`` option).
    first_horizon : float or None
        The ``horizon`` of the feasibility phase's path-aware gain (None: ``horizon``;
        ``inf``: eq. 7, every unexplored optimistic-path cell weighs 1).
    reach : float
        The longest flight of route ``"corridor"`` (m, > 0).
    share : float
        Nor farther than this share of the scout's distance to the goal (at least 20 m;
        ``inf``: no such limit).
    then_route : {"aligned", "band", "direct", "tree", "lanes", "legs", "corridor", \
"beeline"}
        The route of the proof phase.
    then_penalty : float
        The reveal penalty of the proof phase (>= 0).
    band : float
        Routes ``aligned`` and ``band`` sweep the unexplored cells whose bound is below
        ``band`` times LB and below UB (default ``inf``: the whole threat set).
    threat_weight, power, horizon, far_weight, block, gap
        Those of :class:`ProofAware`; ``horizon`` and ``far_weight`` also shape the
        first phase's path-aware gain.

    Notes
    -----
    Why: neither method is best on all three times (issue 29). path_aware reaches the
    first path sooner than proof_aware (96 s on the authors' maps against 187 s): its
    c_max optimistic path leads straight to a feasible corridor. But then it chases the
    c_min optimistic path from one route to the next and proves the optimum late (tau_inf
    352 s against 188 s): on the tuning scenes (mars:20-29, seed 0) that path moved by
    more than a footprint (40 m) 150 times after the first path, 58 of them back to a
    route it had left. proof_aware sweeps a band from the first second, which sees what
    the proof needs at full speed but finds no path until the sweep crosses one.

    Why the beeline and the aligned lanes: the proof phase's sweep costs most of the
    time (the proof ends inside it, at 64-100 % coverage), and the first path and the
    optimum most often run near the line from start to goal. Axis lanes serve neither:
    the corridor's strip, diagonal to them, saved the sweep little (it still flew every
    lane whole), and a diagonal optimum crosses every lane, so it was complete, and the
    threat set cut by it, only when the sweep was. On lanes along that line the beeline
    is the sweep's middle lane, the optimum lies within its first lanes, the upper bound
    falls early and the outer lanes are cut short; and the camera's axis-aligned square
    sweeps a wider strip on a slanted lane (1.4 footprints along a 4:3 map's diagonal).
    On a short way (under four footprints, the closed boxes' 92.5 m) the corridor's
    flights of at most half the way are quicker than a flight straight to the goal,
    which crosses the walls that must be seen whole (tuning boxes: tau_inf 0.93x
    path_aware's, 1.06x with a beeline on every way).

    Why the corridor: path_aware flies to viewpoints about a footprint away, rest to
    rest, and each stop costs its ramp (3.3 s at 10 m/s and 3 m/s^2); on mars:20 (seed
    0) its first path came at 78.5 s, where the straight flight from start to the goal's
    view takes about 40 s. The corridor sees the same path cells in a few long flights,
    each at most half the way to the goal: on a closed box a flight to the goal crosses
    the wall that must be seen whole, and the path then flips from side to side.

    Why the whole threat set, and not proof_aware's band: proof_aware draws its band
    (bound below 1.1 LB) before any UB exists; here UB is known, and a cell whose bound
    is at least UB can hide no cheaper path. The threat set only shrinks as the scout
    flies (bounds rise, UB falls), so the monotone sweep is never called back to a lane
    it has flown; the band below 1.1 LB grows as LB rises, behind the sweep too.

    Measured on the tuning scenes (``experiments/dev/anytime_tune.py``,
    ``results/proof/anytime_tuning.txt``, grid A*, budget 1500 s; ratios of means to
    path_aware's, tau_first, tau*, tau_inf): on mars:20-29 with start and goal in
    opposite corners (seeds 0-2) 0.57x, 0.51x, 0.47x; with the other placements (seed 0)
    0.56x, 0.39x, 0.49x, and on mars:40-59 0.55x, 0.41x, 0.46x; on closed boxes
    (infeasible, seeds 10-19) tau_inf 0.93x; on mars:20-24 at 1280 x 960 0.31x, 0.34x,
    0.43x (path_aware unproven at the budget). Each half alone gives little: the beeline
    before the axis lanes' sweep (``then_route="band"``) 0.57x, 0.63x, 0.56x on the
    corners; the corridor before the aligned sweep (``first_route="corridor"``) 0.79x,
    0.61x, 0.61x. The previous default, the corridor before the axis sweep
    (``first_route="corridor", then_route="band"``): 0.79x, 0.63x, 0.61x; 0.80x, 0.54x,
    0.59x; 0.76x, 0.73x, 0.58x; 0.93x; 0.50x, 0.63x, 0.64x; that corridor without the
    share of the way (``share=inf``): 0.71x, 0.66x, 0.63x; 0.64x, 0.57x, 0.58x; closed
    boxes 1.12x. With path_aware's own first phase (``first_route=None``): 1.00x, 0.71x,
    0.67x (corners). Legs over eq. 7's path gain as the first phase
    (``first_route="legs", first_horizon=inf``): closed boxes 0.76x, corners 0.82x,
    0.68x, 0.65x, but at 1280 x 960 tau_first 0.91x against 0.50x. Variants that did
    not help: exact bound fields (``block=1``), only the deeper half of the threat set,
    the nearest-stretch lanes route, proof_aware's own band after the first path
    (tau_inf 0.69x), legs only (0.75x), lanes at 45 degrees swept from corner to corner
    after the corridor (0.84x, branch ``diag``), lane ends cut where a view holds few
    threat cells, a corridor reach of 60 m or 200 m, and an elbow before the axis sweep
    (across the lanes to the goal's lane, then along it; branch ``elbow-route``: 0.73x,
    0.63x, 0.56x on the corners; held out it found the optimum late, tau* up to 1.01x).
    An enclosure check in the first phase (branch ``enclosure-check``, stop 39: legs over
    the frontier of the seen free cells joined to an end, while that frontier is under
    one view's perimeter and under its size at first sight): tuning boxes tau_inf 63.6 s
    -> 54.7 s, 39 of 40 feasible tuning scenes unchanged, but it fired at the authors'
    maps' corner start (tau_inf +57.5-59.5 s); see ``docs/paper/beyond.md``.
    On infeasible scenes no feasible path ever exists, so it flies the first phase to the
    end.

    Held out (``results/sweeps/anytime/report.md``: scenes never used for tuning,
    three sizes, five placements, the authors' maps): tau_first 0.30-0.62x, tau*
    0.24-0.60x, tau_inf 0.30-0.56x path_aware's, and 0.89x on the closed boxes: the
    issue's bars (1.1x, 0.8x, 0.65x, and no worse on the boxes) hold on every class.
    Hence the default method (:data:`scoutplan.scout.policy.DEFAULT_METHOD`). Its weak
    spot: the ten 640 x 480 layouts added to the study at stop 36 (never flown before)
    with the other placements alone give tau* 1.19x and tau_inf 0.66x (ten more flown at
    stop 37: 0.53x, 0.56x). Where start and goal
    lie close, path_aware's chase of the optimistic path often finds the optimum at
    once, while the beeline's first path is not optimal and the sweep finds the
    optimum late.

    The episode's recorded configuration is the episode's route and reveal penalty
    (the fallback of route "corridor"); the phases' routes are this gain's options.
    """

    name = "anytime"
    # The first phase flies path_aware's settings: the toolkit's defaults.
    scout_defaults: dict = {}

    def __init__(self, first_route: str | None = "beeline",
                 first_horizon: float | None = None,
                 reach: float = CORRIDOR_REACH, share: float = CORRIDOR_SHARE,
                 then_route: str = "aligned", then_penalty: float = 8.0,
                 threat_weight: float = 0.05, power: float = 2.0,
                 horizon: float = 40.0, far_weight: float = 0.1, block: int = 4,
                 gap: float = math.inf, band: float = math.inf) -> None:
        super().__init__(threat_weight, power, horizon, far_weight, block, gap, band)
        for name, route in (("first_route", first_route), ("then_route", then_route)):
            if route not in ROUTES and not (name == "first_route" and route is None):
                raise PlanningError(f"{name} must be one of {', '.join(ROUTES)}"
                                    f"{' or None' if name == 'first_route' else ''}, got "
                                    f"{route!r}")
        if not (isinstance(reach, (int, float)) and math.isfinite(reach) and reach > 0):
            raise PlanningError(f"reach must be a finite number > 0, got {reach!r}")
        if first_horizon is None:
            first_horizon = horizon
        if not (isinstance(first_horizon, (int, float)) and first_horizon > 0):
            raise PlanningError(f"first_horizon must be > 0 (inf: eq. 7), got "
                                f"{first_horizon!r}")
        if not (isinstance(then_penalty, (int, float)) and math.isfinite(then_penalty)
                and then_penalty >= 0):
            raise PlanningError(f"then_penalty must be a finite number >= 0, got "
                                f"{then_penalty!r}")
        if not (isinstance(share, (int, float)) and share > 0):
            raise PlanningError(f"share must be a number > 0 (inf: no limit), got {share!r}")
        self.first_route, self.corridor_reach = first_route, float(reach)
        self.corridor_share = float(share)
        self.then_route, self.then_penalty = then_route, float(then_penalty)
        # Phase 1's gain, with PathAware's fast scorer (a subclass with a weight of its
        # own takes the whole-map path in PathAware.prepare); same weights, same bits.
        self._path = PathAware(first_horizon, far_weight)

    def phase(self, upper_bound: float) -> tuple[str, float | None] | None:
        """The route and reveal penalty to fly from now on (the planner enters each
        once; a penalty of None keeps the episode's), or None: keep the episode's."""
        if math.isfinite(upper_bound):
            return self.then_route, self.then_penalty
        if self.first_route is None:
            return None
        return self.first_route, None

    def prepare(self, ctx: GainContext) -> Scorer:
        if not math.isfinite(ctx.upper_bound):
            return self._path.prepare(ctx)
        return super().prepare(ctx)

    def band_scorer(self, ctx: GainContext) -> Scorer | None:
        """The unexplored cells whose bound is below ``band`` times LB and below UB (with
        the default ``band=inf``: the threat set), counted.

        Why: in this phase UB is known, and a cell whose bound is at least UB can hide no
        cheaper path (:func:`~scoutplan.scout.proof.threat_set`); that set only shrinks.
        ProofAware's band (below 1.1 LB, drawn before any UB exists) grows as LB rises,
        behind the sweep too, and calls the scout back to lanes it has flown: on mars:20
        seed 0, tau_inf 376 s with it, 246.5 s with the threat set."""
        if ctx.start is None:
            return None
        b = self._fields(ctx).bound(ctx.partial, ctx.c_min)
        limit = self.band * float(b.min())
        # One pass: summed_area(~explored & (b < limit) [& threat_set(b, explored, UB)]).
        table = band_table(b, ctx.partial.explored, limit, ctx.upper_bound)
        return lambda windows: window_sums(table, windows)
