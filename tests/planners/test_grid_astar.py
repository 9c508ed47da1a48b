"""Grid A*: exactness against references we did not write, semantics, and bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from reference import grid_line_integral
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from skimage.graph import MCP_Geometric

from scoutplan.errors import PlanningError
from scoutplan.followers import PlanStatus, make_follower
from scoutplan.maps.grid import GridMap
from scoutplan.maps.io import load_authors_map, load_map, read_movingai_scen
from scoutplan.planners.grid_astar import GridAStar

SQRT2 = math.sqrt(2.0)
# Regression snapshot: grid A*'s optimum on map_112 (native resolution) as this code
# printed it, not an independent reference.
SNAPSHOT_MAP_112_GRID_OPTIMUM = 2597.16168


def _mcp_cost(m: GridMap, si: int, sj: int, gi: int, gj: int) -> float:
    """scikit-image's Dijkstra: edge d * (C[a] + C[b]) / 2 in cells, corners cut."""
    mcp = MCP_Geometric(m.cost, fully_connected=True)
    cum, _ = mcp.find_costs([(si, sj)], [(gi, gj)])
    return float(cum[gi, gj]) * m.resolution


def _random_case(rng: np.random.Generator):
    h, w = (int(v) for v in rng.integers(2, 70, 2))
    lo = float(rng.choice([0.01, 1.0, 5.0]))
    span = float(rng.choice([0.0, 1.0, 10.0, 1000.0]))
    cost = lo + span * rng.random((h, w))
    if rng.random() < 0.3:
        cost = np.rint(cost) + 1.0  # many exact ties
    blocked = rng.random((h, w)) < float(rng.choice([0.0, 0.1, 0.3, 0.45]))
    r = float(rng.choice([1.0, 0.5, 0.1, 0.0625, 2.75]))
    origin = tuple(float(v) for v in rng.uniform(-50, 50, 2))
    free = np.argwhere(~blocked)
    if len(free) < 2:
        blocked[0, 0] = blocked[-1, -1] = False
        free = np.argwhere(~blocked)
    s, g = free[rng.choice(len(free), 2, replace=len(free) < 2)]
    return GridMap(cost, ~blocked, resolution=r, origin=origin), tuple(s), tuple(g)


def test_equals_mcp_geometric_on_random_maps():
    rng = np.random.default_rng(20240611)
    f = GridAStar(corner_cutting=True)
    found = unreachable = 0
    for _ in range(300):
        m, (si, sj), (gi, gj) = _random_case(rng)
        ref = _mcp_cost(m, si, sj, gi, gj)
        res = f.plan(m, m.cell_center(si, sj), m.cell_center(gi, gj))
        if math.isinf(ref):
            assert res.status is PlanStatus.NOT_FOUND and res.cost == math.inf
            unreachable += 1
            continue
        found += 1
        assert res.status is PlanStatus.FOUND
        assert res.cost == pytest.approx(ref, rel=1e-9, abs=1e-12)
        assert res.info["graph_cost"] == pytest.approx(res.cost, rel=1e-9, abs=1e-12)
    assert found > 200 and unreachable > 5  # both branches were exercised


def _scipy_cost(m: GridMap, s: tuple, g: tuple, corner_cutting: bool) -> float:
    """Independent reference: the 8-connected graph built explicitly, scipy's Dijkstra."""
    h, w = m.shape
    c, t = m.cost, m.traversable
    rows, cols, weights = [], [], []
    idx = np.arange(h * w).reshape(h, w)
    for di, dj in [(0, 1), (1, 0), (1, 1), (1, -1)]:
        i0, i1 = max(0, -di), h - max(0, di)
        j0, j1 = max(0, -dj), w - max(0, dj)
        a = (slice(i0, i1), slice(j0, j1))
        b = (slice(i0 + di, i1 + di), slice(j0 + dj, j1 + dj))
        ok = t[a] & t[b]
        if di and dj and not corner_cutting:
            # The MovingAI rule: both orthogonal neighbours of the diagonal are free.
            ok &= t[b[0], a[1]] & t[a[0], b[1]]
        d = SQRT2 if di and dj else 1.0
        rows.append(idx[a][ok])
        cols.append(idx[b][ok])
        weights.append(m.resolution * d * (c[a][ok] + c[b][ok]) / 2)
    graph = csr_matrix(
        (np.concatenate(weights), (np.concatenate(rows), np.concatenate(cols))), (h * w, h * w)
    )
    dist = dijkstra(graph, directed=False, indices=idx[s])
    return float(dist[idx[g]])


