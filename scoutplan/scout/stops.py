"""The tour bound with a stop at every turn (step 7 of :mod:`scoutplan.scout.limit`).

Every scout flies straight legs from rest to rest (:class:`~scoutplan.scout.motion.
MotionModel`): a leg of ``l`` metres takes at least ``f(l)``, the rest-to-rest time, and
a turn costs a stop. When the groups that must be seen lie around the start in several
directions (walls around it), no straight flight meets them all, and the stops cost
more than the continuous-flight tree of step 5 counts. This module bounds the time of
any such polyline from below.

The argument, with ``U_1..U_G`` the sets (points from which one cell of each chosen
group is seen, :mod:`scoutplan.scout.limit` step 4):

1. **Few legs.** Cut the polyline at the first point that sees the last group. Call a
   leg *gaining* if it meets a set the polyline has not met before. A run of legs
   between two gaining legs gains nothing, so it can be replaced by one straight leg
   between its ends: ``f`` is concave with ``f(0) = 0``, hence subadditive, and
   ``f(|AB|) <= f(l_1) + ... + f(l_k)`` for any legs from ``A`` to ``B``. The gaining
   legs are unchanged, so the new polyline meets every set and is no slower. It has at
   most ``G`` gaining legs and one leg before each: at most ``2 G`` legs. The last one
   ends where the last set is met, and takes at least :func:`time_from_rest` of its
   length (it need not stop).
2. **Cells.** The map's rectangle holds every target
   (:func:`scoutplan.scout.policy.check_target`), hence every vertex. Split it into
   square cells, fine near the start, the goal and each set's nearest point to the
   start. A vertex ``v`` lies in a cell of centre ``c`` and
   half diagonal ``e``: ``|v - c| <= e`` (the start is its own cell, ``e = 0``). A leg
   from cell ``i`` to cell ``j`` is at least ``|c_i - c_j| - e_i - e_j`` long, and at
   fraction ``u`` of the way it is within ``(1 - u) e_i + u e_j`` of the segment
   between the centres; so it can meet ``U_g`` only if that segment comes that close.
3. **Distances.** ``dist(x, U_g)`` is bounded from below by a distance transform of
   ``U_g``'s cells (the cell centres within ``n`` cells of a group cell, Chebyshev,
   with ``h - n r <= r / 2``, so that every point of ``U_g`` in the map is within
   ``r / sqrt 2`` of one), less ``sqrt(2) k r`` for a transform on ``k x k`` blocks of
   the map's cells. The leg test marches along the segment by the gap between that
   distance and the slack allowed there (sphere tracing), so it never steps over a
   point that passes.
4. **Search.** A shortest path over (cell, sets met) states with at most ``2 G`` legs,
   each leg costing ``f`` of its shortest length and the last :func:`time_from_rest`
   of it (and no less than the flight from its cell to the farthest set it must
   still meet), is then no slower than any polyline that meets every set: it is a
   lower bound. A state is dropped when its time plus the flight to its farthest
   unmet set reaches the best found; a cell no scout reaches before ``cap`` holds no
   vertex of a polyline faster than ``cap``, and the bound is ``min(search, cap)``.

Every subset of the groups gives a valid bound, and fewer groups can give a higher
one (each leg may shift its ends within their cells, and fewer groups allow fewer
legs), so :func:`stop_tour_time` takes the largest over all of them together and
every pair.
"""

from __future__ import annotations

import itertools
import math

import numba
import numpy as np
from scipy import ndimage

from scoutplan.scout.motion import MotionModel

__all__ = ["stop_tour_time"]

# The cells: side at most max(_FINE * footprint, _GROW * distance to the nearest focus).
# Near a focus the vertex slack (half a diagonal) is then 0.018 footprints (0.7 m for
# the default 40 m footprint); the cells grow with distance, where a vertex's exact
# place matters less to the legs' lengths.
_FINE = 0.025
_GROW = 0.25
# Most cells the search takes (it costs O(cells^2) legs): the growth rate rises until
# the split fits, so that a large map costs no more than a small one. Chosen on the
# tuning scenes (mars:20-29 and the closed boxes of seeds 10-12) as the largest
# budget that keeps the whole bound under 5 s there (half the 10 s): 2500
# cells gave 9.0 / 13.5 / 40.0 s on the box around the start, around the goal and
# mars:22; 4000 gives 9.0 / 14.5 / 42.5 s.
_MAX_CELLS = 4000
# masks[i, j] of a leg not traced yet.
_UNKNOWN = 0xFF
# The sphere tracing's least step (m): a segment passing a set by less than this counts
# as meeting it.
_MIN_STEP = 0.25


