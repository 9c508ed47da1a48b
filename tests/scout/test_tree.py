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
    with pytest.raises(PlanningError, match="route"):
        TreeConfig(route="zigzag")
    with pytest.raises(PlanningError, match="reveal_penalty"):
        TreeConfig(reveal_penalty=-1.0)


def test_attach_to_root_makes_a_straight_flight():
    motion = MotionModel()
    tree = ViewpointTree((0.0, 0.0), (0, 0, 100, 100), motion.flight_time, TreeConfig())
    a = tree.add((30.0, 0.0), 0, 0.0)
    b = tree.add((30.0, 30.0), a, 5.0)
    c = tree.add((30.0, 60.0), b, 1.0)
    tree.attach_to_root(b)
    assert tree.parent[b] == tree.root and tree.parent[c] == b  # the subtree comes along
    assert tree.edge[b] == pytest.approx(motion.flight_time(np.hypot(30.0, 30.0)))
    assert _is_tree(tree)
    with pytest.raises(PlanningError, match="root"):
        tree.attach_to_root(tree.root)


def _planner(route: str, reveal_penalty: float):
    """A planner over a 200 x 100 m map (1 m cells), scout at (20, 50), nothing sampled."""
    import scoutplan as sp
    from scoutplan.core.knowledge import PartialMap
    from scoutplan.scout.gains import make_gain
    from scoutplan.scout.planner import SegmentPlanner
    from scoutplan.scout.sensor import Camera

    motion, camera = MotionModel(), Camera()
    partial = PartialMap(sp.GridMap(np.ones((100, 200)), resolution=1.0))
    cfg = TreeConfig(route=route, reveal_penalty=reveal_penalty, samples_per_step=1)
    tree = ViewpointTree((20.0, 50.0), (0, 0, 200, 100), motion.flight_time, cfg)
    planner = SegmentPlanner(tree, make_gain("path_aware"), partial, camera, motion,
                             (190.0, 50.0), np.random.default_rng(0),
                             {"gains_s": 0.0, "tree_s": 0.0})
    return planner, tree, partial, motion


def test_direct_route_flies_straight_to_the_best_node():
    from scoutplan.scout.gains import summed_area

    planner, tree, partial, motion = _planner("direct", 0.0)
    # A rich view 40 m east, reached in the tree only through a detour of empty nodes,
    # and a poorer one 40 m south, right below the root.
    a = tree.add((20.0, 90.0), tree.root, 0.0)
    b = tree.add((60.0, 90.0), a, 0.0)
    rich = tree.add((60.0, 50.0), b, 100.0)
    poor = tree.add((20.0, 10.0), tree.root, 40.0)
    # By hand: over a straight flight the rich view is worth more, but over the tree's
    # detour (three 40 m legs) the poor one would be: the choice tells the two apart.
    t = motion.flight_time(40.0)
    assert 100.0 / t > 40.0 / t > 100.0 / (3 * t)
    table = summed_area((~partial.explored).astype(np.float64))
    assert planner._direct(table) == rich
    assert tree.parent[rich] == tree.root
    assert tree.edge[rich] == pytest.approx(t)
    assert tree.parent[poor] == tree.root and tree.edge[poor] == pytest.approx(t)