@pytest.mark.parametrize("corner_cutting", [False, True])
def test_equals_scipy_dijkstra_on_an_explicit_graph(corner_cutting):
    rng = np.random.default_rng(11 + corner_cutting)
    f = GridAStar(corner_cutting=corner_cutting)
    outcomes = set()
    for _ in range(150):
        m, s, g = _random_case(rng)
        ref = _scipy_cost(m, s, g, corner_cutting)
        res = f.plan(m, m.cell_center(*s), m.cell_center(*g))
        outcomes.add(res.status)
        if math.isinf(ref):
            assert res.status is PlanStatus.NOT_FOUND
        else:
            assert res.cost == pytest.approx(ref, rel=1e-9, abs=1e-12)
    assert outcomes == {PlanStatus.FOUND, PlanStatus.NOT_FOUND}


def test_corner_rule_matters_on_random_maps():
    # The two settings are different problems: corner cutting is never worse, and on
    # maps with obstacles it is sometimes strictly better.
    rng = np.random.default_rng(9)
    strictly = 0
    for _ in range(60):
        m, s, g = _random_case(rng)
        a = GridAStar(corner_cutting=False).plan(m, m.cell_center(*s), m.cell_center(*g))
        b = GridAStar(corner_cutting=True).plan(m, m.cell_center(*s), m.cell_center(*g))
        assert b.cost <= a.cost * (1 + 1e-12)
        strictly += b.cost < a.cost * (1 - 1e-9)
    assert strictly > 5


def test_reused_follower_stays_exact_across_maps():
    # One follower instance asked about a stream of maps (the scout's pattern, and any
    # sweep's) must answer each exactly as a fresh one would: same costs and
    # graph_cost == path_cost, whatever it caches between calls.
    rng = np.random.default_rng(4)
    base = rng.uniform(1, 5, (40, 50))
    # Half blocked (the scout's feasible maps are mostly blocked), with a corridor along
    # row 0 and the last column so that the goal stays reachable.
    t = rng.random((40, 50)) > 0.5
    t[0, :] = t[:, -1] = True
    lower = base.copy()
    lower[rng.random(base.shape) < 0.01] *= 0.5
    opened = t | (rng.random(base.shape) < 0.05)
    lower2 = lower * np.where(rng.random(base.shape) < 0.02, 0.3, 1.0)
    opened2 = opened | (rng.random(base.shape) < 0.02)
    maps = [
        GridMap(base, t, resolution=0.5),
        GridMap(base, t, resolution=0.0625),  # same costs, other resolution
        GridMap(lower, t, resolution=0.0625),  # costs decreased
        GridMap(lower, opened, resolution=0.0625),  # cells opened
        GridMap(lower, opened, resolution=0.5),
        GridMap(lower2, opened2, resolution=0.0625),  # fewer costs and another resolution
        GridMap(base, t, resolution=0.5),  # costs rose again
        GridMap(base, t, resolution=0.5, origin=(3.0, -2.0)),
    ]
    for cc in (False, True):
        reused = GridAStar(corner_cutting=cc)
        for m in maps + maps[::-1]:
            s, g = m.cell_center(0, 0), m.cell_center(39, 49)
            fresh = GridAStar(corner_cutting=cc).plan(m, s, g)
            res = reused.plan(m, s, g)
            assert res.status is fresh.status
            assert res.cost == pytest.approx(fresh.cost, rel=1e-9)
            if res.found:
                assert res.info["graph_cost"] == pytest.approx(res.cost, rel=1e-9)


