"""The blocking walks of an infeasible scene: the 0-1 search against scipy's Dijkstra,
every group a genuine cut of its walk (scipy's labelling), a ray by hand."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from scoutplan.scout.cuts import _fewest_blocked, _ray_blocked, blocking_groups

FOUR = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]], dtype=bool)


@st.composite
def grids(draw):
    h, w = draw(st.integers(3, 14)), draw(st.integers(3, 14))
    p = draw(st.sampled_from([0.2, 0.4, 0.6]))
    seed = draw(st.integers(0, 2**31 - 1))
    blocked = np.random.default_rng(seed).random((h, w)) < p
    cells = [(i, j) for i in range(h) for j in range(w)]
    a, b = draw(st.sampled_from(cells)), draw(st.sampled_from(cells))
    blocked[a] = blocked[b] = False
    return blocked, a, b


def _reference_counts(blocked: np.ndarray, src: tuple[int, int]) -> np.ndarray:
    """Fewest blocked cells on a 4-connected walk to ``src``, by Dijkstra on the graph
    whose edge u -> v weighs blocked[u] (walking from each cell to the source)."""
    h, w = blocked.shape
    rows, cols, weights = [], [], []
    for i in range(h):
        for j in range(w):
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                ni, nj = i + di, j + dj
                if 0 <= ni < h and 0 <= nj < w:
                    # reversed edge (v -> u) carries u's count, so that a search from
                    # the source sums the cells walked through, the source's own too
                    rows.append(ni * w + nj)
                    cols.append(i * w + j)
                    weights.append(float(blocked[i, j]) + 1e-9)
    g = coo_matrix((weights, (rows, cols)), shape=(h * w, h * w)).tocsr()
    d = dijkstra(g, indices=src[0] * w + src[1])
    return np.rint(d).reshape(h, w) + blocked[src]


@settings(max_examples=60, deadline=None)
@given(case=grids())
def test_fewest_blocked_matches_dijkstra(case):
    blocked, src, _ = case
    count, parent = _fewest_blocked(blocked, *src)
    np.testing.assert_array_equal(count, _reference_counts(blocked, src))
    # Each parent is a 4-neighbour one cell nearer in the count's sense.
    h, w = blocked.shape
    for x in range(h * w):
        p = parent[x]
        if x == src[0] * w + src[1]:
            assert p == -1
            continue
        (i, j), (pi, pj) = divmod(x, w), divmod(p, w)
        assert abs(i - pi) + abs(j - pj) == 1
        assert count[i, j] == count[pi, pj] + blocked[i, j]


@settings(max_examples=60, deadline=None)
@given(case=grids(), rays=st.integers(1, 12))
def test_every_group_cuts_its_walk(case, rays):
    """Unblock a group's cells and a free 4-connected walk joins start and goal: so a
    scout that has seen none of them leaves an optimistic path, whatever else it saw."""
    blocked, start, goal = case
    labels, _ = ndimage.label(~blocked, structure=FOUR)
    groups = blocking_groups(blocked, np.zeros_like(blocked), start, goal, rays)
    if labels[start] == labels[goal]:
        assert groups == []  # joined by free cells: nothing to block
        return
    assert len(groups) == 2 * rays  # nothing seen yet: every walk gives a group
    for g in groups:
        assert blocked.reshape(-1)[g].all()
        opened = blocked.copy()
        opened.reshape(-1)[g] = False
        lab, _ = ndimage.label(~opened, structure=FOUR)
        assert lab[start] == lab[goal]


def test_seen_walls_give_no_group():
    blocked = np.zeros((5, 9), dtype=bool)
    blocked[:, 4] = True  # a wall across the map
    seen = np.zeros_like(blocked)
    assert len(blocking_groups(blocked, seen, (2, 1), (2, 7), 4)) == 8
    seen[:, 4] = True
    assert blocking_groups(blocked, seen, (2, 1), (2, 7), 4) == []


def test_ray_by_hand():
    """A 5 x 9 map with a wall two columns thick (4, 5) and a pillar at (0, 7): the ray
    east from (2, 0) crosses (2, 4), (2, 5), stops at the free (2, 6), and the walk on
    to the root (2, 8) takes no blocked cell; the ray north-east from (4, 0) (columns
    first on the diagonal's ties) reaches row 0 at column 4, inside the wall, so it
    stops at the edge there and its walk back to the root crosses (0, 5)."""
    blocked = np.zeros((5, 9), dtype=bool)
    blocked[:, 4:6] = True
    blocked[0, 7] = True
    _, parent = _fewest_blocked(blocked, 2, 8)
    east = _ray_blocked(blocked, parent, 2, 0, 1.0, 0.0)
    assert sorted(np.unique(east)) == [2 * 9 + 4, 2 * 9 + 5]
    s = np.sqrt(0.5)
    ne = np.unique(_ray_blocked(blocked, parent, 4, 0, s, -s))
    # cells (4,0) (4,1) (3,1) (3,2) (2,2) (2,3) (1,3) (1,4) (0,4): blocked (1,4), (0,4);
    # from (0,4) the fewest-blocked walk to (2,8) crosses one more wall cell, (0,5).
    assert set(ne.tolist()) == {1 * 9 + 4, 0 * 9 + 4, 0 * 9 + 5}
