"""scoutplan.proof_lower_bound: valid against real episodes of every kind of scout, exact
on a hand-checked map, and a one-line error on bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.scout.limit import _new_cells, _sweep_frames, limit_parts

METHODS = ["path_aware", "proof_aware", "oracle", "lawnmower", "anytime", "offline"]
PLACEMENTS = ["corners", "flipped", "sides", "vertical", "random"]
SIZES = ["160x120", "200x150", "240x180"]

scene_specs = st.one_of(
    st.builds(lambda k, size, place: f"mars:{k}?size={size}&placement={place}",
              st.integers(0, 400), st.sampled_from(SIZES), st.sampled_from(PLACEMENTS)),
    st.builds(lambda kind, k, size, around: f"box:{kind}?seed={k}&size={size}&around={around}",
              st.sampled_from(["open", "closed"]), st.integers(0, 50), st.sampled_from(SIZES),
              st.sampled_from(["start", "goal"])),
)
motions = st.fixed_dictionaries({}, optional={
    "v_max": st.sampled_from([5.0, 10.0]), "a_max": st.sampled_from([3.0, 100.0]),
    "altitude": st.sampled_from([10.0, 20.0]), "frame_rate": st.sampled_from([1.0, 2.0])})


@settings(max_examples=16, deadline=None)
@given(spec=scene_specs, method=st.sampled_from(METHODS), seed=st.integers(0, 3),
       options=motions)
def test_bound_below_every_verdict(spec, method, seed, options):
    scene = sp.load_scene(spec)
    bound = sp.proof_lower_bound(scene, **options)
    assert bound >= 0.0
    run = sp.scout(scene, method, seed=seed, **options)
    assert run.tau_term is not None, (spec, method, run.status)
    assert bound <= run.tau_term * (1 + 1e-9) + 1e-9, (spec, method, seed, options)


@pytest.mark.parametrize("spec", ["mars:3?size=200x150&placement=random",
                                  "box:open?size=200x150",
                                  "box:closed?size=400x300&around=goal"])
def test_bound_below_all_methods(spec):
    scene = sp.load_scene(spec)
    bound = sp.proof_lower_bound(scene)
    assert bound > 0.0  # the scenes need flight: a bound of 0 would test nothing
    for method in METHODS:
        for seed in (0, 1):
            run = sp.scout(scene, method, seed=seed)
            assert bound <= run.tau_term * (1 + 1e-9), (method, seed)


def corridor() -> sp.Scene:
    """200 m x 20 m at 1 m cells, cost 1 everywhere: nothing is dearer than c_min, so the
    goal cell is all that must be seen."""
    grid = sp.GridMap(np.ones((20, 200)), resolution=1.0)
    return sp.Scene("corridor", grid, grid.cell_center(5, 0), grid.cell_center(5, 199))


def test_hand_checked_corridor():
    parts = limit_parts(corridor())
    assert parts["must_see"] == 1  # the goal cell
    # The goal cell's centre is 199 m ahead; the 40 m camera sees it from 179 m on:
    # 10/3 s ramp to 10 m/s (16.67 m), then 162.33 m at 10 m/s = 19.57 s -> tick 20.0.
    assert parts["reach"] == pytest.approx(20.0)
    assert parts["tour"] == pytest.approx(20.0)
    assert parts["sweep"] == pytest.approx(0.5)  # one frame after the first
    assert parts["bound"] == pytest.approx(20.0)
    # Slower and nearer-sighted: 10 m camera (altitude 5), 5 m/s, a = 1:
    # 194 m to go, 5 s ramp over 12.5 m + 181.5 m / 5 = 41.3 s -> tick 41.5.
    assert sp.proof_lower_bound(corridor(), altitude=5, v_max=5, a_max=1) == pytest.approx(41.5)
    # A straight flight at full speed gets there: the bound is 20.0, the lawnmower's
    # stops make it later, never earlier.
    run = sp.scout(corridor(), "path_aware")
    assert 20.0 <= run.tau_term


def ringed_goal() -> sp.Scene:
    """A corridor 300 m x 20 m at 1 m cells, cost 1, with a ring two cells thick around
    the goal (rows 2-17, columns 268-291): infeasible, and no single blocked cell would
    open it, so no cell is must-see; only the blocking walks (step 3) bound it."""
    return _ringed("ringed goal", (20, 300), (2, 18, 268, 292), (10, 0), (10, 280))


def _ringed(name: str, shape: tuple[int, int], outer: tuple[int, int, int, int],
            start: tuple[int, int], goal: tuple[int, int]) -> sp.Scene:
    """A map of 1 m cells at cost 1 with a closed ring two cells thick: rows and
    columns ``outer`` (first, end, first, end) blocked, all but its two-cell rim
    free again."""
    free = np.ones(shape, dtype=bool)
    i0, i1, j0, j1 = outer
    free[i0:i1, j0:j1] = False
    free[i0 + 2:i1 - 2, j0 + 2:j1 - 2] = True
    grid = sp.GridMap(np.ones(shape), free, resolution=1.0)
    return sp.Scene(name, grid, grid.cell_center(*start), grid.cell_center(*goal))


def test_hand_checked_ring_around_the_goal():
    parts = limit_parts(ringed_goal())
    assert parts["must_see"] == 0 and parts["walks"] > 0
    # The farthest walk is the goal's ray east: its wall cells (10, 290), (10, 291) are
    # seen from x >= 290.5 - 20 = 270.5 m, 270 m beyond the start's centre (0.5 m):
    # 10/3 s ramp (16.67 m), then 253.33 m at 10 m/s: 28.67 s -> tick 29.0. No walk's
    # wall lies farther (column 291 is the last blocked one), and the spanning tree
    # over the walks' sets is shorter (the ring's sets overlap): the bound is the reach.
    assert parts["reach"] == pytest.approx(29.0)
    assert parts["tour"] == pytest.approx(29.0)
    assert parts["bound"] == pytest.approx(29.0)
    for method in METHODS:
        run = sp.scout(ringed_goal(), method)
        assert run.status is sp.EpisodeStatus.INFEASIBLE
        assert 29.0 <= run.tau_term, method


def long_box() -> sp.Scene:
    """300 m x 60 m at 1 m cells, cost 1, a closed box two cells thick around the start
    (inside: columns 50-249, rows 25-34, 10 m across, which the first frame spans):
    its west and east ends lie 81 m and 80 m from the start, in opposite directions."""
    return _ringed("long box", (60, 300), (23, 37, 48, 252), (30, 150), (55, 150))


def test_hand_checked_stops_in_a_long_box():
    parts = limit_parts(long_box())
    # Every walk out leaves the inside through an inner face; the east one (column
    # 250, x = 250.5 m) is seen from x >= 230.5, the west one (column 49) from x <= 69.5,
    # the start at x = 150.5. The continuous-flight tree is one 161 m flight: the tour
    # part is from rest over 80 + 81 m, 3.33 s + 14.43 s = 17.77 s -> tick 18.0.
    assert parts["tour"] == pytest.approx(18.0)
    # The best flight goes east, stops (80 m from rest to rest: 8 + 3.33 s) and turns
    # west (161 m from rest: 17.77 s): 29.1 s -> the frame at 29.5 s. The stop-aware
    # part must not exceed that, and its cells lose little of it.
    assert 0.85 * 29.5 <= parts["stops"] <= 29.5
    assert parts["bound"] == parts["stops"]
    run = sp.scout(long_box(), "offline")
    assert run.status is sp.EpisodeStatus.INFEASIBLE and run.tau_term >= 29.5


def test_new_cells_by_brute_force():
    """The most new cells per frame against every shift on a fine lattice."""
    r, side = 1.0, 10  # a 9 m camera: up to floor(9 / 1) + 1 cells a side
    for shift in (0.0, 0.4, 1.0, 2.5, 4.0, 12.0):
        best = 0
        for dx in np.linspace(0, shift, 41):
            dy = math.sqrt(max(shift * shift - dx * dx, 0.0))
            for ox in np.linspace(0, r, 7, endpoint=False):
                for oy in np.linspace(0, r, 7, endpoint=False):
                    c0 = {(i, j) for i in range(-30, 30) for j in range(-30, 30)
                          if abs(j + 0.5 - ox) <= 4.5 and abs(i + 0.5 - oy) <= 4.5}
                    c1 = {(i, j) for i in range(-30, 30) for j in range(-30, 30)
                          if abs(j + 0.5 - ox - dx) <= 4.5 and abs(i + 0.5 - oy - dy) <= 4.5}
                    best = max(best, len(c1 - c0))
        assert best <= _new_cells(shift, side, r), shift


def test_sweep_frames_counts_the_ramp():
    # 1 m cells, 4 m camera (5 cells a side), 2 m/s, 1 m/s^2, 1 Hz: the first shift is
    # 0.5 m (one new column and row at most: 2*5 - 1 = 9 new cells), the second 1.5 m
    # (dx just over 1, dy 1.1: two of each, 5*4 - 4 = 16), then 2 m a frame, where the
    # count takes |dx| = 2 as three columns (5*4 - 3 = 17; a shift of exactly 2 cells
    # adds two, but float rounding must not make the bound too small).
    assert _new_cells(0.5, 5, 1.0) == 9
    assert _new_cells(1.5, 5, 1.0) == 16
    assert _new_cells(2.0, 5, 1.0) == 17
    assert _sweep_frames(9, 4.0, 1.0, 2.0, 1.0, 1.0) == 1
    assert _sweep_frames(25, 4.0, 1.0, 2.0, 1.0, 1.0) == 2
    assert _sweep_frames(26, 4.0, 1.0, 2.0, 1.0, 1.0) == 3
    assert _sweep_frames(25 + 17 * 5, 4.0, 1.0, 2.0, 1.0, 1.0) == 7
    assert _sweep_frames(25 + 17 * 5 + 1, 4.0, 1.0, 2.0, 1.0, 1.0) == 8


def test_bad_input():
    with pytest.raises(sp.PlanningError, match="unknown scout option 'v_mx'") as e:
        sp.proof_lower_bound(corridor(), v_mx=3)
    assert "\n" not in str(e.value)
    with pytest.raises(sp.PlanningError, match="scene must be a Scene") as e:
        sp.proof_lower_bound("mars:1")
    assert "\n" not in str(e.value)
    with pytest.raises(sp.PlanningError, match="v_max"):
        sp.proof_lower_bound(corridor(), v_max=-1)