# -- MovingAI benchmarks (unit cost, no corner cutting) ---------------------------------
def _check_movingai(shared_data, name: str, step: int) -> int:
    m = load_map(shared_data / "movingai" / f"{name}.map")
    scen = read_movingai_scen(shared_data / "movingai" / f"{name}.map.scen")[::step]
    f = make_follower("grid_astar")
    bad = []
    for (sx, sy), (gx, gy), opt in scen:
        res = f.plan(m, (sx + 0.5, sy + 0.5), (gx + 0.5, gy + 0.5))
        if not (res.found and abs(res.cost - opt) <= 1e-6):
            bad.append(((sx, sy), (gx, gy), opt, res.cost))
    assert not bad, f"{len(bad)} of {len(scen)} differ, e.g. {bad[:3]}"
    return len(scen)


def test_movingai_arena2_all_scenarios(shared_data):
    assert _check_movingai(shared_data, "arena2", 1) == 910


def test_movingai_maze512_every_12th_scenario(shared_data):
    # Every 12th of 12,120 spans all length buckets; 1,010 queries take ~10 s.
    assert _check_movingai(shared_data, "maze512-1-0", 12) == 1010


# -- the authors' maps ------------------------------------------------------------------
def test_map_112_optimum_between_the_authors_rrtstar_and_grid_graph(maps_dir):
    am = load_authors_map(maps_dir / "map_112.png")  # native 0.0625 m/cell
    assert am.grid.resolution == 0.0625
    res = make_follower("grid_astar").plan(am.grid, am.start, am.goal)
    rrt, prm = am.meta["optimal_rrt_rov_path_cost"], am.meta["optimal_prm_rov_path_cost"]
    assert (rrt, prm) == (2459.78, 2692.22)
    # A true 8-connected optimum lies below their partial-diagonal grid graph, and above
    # their (near-continuous) RRT* optimum. A flipped map gives 2804.8: outside.
    assert rrt < res.cost < prm
    # Regression snapshot of this code's output (recorded from grid A* itself), not an
    # independent reference: the bracket above and the scipy/MovingAI tests are those.
    assert res.cost == pytest.approx(SNAPSHOT_MAP_112_GRID_OPTIMUM, rel=1e-8)


def test_map_112_at_the_papers_resolution_scales_by_eight(maps_dir):
    native = load_authors_map(maps_dir / "map_112.png")
    paper = load_authors_map(maps_dir / "map_112.png", resolution=0.5)
    f = make_follower("grid_astar")
    a = f.plan(native.grid, native.start, native.goal)
    b = f.plan(paper.grid, paper.start, paper.goal)
    assert b.cost == pytest.approx(8 * a.cost, rel=1e-12)
    assert np.allclose(b.path[[0, -1]], 8 * a.path[[0, -1]])


def test_map_116_closed_box_is_infeasible(maps_dir):
    am = load_authors_map(maps_dir / "map_116.png", resolution=0.5)
    for cc in (False, True):
        res = make_follower("grid_astar", corner_cutting=cc).plan(am.grid, am.start, am.goal)
        assert res.status is PlanStatus.NOT_FOUND and res.status.name == "NOT_FOUND"
        assert res.cost == math.inf and res.path.shape == (0, 2)
        assert "unreachable" in res.info["reason"]
    # Same scene with the box open (map_115) is feasible.
    am = load_authors_map(maps_dir / "map_115.png")
    res = make_follower("grid_astar").plan(am.grid, am.start, am.goal)
    assert am.meta["optimal_rrt_rov_path_cost"] < res.cost < am.meta["optimal_prm_rov_path_cost"]


# -- semantics on hand maps -------------------------------------------------------------
def test_not_found_on_a_walled_off_goal():
    t = np.ones((7, 7), dtype=bool)
    t[2:5, 2] = t[2:5, 4] = t[2, 2:5] = t[4, 2:5] = False  # ring around [3, 3]
    m = GridMap(np.ones((7, 7)), t, resolution=1.0)
    for cc in (False, True):
        res = GridAStar(corner_cutting=cc).plan(m, (0.5, 0.5), (3.5, 3.5))
        assert res.status is PlanStatus.NOT_FOUND and res.cost == math.inf
        assert res.path.shape == (0, 2)
    # Open one wall cell: found, around the ring and in.
    t[3, 4] = True
    res = GridAStar().plan(GridMap(np.ones((7, 7)), t, resolution=1.0), (0.5, 0.5), (3.5, 3.5))
    assert res.found and np.allclose(res.path[-1], (3.5, 3.5))


