"""The paper's guarantees, checked against a reference we did not write.

On termination an episode is OPTIMAL or INFEASIBLE (no budget given), and then right:
OPTIMAL costs equal the optimum of the fully known map computed by scipy's csgraph
Dijkstra on an 8-neighbour graph built here (or scikit-image's MCP_Geometric when
corners may be cut); INFEASIBLE happens exactly when that reference finds no path.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from skimage.graph import MCP_Geometric

import scoutplan as sp
from scoutplan.core import episode as episode_mod
from scoutplan.core.episode import RUN_METADATA, EpisodeStatus

PAPER_MAPS = ["map_102", "map_112", "map_115", "map_116", "map_122"]


def reference_optimum(grid: sp.GridMap, start, goal, corner_cutting: bool = False) -> float:
    """8-connected optimum between the cells holding start and goal, by scipy csgraph."""
    h, w = grid.shape
    si, sj = grid.cell_of(*start)
    gi, gj = grid.cell_of(*goal)
    if corner_cutting:
        c = np.where(grid.traversable, grid.cost, -1.0)
        mcp = MCP_Geometric(c, fully_connected=True)
        cum, _ = mcp.find_costs([(si, sj)], [(gi, gj)])
        return float(cum[gi, gj]) * grid.resolution
    free = grid.traversable
    cost = np.where(free, grid.cost, 0.0)
    idx = np.arange(h * w).reshape(h, w)
    rows, cols, vals = [], [], []
    r = grid.resolution
    for di, dj in [(0, 1), (1, 0), (1, 1), (1, -1)]:
        a = (slice(0, h - di), slice(max(0, -dj), w - max(0, dj)))
        b = (slice(di, h), slice(max(0, dj), w - max(0, -dj)) if dj >= 0 else slice(0, w + dj))
        if dj < 0:
            a = (slice(0, h - di), slice(1, w))
            b = (slice(di, h), slice(0, w - 1))
        ok = free[a] & free[b]
        d = math.hypot(di, dj)
        if di and dj:  # no squeezing past a blocked orthogonal neighbour
            if dj > 0:
                ok &= free[0 : h - 1, 1:w] & free[1:h, 0 : w - 1]
            else:
                ok &= free[0 : h - 1, 0 : w - 1] & free[1:h, 1:w]
        rows.append(idx[a][ok])
        cols.append(idx[b][ok])
        vals.append(r * d * (cost[a][ok] + cost[b][ok]) / 2)
    n = h * w
    g = coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsr()
    dist = dijkstra(g, directed=False, indices=si * w + sj)
    return float(dist[gi * w + gj])


def check_guarantees(scene: sp.Scene, res: sp.EpisodeResult, corner_cutting=False) -> None:
    ref = reference_optimum(scene.grid, scene.start, scene.goal, corner_cutting)
    assert res.status in (EpisodeStatus.OPTIMAL, EpisodeStatus.INFEASIBLE)
    if math.isinf(ref):
        assert res.status is EpisodeStatus.INFEASIBLE
        assert res.tau_first is None and res.tau_opt is None
        assert math.isinf(res.follower_cost)
    else:
        assert res.status is EpisodeStatus.OPTIMAL  # complete: never a wrong INFEASIBLE
        assert res.follower_cost == pytest.approx(ref, rel=1e-9)
        assert res.optimal_cost == pytest.approx(ref, rel=1e-9)
        assert sp.path_cost(scene.grid, res.follower_path) == pytest.approx(ref, rel=1e-9)
        assert res.tau_first <= res.tau_opt <= res.tau_term
        # The authors' looser readings of tau* come no later than the exact one.
        assert res.tau_first <= res.tau_opt_5pct <= res.tau_opt_1pct <= res.tau_opt
    assert 0.0 < res.coverage <= 1.0
    assert 0.0 < res.reachable_coverage <= 1.0
    # Bounds never cross, and the lower bound never exceeds the true optimum.
    for e in res.history:
        if e["ub"] is not None:
            assert e["ub"] >= ref * (1 - 1e-9)
        if e["lb"] is not None and not math.isinf(ref):
            assert e["lb"] <= ref * (1 + 1e-9)


# -- the authors' maps -----------------------------------------------------------------
@pytest.fixture(scope="module")
def paper_runs(maps_dir):
    runs = {}
    for name in PAPER_MAPS:
        scene = sp.load_scene(f"paper:{name}", maps_dir=maps_dir)
        runs[name] = (scene, sp.scout(scene, method="path_aware", follower="grid_astar", seed=0))
    return runs


@pytest.mark.parametrize("name", PAPER_MAPS)
def test_paper_maps_guarantees(paper_runs, name):
    scene, res = paper_runs[name]
    check_guarantees(scene, res)


def test_closed_box_is_infeasible_with_little_coverage(paper_runs):
    _, res = paper_runs["map_116"]
    assert res.status is EpisodeStatus.INFEASIBLE
    assert res.coverage <= 0.25  # paper: 18 %


def test_open_box_is_optimal(paper_runs):
    _, res = paper_runs["map_115"]
    assert res.status is EpisodeStatus.OPTIMAL


def test_open_box_coverage(paper_runs):
    """Mean coverage over seeds 0-4 at most 0.30 (paper: about 16 % of the free space).
    Measured over seeds 0-19: mean 0.288, 16 of 20 runs <= 0.30, max 0.321; every
    run is checked against the reference as well."""
    scene, first = paper_runs["map_115"]
    runs = [first] + [sp.scout(scene, method="path_aware", seed=s) for s in range(1, 5)]
    for res in runs:
        check_guarantees(scene, res)
    assert np.mean([r.coverage for r in runs]) <= 0.30


def test_map_112_times_and_coverage(paper_runs):
    _, res = paper_runs["map_112"]
    assert res.status is EpisodeStatus.OPTIMAL
    assert res.tau_first <= res.tau_opt <= res.tau_term
    assert res.coverage <= 0.80  # paper mean: 0.77


# -- random small scenes (hypothesis) -------------------------------------------------
SMALL = dict(altitude=3.0, extension_range=8.0, rewire_range=8.5, min_node_distance=1.5,
             samples_per_step=15)


@st.composite
def small_scenes(draw):
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    h, w = draw(st.integers(12, 36)), draw(st.integers(12, 36))
    res = draw(st.sampled_from([0.25, 0.5, 1.0]))
    ratio = draw(st.sampled_from([1.0, 2.0, 8.0]))
    cost = rng.uniform(1.0, ratio, (h, w))
    trav = rng.random((h, w)) > draw(st.sampled_from([0.0, 0.15, 0.3]))
    if draw(st.booleans()):  # a wall, sometimes with a gap: infeasible cases included
        col = int(rng.integers(2, w - 2))
        trav[:, col] = False
        if draw(st.booleans()):
            trav[int(rng.integers(0, h)), col] = True
    trav[0, 0] = trav[-1, -1] = True
    grid = sp.GridMap(cost, trav, resolution=res)
    scene = sp.Scene("random", grid, grid.cell_center(0, 0), grid.cell_center(h - 1, w - 1))
    scale = res / 0.5
    opts = {k: (v * scale if isinstance(v, float) else v) for k, v in SMALL.items()}
    return scene, opts, draw(st.integers(0, 1000)), draw(st.sampled_from(["paper", "goal_seen"]))


@settings(max_examples=77, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_scenes(), st.sampled_from([
    ("path_aware", {}),
    ("path_aware", {"route": "lanes"}),
    ("path_aware", {"route": "legs"}),
    ("exploration", {"route": "lanes"}),
    ("path_aware_eq7", {"route": "tree", "reveal_penalty": 0.0}),
    ("path_aware", {"sample_space": "observed"}),
    ("path_aware", {"defer_c_max": False}),
    ("path_aware", {"replan": "step"}),
    ("path_aware", {"replan": "frame"}),
    ("proof_aware", {}),
    ("proof_aware", {"route": "tree", "reveal_penalty": 0.0}),
    ("proof_aware", {"route": "lanes"}),
    ("proof_aware", {"route": "legs"}),
    ("proof_aware", {"route": "direct", "reveal_penalty": 2.0}),
    ("path_aware", {"route": "band"}),
    ("oracle", {}),
]))
def test_random_scenes_terminate_right(case, variant):
    scene, opts, seed, rule = case
    method, extra = variant
    res = sp.scout(scene, method=method, seed=seed, switch_rule=rule, **opts, **extra)
    check_guarantees(scene, res)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_scenes(), st.sampled_from(["exploration", "goal_aware", "cost_aware",
                                        "frontier_cost", "lawnmower"]))
def test_baselines_terminate_right(case, method):
    scene, opts, seed, _ = case
    check_guarantees(scene, sp.scout(scene, method=method, seed=seed, **opts))


def test_corner_cutting_follower_against_mcp():
    rng = np.random.default_rng(5)
    cost = rng.uniform(1, 6, (30, 40))
    trav = rng.random((30, 40)) > 0.2
    trav[0, 0] = trav[-1, -1] = True
    grid = sp.GridMap(cost, trav, resolution=0.5)
    scene = sp.Scene("cc", grid, grid.cell_center(0, 0), grid.cell_center(29, 39))
    res = sp.scout(scene, follower_options={"corner_cutting": True}, seed=1, **SMALL)
    check_guarantees(scene, res, corner_cutting=True)


# -- determinism, budget, bad input -----------------------------------------------------
def _without_wall_time(res: sp.EpisodeResult) -> str:
    d = res.to_dict()
    d.pop("wall_time_s")
    d.pop("timings")
    return json.dumps(d, sort_keys=True)


def test_same_seed_same_json():
    scene = sp.load_scene("mars:4?size=160x120")
    a = sp.scout(scene, seed=3)
    b = sp.scout(scene, seed=3)
    assert _without_wall_time(a) == _without_wall_time(b)
    c = sp.scout(scene, seed=4)
    assert _without_wall_time(a) != _without_wall_time(c)


def test_max_time_without_a_budget_is_named_as_such():
    scene = sp.load_scene("mars:4?size=160x120")
    res = sp.scout(scene, seed=0, max_time=3.0)
    assert res.status is EpisodeStatus.MAX_TIME_REACHED
    assert res.tau_term is None and res.sim_time_s == pytest.approx(3.0)
    assert res.coverage < 1.0
    assert res.to_dict(arrays=False)["status"] == "MAX_TIME_REACHED"


def test_budget_exhausted():
    scene = sp.load_scene("mars:4?size=160x120")
    full = sp.scout(scene, seed=0)
    assert full.tau_term > 10
    res = sp.scout(scene, seed=0, budget=5.0)
    assert res.status is EpisodeStatus.BUDGET_EXHAUSTED
    assert res.tau_term is None
    assert res.sim_time_s == pytest.approx(5.0)
    assert res.coverage < full.coverage


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"method": "path_awre"}, "did you mean 'path_aware'"),
        ({"follower": "grid_astr"}, "did you mean 'grid_astar'"),
        ({"seed": -1}, "seed must be an integer"),
        ({"budget": 0}, "budget must be"),
        ({"v_maxx": 3}, "did you mean 'v_max'"),
        ({"a_max": -1.0}, "a_max must be"),
        ({"switch_rule": "never"}, "switch_rule"),
        ({"defer_c_max": 1}, "defer_c_max must be true or false"),
        ({"replan": "always"}, "replan must be 'auto', 'hold', 'frame' or 'step'"),
        ({"route": "zigzag"}, "route must be"),
    ],
)
def test_bad_episode_input(kwargs, message):
    scene = sp.load_scene("mars:4?size=160x120")
    with pytest.raises(ValueError, match=message):
        sp.scout(scene, **kwargs)


# -- a follower that is not complete ------------------------------------------------------
class _Flaky(sp.FollowerPlanner):
    """Grid A* that, like a sampling planner on a short budget, sometimes finds nothing."""

    name = "flaky_astar"
    capabilities = sp.Capabilities(optimal=True, complete=False, deterministic=False)

    def __init__(self, seed: int = 0, miss: float = 0.4) -> None:
        # Corner cutting on: the follower's moves are then exactly the 8-connected
        # chains the verdict's own connectivity proof looks at.
        self.inner = sp.make_follower("grid_astar", corner_cutting=True)
        self.rng = np.random.default_rng(seed)
        self.miss = miss

    def _plan(self, grid, start, goal):
        if self.rng.random() < self.miss:
            return None, {"reason": "budget exhausted"}
        res = self.inner.plan(grid, start, goal)
        return (res.path if res.found else None), dict(res.info)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_scenes())
def test_an_incomplete_followers_misses_never_prove_infeasibility(case):
    scene, opts, seed, rule = case
    res = sp.scout(scene, follower=_Flaky(seed), seed=seed, switch_rule=rule, **opts)
    ref = reference_optimum(scene.grid, scene.start, scene.goal, corner_cutting=True)
    if res.status is EpisodeStatus.EXPLORED_NO_VERDICT:
        # The follower's last plans missed after everything was seen: no verdict, and
        # above all no false one. Only an incomplete follower can end so.
        assert res.coverage == 1.0 and res.tau_term is None
    elif math.isinf(ref):
        assert res.status is EpisodeStatus.INFEASIBLE
    else:
        assert res.status is EpisodeStatus.OPTIMAL
        assert res.follower_cost == pytest.approx(ref, rel=1e-9)


def test_an_incomplete_follower_on_a_diagonal_squeeze_stops_unproven():
    """Start and goal joined only through a corner: a follower that may not cut corners
    and is not complete cannot prove infeasibility; the episode ends when all is seen."""
    trav = np.ones((12, 12), bool)
    trav[6, :] = False
    trav[:, 6] = False
    trav[5, 5] = trav[6, 6] = True  # ... except one diagonal squeeze
    trav[5, 6] = trav[6, 5] = False
    grid = sp.GridMap(np.ones((12, 12)), trav, resolution=1.0)
    scene = sp.Scene("squeeze", grid, grid.cell_center(0, 0), grid.cell_center(11, 11))

    class NoCornerFlaky(_Flaky):
        def __init__(self) -> None:
            super().__init__(miss=0.0)
            self.inner = sp.make_follower("grid_astar", corner_cutting=False)

    res = sp.scout(scene, follower=NoCornerFlaky(), seed=0, altitude=2.0,
                   extension_range=4.0, rewire_range=4.5, min_node_distance=1.0)
    # No budget was given: the status names what happened (everything seen, no verdict).
    assert res.status is EpisodeStatus.EXPLORED_NO_VERDICT
    assert res.coverage == 1.0 and res.tau_term is None
    assert res.config["budget"] is None
    # A complete follower proves it at once it has seen enough.
    res = sp.scout(scene, seed=0, altitude=2.0, extension_range=4.0, rewire_range=4.5,
                   min_node_distance=1.0)
    assert res.status is EpisodeStatus.INFEASIBLE


# -- proof-aware scouting, the oracle and the lawnmower on every scene kind and follower --
@pytest.mark.parametrize("method", ["proof_aware", "oracle", "lawnmower"])
@pytest.mark.parametrize("spec", ["mars:3?size=96x72", "box:open?size=80x60",
                                  "box:closed?size=80x60"])
def test_proof_methods_on_scene_kinds(method, spec):
    scene = sp.load_scene(spec)
    check_guarantees(scene, sp.scout(scene, method=method, seed=0, **SMALL))


@pytest.mark.parametrize("method", ["proof_aware", "oracle", "lawnmower"])
def test_proof_methods_with_a_sampling_follower(method):
    """With PRM* the verdict is the follower's own (its own full-map optimum within the
    tolerance); the gain's grid fields only guide the scout."""
    pytest.importorskip("ompl")
    scene = sp.load_scene("mars:3?size=60x45")
    res = sp.scout(scene, method=method, follower="ompl_prmstar", seed=0,
                   follower_options={"iterations": 600}, **SMALL)
    assert res.status is EpisodeStatus.OPTIMAL
    assert res.follower_cost <= res.optimal_cost * (1 + 1e-2)
    assert res.tau_first <= res.tau_opt <= res.tau_term


