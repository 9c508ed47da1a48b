"""Scout policies: the state a policy sees, target checks, and the property that the
verdict stays the follower side's whatever the policy does.

The adversarial property: policies that fly at random, to one target forever, never
leave the start, hug the map's corners, or aim off the map, on random scenes with closed
walls (no path) and open ones. Every verdict is checked against an optimum computed here
by scipy's csgraph Dijkstra on the 8-connected true map (grid A*'s edge cost
``r·d·(C[a]+C[b])/2``, no corner cutting), and every recorded bound against it at every
frame. ``SCOUTPLAN_POLICY_EXAMPLES`` sets the number of random scenes (default 40; the CI
profile draws the same ones on every run).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

import scoutplan as sp
from scoutplan.core.episode import RUN_METADATA, EpisodeStatus
from scoutplan.scout.policy import scout_defaults

EXAMPLES = int(os.environ.get("SCOUTPLAN_POLICY_EXAMPLES", "40"))

# Small scenes at 4 m per cell: the 40 m footprint sees 10 x 10 cells of 24 x 32.
H, W, RES = 24, 32, 4.0


def dijkstra_optimum(grid: sp.GridMap, start, goal) -> float:
    """The 8-connected optimum between the cells of start and goal, by csgraph Dijkstra:
    edges ``r·d·(C[a]+C[b])/2``, a diagonal only where both orthogonal cells are free."""
    h, w = grid.shape
    free, cost, r = grid.traversable, grid.cost, grid.resolution
    rows, cols, vals = [], [], []
    for i in range(h):
        for j in range(w):
            if not free[i, j]:
                continue
            for di, dj in ((0, 1), (1, 0), (1, 1), (1, -1)):
                a, b = i + di, j + dj
                if not (0 <= a < h and 0 <= b < w and free[a, b]):
                    continue
                if di and dj and not (free[i, b] and free[a, j]):
                    continue
                rows.append(i * w + j)
                cols.append(a * w + b)
                vals.append(r * math.hypot(di, dj) * (cost[i, j] + cost[a, b]) / 2)
    g = csr_matrix((vals, (rows, cols)), shape=(h * w, h * w))
    si, sj = grid.cell_of(*start)
    gi, gj = grid.cell_of(*goal)
    return float(dijkstra(g, directed=False, indices=si * w + sj)[gi * w + gj])


def random_scene(seed: int, wall: str, blocked: float) -> sp.Scene:
    """A 24 x 32 scene: random costs in [1, 5], random blocked cells, and a wall across
    the map at a random column: ``closed`` (no path), ``gap`` (one opening), ``none``."""
    rng = np.random.default_rng(seed)
    cost = rng.uniform(1.0, 5.0, size=(H, W))
    free = rng.random((H, W)) >= blocked
    col = int(rng.integers(8, W - 8))
    if wall != "none":
        free[:, col] = False
        if wall == "gap":
            free[int(rng.integers(0, H)), col] = True
    si, sj = int(rng.integers(0, H)), int(rng.integers(0, 6))
    gi, gj = int(rng.integers(0, H)), int(rng.integers(W - 6, W))
    free[si, sj] = free[gi, gj] = True
    grid = sp.GridMap(cost, traversable=free, resolution=RES)
    return sp.Scene(f"random:{seed}:{wall}", grid, grid.cell_center(si, sj),
                    grid.cell_center(gi, gj))


# -- adversarial policies ----------------------------------------------------------------
class RandomTargets(sp.ScoutPolicy):
    """Anywhere on the map (corners and edges included), at random."""

    def reset(self, scene, seed):
        self.rng = np.random.default_rng(seed)

    def next_target(self, state):
        xmin, ymin, xmax, ymax = state.extent
        if self.rng.random() < 0.2:  # exactly on the border now and then
            return (float(self.rng.choice([xmin, xmax])), float(self.rng.uniform(ymin, ymax)))
        return (float(self.rng.uniform(xmin, xmax)), float(self.rng.uniform(ymin, ymax)))


class SameTarget(sp.ScoutPolicy):
    """One target, drawn at reset, forever (hovers there once arrived)."""

    def reset(self, scene, seed):
        xmin, ymin, xmax, ymax = scene.grid.bounds
        rng = np.random.default_rng(seed)
        self.target = (float(rng.uniform(xmin, xmax)), float(rng.uniform(ymin, ymax)))

    def next_target(self, state):
        return self.target


class StayAtStart(sp.ScoutPolicy):
    """Never leaves the start: the pose itself, every time."""

    def next_target(self, state):
        assert state.pose == state.start
        return state.pose


class Corners(sp.ScoutPolicy):
    """The map's four corners in turn, exactly on the corner points."""

    def reset(self, scene, seed):
        self.k = seed % 4

    def next_target(self, state):
        xmin, ymin, xmax, ymax = state.extent
        self.k += 1
        return [(xmin, ymin), (xmax, ymin), (xmax, ymax), (xmin, ymax)][self.k % 4]


