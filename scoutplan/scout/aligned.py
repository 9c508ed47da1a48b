"""Lanes parallel to the line from start to goal, swept from the middle out.

Why: a proof sees most of the map, and a sweep of long lanes sees it cheapest; the first
feasible path and the optimum most often run near the line from start to goal. Lanes
along the map's axes serve the first and not the second: a diagonal path crosses every
lane, so the optimum is complete only when the sweep is, and the flight that found the
first path (along the path, diagonal to the lanes) saves the sweep little. Lanes along
the line from start to goal serve both: the middle lane *is* that line (route
``"beeline"`` flies it to the first path), the optimum usually lies within the first
lanes of the sweep, so the upper bound falls early and the threat set, which the lanes
are clipped to, shrinks before the outer lanes are flown. And the camera's square stays
axis-aligned whatever the heading, so a slanted lane sweeps a wider strip (at the
heading of a 4:3 map's diagonal, 1.4 footprints).

Measured on the tuning scenes (``experiments/dev/anytime_tune.py``; anytime's
tau_first, tau*, tau_inf over path_aware's, mars:20-29 with start and goal in opposite
corners): 0.57x, 0.51x, 0.47x with the beeline and these lanes; 0.57x, 0.63x, 0.56x with
the beeline and axis lanes; 0.79x, 0.61x, 0.61x with the corridor and these lanes; 0.79x,
0.63x, 0.61x with the corridor and axis lanes.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = ["AlignedLanes", "BEELINE_LEAST"]

#: No beeline when start and goal lie closer than this many footprints apart: on a
#: short way (the closed boxes' 92.5 m) the corridor's flights of at most half the way
#: are quicker, and a flight straight to the goal crosses the walls that must be seen
#: whole. On the tuning boxes (``box:closed?seed=10..19``) anytime's tau_inf is 0.93x
#: path_aware's with this rule, 1.06x with a beeline on every way. The value is a round
#: number between the boxes' 2.3 footprints and the 5 or more of the other scenes
#: (tuning and held out), not tuned. Tried at stop 37 and reverted: legs from the start
#: on a short way instead of the corridor. It looked better on the tuning boxes with
#: seed 0 (51.8 s against the corridor's 63.6 s), but legs draw their viewpoints at
#: random: with seeds 1 and 2 it gave 70.8 s and 70.0 s (the corridor draws nothing),
#: and on the study's boxes (held out, seeds 0 and 1) 62.6 s against 58.2 s.
BEELINE_LEAST = 4.0


def _inset(a0: float, a1: float, half: float) -> tuple[float, float]:
    """``[a0 + half, a1 - half]``, or its middle when that is empty."""
    if a1 - a0 > 2.0 * half:
        return a0 + half, a1 - half
    return (a0 + a1) / 2.0, (a0 + a1) / 2.0


def _span(base: np.ndarray, u: np.ndarray, bounds: tuple[float, float, float, float]
          ) -> tuple[float, float] | None:
    """The parameters ``l`` of the points ``base + l u`` inside ``bounds`` (None: none)."""
    xmin, ymin, xmax, ymax = bounds
    lam = [-math.inf, math.inf]
    for ax, (a0, a1) in enumerate(((xmin, xmax), (ymin, ymax))):
        if abs(u[ax]) < 1e-12:
            if not a0 <= base[ax] <= a1:
                return None
            continue
        l0, l1 = sorted(((a0 - base[ax]) / u[ax], (a1 - base[ax]) / u[ax]))
        lam = [max(lam[0], l0), min(lam[1], l1)]
    return (lam[0], lam[1]) if lam[0] <= lam[1] else None


def _bends(pts: np.ndarray) -> np.ndarray:
    """The indices of a polyline's points where its direction changes."""
    d = np.diff(pts, axis=0)
    if len(d) < 2:
        return np.zeros(0, dtype=np.int64)
    cross = d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0]
    dot = np.einsum("ij,ij->i", d[:-1], d[1:])
    scale = np.hypot(*d[:-1].T) * np.hypot(*d[1:].T)
    return np.flatnonzero((np.abs(cross) > 1e-6 * scale) | (dot <= 0.0)) + 1


