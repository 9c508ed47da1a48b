"""PartialMap's incremental views and their lineages: every view equals the whole-map
construction, and two related views differ only on the cells their lineages name, so
the follower's shortcuts (compare only those cells) answer as a whole-map scan would."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.core.knowledge import PartialMap
from scoutplan.maps.grid import differing_cells
from scoutplan.planners import _grid_search as gs
from scoutplan.planners.grid_astar import GridAStar, _dominates


@st.composite
def reveal_sequences(draw):
    """A true map and a sequence of windows to reveal, with the c_min/c_max bounds."""
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    h, w = draw(st.integers(2, 20)), draw(st.integers(2, 20))
    cost = np.round(rng.uniform(1.0, 4.0, (h, w)))
    trav = rng.random((h, w)) > draw(st.sampled_from([0.0, 0.3]))
    windows = []
    for _ in range(draw(st.integers(1, 8))):
        i0, j0 = int(rng.integers(0, h)), int(rng.integers(0, w))
        windows.append((i0, int(rng.integers(i0, h + 1)), j0, int(rng.integers(j0, w + 1))))
    return sp.GridMap(cost, trav, resolution=0.5), windows


def _reference(truth: sp.GridMap, explored: np.ndarray, c: float):
    cost = np.where(explored, truth.cost, c)
    return cost, np.isfinite(cost)


@settings(max_examples=80, deadline=None)
@given(reveal_sequences())
def test_views_equal_the_whole_map_construction(case):
    truth, windows = case
    pm = PartialMap(truth)
    for win in windows:
        pm.reveal(*win)
        for c in (1.0, 4.0, np.inf):
            got = pm.feasible() if c == np.inf else pm.optimistic(c)
            cost, trav = _reference(truth, pm.explored, c)
            assert np.array_equal(got.cost, cost)
            assert np.array_equal(got.traversable, trav)
            assert not got.cost.flags.writeable


@settings(max_examples=80, deadline=None)
@given(reveal_sequences())
def test_related_views_differ_only_where_the_lineage_says(case):
    truth, windows = case
    pm = PartialMap(truth)
    seen = []
    for k, win in enumerate(windows):
        seen.append(pm.optimistic(4.0))
        seen.append(pm.optimistic_bound(4.0, win, 1.0))
        seen.append(pm.feasible())
        pm.reveal(*win)
        seen.append(pm.optimistic(4.0))
        if k % 2:
            seen.append(pm.optimistic(1.0))
    for a in seen:
        for b in seen:
            cells = differing_cells(a.lineage, b.lineage)
            if cells is None:
                continue
            outside = np.ones(a.cost.size, bool)
            outside[cells] = False
            assert np.array_equal(a.cost.reshape(-1)[outside], b.cost.reshape(-1)[outside])
            # The follower's shortcuts answer as the whole-map scans do.
            assert _dominates(a, (b.cost, b.lineage)) == gs.dominates(a.cost, b.cost)
            f = GridAStar()
            want = gs.decreased_cells(b.cost, a.cost, int(f._MAX_CHANGED * a.cost.size))
            got = f._decrease_only((b.cost, b.lineage), a)
            if want.shape[1] != 2:
                assert got is None
            else:
                assert got is not None and np.array_equal(got, want)


def test_a_view_is_reused_until_something_is_revealed():
    truth = sp.GridMap(np.ones((4, 4)), resolution=1.0)
    pm = PartialMap(truth)
    a = pm.optimistic(2.0)
    assert pm.optimistic(2.0) is a
    pm.reveal(0, 2, 0, 2)
    b = pm.optimistic(2.0)
    assert b is not a and a.cost[0, 0] == 2.0 and b.cost[0, 0] == 1.0
    pm.reveal(0, 2, 0, 2)  # nothing new
    assert pm.optimistic(2.0) is b


def test_mostly_open_equals_the_mean():
    rng = np.random.default_rng(3)
    for _ in range(300):
        n = int(rng.integers(1, 40000))
        a = np.where(rng.random(n) < rng.random(), 1.0, np.inf)
        for frac in (0.6, float(rng.random()), float(np.isfinite(a).mean())):
            assert gs.mostly_open(a, frac) == (np.isfinite(a).mean() > frac)


def test_free_coverage_counts_traversable_cells_only():
    trav = np.ones((4, 5), dtype=bool)
    trav[:, 0] = False  # 4 blocked cells, 16 free
    partial = PartialMap(sp.GridMap(np.ones((4, 5)), trav, resolution=1.0))
    assert partial.free_coverage == 0.0
    partial.reveal(0, 4, 0, 2)  # 8 cells: 4 blocked, 4 free
    assert partial.coverage == pytest.approx(8 / 20)
    assert partial.free_coverage == pytest.approx(4 / 16)
    partial.reveal(0, 4, 0, 5)
    assert partial.free_coverage == 1.0


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(1, 12), st.integers(1, 12),
       st.lists(st.tuples(*[st.integers(-15, 15)] * 4), min_size=1, max_size=6))
def test_reveal_kernel_equals_the_numpy_reveal(seed, h, w, windows):
    """The compiled reveal marks and returns the cells argwhere over the window's slice
    gives (row-major, slice rules for any bounds), and logs them as flat indices."""
    rng = np.random.default_rng(seed)
    truth = sp.GridMap(np.ones((h, w)), rng.random((h, w)) > 0.2, resolution=0.5)
    pm = PartialMap(truth)
    pm.explored[:] = rng.random((h, w)) < 0.3
    mask = pm.explored.copy()
    before = int(mask.sum())
    for i0, i1, j0, j1 in windows:
        rows, cols = range(h)[slice(i0, i1)], range(w)[slice(j0, j1)]
        win = mask[i0:i1, j0:j1]
        want = np.argwhere(~win) + (rows.start, cols.start)
        win[...] = True
        v = pm.log.version
        got = pm.reveal(i0, i1, j0, j1)
        assert got.dtype == np.int64 and got.shape == want.shape
        assert np.array_equal(got, want)
        assert np.array_equal(pm.explored, mask)
        if want.size:
            assert np.array_equal(pm.log.between(v, v + 1), want[:, 0] * w + want[:, 1])
        else:
            assert pm.log.version == v
    assert pm.n_explored == int(mask.sum()) - before
