"""Units of the scout: the motion profile, the camera footprint and the gains."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.knowledge import PartialMap
from scoutplan.scout.gains import GainContext, make_gain, summed_area, window_sums
from scoutplan.scout.motion import MotionModel
from scoutplan.scout.sensor import Camera


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 500.0), st.floats(0.5, 20.0), st.floats(0.2, 10.0))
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


@pytest.mark.parametrize("method", sp.list_methods())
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