class OffMapLater(sp.ScoutPolicy):
    """Good targets for a while, then one off the map."""

    def reset(self, scene, seed):
        self.n = seed % 5

    def next_target(self, state):
        self.n -= 1
        xmin, ymin, xmax, ymax = state.extent
        if self.n < 0:
            return (xmax + 1.0, ymin)
        return ((xmin + xmax) / 2, (ymin + ymax) / 2)


class Mixed(sp.ScoutPolicy):
    """Each time one of: a random point, the last target again, the start, or a random
    point of the optimistic path (a scout that half follows the rover's plan)."""

    def reset(self, scene, seed):
        self.rng = np.random.default_rng(seed)
        self.last = scene.start

    def next_target(self, state):
        xmin, ymin, xmax, ymax = state.extent
        k = self.rng.integers(4)
        if k == 0:
            self.last = (self.rng.uniform(xmin, xmax), self.rng.uniform(ymin, ymax))
        elif k == 2:
            self.last = state.start
        elif k == 3 and state.optimistic_path is not None:
            self.last = state.optimistic_path[self.rng.integers(len(state.optimistic_path))]
        return self.last


POLICIES = {"random": RandomTargets, "same": SameTarget, "start": StayAtStart,
            "corners": Corners, "mixed": Mixed}


def check_verdict(scene: sp.Scene, res: sp.EpisodeResult, budget: float | None) -> None:
    """The record is right for the true map, whatever the scout did."""
    ref = dijkstra_optimum(scene.grid, scene.start, scene.goal)
    assert res.exact_optimal_cost == pytest.approx(ref, rel=1e-9) or \
        (math.isinf(ref) and math.isinf(res.exact_optimal_cost))
    if res.status is EpisodeStatus.OPTIMAL:
        assert math.isfinite(ref)
        assert res.follower_cost == pytest.approx(ref, rel=1e-9)
        assert sp.path_cost(scene.grid, res.follower_path) == pytest.approx(ref, rel=1e-9)
    elif res.status is EpisodeStatus.INFEASIBLE:
        assert math.isinf(ref)
    else:  # no verdict: the scout stopped short; grid A* is complete, so never "explored"
        expected = (EpisodeStatus.BUDGET_EXHAUSTED if budget is not None
                    else EpisodeStatus.MAX_TIME_REACHED)
        assert res.status is expected
        assert res.tau_term is None
        assert res.follower_cost >= ref * (1 - 1e-9)
    for h in res.history:  # every bound held at every frame
        if h["lb"] is not None:
            assert h["lb"] <= ref * (1 + 1e-9) or math.isinf(ref)
        if h["ub"] is not None:
            assert h["ub"] >= ref * (1 - 1e-9)


@settings(max_examples=EXAMPLES, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), wall=st.sampled_from(["closed", "gap", "none"]),
       blocked=st.sampled_from([0.0, 0.1, 0.25]), policy=st.sampled_from(sorted(POLICIES)),
       budget=st.sampled_from([None, 40.0, 150.0]))
def test_verdicts_are_right_under_adversarial_policies(seed, wall, blocked, policy, budget):
    scene = random_scene(seed, wall, blocked)
    opts = {"max_time": 200.0} if budget is None else {}
    res = sp.scout(scene, method=POLICIES[policy](), seed=seed % 1000, budget=budget, **opts)
    check_verdict(scene, res, budget)
    event(f"{wall} wall: {res.status.name}")  # shown by --hypothesis-show-statistics
    if policy == "start":  # it never moves: the scout's trajectory stays at the start
        assert np.allclose(res.scout_path[:, 1:], scene.start)


