"""Proof-aware gains and the oracle's sets, against scipy's csgraph Dijkstra on an
8-neighbour graph built here (the follower's metric, corners not cut)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

import scoutplan as sp
from scoutplan.core.knowledge import PartialMap
from scoutplan.scout.gains import GainContext, make_gain
from scoutplan.scout.proof import (
    BoundFields,
    ProofAware,
    footprint_proof_set,
    must_see_cells,
    sufficient_set,
    threat_set,
    time_lower_bound,
)


def graph(cost: np.ndarray, r: float):
    """The 8-connected step graph of ``cost`` (inf = blocked), no corner cutting."""
    h, w = cost.shape
    free = np.isfinite(cost)
    rows, cols, vals = [], [], []
    for i in range(h):
        for j in range(w):
            if not free[i, j]:
                continue
            for di, dj in [(0, 1), (1, 0), (1, 1), (1, -1)]:
                a, b = i + di, j + dj
                if not (0 <= a < h and 0 <= b < w) or not free[a, b]:
                    continue
                if di and dj and not (free[i, b] and free[a, j]):
                    continue
                rows.append(i * w + j)
                cols.append(a * w + b)
                vals.append(r * math.hypot(di, dj) * (cost[i, j] + cost[a, b]) / 2)
    n = h * w
    return coo_matrix((vals, (rows, cols)), shape=(n, n)).tocsr()


def ref_dist(cost: np.ndarray, r: float, cell: tuple[int, int]) -> np.ndarray:
    h, w = cost.shape
    d = dijkstra(graph(cost, r), directed=False, indices=cell[0] * w + cell[1])
    return d.reshape(h, w)


@st.composite
def maps(draw):
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    h, w = draw(st.integers(5, 14)), draw(st.integers(5, 14))
    cost = rng.choice([1.0, 2.0, 4.0], size=(h, w))
    cost[rng.random((h, w)) < draw(st.sampled_from([0.0, 0.2, 0.35]))] = np.inf
    cost[0, 0] = cost[-1, -1] = 1.0
    grid = sp.GridMap(np.where(np.isfinite(cost), cost, 1.0), np.isfinite(cost),
                      resolution=draw(st.sampled_from([0.5, 1.0])))
    explored = rng.random((h, w)) < draw(st.sampled_from([0.0, 0.3, 0.7]))
    return grid, explored


def partial_of(grid: sp.GridMap, explored: np.ndarray) -> PartialMap:
    p = PartialMap(grid)
    for i, j in np.argwhere(explored):
        p.reveal(i, i + 1, j, j + 1)
    return p


FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(maps())
def test_bound_is_the_cheapest_path_through_each_cell(case):
    grid, explored = case
    p = partial_of(grid, explored)
    h, w = grid.shape
    c_min = 1.0
    opt = np.where(explored, np.where(grid.traversable, grid.cost, np.inf), c_min)
    b = BoundFields((0, 0), (h - 1, w - 1)).bound(p, c_min)
    ref = ref_dist(opt, grid.resolution, (0, 0)) + ref_dist(opt, grid.resolution, (h - 1, w - 1))
    np.testing.assert_allclose(b, ref, rtol=1e-12)


@FAST
@given(maps())
def test_must_see_cells_must_be_seen(case):
    """Every must-see cell off the optimal path, set to c_min with all else true, carries
    a path cheaper than the optimum (so no scout can prove the optimum without it)."""
    grid, explored = case
    h, w = grid.shape
    p = partial_of(grid, explored)
    truth = np.where(grid.traversable, grid.cost, np.inf)
    start, goal = grid.cell_center(0, 0), grid.cell_center(h - 1, w - 1)
    bound = must_see_cells(p, start, goal, 1.0)
    r = grid.resolution
    optimum = ref_dist(truth, r, (0, 0))[h - 1, w - 1]
    assert bound.optimum == pytest.approx(optimum, rel=1e-12) or (
        math.isinf(optimum) and math.isinf(bound.optimum))
    on_path = np.zeros((h, w), bool)
    on_path[bound.path_cells[:, 0], bound.path_cells[:, 1]] = True
    for i, j in np.argwhere(bound.must_see & ~on_path):
        c = truth.copy()
        c[i, j] = 1.0
        through = ref_dist(c, r, (0, 0))[i, j] + ref_dist(c, r, (h - 1, w - 1))[i, j]
        assert through < optimum


@FAST
@given(maps())
def test_sufficient_set_proves_the_optimum(case):
    """With the set explored, the c_min optimistic map's optimum is the true one (or, if
    infeasible, no optimistic path is left)."""
    grid, explored = case
    h, w = grid.shape
    p = partial_of(grid, explored)
    start, goal = grid.cell_center(0, 0), grid.cell_center(h - 1, w - 1)
    bound = must_see_cells(p, start, goal, 1.0)
    chosen = sufficient_set(p, bound, start, goal, 1.0)
    assert (chosen >= bound.must_see).all()
    known = chosen | explored
    opt = np.where(known, np.where(grid.traversable, grid.cost, np.inf), 1.0)
    lb = ref_dist(opt, grid.resolution, (0, 0))[h - 1, w - 1]
    if math.isinf(bound.optimum):
        assert math.isinf(lb)
    else:
        assert lb == pytest.approx(bound.optimum, rel=1e-9)
        # The other half: a path through known cells only costs the optimum.
        feasible = np.where(known & grid.traversable, grid.cost, np.inf)
        ub = ref_dist(feasible, grid.resolution, (0, 0))[h - 1, w - 1]
        assert ub == pytest.approx(bound.optimum, rel=1e-9)



@FAST
@given(maps(), st.integers(1, 4))
def test_footprint_proof_set_proves_the_optimum(case, footprint):
    """Seen as the set says, the c_min optimistic map's optimum is the true one (or, if
    infeasible, no optimistic path is left), by an independent Dijkstra; what was
    explored stays in it."""
    grid, explored = case
    h, w = grid.shape
    p = partial_of(grid, explored)
    start, goal = grid.cell_center(0, 0), grid.cell_center(h - 1, w - 1)
    known = footprint_proof_set(p, start, goal, 1.0, footprint)
    assert (known >= explored).all()
    truth = np.where(grid.traversable, grid.cost, np.inf)
    optimum = ref_dist(truth, grid.resolution, (0, 0))[h - 1, w - 1]
    lb = ref_dist(np.where(known, truth, 1.0), grid.resolution, (0, 0))[h - 1, w - 1]
    if math.isinf(optimum):
        assert math.isinf(lb)
    else:
        assert lb == pytest.approx(optimum, rel=1e-9)


def test_footprint_proof_set_sees_squares_along_the_cheaper_path():
    """By hand, resolution 1, c_min 1, nothing seen, start (0, 0), goal (0, 6)."""
    # Row 0 at cost 1 (= c_min) under row 1 at 3: the optimum (6, straight along row 0)
    # is the optimistic one already; nothing needs seeing.
    grid = sp.GridMap(np.array([[1.0] * 7, [3.0] * 7]), resolution=1.0)
    p = partial_of(grid, np.zeros(grid.shape, bool))
    known = footprint_proof_set(p, grid.cell_center(0, 0), grid.cell_center(0, 6), 1.0, 3)
    assert not known.any()
    # Row 0 at 3 over rows 1-2 at 1: the optimum dips into row 1 (2.83 + 4 + 2.83 = 9.66
    # against 18 straight). Round 1's optimistic path is row 0 (6 < 9.66), all dearer:
    # 3 x 3 squares at its columns 0, 3 and 6 see rows 0-1. Round 2's optimistic path
    # is the optimum through row 1, so row 2 stays unseen.
    grid = sp.GridMap(np.array([[3.0] * 7, [1.0] * 7, [1.0] * 7]), resolution=1.0)
    p = partial_of(grid, np.zeros(grid.shape, bool))
    known = footprint_proof_set(p, grid.cell_center(0, 0), grid.cell_center(0, 6), 1.0, 3)
    np.testing.assert_array_equal(known, [[True] * 7, [True] * 7, [False] * 7])


def test_footprint_proof_set_rejects_a_bad_footprint():
    grid = sp.GridMap(np.ones((3, 3)), resolution=1.0)
    with pytest.raises(sp.PlanningError, match="footprint must be an integer >= 1"):
        footprint_proof_set(partial_of(grid, np.zeros((3, 3), bool)), grid.cell_center(0, 0),
                            grid.cell_center(2, 2), 1.0, 0)

# Found by hypothesis (seed 93): the c_min optimistic path left by the bound rule alone
# steps diagonally past an unseen blocked corner cell whose own bound lies above the
# optimum, so a set without that corner cell proves nothing ('#' blocked, 'x' explored).
_CUT_CORNER_COST = ["12144121444", "#224242#14#", "2##4#4#4212", "414421221##",
                    "44411441#24", "24#2212442#", "###122444#1", "##4#14141#2",
                    "#4#4212#114", "1411422224#", "1#4#14#4#41"]
_CUT_CORNER_SEEN = [".x.x...x...", "..x........", "x.x..xx....", "x.....x.xx.",
                    "x......x..x", "x.x........", "x.......x..", "..x.....xx.",
                    "x.xxx..x...", ".x....x....", "x.....xxxx."]


def test_sufficient_set_sees_the_corners_the_optimistic_path_cuts():
    rows = np.array([list(row) for row in _CUT_CORNER_COST])
    free = rows != "#"
    grid = sp.GridMap(np.where(free, rows, "1").astype(float), free, resolution=0.5)
    explored = np.array([list(row) for row in _CUT_CORNER_SEEN]) == "x"
    h, w = grid.shape
    p = partial_of(grid, explored)
    start, goal = grid.cell_center(0, 0), grid.cell_center(h - 1, w - 1)
    bound = must_see_cells(p, start, goal, 1.0)
    optimum = ref_dist(np.where(free, grid.cost, np.inf), 0.5, (0, 0))[h - 1, w - 1]
    assert bound.optimum == pytest.approx(optimum, rel=1e-12)
    known = sufficient_set(p, bound, start, goal, 1.0) | explored
    opt = np.where(known, np.where(free, grid.cost, np.inf), 1.0)
    assert ref_dist(opt, 0.5, (0, 0))[h - 1, w - 1] == pytest.approx(optimum, rel=1e-9)


def test_threat_set_is_unexplored_and_below_the_upper_bound():
    b = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, np.inf]])
    explored = np.array([[True, False, False], [False, False, False]])
    got = threat_set(b, explored, 4.0)
    np.testing.assert_array_equal(got, [[False, True, True], [False, False, False]])


def test_proof_aware_is_path_aware_before_a_feasible_path_and_adds_threats_after():
    grid = sp.GridMap(np.ones((20, 30)), resolution=1.0)
    p = PartialMap(grid)
    p.reveal(0, 20, 0, 5)
    cells = np.arange(30) + 10 * 30  # row 10
    start, goal = grid.cell_center(10, 0), grid.cell_center(10, 29)
    pa = make_gain("path_aware").weight(GainContext(p, cells, goal, None, start))
    proof = ProofAware()
    before = proof.weight(GainContext(p, cells, goal, None, start, math.inf, 1.0))
    np.testing.assert_array_equal(before, pa)
    ub = 29.0 * 1.2
    after = proof.weight(GainContext(p, cells, goal, None, start, ub, 1.0))
    extra = after - pa
    assert (extra >= 0).all()
    assert (extra[p.explored] == 0).all()
    # Threat cells: unexplored with d_s + d_g < UB; deeper ones weigh more.
    b = proof.fields.bound(p, 1.0)
    np.testing.assert_array_equal(extra > 0, threat_set(b, p.explored, ub))
    assert extra[10, 20] > extra[14, 20] > 0


def test_proof_aware_gap_holds_the_threats_back_until_the_bounds_are_close():
    grid = sp.GridMap(np.ones((20, 30)), resolution=1.0)
    p = PartialMap(grid)
    p.reveal(0, 20, 0, 5)
    cells = np.arange(30) + 10 * 30
    start, goal = grid.cell_center(10, 0), grid.cell_center(10, 29)
    ctx = GainContext(p, cells, goal, None, start, 29.0 * 1.2, 1.0)  # LB 29: gap 1/6
    pa = make_gain("path_aware").weight(ctx)
    np.testing.assert_array_equal(ProofAware(gap=0.16, block=1).weight(ctx), pa)
    assert (ProofAware(gap=0.17, block=1).weight(ctx) > pa).any()
    with pytest.raises(sp.PlanningError, match="gap must be > 0"):
        ProofAware(gap=0)


@pytest.mark.parametrize("method", ["proof_aware", "oracle"])
def test_the_scorer_sums_the_whole_weight(method):
    """The scout scores footprints with ``prepare``: it must sum the method's own weight,
    threat term included (PathAware's fast sparse sum once left it out)."""
    grid = sp.GridMap(np.ones((20, 30)), resolution=1.0)
    p = PartialMap(grid)
    p.reveal(0, 20, 0, 5)
    cells = np.arange(30) + 10 * 30
    start, goal = grid.cell_center(10, 0), grid.cell_center(10, 29)
    ctx = GainContext(p, cells, goal, None, start, 29.0 * 1.2, 1.0)
    gain = make_gain(method)
    w = gain.weight(ctx)
    assert (w > make_gain("path_aware").weight(ctx)).any()  # threats weigh something
    windows = np.array([[0, 20, 0, 30], [2, 9, 6, 15], [12, 19, 20, 30], [0, 1, 0, 1]])
    brute = [w[i0:i1, j0:j1].sum() for i0, i1, j0, j1 in windows]
    np.testing.assert_allclose(gain.prepare(ctx)(windows), brute, rtol=1e-12, atol=1e-12)


def test_time_lower_bound():
    grid = sp.GridMap(np.ones((10, 200)), resolution=1.0)
    p = PartialMap(grid)
    bound = must_see_cells(p, grid.cell_center(5, 0), grid.cell_center(5, 199), 1.0)
    t_reach, t_sweep = time_lower_bound(bound, p, grid.cell_center(5, 0), footprint=10.0,
                                        v_max=10.0, a_max=5.0, frame_rate=2.0)
    # The farthest cell centre is 199 m away (Chebyshev), seen from 5 m before it:
    # 10 m/s after 2 s of acceleration (10 m) and 184 m more at 10 m/s.
    assert t_reach == pytest.approx(2.0 + 184.0 / 10.0)
    assert t_sweep >= 0


@pytest.mark.parametrize("method", ["proof_aware", "oracle"])
def test_registered(method):
    assert method in sp.list_methods()
    assert make_gain(method).name == method


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 40), st.integers(1, 40), st.integers(1, 6), st.integers(0, 2**31 - 1))
def test_block_min_is_numpys_blockwise_min(h, w, k, seed):
    """The coarse map of the bound fields: each k x k block's cheapest cell (blocks cut
    short at the edges), inf where all are blocked; the reference pads with inf and
    takes NumPy's min over the reshaped blocks."""
    from scoutplan.scout.proof import _block_min

    rng = np.random.default_rng(seed)
    cost = rng.uniform(1.0, 5.0, (h, w))
    cost[rng.random((h, w)) < 0.3] = np.inf
    hb, wb = -(-h // k), -(-w // k)
    padded = np.full((hb * k, wb * k), np.inf)
    padded[:h, :w] = cost
    assert np.array_equal(_block_min(cost, k), padded.reshape(hb, k, wb, k).min(axis=(1, 3)))


@pytest.mark.parametrize("band, count", [(1.0, 0), (1.1, 4), (1.25, 7)])
def test_the_band_is_the_unexplored_cells_below_band_times_lb(band, count):
    """By hand on a free 3 x 5 map at cost 1 (c_min), start (0, 0), goal (0, 4), cell
    (0, 2) explored: LB = 4 (row 0); row 1's cells 1-3 have bound 2 sqrt(2) + 2 = 4.83,
    its ends 1 + sqrt(2) + 3 = 5.41, row 2's more. Band 1.1 (limit 4.4): row 0 but the
    explored cell; 1.25 (limit 5): and row 1's middle three; 1: none (strictly below)."""
    grid = sp.GridMap(np.ones((3, 5)), resolution=1.0)
    explored = np.zeros((3, 5), bool)
    explored[0, 2] = True
    p = partial_of(grid, explored)
    start, goal = grid.cell_center(0, 0), grid.cell_center(0, 4)
    cells = np.array([[0, j] for j in range(5)])
    ctx = GainContext(p, cells, goal, None, start, math.inf, 1.0)
    scorer = ProofAware(block=1, band=band).band_scorer(ctx)
    assert scorer(np.array([[0, 3, 0, 5]]))[0] == count
    assert ProofAware().band_scorer(GainContext(p, cells, goal, None, None)) is None
    with pytest.raises(sp.PlanningError, match="band must be >= 1"):
        ProofAware(band=0.9)


def _weight_before(gain: ProofAware, ctx: GainContext) -> np.ndarray:
    """ProofAware.weight as it was: the path-aware weight plus threat_weights' array."""
    from scoutplan.scout.gains import PathAware

    w = PathAware.weight(gain, ctx)
    extra = gain.threat_weights(ctx)
    return w if extra is None else w + extra


@FAST
@given(maps(), st.sampled_from([0.0, 2.0, 1.5]), st.floats(0.01, 2.0),
       st.sampled_from([math.inf, 0.5, 0.05]), st.sampled_from([1, 3, 4]),
       st.floats(0.9, 1.6), st.booleans())
def test_threat_weight_kernel_equals_the_numpy_weight(case, power, tw, gap, block, ub_scale,
                                                      with_path):
    """The in-place kernel (powers 2 and 0) gives w + threat_weights bit for bit, on
    block fields whose repeat is cut at the map's edge (non-contiguous) too."""
    grid, explored = case
    h, w = grid.shape
    partial = partial_of(grid, explored)
    start, goal = grid.cell_center(0, 0), grid.cell_center(h - 1, w - 1)
    gain = ProofAware(threat_weight=tw, power=power, gap=gap, block=block)
    b = gain._fields(GainContext(partial, np.empty(0, np.int64), goal, None, start)).bound(
        partial, 1.0)
    finite = b[np.isfinite(b)]
    ub = float(finite.min()) * ub_scale if finite.size else math.inf
    cells = np.arange(0, h * w, 3, dtype=np.int64)
    path = np.array([start, goal]) if with_path else None
    ctx = GainContext(partial, cells, goal, path, start, ub, 1.0)
    want = _weight_before(gain, ctx)
    got = gain.weight(ctx)
    assert got.dtype == want.dtype and np.array_equal(got, want)


@FAST
@given(maps(), st.floats(1.0, 3.0), st.sampled_from([None, 0.9, 1.0, 1.3]))
def test_band_table_equals_summed_area_of_the_masks(case, band, ub_scale):
    from scoutplan.scout.gains import summed_area
    from scoutplan.scout.proof import band_table

    grid, explored = case
    rng = np.random.default_rng(int(explored.sum()))
    b = np.where(rng.random(grid.shape) < 0.1, np.inf, np.round(rng.uniform(5, 9, grid.shape)))
    lb = float(b[np.isfinite(b)].min()) if np.isfinite(b).any() else math.inf
    ub = math.inf if ub_scale is None else lb * ub_scale
    cells = ~explored & (b < band * lb)
    if math.isfinite(ub):
        cells &= threat_set(b, explored, ub)
    want = summed_area(cells)
    got = band_table(b, explored, band * lb, ub)
    assert np.array_equal(got, want)
    assert np.array_equal(band_table(b[:, ::-1], explored[:, ::-1], band * lb, ub),
                          summed_area((cells & True)[:, ::-1]))
