"""The ``lanes`` route: a boustrophedon sweep whose lanes are clipped to what the method
still weighs.

Why: a scout that proves the optimum must see much of the map (on the authors' maps the
path-aware scout ends at 55-75 % coverage), and every rest-to-rest flight costs its
acceleration and braking (3.3 s at the default 10 m/s and 3 m/s^2). A sweep sees the
most new ground per second of flight: one footprint wide, at full speed, with a stop only
at the end of a lane.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["Lanes", "lane_centres"]


def lane_centres(lo: float, hi: float, footprint: float) -> np.ndarray:
    """Lane centres one footprint apart whose strips cover ``[lo, hi]``: the first at
    ``lo + F/2``, the last at ``hi - F/2`` (one in the middle if it is narrower)."""
    half = 0.5 * footprint
    if hi - lo <= footprint:
        return np.array([0.5 * (lo + hi)])
    c = np.arange(lo + half, hi - half, footprint)
    if c[-1] < hi - half - 1e-9:
        c = np.append(c, hi - half)
    return c


class Lanes:
    """Lane geometry over a map and the choice of the next lane flight.

    Parameters
    ----------
    bounds : (xmin, ymin, xmax, ymax)
        The map's extent, metres.
    footprint : float
        Side of the camera's square footprint, metres: the lane spacing, so that the
        lanes' views tile the map.
    spacing : float
        Distance between the sample points along a lane, metres (the map's resolution:
        a lane's stretch then ends within a cell of the last weighted view).
    along_x : bool, optional
        Lanes along x (True) or y (False); default: along the longer side.

    Notes
    -----
    Lanes run along the longer side (or as ``along_x`` says), their centres ``F/2, 3F/2,
    ...`` from the lower edge and the last one at ``F/2`` from the upper edge, so that the
    camera, which sees every cell whose centre lies within ``F/2`` of it, covers the
    whole map. A side shorter than ``F`` gets one lane (or one point) in its middle.
    """

    def __init__(self, bounds: tuple[float, float, float, float], footprint: float,
                 spacing: float, along_x: bool | None = None) -> None:
        xmin, ymin, xmax, ymax = bounds
        half = 0.5 * footprint
        if along_x is None:
            along_x = xmax - xmin >= ymax - ymin
        a0, a1 = (xmin, xmax) if along_x else (ymin, ymax)  # along the lanes
        c0, c1 = (ymin, ymax) if along_x else (xmin, xmax)  # across them
        across = lane_centres(c0, c1, footprint)
        if a1 - a0 <= footprint:
            along = np.array([0.5 * (a0 + a1)])
        else:
            n = max(int(round((a1 - a0 - footprint) / spacing)) + 1, 2)
            along = np.linspace(a0 + half, a1 - half, n)
        self.along_x = along_x
        self.half = half
        self.across = across
        self._sweep_dir = 0  # sweep_target's direction across the lanes (0: not begun)
        self.points = [
            np.column_stack((along, np.full_like(along, c))) if along_x
            else np.column_stack((np.full_like(along, c), along))
            for c in across
        ]

    def next_target(self, pos: np.ndarray,
                    weighs: Callable[[int], np.ndarray]) -> np.ndarray | None:
        """Where to fly next from ``pos``, or None when no lane has weight left.

        ``weighs(k)`` gives, per sample point of lane ``k``, whether its view holds a
        cell the method weighs (gain > 0). A lane's *stretches* are its runs of such
        points, split where two lie more than a footprint apart. When the scout is on a
        lane and within one of its stretches (or less than half a footprint beyond an
        end), it flies to that stretch's far end: it finishes the stretch. Otherwise it
        flies to the nearest end of the nearest stretch (ties: the lower lane). So a
        sliver left behind (a few cells that the frames of an earlier flight just
        missed) waits until it is the nearest, instead of calling the scout back along a
        whole lane.
        """
        axis = 0 if self.along_x else 1
        along_pos, across_pos = pos[axis], pos[1 - axis]
        best: tuple[float, np.ndarray] | None = None
        for k, pts in enumerate(self.points):
            live = np.flatnonzero(weighs(k))
            if not live.size:
                continue
            on_lane = abs(self.across[k] - across_pos) < 1e-9
            cuts = np.flatnonzero(np.diff(pts[live, axis]) > 2 * self.half) + 1
            for run in np.split(live, cuts):
                ends = pts[[run[0], run[-1]]]
                d = np.hypot(*(ends - pos).T)
                if on_lane and (ends[0, axis] - self.half <= along_pos
                                <= ends[1, axis] + self.half):
                    return ends[int(np.argmax(d))].copy()  # finish the stretch
                near = int(np.argmin(d))
                if best is None or d[near] < best[0]:
                    best = (float(d[near]), ends[near].copy())
        return None if best is None else best[1]

    def sweep_target(self, pos: np.ndarray,
                     weighs: Callable[[int], np.ndarray]) -> np.ndarray | None:
        """Where to fly next from ``pos`` in a monotone sweep, or None when no lane has
        weight left.

        Unlike :meth:`next_target`, the lanes are taken in order across the map: the
        scout finishes the lane it is on (flying its whole weighted extent, gaps
        included, to its far end), then moves on to the next lane that holds weight in
        its direction of travel; only when none is left that way does it turn back.
        The first lane is the extreme weighted lane nearer the scout, so one pass
        covers the rest. A lane's weighted extent runs from its first to its last
        weighted point: flying over a gap at full speed costs less than stopping twice.
        """
        axis = 0 if self.along_x else 1
        along_pos, across_pos = pos[axis], pos[1 - axis]
        extents: dict[int, np.ndarray] = {}
        for k, pts in enumerate(self.points):
            live = np.flatnonzero(weighs(k))
            if live.size:
                extents[k] = pts[[live[0], live[-1]]]
        if not extents:
            self._sweep_dir = 0
            return None
        here = int(np.argmin(np.abs(self.across - across_pos)))
        on_lane = abs(self.across[here] - across_pos) < 1e-9
        if on_lane and here in extents:
            ends = extents[here]
            if ends[0, axis] - self.half <= along_pos <= ends[1, axis] + self.half:
                d = np.hypot(*(ends - pos).T)
                return ends[int(np.argmax(d))].copy()  # finish the lane
        lanes = np.array(sorted(extents))
        if self._sweep_dir == 0:  # start at the extreme weighted lane nearer the scout
            lo, hi = lanes[0], lanes[-1]
            first_low = abs(self.across[lo] - across_pos) <= abs(self.across[hi] - across_pos)
            self._sweep_dir = 1 if first_low else -1
            k = int(lo if first_low else hi)
        else:
            # Strictly ahead: what the frames of the lane just flown missed waits for
            # the way back.
            ahead = lanes[lanes * self._sweep_dir > here * self._sweep_dir]
            if not ahead.size:  # turn back: every lane left lies behind (or is here)
                self._sweep_dir = -self._sweep_dir
                ahead = lanes[lanes * self._sweep_dir >= here * self._sweep_dir]
            k = int(ahead[np.argmin(np.abs(ahead - here))])
        ends = extents[k]
        d = np.hypot(*(ends - pos).T)
        return ends[int(np.argmin(d))].copy()
