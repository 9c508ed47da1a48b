"""The ``elbow`` route: to the first feasible path along two flights that are lanes of
the sweep that follows.

Why: a proof sees most of the map (the threat set's sweep ends at 64-100 % coverage),
and a sweep is cheapest as a boustrophedon of long lanes. The ``corridor`` route finds
the first path along the optimistic path, diagonal to those lanes, so the strip it sees
saves the sweep little: after it the sweep still flies every lane whole. The elbow
flies across the lanes from the start to the goal's lane (the *spine*), then along that
lane to the goal: a first path if the strip it sees is passable, and both flights are
part of the sweep (the spine stands for the lanes' near ends, the goal's lane is swept).
Measured on the tuning scenes (``experiments/dev/anytime_tune.py``): with start and goal
in opposite corners of 320 x 240 m the strip was passable on 7 of 10 layouts.
"""

from __future__ import annotations

import numpy as np

from scoutplan.scout.lanes import Lanes

__all__ = ["ELBOW_LEAST", "elbow_targets"]

#: No elbow when start and goal lie closer than this many footprints apart: on a short
#: way (the closed boxes' 92.5 m) the sweep is short too and the corridor is quicker.
#: Chosen on the tuning boxes (``box:closed?seed=10..19``: tau_inf 1.04x path_aware's
#: with the elbow, 0.93x without).
ELBOW_LEAST = 4.0


def elbow_targets(pos: np.ndarray, goal: tuple[float, float], lanes: Lanes,
                  start: tuple[float, float] | None = None) -> list[np.ndarray]:
    """The elbow's two targets from ``pos``: across the lanes to the goal's lane, then
    along it to the goal; none when start and goal lie less than :data:`ELBOW_LEAST`
    footprints apart.

    Parameters
    ----------
    pos : (2,) array
        The scout's position, world metres.
    goal : (float, float)
        The follower's goal.
    lanes : Lanes
        The sweep's lanes (their axis, centres and sample points).
    start : (float, float), optional
        The follower's start (default: ``pos``), for the distance rule.

    Returns
    -------
    list of (2,) arrays
        ``[spine_end, lane_end]``. The goal's lane is the lane whose centre is nearest
        the goal's across coordinate (the lower one on a tie); the spine ends on it at
        the scout's along coordinate, the lane at the goal's, both clamped to the lanes'
        extent (``F/2`` in from the map's edges, as the sweep's lane ends).

    Notes
    -----
    The goal may lie up to ``F/2`` off its lane, just outside the view; then the
    corridor that follows sees it with one short flight. Moving the lane toward the goal
    instead (until the goal lay 4 m inside the view) cost the sweep more: the flown
    strip then straddles two lanes, and both are flown whole (on the tuning scenes with
    start and goal at the middles of two sides, tau_inf 258 s against 225 s on mars:21).
    """
    pos = np.asarray(pos, dtype=np.float64)
    g = np.asarray(goal, dtype=np.float64)
    s = pos if start is None else np.asarray(start, dtype=np.float64)
    footprint = 2.0 * lanes.half
    if np.hypot(*(g - s)) < ELBOW_LEAST * footprint:
        return []
    ax = 0 if lanes.along_x else 1  # the lanes' axis
    k = int(np.argmin(np.abs(lanes.across - g[1 - ax])))
    across = float(lanes.across[k])
    lo, hi = lanes.points[k][0, ax], lanes.points[k][-1, ax]
    spine_end, lane_end = np.empty(2), np.empty(2)
    spine_end[ax], spine_end[1 - ax] = np.clip(pos[ax], lo, hi), across
    lane_end[ax], lane_end[1 - ax] = np.clip(g[ax], lo, hi), across
    return [spine_end, lane_end]