@settings(max_examples=max(EXAMPLES // 4, 5), deadline=None)
@given(seed=st.integers(0, 2**32 - 1), wall=st.sampled_from(["closed", "gap", "none"]))
def test_a_target_off_the_map_stops_the_episode_with_one_line_naming_the_policy(seed, wall):
    scene = random_scene(seed, wall, 0.1)
    policy = OffMapLater()
    policy.name = "off_map_later"
    try:
        res = sp.scout(scene, method=policy, seed=seed % 1000, max_time=200.0)
    except sp.PolicyError as e:
        msg = str(e)
        assert "off_map_later" in msg and "off the map" in msg and "\n" not in msg
    else:  # a verdict came before the bad target: it is still right
        check_verdict(scene, res, None)
        assert res.status in (EpisodeStatus.OPTIMAL, EpisodeStatus.INFEASIBLE)


def test_the_adversaries_do_reach_verdicts():
    # The property above is not vacuous: on fixed scenes, random and mixed targets reach
    # both verdicts (checked right) in a good share of the episodes.
    statuses = []
    for seed in range(24):
        wall = ("closed", "gap", "none")[seed % 3]
        scene = random_scene(seed, wall, 0.1)
        policy = (RandomTargets, Mixed)[seed % 2]()
        res = sp.scout(scene, method=policy, seed=seed, max_time=300.0)
        check_verdict(scene, res, None)
        statuses.append(res.status)
    assert statuses.count(EpisodeStatus.OPTIMAL) >= 3
    assert statuses.count(EpisodeStatus.INFEASIBLE) >= 3


def test_a_policy_that_stops_exploring_ends_without_a_verdict():
    # A wall with a gap far from the start: from the start alone nothing is proven.
    scene = random_scene(7, "gap", 0.0)
    for budget, status in ((60.0, EpisodeStatus.BUDGET_EXHAUSTED),
                           (None, EpisodeStatus.MAX_TIME_REACHED)):
        opts = {"max_time": 60.0} if budget is None else {}
        res = sp.scout(scene, method=StayAtStart(), budget=budget, **opts)
        assert res.status is status
        assert res.sim_time_s == 60.0
        assert res.frames.shape[0] == 121  # a frame at every tick of 2 Hz, t = 0 included
        check_verdict(scene, res, budget)


# -- the state -----------------------------------------------------------------------------
class Recorder(sp.ScoutPolicy):
    """Checks the state it is given, then flies to the map's corners in turn (from the
    corner across from the start: a long way round)."""

    def __init__(self, scene):
        self.scene, self.states = scene, []

    def next_target(self, state):
        g = self.scene.grid
        ex = state.explored
        assert ex.shape == g.shape and ex.dtype == bool and not ex.flags.writeable
        with pytest.raises(ValueError):
            ex[0, 0] = not ex[0, 0]
        with pytest.raises(AttributeError):
            state.t = 0.0
        kc = state.known_cost
        assert not kc.flags.writeable and kc is state.known_cost  # built once per state
        assert np.isnan(kc[~ex]).all()
        assert np.isinf(kc[ex & ~g.traversable]).all()
        assert np.array_equal(kc[ex & g.traversable], g.cost[ex & g.traversable])
        for p in (state.optimistic_path, state.feasible_path):
            assert p is None or (p.shape[1] == 2 and not p.flags.writeable)
        if state.feasible_path is None:
            assert state.upper_bound == math.inf
        else:
            assert state.upper_bound == pytest.approx(sp.path_cost(g, state.feasible_path))
        assert state.mode in ("c_max", "c_min")
        if state.mode == "c_max":
            assert state.lower_bound == 0.0
        assert state.lower_bound <= state.upper_bound
        assert state.resolution == g.resolution and state.origin == g.origin
        assert state.extent == g.bounds and state.shape == g.shape
        assert state.start == tuple(self.scene.start) and state.goal == tuple(self.scene.goal)
        assert state.coverage == pytest.approx(ex.mean())
        self.states.append((state.t, state.pose, int(ex.sum())))
        xmin, ymin, xmax, ymax = state.extent
        return [(xmax, ymax), (xmax, ymin), (xmin, ymin), (xmin, ymax)][len(self.states) % 4]


def test_the_state_is_read_only_and_right():
    scene = random_scene(0, "none", 0.1)
    rec = Recorder(scene)
    res = sp.scout(scene, method=rec, seed=0, max_time=300.0)
    assert len(rec.states) >= 3
    assert rec.states[0][:2] == (0.0, tuple(scene.start))
    xmin, ymin, xmax, ymax = scene.grid.bounds
    assert rec.states[1][1] == (xmax, ymin) and rec.states[2][1] == (xmin, ymin)  # flew there
    assert [s[2] for s in rec.states] == sorted(s[2] for s in rec.states)
    assert res.method.endswith("test_policy:Recorder")
    check_verdict(scene, res, None)


def test_known_cost_is_built_only_when_read():
    scene = random_scene(4, "none", 0.1)
    seen = []

    class Lazy(sp.ScoutPolicy):
        def next_target(self, state):
            seen.append(state._known_cost)
            return state.goal

    sp.scout(scene, method=Lazy(), max_time=30.0)
    assert seen and all(k is None for k in seen)


@pytest.mark.parametrize("bad, words", [
    ((float("nan"), 1.0), "not finite"),
    ((1.0, float("inf")), "not finite"),
    ((-0.5, 1.0), "off the map"),
    ((1.0, 1e6), "off the map"),
    ((1.0, 2.0, 3.0), "not an (x, y) pair"),
    ("here", "not an (x, y) pair"),
    (None, "not an (x, y) pair"),
])
def test_bad_targets_are_policy_errors(bad, words):
    class Bad(sp.ScoutPolicy):
        name = "bad_scout"

        def next_target(self, state):
            return bad

    with pytest.raises(sp.PolicyError) as e:
        sp.scout(random_scene(1, "none", 0.0), method=Bad(), max_time=30.0)
    assert "bad_scout" in str(e.value) and words in str(e.value)


def test_a_policy_that_raises_or_writes_to_its_state_is_a_policy_error():
    class Raises(sp.ScoutPolicy):
        def next_target(self, state):
            raise RuntimeError("no idea where to go")

    class Writes(sp.ScoutPolicy):
        def next_target(self, state):
            state.explored[:] = True  # read-only: the episode's mask cannot be touched
            return state.goal

    class ResetRaises(sp.ScoutPolicy):
        def reset(self, scene, seed):
            raise KeyError("seed")

        def next_target(self, state):
            return state.goal

    scene = random_scene(2, "none", 0.0)
    for cls, words in ((Raises, "RuntimeError: no idea where to go"),
                       (Writes, "ValueError"), (ResetRaises, "KeyError")):
        with pytest.raises(sp.PolicyError) as e:
            sp.scout(scene, method=cls(), max_time=30.0)
        assert f"test_policy:{cls.__qualname__}" in str(e.value) and words in str(e.value)


def test_the_boundary_is_on_the_map():
    # Targets exactly at xmax/ymax are allowed (a Box action of +1 lands there).
    scene = random_scene(5, "none", 0.0)
    res = sp.scout(scene, method=Corners(), seed=2, budget=30.0)
    assert res.status in (EpisodeStatus.BUDGET_EXHAUSTED, EpisodeStatus.OPTIMAL)
    xmin, ymin, xmax, ymax = scene.grid.bounds
    assert ((res.scout_path[:, 1] == xmax) | (res.scout_path[:, 1] == xmin)).any()


# -- driving an episode from outside ---------------------------------------------------------
@pytest.mark.parametrize("method", ["path_aware", "proof_aware", "lawnmower"])
def test_an_episode_driven_from_outside_is_the_one_scout_flies(method):
    scene = sp.load_scene("mars:0?size=32x24&resolution=2")
    ref = sp.scout(scene, method=method, seed=1).to_dict()
    policy = sp.make_policy(method)
    opts = scout_defaults(policy)
    ep = sp.start_episode(scene, seed=1, method=method, **opts)
    policy.reset(scene, 1)
    flown = 0.0
    while not ep.done:
        flown += ep.step(policy.next_target(ep.state))
    out = ep.result().to_dict()
    assert flown == pytest.approx(out["sim_time_s"])
    for d in (ref, out):  # the clocks, and how the options were given (not the episode)
        for key in ("wall_time_s", "timings", *RUN_METADATA):
            d.pop(key)
    assert out == ref
    with pytest.raises(sp.PlanningError, match="ended"):
        ep.step(scene.goal)


def test_an_outside_driver_gets_the_target_checks():
    scene = random_scene(6, "none", 0.0)
    ep = sp.start_episode(scene, method="gym", max_time=50.0)
    assert ep.state.t == 0.0 and ep.state.explored.any()
    with pytest.raises(sp.PolicyError, match="'gym'.*off the map"):
        ep.step((-1.0, 0.0))
    seconds = ep.step(ep.state.pose)  # hover: time passes up to the next camera tick
    assert seconds == pytest.approx(0.5) and ep.t == pytest.approx(0.5)


def test_builtin_methods_are_policies():
    for name in ["path_aware", "proof_aware", "oracle", "lawnmower", "exploration",
                 "goal_aware", "cost_aware", "frontier_cost"]:
        p = sp.make_policy(name)
        assert isinstance(p, sp.ScoutPolicy) and p.name == name
    assert scout_defaults(sp.make_policy("proof_aware"))  # legs, penalty 8
    with pytest.raises(sp.UnknownNameError, match="path_aware"):
        sp.make_policy("path_awre")