class AlignedLanes:
    """Lanes parallel to the line from ``start`` to ``goal``, and the choice of the next
    lane flight.

    Parameters
    ----------
    bounds : (xmin, ymin, xmax, ymax)
        The map's extent, metres.
    footprint : float
        Side ``F`` of the camera's axis-aligned square footprint, metres.
    resolution : float
        The map's cell side: the spacing of a lane's sample points, and a safety margin.
    start, goal : (float, float)
        The follower's start and goal: the middle lane runs through both.
    frame_gap : float
        Distance between two frames at full speed (``v_max / frame_rate``, m).

    Notes
    -----
    In coordinates along the lanes' direction ``u = (cos t, sin t)`` and across it, the
    camera's square reaches ``F/2 (|cos t| + |sin t|)`` across; between two frames
    ``g`` apart its corner leaves a notch ``g |cos t sin t|`` deep. A lane's frames so
    see, without a gap, the strip of half width
    ``h = F/2 (|cos t| + |sin t|) - g |cos t sin t| - r`` (one cell ``r`` less, for the
    cells' discrete centres); lanes lie ``2 h`` apart, lane ``k`` at offset ``2 h k``
    across from the start (``k = 0``: through start and goal), as many as reach the map.
    Each lane is its line over the map, as far as its strip reaches (the strip's edges
    run on over the map beyond the line's own ends), sampled every ``r`` and where the
    line crosses the edges of the map shrunk by ``F/2``; its points are clamped onto
    that rectangle (where the line runs out near an edge the lane bends along it:
    clamping a view onto the rectangle moves it toward the map, never away from a map
    cell it held). ``bends`` are the indices where a lane changes direction, flown to as
    targets, since a straight flight across a bend would leave the strip. A lane
    *weighs* (``weighs`` in :meth:`sweep_target`) through a square of side ``view``,
    within its own strip and within the frame nearest any of its points, so that a lane
    once flown holds nothing more to see. Together the lanes' frames see
    the whole map but slivers along its edge, where a bend's frames fall short by a
    fraction of a cell (in 400 random draws on a 160 x 120 m map at most 0.05 % of the
    cells, all within 5 m of the edge; ``tests/scout/test_aligned.py``); the legs after
    the sweep see what a proof still needs of them.
    """

    def __init__(self, bounds: tuple[float, float, float, float], footprint: float,
                 resolution: float, start: tuple[float, float], goal: tuple[float, float],
                 frame_gap: float) -> None:
        xmin, ymin, xmax, ymax = bounds
        s, t = np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64)
        u = (t - s) / max(float(np.hypot(*(t - s))), 1e-9)
        n = np.array([-u[1], u[0]])
        c, si = abs(float(u[0])), abs(float(u[1]))
        h = 0.5 * footprint * (c + si) - frame_gap * c * si - resolution
        spacing = 2.0 * h
        self.half_width = h
        self.way = float(np.hypot(*(t - s)))  # from start to goal
        self.footprint, self.resolution = footprint, resolution
        self.view = min(2.0 * h / (c + si), footprint - frame_gap * max(c, si) - 2.0 * resolution)
        self.ks: list[int] = []
        self.points: list[np.ndarray] = []
        self.bends: list[np.ndarray] = []
        self.middle = 0
        self._block: tuple[int, int] | None = None  # the lanes flown, lowest to highest
        self._finishing: tuple[int, int] | None = None  # (lane, direction) being flown
        # Frames too far apart for the footprint (a small camera, fast flight) tile no
        # strip at all: then no lanes (the planner flies axis lanes instead).
        self.usable = h > resolution and self.view > resolution
        if not self.usable:
            return
        corners = np.array([(xmin, ymin), (xmax, ymin), (xmin, ymax), (xmax, ymax)])
        offsets = (corners - s) @ n
        lo, hi = float(offsets.min()), float(offsets.max())
        half = 0.5 * footprint
        # The rectangle the lanes' views are clamped onto (its middle, if narrower).
        rx0, rx1 = _inset(xmin, xmax, half)
        ry0, ry1 = _inset(ymin, ymax, half)
        for k in range(math.ceil((lo - h) / spacing), math.floor((hi + h) / spacing) + 1):
            base = s + float(np.clip(k * spacing, lo + resolution, hi - resolution)) * n
            # The line's parameter over the map, as far as its strip reaches (the
            # strip's edges run on over the map beyond the line's own ends).
            spans = [_span(base + e * n, u, bounds) for e in (-h, 0.0, h)]
            spans = [sp for sp in spans if sp is not None] or [(0.0, 0.0)]
            lam = [min(sp[0] for sp in spans), max(sp[1] for sp in spans)]
            m = max(math.ceil((lam[1] - lam[0]) / resolution) + 1, 2)
            # Sampled every cell, and where the line crosses the shrunk map's edges: a
            # bend there lies on both its pieces, so each is flown exactly.
            cross = [(e - base[ax]) / u[ax] for ax, edges in ((0, (rx0, rx1)), (1, (ry0, ry1)))
                     if abs(u[ax]) >= 1e-12 for e in edges]
            ls = np.linspace(lam[0], lam[1], m)
            ls = np.unique(np.r_[ls, [c for c in cross if lam[0] < c < lam[1]]])
            pts = base + ls[:, None] * u
            pts = np.column_stack((np.clip(pts[:, 0], rx0, rx1), np.clip(pts[:, 1], ry0, ry1)))
            pts = pts[np.r_[True, np.hypot(*np.diff(pts, axis=0).T) > 1e-9]]
            self.ks.append(k)
            self.points.append(pts)
            self.bends.append(_bends(pts))
        self.middle = int(np.argmin(np.abs(self.ks)))

    def beeline(self, pos: np.ndarray) -> list[np.ndarray]:
        """The middle lane's targets from ``pos``: its point nearest ``pos``, then its
        bends and its end toward the goal; none when start and goal lie less than
        :data:`BEELINE_LEAST` footprints apart."""
        if not self.usable or self.way < BEELINE_LEAST * self.footprint:
            return []
        pts, bends = self.points[self.middle], self.bends[self.middle]
        j = int(np.argmin(np.hypot(*(pts - pos).T)))
        return [pts[j].copy()] + [pts[b].copy() for b in bends if b > j] + [pts[-1].copy()]

    def sweep_target(self, pos: np.ndarray, weighs: Callable[[int], np.ndarray]
                     ) -> np.ndarray | None:
        """Where to fly next from ``pos``, or None when no lane has weight left.

        ``weighs(k)`` gives, per sample point of lane ``k``, whether its view (the square
        of side ``view``) holds a cell the method weighs. A lane's weighted extent runs
        from its first to its last weighted point. On a lane, within its extent (or less
        than a strip's half width beyond an end), the scout flies on to the extent's far
        end, bend by bend, in the direction it took; then to the nearest end of the next
        lane: the first is the weighted lane nearest the middle, then always the
        nearest weighted lane above or below the lanes flown so far (whichever end is
        nearer), so the sweep grows from the middle out and never skips a lane that
        still holds weight between two flown ones.
        """
        ext: dict[int, tuple[int, int]] = {}
        for i in range(len(self.points)):
            live = np.flatnonzero(weighs(i))
            if live.size:
                ext[i] = (int(live[0]), int(live[-1]))
        if not ext:
            return None
        tol = self.resolution
        slack = int(self.half_width / self.resolution) + 1
        on: tuple[float, int, int] | None = None
        fin = self._finishing
        for i, (i0, i1) in ext.items():
            d = np.hypot(*(self.points[i] - pos).T)
            j = int(np.argmin(d))
            # On two lanes at once (tails along the same edge), the one being flown.
            key = -1.0 if fin is not None and fin[0] == i else float(d[j])
            if d[j] < tol and i0 - slack <= j <= i1 + slack and (on is None or key < on[0]):
                on = (key, i, j)
        if on is not None:
            _, i, j = on
            i0, i1 = ext[i]
            going = fin is not None and fin[0] == i
            if going:
                far = i1 if fin[1] > 0 else i0  # keep the direction taken
            else:
                far = i1 if abs(i1 - j) >= abs(i0 - j) else i0
            if far != j and not (going and (far - j) * fin[1] <= 0):
                return self._fly(i, j, far)
            self._finishing = None
        lanes = np.array(sorted(ext))
        if self._block is None:
            candidates = [int(min(lanes, key=lambda k: abs(k - self.middle)))]
        else:
            lo, hi = self._block
            above, below = lanes[lanes > hi], lanes[lanes < lo]
            candidates = ([int(above.min())] if above.size else []) + (
                [int(below.max())] if below.size else [])
            if not candidates:  # weight left only within the block (a sliver)
                candidates = [int(k) for k in lanes]

        def nearest_end(k: int) -> tuple[float, int]:
            i0, i1 = ext[k]
            p = self.points[k]
            d0, d1 = float(np.hypot(*(p[i0] - pos))), float(np.hypot(*(p[i1] - pos)))
            return (d0, i0) if d0 <= d1 else (d1, i1)

        k = min(candidates, key=lambda k: nearest_end(k)[0])
        d, j = nearest_end(k)
        if d < tol:  # at its end already: fly it
            i0, i1 = ext[k]
            return self._fly(k, j, i1 if j == i0 else i0)
        return self.points[k][j].copy()

    def _fly(self, lane: int, j: int, far: int) -> np.ndarray:
        """Fly lane ``lane`` from its point ``j`` toward ``far``: to the next bend on the
        way (more than two points on), else to ``far``."""
        lo, hi = self._block if self._block is not None else (lane, lane)
        self._block = (min(lo, lane), max(hi, lane))
        self._finishing = (lane, 1 if far > j else -1)
        b = self.bends[lane]
        if far > j:
            on_way = b[(b > j + 2) & (b < far)]
            stop = int(on_way.min()) if on_way.size else far
        else:
            on_way = b[(b < j - 2) & (b > far)]
            stop = int(on_way.max()) if on_way.size else far
        return self.points[lane][stop].copy()