def stop_tour_time(groups: list[np.ndarray], shape: tuple[int, int], r: float,
                   origin: tuple[float, float], h: float, start: np.ndarray,
                   goal: np.ndarray, motion: MotionModel, cap: float) -> float:
    """Least time (s) of a rest-to-rest polyline from ``start`` that meets every
    group's set, bounded from below (see the module's argument), and at most ``cap``.

    Parameters
    ----------
    groups : list of (n_g,) int arrays
        Flat cell indices of each group (at most 7): a frame must see one cell of each.
    shape, r, origin
        The map's grid.
    h : float
        Half side (m) of the camera's window (widened for float safety).
    start, goal : (2,) float arrays
        World positions; the goal only refines the cells around it.
    motion : MotionModel
    cap : float
        The search stops there (s).
    """
    n_groups = len(groups)
    if n_groups == 0 or cap <= 0.0:
        return 0.0
    if n_groups > 7:
        raise ValueError("at most 7 groups (a byte of flags per leg; 0xFF: not traced)")
    H, W = shape
    k = max(1, math.ceil(max(H, W) / 640))  # transform blocks: at most 640 a side
    fields = np.stack([_distance_field(g, shape, r, h, k) for g in groups])
    slack = field_slack(k, r)
    near = [_nearest_point(g, shape, r, origin, h, start) for g in groups]
    extent = (origin[0], origin[1], origin[0] + W * r, origin[1] + H * r)
    # All the groups together bound the most turns, but their polylines may take up
    # to 2 G legs, each shifting its ends within their cells: a far pair, with at most
    # four legs, can bound higher.
    subsets = [tuple(range(n_groups))]
    if n_groups > 2:
        subsets += list(itertools.combinations(range(n_groups), 2))
    best = 0.0
    for subset in subsets:
        foci = [start, goal] + [near[g] for g in subset]
        grid = (fields[list(subset)], origin, k * r, slack)
        best = max(best, _solve(grid, extent, foci, 2.0 * h, start, motion, cap))
    return min(best, cap)


def _solve(grid: tuple, extent: tuple[float, float, float, float],
           foci: list[np.ndarray], footprint: float, start: np.ndarray,
           motion: MotionModel, cap: float) -> float:
    """One search on cells split around ``foci``."""
    fields, origin, pix, slack = grid
    v, a = motion.v_max, motion.a_max
    reach_cap = flown_from_rest(cap, v, a)  # no vertex farther from the start than this
    grow = _GROW
    while True:
        cells = _split(extent, foci, _FINE * footprint, grow, start, reach_cap)
        if len(cells) <= _MAX_CELLS:
            break
        grow *= 1.25
    cells, buckets = _bucketed(cells, extent)
    px = np.append(cells[:, 0], start[0])
    py = np.append(cells[:, 1], start[1])
    eps = np.append(cells[:, 2], 0.0)  # the start last, exact
    # rest[i, g]: from anywhere in cell i, U_g is at least the field less the slacks.
    bi = np.clip(((py - origin[1]) / pix).astype(np.int64), 0, fields.shape[1] - 1)
    bj = np.clip(((px - origin[0]) / pix).astype(np.int64), 0, fields.shape[2] - 1)
    gap = np.maximum(fields[:, bi, bj].T - slack - eps[:, None], 0.0)
    rest = _from_rest_array(gap, v, a)
    return float(_search(px, py, eps, fields, origin[0], origin[1], pix, slack, rest,
                         v, a, cap, buckets))


def field_slack(k: int, r: float) -> float:
    """How much :func:`_distance_field` can exceed the true distance to U(group):
    ``sqrt(2) k r`` (step 3), widened for float safety."""
    return math.sqrt(2.0) * k * r * (1.0 + 1e-6) + 1e-6 * r


