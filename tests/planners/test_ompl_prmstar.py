"""OMPL PRM*: the roadmap, its exact incremental re-weighting, the query, reuse, seeds.

Budgets are milestone counts (fast and deterministic); no test asserts on wall time.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

import scoutplan as sp
from scoutplan.maps import _BORDER_EPS
from scoutplan.planners.ompl_base import run_guarded, segment_cost
from scoutplan.planners.ompl_prmstar import (
    OMPLPRMStar,
    PRMStarOptions,
    Roadmap,
)
from scoutplan.planners.roadmap_kernels import segment_blocks, uniform_blocks

REPO = Path(__file__).resolve().parents[2]
N = 1500  # milestones


def _map(h: int = 40, w: int = 40, r: float = 0.5):
    i, j = np.mgrid[0:h, 0:w]
    cost = 1.0 + (1 + np.sin(i / 4.0) * np.cos(j / 6.0))
    trav = np.ones((h, w), dtype=bool)
    trav[5:h, w // 2] = False
    m = sp.GridMap(cost, trav, resolution=r, origin=(1.0, -2.0))
    return m, m.cell_center(h - 3, 2), (m.origin[0] + (w - 2.3) * r, m.origin[1] + 3.7 * r)


def _prm(**kw) -> OMPLPRMStar:
    return sp.make_follower("ompl_prmstar", **{"iterations": N, "seed": 0, **kw})


@pytest.fixture(scope="module")
def roadmap() -> tuple[Roadmap, sp.GridMap]:
    m, _, _ = _map()
    rm = _prm().build_roadmap(m)
    assert isinstance(rm, Roadmap)
    return rm, m


# -- options ----------------------------------------------------------------------------
@pytest.mark.parametrize(
    "bad",
    [
        {"iterations": 0},
        {"time_limit": -2},
        {"reuse": "no"},
        {"max_milestones": 1},
        {"connect_k": 0},
        {"weight_cache": 0},
        {"seed": 1.5},
        {"guard": None},
    ],
)
def test_bad_options_raise_planning_error(bad):
    with pytest.raises(sp.PlanningError):
        sp.make_follower("ompl_prmstar", **bad)


def test_defaults():
    o = PRMStarOptions()
    assert o.time_limit is None and o.iterations == PRMStarOptions.default_iterations == 16000
    assert o.reuse and o.simplify and o.guard == "subprocess"
    assert sp.make_follower("ompl_prmstar").reproducible
    assert not sp.make_follower("ompl_prmstar", time_limit=0.3).reproducible


# -- the roadmap ------------------------------------------------------------------------
def test_roadmap_is_prmstar_shaped(roadmap):
    rm, m = roadmap
    assert rm.n == N
    assert (rm.ea < rm.eb).all() and rm.eb.max() < rm.n
    xmin, ymin, xmax, ymax = m.bounds
    assert (rm.xy[:, 0] >= xmin).all() and (rm.xy[:, 0] <= xmax).all()
    assert (rm.xy[:, 1] >= ymin).all() and (rm.xy[:, 1] <= ymax).all()
    # Milestone i is joined to its ceil((e + e/2) ln(i + 1)) nearest predecessors.
    expected = sum(min(i, math.ceil((math.e * 1.5) * math.log(i + 1))) for i in range(1, N))
    assert abs(rm.m - expected) <= 3
    # Geometric: weights are finite exactly where the straight edge avoids blocked cells.
    w = rm.full_weights(m)
    assert np.isinf(w).any() and np.isfinite(w).any()


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**16), frac=st.sampled_from([0.001, 0.01, 0.1, 0.6]))
def test_incremental_weights_equal_weights_from_scratch(roadmap, seed, frac):
    rm, m = roadmap
    rng = np.random.default_rng(seed)
    cost = m.cost.copy()
    trav = m.traversable.copy()
    for _ in range(3):  # a sequence of maps, as a scout reveals cells
        change = rng.random(m.shape) < frac
        cost = np.where(change, rng.uniform(0.5, 9.0, m.shape), cost)
        flip = change & (rng.random(m.shape) < 0.3)
        trav = np.where(flip, ~trav, trav)
        cost = np.where(trav, np.where(np.isfinite(cost), cost, 1.0), np.inf)
        new = m.replace(cost=np.where(trav, cost, 1.0), traversable=trav)
        w, _ = rm.weights(new, keep=2)
        assert np.array_equal(w, rm.full_weights(new))


def test_edges_are_omplprmstar_edges():
    """The roadmap's edges are derived from OMPL's milestones (roadmap_job grows them
    with PRM and one neighbour); OMPL's own PRMstar, grown with the same seed, must give
    the same milestones in the same order and exactly the same edges."""
    m, _, _ = _map()
    seed = 3
    rm = _prm(iterations=2500).build_roadmap(m, seed=seed)
    payload = {"shape": m.shape, "resolution": m.resolution, "origin": m.origin,
               "seed": seed, "iterations": 2500}
    out = run_guarded("scoutplan.planners.ompl_prmstar:native_roadmap_job", (payload,), 120.0)
    assert out.ok, out.detail
    native = out.value
    assert np.array_equal(native["xy"], rm.xy)
    ours = set(zip(rm.ea.tolist(), rm.eb.tolist(), strict=True))
    theirs = {tuple(e) for e in native["edges"].tolist()}
    assert len(ours) == rm.m and ours == theirs


def test_uniform_blocks_are_weighted_by_length(roadmap):
    """Edges over blocks of one cost get cost * length without walking their cells: the
    same integral as segment_cost's (to rounding), and the same either way a map comes."""
    rm, m = roadmap
    cost = m.cost.copy()
    cost[:, : m.shape[1] // 2 - 1] = 2.5  # a uniform half, away from the wall
    uni = m.replace(cost=np.where(m.traversable, cost, 1.0))
    w = rm.full_weights(uni)
    ref = np.array([
        segment_cost(uni.cost, *rm.uv[a], *rm.uv[b], _BORDER_EPS) * uni.resolution
        for a, b in zip(rm.ea, rm.eb, strict=True)
    ])
    fin = np.isfinite(ref)
    assert np.array_equal(fin, np.isfinite(w))
    np.testing.assert_allclose(w[fin], ref[fin], rtol=1e-12)
    west = (rm.uv[rm.ea, 0] < m.shape[1] // 2 - 9) & (rm.uv[rm.eb, 0] < m.shape[1] // 2 - 9)
    assert west.sum() > 100
    np.testing.assert_allclose(
        w[west], 2.5 * uni.resolution * np.hypot(*(rm.uv[rm.ea] - rm.uv[rm.eb]).T)[west],
        rtol=1e-12)


@pytest.mark.parametrize("h, w, block", [(40, 40, 8), (37, 45, 8), (33, 20, 4), (5, 3, 8)])
def test_uniform_blocks_against_numpy(h, w, block):
    rng = np.random.default_rng(h * w)
    c = np.where(rng.random((h, w)) < 0.9, 2.0, rng.uniform(1, 3, (h, w)))
    c[:8, :8] = np.inf  # blocked: never uniform
    c[8:16, :8] = 1.5
    nbh, nbw = -(-h // block), -(-w // block)
    tiles = np.pad(c, ((0, nbh * block - h), (0, nbw * block - w)), mode="edge").reshape(
        nbh, block, nbw, block)
    lo, hi = tiles.min(axis=(1, 3)), tiles.max(axis=(1, 3))
    ref = np.where((lo == hi) & np.isfinite(lo), lo, np.nan).ravel()
    assert np.array_equal(uniform_blocks(c, block), ref, equal_nan=True)


def _rising(m, rng, steps):
    """Maps whose costs only rise, as a scout's c_min maps do."""
    cost = np.where(m.traversable, m.cost, np.inf)
    for _ in range(steps):
        i, j = rng.integers(0, m.shape[0] - 8), rng.integers(0, m.shape[1] - 8)
        patch = cost[i : i + 8, j : j + 8]
        cost[i : i + 8, j : j + 8] = patch * rng.uniform(1.0, 4.0)
        if rng.random() < 0.3:
            cost[i + 3 : i + 5, j : j + 8] = np.inf
        yield m.replace(cost=np.where(np.isfinite(cost), cost, 1.0),
                        traversable=np.isfinite(cost))


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**16))
def test_cost_to_goal_hints_change_no_answer(seed):
    """With hints (a field from a map the queries bound from above) every answer is
    the one the plain A* finds, and a hint the queries undercut is not used."""
    m, start, goal = _map()
    rng = np.random.default_rng(seed)
    hinted, plain = _prm(simplify=False), _prm(simplify=False)
    hinted.hint_lower_bound(m, goal)
    used = 0
    for grid in _rising(m, rng, 6):
        a, b = hinted.plan(grid, start, goal), plain.plan(grid, start, goal)
        assert a.found == b.found
        if a.found:
            assert a.info["graph_cost"] == pytest.approx(b.info["graph_cost"], rel=1e-12)
        used += a.info["heuristic"] == "cost_to_goal"
        if rng.random() < 0.5:
            hinted.hint_lower_bound(grid, goal)
    assert used > 0
    # A broken promise: the next map is cheaper than the hinted one.
    hinted.hint_lower_bound(grid, goal)
    cheap = m.replace(cost=np.where(m.traversable, m.cost * 0.5 + 0.5, 1.0))
    a, b = hinted.plan(cheap, start, goal), plain.plan(cheap, start, goal)
    assert a.info["heuristic"] == "c_min_distance"
    assert a.info["graph_cost"] == pytest.approx(b.info["graph_cost"], rel=1e-12)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**16))
