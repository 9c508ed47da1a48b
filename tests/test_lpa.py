"""LPA* (planners/_lpa.py) against fresh searches: on every map of a changing stream it
must return the exact optimum (the fresh A*'s cost to the bit, scipy's Dijkstra's within
rounding) along a valid path whose own float cost is that optimum."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from scoutplan.planners import _grid_search as gs
from scoutplan.planners import _lpa

SETTINGS = settings(max_examples=80, deadline=None, derandomize=True)
R = 0.5


def _scipy_cost(cost, s, g, corner_cutting):
    """Start-to-goal optimum by scipy's Dijkstra on the explicit 8-connected graph."""
    h, w = cost.shape
    rows, cols, vals = [], [], []
    for i in range(h):
        for j in range(w):
            for di in (-1, 0, 1):
                for dj in (-1, 0, 1):
                    ni, nj = i + di, j + dj
                    if (di, dj) == (0, 0) or not (0 <= ni < h and 0 <= nj < w):
                        continue
                    a, b = cost[i, j], cost[ni, nj]
                    if not (np.isfinite(a) and np.isfinite(b)):
                        continue
                    if di and dj and not corner_cutting and not (
                            np.isfinite(cost[i, nj]) and np.isfinite(cost[ni, j])):
                        continue
                    d = math.sqrt(2.0) if di and dj else 1.0
                    rows.append(i * w + j)
                    cols.append(ni * w + nj)
                    vals.append(R * d * (a + b) / 2)
    m = coo_matrix((vals, (rows, cols)), shape=(h * w, h * w)).tocsr()
    return dijkstra(m, indices=s[0] * w + s[1])[g[0] * w + g[1]]


def _path_cost(cost, cells, corner_cutting):
    """The path's cost, summed from the start as the searches do; inf if a step is not
    an allowed move."""
    total = 0.0
    for (i, j), (ni, nj) in zip(cells[:-1], cells[1:], strict=True):
        di, dj = ni - i, nj - j
        assert max(abs(di), abs(dj)) == 1
        if di and dj and not corner_cutting and not (
                np.isfinite(cost[i, nj]) and np.isfinite(cost[ni, j])):
            return np.inf
        step = (0.5 * R * math.sqrt(2.0) if di and dj else 0.5 * R) * (cost[i, j] + cost[ni, nj])
        total = total + step
    return total


@st.composite
def streams(draw):
    """A lower map, a start and goal, and a stream of maps that each dominate it, each
    differing from the last on a few cells (rises, falls, blocks and unblocks)."""
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    h, w = draw(st.integers(1, 14)), draw(st.integers(1, 14))
    levels = np.array([1.0, 1.5, 2.0, 3.0, 4.0])
    lower = rng.choice(levels[:3], (h, w))
    blocked = draw(st.sampled_from([0.0, 0.15, 0.35]))
    lower[rng.random((h, w)) < blocked / 3] = np.inf  # blocked already on the lower map
    s = (int(rng.integers(0, h)), int(rng.integers(0, w)))
    g = (int(rng.integers(0, h)), int(rng.integers(0, w)))
    lower[s] = lower[g] = 1.0

    def above(base, mask):
        out = base.copy()
        k = int(mask.sum())
        up = np.maximum(base[mask], rng.choice(levels, k))
        out[mask] = np.where(rng.random(k) < blocked, np.inf, up)
        return out

    maps = [above(lower, rng.random((h, w)) < 0.5)]
    for _ in range(draw(st.integers(1, 12))):
        mask = rng.random((h, w)) < draw(st.sampled_from([0.02, 0.1, 0.4]))
        nxt = maps[-1].copy()
        # Cells may also fall back to the lower map's cost (a reveal cheaper than c_max).
        fall = mask & (rng.random((h, w)) < 0.5)
        nxt[fall] = lower[fall]
        nxt = np.where(mask & ~fall, above(lower, mask & ~fall), nxt)
        maps.append(nxt)
    for m in maps:  # start and goal stay traversable, as the follower requires
        m[s], m[g] = min(m[s], 4.0), min(m[g], 4.0)
    # The heuristic of each query: exact on the lower map, or zero (Dijkstra); switching
    # between them exercises lpa_rekey.
    heuristics = [draw(st.sampled_from(["field", "zero"])) for _ in maps]
    return lower, s, g, maps, heuristics, draw(st.booleans())