# Regression snapshots: tau_first, tau_opt, tau_term (s) on the default scene, seed 0, as
# this code printed them, not an independent reference: README command 1 (the default
# method, anytime), and path_aware's.
SNAPSHOT_DEFAULT_SCENE_TAUS = (46.0, 122.5, 165.5)
SNAPSHOT_PATH_AWARE_DEFAULT_SCENE_TAUS = (79.0, 115.0, 235.0)


def test_readme_command_one_snapshot():
    """README command 1 flies the default method on the default scene (seed 0)."""
    r = sp.scout(sp.load_scene("default"), seed=0)
    assert r.method == "anytime"
    assert r.status is EpisodeStatus.OPTIMAL
    assert (r.tau_first, r.tau_opt, r.tau_term) == SNAPSHOT_DEFAULT_SCENE_TAUS


def test_holding_witnesses_keeps_the_episode_of_replanning_every_frame():
    """The default ("hold" with grid A*) makes far fewer optimistic re-plans than
    re-planning at every changing frame, and here flies the same episode to the same
    times (path_aware's figures on the default scene)."""
    scene = sp.load_scene("default")
    frame = sp.scout(scene, method="path_aware", seed=0, replan="frame")
    hold = sp.scout(scene, method="path_aware", seed=0)
    for r in (frame, hold):
        # Regression snapshot of this code's output, not an independent reference; what
        # is checked independently here is that both modes agree.
        assert (r.tau_first, r.tau_opt, r.tau_term) == SNAPSHOT_PATH_AWARE_DEFAULT_SCENE_TAUS
    assert np.array_equal(frame.scout_path, hold.scout_path)
    assert hold.follower_cost == frame.follower_cost
    assert frame.timings["held_paths"] == 0 < hold.timings["held_paths"]
    assert hold.timings["optimistic_plans"] < 0.6 * frame.timings["optimistic_plans"]
    # The recorded lower bound is a lower bound at every frame, exact at the re-plans.
    lb_frame = {h["t"]: h["lb"] for h in frame.history}
    for h in hold.history:
        if h["lb"] is not None:
            assert h["lb"] <= lb_frame[h["t"]] * (1 + 1e-12)


