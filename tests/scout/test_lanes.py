"""The ``lanes`` route: lane geometry, the choice of the next flight, and an episode
flown along lanes whose flight times are worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.scout.lanes import Lanes
from scoutplan.scout.sensor import Camera


def test_lanes_on_the_authors_map_size():
    # 320 x 240 m at 0.5 m, 40 m footprint: six lanes along x, 20 m in from each edge.
    lanes = Lanes((0.0, 0.0, 320.0, 240.0), 40.0, 0.5)
    assert lanes.along_x
    assert lanes.across.tolist() == [20.0, 60.0, 100.0, 140.0, 180.0, 220.0]
    first = lanes.points[0]
    assert first.shape == (561, 2)  # 20, 20.5, ..., 300
    assert first[0].tolist() == [20.0, 20.0] and first[-1].tolist() == [300.0, 20.0]


def test_lanes_run_along_the_longer_side_and_clamp_the_last():
    lanes = Lanes((0.0, 0.0, 100.0, 250.0), 40.0, 1.0)
    assert not lanes.along_x
    assert lanes.across.tolist() == [20.0, 60.0, 80.0]  # the last one 20 m from the edge
    assert lanes.points[2][0].tolist() == [80.0, 20.0]


def test_a_side_shorter_than_the_footprint_gets_one_lane_or_point():
    lanes = Lanes((0.0, 0.0, 30.0, 10.0), 40.0, 0.5)
    assert lanes.across.tolist() == [5.0]
    assert lanes.points[0].tolist() == [[15.0, 5.0]]


@given(st.integers(3, 160), st.integers(3, 160), st.sampled_from([0.25, 0.5, 1.0]),
       st.floats(1.0, 50.0))
def test_the_lanes_views_cover_every_cell(h, w, r, footprint):
    grid = sp.GridMap(np.ones((h, w)), resolution=r)
    cam = Camera(altitude=footprint / 2, fov_deg=90.0)
    lanes = Lanes(grid.bounds, cam.footprint, r)
    seen = np.zeros((h, w), dtype=bool)
    for pts in lanes.points:
        for i0, i1, j0, j1 in cam.windows(pts, grid.origin, r, grid.shape):
            seen[i0:i1, j0:j1] = True
    assert seen.all()


def test_next_target_finishes_the_stretch_then_takes_the_nearest_end():
    lanes = Lanes((0.0, 0.0, 320.0, 240.0), 40.0, 0.5)
    n = len(lanes.points[0])
    live = {k: np.zeros(n, dtype=bool) for k in range(6)}
    live[0][100:400] = True  # lane 0: x from 70 to 219.5
    live[3][:] = True
    pick = lambda pos: lanes.next_target(np.array(pos), lambda k: live[k])  # noqa: E731
    # On lane 0 (y = 20), within its stretch or less than 20 m beyond an end: the far
    # end (finish it). Farther out it is a stretch like any other: its nearest end.
    assert pick([60.0, 20.0]).tolist() == [219.5, 20.0]
    assert pick([230.0, 20.0]).tolist() == [70.0, 20.0]
    assert pick([10.0, 20.0]).tolist() == [70.0, 20.0]
    # Off every lane: the nearest stretch end (lane 3's left end is 50 m from here,
    # lane 0's left end 70 m).
    assert pick([0.0, 120.0]).tolist() == [20.0, 140.0]
    live[0][:] = live[3][:] = False
    assert pick([0.0, 120.0]) is None


def test_a_sliver_behind_waits_until_it_is_the_nearest():
    # Lane 0 keeps two stretches 270 m apart: a sliver at its left end and the last few
    # metres at its right end, where the scout is. It finishes the right one, then takes
    # lane 1 (40 m away) rather than fly 280 m back for the sliver.
    lanes = Lanes((0.0, 0.0, 320.0, 240.0), 40.0, 0.5)
    n = len(lanes.points[0])
    live = {k: np.zeros(n, dtype=bool) for k in range(6)}
    live[0][:5] = True  # x 20 to 22
    live[0][-6:] = True  # x 297.5 to 300
    live[1][:] = True
    pick = lambda pos: lanes.next_target(np.array(pos), lambda k: live[k])  # noqa: E731
    assert pick([300.0, 20.0]).tolist() == [297.5, 20.0]
    live[0][-6:] = False
    assert pick([297.5, 20.0]).tolist() == [300.0, 60.0]
    live[1][:] = False
    assert pick([297.5, 20.0]).tolist() == [22.0, 20.0]  # now the nearest end


@pytest.mark.parametrize("method, options", [
    ("exploration", {"route": "lanes"}),
    ("lawnmower", {}),
    ("lawnmower", {"route": "tree"}),  # the lawnmower's own route wins
])
def test_an_episode_flies_the_lanes_in_boustrophedon_order(method, options):
    # A free, uniform map: the scout starts on lane 0's left end and the goal lies in the
    # far corner, so no verdict comes before the budget. Rest-to-rest flights at 10 m/s
    # and 3 m/s^2 take d / 10 + 10 / 3 s: 280 m lanes 31.33 s, 40 m steps 7.33 s.
    grid = sp.GridMap(np.ones((480, 640)), resolution=0.5)
    scene = sp.Scene("open", grid, (20.0, 20.0), (310.0, 230.0))
    res = sp.scout(scene, method=method, budget=75.0, **options)
    assert res.status is sp.EpisodeStatus.BUDGET_EXHAUSTED
    stops = [(t, x, y) for t, x, y in res.scout_path]
    ends = [(x, y) for _, x, y in stops]
    lane, step = 28.0 + 10.0 / 3.0, 4.0 + 10.0 / 3.0
    for pos, t in [((300.0, 20.0), lane), ((300.0, 60.0), lane + step),
                   ((20.0, 60.0), 2 * lane + step)]:
        k = ends.index(pos)
        assert stops[k][0] == pytest.approx(t, abs=1e-9)
    # At 75 s the 40 m step to lane 2 is 5 s old: 16.67 m of ramp, 6.67 m at 10 m/s,
    # then 1 s of braking (8.5 m), so the last frame (x = 20, y = 91.83) sees rows up to
    # 111.83 m: lanes 0 and 1 (160 rows x 640) and 64 rows x 80 columns above them.
    assert res.coverage == pytest.approx((160 * 640 + 64 * 80) / (480 * 640), abs=1e-12)


def test_sweep_target_takes_the_lanes_in_order_across_the_map():
    """Lanes 1, 3 and 4 hold weight; the scout starts off every lane nearer lane 4's
    side. By hand: the extreme weighted lane nearer it first (lane 4, its nearer end),
    finish it over its whole extent (gaps included), then the next lane ahead (3, then
    1), the nearer end each time; with none left ahead it turns back."""
    lanes = Lanes((0.0, 0.0, 320.0, 240.0), 40.0, 0.5)
    n = len(lanes.points[0])  # x from 20 to 300 in 0.5 m steps
    live = {k: np.zeros(n, dtype=bool) for k in range(6)}
    live[1][200:300] = True  # x 120 to 169.5
    live[3][:] = True
    live[4][:10] = live[4][-10:] = True  # two stretches 260 m apart: one extent
    pick = lambda pos: lanes.sweep_target(np.array(pos), lambda k: live[k])  # noqa: E731
    assert pick([310.0, 235.0]).tolist() == [300.0, 180.0]  # lane 4 (y 180), right end
    assert pick([300.0, 180.0]).tolist() == [20.0, 180.0]  # across the gap, not 4.5 m
    live[4][:] = False
    assert pick([20.0, 180.0]).tolist() == [20.0, 140.0]  # lane 3, its nearer end
    assert pick([20.0, 140.0]).tolist() == [300.0, 140.0]
    live[3][:] = False
    # What lane 3's frames missed, 280 m behind, waits for the way back: lane 1 is ahead.
    live[3][:4] = True  # x 20 to 21.5
    assert pick([300.0, 140.0]).tolist() == [169.5, 60.0]
    live[1][:] = False
    assert pick([169.5, 60.0]).tolist() == [21.5, 140.0]  # none ahead: turn back
    live[3][:] = False
    assert pick([21.5, 140.0]) is None


def test_lanes_can_be_told_their_axis():
    lanes = Lanes((0.0, 0.0, 320.0, 240.0), 40.0, 0.5, along_x=False)
    assert not lanes.along_x
    assert lanes.across.tolist() == [20.0, 60.0, 100.0, 140.0, 180.0, 220.0, 260.0, 300.0]
    assert lanes.points[0][0].tolist() == [20.0, 20.0]
    assert lanes.points[0][-1].tolist() == [20.0, 220.0]


@pytest.mark.parametrize("start, goal, along_x", [
    ((4.0, 4.0), (316.0, 236.0), True),  # the study's corner to corner: the longer side
    ((160.0, 4.0), (160.0, 236.0), False),  # across the longer side: lanes along y
    ((4.0, 120.0), (316.0, 120.0), True),
])
def test_the_band_route_lays_its_lanes_along_the_start_goal_axis(start, goal, along_x):
    """The band lies around the line from start to goal; the lawnmower's lanes stay
    along the longer side whatever the placement."""
    from scoutplan.core.knowledge import PartialMap
    from scoutplan.scout.gains import make_gain
    from scoutplan.scout.motion import MotionModel
    from scoutplan.scout.planner import SegmentPlanner
    from scoutplan.scout.tree import TreeConfig, ViewpointTree

    motion = MotionModel()
    partial = PartialMap(sp.GridMap(np.ones((480, 640)), resolution=0.5))
    for method, route, want in [("proof_aware", "band", along_x), ("lawnmower", "lanes", True)]:
        tree = ViewpointTree(start, (0, 0, 320, 240), motion.flight_time,
                             TreeConfig(route=route))
        planner = SegmentPlanner(tree, make_gain(method), partial, Camera(), motion, goal,
                                 np.random.default_rng(0), {"gains_s": 0.0, "tree_s": 0.0},
                                 start=start, c_min=1.0)
        assert planner._lanes is not None and planner._lanes.along_x is want
