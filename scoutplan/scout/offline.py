"""The offline clairvoyant planner: a whole flight planned before take-off from the true
map (the reachable side of the limit on tau_inf; issue 29).

Why: the ``oracle`` is a greedy online scout (it re-plans leg by leg on the truth) and is
slower than proof_aware, so it bounds nothing from above. This planner builds the flight
at once and checks it against the truth before it flies:

1. A proof set ``P`` (:func:`~scoutplan.scout.proof.sufficient_set`, what the first frame
   has not seen): cells whose exploration proves the optimum (or infeasibility).
2. Lanes: a sweep sees the most new ground per flight second (one footprint wide, at full
   speed, a stop only at each end; a stop costs ``v_max / a_max`` seconds), and on the
   tuning maps (mars:20-29) ``P`` holds 60-75 % of the map, so a tour of single views
   (a stop per 40 m square or so) should be slower than lanes over it (reasoned, not
   measured: no view-tour variant is built). Each lane is clipped to the extent of the
   ``P`` cells in its strip; the lanes are flown in order across the map, each in the
   direction that a dynamic programme over the lane ends finds quickest (flight time
   under the rest-to-rest motion model, :class:`~scoutplan.scout.motion.MotionModel`).
   Variants: lanes along x or along y (tiling the map from its edge), swept from either
   side; each is simulated frame by frame (the episode's own camera clock) and the one
   whose frames prove the verdict soonest is kept. Lanes parallel to the line from
   start to goal (anytime's, :class:`~scoutplan.scout.aligned.AlignedLanes`) were tried
   as a third family at stop 37 and never kept (mars:20, 21 and 22 with a random
   placement, seed 0): on mars:20 swept from either side 256 s and 245.5 s against the
   axis lanes' 199 s, trimmed 211.5 s against 163.5 s. Where a slanted lane meets the
   map's edge it bends along it, so every lane flies the edge strips again, with a stop
   at each bend; for a proof set this large, axis lanes waste least.
3. Trimming: ``P`` is greedy, not minimal. Per axis, each lane end is cut back as far as
   the whole flight's frames still prove the verdict (a bisection; the proof is checked
   on the truth, :func:`proves`), so what is left is a proof the flight sees, whatever
   ``P`` said. The trim is greedy (the lanes flown last are cut first), so every variant
   is trimmed, and each trimmed set of lanes is flown in its order, reversed, and in the
   quickest order of all (:func:`_any_order`); the variant that proves soonest is flown.
   On the tuning scenes mars:20-29 (seed 0) trimming every variant instead of only the
   quickest untrimmed one took the episodes' mean tau_inf from 171 s to 154 s.

The flight then stops at the frame the proof is complete (the follower's verdict comes
there, up to ties the follower breaks its own way). Should no verdict come by the end
of the plan (a tie the follower breaks through an unseen cell, another follower's
metric), a complete fallback flies to the nearest unexplored cell the follower's
optimistic path depends on until it does; every such flight sees
its target cell, so the episode always ends with a verdict.

A limit to compare with, not a method for users: it knows the true map.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numba
import numpy as np

from scoutplan.core.knowledge import PartialMap
from scoutplan.planners._grid_search import cost_to_go, flood_from, support_flat, walk_parents
from scoutplan.scout.lanes import lane_centres
from scoutplan.scout.motion import MotionModel
from scoutplan.scout.policy import PolicyError, ScoutPolicy, ScoutState
from scoutplan.scout.proof import _TIE_RTOL, must_see_cells, sufficient_set
from scoutplan.scout.sensor import Camera

if TYPE_CHECKING:
    from scoutplan.maps.grid import GridMap
    from scoutplan.scenes import Scene

__all__ = ["FlightPlan", "Offline", "plan_flight", "proves", "simulate_frames"]

# Lane ends are stretched this far (m) beyond what the camera needs: the episode takes
# frames on a fixed clock, so the scout can reach a lane's end between two frames (the
# next one comes up to a few decimetres on, in the next leg's direction).
_END_MARGIN = 0.5
# Lane trimming is resolved to this (m): finer costs bisection steps for tenths of a
# second.
_TRIM_STEP = 2.0
# The proof set's greedy step (:func:`~scoutplan.scout.proof.sufficient_set`'s ``step``:
# each round adds the dearer cells whose bound lies in this lowest share of the gap to
# the optimum), with rounds enough to close it (``6 / step``: 30 at 0.2). Finer steps
# give smaller sets but not quicker flights (``experiments/dev/offline_tune.py``, stop
# 37, tau_inf over step 0.2's on the tuning sets corners, placed and the first 11 of
# placed2: 0.1 1.00x, 0.99x, 0.99x; 0.05 0.95x, 0.99x, 1.02x; 0.02 0.97x, 0.97x, 1.01x,
# each worse on 1 to 5 scenes of 10-11; at 0.05 the sets hold 55 %, 47 %, 47 % of the
# map against 66 %, 51 %, 51 %): the lanes sweep whole strips, so a thinner set saves
# little flight. Planning with several steps and flying the quickest plan would gain a
# little, at as many times the planning: over those 31 scenes, the best of 0.2 and 0.05
# per scene 0.96x step 0.2's mean tau_inf, the best of all four 0.95x.
PROOF_STEP = 0.2


@dataclass
class FlightPlan:
    """A planned flight and what it proves.

    Attributes
    ----------
    waypoints : ndarray (K, 2)
        The targets, world (x, y), flown in order (rest to rest), cut after the leg on
        which the proof completes.
    proof_set : ndarray of bool (H, W)
        The proof set ``P`` the lanes were built over (unseen cells of
        :func:`~scoutplan.scout.proof.sufficient_set`).
    covered : ndarray of bool (H, W)
        Every cell the planned frames see (the first frame included).
    verdict_time : float or None
        Scout time of the first planned frame at which the seen cells prove the optimum
        (or infeasibility) on the truth; None if the plan does not prove it (the
        fallback then finishes).
    variant : str
        Which variant was kept (``"x/low/trimmed"``: lanes along x, swept from low y,
        trimmed; ``/reversed``: then flown the other way; ``/any-order``: in the quickest
        order, :func:`_any_order`).
    seconds, cpu_seconds : float
        Wall and CPU time (this process) the planning took.
    variants : dict
        Verdict time (s, inf: no proof) of every variant tried.
    """

    waypoints: np.ndarray
    proof_set: np.ndarray
    covered: np.ndarray
    verdict_time: float | None
    variant: str
    seconds: float
    cpu_seconds: float
    variants: dict[str, float] = field(default_factory=dict)


# -- the flight as the episode flies it ---------------------------------------------------
def simulate_frames(waypoints: np.ndarray, start: tuple[float, float], motion: MotionModel,
                    frame_rate: float, t0: float = 0.0, next_frame: float | None = None
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The camera frames of a flight through ``waypoints``, as the episode takes them.

    Each leg is flown straight, rest to rest; a frame is taken at every tick of the
    camera's clock (``k / frame_rate``, the first at ``next_frame``, by default the tick
    after ``t0``); a leg too short to reach the next tick hovers until it. Each leg is
    :meth:`MotionModel.leg`, the rule the episode flies by.

    Returns
    -------
    times : ndarray (N,)
        Frame times.
    points : ndarray (N, 2)
        Frame positions, world (x, y).
    leg : ndarray (N,) of int
        The index of the waypoint each frame flies towards.
    """
    dt = 1.0 / frame_rate
    if next_frame is None:
        next_frame = (math.floor(t0 * frame_rate + 1e-9) + 1) * dt
    pos = np.asarray(start, dtype=np.float64)
    t = float(t0)
    times, points, legs = [], [], []
    for k, target in enumerate(np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)):
        _, duration, direction, ticks, s = motion.leg(pos, target, t, next_frame, dt)
        times.append(ticks)
        points.append(pos + direction * s[:, None])
        legs.append(np.full(ticks.size, k))
        if ticks.size:
            next_frame = float(ticks[-1]) + dt
        t, pos = t + duration, target
    if not times:
        return np.empty(0), np.empty((0, 2)), np.empty(0, np.int64)
    return np.concatenate(times), np.concatenate(points), np.concatenate(legs)