def test_reveal_penalty_prefers_the_flight_over_seen_ground():
    from scoutplan.scout.gains import summed_area, window_sums

    planner, tree, partial, motion = _planner("direct", 2.0)
    partial.reveal(0, 50, 0, 200)  # the southern half is seen
    north = tree.add((20.0, 90.0), tree.root, 16.0)  # 40 m north, over unseen ground
    south = tree.add((20.0, 10.0), tree.root, 10.0)  # 40 m south, over seen ground
    table = summed_area((~partial.explored).astype(np.float64))
    # Each flight is one footprint long: the swept estimate is the target's window.
    rate = 40.0 * motion.v_max / 1.0
    unseen_north = float((~partial.explored[70:100, 0:40]).sum())
    t = motion.flight_time(40.0)
    # The planner's swept estimate of each flight is that hand count.
    root, targets = tree.pos[tree.root], tree.pos[[north, south]]
    swept = planner._swept(root, targets, np.hypot(*(targets - root).T),
                           lambda w: window_sums(table, w))
    assert swept.tolist() == [unseen_north, 0.0] and unseen_north == 30 * 40
    value_north = 16.0 / (t + 2.0 * unseen_north / rate)
    value_south = 10.0 / t
    # The hand computation the planner must agree with. The gains are close enough that
    # the penalty decides: at half of it (or none) the north would win.
    assert value_south > value_north
    assert 16.0 / (t + 1.0 * unseen_north / rate) > value_south and 16.0 / t > value_south
    assert planner._direct(table) == south
    planner0, tree0, partial0, _ = _planner("direct", 0.0)
    partial0.reveal(0, 50, 0, 200)
    n0 = tree0.add((20.0, 90.0), tree0.root, 16.0)
    tree0.add((20.0, 10.0), tree0.root, 10.0)
    assert planner0._direct(summed_area((~partial0.explored).astype(np.float64))) == n0


def _path_scorer(planner, row: int, j0: int, j1: int):
    """A scorer whose weight is 1 on the cells (row, j0..j1-1) and 0 elsewhere."""
    from scoutplan.scout.gains import summed_area, window_sums

    weight = np.zeros(planner.partial.truth.shape)
    weight[row, j0:j1] = 1.0
    table = summed_area(weight)
    return lambda windows: window_sums(table, windows)


def test_legs_route_values_what_the_whole_flight_sees():
    from scoutplan.scout.gains import summed_area

    # A weighted line east of the scout (y = 50 m, x = 20..200 m) and two nodes on it:
    # 40 m away (its view holds 40 weighted cells) and 160 m away (so does its view, and
    # so do the three footprints flown over on the way: 160 cells in all).
    planner, tree, partial, motion = _planner("legs", 0.0)
    score = _path_scorer(planner, 50, 20, 200)
    def own(p):  # the gain of the node's own view
        return float(score(planner.windows(np.array([p])))[0])

    near = tree.add((60.0, 50.0), tree.root, own((60.0, 50.0)))
    far = tree.add((180.0, 50.0), tree.root, own((180.0, 50.0)))
    assert tree.gain[near] == tree.gain[far] == 40.0
    table = summed_area((~partial.explored).astype(np.float64))
    # By hand: direct values each node's own view per flight second, legs the sweep.
    assert 40.0 / motion.flight_time(40.0) > 40.0 / motion.flight_time(160.0)
    assert 160.0 / motion.flight_time(160.0) > 40.0 / motion.flight_time(40.0)
    swept = planner._swept(tree.pos[tree.root], tree.pos[[near, far]],
                           np.array([40.0, 160.0]), score)
    assert swept.tolist() == [40.0, 160.0]
    assert planner._direct(table, score) == far
    assert tree.parent[far] == tree.root
    planner_d, tree_d, partial_d, _ = _planner("direct", 0.0)
    near_d = tree_d.add((60.0, 50.0), tree_d.root, 40.0)
    tree_d.add((180.0, 50.0), tree_d.root, 40.0)
    assert planner_d._direct(summed_area((~partial_d.explored).astype(np.float64))) == near_d


def test_legs_route_skips_a_node_with_nothing_left_in_view():
    from scoutplan.scout.gains import summed_area

    planner, tree, partial, _ = _planner("legs", 0.0)
    score = _path_scorer(planner, 50, 20, 200)
    far = tree.add((180.0, 50.0), tree.root, 40.0)
    near = tree.add((60.0, 50.0), tree.root, 40.0)
    tree.closed[far] = True  # its own view is all seen: a leg ends where there is news
    assert planner._direct(summed_area((~partial.explored).astype(np.float64)), score) == near
