"""The sampled tree of viewpoints of the scout's informative path planner.

After Schmid et al., "An Efficient Sampling-based Method for Online Informative Path
Planning in Unknown Environments", RA-L 2020 (ethz-asl/mav_active_3d_planning), as the
scouting paper uses it: nodes are viewpoints with a gain, edges cost flight time, the
value of a node is accumulated gain over accumulated cost from the root, a node's score
is the best value over itself and its descendants, and the scout flies to the root child
with the best score. The tree persists across steps: the reached child becomes the root
and the old root hangs below it, so other branches stay reachable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scoutplan.errors import PlanningError

__all__ = ["ROUTES", "TreeConfig", "ViewpointTree"]

#: The scout's routes (see :class:`TreeConfig` ``route``).
ROUTES = ("direct", "tree", "lanes", "legs", "band", "corridor", "beeline", "aligned")

_VALUE_EPS = 1e-12  # values closer than this count as equal


@dataclass(frozen=True)
class TreeConfig:
    """Tree settings. The ranges are the authors' values (in metres at 0.5 m/cell);
    ``route="direct"`` and ``reveal_penalty=2`` are our defaults, not the paper's
    (``preset="paper"`` sets ``route="tree"`` and ``reveal_penalty=0``, see
    :mod:`scoutplan.scout.presets`).

    Attributes
    ----------
    extension_range : float
        A new node is at most this far from its nearest node (m). Authors: 40.
    rewire_range : float
        Parents are chosen among nodes this close (m). Authors: 41.
    rewire_k : int
        ... and at most this many nearest ones. Authors: 30.
    min_node_distance : float
        No new node closer than this to an existing node (m). Authors: 8.
    samples_per_step : int
        Samples drawn before each flight segment.
    max_nodes : int
        The tree stops growing at this size (the map is covered long before).
    sample_space : {"map", "observed"}
        Where new viewpoints may land: anywhere over the map (the paper's uniform
        sampling), or only above cells already observed (the authors' code). "observed"
        explores less but proves optimality later on most maps (measured in
        ``results/README.md``).
    route : {"direct", "tree", "lanes", "legs", "band", "corridor", "beeline", "aligned"}
        How the next flight is chosen. "tree" (Schmid et al.): the root child whose
        subtree holds the best value (accumulated gain / accumulated cost along tree
        edges), one edge at a time. "direct": the node of best value when flown to
        straight from the root, and fly there. The sky has no obstacles and every stop of
        a rest-to-rest flight costs time, so the straight flight is the cheapest route to
        any node; chains of zero-gain tree edges made the scout zig-zag in transit (on
        map_112, 5 seeds: tau_inf 490 s with "tree", 289 s with "direct").
        "lanes": a boustrophedon sweep. Straight lanes along the map's longer side, one
        footprint apart, each stretch of views the method still weighs flown in one
        straight flight; the scout finishes the stretch it is in, then flies to the
        nearest end of the nearest stretch left (see
        :meth:`scoutplan.scout.lanes.Lanes.next_target`). No tree is grown. With the
        exploration gain it is the lawnmower baseline; with any gain it flies few, long
        flights, so little time goes into the ramps of rest-to-rest flights. The
        ``lawnmower`` method flies lanes whatever this option says.
        "legs": like "direct", but a flight's gain is what the camera sees along the whole
        straight leg (the method's gain over footprints tiled along it), not only at its
        end; one long leg over weighted ground then beats many short hops, each of which
        pays a ramp up and a stop (3.3 s at our v_max and a_max).
        "band": first a sweep of the lanes, taken in order across the map, over what the
        gain's band weighs (:meth:`scoutplan.scout.gains.GainStrategy.band_scorer`;
        ``proof_aware``'s: the unexplored cells through which a path could cost little
        more than the lower bound), each lane flown over its whole weighted extent (see
        :meth:`scoutplan.scout.lanes.Lanes.sweep_target`; the lanes run along the axis
        nearer the line from start to goal, around which the band lies); once no lane
        holds any of it, "legs" for good. A gain without a band flies legs from the
        start.
        "corridor": straight along the optimistic path, to the farthest point of it
        (at most 120 m and half the way to the goal away) that keeps every path point
        from the first unexplored one on in the camera's view on the way
        (:func:`scoutplan.scout.corridor.corridor_target`);
        "legs" when no point of the path is unexplored (or the target is where the
        scout is).
        "beeline": first straight along the line from start to goal (the middle lane of
        "aligned", bending along the map's edge where it runs out; none when start and
        goal lie less than four footprints apart), then "corridor". ``anytime`` flies
        it until the first feasible path.
        "aligned": like "band", but its lanes run parallel to the line from start to
        goal and are swept from the middle out
        (:class:`scoutplan.scout.aligned.AlignedLanes`): the optimum usually lies in
        the first of them. ``anytime`` flies it from the first feasible path on.
        ``proof_aware`` flies the band by default (see
        :attr:`scoutplan.scout.gains.GainStrategy.scout_defaults`).
    reveal_penalty : float
        "direct", "legs" (and the legs of "band"): a flight costs its flight time plus
        this times the time the camera would need, at full speed, to sweep the
        unexplored cells under it (a flight over
        unexplored ground that sees little of the optimistic path costs more). 0 gives
        pure flight time. Trades a little time for less coverage (measured in
        ``results/README.md``).
    """

    extension_range: float = 40.0
    rewire_range: float = 41.0
    rewire_k: int = 30
    min_node_distance: float = 8.0
    samples_per_step: int = 30
    max_nodes: int = 5000
    sample_space: str = "map"
    route: str = "direct"
    reveal_penalty: float = 2.0

    def __post_init__(self) -> None:
        if self.sample_space not in ("map", "observed"):
            raise PlanningError(
                f"sample_space must be 'map' or 'observed', got {self.sample_space!r}"
            )
        if self.route not in ROUTES:
            raise PlanningError(
                f"route must be one of {', '.join(map(repr, ROUTES))}, got {self.route!r}")
        if not (math.isfinite(self.reveal_penalty) and self.reveal_penalty >= 0):
            raise PlanningError(
                f"reveal_penalty must be a finite number >= 0, got {self.reveal_penalty!r}"
            )
        for name in ("extension_range", "rewire_range", "min_node_distance"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise PlanningError(f"{name} must be a finite number > 0, got {v!r}")
        for name in ("rewire_k", "samples_per_step", "max_nodes"):
            v = getattr(self, name)
            if not (isinstance(v, int) and v >= 1):
                raise PlanningError(f"{name} must be an integer >= 1, got {v!r}")


class ViewpointTree:
    """Viewpoints with gains, flight-time edges and value-maximising parents.

    Parameters
    ----------
    root : (float, float)
        The scout's position, world metres.
    bounds : (xmin, ymin, xmax, ymax)
        Where viewpoints may be sampled (the scout may fly over the whole map).
    flight_time : callable
        ``flight_time(distance) -> seconds`` of one edge.
    config : TreeConfig
    """

    def __init__(self, root, bounds, flight_time, config: TreeConfig) -> None:
        self.config = config
        self.bounds = bounds
        self.flight_time = flight_time
        cap = 256
        self.pos = np.zeros((cap, 2))
        self.parent = np.full(cap, -1, dtype=np.int64)
        self.edge = np.zeros(cap)  # flight time from the parent
        self.gain = np.zeros(cap)
        self.closed = np.zeros(cap, dtype=bool)  # nothing left to see: gain stays 0
        self.n = 1
        self.root = 0
        self.pos[0] = root
        self.acc_gain = np.zeros(1)
        self.acc_cost = np.zeros(1)

    # -- structure --------------------------------------------------------------------
    def _grow_arrays(self) -> None:
        cap = 2 * len(self.pos)
        for name in ("pos", "parent", "edge", "gain", "closed"):
            old = getattr(self, name)
            new = np.zeros((cap,) + old.shape[1:], dtype=old.dtype)
            if name == "parent":
                new[:] = -1
            new[: len(old)] = old
            setattr(self, name, new)

    def _order(self) -> np.ndarray:
        """Nodes in breadth-first order from the root (parents before children)."""
        parent = self.parent[: self.n]
        children: list[list[int]] = [[] for _ in range(self.n)]
        for v in range(self.n):
            p = parent[v]
            if p >= 0:
                children[p].append(v)
        order = [self.root]
        k = 0
        while k < len(order):
            order.extend(children[order[k]])
            k += 1
        return np.asarray(order, dtype=np.int64)

    def evaluate(self) -> None:
        """Recompute accumulated gain and cost from the root for every node."""
        order = self._order()
        ag = np.zeros(self.n)
        ac = np.zeros(self.n)
        par = self.parent
        for v in order[1:]:
            p = par[v]
            ag[v] = ag[p] + self.gain[v]
            ac[v] = ac[p] + self.edge[v]
        self.acc_gain, self.acc_cost, self._bfs = ag, ac, order

    def values(self) -> np.ndarray:
        """Value of each node: accumulated gain / accumulated cost (0 at the root)."""
        v = np.zeros(self.n)
        nz = self.acc_cost > 0
        v[nz] = self.acc_gain[nz] / self.acc_cost[nz]
        return v

    def scores(self) -> np.ndarray:
        """Best value over each node and its descendants."""
        best = self.values()
        par = self.parent
        for v in self._bfs[::-1]:  # children before parents
            p = par[v]
            if p >= 0 and best[v] > best[p]:
                best[p] = best[v]
        return best

    # -- growth -----------------------------------------------------------------------
    def add(self, pos, parent: int, gain: float) -> int:
        """Append a node below ``parent``; returns its index."""
        if self.n == len(self.pos):
            self._grow_arrays()
        v = self.n
        self.n += 1
        self.pos[v] = pos
        self.parent[v] = parent
        self.edge[v] = self.flight_time(float(np.hypot(*(self.pos[v] - self.pos[parent]))))
        self.gain[v] = gain
        self.closed[v] = False
        self.acc_gain = np.append(self.acc_gain, self.acc_gain[parent] + gain)
        self.acc_cost = np.append(self.acc_cost, self.acc_cost[parent] + self.edge[v])
        return v

    def steer(self, sample: np.ndarray) -> tuple[np.ndarray, int] | None:
        """Clip a sample to the extension range of its nearest node, or None if it lands
        within ``min_node_distance`` of an existing node."""
        cfg = self.config
        d = np.hypot(*(self.pos[: self.n] - sample).T)
        near = int(np.argmin(d))
        if d[near] > cfg.extension_range:
            sample = self.pos[near] + (sample - self.pos[near]) * (cfg.extension_range / d[near])
            d = np.hypot(*(self.pos[: self.n] - sample).T)
        if d.min() < cfg.min_node_distance:
            return None
        return sample, near

    def best_parent(self, pos: np.ndarray, gain: float, fallback: int) -> int:
        """The parent, among the ``rewire_k`` nearest within ``rewire_range``, that gives
        a new node at ``pos`` the best value (accumulated gain / accumulated cost)."""
        cfg = self.config
        d = np.hypot(*(self.pos[: self.n] - pos).T)
        cand = np.flatnonzero(d <= cfg.rewire_range)
        if cand.size == 0:
            return fallback
        if cand.size > cfg.rewire_k:
            cand = cand[np.argsort(d[cand], kind="stable")[: cfg.rewire_k]]
        cost = self.acc_cost[cand] + self.flight_time(d[cand])
        val = (self.acc_gain[cand] + gain) / cost
        # Path-aware gains are zero almost everywhere, so many parents tie on value:
        # take the cheapest route among them (RRT*'s rule), not the lowest index.
        tie = np.flatnonzero(val >= val.max() - _VALUE_EPS)
        return int(cand[tie[np.argmin(cost[tie])]])

    def _near(self, v: int) -> tuple[np.ndarray, np.ndarray]:
        """The ``rewire_k`` nearest other nodes within ``rewire_range`` of ``v``, and
        the distances from ``v`` to all nodes."""
        cfg = self.config
        d = np.hypot(*(self.pos[: self.n] - self.pos[v]).T)
        cand = np.flatnonzero(d <= cfg.rewire_range)
        cand = cand[cand != v]
        if cand.size > cfg.rewire_k:
            cand = cand[np.argsort(d[cand], kind="stable")[: cfg.rewire_k]]
        return cand, d

    def rewire_through(self, v: int) -> int:
        """Re-hang near nodes below ``v`` where that raises their value, or keeps it and
        shortens their route (zero-gain nodes would otherwise never move to a shorter
        one). A node is never re-hung below its own descendant (that would cut the tree
        off), and the root never moves. Returns how many moved."""
        cand, d = self._near(v)
        if cand.size == 0:
            return 0
        t = self.flight_time(d[cand])
        new_cost = self.acc_cost[v] + t
        keep = new_cost > 0  # a node on the root's own spot has no route to improve
        cand, t, new_cost = cand[keep], t[keep], new_cost[keep]
        if cand.size == 0:
            return 0
        new_val = (self.acc_gain[v] + self.gain[cand]) / new_cost
        old_cost = self.acc_cost[cand]
        old_val = np.divide(self.acc_gain[cand], old_cost, out=np.zeros(cand.size),
                            where=old_cost > 0)
        better = (new_val > old_val + _VALUE_EPS) | (
            (np.abs(new_val - old_val) <= _VALUE_EPS) & (new_cost < old_cost - 1e-9)
        )
        if not better.any():
            return 0
        ancestors = set()
        a = v
        while a >= 0:
            ancestors.add(int(a))
            a = self.parent[a]
        moved = 0
        for k in np.flatnonzero(better):
            q = int(cand[k])
            if q in ancestors or q == self.root:
                continue
            self.parent[q] = v
            self.edge[q] = t[k]
            self.acc_gain[q] = self.acc_gain[v] + self.gain[q]
            self.acc_cost[q] = new_cost[k]
            moved += 1
        return moved

    # -- moving the root --------------------------------------------------------------
    def attach_to_root(self, v: int) -> None:
        """Re-hang ``v`` (and its subtree) directly below the root: a straight flight."""
        if v == self.root:
            raise PlanningError("the root cannot hang below itself")
        self.parent[v] = self.root
        self.edge[v] = self.flight_time(float(np.hypot(*(self.pos[v] - self.pos[self.root]))))

    def reroot(self, v: int) -> None:
        """Make ``v`` (a child of the root) the root; the old root becomes its child."""
        if self.parent[v] != self.root:
            raise PlanningError(f"node {v} is not a child of the root")
        old = self.root
        self.parent[old] = v
        self.edge[old] = self.edge[v]
        self.parent[v] = -1
        self.edge[v] = 0.0
        self.gain[v] = 0.0  # the scout is there: its view is taken
        self.root = v
        # Rewire around the new root (Schmid et al.'s root rewiring): otherwise every
        # route from here runs back through the old roots, along the flown trajectory.
        self.evaluate()
        self.rewire_through(v)