def _first_seen(points: np.ndarray, camera: Camera, grid: GridMap,
                explored: np.ndarray) -> np.ndarray:
    """Per cell, the index of the first frame of ``points`` that sees it (-1: seen
    before the flight, ``len(points)``: never)."""
    n = len(points)
    seen = np.where(explored, -1, n).astype(np.int64)
    if n:
        _paint(seen, camera.windows(points, grid.origin, grid.resolution, grid.shape))
    return seen


@numba.njit(cache=True)
def _paint(seen: np.ndarray, windows: np.ndarray) -> None:
    """``seen[window k] = min(seen, k)`` for every window, in order."""
    for k in range(windows.shape[0]):
        i0, i1, j0, j1 = windows[k]
        for i in range(i0, i1):
            for j in range(j0, j1):
                if seen[i, j] > k:
                    seen[i, j] = k


def proves(explored: np.ndarray, grid: GridMap, start_cell: tuple[int, int],
           goal_cell: tuple[int, int], c_min: float, optimum: float,
           support: np.ndarray | None = None) -> bool:
    """True if exploring ``explored`` proves the verdict on ``grid`` (the truth).

    Proven: no path on the c_min optimistic map (true cost where explored, ``c_min``
    elsewhere, corners not cut) costs less than ``optimum`` (up to the tie tolerance of
    :mod:`scoutplan.scout.proof`), and a path through explored cells costs ``optimum``
    (the follower's feasible path, its upper bound); for an infeasible scene
    (``optimum`` inf), no path at all is left on that map. That is the follower side's
    verdict for an exact follower (the bounds meet) up to ties. ``support``, the flat
    indices of the cells an optimal path depends on, saves the second search when they
    are all explored.
    """
    gi, gj = goal_cell
    r = grid.resolution
    d = float(cost_to_go(np.where(explored, grid.cost, c_min), gi, gj, False, r)[start_cell])
    if math.isinf(optimum):
        return math.isinf(d)
    if d < optimum * (1.0 - _TIE_RTOL):
        return False
    # The follower also needs the optimum in hand: a path through explored cells only.
    if support is not None and explored.reshape(-1)[support].all():
        return True
    feasible = float(cost_to_go(np.where(explored, grid.cost, np.inf), gi, gj, False, r)
                     [start_cell])
    return feasible <= optimum * (1.0 + _TIE_RTOL)


