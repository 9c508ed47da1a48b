"""The follower side: deferred c_max re-plans are made up for before the next segment."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.core.knowledge import PartialMap
from scoutplan.core.verdict import FollowerSide, Mode, Verdict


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


# -- hold: keep a witness instead of re-planning ----------------------------------------

def _random_truth(rng: np.random.Generator, h: int, w: int, blocked: float) -> sp.GridMap:
    # Continuous costs: two different paths cost the same with probability 0, so an
    # explored and an unexplored optimal path never tie (the decisions would then depend
    # on which of the two a search returns).
    cost = rng.uniform(1.0, 5.0, size=(h, w))
    free = rng.random((h, w)) >= blocked
    free[h - 1, 0] = free[0, w - 1] = True  # start and goal
    return sp.GridMap(cost, traversable=free, resolution=1.0)


def _pair(truth: sp.GridMap) -> tuple[list[FollowerSide], list[PartialMap]]:
    h, w = truth.shape
    start, goal = truth.cells_to_world(np.array([[h - 1, 0], [0, w - 1]]))
    sides, partials = [], []
    for hold in (False, True):
        partial = PartialMap(truth)
        # c_min below and c_max above every true cost: no revealed cell equals either,
        # so the two sides classify every revealed cell alike.
        sides.append(FollowerSide(partial, tuple(start), tuple(goal),
                                  sp.make_follower("grid_astar"), c_min=0.9, c_max=5.5,
                                  defer_c_max=False, hold=hold))
        partials.append(partial)
    return sides, partials


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), h=st.integers(4, 14), w=st.integers(4, 14),
       blocked=st.sampled_from([0.0, 0.15, 0.3]))
def test_hold_switches_and_decides_at_the_same_frames_as_replanning_every_frame(
        seed, h, w, blocked):
    """Two follower sides see the same windows revealed; one re-plans at every changing
    frame, the other holds witnesses. Mode, verdict and upper bound agree at every frame,
    and the held lower bound never exceeds the exact one. (Without ``defer_c_max``: with
    it, the side that re-plans per frame keeps a c_max path that may no longer be the
    cheapest, and then the switch can come at another frame.)"""
    rng = np.random.default_rng(seed)
    truth = _random_truth(rng, h, w, blocked)
    sides, partials = _pair(truth)
    for side, partial in zip(sides, partials, strict=True):
        side.prepare((h - 3, h, 0, 3))
        side.update(partial.reveal(max(h - 3, 0), h, 0, 3))
    for _ in range(4 * h * w):
        size = int(rng.integers(1, 4))
        i, j = int(rng.integers(0, h)), int(rng.integers(0, w))
        window = (max(i - size, 0), min(i + size, h), max(j - size, 0), min(j + size, w))
        step = rng.random() < 0.25  # the scout plans its next segment
        verdicts = []
        for side, partial in zip(sides, partials, strict=True):
            v = side.refresh() if step else None
            if v is None:
                side.prepare(window)
                v = side.update(partial.reveal(*window))
            verdicts.append(v)
        frame, hold = sides
        assert verdicts[0] == verdicts[1]
        assert frame.mode is hold.mode
        assert frame.upper_bound == hold.upper_bound
        if frame.mode is Mode.C_MIN:
            assert hold.lower_bound <= frame.lower_bound * (1 + 1e-12)
        if verdicts[0] is not None:
            break
    assert verdicts[0] is not None or partials[0].coverage == 1.0
    if verdicts[0] is Verdict.OPTIMAL:
        assert hold.feasible.cost == pytest.approx(frame.feasible.cost, rel=1e-12)


def test_a_held_path_is_replanned_at_refresh_and_repaired_when_cut():
    # 5 x 12 cells at 1 m, cost 2, one blocked cell on the straight row 2; unknown cells
    # cost c_max = 3, so the optimistic path runs straight along row 2.
    free = np.ones((5, 12), dtype=bool)
    free[2, 8] = False
    truth = sp.GridMap(np.full((5, 12), 2.0), traversable=free, resolution=1.0)
    start, goal = (tuple(p) for p in truth.cells_to_world(np.array([[2, 0], [2, 11]])))
    partial = PartialMap(truth)
    side = FollowerSide(partial, start, goal, sp.make_follower("grid_astar"),
                        c_min=1.0, c_max=3.0, hold=True)
    side.update(partial.reveal(0, 5, 0, 2))
    plans, before = side.n_optimistic_plans, side.optimistic.path.copy()
    assert {truth.cell_of(*p)[0] for p in before} == {2}
    # Cells of the path revealed cheaper than c_max: the path stays valid and no feasible
    # path exists yet (UB inf), so it is held, not re-planned.
    assert side.update(partial.reveal(0, 5, 4, 6)) is None
    assert (side.n_optimistic_plans, side.n_held) == (plans, 1)
    assert np.array_equal(side.optimistic.path, before)
    held_cost = side.optimistic.cost  # planned before the reveal: 11 m at 3, less 0.5 m
    assert held_cost == pytest.approx(31.5)
    side.refresh()  # the scout's next planning step re-plans it exactly
    assert side.n_optimistic_plans == plans + 1
    fresh = sp.make_follower("grid_astar").plan(partial.optimistic(3.0), start, goal)
    assert side.optimistic.cost == pytest.approx(fresh.cost, rel=1e-12)
    assert side.optimistic.cost == pytest.approx(29.5)  # cols 4-5 now cost 2
    # Revealing the blocked cell cuts the path: grid A* repairs it with a detour around
    # the cell, which is still a witness, so it is held (no re-plan) with the lower bound
    # of its last plan.
    lower = side.optimistic.cost
    side.update(partial.reveal(0, 5, 8, 9))
    assert (side.n_optimistic_plans, side.n_repaired) == (plans + 1, 1)
    path = side.optimistic.path
    assert (2, 8) not in {truth.cell_of(*p) for p in path}
    assert side.optimistic.cost == lower < sp.path_cost(partial.optimistic(3.0), path)
    assert np.isfinite(sp.path_cost(partial.optimistic(3.0), path))
    side.refresh()
    assert side.n_optimistic_plans == plans + 2


def test_grid_astar_repairs_a_cut_path_around_the_cut_and_keeps_the_rest():
    # 7 x 20 cells at 1 m, cost 1; cells (3, 9) and (3, 10) blocked on the straight row 3.
    free = np.ones((7, 20), dtype=bool)
    free[3, 9:11] = False
    grid = sp.GridMap(np.ones((7, 20)), traversable=free, resolution=1.0)
    straight = grid.cells_to_world(np.array([[3, j] for j in range(20)]))
    follower = sp.make_follower("grid_astar")
    repaired = follower.repair_path(grid, straight)
    cells = [tuple(c) for c in grid.world_to_cells(repaired)]
    assert cells[0] == (3, 0) and cells[-1] == (3, 19)
    assert (3, 9) not in cells and (3, 10) not in cells
    assert cells[:2] == [(3, 0), (3, 1)] and cells[-2:] == [(3, 18), (3, 19)]  # kept
    # The detour: one diagonal up (or down), two straight steps past the cut, one
    # diagonal back: 2 sqrt(2) + 2 instead of 4, so 2 sqrt(2) - 2 dearer than straight.
    assert sp.path_cost(grid, repaired) == pytest.approx(19 + 2 * np.sqrt(2) - 2)
    # Nothing to repair: the same path; a wall across the map: no detour.
    assert follower.repair_path(grid, repaired) is repaired
    free[:, 9] = False
    wall = sp.GridMap(np.ones((7, 20)), traversable=free, resolution=1.0)
    assert follower.repair_path(wall, straight) is None
    # Two cuts far apart on a long path would need one window of 17 x 277 cells, more
    # than 4096 cells and 1/16 of the map: no repair (the re-plan costs less).
    free = np.ones((40, 300), dtype=bool)
    free[20, 20] = free[20, 280] = False
    long_map = sp.GridMap(np.ones((40, 300)), traversable=free, resolution=1.0)
    row = long_map.cells_to_world(np.array([[20, j] for j in range(300)]))
    assert follower.repair_path(long_map, row) is None
    free[20, 280] = True  # one cut: repaired
    one_cut = sp.GridMap(np.ones((40, 300)), traversable=free, resolution=1.0)
    assert follower.repair_path(one_cut, row) is not None


class _Recording(sp.FollowerPlanner):
    """Grid A* that logs every hint and every query, in order, by the map's costs."""

    name = "recording"
    capabilities = sp.make_follower("grid_astar").capabilities

    def __init__(self) -> None:
        self.inner = sp.make_follower("grid_astar")
        self.log: list[tuple[str, bytes]] = []

    def hint_lower_bound(self, grid, goal):
        self.log.append(("hint", grid.cost.tobytes()))
        self.inner.hint_lower_bound(grid, goal)

    def support_cells(self, grid, path):
        return self.inner.support_cells(grid, path)

    def repair_path(self, grid, path):
        return self.inner.repair_path(grid, path)

    def _plan(self, grid, start, goal):
        self.log.append(("plan", grid.cost.tobytes()))
        res = self.inner.plan(grid, start, goal)
        return (res.path if res.found else None), res.info


