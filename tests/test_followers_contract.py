"""The follower contract, checked for every registered follower (built-in or plugged in).

Anytime followers (``capabilities.anytime``) get a small budget: ``iterations`` and a
``time_limit`` cap, and a seed, the options every sampling-based follower takes.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pytest
from reference import grid_line_integral

import scoutplan as sp

ITERATIONS = 3000
TIME_LIMIT = 2.0


def _follower(name: str, time_limit: float = TIME_LIMIT) -> sp.FollowerPlanner:
    factory_probe = sp.make_follower(name)
    if factory_probe.capabilities.anytime:
        return sp.make_follower(name, iterations=ITERATIONS, time_limit=time_limit, seed=0)
    return factory_probe


def _map() -> tuple[sp.GridMap, tuple[float, float], tuple[float, float]]:
    """36x48 cells at 0.5 m: smooth costs 1..4, two walls with gaps, ends at cell centres."""
    h, w = 36, 48
    i, j = np.mgrid[0:h, 0:w]
    cost = 1.0 + 1.5 * (1 + np.sin(i / 5.0) * np.cos(j / 7.0))
    trav = np.ones((h, w), dtype=bool)
    trav[0:26, 15] = False
    trav[10:36, 31] = False
    m = sp.GridMap(cost, trav, resolution=0.5, origin=(-3.0, 2.0))
    return m, m.cell_center(3, 3), m.cell_center(32, 44)


def _walled_off() -> tuple[sp.GridMap, tuple[float, float], tuple[float, float]]:
    m, start, goal = _map()
    trav = m.traversable.copy()
    trav[27:36, 38] = False  # a box around the goal corner
    trav[27, 38:48] = False
    return m.replace(traversable=trav), start, goal


def test_the_built_in_followers_are_registered():
    assert {"grid_astar", "ompl_prmstar", "ompl_rrtstar"} <= set(sp.list_followers())


@pytest.mark.parametrize("name", sp.list_followers())
def test_finds_a_valid_path_whose_cost_is_path_cost(name: str):
    m, start, goal = _map()
    r = _follower(name).plan(m, start, goal)
    assert r.status is sp.PlanStatus.FOUND and r.found
    assert isinstance(r.info, Mapping)
    assert r.path.ndim == 2 and r.path.shape[1] == 2 and r.path.shape[0] >= 2
    assert np.allclose(r.path[0], start) and np.allclose(r.path[-1], goal)
    assert math.isfinite(r.cost) and r.cost > 0
    assert r.cost == pytest.approx(grid_line_integral(m, r.path), rel=1e-12)
    # Every vertex is on a traversable cell (a finite cost already implies every piece is).
    cells = m.world_to_cells(r.path)
    assert m.traversable[cells[:, 0], cells[:, 1]].all()
    # No follower beats the straight-line bound.
    assert r.cost >= m.c_min * math.dist(start, goal) * (1 - 1e-12)
    assert r.planning_time >= 0.0


@pytest.mark.parametrize("name", sp.list_followers())
def test_walled_off_goal_is_not_found_within_the_budget(name: str):
    m, start, goal = _walled_off()
    r = _follower(name).plan(m, start, goal)
    assert r.status is sp.PlanStatus.NOT_FOUND and not r.found
    assert r.cost == math.inf
    assert r.path.shape == (0, 2)
    assert isinstance(r.info.get("reason"), str) and r.info["reason"]


@pytest.mark.parametrize("name", sp.list_followers())
def test_blocked_or_outside_ends_raise_planning_error(name: str):
    m, start, goal = _map()
    f = _follower(name)
    with pytest.raises(sp.PlanningError):
        f.plan(m, start, (1e6, 0.0))
    with pytest.raises(sp.PlanningError):
        f.plan(m, m.cell_center(5, 15), goal)


@pytest.mark.parametrize("name", sp.list_followers())
def test_seeded_followers_repeat_themselves(name: str):
    # A seed repeats a result when the iteration budget is what stops the planner: the
    # time cap is made generous here, as under load 2 s can bind before 3000 iterations.
    m, start, goal = _map()
    a = _follower(name, time_limit=120.0).plan(m, start, goal)
    b = _follower(name, time_limit=120.0).plan(m, start, goal)
    assert np.array_equal(a.path, b.path) and a.cost == b.cost
