"""Sampling followers (rrtstar, ompl_prmstar) inside scouting episodes.

* Every INFEASIBLE verdict is right: on random small scenes with a wall that is closed
  or has a gap, INFEASIBLE comes only when scikit-image's ``MCP_Geometric`` (fully
  connected, so corner-touching cells count as joined: a superset of every follower's
  moves) finds no route at all; OPTIMAL only with a final path that is finite on the
  true map.
* One seed gives one result JSON (wall time aside) in two fresh processes.
* Bad follower options exit 2 with one line naming the option.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from skimage.graph import MCP_Geometric

import scoutplan as sp
from scoutplan.cli import main
from scoutplan.scenes import Scene

REPO = Path(__file__).resolve().parents[1]


def _walled_scene(seed: int, gap: int, h: int = 40, w: int = 56) -> Scene:
    """Costs 1-4 with rocks, a wall across the middle column band, start left, goal
    right; ``gap`` free cells at a random height (0: closed)."""
    rng = np.random.default_rng(seed)
    cost = rng.uniform(1.0, 4.0, (h, w))
    trav = rng.random((h, w)) > 0.12
    c = w // 2 + int(rng.integers(-4, 5))
    trav[:, c:c + 2] = False
    if gap:
        y = int(rng.integers(0, h - gap + 1))
        trav[y:y + gap, c:c + 2] = True
    start, goal = (2, 2), (h - 3, w - 3)
    trav[start[0] - 1:start[0] + 2, start[1] - 1:start[1] + 2] = True
    trav[goal[0] - 1:goal[0] + 2, goal[1] - 1:goal[1] + 2] = True
    grid = sp.GridMap(cost, trav, resolution=1.0)
    return Scene(f"walled:{seed}:{gap}", grid, grid.cell_center(*start),
                 grid.cell_center(*goal))


def _reachable(scene: Scene) -> bool:
    g = scene.grid
    mcp = MCP_Geometric(np.where(g.traversable, 1.0, np.inf), fully_connected=True)
    s, t = g.cell_of(*scene.start), g.cell_of(*scene.goal)
    costs, _ = mcp.find_costs([s], [t])
    return bool(np.isfinite(costs[t]))


_FOLLOWERS = {
    "rrtstar": {"iterations": 300},
    "ompl_prmstar": {"iterations": 600},
}


@pytest.mark.parametrize("follower", sorted(_FOLLOWERS))
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 10_000), gap=st.sampled_from([0, 0, 1, 3]))
def test_every_infeasible_verdict_is_right(follower, seed, gap):
    scene = _walled_scene(seed, gap)
    res = sp.scout(scene, follower=follower, follower_options=_FOLLOWERS[follower],
                   seed=seed % 7)
    reachable = _reachable(scene)
    if res.status.name == "INFEASIBLE":
        assert not reachable
    if not reachable:
        assert res.status.name == "INFEASIBLE"
    if res.status.name == "OPTIMAL":
        assert reachable
        assert math.isfinite(sp.path_cost(scene.grid, res.follower_path))
        assert res.cost_ratio_to_exact is not None


def test_rrtstar_episode_ends_optimal_near_the_exact_optimum():
    scene = sp.load_scene("mars:4?size=96x72")
    res = sp.scout(scene, follower="rrtstar", seed=1)
    astar = sp.scout(scene, follower="grid_astar", seed=1)
    assert res.status.name == "OPTIMAL" and astar.status.name == "OPTIMAL"
    assert res.exact_optimal_cost == astar.optimal_cost
    # Any-angle paths may beat the 8-connected optimum by at most 1/1.0824.
    assert 1 / 1.0824 <= res.cost_ratio_to_exact <= 1.05
    d = res.to_dict(arrays=False)
    assert d["cost_ratio_to_exact"] == pytest.approx(res.follower_cost / astar.optimal_cost)
    assert d["config"]["replan"] == "auto"


def _run_json(tmp: Path, name: str, follower: str, opts: list[str]) -> dict:
    out = tmp / f"{name}.json"
    argv = [sys.executable, "-m", "scoutplan.cli", "run", "--scene", "mars:3?size=96x72",
            "--follower", follower, "--seed", "2", "--out", str(out)]
    for o in opts:
        argv += ["--follower-option", o]
    env = {**os.environ, "PYTHONHASHSEED": name}  # different hash seeds: truly fresh
    p = subprocess.run(argv, cwd=REPO, capture_output=True, text=True, timeout=900, env=env)
    assert p.returncode == 0, p.stderr
    d = json.loads(out.read_text())
    d.pop("wall_time_s")
    d.pop("timings")
    return d


@pytest.mark.parametrize("follower, opts", [
    ("rrtstar", ["iterations=400"]),
    ("ompl_prmstar", ["iterations=1500"]),
])
def test_same_seed_same_result_json_in_fresh_processes(tmp_path, follower, opts):
    a = _run_json(tmp_path, "1", follower, opts)
    b = _run_json(tmp_path, "2", follower, opts)
    assert a == b
    assert a["status"] == "OPTIMAL"


@pytest.mark.parametrize("follower", ["rrtstar", "ompl_rrtstar", "ompl_prmstar"])
@pytest.mark.parametrize("option, fragment", [
    ("bogus=1", "unknown option 'bogus'"),
    ("time_limit=0", "time_limit must be > 0"),
    ("time_limit=-2", "time_limit must be > 0"),
    ("time_limit=nan", "time_limit must be a finite number"),
])
def test_bad_follower_option_exits_2_with_one_line(capsys, tmp_path, follower, option,
                                                   fragment):
    out = tmp_path / "r.json"
    code = main(["run", "--scene", "mars:1?size=64x48", "--follower", follower,
                 "--follower-option", option, "--out", str(out)])
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert code == 2
    assert len(err) == 1 and fragment in err[0], err
    assert not out.exists()


# -- reproducible defaults (issue 30) -----------------------------------------------------
_SAMPLING = ["rrtstar", "ompl_rrtstar", "ompl_prmstar"]


def _episode_json(follower: str) -> dict:
    res = sp.scout(sp.load_scene("mars:3?size=96x72"), follower=follower, seed=0)
    d = res.to_dict(arrays=True)
    d.pop("wall_time_s")
    d.pop("timings")
    return d


@pytest.mark.parametrize("follower", _SAMPLING)
def test_default_budgets_are_counts_and_one_seed_gives_one_path(follower):
    scene = sp.load_scene("mars:5?size=64x48")
    made = [sp.make_follower(follower, seed=3) for _ in range(2)]
    assert all(f.reproducible for f in made)
    assert getattr(made[0].options, "time_limit", None) is None
    runs = [[f.plan(scene.grid, scene.start, scene.goal) for _ in range(2)] for f in made]
    for a, b in zip(*runs, strict=True):
        assert a.found and b.found
        np.testing.assert_array_equal(a.path, b.path)
        assert a.cost == b.cost


@pytest.mark.parametrize("follower", _SAMPLING)
def test_default_episode_is_the_same_under_a_cpu_hog(follower):
    calm = _episode_json(follower)
    hog = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        busy = _episode_json(follower)
    finally:
        hog.kill()
        hog.wait()
    assert calm == busy
    assert calm["status"] == "OPTIMAL" and calm["follower_path"]
