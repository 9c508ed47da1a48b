"""The follower side: deferred c_max re-plans are made up for before the next segment."""

from __future__ import annotations

import numpy as np
import pytest

import scoutplan as sp
from scoutplan.knowledge import PartialMap
from scoutplan.verdict import FollowerSide, Mode


def _side(defer: bool) -> tuple[FollowerSide, PartialMap]:
    # 10 x 30 cells at 1 m, cost 4 everywhere except a cheap row 8 (cost 1).
    cost = np.full((10, 30), 4.0)
    cost[8, :] = 1.0
    partial = PartialMap(sp.GridMap(cost, resolution=1.0))
    side = FollowerSide(partial, (0.5, 2.5), (29.5, 2.5), sp.make_follower("grid_astar"),
                        c_min=1.0, c_max=4.0, defer_c_max=defer)
    side.update(partial.reveal(0, 5, 0, 3))  # the start's surroundings
    return side, partial


def test_cheaper_cells_off_the_path_defer_the_c_max_replan_until_refresh():
    side, partial = _side(defer=True)
    assert side.mode is Mode.C_MAX
    path_before, plans = side.optimistic.path.copy(), side.n_optimistic_plans
    # Reveal the cheap row far from the straight c_max path (row 2): off the path, cheaper.
    assert side.update(partial.reveal(8, 9, 0, 30)) is None
    assert side.n_optimistic_plans == plans  # deferred
    assert np.array_equal(side.optimistic.path, path_before)
    side.refresh()
    assert side.n_optimistic_plans == plans + 1
    fresh = sp.make_follower("grid_astar").plan(partial.optimistic(4.0), (0.5, 2.5), (29.5, 2.5))
    assert side.optimistic.cost == pytest.approx(fresh.cost, rel=1e-12)
    assert side.optimistic.cost < sp.path_cost(partial.optimistic(4.0), path_before)
    assert side.refresh() is None  # nothing left to make up


def test_without_deferral_the_replan_is_immediate():
    side, partial = _side(defer=False)
    plans = side.n_optimistic_plans
    side.update(partial.reveal(8, 9, 0, 30))
    assert side.n_optimistic_plans == plans + 1
    assert side.refresh() is None
