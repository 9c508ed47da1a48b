"""The tree-keeping RRT* follower (planners/rrtstar.py).

References are independent of the planner: the straight-line integral on a uniform map
(the exact optimum there), grid A*'s 8-connected optimum (an any-angle path may beat it,
by at most the ratio of octile to Euclidean length, 1/1.0824), and costs-to-come
recomputed from the tree's parent links with :func:`scoutplan.path_cost`.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.planners.rrtstar import RRTStar, RRTStarTreeOptions

REPO = Path(__file__).resolve().parents[2]


def _map(h: int = 40, w: int = 48, r: float = 0.5):
    i, j = np.mgrid[0:h, 0:w]
    cost = 1.0 + (1 + np.sin(i / 4.0) * np.cos(j / 6.0))
    trav = np.ones((h, w), dtype=bool)
    trav[6:h, w // 2] = False  # a wall with a gap at the bottom
    m = sp.GridMap(cost, trav, resolution=r, origin=(1.0, -2.0))
    return m, m.cell_center(h - 3, 2), m.cell_center(h - 4, w - 3)


@pytest.mark.parametrize("bad", [
    {"iterations": 0}, {"time_limit": 0}, {"time_limit": -1.0}, {"range": 0.0},
    {"goal_bias": 1.5}, {"rewire_factor": 0}, {"trees": 0}, {"persist": -1},
    {"seed": -1}, {"informed": "yes"},
])
def test_bad_options_raise_planning_error(bad):
    with pytest.raises(sp.PlanningError):
        sp.make_follower("rrtstar", **bad)


def test_unknown_option_is_named_with_a_suggestion():
    with pytest.raises(sp.PlanningError, match="'iteration'.*did you mean 'iterations'"):
        sp.make_follower("rrtstar", iteration=5)


def test_straight_line_is_found_on_a_uniform_map():
    m = sp.GridMap(np.full((30, 40), 2.0), resolution=1.0)
    s, g = (1.5, 1.5), (38.5, 27.5)
    r = sp.make_follower("rrtstar", iterations=3000, seed=0).plan(m, s, g)
    exact = 2.0 * math.hypot(g[0] - s[0], g[1] - s[1])
    assert r.found and tuple(r.path[0]) == s and tuple(r.path[-1]) == g
    assert exact * (1 - 1e-9) <= r.cost <= 1.01 * exact


def test_cost_near_the_grid_optimum_around_a_wall():
    m, s, g = _map()
    astar = sp.make_follower("grid_astar").plan(m, s, g).cost
    r = sp.make_follower("rrtstar", iterations=6000, seed=1).plan(m, s, g)
    assert r.found
    assert astar / 1.0824 <= r.cost <= 1.05 * astar
    assert math.isfinite(sp.path_cost(m, r.path))


def test_walled_off_goal_is_not_found_with_a_reason():
    m, s, g = _map()
    trav = m.traversable.copy()
    trav[:, m.shape[1] // 2] = False
    closed = m.replace(traversable=trav)
    r = sp.make_follower("rrtstar", iterations=500, persist=1, seed=0).plan(closed, s, g)
    assert not r.found and "no path found" in r.info["reason"]


def _tree_costs_are_consistent(f: RRTStar, grid: sp.GridMap) -> None:
    """Every tree vertex's cost-to-come equals the integral along its parent chain."""
    tree = f._memory.trees[0]
    r, (ox, oy) = grid.resolution, grid.origin
    n = tree.n
    rng = np.random.default_rng(0)
    for v in rng.choice(np.arange(1, n), size=min(60, n - 1), replace=False):
        if not tree.alive[v]:
            continue
        chain = tree.path_to(int(v))
        world = np.column_stack((ox + chain[:, 0] * r, oy + chain[:, 1] * r))
        if tree.g[v] == math.inf:
            continue
        assert chain.shape[0] >= 2 and np.array_equal(chain[0], tree.uv[0])
        ref = sp.path_cost(grid, world) / r
        assert tree.g[v] == pytest.approx(ref, rel=1e-9, abs=1e-9)


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 10_000), n_changes=st.integers(1, 6))
def test_repaired_tree_equals_its_costs_recomputed_from_scratch(seed, n_changes):
    m, s, g = _map()
    f = sp.make_follower("rrtstar", iterations=1500, seed=seed, trees=1)
    f.plan(m, s, g)
    rng = np.random.default_rng(seed)
    cost, trav = m.cost.copy(), m.traversable.copy()
    for _ in range(n_changes):  # dearer, cheaper and blocked patches
        i, j = rng.integers(0, m.shape[0] - 4), rng.integers(0, m.shape[1] - 4)
        kind = rng.integers(3)
        if kind == 0:
            cost[i:i + 4, j:j + 4] *= 3.0
        elif kind == 1:
            cost[i:i + 4, j:j + 4] = np.maximum(cost[i:i + 4, j:j + 4] / 2, 0.5)
        else:
            trav[i:i + 4, j:j + 4] = False
    for p in (s, g):
        trav[m.cell_of(*p)] = True
    cost = np.where(trav, np.where(np.isfinite(cost), cost, 1.0), 1.0)
    m2 = sp.GridMap(cost, trav, resolution=m.resolution, origin=m.origin)
    r2 = f.plan(m2, s, g)
    assert r2.info["tree_reused"]
    _tree_costs_are_consistent(f, m2)
    if r2.found:
        assert math.isfinite(sp.path_cost(m2, r2.path))


