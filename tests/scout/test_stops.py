"""scoutplan.scout.stops: the leg test never misses a set that a leg between two cells
can meet (witness legs through a point of the set), and the search against hand-checked
layouts and explicit flights."""

from __future__ import annotations

import itertools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from scoutplan.scout.motion import MotionModel
from scoutplan.scout.proof import time_from_rest
from scoutplan.scout.stops import _distance_field, _leg_mask, field_slack, stop_tour_time


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), k=st.sampled_from([1, 2, 3]),
       h=st.floats(1.0, 6.0), r=st.sampled_from([0.5, 1.0]))
def test_leg_mask_never_misses(seed, k, h, r):
    """A leg from v_i to v_j through a point q of U(group), and cells whose centres
    lie up to their slack from v_i and v_j: the mask of the two cells must hold the
    group (the worst case is a centre at the full slack, moved away from q)."""
    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(40, 160)), int(rng.integers(40, 160)))
    H, W = shape
    origin = (float(rng.uniform(-5, 5)), float(rng.uniform(-5, 5)))
    group = rng.choice(H * W, size=int(rng.integers(1, 4)), replace=False)
    field = _distance_field(group, shape, r, h, k)[None]
    slack = field_slack(k, r)
    lo, hi = np.array(origin), np.array(origin) + np.array([W, H]) * r
    g = group[int(rng.integers(group.size))]
    centre = np.array([origin[0] + (g % W + 0.5) * r, origin[1] + (g // W + 0.5) * r])
    q = np.clip(centre + rng.uniform(-h, h, size=2), lo, hi)  # in U(group), in the map
    v_i = rng.uniform(lo, hi)
    v_j = np.clip(q + rng.uniform(0.2, 3.0) * (q - v_i), lo, hi)
    if np.hypot(*(v_j - v_i)) < 1e-9 or _dist_to_segment(q, v_i, v_j) > 1e-9:
        return  # clipped off the line through q: no witness
    eps = rng.uniform(0.0, 3.0, size=2)
    # Both centres shifted sideways by the smaller slack (the leg between the centres
    # passes q at that distance, where the allowed slack is about that: a graze), or
    # each by its own slack in a random direction.
    side = np.array([-(v_j - v_i)[1], (v_j - v_i)[0]]) / np.hypot(*(v_j - v_i))
    if rng.uniform() < 0.5:
        shift = side * min(eps) * rng.choice([-1.0, 1.0])
        cells = [v_i + shift, v_j + shift]
    else:
        cells = [v + e * np.array([np.cos(t), np.sin(t)])
                 for v, e, t in zip((v_i, v_j), eps, rng.uniform(0, 2 * np.pi, 2),
                                        strict=True)]
    px = np.array([cells[0][0], cells[1][0]])
    py = np.array([cells[0][1], cells[1][1]])
    mask = _leg_mask(0, 1, px, py, eps, field, origin[0], origin[1], k * r, slack)
    assert mask & 1, (seed, v_i, v_j, q, cells, eps)


def _dist_to_segment(q, a, b):
    ab = b - a
    t = np.clip(np.dot(q - a, ab) / np.dot(ab, ab), 0.0, 1.0)
    return float(np.hypot(*(a + t * ab - q)))


def _ring_groups(shape, r, offsets, size=2):
    """Groups of a few cells around cell (i, j) offsets from the map's centre."""
    H, W = shape
    out = []
    for di, dj in offsets:
        i, j = H // 2 + di, W // 2 + dj
        out.append(np.array([(i + a) * W + (j + b) for a in range(size) for b in range(size)]))
    return out


def test_opposite_groups_need_a_stop():
    # 1 m cells, 200 x 200 m, the start in the middle; two groups 60 m east and west
    # (cells at +-60 m), a camera of half side 5 m: each is seen from 54 m away (the
    # cells' near edges... centres at 60.5 and -59.5 m, less 5 m).
    shape, r, origin = (200, 200), 1.0, (0.0, 0.0)
    motion = MotionModel(10.0, 3.0)
    groups = _ring_groups(shape, r, [(0, 60), (0, -60)], size=1)
    start = np.array([100.5, 100.5])
    east, west = 160.5 - 5.0 - start[0], start[0] - (40.5 + 5.0)  # 55 m each
    exact = min(float(motion.flight_time(d1)) + _from_rest(d1 + d2, motion)
                for d1, d2 in ((east, west), (west, east)))
    got = stop_tour_time(groups, shape, r, origin, 5.0, start, start, motion, 2 * exact)
    assert got <= exact * (1 + 1e-9)
    assert got >= 0.9 * exact  # the cells' slack costs little here
    # One group: a single flight from rest, no stop.
    one = stop_tour_time(groups[:1], shape, r, origin, 5.0, start, start, motion, 100.0)
    assert one <= _from_rest(east, motion) * (1 + 1e-9)
    assert one >= 0.9 * _from_rest(east, motion)


def _from_rest(d: float, motion: MotionModel) -> float:
    return time_from_rest(d, motion.v_max, motion.a_max)


def test_cap_and_no_groups():
    motion = MotionModel(10.0, 3.0)
    start = np.array([10.0, 10.0])
    assert stop_tour_time([], (20, 20), 1.0, (0.0, 0.0), 2.0, start, start, motion, 5.0) == 0.0
    groups = _ring_groups((200, 200), 1.0, [(0, 90), (0, -90)], size=1)
    far = np.array([100.5, 100.5])
    assert stop_tour_time(groups, (200, 200), 1.0, (0.0, 0.0), 2.0, far, far, motion,
                          3.0) == 3.0


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), n_groups=st.integers(2, 4),
       a_max=st.sampled_from([1.0, 3.0, 100.0]))
def test_search_below_explicit_flights(seed, n_groups, a_max):
    """The bound is at most the time of any real flight that meets every set: here
    every visiting order, each leg from rest to rest to the set's nearest point (the
    last one from rest, with no stop), on random small groups around the start."""
    rng = np.random.default_rng(seed)
    shape, r, origin, h = (80, 80), 1.0, (0.0, 0.0), 4.0
    motion = MotionModel(10.0, a_max)
    start = rng.uniform(20.0, 60.0, size=2)
    groups, squares = [], []
    for _ in range(n_groups):
        i, j = rng.integers(5, 75, size=2)
        groups.append(np.array([i * shape[1] + j]))
        squares.append(np.array([j + 0.5, i + 0.5]))  # the cell's centre (x, y)
    best = math.inf
    for order in itertools.permutations(range(n_groups)):
        pos, t = start, 0.0
        for k, g in enumerate(order):
            target = squares[g] + np.clip(pos - squares[g], -h, h)  # nearest point
            d = float(np.hypot(*(target - pos)))
            last = k == n_groups - 1
            t += _from_rest(d, motion) if last else float(motion.flight_time(d))
            pos = target
        best = min(best, t)
    got = stop_tour_time(groups, shape, r, origin, h, start, start, motion, 2 * best + 1)
    assert got <= best * (1 + 1e-9), (seed, got, best)
