"""The scout's next flight segment: gains on the viewpoint tree, growth, and the choice
of the node to fly to (direct route with the reveal penalty, Schmid et al.'s root child,
the next lane of a sweep, or the lattice fallback)."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

from scoutplan.core.knowledge import PartialMap
from scoutplan.scout.aligned import AlignedLanes
from scoutplan.scout.corridor import CORRIDOR_REACH, CORRIDOR_SHARE, corridor_target
from scoutplan.scout.gains import GainContext, GainStrategy, Scorer, unexplored_table, window_sums
from scoutplan.scout.lanes import Lanes
from scoutplan.scout.motion import MotionModel
from scoutplan.scout.sensor import Camera, square_windows
from scoutplan.scout.tree import ViewpointTree

__all__ = ["SegmentPlanner"]


class SegmentPlanner:
    """The scout's next-segment logic: re-score the viewpoint tree, grow it, and pick
    the next flight.

    The flight goes straight to the node of best gain per flight second (with the reveal
    penalty, ``TreeConfig.route == "direct"``; ``"legs"`` counts the gain seen along the
    whole flight), to Schmid et al.'s best root child (``"tree"``), along the next lane
    of a sweep (``"lanes"``, :class:`Lanes`: no tree is grown), or first along the lanes
    of the gain's band in order and then on legs (``"band"``), or straight along the
    optimistic path (``"corridor"``, no tree grown while it has a target), or first
    straight along the line from start to goal (``"beeline"``), then the corridor, or
    first along lanes parallel to that line from the middle out over the gain's band
    (``"aligned"``), then on legs; when nothing is seen that way, a lattice fallback
    keeps the scout complete.

    Parameters
    ----------
    tree : ViewpointTree
        The viewpoint tree (grown and re-rooted in place).
    gain : GainStrategy
        The method's gain.
    partial : PartialMap
        What the scout has seen.
    camera : Camera
    motion : MotionModel
    goal : (float, float)
        The follower's goal, world (x, y).
    rng : numpy.random.Generator
        Draws the viewpoint samples and breaks ties.
    timings : dict
        Wall seconds accumulated under ``"gains_s"`` and ``"tree_s"``.
    """

    def __init__(self, tree: ViewpointTree, gain: GainStrategy, partial: PartialMap,
                 camera: Camera, motion: MotionModel, goal: tuple[float, float],
                 rng: np.random.Generator, timings: dict[str, float],
                 start: tuple[float, float] | None = None, c_min: float = 0.0) -> None:
        self.tree, self.gain, self.partial, self.camera = tree, gain, partial, camera
        self.start, self.c_min = start, c_min
        self.goal, self.rng, self.timings = goal, rng, timings
        truth = partial.truth
        # Cells the camera sweeps per second at full speed (the reveal penalty's unit).
        self._sweep_rate = camera.footprint * motion.v_max / truth.resolution**2
        self._frame_gap = motion.v_max / camera.frame_rate  # between frames at full speed
        # Candidate viewpoints for the fallback: a lattice at the minimum node spacing.
        step = tree.config.min_node_distance
        xmin, ymin, xmax, ymax = truth.bounds
        xs = np.arange(xmin + step / 2, xmax, step)
        ys = np.arange(ymin + step / 2, ymax, step)
        self._lattice = np.array([(x, y) for y in ys for x in xs])
        self._lattice_windows = self.windows(self._lattice)
        self._unexplored: np.ndarray | None = None  # see step
        self._phase: tuple[str, float] | None = None  # see _next_phase
        # A method that is a flight pattern (the lawnmower) brings its own route.
        self._set_route(gain.route or tree.config.route)

    def _set_route(self, route: str) -> None:
        """Fly ``route`` from the next step on (its lanes laid out afresh)."""
        self.route = route
        self._lanes: Lanes | AlignedLanes | None = None
        self._lane_windows: list[np.ndarray] = []
        self._band_done = False  # routes "band", "aligned": the band's sweep is over
        self._beeline: list[np.ndarray] = []  # route "beeline": its flights left
        truth, start, goal = self.partial.truth, self.start, self.goal
        aligned = None
        if route in ("aligned", "beeline") and start is not None:
            aligned = AlignedLanes(truth.bounds, self.camera.footprint, truth.resolution,
                                   start, goal, self._frame_gap)
        if route == "beeline":
            # Laid out from where the scout is now (a route begins at a step's start);
            # the lanes themselves are not flown.
            if aligned is not None:
                self._beeline = aligned.beeline(self.tree.pos[self.tree.root])
        elif aligned is not None and aligned.usable:
            # Lanes along the line from start to goal; they weigh through a square of
            # their own (AlignedLanes.view), so that a lane flown holds nothing more.
            lanes = self._lanes = aligned
            self._lane_windows = [
                square_windows(p, lanes.view, truth.origin, truth.resolution, truth.shape)
                for p in lanes.points]
        elif route in ("lanes", "band", "aligned"):
            # The band lies around the line from start to goal: its lanes run along the
            # axis nearer that line, so that a few long lanes cover it.
            along_x = None
            if route == "band" and start is not None:
                along_x = abs(goal[0] - start[0]) >= abs(goal[1] - start[1])
            self._lanes = Lanes(truth.bounds, self.camera.footprint, truth.resolution,
                                along_x)
            self._lane_windows = [self.windows(p) for p in self._lanes.points]

    def _next_phase(self, upper_bound: float) -> None:
        """A gain with phases (``anytime``) names, by its ``phase(upper_bound)``, the
        route and reveal penalty to fly from now on, or None to keep them."""
        phase = getattr(self.gain, "phase", None)
        change = phase(upper_bound) if phase is not None else None
        if change is None or change == self._phase:
            return
        self._phase = change  # entered once: the band's sweep is not begun again
        route, penalty = change  # penalty None: keep the episode's
        if penalty is not None and penalty != self.tree.config.reveal_penalty:
            self.tree.config = replace(self.tree.config, reveal_penalty=penalty)
        self._set_route(route)

    def windows(self, points: np.ndarray) -> np.ndarray:
        t = self.partial.truth
        return self.camera.windows(points, t.origin, t.resolution, t.shape)

    def step(self, optimistic_cells: np.ndarray, optimistic_path: np.ndarray | None = None,
             upper_bound: float = math.inf) -> int:
        """Re-score the tree, grow it, and return the node to fly to next (a child of the
        root)."""
        self._next_phase(upper_bound)
        tree, timings = self.tree, self.timings
        tg = time.perf_counter()
        ctx = GainContext(self.partial, optimistic_cells, self.goal, optimistic_path,
                          self.start, upper_bound, self.c_min)
        score = self.gain.prepare(ctx)
        # A table kept between steps (it is used only within one).
        unexplored = self._unexplored = unexplored_table(self.partial.explored,
                                                         self._unexplored)
        n = tree.n
        windows = self.windows(tree.pos[:n])
        tree.closed[:n] |= window_sums(unexplored, windows) == 0
        tree.gain[:n] = np.where(tree.closed[:n], 0.0, score(windows))
        tree.gain[tree.root] = 0.0
        band = None
        if self.route in ("band", "aligned") and not self._band_done:
            band = self.gain.band_scorer(ctx)
            self._band_done = band is None
        timings["gains_s"] += time.perf_counter() - tg

        tt = time.perf_counter()
        target = None
        if self.route == "lanes":
            target = self._lane(score, unexplored)  # no tree is grown
        elif self.route == "beeline":
            target = self._beeline_target()  # nor along the beeline
            if target is None:  # flown (or none): the corridor from here
                self._set_route("corridor")
        if self.route == "corridor":
            target = self._corridor(optimistic_path)  # nor along the corridor
        elif band is not None:
            target = self._lane(band, unexplored, sweep=True)  # nor during the band
            self._band_done = target is None  # for good: legs from now on
        if target is None and self.route != "lanes":
            self._grow(score, unexplored)
            if self.route in ("direct", "legs", "band", "corridor", "aligned"):
                target = self._direct(unexplored, None if self.route == "direct" else score)
            else:
                target = self._tree_child()
        if target is None:
            target = self._fallback(score, unexplored)
        timings["tree_s"] += time.perf_counter() - tt
        return target

    def _grow(self, score: Scorer, unexplored_table: np.ndarray) -> None:
        """Sample new viewpoints (RRT*-style: steer, best parent, rewire)."""
        tree = self.tree
        tree.evaluate()
        truth = self.partial.truth
        xmin, ymin, xmax, ymax = truth.bounds
        observed_only = tree.config.sample_space == "observed"
        for _ in range(tree.config.samples_per_step):
            if tree.n >= tree.config.max_nodes:
                break
            steered = tree.steer(self.rng.uniform((xmin, ymin), (xmax, ymax)))
            if steered is None:
                continue
            p, near = steered
            if observed_only and not self.partial.explored[truth.cell_of(*p)]:
                continue
            w = self.windows(p[None, :])
            g = 0.0 if window_sums(unexplored_table, w)[0] == 0 else float(score(w)[0])
            v = tree.add(p, tree.best_parent(p, g, near), g)
            tree.rewire_through(v)

    def _lane(self, score: Scorer, unexplored_table: np.ndarray, sweep: bool = False
              ) -> int | None:
        """The next lane flight as a new node below the root; None when no lane view
        holds anything ``score`` weighs. ``sweep``: the lanes in order across the map
        (:meth:`Lanes.sweep_target`), else the nearest stretch (:meth:`Lanes.next_target`).
        """
        assert self._lanes is not None
        tree = self.tree

        def weighs(k: int) -> np.ndarray:
            w = self._lane_windows[k]
            live = window_sums(unexplored_table, w) > 0
            if live.any():
                live[live] = score(w[live]) > 0.0
            return live

        choose = self._lanes.sweep_target if sweep else self._lanes.next_target
        target = choose(tree.pos[tree.root], weighs)
        if target is None:
            return None
        return tree.add(target, tree.root, float(score(self.windows(target[None, :]))[0]))

    def _beeline_target(self) -> int | None:
        """The beeline's next flight (:meth:`AlignedLanes.beeline`) as a new node below
        the root; None when it is flown (or there is none)."""
        tree, t = self.tree, self.partial.truth
        root = tree.pos[tree.root]
        while self._beeline:
            target = self._beeline.pop(0)
            if np.hypot(*(target - root)) >= t.resolution:
                return tree.add(target, tree.root, 0.0)
        return None

    def _corridor(self, path: np.ndarray | None) -> int | None:
        """The next straight flight along the optimistic path as a new node below the
        root (:func:`~scoutplan.scout.corridor.corridor_target`); None when none."""
        tree, t = self.tree, self.partial.truth
        root = tree.pos[tree.root]
        # A gain may fly its corridor farther or shorter (anytime's ``reach``).
        reach = getattr(self.gain, "corridor_reach", CORRIDOR_REACH)
        share = getattr(self.gain, "corridor_share", CORRIDOR_SHARE)
        target = corridor_target(root, path, self.partial.explored, t.origin,
                                 t.resolution, self.camera.footprint, reach,
                                 goal=self.goal, share=share)
        if target is None or np.hypot(*(target - root)) < t.resolution:
            return None
        return tree.add(target, tree.root, 0.0)

    def _tree_child(self) -> int | None:
        """Schmid et al.'s choice: the root child with the best subtree value (ties at
        random); None when no node has value."""
        tree = self.tree
        tree.evaluate()  # rewiring moved subtrees: accumulate gain and cost afresh
        scores = tree.scores()
        children = np.flatnonzero(tree.parent[: tree.n] == tree.root)
        if not (children.size and scores[children].max() > 0.0):
            return None
        best = scores[children].max()
        ties = children[scores[children] == best]
        return int(ties[self.rng.integers(len(ties))])

    def _direct(self, unexplored_table: np.ndarray, score: Scorer | None = None
                ) -> int | None:
        """The node of best gain / cost over a straight flight from the root, hung below
        the root; None when no node has gain. With ``score`` (route "legs") the gain is
        that of the footprints along the flight, else the node's own. See
        :class:`TreeConfig` ``route``."""
        tree = self.tree
        n = tree.n
        root = tree.pos[tree.root]
        d = np.hypot(*(tree.pos[:n] - root).T)
        cost = tree.flight_time(np.maximum(d, 1e-9))
        if tree.config.reveal_penalty > 0:
            swept = self._swept(root, tree.pos[:n], d,
                                lambda w: window_sums(unexplored_table, w))
            cost = cost + tree.config.reveal_penalty * swept / self._sweep_rate
        if score is None:
            gain = tree.gain[:n]
        else:
            # A node whose own view holds nothing new is no target (as for "direct"): a
            # leg ends where there is something to see.
            gain = np.where(tree.closed[:n], 0.0, self._swept(root, tree.pos[:n], d, score))
        value = gain / cost
        value[tree.root] = 0.0
        v = int(np.argmax(value))
        if value[v] <= 0.0:
            return None
        tree.attach_to_root(v)
        return v

    def _swept(self, a: np.ndarray, targets: np.ndarray, d: np.ndarray,
               sums: Scorer) -> np.ndarray:
        """``sums`` over the camera's sweep of each straight flight a -> target, about:
        footprints one footprint-width apart along it (they tile the sweep without
        overlap), the target's own included. ``sums`` maps windows to per-window sums
        (the unexplored cells, or a method's gain)."""
        width = self.camera.footprint
        m = np.maximum(np.ceil(d / width).astype(np.int64), 1)
        total = np.zeros(len(targets))
        for k in range(1, int(m.max()) + 1):
            live = k <= m
            frac = k / m[live]
            pts = a + (targets[live] - a) * frac[:, None]
            total[live] += sums(self.windows(pts))
        return total

    def _fallback(self, score: Scorer, unexplored_table: np.ndarray) -> int:
        """No node sees anything: head for the best lattice viewpoint (gain per flight
        second), one extension range at a time. This keeps the scout complete (Prop. 5)
        however unlucky the sampling; if the method's gain is zero everywhere, plain
        exploration gain decides."""
        tree = self.tree
        gains = score(self._lattice_windows)
        if gains.max() <= 0.0:
            gains = window_sums(unexplored_table, self._lattice_windows)
        root = tree.pos[tree.root]
        d = np.hypot(*(self._lattice - root).T)
        value = gains / tree.flight_time(np.maximum(d, 1e-9))
        k = int(np.argmax(value))
        target = self._lattice[k]
        rng_ = tree.config.extension_range
        if d[k] > rng_:
            target = root + (target - root) * (rng_ / d[k])
        g = float(score(self.windows(target[None, :]))[0])
        return tree.add(target, tree.root, g)
