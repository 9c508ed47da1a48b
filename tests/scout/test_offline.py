"""The offline clairvoyant planner (method ``offline``): verdicts against scipy's csgraph
Dijkstra (tests/scout/test_proof.py's 8-neighbour graph, corners not cut), its plan's
frames against the episode's, the proof its flight sees, reproducibility and the CLI."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import scoutplan as sp
from scoutplan.cli import main
from scoutplan.core.episode import EpisodeStatus
from scoutplan.scout.motion import MotionModel
from scoutplan.scout.offline import PROOF_STEP, Offline, plan_flight, simulate_frames
from scoutplan.scout.policy import PolicyError
from scoutplan.scout.sensor import Camera
from tests.scout.test_proof import ref_dist

SLOW = settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def scenes(draw) -> str:
    """Small mars scenes (footprint 20 cells at 2 m per cell: several lanes) with every
    placement, feasible or not, and the open and closed boxes."""
    if draw(st.integers(0, 5)) == 0:
        kind = draw(st.sampled_from(["open", "closed"]))
        return f"box:{kind}?size=64x48&resolution=2&seed={draw(st.integers(0, 50))}"
    size = draw(st.sampled_from(["48x36", "64x48", "80x40"]))
    placement = draw(st.sampled_from(["corners", "flipped", "sides", "vertical", "random"]))
    obstacles = draw(st.sampled_from([0.1, 0.2, 0.3]))
    seed = draw(st.integers(0, 10_000))
    return (f"mars:{seed}?size={size}&resolution=2&placement={placement}"
            f"&obstacles={obstacles}")


def truth_of(scene: sp.Scene) -> np.ndarray:
    g = scene.grid
    return np.where(g.traversable, g.cost, np.inf)


def reference_optimum(scene: sp.Scene) -> float:
    g = scene.grid
    return float(ref_dist(truth_of(scene), g.resolution, g.cell_of(*scene.goal))
                 [g.cell_of(*scene.start)])


@SLOW
@given(scenes())
def test_every_verdict_is_right(spec):
    scene = sp.load_scene(spec)
    res = sp.scout(scene, method="offline", seed=0)
    optimum = reference_optimum(scene)
    if math.isinf(optimum):
        assert res.status is EpisodeStatus.INFEASIBLE
    else:
        assert res.status is EpisodeStatus.OPTIMAL
        assert res.follower_cost == pytest.approx(optimum, rel=1e-9)


def first_frame(scene: sp.Scene, camera: Camera) -> np.ndarray:
    g = scene.grid
    explored = np.zeros(g.shape, bool)
    i0, i1, j0, j1 = camera.window(*scene.start, g.origin, g.resolution, g.shape)
    explored[i0:i1, j0:j1] = True
    return explored


@SLOW
@given(scenes(), st.sampled_from([PROOF_STEP, 0.05]))
def test_the_tour_sees_its_proof(spec, step):
    """Untrimmed, the lanes' frames see the whole proof set; trimmed, what the frames
    see still proves the verdict on the reference: no path on the map "true where seen,
    c_min elsewhere" undercuts the optimum, and one through seen cells reaches it. So
    the plan proves by itself (a verdict time), at the default proof-set step and a
    finer one (whose rounds once left out the optimal path's corner cells)."""
    scene = sp.load_scene(spec)
    g, camera = scene.grid, Camera()
    explored = first_frame(scene, camera)
    full = plan_flight(g, scene.start, scene.goal, explored, camera, trim=False, cut=False,
                       proof_step=step)
    assert not (full.proof_set & ~full.covered).any()
    plan = plan_flight(g, scene.start, scene.goal, explored, camera, proof_step=step)
    assert plan.verdict_time is not None
    seen = plan.covered
    truth = truth_of(scene)
    s, t = g.cell_of(*scene.start), g.cell_of(*scene.goal)
    optimum = reference_optimum(scene)
    lower = ref_dist(np.where(seen, truth, g.c_min), g.resolution, t)[s]
    if math.isinf(optimum):
        assert math.isinf(lower)
    else:
        assert lower >= optimum * (1 - 1e-9)
        feasible = ref_dist(np.where(seen, truth, np.inf), g.resolution, t)[s]
        assert feasible == pytest.approx(optimum, rel=1e-9)


def test_a_flight_planned_mid_episode_starts_where_the_scout_is():
    """``scout_at``: the flight begins at the scout's position at ``t0`` (its first frame
    lies there, the verdict comes after ``t0``), and what its frames see proves the
    verdict on the reference, as from the start."""
    scene = sp.load_scene("mars:5?size=240x180&placement=random")
    g, camera = scene.grid, Camera()
    explored = first_frame(scene, camera)
    at = (float(g.bounds[2]) - 5.0, float(g.bounds[1]) + 5.0)  # a corner of the map
    plan = plan_flight(g, scene.start, scene.goal, explored, camera, t0=30.0,
                       scout_at=at)
    assert plan.verdict_time is not None and plan.verdict_time > 30.0
    _, points, _ = simulate_frames(plan.waypoints, at, MotionModel(), camera.frame_rate,
                                   30.0)
    assert np.hypot(*(points[0] - np.asarray(at))) < 1.0
    truth = truth_of(scene)
    s, t = g.cell_of(*scene.start), g.cell_of(*scene.goal)
    lower = ref_dist(np.where(plan.covered, truth, g.c_min), g.resolution, t)[s]
    assert lower >= reference_optimum(scene) * (1 - 1e-9)


def test_the_episode_flies_the_plan_and_ends_where_it_said():
    """The episode's frames are the plan's (simulate_frames is the episode's clock and
    motion), and the verdict comes at the frame the plan predicted (no fallback)."""
    scene = sp.load_scene("mars:7?size=80x60&resolution=2")
    policy = Offline()
    res = sp.scout(scene, method=policy, seed=0)
    plan = policy.plan
    assert res.status is EpisodeStatus.OPTIMAL and policy.n_fallback == 0
    assert res.tau_term == plan.verdict_time
    times, points, _ = simulate_frames(plan.waypoints, scene.start, MotionModel(), 2.0)
    frames = np.asarray(res.frames)[1:]  # after the first frame at the start
    assert len(frames) == np.count_nonzero(times <= res.tau_term + 1e-9)
    np.testing.assert_allclose(frames[:, 0], times[:len(frames)], atol=1e-9)
    np.testing.assert_allclose(frames[:, 1:], points[:len(frames)], atol=1e-9)


@pytest.mark.parametrize("step", [0.0, -0.1, 1.5, "fine"])
def test_a_bad_proof_step_is_refused(step):
    with pytest.raises(PolicyError, match="proof_step"):
        Offline(proof_step=step)


def test_simulated_frames_by_hand():
    """One 40 m leg from rest at 10 m/s, 3 m/s^2 (longer than the 33.3 m ramp: 40 / 10
    + 10 / 3 = 7.33 s) and a 0 m leg: frames at 0.5 s ticks, s = 1.5 t^2 at first and
    40 - 1.5 (7.33 - t)^2 while braking; the 0 m leg hovers to the next tick."""
    times, points, legs = simulate_frames(np.array([[40.0, 0.0], [40.0, 0.0]]), (0.0, 0.0),
                                          MotionModel(), 2.0)
    total = 40 / 10 + 10 / 3
    n = int(total / 0.5)
    assert list(times[:n]) == [0.5 * (k + 1) for k in range(n)]
    assert points[0, 0] == pytest.approx(1.5 * 0.25)
    assert points[n - 1, 0] == pytest.approx(40 - 1.5 * (total - 0.5 * n) ** 2)
    assert times[n] == 0.5 * (n + 1) and points[n, 0] == 40.0 and legs[n] == 1


def _record(spec: str, seed: int) -> str:
    d = sp.scout(sp.load_scene(spec), method="offline", seed=seed).to_dict(arrays=True)
    for key in ("wall_time_s", "timings"):
        d.pop(key)
    return json.dumps(d, sort_keys=True, allow_nan=True)


def test_same_seed_same_json():
    spec = "mars:4?size=64x48&resolution=2&placement=random"
    assert _record(spec, 3) == _record(spec, 3)


def test_cli_lists_and_runs_it(capsys, tmp_path):
    assert main(["list", "methods"]) == 0
    out = capsys.readouterr().out
    line = [x for x in out.splitlines() if x.startswith("offline")]
    assert line and "clairvoyant" in line[0]
    path = tmp_path / "r.json"
    assert main(["run", "--scene", "mars:2?size=64x48&resolution=2", "--method", "offline",
                 "--out", str(path), "-q"]) == 0
    rec = json.loads(path.read_text())
    assert rec["method"] == "offline" and rec["status"] == "OPTIMAL"


def test_a_bare_state_is_refused():
    """Outside an episode (no camera, no motion model to plan with) it says so."""
    scene = sp.load_scene("mars:2?size=64x48&resolution=2")
    state = sp.start_episode(scene).state
    bare = sp.ScoutState(t=0.0, pose=scene.start, explored=np.array(state.explored),
                         cost=scene.grid.cost, optimistic_path=None, feasible_path=None,
                         lower_bound=0.0, upper_bound=math.inf, mode="c_max", coverage=0.0,
                         time_limit=1e3, resolution=state.resolution, origin=state.origin,
                         start=scene.start, goal=scene.goal)
    policy = Offline()
    policy.reset(scene, 0)
    with pytest.raises(sp.PolicyError, match="offline"):
        policy.next_target(bare)
