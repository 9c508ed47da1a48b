"""A follower's output is input: FollowerPlanner.plan checks every path before a bound or
a verdict can rest on it (issue 30).

The unit tests hand ``plan`` one broken path each and expect one line naming the
follower and the fault. The property runs whole episodes with adversarial followers
(grid A* whose answers are corrupted at random calls) on random scenes, closed walls
and open ones: an episode either stops with FollowerOutputError or ends with the verdict
that scipy's Dijkstra on the true map (tests/test_episode.reference_optimum) calls
right. Never a wrong verdict.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import scoutplan as sp
from tests.test_episode import check_guarantees, reference_optimum, small_scenes


class _Returns(sp.FollowerPlanner):
    """A follower that returns a fixed path (and optionally a fixed known cost)."""

    name = "fixed"
    capabilities = sp.Capabilities(optimal=True, complete=True, deterministic=True)

    def __init__(self, path, known_cost=None) -> None:
        self.path, self.known = path, known_cost

    def _plan(self, grid, start, goal):
        return self.path, {}

    def _known_cost(self, grid, path):
        return self.known


@pytest.fixture
def open_map() -> sp.GridMap:
    return sp.GridMap(np.ones((10, 10)), resolution=1.0)  # cells [i, j] of 1 m


START, GOAL = (0.5, 0.5), (9.5, 9.5)


@pytest.mark.parametrize("path, fault", [
    ([[0, 0], [1, 1]], "last vertex (1, 1) is in cell [1, 1], not in the goal cell [9, 9]"),
    ([[0.5, 0.5], [1e6, 1e6], [9.5, 9.5]], "vertex 1 (1e+06, 1e+06) lies outside the map"),
    ([[0.5, 0.5], [np.nan, 3.0], [9.5, 9.5]], "NaN or infinite coordinates"),
    ([[0.5, 0.5, 0.0], [9.5, 9.5, 0.0]], "shape (2, 3)"),
    (np.zeros((0, 2)), "shape (0, 2)"),
    ([0.5, 0.5, 9.5, 9.5], "shape (4,)"),
    ("a path", "not an array of numbers"),
    ([[5.5, 5.5], [9.5, 9.5]], "first vertex (5.5, 5.5) is in cell [5, 5], not in the start"),
])
def test_plan_rejects_a_path_that_is_not_one_of_the_request(open_map, path, fault):
    with pytest.raises(sp.FollowerOutputError) as e:
        _Returns(path).plan(open_map, START, GOAL)
    msg = str(e.value)
    assert fault in msg and "follower 'fixed'" in msg and "\n" not in msg


def test_plan_rejects_a_path_through_a_blocked_cell(open_map):
    trav = np.ones((10, 10), bool)
    trav[5, :9] = False  # a wall with a gap at column 9
    grid = open_map.replace(traversable=trav)
    with pytest.raises(sp.FollowerOutputError, match=r"through cell \[5, 5\], which is not"):
        _Returns([[0.5, 0.5], [9.5, 9.5]]).plan(grid, START, GOAL)
    # Around the wall through the gap: accepted, at its line integral.
    ok = _Returns([[0.5, 0.5], [9.5, 0.5], [9.5, 9.5]]).plan(grid, START, GOAL)
    assert ok.found and ok.cost == pytest.approx(18.0)


def test_plan_applies_the_followers_corner_rule():
    """Grid A* without corner cutting forbids a diagonal past a blocked orthogonal
    neighbour; the check reads that rule from the follower (support_cells)."""
    trav = np.ones((2, 2), bool)
    trav[0, 1] = False
    grid = sp.GridMap(np.ones((2, 2)), trav, resolution=1.0)
    diagonal = [[0.5, 0.5], [1.5, 1.5]]

    class Strict(_Returns):
        def support_cells(self, grid, path):
            return sp.make_follower("grid_astar").support_cells(grid, path)

    with pytest.raises(sp.FollowerOutputError, match=r"cell \[0, 1\]"):
        Strict(diagonal).plan(grid, (0.5, 0.5), (1.5, 1.5))
    # Through the corner point alone, a follower without that rule may pass (it touches
    # no blocked cell with a piece of positive length): cost 1 * sqrt(2).
    assert _Returns(diagonal).plan(grid, (0.5, 0.5), (1.5, 1.5)).cost == pytest.approx(
        math.sqrt(2))


@pytest.mark.parametrize("known", [math.inf, math.nan, -1.0, "12"])
def test_plan_rejects_a_known_cost_that_is_no_cost(open_map, known):
    with pytest.raises(sp.FollowerOutputError, match="cost"):
        _Returns([[0.5, 0.5], [9.5, 9.5]], known_cost=known).plan(open_map, START, GOAL)


def test_the_issues_plug_in_makes_no_optimal_proof():
    """The issue's example: `_plan` returning [[0, 0], [1, 1]] on box:open ended OPTIMAL.
    Now the run stops at the first plan, naming the follower."""
    scene = sp.load_scene("box:open")
    with pytest.raises(sp.FollowerOutputError, match="follower .fixed.*not in the start cell"):
        sp.scout(scene, follower=_Returns([[0, 0], [1, 1]]), seed=0)


def test_run_exits_2_with_one_line_and_no_file(tmp_path, monkeypatch, capsys):
    mod = tmp_path / "badfollower.py"
    mod.write_text(
        "import scoutplan as sp\n"
        "class Bad(sp.FollowerPlanner):\n"
        "    name = 'bad'\n"
        "    capabilities = sp.Capabilities(optimal=True, complete=True, deterministic=True)\n"
        "    def _plan(self, grid, start, goal):\n"
        "        return [[0.0, 0.0], [1.0, 1.0]], {}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    from scoutplan.cli import main

    out = tmp_path / "r.json"
    code = main(["run", "--scene", "box:open", "--follower", "badfollower:Bad",
                 "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and not out.exists()
    assert len(err) == 1 and "follower 'bad'" in err[0] and "not in the start cell" in err[0]


# -- adversarial followers in whole episodes --------------------------------------------
_FAULTS = ("skip_goal", "through_blocked", "nan", "wrong_shape", "off_map", "inf_known",
           "issue_example")


class _Adversary(sp.FollowerPlanner):
    """Grid A* whose answer is corrupted, at random calls, in one of ``_FAULTS``' ways
    (each of them an invalid path, whatever the map)."""

    name = "adversary"
    capabilities = sp.Capabilities(optimal=True, complete=True, deterministic=True)

    def __init__(self, seed: int, rate: float, faults: tuple[str, ...]) -> None:
        self.inner = sp.make_follower("grid_astar")
        self.rng = np.random.default_rng(seed)
        self.rate, self.faults = rate, faults
        self.corrupted = 0
        self._inf = False

    def support_cells(self, grid, path):
        return self.inner.support_cells(grid, path)

    def _known_cost(self, grid, path):
        inf, self._inf = self._inf, False
        return math.inf if inf else None

    def _plan(self, grid, start, goal):
        res = self.inner.plan(grid, start, goal)
        if not res.found or self.rng.random() >= self.rate:
            return (res.path if res.found else None), dict(res.info)
        fault = self.faults[int(self.rng.integers(len(self.faults)))]
        path = res.path.copy()
        blocked = np.argwhere(~grid.traversable)
        if fault == "through_blocked" and len(blocked) == 0:
            fault = "off_map"  # nothing blocked on this map: leave it instead
        if fault == "skip_goal" and len(path) < 2:
            fault = "nan"
        self.corrupted += 1
        if fault == "skip_goal":
            return path[:-1], {}
        if fault == "through_blocked":
            i, j = blocked[int(self.rng.integers(len(blocked)))]
            return np.vstack([path[:1], grid.cell_center(int(i), int(j)), path[-1:]]), {}
        if fault == "nan":
            path[len(path) // 2] = np.nan
            return path, {}
        if fault == "wrong_shape":
            return path.reshape(-1), {}
        if fault == "off_map":
            return np.vstack([path[:1], [1e6, 1e6], path[-1:]]), {}
        if fault == "inf_known":
            self._inf = True
            return path, {}
        return np.array([[0.0, 0.0], [1.0, 1.0]]), {}  # issue_example


# SCOUTPLAN_ADVERSARIAL_EXAMPLES=1000 for a long run on your machine (the issue's count).
@settings(max_examples=int(os.environ.get("SCOUTPLAN_ADVERSARIAL_EXAMPLES", "60")),
          deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_scenes(), st.integers(0, 2**31 - 1),
       st.sampled_from([0.02, 0.2, 1.0]),
       st.lists(st.sampled_from(_FAULTS), min_size=1, max_size=3, unique=True))
def test_adversarial_followers_never_give_a_wrong_verdict(case, fseed, rate, faults):
    scene, opts, seed, rule = case
    follower = _Adversary(fseed, rate, tuple(faults))
    ref = reference_optimum(scene.grid, scene.start, scene.goal)
    try:
        res = sp.scout(scene, follower=follower, seed=seed, switch_rule=rule, **opts)
    except sp.FollowerOutputError as e:
        assert "follower 'adversary'" in str(e) and "\n" not in str(e)
        event("stopped by the check")
        return
    event("ran to a verdict")
    # No corruption reached a bound or a verdict, so the verdict is right. Where every
    # found path is corrupted (rate 1) only a scene with no path at all gets here.
    assert rate < 1.0 or math.isinf(ref)
    check_guarantees(scene, res)


def test_a_plug_in_that_needs_options_gets_its_record():
    """The record's non-default options compare with a default instance; a plug-in
    that has no defaults (a required option) is recorded with the options it was given."""
    from dataclasses import dataclass

    @dataclass(frozen=True)
    class Opts:
        weight: float

    class NeedsOptions(sp.FollowerPlanner):
        name = "needs_options"
        capabilities = sp.Capabilities(optimal=True, complete=True, deterministic=True)
        options_class = Opts

        def __init__(self, weight: float) -> None:
            self.options = Opts(weight)
            self.inner = sp.make_follower("grid_astar")

        def _plan(self, grid, start, goal):
            r = self.inner.plan(grid, start, goal)
            return (r.path if r.found else None), {}

    sp.register_follower("needs_options", NeedsOptions, overwrite=True)
    res = sp.scout(sp.load_scene("box:open"), follower="needs_options",
                   follower_options={"weight": 2.0}, seed=0)
    assert res.status.name == "OPTIMAL"
    assert res.follower_settings == {"weight": 2.0}
    assert res.non_default_options["follower"] == {"weight": 2.0}
