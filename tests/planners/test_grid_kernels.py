"""The compiled kernels that replace a slower equivalent must give the *same* numbers
(bit for bit), so that grid A* answers, and with them whole episodes, do not change."""

from __future__ import annotations

import math

import numba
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


@numba.njit
def _repair_reference(cost, dist, parent, changed, corner_cutting, resolution, ws):
    """repair_decrease as it was before its pruned relaxations (issue 29): every edge
    priced with ``_edge``, the same heap."""
    h, w = cost.shape
    half_r = 0.5 * resolution
    diag_r = half_r * gs.SQRT2
    pos, hk, hn = ws
    seen = np.empty(9 * changed.shape[0], dtype=np.int64)
    n_seen = 0
    size = 0
    flat = dist.reshape(-1)
    par = parent.reshape(-1)
    for c in range(changed.shape[0]):
        ci, cj = changed[c, 0], changed[c, 1]
        for di in range(-1, 2):
            for dj in range(-1, 2):
                xi, xj = ci + di, cj + dj
                if xi < 0 or xj < 0 or xi >= h or xj >= w or cost[xi, xj] == np.inf:
                    continue
                x = xi * w + xj
                if pos[x] != -1:
                    continue
                best = flat[x]
                bp = -1
                for k in range(8):
                    yi, yj = xi + gs._DI[k], xj + gs._DJ[k]
                    if yi < 0 or yj < 0 or yi >= h or yj >= w:
                        continue
                    gy = flat[yi * w + yj]
                    if gy == np.inf:
                        continue
                    e = gs._edge(cost, yi, yj, xi, xj, corner_cutting, half_r, diag_r)
                    if gy + e < best:
                        best = gy + e
                        bp = yi * w + yj
                pos[x] = -3
                seen[n_seen] = x
                n_seen += 1
                if bp >= 0:
                    flat[x] = best
                    par[x] = bp
                    gs._sift_up(hk, hn, pos, size, best, x)
                    size += 1
    for k in range(n_seen):
        if pos[seen[k]] == -3:
            pos[seen[k]] = -1
    improved = 0
    while size > 0:
        x, size = gs._pop(hk, hn, pos, size, -1)
        improved += 1
        xi = x // w
        xj = x - xi * w
        gx = flat[x]
        for k in range(8):
            zi, zj = xi + gs._DI[k], xj + gs._DJ[k]
            e = gs._edge(cost, xi, xj, zi, zj, corner_cutting, half_r, diag_r)
            if e == np.inf:
                continue
            z = zi * w + zj
            ng = gx + e
            if ng < flat[z]:
                flat[z] = ng
                par[z] = x
                p = pos[z]
                if p == -1:
                    p = size
                    size += 1
                gs._sift_up(hk, hn, pos, p, ng, z)
    return improved


@settings(max_examples=150, deadline=None)
@given(cost_maps(), st.integers(0, 2**31 - 1), st.integers(1, 4))
def test_repair_decrease_equals_the_unpruned_repair_bit_for_bit(case, seed, rounds):
    """A stream of decreases (cells unblocked, costs lowered: the scout's feasible maps)
    repaired by the kernel and by the reference gives the same distances, parents and
    counts after every round, and leaves the workspace clear."""
    cost, si, sj, cc, r = case
    h, w = cost.shape
    rng = np.random.default_rng(seed)
    dist, parent = gs.flood_from(cost, si, sj, cc, r)
    d2, p2 = dist.copy(), parent.copy()
    ws, ws2 = gs.new_repair_workspace(h, w), gs.new_repair_workspace(h, w)
    for _ in range(rounds):
        new = cost.copy()
        pick = rng.random((h, w)) < rng.choice([0.02, 0.1, 0.5])
        low = rng.uniform(1.0, 4.0, (h, w))
        if rng.random() < 0.5:
            low = np.round(low)  # ties: equal-cost paths, where the parent is decided
        new[pick] = np.minimum(new[pick], low[pick])
        changed = np.argwhere(new < cost).astype(np.int64)
        cost = new
        got = gs.repair_decrease(cost, dist, parent, changed, cc, r, ws)
        want = _repair_reference(cost, d2, p2, changed, cc, r, ws2)
        assert got == want
        assert np.array_equal(dist, d2) and np.array_equal(parent, p2)
        assert (ws[0] == -1).all()


@given(st.integers(1, 40), st.integers(1, 40))
@settings(max_examples=30, deadline=None)
def test_numpy_workspace_equals_the_compiled_one(h, w):
    """Grid A*'s path repair builds its search buffers in NumPy: the compiled builder's
    arrays (dtypes, shapes and fills; the rest is scratch either way)."""
    a, b = gs.new_workspace(h, w), gs.new_workspace_py(h, w)
    assert len(a) == len(b) == 7
    for k, (x, y) in enumerate(zip(a, b, strict=True)):
        assert x.dtype == y.dtype and x.shape == y.shape and y.flags.c_contiguous
        if k < 4:
            assert np.array_equal(x, y)
