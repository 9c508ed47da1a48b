"""Grid A*'s reuse between calls (lower-bound heuristic fields, the start-rooted tree
repaired after decreases) must never change an answer: every query equals a fresh
search, and the fresh search equals scikit-image's MCP_Geometric."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from skimage.graph import MCP_Geometric

import scoutplan as sp


def _mcp_cost(cost: np.ndarray, start, goal, resolution: float) -> float:
    c = np.where(np.isfinite(cost), cost, -1.0)  # negative = impassable for skimage
    mcp = MCP_Geometric(c, fully_connected=True)
    cum, _ = mcp.find_costs([start], [goal])
    return float(cum[goal]) * resolution


def _fresh(grid, start, goal, corner_cutting):
    return sp.make_follower("grid_astar", corner_cutting=corner_cutting).plan(grid, start, goal)


@st.composite
def scouting_sequences(draw):
    """A true map and a growing explored set, as the scout produces them."""
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    h, w = draw(st.integers(4, 24)), draw(st.integers(4, 24))
    cost = rng.uniform(1.0, draw(st.sampled_from([1.0, 2.0, 8.0])), (h, w))
    trav = rng.random((h, w)) > draw(st.sampled_from([0.0, 0.2, 0.4]))
    trav[0, 0] = trav[-1, -1] = True
    order = rng.permutation(h * w)
    steps = draw(st.integers(2, 8))
    return cost, trav, order, steps, draw(st.booleans())


@settings(max_examples=60, deadline=None)
@given(scouting_sequences())
def test_reused_answers_equal_fresh_search(seq):
    cost, trav, order, steps, corner_cutting = seq
    h, w = cost.shape
    truth = sp.GridMap(cost, trav, resolution=0.5)
    start = truth.cell_center(0, 0)
    goal = truth.cell_center(h - 1, w - 1)
    follower = sp.make_follower("grid_astar", corner_cutting=corner_cutting)
    explored = np.zeros((h, w), bool)
    explored.reshape(-1)[[0, h * w - 1]] = True
    c_min, c_max = float(cost[trav].min()), float(cost[trav].max())
    for chunk in np.array_split(order, steps):
        explored.reshape(-1)[chunk] = True
        opt_trav = ~explored | trav
        for c in (c_max, c_min):
            opt = truth.replace(np.where(explored, cost, c), opt_trav)
            follower.hint_lower_bound(truth.replace(np.where(explored, cost, c_min), opt_trav),
                                      goal)
            got = follower.plan(opt, start, goal)
            ref = _fresh(opt, start, goal, corner_cutting)
            assert got.status == ref.status
            assert got.cost == pytest.approx(ref.cost, rel=1e-12)
        feas = truth.replace(cost, explored & trav)
        got = follower.plan(feas, start, goal)
        ref = _fresh(feas, start, goal, corner_cutting)
        assert got.status == ref.status
        if ref.found:
            assert got.cost == pytest.approx(ref.cost, rel=1e-12)
            if corner_cutting:
                fc = np.where(explored & trav, cost, np.inf)
                mcp = _mcp_cost(fc, (0, 0), (h - 1, w - 1), 0.5)
                assert got.cost == pytest.approx(mcp, rel=1e-9)


def test_wrong_hint_costs_time_not_optimality():
    rng = np.random.default_rng(1)
    cost = rng.uniform(1, 5, (30, 40))
    m = sp.GridMap(cost, resolution=1.0)
    f = sp.make_follower("grid_astar")
    # A "lower bound" that is higher than the query map in places: must be ignored.
    f.hint_lower_bound(m.replace(cost * 2.0), (0.5, 0.5))
    got = f.plan(m, (39.5, 29.5), (0.5, 0.5))
    assert got.info["heuristic"] == "octile"
    assert got.cost == pytest.approx(_fresh(m, (39.5, 29.5), (0.5, 0.5), False).cost, rel=1e-12)


def test_feasible_stream_is_repaired_and_exact():
    """Growing explored sets (decrease-only maps) are answered by repairing one tree."""
    rng = np.random.default_rng(2)
    h, w = 60, 80
    cost = rng.uniform(1, 4, (h, w))
    trav = rng.random((h, w)) > 0.25
    trav[0, 0] = trav[-1, -1] = True
    truth = sp.GridMap(cost, trav, resolution=0.5)
    s, g = truth.cell_center(0, 0), truth.cell_center(h - 1, w - 1)
    f = sp.make_follower("grid_astar")
    explored = np.zeros((h, w), bool)
    searches = []
    for k in range(1, 31):
        explored[:, : k * w // 30] = True  # the scout sweeps left to right
        explored[-1, -1] = True
        m = truth.replace(cost, explored & trav)
        got = f.plan(m, s, g)
        ref = _fresh(m, s, g, False)
        searches.append(got.info["search"])
        assert got.status == ref.status
        assert got.cost == pytest.approx(ref.cost, rel=1e-12)
        if got.found:
            assert got.cost == pytest.approx(sp.path_cost(m, got.path), rel=1e-12)
    assert searches.count("repair") >= 20, searches


def test_workspace_reuse_across_shapes_and_unreachable_goals():
    """One instance, many maps: transposed shapes with the same padded size, blocked
    goals, then the first map again; every answer equals a fresh instance's."""
    rng = np.random.default_rng(3)
    f = sp.make_follower("grid_astar")
    maps = []
    for shape in [(10, 20), (20, 10), (10, 20), (7, 7)]:
        trav = rng.random(shape) > 0.3
        trav[0, 0] = trav[-1, -1] = True
        maps.append(sp.GridMap(rng.uniform(1, 4, shape), trav, resolution=0.5))
    walled = np.ones((10, 20), bool)
    walled[:, 10] = False
    maps.append(sp.GridMap(np.ones((10, 20)), walled, resolution=0.5))
    for m in maps + maps[::-1]:
        s, g = m.cell_center(0, 0), m.cell_center(m.shape[0] - 1, m.shape[1] - 1)
        got = f.plan(m, s, g)
        ref = _fresh(m, s, g, False)
        assert got.status == ref.status
        assert got.cost == ref.cost
        assert np.array_equal(got.path, ref.path)