def test_lazy_weights_are_the_weights_and_give_the_same_answers(roadmap, seed):
    """Lazily weighed edges (NaN until a search reaches them) hold exactly the eager
    weights once computed, and the queries' answers are those on the eager weights."""
    rm, m = roadmap
    twin = rm.share()
    _, start, goal = _map()
    rng = np.random.default_rng(seed)
    for grid in _rising(m, rng, 4):
        w, uniform, _ = twin.lazy_weights(grid, keep=2)
        lazy_path, lazy_info = twin.query(grid, w, start, goal, 20, None, uniform)
        full = rm.full_weights(grid)
        done = ~np.isnan(w)
        assert done.any() and np.array_equal(w[done], full[done])
        path, info = rm.query(grid, full, start, goal, 20)
        assert lazy_info["graph_cost"] == info["graph_cost"]
        assert (lazy_path is None) == (path is None)


def test_same_options_and_seed_share_one_roadmap():
    """A second instance with the same budget and seed (an episode's known-map reference
    and its follower) takes the roadmap the first built; a time limit builds anew."""
    m, start, goal = _map()
    a = _prm(seed=11).plan(m, start, goal)
    b = _prm(seed=11).plan(m, start, goal)
    assert not a.info["roadmap_shared"] and b.info["roadmap_shared"]
    assert a.cost == b.cost and np.array_equal(a.path, b.path)
    timed = sp.make_follower("ompl_prmstar", time_limit=0.3, seed=11)
    assert not timed.plan(m, start, goal).info["roadmap_shared"]


