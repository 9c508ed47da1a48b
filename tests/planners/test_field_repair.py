"""The repaired cost-to-go field must be a fresh flood's field of the new map, bit for bit
(grid A* reads it as its heuristic, so any difference could change an episode), for
rises (the scout's c_min hints), falls and blocked cells alike, with and without
corner cutting; and a repair that would touch too many cells must say so."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scoutplan.planners import _field_repair as fr
from scoutplan.planners import _grid_search as gs
from scoutplan.planners.grid_astar import GridAStar
from tests.planners.test_grid_kernels import cost_maps


def random_partial_map(seed: int, h: int, w: int):
    """A partially known random map (costs 1-4, 15 % blocked, free opposite corners),
    nothing explored yet, and the corner cells' centres as start and goal."""
    from scoutplan.core.knowledge import PartialMap
    from scoutplan.maps.grid import GridMap

    rng = np.random.default_rng(seed)
    truth_cost = rng.uniform(1.0, 4.0, (h, w))
    truth_cost[rng.random((h, w)) < 0.15] = np.inf
    truth_cost[0, 0] = truth_cost[h - 1, w - 1] = 1.0
    truth = GridMap(truth_cost, traversable=np.isfinite(truth_cost), resolution=0.5)
    return PartialMap(truth), truth.cell_center(0, 0), truth.cell_center(h - 1, w - 1)


def _padded_cells(cells: np.ndarray, w: int) -> np.ndarray:
    i, j = np.divmod(cells, w)
    return ((i + 1) * (w + 2) + j + 1).astype(np.int64)


def _change(rng, cost, gi, gj, kind, fraction):
    """A new map: a random ``fraction`` of the cells rise ("rise", some to blocked), or
    take any new cost ("any": rises, falls, cells blocked and unblocked)."""
    new = cost.copy()
    picked = rng.random(cost.shape) < fraction
    lo, hi = 1.0, float(np.nanmax(np.where(np.isfinite(cost), cost, np.nan), initial=1.0))
    if kind == "rise":
        finite = np.isfinite(new)
        new[picked & finite] *= rng.uniform(1.0, 3.0, (picked & finite).sum())
    else:
        new[picked] = rng.uniform(lo, max(hi, lo) + 1.0, picked.sum())
    new[picked & (rng.random(cost.shape) < 0.25)] = np.inf
    new[gi, gj] = cost[gi, gj]
    return new


@settings(max_examples=200, deadline=None)
@given(cost_maps(), st.sampled_from(["rise", "any"]), st.sampled_from([0.01, 0.1, 0.5]),
       st.integers(0, 2**31 - 1))
def test_repaired_field_equals_a_fresh_flood_bit_for_bit(case, kind, fraction, seed):
    cost, gi, gj, cc, r = case
    h, w = cost.shape
    d, tree = fr.flood_with_tree(cost, gi, gj, cc, r)
    if d.size == 0:
        return  # a cost range beyond the bucket queue: no tree, never repaired
    assert np.array_equal(d, gs.padded_cost_to_go(cost, gi, gj, cc, r))
    new = _change(np.random.default_rng(seed), cost, gi, gj, kind, fraction)
    changed = _padded_cells(np.flatnonzero(new != cost), w)
    goal = (gi + 1) * (w + 2) + gj + 1
    old = d.copy()
    repaired = fr.repair_field(new, d, tree, changed, goal, cc, r, d.size)
    assert np.array_equal(d, old)  # the old field is left as it was
    want = gs.padded_cost_to_go(new, gi, gj, cc, r)
    if repaired.size == 0:  # only when the new cost range does not suit the bucket queue
        assert fr.flood_with_tree(new, gi, gj, cc, r)[0].size == 0
        return
    assert np.array_equal(repaired, want)
    d = repaired
    # The tree stays a shortest-path tree of the new field, so a later repair may
    # start from it: every reached cell but the goal is reached through its parent.
    W = w + 2
    off = gs._DI * W + gs._DJ
    pc = np.pad(new, 1, constant_values=np.inf).ravel()
    for y in np.flatnonzero(np.isfinite(d)):
        if y == goal:
            continue
        q = tree[y]
        assert q >= 0
        x = y - off[q]
        step = gs._padded_step(pc, x, y, q, W, cc, 0.5 * r, 0.5 * r * gs.SQRT2)
        assert d[x] + step == d[y]


@settings(max_examples=100, deadline=None)
@given(cost_maps(), st.sampled_from(["rise", "any"]), st.sampled_from([0.01, 0.1, 0.5]),
       st.integers(0, 2**31 - 1))