def test_corner_cutting_on_a_2x2_map():
    # [0,0] free, [0,1] blocked (x in [1, 2), y in [0, 1)), [1,0] and [1,1] free.
    t = np.array([[True, False], [True, True]])
    m = GridMap(np.ones((2, 2)), t, resolution=0.5)
    s, g = (0.25, 0.25), (0.75, 0.75)
    no_cut = GridAStar(corner_cutting=False).plan(m, s, g)
    assert no_cut.cost == pytest.approx(1.0)  # two straight half-metre steps
    assert np.allclose(no_cut.path, [(0.25, 0.25), (0.25, 0.75), (0.75, 0.75)])
    cut = GridAStar(corner_cutting=True).plan(m, s, g)
    assert cut.cost == pytest.approx(0.5 * SQRT2)
    assert np.allclose(cut.path, [s, g])
    # Both orthogonal neighbours blocked: only corner cutting gets through.
    t2 = np.array([[True, False], [False, True]])
    m2 = m.replace(traversable=t2)
    assert GridAStar().plan(m2, s, g).status is PlanStatus.NOT_FOUND
    assert GridAStar(corner_cutting=True).plan(m2, s, g).cost == pytest.approx(0.5 * SQRT2)
    assert GridAStar().options.corner_cutting is False  # the default


def test_edge_cost_uses_both_cell_costs():
    m = GridMap([[1.0, 5.0, 1.0], [1.0, 1.0, 1.0]], resolution=2.0)
    # Through the cost-5 cell: 2 * (1 + 5) / 2 * 2 = 12; around it: 2 * (1+1)/2 * (2 + ...).
    res = GridAStar().plan(m, (1.0, 1.0), (5.0, 1.0))
    via_top = 2.0 * ((1 + 5) / 2 + (5 + 1) / 2)
    around = 2.0 * (SQRT2 * 2)  # two diagonals of cost 1 cells
    assert res.cost == pytest.approx(min(via_top, around))
    assert np.allclose(res.path, [(1.0, 1.0), (3.0, 3.0), (5.0, 1.0)])


def test_path_runs_between_the_containing_cells_centres():
    rng = np.random.default_rng(2)
    m = GridMap(rng.uniform(1, 3, (20, 30)), resolution=0.4, origin=(10.0, -4.0))
    start, goal = (10.01, -3.99), (21.97, 3.93)
    res = GridAStar().plan(m, start, goal)
    assert res.found
    assert tuple(res.path[0]) == m.cell_center(*m.cell_of(*start)) == (10.2, -3.8)
    assert tuple(res.path[-1]) == m.cell_center(*m.cell_of(*goal))
    # The cost is the line integral along the path (tests/reference.py, not path_cost,
    # which scored the path) and the optimum of the explicit 8-connected graph.
    assert res.cost == pytest.approx(grid_line_integral(m, res.path), rel=1e-12)
    ref = _scipy_cost(m, m.cell_of(*start), m.cell_of(*goal), corner_cutting=False)
    assert res.cost == pytest.approx(ref, rel=1e-9)
    steps = np.abs(np.diff(res.path, axis=0)) / m.resolution
    assert np.allclose(steps[(steps > 0.5)], 1.0) and np.all(steps.max(axis=1) > 0.5)
    assert res.planning_time >= 0 and res.info["expansions"] > 0


def test_start_equals_goal_cell():
    m = GridMap(np.full((3, 3), 2.0), resolution=1.0)
    res = GridAStar().plan(m, (1.2, 1.7), (1.9, 1.1))
    assert res.found and res.cost == 0.0
    assert np.array_equal(res.path, [[1.5, 1.5]])


