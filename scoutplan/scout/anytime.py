"""The anytime scout: path_aware's flight to the first feasible path, then proof_aware's.

See :class:`Anytime`.
"""

from __future__ import annotations

import math

from scoutplan.errors import PlanningError
from scoutplan.scout.gains import GainContext, PathAware, Scorer, summed_area, window_sums
from scoutplan.scout.proof import ProofAware, threat_set
from scoutplan.scout.tree import ROUTES

__all__ = ["Anytime"]


class Anytime(ProofAware):
    """Fly as ``path_aware`` does until a feasible path exists, then as ``proof_aware``.

    Two phases, one episode:

    1. **Feasibility.** While the follower side has no feasible path (``upper_bound``
       infinite, the episode in ``c_max`` mode), the gain is :class:`PathAware`'s and the
       scout flies the episode's own route and reveal penalty (our defaults: ``direct``,
       2), so up to the first path it flies exactly the targets ``path_aware`` flies
       with the same seed (and on an infeasible scene, its whole episode).
    2. **Proof.** From the first planning step that has a feasible path on, the gain is
       :class:`ProofAware`'s (the threat set weighted) and the route becomes
       ``then_route`` at reveal penalty ``then_penalty`` (default: ``band``, 8, as
       proof_aware flies): a sweep, lane by lane from the scout's position, of the
       threat set (the unexplored cells through which a path cheaper than the feasible
       one may still run, :func:`~scoutplan.scout.proof.threat_set`), then
       threat-weighted legs until the proof.

    Parameters
    ----------
    then_route : {"direct", "tree", "lanes", "legs", "band"}
        The route of the proof phase.
    then_penalty : float
        The reveal penalty of the proof phase (>= 0).
    band : float
        Route ``band`` sweeps the unexplored cells whose bound is below ``band`` times
        LB and below UB (default ``inf``: the whole threat set).
    threat_weight, power, horizon, far_weight, block, gap
        Those of :class:`ProofAware`; ``horizon`` and ``far_weight`` also shape the
        first phase's path-aware gain.

    Notes
    -----
    Why: neither method is best on all three times (issue 29). path_aware reaches the
    first path soonest (96 s on the authors' maps, proof_aware 187 s): its c_max
    optimistic path leads straight to a feasible corridor. But then it chases the c_min
    optimistic path from one route to the next and proves the optimum late (tau_inf
    352 s against 188 s): on the tuning scenes (mars:20-29, seed 0) that path moved by
    more than a footprint (40 m) 150 times after the first path, 58 of them back to a
    route it had left. proof_aware sweeps a band from the first second, which sees what
    the proof needs at full speed but finds no path until the sweep crosses one.

    Why the whole threat set, and not proof_aware's band: proof_aware draws its band
    (bound below 1.1 LB) before any UB exists; here UB is known, and a cell whose bound
    is at least UB can hide no cheaper path. The threat set only shrinks as the scout
    flies (bounds rise, UB falls), so the monotone sweep is never called back to a lane
    it has flown; the band below 1.1 LB grows as LB rises, behind the sweep too.

    Measured (``experiments/dev/anytime_tune.py``, ``results/proof/anytime_tuning.txt``,
    grid A*, budget 1500 s; ratios of means to path_aware's): on mars:20-29 with start
    and goal in opposite corners (seeds 0-2) tau_first 1.00x, tau* 0.71x, tau_inf 0.67x
    (proof_aware's band after the first path: 0.71x, 0.69x; threat-weighted legs alone:
    0.85x, 0.75x; proof_aware itself: 2.10x, 0.57x, 0.46x); with the other placements
    (seed 0) 1.00x, 0.55x, 0.63x. Variants that did not help: exact bound fields
    (``block=1``), only the deeper half of the threat set, the nearest-stretch lanes
    route. On infeasible scenes no feasible path ever exists, so it flies path_aware's
    episode: the same tau_inf on the closed boxes. The sweep costs most of its time:
    after path_aware's first path (about 87 s) the threat set still covers most of the
    map, and the proof needs about 0.9 of it seen (proof_aware, sweeping from the start
    while LB is low, about 0.75).

    Held out (``results/sweeps/anytime/report.md``: scenes never used for tuning,
    three sizes, five placements, the authors' maps): tau_first 1.00x everywhere, tau*
    0.68-1.00x, tau_inf 0.61-0.86x path_aware's, so it misses the issue's tau_inf bar
    (0.65x) on most classes, and proof_aware (0.44-0.53x) stays the fastest prover:
    after the first path, tau_inf is about tau_first plus proof_aware's whole flight.
    Hence not the default method (:data:`scoutplan.scout.policy.DEFAULT_METHOD`).

    The episode's recorded configuration is the first phase's (route, reveal penalty);
    the second phase's are this gain's own options.
    """

    name = "anytime"
    # The first phase flies path_aware's settings: the toolkit's defaults.
    scout_defaults: dict = {}

    def __init__(self, then_route: str = "band", then_penalty: float = 8.0,
                 threat_weight: float = 0.05, power: float = 2.0,
                 horizon: float = 40.0, far_weight: float = 0.1, block: int = 4,
                 gap: float = math.inf, band: float = math.inf) -> None:
        super().__init__(threat_weight, power, horizon, far_weight, block, gap, band)
        if then_route not in ROUTES:
            raise PlanningError(f"then_route must be one of {', '.join(ROUTES)}, got "
                                f"{then_route!r}")
        if not (isinstance(then_penalty, (int, float)) and math.isfinite(then_penalty)
                and then_penalty >= 0):
            raise PlanningError(f"then_penalty must be a finite number >= 0, got "
                                f"{then_penalty!r}")
        self.then_route, self.then_penalty = then_route, float(then_penalty)
        # Phase 1's gain, with PathAware's fast scorer (a subclass with a weight of its
        # own takes the whole-map path in PathAware.prepare); same weights, same bits.
        self._path = PathAware(horizon, far_weight)

    def phase(self, upper_bound: float) -> tuple[str, float] | None:
        """The route and reveal penalty to fly from now on (the planner enters them
        once), or None: keep the episode's (phase 1, no feasible path yet)."""
        if math.isfinite(upper_bound):
            return self.then_route, self.then_penalty
        return None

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
        cells = ~ctx.partial.explored & (b < limit)
        if math.isfinite(ctx.upper_bound):
            cells &= threat_set(b, ctx.partial.explored, ctx.upper_bound)
        table = summed_area(cells)
        return lambda windows: window_sums(table, windows)
