"""Routes "beeline" and "aligned": the lanes parallel to the line from start to goal
checked by hand (spacing, clamping, bends, the weighing square), by brute force (a lane
flown with frames at most one frame gap apart holds nothing more to weigh; all lanes
flown see the whole map), the middle-out order on a hand-worked sweep, and right verdicts
when any method flies them."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.scout.aligned import AlignedLanes
from scoutplan.scout.sensor import square_windows
from tests.test_episode import check_guarantees

BOUNDS = (0.0, 0.0, 320.0, 240.0)  # 320 m x 240 m, 40 m footprint, 0.5 m cells, 5 m gap


def test_lanes_along_an_axis():
    """Start and goal at the middles of the short sides: u = (1, 0), no notch, so the
    strip's half width is 20 - 0.5 = 19.5 m and the lanes lie 39 m apart from y = 120:
    y = 3, 42, 81, 120, 159, 198, 237, the outer two clamped onto y = 20 and 220; each
    runs from x = 20 to 300 without a bend. The weighing square: min(39, 40 - 5 - 1)."""
    lanes = AlignedLanes(BOUNDS, 40.0, 0.5, (4.0, 120.0), (316.0, 120.0), 5.0)
    assert lanes.half_width == 19.5
    assert lanes.ks == [-3, -2, -1, 0, 1, 2, 3]
    np.testing.assert_allclose([p[0, 1] for p in lanes.points],
                               [20, 42, 81, 120, 159, 198, 220])
    for p in lanes.points:
        np.testing.assert_allclose(p[[0, -1], 0], [20.0, 300.0])
        assert len(p) == 561
    assert all(b.size == 0 for b in lanes.bends)
    assert lanes.view == 34.0
    assert lanes.middle == 3
    np.testing.assert_allclose(lanes.beeline(np.array([4.0, 120.0])),
                               [(20.0, 120.0), (300.0, 120.0)])


def test_lanes_along_a_diagonal():
    """From (4, 4) to (316, 238): u = (0.8, 0.6), so h = 20 * 1.4 - 5 * 0.48 - 0.5
    = 25.1 m (lanes 50.2 m apart, 9 of them) and the weighing square is min(2 h / 1.4,
    40 - 5 * 0.8 - 1) = 35 m. The middle lane meets y = 20 (the map shrunk by F/2) at
    x = 4 + 16 / 0.75 = 25.33 and y = 220 at x = 4 + 216 / 0.75 = 292: from (20, 20)
    it runs along that edge, bends there, runs up the diagonal, bends, and runs along
    the upper edge to (300, 220)."""
    lanes = AlignedLanes(BOUNDS, 40.0, 0.5, (4.0, 4.0), (316.0, 238.0), 5.0)
    h = 20 * 1.4 - 5 * 0.48 - 0.5
    assert math.isclose(lanes.half_width, h, rel_tol=1e-6)
    assert len(lanes.ks) == 9
    assert math.isclose(lanes.view, 35.0, rel_tol=1e-6)
    mid = lanes.points[lanes.middle]
    np.testing.assert_allclose(mid[0], (20.0, 20.0))
    np.testing.assert_allclose(mid[-1], (300.0, 220.0))
    bends = mid[lanes.bends[lanes.middle]]
    assert len(bends) == 2
    np.testing.assert_allclose(bends[:, 1], [20.0, 220.0], atol=0.5)
    np.testing.assert_allclose(bends[:, 0], [25.33, 292.0], atol=0.5)
    # Between the bends the lane runs along u (from the point after the first bend: the
    # segment at a bend runs between the two directions).
    a, b = lanes.bends[lanes.middle]
    d = np.diff(mid[a + 1:b + 1], axis=0)
    np.testing.assert_allclose(d / np.hypot(*d.T)[:, None], np.tile((0.8, 0.6), (len(d), 1)),
                               atol=1e-9)
    targets = lanes.beeline(np.array([4.0, 4.0]))
    np.testing.assert_allclose(targets[0], (20.0, 20.0))
    np.testing.assert_allclose(targets[-1], (300.0, 220.0))
    assert len(targets) == 4  # start of the lane, two bends, its end


def test_no_beeline_on_a_short_way():
    lanes = AlignedLanes(BOUNDS, 40.0, 0.5, (100.0, 100.0), (250.0, 100.0), 5.0)
    assert lanes.beeline(np.array([100.0, 100.0])) == []
    lanes = AlignedLanes(BOUNDS, 40.0, 0.5, (100.0, 100.0), (260.0, 100.0), 5.0)
    assert len(lanes.beeline(np.array([100.0, 100.0]))) == 2


def test_the_sweep_grows_from_the_middle_out():
    """The axis lanes above, the middle one flown (the beeline) and the scout at its end
    (300, 120); a lane's weight is gone once it is flown. Worked by hand: the lanes next
    to the middle tie, the lower is taken (its near end (300, 81)); from (20, 81) the
    lane below's end is nearer (39 m against 78 m), and so on out, then the upper
    side."""
    lanes = AlignedLanes(BOUNDS, 40.0, 0.5, (4.0, 120.0), (316.0, 120.0), 5.0)
    live = {k: np.ones(len(p), dtype=bool) for k, p in enumerate(lanes.points)}
    live[3][:] = False
    pos = np.array([300.0, 120.0])
    flown = []
    for _ in range(30):
        target = lanes.sweep_target(pos, lambda k: live[k])
        if target is None:
            break
        # A flight along a lane (same y) clears that lane.
        if np.isclose(target[1], pos[1]):
            live[int(np.argmin([abs(p[0, 1] - pos[1]) for p in lanes.points]))][:] = False
        flown.append(tuple(np.round(target, 6)))
        pos = target
    assert flown == [(300, 81), (20, 81), (20, 42), (300, 42), (300, 20), (20, 20),
                     (20, 159), (300, 159), (300, 198), (20, 198), (20, 220), (300, 220)]


def test_on_two_lanes_at_once_the_one_being_flown_goes_on():
    """From (4, 120) to (316, 100) the two lowest lanes share a point (their tails meet
    at the shrunk map's corner): there the scout goes on along the lane it is flying."""
    lanes = AlignedLanes(BOUNDS, 40.0, 0.5, (4.0, 120.0), (316.0, 100.0), 5.0)
    a, b = lanes.points[0], lanes.points[1]
    d = np.hypot(*(a[:, None, :] - b[None, :, :]).transpose(2, 0, 1))
    ja, jb = np.argwhere(d < 1e-9)[0]
    pos = a[ja].copy()
    for lane, j, pts in ((0, ja, a), (1, jb, b)):
        direction = 1 if j < len(pts) - 1 else -1
        lanes._finishing, lanes._block = (lane, direction), (lane, lane)
        target = lanes.sweep_target(pos, lambda k: np.ones(len(lanes.points[k]), bool))
        assert np.isclose(np.hypot(*(pts - target).T), 0.0).any()  # a point of that lane
        assert not np.allclose(target, pos)


def _frames(a: np.ndarray, b: np.ndarray, gap: float) -> np.ndarray:
    """Frames along a straight flight a -> b at most ``gap`` apart, both ends included."""
    n = max(int(math.ceil(math.dist(a, b) / gap)), 1)
    return a + (b - a) * (np.arange(n + 1) / n)[:, None]


def _seen(windows: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    seen = np.zeros(shape, dtype=bool)
    for i0, i1, j0, j1 in windows:
        seen[i0:i1, j0:j1] = True
    return seen


@settings(max_examples=25, deadline=None)
@given(st.tuples(st.floats(0, 160), st.floats(0, 120)),
       st.tuples(st.floats(0, 160), st.floats(0, 120)))
def test_a_lane_flown_weighs_nothing_and_all_lanes_see_the_map(start, goal):
    """On a 160 x 120 m map (0.5 m cells, 40 m footprint, 5 m between frames), for any
    start and goal: flying a lane bend to bend (frames at most 5 m apart, one at each
    stop) sees every cell its weighing squares hold, so a lane flown is never weighed
    again; and the lanes' frames together see the whole map but slivers along its edge
    (at a bend near the edge the frames can fall short by a fraction of a cell: in 400
    random draws at most 0.05 % of the cells, all within 5 m of the edge)."""
    if math.dist(start, goal) < 1.0:
        return
    bounds, res, shape = (0.0, 0.0, 160.0, 120.0), 0.5, (240, 320)
    lanes = AlignedLanes(bounds, 40.0, res, start, goal, 5.0)
    everything = np.zeros(shape, dtype=bool)
    for pts, bends in zip(lanes.points, lanes.bends, strict=True):
        stops = pts[np.r_[0, bends, len(pts) - 1]]
        frames = np.vstack([_frames(a, b, 5.0) for a, b in zip(stops[:-1], stops[1:],
                                                                strict=True)]
                           or [pts[:1]])
        seen = _seen(square_windows(frames, 40.0, (0.0, 0.0), res, shape), shape)
        weighed = _seen(square_windows(pts, lanes.view, (0.0, 0.0), res, shape), shape)
        assert not (weighed & ~seen).any()
        everything |= seen
    assert everything.mean() >= 0.999
    i, j = np.nonzero(~everything)
    x, y = (j + 0.5) * res, (i + 0.5) * res
    assert (np.minimum.reduce([x, 160.0 - x, y, 120.0 - y]) <= 10.0).all()


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 1000), st.sampled_from(["corners", "sides", "vertical", "random"]),
       st.booleans(), st.sampled_from(["beeline", "aligned"]))
def test_any_method_may_fly_them_and_the_verdict_is_right(n, placement, feasible, route):
    """``route="beeline"`` or ``"aligned"`` as a scout option (path_aware's and
    proof_aware's gains; a 20 m footprint, so that the 120 x 90 m scene's way is long
    enough for a beeline): the episode ends with a verdict that the scipy reference
    confirms."""
    scene = sp.load_scene(f"mars:{n}?size=240x180&obstacles=0.25&placement={placement}"
                          f"&feasible={feasible}")
    method = "path_aware" if route == "beeline" else "proof_aware"
    check_guarantees(scene, sp.scout(scene, method=method, route=route, altitude=10.0,
                                     seed=n))