def test_repairs_in_place_chain_like_fresh_floods(case, kind, fraction, seed):
    """A chain of in-place repairs (the layout kept from one to the next, as grid A*
    keeps it between hints) gives each map's fresh field, leaves the layout as the new
    map's costs and field, and agrees with the copying repair, tree and all."""
    cost, gi, gj, cc, r = case
    h, w = cost.shape
    d, tree, pd = fr.flood_with_state(cost, gi, gj, cc, r, np.empty(0))
    if d.size == 0:
        return  # a cost range beyond the bucket queue
    assert np.array_equal(d, gs.padded_cost_to_go(cost, gi, gj, cc, r))
    goal = (gi + 1) * (w + 2) + gj + 1
    rng = np.random.default_rng(seed)
    for _ in range(3):
        new = _change(rng, cost, gi, gj, kind, fraction)
        changed = _padded_cells(np.flatnonzero(new != cost), w)
        copy_tree = tree.copy()
        copied = fr.repair_field(new, d, copy_tree, changed, goal, cc, r, d.size)
        old = d.copy()
        repaired = fr.repair_field_in(pd, new, tree, changed, goal, cc, r, d.size)
        assert np.array_equal(d, old)  # the old field is left as it was
        if repaired.size == 0:  # only when the new cost range does not suit the queue
            assert copied.size == 0
            return
        assert np.array_equal(repaired, gs.padded_cost_to_go(new, gi, gj, cc, r))
        assert np.array_equal(repaired, copied) and np.array_equal(tree, copy_tree)
        layout, _, _ = gs.interleaved(new)
        assert np.array_equal(pd[0::2], layout[0::2]) and np.array_equal(pd[1::2], repaired)
        cost, d = new, repaired


def test_a_repair_that_would_touch_too_many_cells_gives_up():
    """A rise beside the goal moves the distance of every cell behind it."""
    cost = np.full((30, 40), 2.0)
    d, tree = fr.flood_with_tree(cost, 0, 0, False, 0.5)
    new = cost.copy()
    new[0:3, 0:3] = 3.0
    new[0, 0] = 2.0
    changed = _padded_cells(np.flatnonzero(new != cost), 40)
    goal = 1 * 42 + 1
    assert fr.repair_field(new, d, tree.copy(), changed, goal, False, 0.5, 100).size == 0
    repaired = fr.repair_field(new, d, tree, changed, goal, False, 0.5, d.size)
    assert np.array_equal(repaired, gs.padded_cost_to_go(new, 0, 0, False, 0.5))


@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("max_repair", [1.0, 1e-4])
@pytest.mark.parametrize("background", [True, False])
def test_grid_astar_repairs_the_hint_field_of_a_map_with_a_few_more_cells_revealed(
        corner_cutting, max_repair, background):
    """Hinting a map that differs from the last hinted one on a few cells (named by their
    lineages) repairs the last field, unless the repair would touch more than
    ``_MAX_REPAIR`` of the cells (then it floods); either way the field is the fresh
    flood's, and so are the answers, whether the worker thread computes it from the hint
    on or the query does."""
    partial, start, goal = random_partial_map(7, 60, 80)
    planner = GridAStar(corner_cutting=corner_cutting, background=background)
    planner._MAX_REPAIR = max_repair
    partial.reveal(0, 10, 0, 10)
    planner.hint_lower_bound(partial.optimistic(1.0), goal)
    planner.plan(partial.optimistic(1.0), start, goal)  # computes the first field
    partial.reveal(20, 34, 30, 44)
    hinted = partial.optimistic(1.0)
    planner.hint_lower_bound(hinted, goal)
    res = planner.plan(partial.optimistic(1.0), start, goal)
    field = planner._fields[0][2]
    assert planner.field_repairs == (1 if max_repair == 1.0 else 0)
    gi, gj = hinted.cell_of(*goal)
    assert np.array_equal(field, gs.padded_cost_to_go(hinted.cost, gi, gj, corner_cutting,
                                                      0.5))
    fresh_planner = GridAStar(corner_cutting=corner_cutting)
    fresh_planner.hint_lower_bound(hinted, goal)  # the same field, flooded afresh
    fresh = fresh_planner.plan(partial.optimistic(1.0), start, goal)
    assert res.cost == fresh.cost
    assert np.array_equal(res.path, fresh.path)


def test_the_bucket_flood_keeps_its_queue_when_cells_are_taken_twice():
    """On a map of two costs (like the scout's c_max hints: dear unknown ground, cheap
    cells between) many cells are taken twice from one bucket; the flood (with or
    without a tree) must still run on the bucket queue, not fall back to the three
    times slower heap."""
    cost = np.random.default_rng(0).choice([30.0, 120.0], (300, 320))
    want = gs.padded_cost_to_go(cost, 290, 310, False, 0.5)
    plain = gs._bucket_flood(cost, 290, 310, False, 0.5)
    d, tree = fr.flood_with_tree(cost, 290, 310, False, 0.5)
    assert plain.size and d.size
    assert np.array_equal(plain, want) and np.array_equal(d, want)
