"""Units of the scout: the motion profile, the camera footprint and the gains."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.core.knowledge import PartialMap
from scoutplan.scout.gains import GainContext, list_methods, make_gain, summed_area, window_sums
from scoutplan.scout.motion import MotionModel
from scoutplan.scout.sensor import Camera

# Distances are 0 or at least a nanometre. The finite-difference check below divides
# position differences by dt**2, which below ~1e-9 m measures rounding, not the model;
# tiny distances get their own test of what must hold there. Subnormal distances
# (hypothesis once drew 5e-324 m) are out of both domains: a number with a few
# significant bits cannot express a monotone profile through 100 samples, and no flight
# in metres is that short (a zero-length flight is exactly 0 and is tested).
_DISTANCES = st.one_of(st.just(0.0), st.floats(1e-9, 500.0))


@settings(max_examples=60, deadline=None)
@given(_DISTANCES, st.floats(0.5, 20.0), st.floats(0.2, 10.0))
def test_rest_to_rest_profile_respects_its_limits(distance, v_max, a_max):
    m = MotionModel(v_max=v_max, a_max=a_max)
    total = m.flight_time(distance)
    t = np.linspace(0.0, total, 2001)
    s = m.progress(distance, t)
    assert s[0] == 0.0
    assert s[-1] == pytest.approx(distance, abs=1e-9)
    assert np.all(np.diff(s) >= -1e-12)  # never backwards
    if total > 0:
        dt = t[1] - t[0]
        v = np.diff(s) / dt
        assert v.max() <= v_max * (1 + 1e-6) + 1e-9
        acc = np.abs(np.diff(v)) / dt
        assert acc.max() <= a_max * (1 + 1e-3) + 1e-6


@settings(max_examples=60, deadline=None)
@given(st.floats(1e-300, 1e-9), st.floats(0.5, 20.0), st.floats(0.2, 10.0))
def test_tiny_flights_start_at_rest_and_arrive(distance, v_max, a_max):
    m = MotionModel(v_max=v_max, a_max=a_max)
    total = m.flight_time(distance)
    assert 0.0 <= total <= 2.0 * np.sqrt(1e-9 / a_max) * (1 + 1e-12)
    s = m.progress(distance, np.linspace(0.0, total, 101))
    assert s[0] == 0.0 and s[-1] == distance
    assert np.all(np.diff(s) >= 0.0) and np.all((s >= 0.0) & (s <= distance))


def test_flight_times_by_hand():
    m = MotionModel(v_max=10.0, a_max=3.0)
    assert m.flight_time(40.0) == pytest.approx(40 / 10 + 10 / 3)  # cruise phase
    assert m.flight_time(10.0) == pytest.approx(2 * np.sqrt(10 / 3))  # triangle
    assert m.flight_time(0.0) == 0.0


def test_paper_footprint_is_80_cells_at_half_a_metre():
    cam = Camera()
    assert cam.footprint == 40.0
    i0, i1, j0, j1 = cam.window(100.0, 100.0, (0.0, 0.0), 0.5, (480, 640))
    assert (i1 - i0, j1 - j0) == (80, 80)
    # Centres within [80, 120] m: cells 160..239.
    assert (i0, j0) == (160, 160)
    # Clipped at the map edge.
    assert cam.window(0.0, 0.0, (0.0, 0.0), 0.5, (480, 640)) == (0, 40, 0, 40)


def test_window_sums_equal_brute_force():
    rng = np.random.default_rng(0)
    w = rng.random((30, 40))
    table = summed_area(w)
    wins = np.array([[0, 30, 0, 40], [3, 9, 5, 6], [10, 10, 2, 8], [29, 30, 39, 40]])
    expect = [w[a:b, c:d].sum() for a, b, c, d in wins]
    assert np.allclose(window_sums(table, wins), expect)


def test_path_aware_gain_counts_unexplored_path_cells_only():
    grid = sp.GridMap(np.ones((20, 20)), resolution=1.0)
    partial = PartialMap(grid)
    partial.reveal(0, 20, 0, 5)  # columns 0..4 seen
    path = np.array([[i, 10] for i in range(20)] + [[5, j] for j in range(20)])
    cells = np.unique(path[:, 0] * 20 + path[:, 1])
    score = make_gain("path_aware").prepare(GainContext(partial, cells, (19.5, 19.5)))
    wins = np.array([[0, 20, 0, 20], [0, 20, 0, 5], [0, 20, 10, 11]])
    # All path cells but the 5 on row 5 in the seen columns; none there; column 10: 20.
    assert score(wins).tolist() == [len(cells) - 5, 0.0, 20.0]


@pytest.mark.parametrize("method", list_methods())  # the gains (not the policies)
def test_every_gain_is_zero_where_everything_is_seen(method):
    rng = np.random.default_rng(1)
    grid = sp.GridMap(rng.uniform(1, 4, (20, 20)), resolution=1.0)
    partial = PartialMap(grid)
    partial.reveal(0, 20, 0, 10)
    cells = np.arange(0, 400, 7)
    score = make_gain(method).prepare(GainContext(partial, cells, (19.5, 19.5)))
    g = score(np.array([[0, 20, 0, 10], [0, 20, 10, 20]]))
    assert g[0] == 0.0
    assert g[1] > 0.0


def _row_path(n: int, row: int = 5) -> np.ndarray:
    """Cell centres along one row of a 1 m grid, world (x, y)."""
    return np.array([[j + 0.5, row + 0.5] for j in range(n)])


def test_path_aware_horizon_discounts_the_far_middle_of_an_unexplored_stretch():
    # A 120-cell row path at 1 m/cell; columns 0..9 and 110..119 are seen. Unexplored
    # path cells within 40 m (along the path) of a seen path point weigh 1, the rest 0.1.
    grid = sp.GridMap(np.ones((11, 120)), resolution=1.0)
    partial = PartialMap(grid)
    partial.reveal(0, 11, 0, 10)
    partial.reveal(0, 11, 110, 120)
    path = _row_path(120)
    cells = 5 * 120 + np.arange(120)
    ctx = GainContext(partial, cells, (119.5, 5.5), path)
    w = make_gain("path_aware").weight(ctx)[5]
    assert w[:10].tolist() == [0.0] * 10 and w[110:].tolist() == [0.0] * 10
    # Centre of cell 10 is 1 m past the last seen centre (9.5): 1 up to 49.5 (40 m).
    assert w[10:50].tolist() == [1.0] * 40
    assert w[50:70].tolist() == pytest.approx([0.1] * 20)
    assert w[70:110].tolist() == [1.0] * 40
    # Eq. 7 as written counts all of them.
    eq7 = make_gain("path_aware_eq7").weight(ctx)[5]
    assert eq7[10:110].tolist() == [1.0] * 100
    # Without the path itself the gain is eq. 7 too.
    no_path = make_gain("path_aware").weight(GainContext(partial, cells, (119.5, 5.5)))
    assert np.array_equal(no_path[5], eq7)


def test_path_aware_horizon_weights_cells_beside_a_diagonal_step():
    # A diagonal step (0,0)->(1,1) is supported by (0,1) and (1,0) too (no corner
    # cutting); those cells are never on the polyline and take their neighbours' weight.
    grid = sp.GridMap(np.ones((4, 4)), resolution=1.0)
    partial = PartialMap(grid)
    path = np.array([[0.5, 0.5], [1.5, 1.5]])
    cells = np.array([0, 1, 4, 5])  # (0,0), (0,1), (1,0), (1,1)
    w = make_gain("path_aware").weight(GainContext(partial, cells, (1.5, 1.5), path))
    # Nothing is seen: every cell is far from explored space, weight 0.1.
    assert w.reshape(-1)[cells].tolist() == pytest.approx([0.1] * 4)
    partial.reveal(0, 1, 0, 1)  # (0,0) seen: the rest is within 40 m of it
    w = make_gain("path_aware").weight(GainContext(partial, cells, (1.5, 1.5), path))
    assert w.reshape(-1)[cells].tolist() == [0.0, 1.0, 1.0, 1.0]


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"horizon": 0.0}, "horizon must be > 0"),
    ({"far_weight": 0.0}, "far_weight must be in"),
    ({"far_weight": 1.5}, "far_weight must be in"),
])
def test_path_aware_rejects_bad_settings(kwargs, message):
    from scoutplan.scout.gains import PathAware

    with pytest.raises(sp.PlanningError, match=message):
        PathAware(**kwargs)


@settings(max_examples=300, deadline=None)
@given(st.floats(-30.0, 130.0), st.floats(-30.0, 130.0), st.floats(-5.0, 5.0),
       st.floats(-5.0, 5.0), st.sampled_from([0.5, 1.0, 0.37, 2.0]),
       st.integers(1, 200), st.integers(1, 200), st.sampled_from([90.0, 60.0, 120.0, 45.0]),
       st.integers(0, 3), st.integers(-3, 3))
def test_camera_window_equals_the_vectorised_windows(x, y, ox, oy, r, h, w, fov, snap, k):
    """Camera.window (Python floats, one point) gives square_windows' window, also for
    footprint edges exactly on cell centres (snap) and points off the map."""
    cam = Camera(fov_deg=fov)
    half = 0.5 * cam.footprint
    if snap:  # put an edge of the footprint on a cell centre
        x = ox + (round((x - ox) / r) + k + 0.5) * r + (half if snap == 1 else -half)
        if snap == 3:
            y = oy + (round((y - oy) / r) + k + 0.5) * r - half
    want = cam.windows(np.array([[x, y]]), (ox, oy), r, (h, w))[0]
    got = cam.window(x, y, (ox, oy), r, (h, w))
    assert got == tuple(int(v) for v in want)
    assert all(type(v) is int for v in got)
