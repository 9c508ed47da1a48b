"""The compiled kernels that replace a slower equivalent must give the *same* numbers
(bit for bit), so that grid A* answers, and with them whole episodes, do not change."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from scoutplan.planners import _grid_search as gs


def _heap_flood(cost: np.ndarray, gi: int, gj: int, cc: bool, r: float) -> np.ndarray:
    """The reference: Dijkstra on the decrease-key heap of the A* search."""
    h, w = cost.shape
    ws = gs.new_workspace(h, w)
    gs._search(cost, gi, gj, -1, -1, cc, r, 0.0, gs.NO_FIELD, ws)
    return ws[1].reshape(h + 2, w + 2)[1:-1, 1:-1].copy()


@st.composite
def cost_maps(draw):
    """A random cost map with blocked cells and a free goal cell."""
    rng = np.random.default_rng(draw(st.integers(0, 2**31 - 1)))
    h, w = draw(st.integers(1, 30)), draw(st.integers(1, 30))
    cost = rng.uniform(1.0, draw(st.sampled_from([1.0, 1.0001, 4.0, 60.0])), (h, w))
    if draw(st.booleans()):
        cost = np.round(cost)  # many equal costs: many equal-cost paths
    cost[rng.random((h, w)) < draw(st.sampled_from([0.0, 0.2, 0.45]))] = np.inf
    gi, gj = int(rng.integers(0, h)), int(rng.integers(0, w))
    cost[gi, gj] = 1.5
    return cost, gi, gj, draw(st.booleans()), draw(st.sampled_from([0.5, 1.0, 0.37]))


@settings(max_examples=150, deadline=None)
@given(cost_maps())
def test_bucket_flood_equals_heap_flood_bit_for_bit(case):
    cost, gi, gj, cc, r = case
    assert np.array_equal(gs.cost_to_go(cost, gi, gj, cc, r), _heap_flood(cost, gi, gj, cc, r))


def test_bucket_flood_declines_a_huge_cost_range():
    cost = np.ones((3, 3))
    cost[0, 0] = 1e6
    assert gs._bucket_flood(cost, 1, 1, False, 1.0).size == 0
    # cost_to_go then floods on the heap; the field by hand (edge r * d * (C[a] + C[b]) / 2):
    # 1 to the four sides, sqrt 2 to the free corners, and the dear corner (0, 0) reached
    # from a side, 1 + (1 + 1e6) / 2, cheaper than the diagonal sqrt 2 * (1 + 1e6) / 2.
    s2 = math.sqrt(2.0)
    want = np.array([[1.0 + (1.0 + 1e6) / 2, 1.0, s2],
                     [1.0, 0.0, 1.0],
                     [s2, 1.0, s2]])
    assert np.array_equal(gs.cost_to_go(cost, 1, 1, False, 1.0), want)


@settings(max_examples=60, deadline=None)
@given(cost_maps(), st.sampled_from([1, 2, 3, 128]))
def test_bucket_flood_with_small_chunks_equals_heap_flood(case, chunk):
    """Tiny chunks make every bucket a chain of chunks and recycle them constantly."""
    cost, gi, gj, cc, r = case
    h, w = cost.shape
    d = gs._bucket_flood(cost, gi, gj, cc, r, chunk)
    if d.size == 0:  # a cost range beyond the bucket limit
        return
    want = _heap_flood(cost, gi, gj, cc, r)
    assert np.array_equal(gs.unpad(d, h, w), want)


def test_bucket_flood_declines_when_its_queue_is_full():
    """Past its capacity the bucket flood gives up, and cost_to_go floods on the heap."""
    rng = np.random.default_rng(3)
    cost = rng.uniform(1.0, 4.0, (40, 50))
    assert gs._bucket_flood(cost, 20, 25, False, 0.5, 2, 10).size == 0
    full = gs._bucket_flood(cost, 20, 25, False, 0.5)
    assert np.array_equal(gs.unpad(full, 40, 50), _heap_flood(cost, 20, 25, False, 0.5))


@settings(max_examples=80, deadline=None)
@given(cost_maps(), st.integers(0, 2**31 - 1))
def test_floods_into_a_used_buffer_equal_floods_into_a_new_one(case, seed):
    """Grid A* keeps the floods' working layout between hints: whatever an earlier flood
    left in it, the field (and the tree flood's layout) comes out the same."""
    from scoutplan.planners import _field_repair as fr

    cost, gi, gj, cc, r = case
    h, w = cost.shape
    used = np.random.default_rng(seed).uniform(0.0, 9.0, 2 * (h + 2) * (w + 2))
    used[::7] = np.inf
    want = gs.padded_cost_to_go(cost, gi, gj, cc, r)
    assert np.array_equal(gs.padded_cost_to_go_in(used.copy(), cost, gi, gj, cc, r), want)
    fresh = fr.flood_with_state(cost, gi, gj, cc, r, np.empty(0))
    again = fr.flood_with_state(cost, gi, gj, cc, r, used)
    for a, b in zip(fresh, again, strict=True):
        assert np.array_equal(a, b)
    if again[0].size:
        assert np.shares_memory(again[2], used) and np.array_equal(again[0], want)
