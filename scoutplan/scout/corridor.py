"""The ``corridor`` route: long straight flights along the optimistic path.

Why: the first feasible path needs the optimistic path's cells seen from start to goal,
and the camera sees a strip one footprint wide along a straight flight. A flight of
best gain per second to a viewpoint about a footprint away (the ``direct`` route)
stops every 40 m or so, and each rest-to-rest flight costs its ramp (3.3 s at the
default 10 m/s and 3 m/s^2): on mars:20 (seed 0) path_aware's first path came at 78.5 s,
where a straight flight from the start to the goal's view takes about 40 s. A flight
straight to the farthest point of the path that keeps every path point before it in
view sees the same cells with far fewer stops.
"""

from __future__ import annotations

import numpy as np

from scoutplan.scout.gains import path_samples

__all__ = ["CORRIDOR_LEAST", "CORRIDOR_REACH", "CORRIDOR_SHARE", "corridor_target"]

#: The longest corridor flight (m): three footprints. Chosen on the tuning scenes
#: mars:20-29 (``experiments/dev/anytime_tune.py``, anytime's first phase, no share
#: limit): 60 m gave tau_first 0.93x path_aware's, 120 m 0.71x, 200 m 0.70x but a later
#: proof.
CORRIDOR_REACH = 120.0
#: Nor farther than this share of the way from the scout to the goal (at least
#: ``CORRIDOR_LEAST`` m): the path's far part is the likeliest to move once more is
#: seen, and near the goal (or on a small scene) a long flight overshoots. Chosen on the
#: tuning scenes: on closed boxes (seeds 10-19) tau_inf 0.93x path_aware's with the
#: share 0.5, 1.12x without; on mars:20-29, corners, 0.61x against 0.63x.
CORRIDOR_SHARE = 0.5
CORRIDOR_LEAST = 20.0


def corridor_target(pos: np.ndarray, path: np.ndarray | None, explored: np.ndarray,
                    origin: tuple[float, float], resolution: float, footprint: float,
                    reach: float, margin: float = 4.0,
                    goal: tuple[float, float] | None = None, share: float = CORRIDOR_SHARE
                    ) -> np.ndarray | None:
    """Where to fly next along ``path``, or None when no point of it is unexplored.

    The flight goes straight from ``pos`` to the farthest point ``q`` of the path such
    that every path point from the first unexplored one up to ``q`` lies within
    ``footprint / 2 - margin`` (Euclidean, so within the square footprint's reach in any
    heading) of the straight flight, and the flight is at most ``reach`` metres long
    (with a ``goal``: at most ``share`` times the scout's distance to it, or
    ``CORRIDOR_LEAST`` m if that is more).

    Parameters
    ----------
    pos : ndarray (2,)
        The scout's position, world (x, y).
    path : ndarray (N, 2) or None
        The optimistic path, world (x, y), start to goal.
    explored : ndarray of bool (H, W)
    origin, resolution
        The map's geometry.
    footprint : float
        The camera's side (m).
    reach : float
        The longest flight (m): the path beyond what the scout has seen usually moves
        once more is seen, so a flight far past it is wasted.
    margin : float
        Metres kept inside the footprint's half side.
    goal : (float, float), optional
        The follower's goal, world (x, y).
    share : float
        See ``goal``.

    Returns
    -------
    ndarray (2,) or None
    """
    if path is None or len(path) < 2:
        return None
    pts, _, i, j = path_samples(np.asarray(path, dtype=np.float64), origin, resolution,
                                explored.shape)
    unseen = np.flatnonzero(~explored[i, j])
    if not unseen.size:
        return None
    first = int(unseen[0])
    if goal is not None:
        far = share * float(np.hypot(goal[0] - pos[0], goal[1] - pos[1]))
        reach = min(reach, max(far, CORRIDOR_LEAST))
    tol = max(0.5 * footprint - margin, resolution)
    best = first
    # Candidates from the first unexplored point on, no farther than ``reach``.
    d = np.hypot(*(pts[first:] - pos).T)
    for k in range(first + 1, len(pts)):
        if d[k - first] > reach:
            break
        if _max_offset(pos, pts[k], pts[first:k + 1]) > tol:
            break
        best = k
    return pts[best].copy()


def _max_offset(a: np.ndarray, b: np.ndarray, pts: np.ndarray) -> float:
    """The largest distance from ``pts`` to the segment ``a``-``b``."""
    ab = b - a
    n2 = float(ab @ ab)
    t = np.zeros(len(pts)) if n2 == 0 else np.clip((pts - a) @ ab / n2, 0.0, 1.0)
    return float(np.hypot(*(pts - (a + t[:, None] * ab)).T).max())