@SETTINGS
@given(streams())
def test_lpa_answers_each_map_of_a_stream_as_a_fresh_search(case):
    lower, s, g, maps, heuristics, cc = case
    h, w = lower.shape
    fields = {"field": gs.padded_cost_to_go(lower, g[0], g[1], cc, R),
              "zero": np.zeros((h + 2) * (w + 2))}  # zero: Dijkstra, consistent anywhere
    field = fields[heuristics[0]]
    state = _lpa.new_lpa_state(h, w)
    _lpa.lpa_reset(state, maps[0], s[0], s[1], g[0], g[1], field)
    prev = maps[0]
    for k, cost in enumerate(maps):
        if k:  # the changed cells, plus a few unchanged ones (the lineage may over-report)
            if fields[heuristics[k]] is not field:
                field = fields[heuristics[k]]
                _lpa.lpa_rekey(state, field)
            diff = np.flatnonzero((cost != prev).reshape(-1))
            extra = np.arange(0, h * w, 3)
            _lpa.lpa_change(state, cost, np.concatenate((diff, extra, diff)), field, cc, R)
        prev = cost
        total, cells, _, ok = _lpa.lpa_search(state, field, w, cc, R)
        assert ok
        fresh, fresh_cells, _ = gs.astar(cost, s[0], s[1], g[0], g[1], cc, R, 0.0, field,
                                         gs.new_workspace(h, w))
        assert total == fresh or (np.isinf(total) and np.isinf(fresh))  # the same bits
        ref = _scipy_cost(cost, s, g, cc)
        if np.isinf(ref):
            assert np.isinf(total) and cells.shape == (0, 2)
            continue
        assert math.isclose(total, ref, rel_tol=1e-12)
        assert tuple(cells[0]) == s and tuple(cells[-1]) == g
        assert np.isfinite(cost[cells[:, 0], cells[:, 1]]).all()
        assert _path_cost(cost, cells, cc) == total


def test_lpa_repairs_instead_of_searching_again():
    """A change far behind the start's side of the path re-expands few cells: the
    point of the structure (a test that a repair is not a hidden full search)."""
    h, w = 60, 60
    cost = np.full((h, w), 2.0)
    field = gs.padded_cost_to_go(cost, h - 1, w - 1, False, R)
    state = _lpa.new_lpa_state(h, w)
    _lpa.lpa_reset(state, cost, 0, 0, h - 1, w - 1, field)
    first = _lpa.lpa_search(state, field, w, False, R)[2]
    cost2 = cost.copy()
    cost2[0, w - 1] = 3.0  # a corner far off the diagonal path
    _lpa.lpa_change(state, cost2, np.array([w - 1]), field, False, R)
    total, _, again, ok = _lpa.lpa_search(state, field, w, False, R)
    assert ok and again < first / 10
    fresh = gs.astar(cost2, 0, 0, h - 1, w - 1, False, R, 0.0, field, gs.new_workspace(h, w))[0]
    assert total == fresh


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 2**31 - 1), st.integers(3, 20), st.integers(3, 20), st.booleans())
def test_an_incremental_follower_answers_a_scout_stream_as_a_fresh_one(seed, h, w, cc):
    """GridAStar(incremental=True) on the scout's streams (c_max maps hinted per
    segment with the window at c_min, then c_min maps, feasible maps in between): every
    answer is optimal (the fresh A*'s cost and scipy's) and a valid path."""
    import scoutplan as sp
    from scoutplan.core.knowledge import PartialMap
    from scoutplan.planners.grid_astar import GridAStar

    rng = np.random.default_rng(seed)
    cost = np.round(rng.uniform(1.0, 4.0, (h, w)), 1)
    trav = rng.random((h, w)) > rng.choice([0.0, 0.15, 0.3])
    trav[0, 0] = trav[h - 1, w - 1] = True
    truth = sp.GridMap(cost, trav, resolution=R)
    start, goal = truth.cell_center(0, 0), truth.cell_center(h - 1, w - 1)
    pm = PartialMap(truth)
    inc = GridAStar(corner_cutting=cc, incremental=True)
    c_min, c_max = 1.0, 4.0
    for step in range(int(rng.integers(2, 12))):
        i0, j0 = int(rng.integers(0, h)), int(rng.integers(0, w))
        i1, j1 = min(i0 + int(rng.integers(1, 6)), h), min(j0 + int(rng.integers(1, 6)), w)
        window = (i0, i1, j0, j1)
        c = c_max if step < 6 else c_min
        hint = pm.optimistic_bound(c, window, c_min) if c == c_max else pm.optimistic(c_min)
        inc.hint_lower_bound(hint, goal)
        for _ in range(int(rng.integers(1, 4))):  # frames inside the window
            a, b = int(rng.integers(i0, i1)), int(rng.integers(j0, j1))
            pm.reveal(a, min(a + 2, i1), b, min(b + 2, j1))
            for grid in (pm.optimistic(c), pm.feasible()):
                if not (grid.traversable[0, 0] and grid.traversable[h - 1, w - 1]):
                    continue
                got = inc.plan(grid, start, goal)
                fresh = GridAStar(corner_cutting=cc, incremental=False).plan(grid, start, goal)
                assert got.status == fresh.status
                if not got.found:
                    continue
                assert math.isclose(got.cost, fresh.cost, rel_tol=1e-12)
                assert math.isclose(got.cost, _scipy_cost(grid.cost, (0, 0), (h - 1, w - 1), cc),
                                    rel_tol=1e-12)
                cells = grid.world_to_cells(got.path)
                assert np.isfinite(_path_cost(grid.cost, cells, cc))


def test_incremental_option_is_checked_and_off_by_default():
    import pytest

    from scoutplan.errors import PlanningError
    from scoutplan.planners.grid_astar import GridAStar

    with pytest.raises(PlanningError, match="incremental"):
        GridAStar(incremental="yes")
    assert GridAStar().options.incremental is False
    assert repr(GridAStar(incremental=True)) == (
        "GridAStar(corner_cutting=False, incremental=True)")
