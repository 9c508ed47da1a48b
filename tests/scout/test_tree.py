"""The viewpoint tree: structure invariants under growth, rewiring and re-rooting."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scoutplan.errors import PlanningError
from scoutplan.scout.motion import MotionModel
from scoutplan.scout.tree import TreeConfig, ViewpointTree


def _is_tree(tree: ViewpointTree) -> bool:
    """Every node reaches the root through parents, without a cycle."""
    for v in range(tree.n):
        seen = set()
        while v != tree.root:
            if v in seen or v < 0:
                return False
            seen.add(v)
            v = int(tree.parent[v])
    return tree.parent[tree.root] == -1


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(5, 120), st.booleans())
def test_growth_rewiring_and_rerooting_keep_a_tree(seed, n_samples, zero_gain):
    rng = np.random.default_rng(seed)
    motion = MotionModel()
    tree = ViewpointTree((50.0, 50.0), (0, 0, 200, 150), motion.flight_time, TreeConfig())
    for step in range(n_samples):
        steered = tree.steer(rng.uniform((0, 0), (200, 150)))
        if steered is not None:
            p, near = steered
            g = 0.0 if zero_gain else float(rng.uniform(0, 50))
            v = tree.add(p, tree.best_parent(p, g, near), g)
            tree.rewire_through(v)
        if step % 10 == 9:
            children = np.flatnonzero(tree.parent[: tree.n] == tree.root)
            if children.size:
                tree.reroot(int(children[0]))
        assert _is_tree(tree)
    tree.evaluate()
    # Accumulated cost is the sum of flight times along the tree path.
    for v in range(tree.n):
        total, u = 0.0, v
        while u != tree.root:
            total += tree.edge[u]
            u = tree.parent[u]
        assert tree.acc_cost[v] == pytest.approx(total)
    # New nodes keep their distance from all others.
    d = np.hypot(*(tree.pos[: tree.n, None, :] - tree.pos[None, : tree.n, :]).transpose(2, 0, 1))
    np.fill_diagonal(d, np.inf)
    assert d.min() >= TreeConfig().min_node_distance - 1e-9


def test_zero_gain_parent_is_the_cheapest_route():
    motion = MotionModel()
    tree = ViewpointTree((0.0, 0.0), (0, 0, 100, 100), motion.flight_time, TreeConfig())
    a = tree.add((30.0, 0.0), 0, 0.0)  # a detour node...
    b = tree.add((30.0, 30.0), a, 0.0)  # ...and one reached through it
    tree.evaluate()
    p = np.array([20.0, 20.0])
    # All candidates have value 0; the root gives the shortest flight.
    assert tree.best_parent(p, 0.0, fallback=b) == 0


def test_scores_pick_the_valuable_branch():
    motion = MotionModel()
    tree = ViewpointTree((0.0, 0.0), (0, 0, 100, 100), motion.flight_time, TreeConfig())
    left = tree.add((-20.0, 0.0), 0, 1.0)
    right = tree.add((20.0, 0.0), 0, 0.0)
    tree.add((40.0, 0.0), right, 100.0)  # a rich view behind a poor first step
    tree.evaluate()
    s = tree.scores()
    assert s[right] > s[left]


def test_bad_config():
    with pytest.raises(PlanningError, match="sample_space"):
        TreeConfig(sample_space="everywhere")
    with pytest.raises(PlanningError, match="rewire_k"):
        TreeConfig(rewire_k=0)
