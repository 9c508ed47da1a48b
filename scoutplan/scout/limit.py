"""The limit: scout seconds that no scout, clairvoyant or not, can beat to a verdict.

:func:`proof_lower_bound` takes a scene and the scout options :func:`scoutplan.scout`
takes, and returns a time ``T`` such that every episode on that scene, with that motion
model and camera, stamps its verdict (``tau_term``, OPTIMAL or INFEASIBLE) at ``T`` or
later, whatever the scout does.

The argument, step by step (``h = footprint / 2``, ``dt = 1 / frame_rate``):

1. **Frames.** The episode takes its first frame at the start at ``t = 0`` and then one
   at every tick ``k * dt`` of a global clock; ``tau_term`` is a tick or the end of a
   flight segment after the last frame, so it is at least the time of the frame that
   revealed the last cell the verdict needed. A frame from ``p`` reveals exactly the
   cells whose centre ``c`` has ``|p - c|_inf <= h`` (:meth:`Camera.windows`, clipped to
   the map).
2. **Motion.** The scout starts at rest at the start; its speed never exceeds
   ``min(v_max, a_max * t)`` (rest-to-rest trapezoids, hovering included), so by time
   ``t`` it has flown at most ``S(t) = a t^2 / 2`` (``t <= v/a``), ``v t - v^2 / 2a``
   after, and between ticks ``k - 1`` and ``k`` at most ``S(k dt) - S((k-1) dt)``.
3. **What must be seen** (:func:`scoutplan.scout.proof.must_see_cells`, exact-follower
   metric: grid A*, the default and the reference follower). A cell ``c`` whose cheapest
   path with ``c`` at ``c_min`` and every other cell at its true cost undercuts the
   optimum must be explored before OPTIMAL: at a verdict the c_min optimistic map is
   elementwise at most that map when ``c`` is unseen, and the follower's optimistic
   path would undercut the optimum. On an infeasible scene, a blocked cell that would
   join the start's and the goal's parts must be seen (unseen, an optimistic path is
   left). On a feasible scene the goal cell must be seen (the verdict's path lies in
   explored space and ends there). The optimal path itself is not counted: with several
   optima the follower may prove another one.

   **What must be blocked** (infeasible scenes, :mod:`scoutplan.scout.cuts`). A wall
   two cells thick leaves no single must-see cell, but every 4-connected walk from the
   start to the goal has a blocked cell the scout must have seen at the verdict
   (unseen, the walk is an optimistic path): a *group* of cells of which one must be
   seen. A must-see cell is a group of one. Walks already blocked by the first frame
   give no group.
4. **Reach.** A cell ``c`` is seen from a point of the square ``Q(c)`` of half side
   ``h`` around its centre, a group ``G`` from a point of ``U(G)``, the union of its
   cells' squares; the scout cannot be there before ``S^-1(dist(start, U(G)))``.
5. **Tour.** The positions of the frames that see one cell of each chosen group
   ``G_1..G_m`` lie in ``U(G_1)..U(G_m)``; the flight through them in its order, from the
   start, is at least as long as the cheapest spanning tree over the start and those
   sets, with Euclidean set distances as edge weights (a path visiting one point per set
   is a spanning tree whose edges are at least those distances, and the spanning tree
   weight is monotone in the edge weights). So the last of those frames comes no sooner
   than ``S^-1(MST)``. The groups are chosen farthest first (any choice is valid; far
   apart ones make the tree long).
6. **Sweep.** A frame reveals only cells outside the previous frame's window. A window
   has at most ``m = floor(2h / r) + 1`` cells a side; a shift by ``(dx, dy)`` leaves at
   most ``a = ceil(|dx| / r)`` new columns and ``b = ceil(|dy| / r)`` new rows, so at
   most ``m (a + b) - a b`` new cells; maximised over shifts no longer than the flight
   between the ticks (step 2). The must-see cells outside the first window need as many
   frames as it takes these maxima to add up to their number.

7. **Stops.** Every flight is straight legs from rest to rest (:class:`~scoutplan.scout.
   motion.MotionModel`), so a turn costs a stop: when the groups lie around the start in
   several directions (walls around it), the polyline through them is slower than the
   spanning tree of step 5 counts. :func:`scoutplan.scout.stops.stop_tour_time` bounds
   the least time of any such polyline through the sets of the first ``_STOP_GROUPS``
   chosen groups (and of each pair of them), by a search over cells that hold its turns.

Each time is rounded up to the next tick (the frame that completes the step comes at a
tick), and the bound is the largest of steps 4-7. Distances use ``h`` widened by a
millionth of a cell, so the float rounding of the camera's window can only lower the
bound. The value holds up to a relative 1e-9 (the ticks are float sums).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from scoutplan.core.episode import make_config
from scoutplan.core.knowledge import PartialMap
from scoutplan.errors import PlanningError
from scoutplan.scenes import Scene
from scoutplan.scout.cuts import blocking_groups
from scoutplan.scout.proof import must_see_cells, time_from_rest
from scoutplan.scout.stops import flown_from_rest, stop_tour_time

__all__ = ["LimitParts", "limit_parts", "proof_lower_bound"]

# How many groups (must-see cells, blocking walks) the tour bound chains (farthest
# first): the spanning tree over them costs O(n^2), and beyond a few dozen far-apart
# groups it grows little.
_TOUR_CELLS = 64
# How many of the chosen groups (farthest first) the stop-aware search of step 7 takes:
# its states double with each.
_STOP_GROUPS = 4
# The search of step 7 stops at this multiple of the steps before it: it can raise the
# bound that far, and a lower cap keeps its cells near the start.
_STOP_CAP = 2.0
# Rays per end for the blocking walks of an infeasible scene (step 3): 5.6 degrees
# apart, so that neighbouring walks cross a wall within a footprint of each other up to
# several hundred metres away.
_RAYS = 64
# The visibility half side is widened by this fraction of a cell (float-safe, step 6).
_SLACK = 1e-6


class LimitParts(dict):
    """The parts of :func:`proof_lower_bound` (s): ``reach``, ``tour``, ``sweep``,
    ``stops`` and ``bound`` (their largest), ``must_see`` (cells beyond the first frame) and
    ``walks`` (blocking walks of an infeasible scene, step 3)."""


def proof_lower_bound(scene: Scene, **scout_options: Any) -> float:
    """Scout seconds that no scout, clairvoyant or not, can beat to reach the verdict.

    Parameters
    ----------
    scene : Scene
        The true map, start and goal.
    **scout_options
        Scout options as :func:`scoutplan.scout` takes them (``v_max``, ``a_max``,
        ``altitude``, ``fov_deg``, ``frame_rate``, ``c_min``, ``preset``...), resolved by
        :func:`scoutplan.make_config`; options that do not touch the motion, the camera
        or ``c_min`` are checked and otherwise play no part.

    Returns
    -------
    float
        A time ``T`` (s) with ``T <= tau_term`` of every episode on ``scene`` with these
        options that reaches a verdict, for an exactly optimal follower (grid A*, the
        default); see :mod:`scoutplan.scout.limit` for the argument.

    Raises
    ------
    PlanningError
        If ``scene`` is not a Scene, for an unknown option or a bad value (the message
        :func:`scoutplan.scout` gives), or a start or goal on a blocked cell.
    """
    return limit_parts(scene, **scout_options)["bound"]


def limit_parts(scene: Scene, **scout_options: Any) -> LimitParts:
    """:func:`proof_lower_bound` with its parts (see :class:`LimitParts`)."""
    if not isinstance(scene, Scene):
        raise PlanningError(f"scene must be a Scene (from sp.load_scene or sp.make_scene), "
                            f"got {type(scene).__name__}")
    cfg = make_config(**scout_options)
    truth = scene.grid
    truth.free_cell_of(*scene.start, "scene start")
    truth.free_cell_of(*scene.goal, "scene goal")
    c_min = cfg.c_min if cfg.c_min is not None else truth.c_min
    camera, motion = cfg.camera, cfg.motion
    dt = 1.0 / camera.frame_rate
    r = truth.resolution
    partial = PartialMap(truth)
    partial.reveal(*camera.window(*scene.start, truth.origin, r, truth.shape))
    proof = must_see_cells(partial, scene.start, scene.goal, c_min)
    must = proof.undercut.copy()
    if math.isfinite(proof.optimum):
        must[truth.cell_of(*scene.goal)] = True
    must &= ~partial.explored
    ii, jj = np.nonzero(must)
    # Step 3, on an infeasible scene: the groups of the blocking walks.
    walks = [] if math.isfinite(proof.optimum) else blocking_groups(
        ~truth.traversable, partial.explored, truth.cell_of(*scene.start),
        truth.cell_of(*scene.goal), _RAYS)
    parts = LimitParts(reach=0.0, tour=0.0, sweep=0.0, stops=0.0, bound=0.0,
                       must_see=int(ii.size), walks=len(walks))
    if not ii.size and not walks:
        return parts
    w = truth.shape[1]
    flat = np.concatenate([ii * w + jj, *walks])  # singletons first, then the walks
    sizes = np.concatenate([np.ones(ii.size, np.int64),
                            np.array([g.size for g in walks], np.int64)])
    first = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    h = 0.5 * camera.footprint + _SLACK * r
    centres = np.column_stack((truth.origin[0] + (flat % w + 0.5) * r,
                               truth.origin[1] + (flat // w + 0.5) * r))
    start = np.asarray(scene.start, dtype=np.float64)
    to_start = np.minimum.reduceat(_to_square(centres - start, h), first)
    reach = time_from_rest(float(to_start.max()), motion.v_max, motion.a_max)
    chosen, pair = _farthest_first(centres, first, to_start, h, _TOUR_CELLS)
    tree = _tree_length(pair, to_start[chosen])  # the best over prefixes
    tour = time_from_rest(tree, motion.v_max, motion.a_max)
    sweep = _sweep_frames(int(ii.size), camera.footprint, r, motion.v_max, motion.a_max,
                          dt) * dt
    parts.update(reach=_at_tick(reach, dt), tour=_at_tick(tour, dt), sweep=sweep)
    before = max(parts["reach"], parts["tour"], parts["sweep"])
    ends = np.append(first[1:], len(flat))
    groups = [flat[first[g]:ends[g]] for g in chosen[:_STOP_GROUPS]]
    stops = stop_tour_time(groups, truth.shape, r, truth.origin, h, start,
                           np.asarray(scene.goal, dtype=np.float64), motion,
                           _STOP_CAP * before)
    parts["stops"] = _at_tick(stops, dt)
    parts["bound"] = max(before, parts["stops"])
    return parts


def _to_square(offsets: np.ndarray, h: float) -> np.ndarray:
    """Euclidean distance from a point to the square of half side ``h`` at ``offsets``
    (N, 2) from it."""
    d = np.maximum(np.abs(offsets) - h, 0.0)
    return np.hypot(d[:, 0], d[:, 1])


def _farthest_first(centres: np.ndarray, first: np.ndarray, to_start: np.ndarray,
                    h: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Up to ``n`` groups, each the farthest (set distance) from the start and the groups
    chosen before it, and the set distances between them.

    ``centres`` (M, 2) holds the groups' cells one group after another, group ``g``
    from ``first[g]`` on; ``to_start`` is each group's distance from the start."""
    gap = to_start.copy()
    chosen: list[int] = []
    rows: list[np.ndarray] = []
    ends = np.append(first[1:], len(centres))
    for _ in range(min(n, len(first))):
        k = int(np.argmax(gap))
        if gap[k] <= 0.0 and chosen:
            break
        chosen.append(k)
        # Distance of every cell to U(group k): two squares of half side h are
        # 2h-square-distance apart.
        near = _to_square(centres - centres[first[k]], 2.0 * h)
        for c in range(first[k] + 1, ends[k]):
            np.minimum(near, _to_square(centres - centres[c], 2.0 * h), out=near)
        rows.append(np.minimum.reduceat(near, first))
        np.minimum(gap, rows[-1], out=gap)
    picked = np.asarray(chosen, dtype=np.int64)
    return picked, np.array(rows).reshape(len(chosen), len(first))[:, picked]


