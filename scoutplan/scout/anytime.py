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
       with the same seed.
    2. **Proof.** From the first planning step that has a feasible path on, the gain is
       :class:`ProofAware`'s (the threat set weighted) and the route becomes
       ``then_route`` at reveal penalty ``then_penalty`` (default: ``band``, 8, as
       proof_aware flies): a sweep, lane by lane from the scout's position, of the band
       of cells through which a path could cost little more than the lower bound, then
       threat-weighted legs until the proof.

    Parameters
    ----------
    then_route : {"direct", "tree", "lanes", "legs", "band"}
        The route of the proof phase.
    then_penalty : float
        The reveal penalty of the proof phase (>= 0).
    threat_weight, power, horizon, far_weight, block, gap, band
        Those of :class:`ProofAware`; ``horizon`` and ``far_weight`` also shape the
        first phase's path-aware gain.

    Notes
    -----
    Why: neither method is best on all three times (issue 29). path_aware reaches the
    first path soonest (96 s on the authors' maps, proof_aware 187 s): its c_max
    optimistic path leads straight to a feasible corridor. But then it chases the c_min
    optimistic path from one homotopy class to the next and proves the optimum late
    (tau_inf 352 s against 188 s). proof_aware sweeps the band from the first second,
    which sees what the proof needs at full speed but finds no path until the sweep
    crosses one. Anytime takes each where it is best; the time spent in phase 1 is not
    lost to the proof, since path_aware's corridor lies in the band (the c_max path is a
    cheap path, and the sweep's lanes only weigh cells still unexplored).

    The episode's recorded configuration is the first phase's (route, reveal penalty);
    the second phase's are this gain's own options.
    """

    name = "anytime"
    # The first phase flies path_aware's settings: the toolkit's defaults.
    scout_defaults: dict = {}

    def __init__(self, then_route: str = "band", then_penalty: float = 8.0,
                 threat_weight: float = 0.05, power: float = 2.0,
                 horizon: float = 40.0, far_weight: float = 0.1, block: int = 4,
                 gap: float = math.inf, band: float = 1.1) -> None:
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
        """ProofAware's band, cut to the threat set: the unexplored cells whose bound is
        below ``band`` times LB and below UB.

        Why: in this phase UB is known, and a cell whose bound is at least UB can hide no
        cheaper path (:func:`~scoutplan.scout.proof.threat_set`). ProofAware's band is
        drawn before any UB exists; here the cut keeps the sweep off ground that can no
        longer matter, and since LB only rises the uncut band grows as the scout flies,
        calling it back to lanes it has flown (measured on mars:20 seed 0: tau_inf 376 s
        uncut)."""
        if ctx.start is None:
            return None
        b = self._fields(ctx).bound(ctx.partial, ctx.c_min)
        limit = self.band * float(b.min())
        cells = ~ctx.partial.explored & (b < limit)
        if math.isfinite(ctx.upper_bound):
            cells &= threat_set(b, ctx.partial.explored, ctx.upper_bound)
        table = summed_area(cells)
        return lambda windows: window_sums(table, windows)