def _distance_field(group: np.ndarray, shape: tuple[int, int], r: float, h: float,
                    k: int) -> np.ndarray:
    """Distance (m) from each block centre to the nearest block holding a cell centre
    of U(group), on blocks of ``k x k`` cells (step 3)."""
    H, W = shape
    seen_from = np.zeros(shape, dtype=bool)
    seen_from.flat[group] = True
    # Cell centres within n cells (Chebyshev) of a group cell, h - n r <= r / 2: every
    # point of U(group) in the map is within r / 2 of one of them in each coordinate
    # (its nearest centre in the square), and a larger set only lowers the distances.
    n = int(math.ceil(h / r - 0.5))
    seen_from = ndimage.maximum_filter(seen_from, size=2 * n + 1, mode="constant", cval=0)
    hb, wb = -(-H // k), -(-W // k)
    blocks = np.zeros((hb * k, wb * k), dtype=bool)
    blocks[:H, :W] = seen_from
    blocks = blocks.reshape(hb, k, wb, k).any(axis=(1, 3))
    return ndimage.distance_transform_edt(~blocks, sampling=k * r)


def _nearest_point(group: np.ndarray, shape: tuple[int, int], r: float,
                   origin: tuple[float, float], h: float, start: np.ndarray) -> np.ndarray:
    """The point of U(group) nearest the start: where a polyline's turns crowd."""
    w = shape[1]
    centres = np.column_stack((origin[0] + (group % w + 0.5) * r,
                               origin[1] + (group // w + 0.5) * r))
    near = centres + np.clip(start - centres, -h, h)  # nearest point of each square
    return near[int(np.argmin(np.hypot(*(near - start).T)))]


def flown_from_rest(t: float, v: float, a: float) -> float:
    """The farthest a scout at rest at t = 0 can have flown by time ``t`` (the limit's
    step 2, and this search's cap)."""
    t_ramp = v / a
    return 0.5 * a * t * t if t <= t_ramp else v * t - 0.5 * v * t_ramp


def _split(extent: tuple[float, float, float, float], foci: list[np.ndarray],
           fine: float, grow: float, start: np.ndarray, reach: float) -> np.ndarray:
    """Cells (centre x, centre y, half diagonal) covering the part of ``extent`` within
    ``reach`` of the start: a cell is split while its side exceeds both ``fine`` and
    ``grow`` times its distance to the nearest focus."""
    foci_xy = np.array(foci)
    out = []
    stack = [extent]
    while stack:
        x0, y0, x1, y1 = stack.pop()
        cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
        half_diag = 0.5 * math.hypot(x1 - x0, y1 - y0)
        if math.hypot(cx - start[0], cy - start[1]) - half_diag > reach:
            continue  # no vertex of a flight faster than the cap lies here
        side = max(x1 - x0, y1 - y0)
        gap = float(np.min(np.hypot(foci_xy[:, 0] - cx, foci_xy[:, 1] - cy))) - half_diag
        if side > fine and side > grow * max(gap, 0.0):
            if x1 - x0 >= 1.5 * (y1 - y0):
                stack += [(x0, y0, cx, y1), (cx, y0, x1, y1)]
            elif y1 - y0 >= 1.5 * (x1 - x0):
                stack += [(x0, y0, x1, cy), (x0, cy, x1, y1)]
            else:
                stack += [(x0, y0, cx, cy), (cx, y0, x1, cy), (x0, cy, cx, y1),
                          (cx, cy, x1, y1)]
        else:
            out.append((cx, cy, half_diag))
    return np.array(out, dtype=np.float64).reshape(-1, 3)


def _bucketed(cells: np.ndarray, extent: tuple[float, float, float, float],
              side: int = 24) -> tuple[np.ndarray, np.ndarray]:
    """The cells sorted into ``side x side`` buckets of the extent, and per bucket:
    first index, end, the box of its centres and its largest half diagonal."""
    x0, y0, x1, y1 = extent
    bx = np.clip(((cells[:, 0] - x0) / (x1 - x0) * side).astype(np.int64), 0, side - 1)
    by = np.clip(((cells[:, 1] - y0) / (y1 - y0) * side).astype(np.int64), 0, side - 1)
    key = by * side + bx
    order = np.argsort(key, kind="stable")
    cells, key = cells[order], key[order]
    rows = []
    for b in np.unique(key):
        lo, hi = np.searchsorted(key, [b, b + 1])
        c = cells[lo:hi]
        rows.append((lo, hi, c[:, 0].min(), c[:, 1].min(), c[:, 0].max(), c[:, 1].max(),
                     c[:, 2].max()))
    return cells, np.array(rows, dtype=np.float64).reshape(-1, 7)


@numba.njit(cache=True)
def _rest_to_rest(d: float, v: float, a: float) -> float:
    return d / v + v / a if d >= v * v / a else 2.0 * math.sqrt(d / a)


@numba.njit(cache=True)
def _from_rest(d: float, v: float, a: float) -> float:
    d_acc = v * v / (2.0 * a)
    return math.sqrt(2.0 * d / a) if d <= d_acc else v / a + (d - d_acc) / v


def _from_rest_array(d: np.ndarray, v: float, a: float) -> np.ndarray:
    """:func:`_from_rest` on an array."""
    d_acc = v * v / (2.0 * a)
    return np.where(d <= d_acc, np.sqrt(2.0 * d / a), v / a + (d - d_acc) / v)


@numba.njit(cache=True)
def _leg_mask(i, j, px, py, eps, fields, ox, oy, pix, slack):
    """Bit g set: a leg between cells i and j may meet U_g (steps 2-3). The test marches
    along the segment between the centres by the gap between the distance field and
    the slack allowed there, so it never steps over a point that passes."""
    n_groups, hb, wb = fields.shape
    dx, dy = px[j] - px[i], py[j] - py[i]
    length = math.sqrt(dx * dx + dy * dy)
    slope = abs(eps[j] - eps[i]) / length if length > 0.0 else 0.0
    m = 0
    for g in range(n_groups):
        t = 0.0
        while True:
            u = t / length if length > 0.0 else 0.0
            x, y = px[i] + u * dx, py[i] + u * dy
            bi = min(max(int((y - oy) / pix), 0), hb - 1)
            bj = min(max(int((x - ox) / pix), 0), wb - 1)
            gap = fields[g, bi, bj] - slack - ((1.0 - u) * eps[i] + u * eps[j])
            if gap <= _MIN_STEP:
                m |= 1 << g
                break
            if t >= length:
                break
            # No point before t + gap / (1 + slope) can pass: the distance falls at
            # most 1 per metre along the segment, the allowed slack rises at most slope.
            t = min(t + gap / (1.0 + slope), length)
    return m


@numba.njit(cache=True)
def _search(px, py, eps, fields, ox, oy, pix, slack, rest, v, a, cap, buckets):
    """Least time over polylines of at most 2 G legs from the start (the last cell)
    that meet every set (step 4), or ``cap`` if none is faster.

    ``rest[i, g]`` is a time no flight from cell i can beat to meet U_g. A leg is
    dropped when the time so far plus the leg plus the largest ``rest`` of the sets
    still unmet reaches the best found: every polyline through it is no faster (the
    sets a true polyline has met are among the state's). Each round relaxes only the
    states whose time fell in the round before (the others' legs were tried), a leg's
    sets are traced the first time a leg needs them, and a state looks only at the
    buckets of cells (``buckets``: first index, end, box, largest slack of each) it
    can reach before the best found."""
    n = px.size
    n_groups = fields.shape[0]
    full = (1 << n_groups) - 1
    states = 1 << n_groups
    best = cap
    masks = np.full((n, n), _UNKNOWN, dtype=np.uint8)
    cur = np.full((n, states), np.inf)
    cur[n - 1, 0] = 0.0
    changed = np.zeros((n, states), dtype=np.bool_)
    changed[n - 1, 0] = True
    for _ in range(2 * n_groups):
        nxt = cur.copy()
        fell = np.zeros((n, states), dtype=np.bool_)
        for i in range(n):
            for m in range(full):
                t0 = cur[i, m]
                if not changed[i, m] or t0 >= best:
                    continue
                # The last leg must meet every set the state has not: it is at least
                # as long as the farthest of them is from the cell.
                last_least = 0.0
                for g in range(n_groups):
                    if not (m >> g) & 1 and rest[i, g] > last_least:
                        last_least = rest[i, g]
                if t0 + last_least >= best:
                    continue  # the rest of the flight meets those sets too
                for b in range(buckets.shape[0]):
                    # The bucket's cells are farther than its box less their slack.
                    gx = max(buckets[b, 2] - px[i], 0.0, px[i] - buckets[b, 4])
                    gy = max(buckets[b, 3] - py[i], 0.0, py[i] - buckets[b, 5])
                    near = math.sqrt(gx * gx + gy * gy) - eps[i] - buckets[b, 6]
                    if near > 0.0 and t0 + _from_rest(near, v, a) >= best:
                        continue
                    for j in range(int(buckets[b, 0]), int(buckets[b, 1])):
                        dx, dy = px[j] - px[i], py[j] - py[i]
                        d = max(math.sqrt(dx * dx + dy * dy) - eps[i] - eps[j], 0.0)
                        f = _from_rest(d, v, a)
                        if t0 + f >= best:
                            continue  # neither the last leg nor one after it can help
                        t_last = t0 + max(f, last_least)
                        if masks[i, j] == _UNKNOWN:
                            masks[i, j] = _leg_mask(i, j, px, py, eps, fields, ox, oy,
                                                    pix, slack)
                            masks[j, i] = masks[i, j]
                        nm = m | masks[i, j]
                        if nm == full:
                            if t_last < best:
                                best = t_last  # the last leg: no stop needed
                            continue
                        t = t0 + _rest_to_rest(d, v, a)
                        need = 0.0
                        for g in range(n_groups):
                            if not (nm >> g) & 1 and rest[j, g] > need:
                                need = rest[j, g]
                        if t + need < best and t < nxt[j, nm]:
                            nxt[j, nm] = t
                            fell[j, nm] = True
        cur = nxt
        changed = fell
    return best