def _tree_length(pair: np.ndarray, to_start: np.ndarray) -> float:
    """The largest weight, over the prefixes of the chosen groups, of the cheapest
    spanning tree over the start and their sets (Prim's algorithm, dense; ``pair`` the
    set distances between the groups, ``to_start`` theirs from the start). Every prefix
    is a valid choice (step 5), and a longer one can weigh less: set distances let a
    chain of near sets shortcut a far one."""
    n = len(to_start)
    longest = 0.0
    for m in range(1, n + 1):
        best = to_start[:m].astype(np.float64).copy()  # distance to the tree (start first)
        done = np.zeros(m, dtype=bool)
        total = 0.0
        for _ in range(m):
            k = int(np.argmin(np.where(done, np.inf, best)))
            total += float(best[k])
            done[k] = True
            np.minimum(best, pair[k, :m], out=best)
        longest = max(longest, total)
    return longest


def _at_tick(t: float, dt: float) -> float:
    """The first frame tick at or after ``t``."""
    return math.ceil(t / dt - 1e-9) * dt


def _new_cells(shift: float, side: int, r: float) -> int:
    """The most cells a frame can add to the previous frame's window when the scout has
    moved at most ``shift`` metres between them (step 6); ``side`` cells a side."""
    top = min(side, int(math.floor(shift / r)) + 1)
    best = 0
    for a in range(top + 1):
        dx = max(a - 1, 0) * r
        rest = shift * shift - dx * dx
        if rest < 0:
            break
        b = min(side, int(math.floor(math.sqrt(rest) / r)) + 1)
        best = max(best, side * (a + b) - a * b)
    return best


def _sweep_frames(cells: int, footprint: float, r: float, v: float, a: float,
                  dt: float) -> int:
    """The fewest frames after the first that can reveal ``cells`` new cells."""
    side = int(math.floor(footprint / r + 1e-6)) + 1
    full = _new_cells(v * dt, side, r)
    k, seen = 0, 0
    while seen < cells:
        k += 1
        shift = flown_from_rest(k * dt, v, a) - flown_from_rest((k - 1) * dt, v, a)
        if shift >= v * dt * (1 - 1e-12):
            return k + max(math.ceil((cells - seen) / full) - 1, 0)
        seen += _new_cells(shift, side, r)
    return k
