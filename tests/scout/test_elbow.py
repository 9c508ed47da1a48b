"""Route "elbow": its two targets checked by hand (corners, sides, lanes along y, a short
way), a property check of its rule, and right verdicts when any method flies it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.scout.elbow import elbow_targets
from scoutplan.scout.lanes import Lanes
from tests.test_episode import check_guarantees

BOUNDS = (0.0, 0.0, 320.0, 240.0)  # 320 m x 240 m, 40 m footprint, 0.5 m cells


def _targets(pos, goal, along_x=None):
    return elbow_targets(np.asarray(pos, float), goal, Lanes(BOUNDS, 40.0, 0.5, along_x))


def test_corners_spine_up_the_start_column_then_the_goal_lane():
    """Lanes along x at y = 20, 60, ..., 220, their points from x = 20 to 300: from
    (4, 4) up to the top lane at the start's x (clamped to 20), then along it to the
    goal's x (clamped to 300)."""
    t = _targets((4.0, 4.0), (316.0, 236.0))
    np.testing.assert_allclose(t, [(20.0, 220.0), (300.0, 220.0)])


def test_the_goal_lane_is_the_nearest_lane():
    """Goal at y = 120, midway between the lanes at 100 and 140: the lower one is
    taken; at y = 125 the one at 140."""
    t = _targets((4.0, 120.0), (316.0, 120.0))
    np.testing.assert_allclose(t, [(20.0, 100.0), (300.0, 100.0)])
    t = _targets((4.0, 120.0), (316.0, 125.0))
    np.testing.assert_allclose(t, [(20.0, 140.0), (300.0, 140.0)])


def test_lanes_along_y():
    """Lanes along y at x = 20, 60, ..., 300: the goal at x = 150 is nearest the lane at
    140; the spine runs across from x = 160 at y = 20 (the scout's y clamped), the lane
    from y = 20 to 220."""
    t = _targets((160.0, 4.0), (150.0, 236.0), along_x=False)
    np.testing.assert_allclose(t, [(140.0, 20.0), (140.0, 220.0)])


def test_no_elbow_on_a_short_way():
    """Start and goal less than four footprints (160 m) apart: no targets."""
    assert _targets((100.0, 100.0), (250.0, 100.0)) == []
    assert len(_targets((100.0, 100.0), (260.0, 100.0))) == 2
    # The distance is the follower's start's, not the scout's position's.
    lanes = Lanes(BOUNDS, 40.0, 0.5)
    assert elbow_targets(np.array([100.0, 100.0]), (260.0, 100.0), lanes,
                         start=(200.0, 100.0)) == []


@settings(max_examples=200, deadline=None)
@given(st.tuples(st.floats(0, 320), st.floats(0, 240)),
       st.tuples(st.floats(0, 320), st.floats(0, 240)), st.booleans())
def test_the_rule(pos, goal, along_x):
    """Both targets lie on the centre line of the lane nearest the goal, within the
    lanes' extent; the spine keeps the scout's along coordinate, the lane ends at the
    goal's."""
    lanes = Lanes(BOUNDS, 40.0, 0.5, along_x)
    t = elbow_targets(np.asarray(pos, float), goal, lanes)
    if math.dist(pos, goal) < 160.0:
        assert t == []
        return
    ax = 0 if along_x else 1
    spine, lane = t
    assert spine[1 - ax] == lane[1 - ax]
    line = spine[1 - ax]
    lo, hi = lanes.points[0][0, ax], lanes.points[0][-1, ax]
    for p in (spine, lane):
        assert lo - 1e-9 <= p[ax] <= hi + 1e-9
    assert line in lanes.across
    assert abs(goal[1 - ax] - line) == pytest.approx(np.abs(lanes.across - goal[1 - ax]).min())
    assert spine[ax] == pytest.approx(min(max(pos[ax], lo), hi))
    assert lane[ax] == pytest.approx(min(max(goal[ax], lo), hi))


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 1000), st.sampled_from(["corners", "sides", "vertical", "random"]),
       st.booleans())
def test_any_method_may_fly_it_and_the_verdict_is_right(n, placement, feasible):
    """``route="elbow"`` as a scout option (here path_aware's gain; a 20 m footprint, so
    that the 120 x 90 m scene's way is long enough for an elbow): the episode ends with
    a verdict that the scipy reference confirms."""
    scene = sp.load_scene(f"mars:{n}?size=240x180&obstacles=0.25&placement={placement}"
                          f"&feasible={feasible}")
    check_guarantees(scene, sp.scout(scene, method="path_aware", route="elbow",
                                     altitude=10.0, seed=n))
