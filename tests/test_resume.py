"""The resumed A* (planners/_resume.py) against a fresh A* on every query of a stream:
the same cost bits, the same path, the same expansion count, however much of the last
search was kept."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from streams import reveal_episodes

from scoutplan.core.knowledge import PartialMap
from scoutplan.errors import PlanningError
from scoutplan.maps.grid import GridMap
from scoutplan.planners import _grid_search as gs
from scoutplan.planners import _resume as rs
from scoutplan.planners import grid_astar as ga
from scoutplan.planners.grid_astar import GridAStar

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True)
R = 0.5


def _fresh(cost, si, sj, gi, gj, cc, h_cost, field):
    h, w = cost.shape
    return gs.astar(cost, si, sj, gi, gj, cc, R, h_cost, field, gs.new_workspace(h, w))


@st.composite
def streams(draw):
    """A cost grid, a start and goal, and a stream of changed maps (rises, falls,
    blocks and unblocks in small patches, as revealed cells are)."""
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    h, w = draw(st.integers(2, 20)), draw(st.integers(2, 20))
    # Few distinct values: many equal-cost paths, so the tie-break is exercised.
    cost = rng.choice([1.0, 2.0, 3.0], (h, w))
    cost[rng.random((h, w)) < draw(st.sampled_from([0.0, 0.15, 0.3]))] = np.inf
    si, sj, gi, gj = (int(v) for v in rng.integers(0, (h, w, h, w)))
    cost[si, sj] = cost[gi, gj] = 1.0
    maps = [cost.copy()]
    for _ in range(draw(st.integers(1, 8))):
        c = maps[-1].copy()
        i0, j0 = int(rng.integers(0, h)), int(rng.integers(0, w))
        patch = c[i0:i0 + int(rng.integers(1, 4)), j0:j0 + int(rng.integers(1, 4))]
        patch[...] = rng.choice([1.0, 1.5, 2.0, 3.0, np.inf], patch.shape)
        maps.append(c)
    cc = draw(st.booleans())
    gap = draw(st.sampled_from([1, 2, 5, 1024]))
    return maps, (si, sj, gi, gj), cc, gap


def _stopped(cost, si, sj, gi, gj, cc, h_cost, field, n_pops):
    """A fresh search on ``cost`` stopped after ``n_pops`` pops."""
    h, w = cost.shape
    ref = rs.new_resume_state(h, w)
    rs.fill_padded(ref, cost)
    rs.resume_start(ref, si, sj, w)
    rs.resume_search(cost, gi, gj, cc, R, h_cost, field, ref, n_pops)
    return ref


def _assert_state_is(a, b):
    """The search state of ``a`` (distances, parents, heap positions, the heap, the pop
    indices and counts) is ``b``'s."""
    size = int(b[13][2])
    assert rs.pops(a) == rs.pops(b) and int(a[13][2]) == size
    for k in (1, 2, 3, 8):  # g, parent, pos, popidx: on every cell
        assert np.array_equal(a[k], b[k])
    assert np.array_equal(a[4][: 2 * size], b[4][: 2 * size])
    assert np.array_equal(a[5][:size], b[5][:size])


@SETTINGS
@given(streams(), st.booleans())
def test_a_resumed_search_is_a_fresh_search_bit_for_bit(case, with_field):
    maps, (si, sj, gi, gj), cc, gap = case
    h, w = maps[0].shape
    st_ = rs.new_resume_state(h, w, gap)
    # A field that bounds every map of the stream from below: the cost-to-go on their
    # elementwise minimum (or the octile heuristic at the smallest cost).
    low = np.minimum.reduce(maps)
    field = gs.padded_cost_to_go(low, gi, gj, cc, R) if with_field else gs.NO_FIELD
    h_cost = 0.0 if with_field else 1.0
    prev = None
    for cost in maps:
        rs.fill_padded(st_, cost)
        if prev is None:
            rs.resume_clear(st_)
            rs.resume_start(st_, si, sj, w)
            total = rs.resume_search(cost, gi, gj, cc, R, h_cost, field, st_)
        else:
            changed = np.flatnonzero(cost != prev)
            k = rs.divergence(st_, changed, w)
            if k < rs.pops(st_):
                kept = rs.resume_restore(st_, k)
                assert kept <= k
                _assert_state_is(st_, _stopped(prev, si, sj, gi, gj, cc, h_cost, field, kept))
                total = rs.resume_search(cost, gi, gj, cc, R, h_cost, field, st_)
            # else: no popped node sees a change, the last answer stands
        want, cells, expansions = _fresh(cost, si, sj, gi, gj, cc, h_cost, field)
        if np.isfinite(want):
            assert total == want  # the same bits
            assert np.array_equal(rs.resume_path(st_, si, sj, gi, gj, w), cells)
        else:
            assert not np.isfinite(total)
        assert rs.pops(st_) == expansions
        prev = cost