def _episode_json(res) -> dict:
    """An episode's JSON without its clocks (:func:`_without_wall_time`), its configured
    ``replan`` and the record's run metadata (which says how ``replan`` was given)."""
    d = json.loads(_without_wall_time(res))
    d["config"].pop("replan")
    for key in RUN_METADATA:
        d.pop(key)
    return d


@pytest.mark.parametrize(("replan", "exact", "cells", "mode"), [
    ("auto", True, episode_mod.AUTO_STEP_CELLS, "hold"),
    ("auto", True, episode_mod.AUTO_STEP_CELLS + 1, "step"),
    ("auto", False, 100, "step"),
    ("frame", True, 10**8, "frame"),
    ("hold", False, 100, "hold"),
    ("step", True, 100, "step"),
])
def test_replan_mode_resolves_auto_by_follower_and_map_size(replan, exact, cells, mode):
    assert episode_mod.replan_mode(replan, exact, cells) == mode


def test_auto_replanning_is_hold_on_small_maps_and_step_on_large_ones(monkeypatch):
    """replan="auto" with grid A* flies the episode of "hold" up to AUTO_STEP_CELLS
    cells and the episode of "step" above (the threshold lowered below this scene's
    6912 cells to try it on a small map), bit for bit."""
    scene = sp.load_scene("mars:1?size=96x72")
    runs = {mode: _episode_json(sp.scout(scene, method="path_aware", seed=0, replan=mode))
            for mode in ("hold", "step")}
    assert runs["hold"] != runs["step"]  # the two modes fly different episodes here
    assert _episode_json(sp.scout(scene, method="path_aware", seed=0)) == runs["hold"]
    monkeypatch.setattr(episode_mod, "AUTO_STEP_CELLS", scene.grid.cost.size - 1)
    assert _episode_json(sp.scout(scene, method="path_aware", seed=0)) == runs["step"]