@pytest.mark.parametrize(
    ("start", "goal", "needle"),
    [
        ((-0.1, 0.5), (2.5, 2.5), "start: point (-0.1, 0.5) is outside the map"),
        ((0.5, 0.5), (3.0, 2.5), "goal: point (3, 2.5) is outside the map"),
        ((1.5, 1.5), (2.5, 2.5), "start (1.5, 1.5) is in blocked cell [1, 1]"),
        ((0.5, 0.5), (1.2, 1.8), "goal (1.2, 1.8) is in blocked cell [1, 1]"),
        ((math.nan, 0.5), (2.5, 2.5), "start (nan, 0.5) is not finite"),
        ((0.5, 0.5), (math.inf, 2.5), "goal (inf, 2.5) is not finite"),
        ((0.5,), (2.5, 2.5), "start must be a pair of numbers"),
        ("ab", (2.5, 2.5), "start must be a pair of numbers"),
    ],
)
def test_bad_requests_raise_planning_error(start, goal, needle):
    t = np.ones((3, 3), dtype=bool)
    t[1, 1] = False
    m = GridMap(np.ones((3, 3)), t, resolution=1.0)
    with pytest.raises(PlanningError) as e:
        GridAStar().plan(m, start, goal)
    assert needle in str(e.value)


def test_plan_needs_a_grid_map():
    with pytest.raises(PlanningError, match="grid must be a GridMap, got ndarray"):
        GridAStar().plan(np.ones((3, 3)), (0.5, 0.5), (1.5, 1.5))


def test_bad_option_value():
    with pytest.raises(PlanningError, match="corner_cutting must be True or False, got 'yes'"):
        GridAStar(corner_cutting="yes")
    assert repr(GridAStar(corner_cutting=True)) == "GridAStar(corner_cutting=True)"


def test_a_window_hint_is_flooded_in_the_background_to_the_same_field():
    """A c_max-style hint (a window lowered below the view) starts its flood in a worker
    thread; the field a query then reads is the flood's bit for bit, the answers are a
    planner's that floods it itself, and copies of the planner hold the field. (The
    c_min hints' repairs run there too: tests/planners/test_field_repair.py.)"""
    import copy
    import pickle
    from concurrent.futures import Future
    from functools import partial as bind

    from scoutplan.planners import _grid_search as gs
    from scoutplan.planners import grid_astar as ga
    from tests.planners.test_field_repair import random_partial_map

    partial, start, goal = random_partial_map(3, 50, 70)
    partial.reveal(0, 12, 0, 12)
    hinted = partial.optimistic_bound(4.0, (5, 30, 5, 40), 1.0)
    planner = GridAStar()
    planner.hint_lower_bound(hinted, goal)
    assert isinstance(planner._fields[0][2], Future)
    copied = copy.deepcopy(planner)
    pickled = pickle.loads(pickle.dumps(planner))
    partial.reveal(10, 20, 10, 25)  # part of the window: the hint still bounds the map
    query = partial.optimistic(4.0)
    res = planner.plan(query, start, goal)
    flood = gs.padded_cost_to_go(hinted.cost, 49, 69, False, 0.5)
    for p in (planner, copied, pickled):
        assert np.array_equal(p._fields[0][2], flood)
    own = GridAStar()  # floods on demand, on this thread
    base, key = ga._base(hinted), ((49, 69), 0.5)
    own._fields = [(base, key, None, bind(own._field_of, base, key))]
    ref = own.plan(query, start, goal)
    assert res.cost == ref.cost and np.array_equal(res.path, ref.path)
    assert res.cost == copied.plan(query, start, goal).cost


def test_the_background_pool_is_new_in_a_forked_child(monkeypatch):
    """A forked process has no worker thread: it must not reuse its parent's pool."""
    from scoutplan.planners import grid_astar as ga

    pool = ga._background()
    assert ga._background() is pool
    monkeypatch.setattr(ga.os, "getpid", lambda: -1)
    child = ga._background()
    assert child is not pool
    assert child.submit(lambda: 7).result(timeout=10) == 7