class _Problem:
    """The fixed data of one planning problem, and the evaluation of a flight on it."""

    def __init__(self, grid: GridMap, start: tuple[float, float], goal: tuple[float, float],
                 explored: np.ndarray, camera: Camera, motion: MotionModel, c_min: float,
                 t0: float, next_frame: float | None,
                 scout_at: tuple[float, float] | None = None) -> None:
        self.grid, self.start, self.explored = grid, start, explored
        self.scout_at = start if scout_at is None else scout_at  # where the flight begins
        self.camera, self.motion, self.c_min = camera, motion, float(c_min)
        self.t0, self.next_frame = float(t0), next_frame
        self.start_cell = grid.cell_of(*start)
        self.goal_cell = grid.cell_of(*goal)
        d = cost_to_go(grid.cost, self.goal_cell[0], self.goal_cell[1], False,
                       grid.resolution)
        self.optimum = float(d[self.start_cell])
        self.support: np.ndarray | None = None
        if math.isfinite(self.optimum):
            (si, sj), (gi, gj) = self.start_cell, self.goal_cell
            _, parent = flood_from(grid.cost, si, sj, False, grid.resolution)
            self.support = support_flat(walk_parents(parent, si, sj, gi, gj), grid.shape[1])

    def frames(self, waypoints: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return simulate_frames(waypoints, self.scout_at, self.motion, self.camera.frame_rate,
                               self.t0, self.next_frame)

    def proves(self, explored: np.ndarray) -> bool:
        return proves(explored, self.grid, self.start_cell, self.goal_cell, self.c_min,
                      self.optimum, self.support)

    def covers_proof(self, waypoints: np.ndarray) -> bool:
        """True if the whole flight's frames prove the verdict."""
        _, points, _ = self.frames(waypoints)
        return self.proves(_first_seen(points, self.camera, self.grid, self.explored)
                           < len(points))

    def verdict(self, waypoints: np.ndarray) -> tuple[float, int] | None:
        """(time, leg) of the first frame whose cells prove the verdict, or None.

        The proof only gets easier as cells are seen, so a bisection over the frames
        finds it with about ``log2(frames)`` floods."""
        times, points, legs = self.frames(waypoints)
        seen = _first_seen(points, self.camera, self.grid, self.explored)
        n = len(points)
        if not self.proves(seen < n):
            return None
        lo, hi = -1, n - 1  # proves(seen <= hi); not known for lo (before the flight)
        if self.proves(seen < 0):
            return self.t0, -1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if self.proves(seen <= mid):
                hi = mid
            else:
                lo = mid
        return float(times[hi]), int(legs[hi])


# -- lanes ---------------------------------------------------------------------------------
def _lanes(need: np.ndarray, grid: GridMap, footprint: float, along_x: bool
           ) -> list[tuple[float, float, float]]:
    """``(across, a0, a1)`` per lane holding needed cells: the lane's centre line across,
    and the stretch along it whose views see every needed cell of its strip."""
    r = grid.resolution
    ox, oy = grid.origin
    h, w = grid.shape
    half = 0.5 * footprint
    ii, jj = np.nonzero(need)
    if not ii.size:
        return []
    xs, ys = ox + (jj + 0.5) * r, oy + (ii + 0.5) * r
    a, c = (xs, ys) if along_x else (ys, xs)
    a_lo, a_hi = (ox, ox + w * r) if along_x else (oy, oy + h * r)
    c_lo, c_hi = (oy, oy + h * r) if along_x else (ox, ox + w * r)
    centres = lane_centres(c_lo, c_hi, footprint)  # the lanes route's
    # Every needed cell goes to the lane whose centre is nearest (the strips tile).
    k = np.clip(np.searchsorted((centres[1:] + centres[:-1]) / 2, c), 0, len(centres) - 1)
    out = []
    for lane, cc in enumerate(centres):
        sel = k == lane
        if not sel.any():
            continue
        lo = float(a[sel].min()) + half - _END_MARGIN
        hi = float(a[sel].max()) - half + _END_MARGIN
        if lo > hi:
            lo = hi = 0.5 * (lo + hi)
        lo = min(max(lo, a_lo), a_hi)
        hi = min(max(hi, a_lo), a_hi)
        out.append((float(cc), lo, hi))
    return out


def _point(along_x: bool, across: float, along: float) -> tuple[float, float]:
    return (along, across) if along_x else (across, along)


def _order(lanes: list[tuple[float, float, float]], start: tuple[float, float],
           motion: MotionModel, along_x: bool) -> np.ndarray:
    """The lanes in the order given, each flown in the direction that makes the whole
    flight quickest (a dynamic programme over which end each lane ends at)."""
    if not lanes:
        return np.empty((0, 2))
    ends = [(np.array(_point(along_x, c, a0)), np.array(_point(along_x, c, a1)))
            for c, a0, a1 in lanes]

    def ft(p: np.ndarray, q: np.ndarray) -> float:
        return float(motion.flight_time(float(np.hypot(*(q - p)))))

    s = np.asarray(start, dtype=np.float64)
    # best[e]: least time having flown the lanes so far, ending at end e of the last one.
    best = [ft(s, ends[0][1 - e]) + ft(ends[0][1 - e], ends[0][e]) for e in (0, 1)]
    back: list[tuple[int, int]] = []
    for k in range(1, len(lanes)):
        new, choice = [], []
        for e in (0, 1):
            opts = [best[p] + ft(ends[k - 1][p], ends[k][1 - e]) + ft(ends[k][1 - e],
                                                                      ends[k][e])
                    for p in (0, 1)]
            p = int(np.argmin(opts))
            new.append(opts[p])
            choice.append(p)
        best = new
        back.append((choice[0], choice[1]))
    e = int(np.argmin(best))
    last = [e]
    for k in range(len(lanes) - 1, 0, -1):
        e = back[k - 1][e]
        last.append(e)
    last.reverse()
    pts = []
    for k, e in enumerate(last):
        a, b = ends[k][1 - e], ends[k][e]
        pts.append(a)
        if not np.array_equal(a, b):
            pts.append(b)
    return np.array(pts)


# Up to this many lanes, :func:`_any_order` solves the lane order exactly (Held-Karp:
# lanes * 2 ends * 2**lanes states).
_MAX_FREE_LANES = 10


def _any_order(lanes: list[tuple[float, float, float]], start: tuple[float, float],
               motion: MotionModel, along_x: bool) -> np.ndarray:
    """The lanes in whatever order and directions make the flight from ``start`` through
    all of them quickest (exact over orders; trimmed lanes need not lie in a row)."""
    n = len(lanes)
    if n <= 1 or n > _MAX_FREE_LANES:
        return _order(lanes, start, motion, along_x)
    # Node 2k + e: lane k flown to end e (entered at end 1 - e).
    ends = np.array([[_point(along_x, c, a0), _point(along_x, c, a1)] for c, a0, a1 in lanes])
    pts = ends.reshape(-1, 2)  # index 2k + e: end e of lane k
    d = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    ft = np.asarray(motion.flight_time(d))
    ft_start = np.asarray(motion.flight_time(np.hypot(*(pts - np.asarray(start)).T)))
    inner = np.array([ft[2 * k + 1, 2 * k] for k in range(n)])  # a lane's own flight
    node_cost = np.repeat(inner, 2)
    entry = np.arange(2 * n) ^ 1  # node 2k + e is entered at end 1 - e
    full = 1 << n
    best = np.full((full, 2 * n), np.inf)
    back = np.full((full, 2 * n), -1, dtype=np.int64)
    for v in range(2 * n):
        best[1 << (v // 2), v] = ft_start[entry[v]] + node_cost[v]
    for mask in range(1, full):
        row = best[mask]
        live = np.flatnonzero(np.isfinite(row))
        if not live.size:
            continue
        for v in range(2 * n):
            bit = 1 << (v // 2)
            if mask & bit:
                continue
            # from the end u of the last lane to the entry end of v, then along v
            cand = row[live] + ft[live, entry[v]] + node_cost[v]
            k = int(np.argmin(cand))
            if cand[k] < best[mask | bit, v]:
                best[mask | bit, v] = cand[k]
                back[mask | bit, v] = live[k]
    mask, v = full - 1, int(np.argmin(best[full - 1]))
    seq = []
    while v >= 0:
        seq.append(v)
        u = int(back[mask, v])
        mask ^= 1 << (v // 2)
        v = u
    out = []
    for v in reversed(seq):
        a, b = pts[entry[v]], pts[v]
        out.append(a)
        if not np.array_equal(a, b):
            out.append(b)
    return np.array(out)


@dataclass
class _LanePlan:
    along_x: bool
    lanes: list[tuple[float, float, float]]
    free_order: bool = False  # lanes in any order (_any_order), else in the order given

    def waypoints(self, start: tuple[float, float], motion: MotionModel) -> np.ndarray:
        live = [ln for ln in self.lanes if ln[1] <= ln[2]]  # a trimmed-away lane: lo > hi
        order = _any_order if self.free_order else _order
        return order(live, start, motion, self.along_x)


def _trim(plan: _LanePlan, problem: _Problem) -> _LanePlan:
    """Each lane end cut back as far as the whole flight still proves the verdict
    (bisection to ``_TRIM_STEP``); lanes in flight order, the far ones first (the last
    lanes set the verdict time). A lane cut to nothing is dropped."""
    lanes = list(plan.lanes)

    def ok(trial: list[tuple[float, float, float]]) -> bool:
        return problem.covers_proof(_LanePlan(plan.along_x, trial).waypoints(
            problem.scout_at, problem.motion))

    for k in reversed(range(len(lanes))):
        if ok(lanes[:k] + [(lanes[k][0], 1.0, 0.0)] + lanes[k + 1:]):  # not needed at all
            lanes[k] = (lanes[k][0], 1.0, 0.0)
            continue
        for end in (1, 0):
            c, lo, hi = lanes[k]
            n_max = int((hi - lo) / _TRIM_STEP)
            good, bad = 0, n_max + 1
            while bad - good > 1:
                mid = (good + bad) // 2
                cut = mid * _TRIM_STEP
                trial = (c, lo, hi - cut) if end == 1 else (c, lo + cut, hi)
                if ok(lanes[:k] + [trial] + lanes[k + 1:]):
                    good = mid
                else:
                    bad = mid
            cut = good * _TRIM_STEP
            lanes[k] = (c, lo, hi - cut) if end == 1 else (c, lo + cut, hi)
    return _LanePlan(plan.along_x, lanes)


def plan_flight(grid: GridMap, start: tuple[float, float], goal: tuple[float, float],
                explored: np.ndarray, camera: Camera | None = None,
                motion: MotionModel | None = None, c_min: float | None = None,
                t0: float = 0.0, next_frame: float | None = None,
                trim: bool = True, cut: bool = True,
                scout_at: tuple[float, float] | None = None,
                proof_step: float = PROOF_STEP) -> FlightPlan:
    """Plan the whole flight from ``start`` on the true map ``grid``.

    Parameters
    ----------
    grid : GridMap
        The true map.
    start, goal : (float, float)
        The follower's start (the scout's position at take-off) and goal, world (x, y).
    explored : ndarray of bool (H, W)
        Cells seen before take-off (the first frame).
    camera, motion : optional
        The scout's camera and motion model (defaults: :class:`Camera`,
        :class:`MotionModel`).
    c_min : float, optional
        The follower's lowest cost (default: the map's).
    t0, next_frame : float
        Scout time at take-off and the next camera tick (default: the tick after t0).
    trim : bool
        Cut the kept plan's lanes back to what the proof needs (default True).
    cut : bool
        End the plan with the leg on which the proof completes (default True; False
        keeps every lane, e.g. to check that the lanes see the whole proof set).
    scout_at : (float, float), optional
        Where the scout is at ``t0``, at rest (default: ``start``): a flight planned in
        the middle of an episode (``experiments/anytime_limit.py``).
    proof_step : float
        The proof set's greedy step (:data:`PROOF_STEP`, in (0, 1]).

    Returns
    -------
    FlightPlan
    """
    wall0, cpu0 = time.perf_counter(), time.process_time()
    camera = camera or Camera()
    motion = motion or MotionModel()
    c_min = float(grid.c_min if c_min is None else c_min)
    explored = np.asarray(explored, dtype=bool)
    problem = _Problem(grid, start, goal, explored, camera, motion, c_min, t0, next_frame,
                       scout_at)
    pos = problem.scout_at
    partial = PartialMap(grid)
    partial.explored = explored.copy()
    bound = must_see_cells(partial, start, goal, c_min)
    need = sufficient_set(partial, bound, start, goal, c_min,
                          rounds=math.ceil(6.0 / proof_step), step=proof_step) & ~explored
    variants: dict[str, float] = {}
    waypoints, v, name = np.empty((0, 2)), None, "none"

    def consider(plan: _LanePlan, label: str) -> None:
        nonlocal waypoints, v, name
        w = plan.waypoints(pos, motion)
        vw = problem.verdict(w)
        variants[label] = math.inf if vw is None else vw[0]
        if vw is not None and (v is None or vw[0] < v[0]):
            waypoints, v, name = w, vw, label

    for along_x in (True, False):
        axis = "x" if along_x else "y"
        lanes = _lanes(need, grid, camera.footprint, along_x)
        sides = {"low": _LanePlan(along_x, lanes), "high": _LanePlan(along_x, lanes[::-1])}
        for side, plan in sides.items():
            consider(plan, f"{axis}/{side}")
        if not (trim and lanes):
            continue
        # Trimming is greedy (the lanes flown last are cut first), so each order gives
        # its own trim; each trimmed set is then flown in every order.
        for side, plan in sides.items():
            if not math.isfinite(variants[f"{axis}/{side}"]):
                continue
            trimmed = _trim(plan, problem)
            label = f"{axis}/{side}/trimmed"
            consider(trimmed, label)
            consider(replace(trimmed, lanes=trimmed.lanes[::-1]), label + "/reversed")
            consider(replace(trimmed, free_order=True), label + "/any-order")
    if cut and v is not None:
        waypoints = waypoints[:v[1] + 1]  # nothing after the leg the proof completes on
    _, points, _ = problem.frames(waypoints)
    covered = _first_seen(points, camera, grid, explored) < len(points)
    return FlightPlan(waypoints, need, covered, None if v is None else v[0], name,
                      time.perf_counter() - wall0, time.process_time() - cpu0, variants)


# -- the policy ----------------------------------------------------------------------------
class Offline(ScoutPolicy):
    """The offline clairvoyant planner (knows the true map: a limit, not for real use).

    At its first decision point it plans the whole flight with :func:`plan_flight` from
    the true map, the episode's camera, motion model and ``c_min``; then it returns the
    plan's waypoints one by one; after them, if no verdict has come, the nearest
    unexplored cell of the follower's optimistic path (the fallback).

    Parameters
    ----------
    proof_step : float
        The proof set's greedy step (:data:`PROOF_STEP`), for tuning.

    Attributes
    ----------
    plan : FlightPlan or None
        The episode's plan (after the first decision point).
    n_fallback : int
        Targets given by the fallback in this episode.
    """

    name = "offline"

    def __init__(self, proof_step: float = PROOF_STEP) -> None:
        if not (isinstance(proof_step, (int, float)) and 0.0 < proof_step <= 1.0):
            raise PolicyError(f"proof_step must be a number in (0, 1], got {proof_step!r}")
        self.proof_step = float(proof_step)
        self.plan: FlightPlan | None = None
        self.n_fallback = 0
        self._scene: Scene | None = None
        self._next = 0

    def reset(self, scene: Scene, seed: int) -> None:
        """Forget the last episode's plan (the plan does not depend on the seed)."""
        self._scene = scene
        self.plan = None
        self.n_fallback = 0
        self._next = 0

    def next_target(self, state: ScoutState) -> tuple[float, float]:
        ep: Any = state._episode
        if ep is None or self._scene is None:
            raise PolicyError("method 'offline' plans on the episode's true map; run it "
                              "through scoutplan.scout, not on a bare ScoutState")
        if self.plan is None:
            cfg = ep.config
            self.plan = plan_flight(self._scene.grid, self._scene.start, self._scene.goal,
                                    np.array(state.explored), cfg.camera, cfg.motion,
                                    ep.c_min, state.t, getattr(ep, "_next_frame", None),
                                    proof_step=self.proof_step)
        if self._next < len(self.plan.waypoints):
            p = self.plan.waypoints[self._next]
            self._next += 1
            return float(p[0]), float(p[1])
        self.n_fallback += 1
        return _fallback(state)


def _fallback(state: ScoutState) -> tuple[float, float]:
    """The nearest unexplored cell the optimistic path depends on (its cells and the
    corner cells of its diagonal steps; without one, of the map): the flight there sees
    it, so repeated calls end in a verdict."""
    path = state.optimistic_path
    explored = state.explored
    cells = np.empty((0, 2), np.int64)
    if path is not None and len(path):
        ij = np.array([state.world_to_cell(x, y) for x, y in path], dtype=np.int64)
        # A diagonal step depends on both cells beside it too (corners are not cut): the
        # path lies in explored space only once they are seen (a tie the follower broke
        # past an unseen corner cell ends here).
        a, b = ij[:-1], ij[1:]
        diag = (a[:, 0] != b[:, 0]) & (a[:, 1] != b[:, 1])
        corners = np.concatenate((np.column_stack((a[diag, 0], b[diag, 1])),
                                  np.column_stack((b[diag, 0], a[diag, 1]))))
        ij = np.concatenate((ij, corners))
        cells = ij[~explored[ij[:, 0], ij[:, 1]]]
    if not len(cells):
        cells = np.argwhere(~explored)
    if not len(cells):  # everything seen: the episode ends at the next frame anyway
        return state.pose
    r, (ox, oy) = state.resolution, state.origin
    xy = np.column_stack((ox + (cells[:, 1] + 0.5) * r, oy + (cells[:, 0] + 0.5) * r))
    k = int(np.argmin(np.hypot(xy[:, 0] - state.pose[0], xy[:, 1] - state.pose[1])))
    return float(xy[k, 0]), float(xy[k, 1])