def test_a_restore_keeps_the_pops_before_the_change():
    # A change next to the goal: the search before it is kept (up to a snapshot gap).
    cost = np.random.default_rng(3).uniform(1.0, 3.0, (60, 60))
    st_ = rs.new_resume_state(60, 60, 8)
    rs.fill_padded(st_, cost)
    rs.resume_start(st_, 0, 0, 60)
    rs.resume_search(cost, 59, 59, False, R, 1.0, gs.NO_FIELD, st_)
    cost[58, 57] = 2.9
    rs.fill_padded(st_, cost)
    k = rs.divergence(st_, np.array([58 * 60 + 57]), 60)
    assert rs.resume_restore(st_, k) > 0.5 * k > 500
    total = rs.resume_search(cost, 59, 59, False, R, 1.0, gs.NO_FIELD, st_)
    assert total == _fresh(cost, 0, 0, 59, 59, False, 1.0, gs.NO_FIELD)[0]


@SETTINGS
@given(reveal_episodes(), st.sampled_from([1, 4, 1024]))
def test_the_follower_resuming_answers_as_a_fresh_one(case, gap):
    """c_max maps with hints over the next window, c_min maps and feasible maps
    interleaved, as the scout asks them: every answer equals ``resume=False``'s."""
    truth, windows, _ = case
    h, w = truth.shape
    start, goal = truth.cell_center(0, 0), truth.cell_center(h - 1, w - 1)
    pm = PartialMap(truth)
    kept, fresh = GridAStar(), GridAStar(resume=False)
    real = ga.new_resume_state
    try:  # the follower's state, with snapshots every ``gap`` pops
        ga.new_resume_state = lambda hh, ww: real(hh, ww, gap)
        for n, win in enumerate(windows):
            if n % 3 == 0:
                for f in (kept, fresh):
                    f.hint_lower_bound(pm.optimistic_bound(4.0, win, 1.0), goal)
            pm.reveal(*win)
            grids = [pm.optimistic(4.0), pm.feasible(), pm.optimistic(4.0)]
            if n >= len(windows) // 2:
                grids.append(pm.optimistic(1.0))
            for grid in grids:
                if not (grid.traversable[0, 0] and grid.traversable[h - 1, w - 1]):
                    continue
                a, b = kept.plan(grid, start, goal), fresh.plan(grid, start, goal)
                assert a.status == b.status and a.cost == b.cost
                assert np.array_equal(a.path, b.path)
                assert a.info.get("expansions") == b.info.get("expansions")
    finally:
        ga.new_resume_state = real


def test_the_follower_resumes_on_a_scout_stream(monkeypatch):
    # Rows revealed at the goal's end: the search from the start keeps its prefix.
    real = ga.new_resume_state
    monkeypatch.setattr(ga, "new_resume_state", lambda hh, ww: real(hh, ww, 8))
    h, w = 40, 40
    cost = np.random.default_rng(5).uniform(1.0, 3.0, (h, w))
    truth = GridMap(cost, np.ones((h, w), bool), resolution=R)
    start, goal = truth.cell_center(0, 0), truth.cell_center(h - 1, w - 1)
    pm = PartialMap(truth)
    f = GridAStar()
    kept = []
    for i in range(h - 1, h - 6, -1):
        pm.reveal(i, i + 1, 0, w)
        res = f.plan(pm.optimistic(4.0), start, goal)
        fresh = GridAStar(resume=False).plan(pm.optimistic(4.0), start, goal)
        assert res.cost == fresh.cost and np.array_equal(res.path, fresh.path)
        kept.append(res.info["resumed_pops"])
    # (a revealed cell below the smallest cost changes the octile heuristic: afresh)
    assert kept[0] == 0 and max(kept[1:]) > 0


def test_the_resume_option_is_checked():
    with pytest.raises(PlanningError, match="resume must be True or False"):
        GridAStar(resume="yes")
    assert "resume=False" in repr(GridAStar(resume=False))