def test_a_result_saves_and_plots_from_python(tmp_path):
    """Issue 31: one call each to save and to plot an EpisodeResult."""
    scene = sp.load_scene("mars:2?size=64x48&resolution=2")
    res = sp.scout(scene, seed=0)
    saved = res.save(tmp_path / "sub" / "run.json")
    d = json.loads(saved.read_text())
    assert d["status"] == res.status.name and d["tau_term"] == res.tau_term
    assert d["follower_path"] == res.follower_path.tolist() and "scoutplan_version" in d
    from scoutplan.runs.results_io import load_result

    assert load_result(saved)["seed"] == 0  # what `scoutplan plot` and `animate` read
    png = res.plot(tmp_path / "run.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(sp.OutputError, match=r"\.json"):
        res.save(tmp_path / "run.csv")
    built = sp.Scene("mine", scene.grid, scene.start, scene.goal)
    mine = sp.scout(built, seed=0)
    with pytest.raises(sp.PlanningError, match="pass scene="):
        mine.plot(tmp_path / "mine.png")
    assert mine.plot(tmp_path / "mine.png", scene=built).is_file()


def test_a_sweep_runs_from_python_with_a_follower_registered_in_python(tmp_path):
    """Issue 31: a sweep from a config dict, in this process, so that a follower
    registered here (not importable by a worker) can be swept."""

    class Registered(sp.FollowerPlanner):
        name = "registered_here"
        capabilities = sp.Capabilities(optimal=True, complete=True, deterministic=True)

        def __init__(self) -> None:
            self.inner = sp.make_follower("grid_astar")

        def _plan(self, grid, start, goal):
            r = self.inner.plan(grid, start, goal)
            return (r.path if r.found else None), {}

    sp.register_follower("registered_here", Registered, overwrite=True)
    summary = sp.run_sweep({"scenes": ["box:open"], "methods": ["path_aware"],
                            "followers": {"mine": {"plugin": "registered_here"}},
                            "seeds": [0, 1]}, tmp_path / "out", jobs=1)
    assert summary.ok and summary.done == 2
    runs = sp.load_runs(tmp_path / "out")
    ref = sp.scout(sp.load_scene("box:open"), seed=0)
    assert sorted(r["status"] for r in runs) == ["OPTIMAL", "OPTIMAL"]
    assert {r["follower_cost"] for r in runs} == {ref.follower_cost}


@pytest.mark.parametrize("spec", ["mars:0?size=64x48&resolution=2",
                                  "mars:3?size=96x72&resolution=1&obstacles=0.3"])
def test_a_flight_that_sees_the_rest_of_the_map_still_gets_its_verdict(spec):
    # Re-planning at planning steps ("step", the default above 2**21 cells), the
    # lawnmower's last lane sees the rest of the map; the verdict it made possible must
    # come at the end of that flight (it was EXPLORED_NO_VERDICT, with an exact follower).
    res = sp.scout(sp.load_scene(spec), method="lawnmower", seed=0, replan="step")
    exact = float(res.to_dict()["exact_optimal_cost"])  # "inf" in JSON
    if math.isinf(exact):
        assert res.status is sp.EpisodeStatus.INFEASIBLE
    else:
        assert res.status is sp.EpisodeStatus.OPTIMAL
        assert res.follower_cost == pytest.approx(exact, rel=1e-9)
    assert res.tau_term is not None and res.coverage == 1.0


@pytest.mark.parametrize("options", [{}, {"incremental": True}, {"resume": False},
                                     {"background": False}, {"corner_cutting": True}])
def test_exact_optimum_taken_from_a_plain_grid_astar_reference_is_the_same(options):
    """A grid A* reference (corners not cut) is exact_optimal_cost's own first search, so
    the episode takes its cost instead of searching the true map again: the same bits
    as the search, and the scipy optimum; corner cutting searches again."""
    scene = sp.load_scene("mars:4?size=48x40&obstacles=0.3")
    episode_mod._EXACT_CACHE.clear()
    plain = episode_mod._plain_grid_astar("grid_astar", options)
    assert plain is not options.get("corner_cutting", False)
    res = sp.scout(scene, method="path_aware", follower="grid_astar",
                   follower_options=options, seed=0, budget=1.0)
    want = sp.make_follower("grid_astar").plan(scene.grid, scene.start, scene.goal).cost
    assert res.exact_optimal_cost == want
    assert res.exact_optimal_cost == pytest.approx(
        reference_optimum(scene.grid, scene.start, scene.goal), rel=1e-12)
    assert not episode_mod._plain_grid_astar("rrtstar", {})
    assert not episode_mod._plain_grid_astar(sp.make_follower("grid_astar"), {})