def test_answers_never_get_worse_on_the_same_map():
    m, s, g = _map()
    f = sp.make_follower("rrtstar", iterations=800, seed=2)
    costs = [f.plan(m, s, g).cost for _ in range(4)]
    assert all(b <= a for a, b in zip(costs, costs[1:], strict=False))
    assert f._memory.trees[0].n > 800  # one tree grew across the calls


def test_successive_calls_draw_other_seeds_and_a_fresh_instance_replays():
    m, s, g = _map()
    a = sp.make_follower("rrtstar", iterations=500, seed=3)
    b = sp.make_follower("rrtstar", iterations=500, seed=3)
    ra = [a.plan(m, s, g) for _ in range(2)]
    rb = [b.plan(m, s, g) for _ in range(2)]
    assert ra[0].info["seed"] == 3 and ra[1].info["seed"] != 3
    for x, y in zip(ra, rb, strict=True):
        assert x.info["seed"] == y.info["seed"] and np.array_equal(x.path, y.path)


_CHILD = """
import json, scoutplan as sp
import tests.planners.test_rrtstar as t
m, s, g = t._map()
f = sp.make_follower("rrtstar", iterations=700, seed=5)
print(json.dumps([f.plan(m, s, g).path.tolist() for _ in range(3)]))
"""


def test_same_seed_same_answers_in_a_fresh_process():
    m, s, g = _map()
    f = sp.make_follower("rrtstar", iterations=700, seed=5)
    here = [f.plan(m, s, g).path.tolist() for _ in range(3)]
    p = subprocess.run([sys.executable, "-c", _CHILD], cwd=REPO, capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout) == here


def test_no_reuse_plans_from_scratch():
    m, s, g = _map()
    f = sp.make_follower("rrtstar", iterations=500, seed=4, reuse=False)
    r1, r2 = f.plan(m, s, g), f.plan(m, s, g)
    assert not r1.info["tree_reused"] and not r2.info["tree_reused"]


def test_defaults():
    o = RRTStarTreeOptions()
    assert (o.iterations, o.informed, o.reuse, o.goal_bias) == (1000, True, True, 0.05)
    assert o.time_limit is None and sp.make_follower("rrtstar").reproducible
    assert not sp.make_follower("rrtstar", time_limit=1.0).reproducible