def _often_stale(side: FollowerSide) -> bool:
    """The c_min re-hint rule, made to fire often (on maps this small it rarely would):
    a function of the side's state, so both sides of a test decide alike."""
    return FollowerSide._cmin_hint_stale(side) or side.n_optimistic_plans % 2 == 0


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), h=st.integers(4, 12), w=st.integers(4, 12),
       blocked=st.sampled_from([0.0, 0.2]))
def test_anticipated_hints_are_the_hints_prepare_gives(seed, h, w, blocked):
    """A side that hints at :meth:`FollowerSide.anticipate` (before the scout plans)
    gives its follower the same hints, between the same queries, as one that hints only
    at :meth:`FollowerSide.prepare`; and its paths and verdicts are the same."""
    rng = np.random.default_rng(seed)
    truth = _random_truth(rng, h, w, blocked)
    start, goal = truth.cells_to_world(np.array([[h - 1, 0], [0, w - 1]]))
    sides, partials = [], []
    for _ in range(2):
        partial = PartialMap(truth)
        side = FollowerSide(partial, tuple(start), tuple(goal), _Recording(),
                            c_min=0.9, c_max=5.5, hold=True)
        side._cmin_hint_stale = _often_stale.__get__(side)
        sides.append(side)
        partials.append(partial)
    for side, partial in zip(sides, partials, strict=True):
        side.prepare((h - 3, h, 0, 3))
        side.update(partial.reveal(max(h - 3, 0), h, 0, 3))
    verdicts = [None, None]
    for _ in range(4 * h * w):
        size = int(rng.integers(1, 4))
        i, j = int(rng.integers(0, h)), int(rng.integers(0, w))
        window = (max(i - size, 0), min(i + size, h), max(j - size, 0), min(j + size, w))
        frames = int(rng.integers(1, 4))  # frames in this segment
        for k, (side, partial) in enumerate(zip(sides, partials, strict=True)):
            v = side.refresh()
            if v is None:
                if k == 1:  # a hint now exactly when prepare would have given one
                    hints, due = side.n_hints, (side.mode is Mode.C_MIN
                                                and side._cmin_hint_stale())
                    side.anticipate()
                    assert side.n_hints == hints + due
                side.prepare(window)
                for _ in range(frames):
                    v = side.update(partial.reveal(*window)) or v
            verdicts[k] = v
        assert verdicts[0] == verdicts[1]
        assert sides[0].follower.log == sides[1].follower.log
        assert np.array_equal(sides[0].optimistic.path, sides[1].optimistic.path)
        if verdicts[0] is not None:
            break
    assert sides[0].n_hints == sides[1].n_hints
