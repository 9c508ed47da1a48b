"""The anytime scout: right verdicts (against scipy's csgraph Dijkstra, see
tests/test_episode.py), the corridor (or path_aware's flight) up to the first feasible
path, the switch to the proof phase, and reproducible records."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.core.knowledge import PartialMap
from scoutplan.errors import PlanningError
from scoutplan.scout.aligned import AlignedLanes
from scoutplan.scout.anytime import Anytime
from scoutplan.scout.corridor import CORRIDOR_REACH, corridor_target
from scoutplan.scout.gains import GainContext, make_gain
from scoutplan.scout.policy import GainPolicy
from tests.test_episode import SMALL, _without_wall_time, check_guarantees, small_scenes

PLACEMENTS = ["corners", "flipped", "sides", "vertical", "random"]


@st.composite
def scene_specs(draw):
    """Small procedural scenes and boxes, open and closed, several placements."""
    kind = draw(st.sampled_from(["mars", "mars", "box:open", "box:closed"]))
    w = draw(st.sampled_from([64, 80, 96]))
    size = f"{w}x{w * 3 // 4}"
    if kind == "mars":
        n = draw(st.integers(0, 10_000))
        obstacles = draw(st.sampled_from([0.0, 0.2, 0.35]))
        feasible = draw(st.booleans())
        placement = draw(st.sampled_from(PLACEMENTS))
        return (f"mars:{n}?size={size}&obstacles={obstacles}&placement={placement}"
                f"&feasible={feasible}")
    around = draw(st.sampled_from(["start", "goal"]))
    return f"{kind}?size={size}&around={around}&seed={draw(st.integers(0, 100))}"


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene_specs(), st.integers(0, 1000))
def test_verdicts_on_random_scenes_are_right(spec, seed):
    scene = sp.load_scene(spec)
    check_guarantees(scene, sp.scout(scene, method="anytime", seed=seed, **SMALL))


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.too_slow])
# (Not replan="step": on a fully explored small map it can end with no verdict, for
# proof_aware too; a fault of the episode's step re-planning, reported, not this method's.)
@given(small_scenes(), st.sampled_from([{}, {"route": "legs"}, {"replan": "frame"}]))
def test_verdicts_on_random_grids_are_right(case, extra):
    scene, opts, seed, rule = case
    res = sp.scout(scene, method="anytime", seed=seed, switch_rule=rule, **opts, **extra)
    check_guarantees(scene, res)


class _Recording(GainPolicy):
    """A built-in gain's policy that notes, per decision, the time, the upper bound, the
    route and reveal penalty the planner flies and the target."""

    def __init__(self, method: str, gain: Anytime | None = None) -> None:
        super().__init__(gain or make_gain(method), method)
        self.log: list[tuple[float, float, str, float, tuple[float, float]]] = []

    def next_target(self, state):
        target = super().next_target(state)
        self.log.append((state.t, state.upper_bound, self.planner.route,
                         self.tree.config.reveal_penalty, (target[0], target[1])))
        return target


@pytest.mark.parametrize("spec", ["mars:3?size=320x240",
                                  "mars:7?size=320x240&placement=sides"])
def test_first_route_none_flies_path_aware_until_the_first_feasible_path(spec):
    scene = sp.load_scene(spec)
    mine = _Recording("anytime", Anytime(first_route=None, first_horizon=40.0))
    theirs = _Recording("path_aware")
    a = sp.scout(scene, method=mine, seed=1)
    p = sp.scout(scene, method=theirs, seed=1)
    assert a.status is p.status is sp.EpisodeStatus.OPTIMAL
    assert a.tau_first == p.tau_first
    # Every decision before the first feasible path: path_aware's, target for target.
    before = [e for e in mine.log if math.isinf(e[1])]
    assert before and before == theirs.log[:len(before)]
    assert all(e[2:4] == ("direct", 2.0) for e in before)
    # ... and so the flight, frame for frame, up to tau_first.
    n = int(np.searchsorted(p.scout_path[:, 0], p.tau_first, side="right"))
    np.testing.assert_array_equal(a.scout_path[:n], p.scout_path[:n])
    # From the first decision with a feasible path on: the aligned lanes at penalty 8.
    after = mine.log[len(before):]
    assert after and all(math.isfinite(e[1]) for e in after)
    assert all(e[2:4] == ("aligned", 8.0) for e in after)
    assert after[0][0] >= a.tau_first
    # The proof phase flies elsewhere than path_aware does from there.
    assert [e[4] for e in after] != [e[4] for e in theirs.log[len(before):]]


@pytest.mark.parametrize("spec", ["mars:3?size=320x240",
                                  "mars:7?size=320x240&placement=sides"])
def test_flies_the_corridor_until_the_first_feasible_path(spec):
    """With ``first_route="corridor"`` every decision before the first feasible path is
    a corridor flight: the target corridor_target gives from the decision's state (or,
    when it gives none, the route's fallback at the episode's penalty 2)."""
    scene = sp.load_scene(spec)
    policy = _Recording("anytime", Anytime(first_route="corridor"))
    expected = []
    record = policy.next_target

    def next_target(state):
        fp = state._episode.config.camera.footprint
        expected.append(corridor_target(np.asarray(state.pose), state.optimistic_path,
                                        np.asarray(state.explored), state.origin,
                                        state.resolution, fp, CORRIDOR_REACH,
                                        goal=scene.goal))
        return record(state)

    policy.next_target = next_target
    res = sp.scout(scene, method=policy, seed=1)
    assert res.status is sp.EpisodeStatus.OPTIMAL
    before = [(e, x) for e, x in zip(policy.log, expected, strict=True) if math.isinf(e[1])]
    assert before and all(e[2:4] == ("corridor", 2.0) for e, _ in before)
    flown = [(e[4], x) for e, x in before if x is not None]
    assert len(flown) >= len(before) - 1
    for target, x in flown:
        np.testing.assert_allclose(target, x)
    # (On mars:7 the first path is the optimum and proves itself: no decision after.)
    assert all(e[2:4] == ("aligned", 8.0) for e in policy.log[len(before):])


@pytest.mark.parametrize("spec", ["mars:3?size=320x240",
                                  "mars:8?size=320x240&placement=sides",
                                  "mars:5?size=320x240&placement=random"])
def test_flies_the_beeline_then_the_corridor_until_the_first_feasible_path(spec):
    """By default the first decisions are the beeline's flights (the middle lane of the
    lanes along the line from start to goal, for a 20 m footprint), then corridor
    flights; from the first feasible path on, the aligned lanes' sweep at penalty 8."""
    scene = sp.load_scene(spec)
    policy = _Recording("anytime")
    res = sp.scout(scene, method=policy, seed=1, altitude=10.0)
    assert res.status is sp.EpisodeStatus.OPTIMAL
    g = scene.grid
    lanes = AlignedLanes(g.bounds, 20.0, g.resolution, scene.start, scene.goal, 10.0 / 2.0)
    expected = [p for p in lanes.beeline(np.asarray(scene.start))
                if math.dist(p, scene.start) >= g.resolution]
    assert expected
    routes = [e[2] for e in policy.log]
    n = routes.count("beeline")
    assert routes[:n] == ["beeline"] * n and 1 <= n <= len(expected)
    np.testing.assert_allclose([e[4] for e in policy.log[:n]], expected[:n])
    before = [e for e in policy.log if math.isinf(e[1])]
    assert all(e[2] in ("beeline", "corridor") for e in before)
    assert all(e[2:4] == ("aligned", 8.0) for e in policy.log[len(before):])


