"""Route "corridor": the target of a straight flight along the optimistic path, checked
by hand on straight and bent paths and against a brute-force check of its rule."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.scout.corridor import corridor_target
from tests.test_episode import check_guarantees

RES = 0.5
ORIGIN = (0.0, 0.0)
SHAPE = (480, 640)  # 240 m x 320 m at 0.5 m


def _target(pos, path, explored=None, reach=120.0):
    explored = np.zeros(SHAPE, dtype=bool) if explored is None else explored
    return corridor_target(np.asarray(pos, float), None if path is None else
                           np.asarray(path, float), explored, ORIGIN, RES, 40.0, reach)


def test_a_straight_path_is_flown_to_the_reach():
    t = _target((5.0, 10.0), [(5.0, 10.0), (305.0, 10.0)])
    np.testing.assert_allclose(t, (125.0, 10.0))
    # The goal comes first when it is nearer than the reach.
    np.testing.assert_allclose(_target((5.0, 10.0), [(5.0, 10.0), (65.0, 10.0)]),
                               (65.0, 10.0))


def test_the_flight_goes_at_most_half_the_way_to_the_goal():
    """With the goal given: at most half the scout's distance to it (300 m away: the
    reach, 120 m, is shorter; 80 m away: 40 m), and never less than 20 m."""
    path = [(5.0, 10.0), (305.0, 10.0)]
    t = corridor_target(np.array([5.0, 10.0]), np.array(path), np.zeros(SHAPE, bool),
                        ORIGIN, RES, 40.0, 120.0, goal=(305.0, 10.0))
    np.testing.assert_allclose(t, (125.0, 10.0))
    t = corridor_target(np.array([5.0, 10.0]), np.array(path), np.zeros(SHAPE, bool),
                        ORIGIN, RES, 40.0, 120.0, goal=(85.0, 10.0))
    np.testing.assert_allclose(t, (45.0, 10.0))
    t = corridor_target(np.array([5.0, 10.0]), np.array(path), np.zeros(SHAPE, bool),
                        ORIGIN, RES, 40.0, 120.0, goal=(35.0, 10.0))
    np.testing.assert_allclose(t, (25.0, 10.0))


def test_a_bend_is_cut_as_far_as_the_corner_stays_in_view():
    """Path (0, 0) -> (100, 0) -> (100, 100); the flight to (100, y) passes the corner
    (100, 0) at 100 y / sqrt(100^2 + y^2), which is the tolerance 20 - 4 = 16 m at
    y = 16.21 m; the path's points lie 0.25 m apart, so the last one in view is y = 16."""
    t = _target((0.25, 0.25), [(0.25, 0.25), (100.25, 0.25), (100.25, 100.25)])
    np.testing.assert_allclose(t, (100.25, 16.25))


def test_it_starts_at_the_first_unexplored_point():
    explored = np.zeros(SHAPE, dtype=bool)
    explored[:, :200] = True  # x < 100 m seen
    path = [(5.0, 10.0), (305.0, 10.0)]
    # From x = 100 (the first unseen point), the reach counts from the scout.
    np.testing.assert_allclose(_target((5.0, 10.0), path, explored), (125.0, 10.0))
    np.testing.assert_allclose(_target((5.0, 10.0), path, explored, reach=60.0),
                               (100.0, 10.0))


def test_no_target_without_an_unexplored_path_point():
    explored = np.ones(SHAPE, dtype=bool)
    assert _target((5.0, 10.0), [(5.0, 10.0), (305.0, 10.0)], explored) is None
    assert _target((5.0, 10.0), None) is None
    assert _target((5.0, 10.0), [(5.0, 10.0)]) is None


def _dense(path, step):
    out = [path[0]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(int(math.ceil(math.dist(a, b) / step)), 1)
        out += [(a[0] + (b[0] - a[0]) * k / n, a[1] + (b[1] - a[1]) * k / n)
                for k in range(1, n + 1)]
    return np.array(out)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.floats(1, 319), st.floats(1, 239)), min_size=2, max_size=6),
       st.tuples(st.floats(1, 319), st.floats(1, 239)), st.floats(0, 200),
       st.floats(20, 200))
def test_the_flight_keeps_the_path_in_view_and_within_reach(path, pos, seen_x, reach):
    """Brute force: every path point from the first unexplored one to the target lies
    within 16 m of the flight (sampled every 5 cm), and the target is the first
    unexplored point or lies within the reach."""
    explored = np.zeros(SHAPE, dtype=bool)
    explored[:, :int(seen_x / RES)] = True
    t = _target(pos, path, explored, reach)
    pts = _dense(path, 0.25)
    cells_seen = explored[(pts[:, 1] / RES).astype(int), (pts[:, 0] / RES).astype(int)]
    if cells_seen.all():
        assert t is None
        return
    assert t is not None
    first = int(np.flatnonzero(~cells_seen)[0])
    hit = np.flatnonzero(np.all(np.isclose(pts, t, atol=1e-6), axis=1))
    assert hit.size and hit.max() >= first
    k = int(hit[hit >= first][0])
    assert k == first or math.dist(pos, t) <= reach + 1e-9
    s = np.linspace(0.0, 1.0, 20001)[:, None]
    flight = np.asarray(pos) + s * (np.asarray(t) - np.asarray(pos))
    for p in pts[first:k + 1]:
        assert np.hypot(*(flight - p).T).min() <= 16.0 + 0.06


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 1000), st.sampled_from(["corners", "sides", "random"]),
       st.booleans())
def test_any_method_may_fly_it_and_the_verdict_is_right(n, placement, feasible):
    """``route="corridor"`` as a scout option (here path_aware's gain): the episode
    ends with a verdict that the scipy reference confirms."""
    scene = sp.load_scene(f"mars:{n}?size=240x180&obstacles=0.25&placement={placement}"
                          f"&feasible={feasible}")
    check_guarantees(scene, sp.scout(scene, method="path_aware", route="corridor", seed=n))