_c = st.floats(-1.0, 11.0, allow_nan=False) | st.integers(-1, 11).map(float)


@settings(max_examples=150, deadline=None)
@given(u0=_c, v0=_c, u1=_c, v1=_c, block=st.sampled_from([1, 2, 3, 8]))
def test_block_incidence_covers_every_cell_the_integral_reads(u0, v0, u1, v1, block):
    h = w = 10
    base = np.full((h, w), 2.0)
    nbw = nbh = -(-h // block)
    out = np.empty(4096, dtype=np.int64)
    k = segment_blocks(u0 / block, v0 / block, u1 / block, v1 / block, nbw, nbh, out, 0)
    listed = set(out[:k].tolist())
    c0 = segment_cost(base, u0, v0, u1, v1, _BORDER_EPS)
    for i in range(h):
        for j in range(w):
            pert = base.copy()
            pert[i, j] = 7.0
            if segment_cost(pert, u0, v0, u1, v1, _BORDER_EPS) != c0:
                assert (i // block) * nbw + j // block in listed, (i, j)


def test_query_equals_dijkstra_on_the_joined_graph(roadmap):
    rm, m = roadmap
    _, start, goal = _map()
    w = rm.full_weights(m)
    k = 20
    path, info = rm.query(m, w, start, goal, k)
    s_nb, s_w = rm.connect(m, start, k)
    g_nb, g_w = rm.connect(m, goal, k)
    n = rm.n
    fin = np.isfinite(w)
    rows = np.concatenate((rm.ea[fin], np.full(s_nb.size, n), g_nb))
    cols = np.concatenate((rm.eb[fin], s_nb, np.full(g_nb.size, n + 1)))
    vals = np.concatenate((w[fin], s_w, g_w))
    g = coo_matrix((vals, (rows, cols)), shape=(n + 2, n + 2)).tocsr()
    ref = dijkstra(g, directed=False, indices=n)[n + 1]
    assert info["graph_cost"] == pytest.approx(ref, rel=1e-12)
    assert path is not None and sp.path_cost(m, path) == pytest.approx(ref, rel=1e-9)


# -- planning ---------------------------------------------------------------------------
def test_finds_a_path_from_exactly_start_to_exactly_goal():
    from reference import grid_line_integral  # tests/: not importable in the children

    m, start, goal = _map()
    r = _prm(simplify=False).plan(m, start, goal)
    assert r.found and tuple(r.path[0]) == start and tuple(r.path[-1]) == goal
    assert r.cost == pytest.approx(grid_line_integral(m, r.path), rel=1e-12)
    assert r.cost == pytest.approx(r.info["graph_cost"], rel=1e-9)
    simp = _prm().plan(m, start, goal)
    assert simp.cost <= r.cost


def test_reuse_reweights_instead_of_rebuilding_and_is_history_free():
    m, start, goal = _map()
    f = _prm()
    a = f.plan(m, start, goal)
    assert a.info["roadmap_reused"] is False and "build" in a.info
    b = f.plan(m, start, goal)
    assert b.info["roadmap_reused"] is True and b.info["reweighted_edges"] == 0
    assert np.array_equal(a.path, b.path)
    # Reveal a patch: costs go up and a few cells get blocked.
    cost = m.cost.copy()
    trav = m.traversable.copy()
    cost[8:20, 4:16] = 3.7
    trav[12:14, 6:12] = False
    m2 = m.replace(cost=np.where(trav, cost, 1.0), traversable=trav)
    c = f.plan(m2, start, goal)
    assert c.info["roadmap_reused"] and 0 < c.info["reweighted_edges"] < c.info["edges"]
    fresh = _prm().plan(m2, start, goal)
    assert np.array_equal(c.path, fresh.path) and c.cost == fresh.cost


def test_cells_that_open_and_close_are_followed():
    m, start, goal = _map()
    trav = m.traversable.copy()
    trav[0:5, m.shape[1] // 2] = False  # close the gap: no way across
    closed = m.replace(traversable=trav)
    f = _prm()
    assert not f.plan(closed, start, goal).found
    r = f.plan(m, start, goal)  # open again: the geometric roadmap has edges there
    assert r.found and r.info["roadmap_reused"]
    assert not f.plan(closed, start, goal).found


def test_alternating_maps_stay_incremental():
    m, start, goal = _map()
    cost = m.cost.copy()
    cost[20:40, 0:20] = 5.0
    other = m.replace(cost=np.where(m.traversable, cost, 1.0))
    f = _prm(weight_cache=2)
    f.plan(m, start, goal)
    f.plan(other, start, goal)
    again = f.plan(m, start, goal)  # equal to a cached map: nothing to re-weight
    assert again.info["reweighted_edges"] == 0 and again.info["changed_cells"] == 0


def test_no_reuse_builds_every_time():
    m, start, goal = _map()
    f = _prm(reuse=False)
    assert not f.plan(m, start, goal).info["roadmap_reused"]
    assert not f.plan(m, start, goal).info["roadmap_reused"]
    assert f.roadmap is None


def test_a_new_geometry_gets_a_new_roadmap():
    m, start, goal = _map()
    f = _prm()
    f.plan(m, start, goal)
    m2, s2, g2 = _map(h=30, w=44)
    r = f.plan(m2, s2, g2)
    assert r.info["roadmap_reused"] is False and f.roadmap.geometry[0] == (30, 44)


def test_time_budget_and_milestone_cap():
    m, start, goal = _map()
    r = sp.make_follower("ompl_prmstar", time_limit=0.3, max_milestones=800, seed=0).plan(
        m, start, goal
    )
    assert r.info["milestones"] <= 800 and r.info["build"]["grow_time"] > 0


def test_a_build_leaves_the_process_wide_time_model_alone():
    """Issue 11: a time-limited roadmap must not depend on the builds before it in the
    process, so no build may refit the module's copy-out model (the old code refitted it
    after any build of 200k edges or more)."""
    from scoutplan.planners import ompl_prmstar

    before = dict(ompl_prmstar._COST_MODEL)
    m, start, goal = _map()
    r = sp.make_follower("ompl_prmstar", iterations=12000, seed=0).plan(m, start, goal)
    assert r.info["edges"] >= 200_000
    assert dict(ompl_prmstar._COST_MODEL) == before
    with pytest.raises(TypeError):
        ompl_prmstar._COST_MODEL["kappa"] = 1.0  # type: ignore[index]


_CHILD = """
import json, scoutplan as sp
import tests.planners.test_ompl_prmstar as t
m, s, g = t._map()
r = t._prm(seed=7).plan(m, s, g)
print(json.dumps({"cost": r.cost, "path": r.path.tolist()}))
"""


def test_same_seed_same_path_in_a_fresh_process():
    m, start, goal = _map()
    here = _prm(seed=7).plan(m, start, goal)
    p = subprocess.run(
        [sys.executable, "-c", _CHILD], cwd=REPO, capture_output=True, text=True, timeout=300
    )
    assert p.returncode == 0, p.stderr
    there = json.loads(p.stdout)
    assert there["cost"] == here.cost and there["path"] == here.path.tolist()
    assert p.stderr == ""
    other = _prm(seed=8).plan(m, start, goal)
    assert not np.array_equal(other.path, here.path)


@pytest.mark.parametrize("target, detail", [
    ("hang_holding_the_gil", "stopped at the guard timeout"),
    ("hang_ignoring_sigalrm", "killed after"),
])
def test_the_guard_stops_a_hanging_call_and_keeps_serving(target, detail):
    # Deliberate hangs: the guard must report a timeout (either by the worker's SIGALRM
    # or by the parent's kill) and serve the next call; it can only pass by stopping it.
    out: dict = {}
    th = threading.Thread(
        target=lambda: out.update(
            r=run_guarded(f"tests.planners._hangs:{target}", (), 2.0)),
        daemon=True,
    )
    th.start()
    th.join(120)
    assert not th.is_alive(), "the guard did not return"
    assert out["r"].status == "timeout" and detail in out["r"].detail
    assert run_guarded("math:sqrt", (16.0,), 10.0).value == 4.0


def test_prmstar_path_is_near_the_exact_optimum():
    """Against an outside reference: scikit-image's MCP_Geometric on the same map.

    MCP_Geometric's 8-connected optimum charges a move ``d * (c_a + c_b) / 2``, exactly
    our line integral along the centre-to-centre segment, so it is the cost of a real
    path: an upper bound on the any-angle optimum that PRM* converges to (8-connected
    paths zig-zag). Measured on this map: PRM* at 0.979-0.982 of the MCP cost over seeds
    0-4 at 1500 and 3000 milestones, grid A* (no corner cutting) at 1.0016. PRM* must
    beat the 8-connected optimum by at least 0.5 % (a margin of 1.3 % over the worst
    measured seed) and stay above the straight-line bound c_min * distance.
    """
    graph = pytest.importorskip("skimage.graph")
    m, start, goal = _map()
    # Ends at cell centres, so that both planners solve the same problem.
    start, goal = m.cell_center(*m.cell_of(*start)), m.cell_center(*m.cell_of(*goal))
    (si, sj), (gi, gj) = m.cell_of(*start), m.cell_of(*goal)
    mcp = graph.MCP_Geometric(np.where(m.traversable, m.cost, np.inf), fully_connected=True)
    costs, _ = mcp.find_costs([(si, sj)], [(gi, gj)])
    reference = float(costs[gi, gj]) * m.resolution
    r = _prm(iterations=3000).plan(m, start, goal)
    assert r.found
    assert r.cost <= reference * 0.995
    assert r.cost >= m.c_min * math.dist(start, goal)