@pytest.mark.parametrize("spec", ["mars:3?size=320x240", "box:closed?seed=10"])
def test_legs_over_eq7_until_the_first_feasible_path(spec):
    """``first_route="legs", first_horizon=inf``: the first phase flies route legs at
    the episode's penalty 2 over the path-aware gain of eq. 7 (every unexplored
    optimistic-path cell weighs 1), on a feasible scene until its first path, on an
    infeasible one to the end."""
    scene = sp.load_scene(spec)
    policy = _Recording("anytime", Anytime(first_route="legs", first_horizon=math.inf))
    res = sp.scout(scene, method=policy, seed=2)
    assert math.isinf(policy.gain._path.horizon)
    before = [e for e in policy.log if math.isinf(e[1])]
    assert before and all(e[2:4] == ("legs", 2.0) for e in before)
    assert all(e[2:4] == ("aligned", 8.0) for e in policy.log[len(before):])
    assert (res.status is sp.EpisodeStatus.INFEASIBLE) == spec.startswith("box")


def test_the_phase_switches_once_on_a_finite_upper_bound():
    gain = Anytime(then_route="legs", then_penalty=4.0)
    assert gain.phase(math.inf) == ("beeline", None)  # the episode's penalty kept
    assert gain.phase(12.5) == ("legs", 4.0)
    assert Anytime(first_route="legs").phase(math.inf) == ("legs", None)
    assert Anytime(first_route=None).phase(math.inf) is None


def test_the_phase_options_are_checked():
    with pytest.raises(PlanningError, match="then_route"):
        Anytime(then_route="zigzag")
    with pytest.raises(PlanningError, match="first_route"):
        Anytime(first_route="zigzag")
    with pytest.raises(PlanningError, match="reach"):
        Anytime(reach=0.0)
    with pytest.raises(PlanningError, match="first_horizon"):
        Anytime(first_horizon=0.0)
    with pytest.raises(PlanningError, match="then_penalty"):
        Anytime(then_penalty=-1.0)


def test_the_band_is_cut_to_the_threat_set():
    """On a 1 x 7 corridor at cost 1, start and goal at its ends: every cell's bound is
    the corridor's cost, 6; with UB = 6 no cell is a threat (b >= UB), so the band is
    empty even though all of it lies below band * LB; with no UB it is the whole
    unexplored corridor."""
    grid = sp.GridMap(np.ones((1, 7)), np.ones((1, 7), dtype=bool), resolution=1.0)
    partial = PartialMap(grid)
    start, goal = grid.cell_center(0, 0), grid.cell_center(0, 6)
    windows = np.array([[0, 1, 0, 7]])
    gain = Anytime(block=1, band=math.inf)
    ctx = GainContext(partial, np.arange(7), goal, None, start, math.inf, 1.0)
    assert gain.band_scorer(ctx)(windows)[0] == 7.0
    ctx.upper_bound = 6.0
    assert gain.band_scorer(ctx)(windows)[0] == 0.0
    ctx.upper_bound = 6.5
    assert gain.band_scorer(ctx)(windows)[0] == 7.0


def test_same_seed_same_json():
    scene = sp.load_scene("mars:4?size=160x120&placement=random")
    a = sp.scout(scene, method="anytime", seed=3)
    b = sp.scout(scene, method="anytime", seed=3)
    assert _without_wall_time(a) == _without_wall_time(b)
    assert _without_wall_time(a) != _without_wall_time(sp.scout(scene, method="anytime",
                                                                 seed=4))


def test_listed_with_its_options():
    assert "anytime" in sp.list_methods()
    assert sp.scout(sp.load_scene("box:closed?size=64x48"), method="anytime",
                    seed=0).status is sp.EpisodeStatus.INFEASIBLE
