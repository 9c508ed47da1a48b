"""The per-update shortcuts of issue 13 against fresh whole-map computations: each
incremental structure must give the same bits as the computation it replaces."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from streams import reveal_episodes

import scoutplan as sp
from scoutplan.core.knowledge import PartialMap
from scoutplan.core.verdict import FollowerSide
from scoutplan.maps.grid import GridMap, path_cost
from scoutplan.planners import _grid_search as gs
from scoutplan.planners.grid_astar import GridAStar
from scoutplan.scout.gains import GainContext, make_gain, summed_area, unexplored_table

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True)


def _cumsum_table(weight: np.ndarray) -> np.ndarray:
    """The summed-area table as it was built before: two numpy cumsums."""
    s = np.zeros((weight.shape[0] + 1, weight.shape[1] + 1))
    np.cumsum(weight, axis=0, out=s[1:, 1:])
    np.cumsum(s[1:, 1:], axis=1, out=s[1:, 1:])
    return s


@SETTINGS
@given(st.integers(0, 2**31 - 1), st.integers(1, 40), st.integers(1, 40))
def test_summed_area_has_the_bits_of_the_two_cumsums(seed, h, w):
    rng = np.random.default_rng(seed)
    # Sparse tenths and ones (the path-aware weights) and dense uniform weights.
    sparse = np.where(rng.random((h, w)) < 0.2, rng.choice([0.1, 1.0], (h, w)), 0.0)
    dense = rng.random((h, w))
    for weight in (sparse, dense):
        assert np.array_equal(summed_area(weight), _cumsum_table(weight))
    explored = rng.random((h, w)) < rng.random()
    expected = _cumsum_table((~explored).astype(np.float64))
    assert np.array_equal(unexplored_table(explored), expected)
    # Into a used buffer (the planner keeps one between steps): the same table, there.
    used = np.full((h + 1, w + 1), np.nan)
    assert unexplored_table(explored, used) is used
    assert np.array_equal(used, expected)
    # A buffer of another shape is not written: a new table comes back.
    other = np.full((h + 2, w + 1), np.nan)
    assert np.array_equal(unexplored_table(explored, other), expected)
    assert np.isnan(other).all()
    used = np.full((h + 1, w + 1), np.nan)
    assert summed_area(dense, out=used) is used
    assert np.array_equal(used, _cumsum_table(dense))
    assert np.array_equal(summed_area(dense, out=other), _cumsum_table(dense))
    assert np.isnan(other).all()


@SETTINGS
@given(reveal_episodes())
def test_views_on_reused_arrays_equal_fresh_views_and_held_views_never_change(case):
    truth, windows, hold = case
    pm = PartialMap(truth)
    held = []  # (view, the cost and traversability it had when built)
    for win, keep in zip(windows, hold, strict=True):
        pm.reveal(*win)
        for c in (1.0, 4.0, np.inf):
            view = pm.feasible() if c == np.inf else pm.optimistic(c)
            cost = np.where(pm.explored, truth.cost, c)
            assert np.array_equal(view.cost, cost)
            assert np.array_equal(view.traversable, np.isfinite(cost))
            assert not view.cost.flags.writeable and not view.traversable.flags.writeable
            if keep:
                held.append((view, cost, np.isfinite(cost)))
        for view, cost, trav in held:  # a view someone holds is never written again
            assert np.array_equal(view.cost, cost)
            assert np.array_equal(view.traversable, trav)
    assert sum(pm._unreferenced(e) for e in pm._pool) <= PartialMap._MAX_SPARE + 1


@SETTINGS
@given(reveal_episodes())
def test_path_aware_scores_equal_the_dense_weight_table(case):
    truth, windows, _ = case
    pm = PartialMap(truth)
    gain = make_gain("path_aware")  # one instance: its zero maps are reused
    h, w = truth.shape
    f = GridAStar()
    held = []  # (scorer, windows, its scores): a kept scorer's table is never rewritten
    last_table = None
    for k, win in enumerate(windows):
        pm.reveal(*win)
        res = f.plan(pm.optimistic(4.0), truth.cell_center(0, 0), truth.cell_center(h - 1, w - 1))
        if not res.found:
            continue
        cells = f.support_cells(truth, res.path)
        ctx = GainContext(pm, cells, truth.cell_center(h - 1, w - 1), res.path)
        score = gain.prepare(ctx)
        if last_table is not None:  # the last scorer was dropped: its table is reused
            assert gain._table is last_table
        wins = np.array([[0, h, 0, w], list(win), [h // 2, h, 0, w // 2]])
        want = _cumsum_table(gain.weight(ctx))
        i0, i1, j0, j1 = wins.T
        expect = want[i1, j1] - want[i0, j1] - want[i1, j0] + want[i0, j0]
        assert np.array_equal(score(wins), expect)
        if k % 2:
            held.append((score, wins, expect))
            last_table = None
        else:
            last_table = gain._table
        del score
        for kept, kept_wins, kept_scores in held:
            assert np.array_equal(kept(kept_wins), kept_scores)


@SETTINGS
@given(reveal_episodes())
def test_a_follower_reusing_its_padded_map_answers_as_one_that_copies_it(case):
    truth, windows, _ = case
    h, w = truth.shape
    start, goal = truth.cell_center(0, 0), truth.cell_center(h - 1, w - 1)
    for c in (4.0, 1.0, np.inf):
        pm = PartialMap(truth)
        kept, copying = GridAStar(), GridAStar()
        copying._refresh_padded = lambda grid: True  # always the whole-map copy
        for win in windows:
            pm.reveal(*win)
            grid = pm.feasible() if c == np.inf else pm.optimistic(c)
            if not (grid.traversable[0, 0] and grid.traversable[h - 1, w - 1]):
                continue
            a, b = kept.plan(grid, start, goal), copying.plan(grid, start, goal)
            assert a.status == b.status and a.cost == b.cost
            assert np.array_equal(a.path, b.path)
            assert a.cost == GridAStar().plan(grid, start, goal).cost


@SETTINGS
@given(reveal_episodes())
def test_the_kept_open_count_decides_as_the_whole_map_scan(case):
    truth, windows, _ = case
    pm = PartialMap(truth)
    f = GridAStar()
    for win in windows:
        pm.reveal(*win)
        for grid in (pm.optimistic(4.0), pm.optimistic(4.0), pm.feasible(),
                     pm.optimistic_bound(4.0, win, 1.0), pm.optimistic(1.0)):
            for frac in (f._MAX_TREE_OPEN, float(np.isfinite(grid.cost).mean())):
                f._MAX_TREE_OPEN = frac
                assert f._mostly_open(grid) == gs.mostly_open(grid.cost, frac)
            f._MAX_TREE_OPEN = GridAStar._MAX_TREE_OPEN


class _WalkingAStar(GridAStar):
    """Grid A* that walks its tree and integrates the path at every answer."""

    def _tree_answer(self, grid, dist, parent, start_cell, goal_cell):
        self._last_tree_path = None
        return super()._tree_answer(grid, dist, parent, start_cell, goal_cell)


@SETTINGS
@given(reveal_episodes())
def test_a_reused_tree_path_and_its_cost_are_those_walked_and_integrated_anew(case):
    truth, windows, _ = case
    h, w = truth.shape
    start, goal = truth.cell_center(0, 0), truth.cell_center(h - 1, w - 1)
    pm = PartialMap(truth)
    pm.reveal(0, 1, 0, 1)
    pm.reveal(h - 1, h, w - 1, w)
    reusing, walking = GridAStar(), _WalkingAStar()
    for win in windows + [(0, h, 0, w)]:
        pm.reveal(*win)
        grid = pm.feasible()
        a, b = reusing.plan(grid, start, goal), walking.plan(grid, start, goal)
        assert a.status == b.status and a.cost == b.cost
        assert np.array_equal(a.path, b.path)
        if a.found:
            assert a.cost == path_cost(grid, a.path)


def test_a_reveal_away_from_the_feasible_path_reuses_it():
    """A repair that leaves the path alone answers with the same path array and cost;
    one that lowers the distance of a path cell walks and integrates again."""
    cost = np.ones((30, 12))  # tall: each reveal changes few of the cells (a stream)
    cost[0, 1:11] = 3.0  # the top row is dear between the two corners
    truth = GridMap(cost, np.ones((30, 12), bool), resolution=0.5)
    pm = PartialMap(truth)
    start, goal = truth.cell_center(0, 0), truth.cell_center(0, 11)
    f = GridAStar()
    pm.reveal(0, 1, 0, 12)  # the top row only
    first = f.plan(pm.feasible(), start, goal)
    pm.reveal(0, 2, 0, 12)  # the second row: a cheaper path through it, a tree
    second = f.plan(pm.feasible(), start, goal)
    pm.reveal(3, 5, 0, 12)  # below: the tree grows there, the path stays
    third = f.plan(pm.feasible(), start, goal)
    assert [r.info["search"] for r in (first, second, third)] == ["astar", "flood", "repair"]
    assert first.cost == 9 * 0.5 * 3 + 2 * 0.5 * (1 + 3) / 2  # 9 dear steps, 2 half-dear
    assert second.cost < first.cost and not np.shares_memory(second.path, first.path)
    assert third.cost == second.cost and np.shares_memory(third.path, second.path)
    pm.reveal(2, 3, 0, 12)  # joins the rows below: improves cells, not the path's
    fourth = f.plan(pm.feasible(), start, goal)
    assert fourth.cost == second.cost and np.array_equal(fourth.path, second.path)


def test_the_held_paths_remembered_cost_is_the_integral_of_now(monkeypatch):
    """Whenever the follower side decides a held path's witness test on a remembered
    cost, integrating the path on the optimistic map of that frame gives the same bits
    (whole episodes of path-aware scouting, where many frames hold a path)."""
    used = []
    undercuts = FollowerSide._undercuts

    def checked(self, grid, path, cells):
        memo = self._cost_memo
        if memo is not None and memo[0] is path and memo[1] == self.c:
            assert memo[2] == path_cost(grid, path)
            used.append(True)
        return undercuts(self, grid, path, cells)

    monkeypatch.setattr(FollowerSide, "_undercuts", checked)
    for seed in range(3):
        scene = sp.load_scene(f"mars:{seed}?size=160x120")
        r = sp.scout(scene, method="path_aware", seed=seed)
        assert r.status.name == "OPTIMAL" and r.timings["held_paths"] > 0
    assert used  # the memory was used (seed 0 alone uses it)
