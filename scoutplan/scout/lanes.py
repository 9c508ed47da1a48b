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

__all__ = ["Lanes"]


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

    Notes
    -----
    Lanes run along the longer side, their centres ``F/2, 3F/2, ...`` from the lower
    edge and the last one at ``F/2`` from the upper edge, so that the camera, which sees
    every cell whose centre lies within ``F/2`` of it, covers the whole map. A side
    shorter than ``F`` gets one lane (or one point) in its middle.
    """

    def __init__(self, bounds: tuple[float, float, float, float], footprint: float,
                 spacing: float) -> None:
        xmin, ymin, xmax, ymax = bounds
        half = 0.5 * footprint
        along_x = xmax - xmin >= ymax - ymin
        a0, a1 = (xmin, xmax) if along_x else (ymin, ymax)  # along the lanes
        c0, c1 = (ymin, ymax) if along_x else (xmin, xmax)  # across them
        if c1 - c0 <= footprint:
            across = np.array([0.5 * (c0 + c1)])
        else:
            across = np.arange(c0 + half, c1 - half, footprint)
            if across[-1] < c1 - half - 1e-9:
                across = np.append(across, c1 - half)
        if a1 - a0 <= footprint:
            along = np.array([0.5 * (a0 + a1)])
        else:
            n = max(int(round((a1 - a0 - footprint) / spacing)) + 1, 2)
            along = np.linspace(a0 + half, a1 - half, n)
        self.along_x = along_x
        self.half = half
        self.across = across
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
