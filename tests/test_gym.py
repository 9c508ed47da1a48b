"""The Gymnasium environment scoutplan/Scout-v0 and LearnedPolicy (the extra ``gym``).

The env passes Gymnasium's own checker, runs under ``make_vec(..., "async")`` and pickles
(mid-episode too); one seed and one action sequence give one record; the return of a
terminated episode is -tau_term and of a truncated one -budget; the observation is what
the module documents (checked by hand on a small map); a learned policy run through
``scoutplan.scout``, ``scoutplan run`` and a sweep flies the env's episode.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

gymnasium = pytest.importorskip("gymnasium")

import scoutplan as sp  # noqa: E402
import scoutplan.gym as sg  # noqa: E402
from scoutplan.cli import main  # noqa: E402
from scoutplan.runs.sweep import load_runs, run_sweep  # noqa: E402

SCENE = "mars:0?size=48x32&resolution=4"
GEN = "mars:{seed}?size=48x32&resolution=4"
KW = {"obs_size": (16, 24)}


def rollout(env, seed: int, actions=None, rng_seed: int = 0, check_space: bool = False):
    """Run one episode (``actions`` in turn, else uniform ones from ``rng_seed``); returns
    (rewards, last info, actions flown)."""
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(rng_seed)
    rewards, flown = [], []
    k = 0
    while True:
        a = actions[k] if actions is not None else rng.uniform(-1, 1, 2).astype(np.float32)
        k += 1
        obs, r, term, trunc, info = env.step(a)
        if check_space:
            assert env.observation_space.contains(obs)
        rewards.append(r)
        flown.append(a)
        if term or trunc:
            return rewards, info, flown, term, trunc


def record(env) -> dict:
    d = env.unwrapped.result().to_dict()
    d.pop("wall_time_s")
    d.pop("timings")
    return d


def test_importing_scoutplan_does_not_import_gymnasium():
    code = "import sys, scoutplan; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "False"


def test_registered_and_passes_the_env_checker():
    from gymnasium.utils.env_checker import check_env

    assert sg.ENV_ID in gymnasium.registry
    env = gymnasium.make(sg.ENV_ID, scene=GEN, **KW)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space == gymnasium.spaces.Box(-1, 1, (2,), np.float32)
    assert env.observation_space["image"].shape == (5, 16, 24)
    assert env.observation_space["vector"].shape == (12,)


def test_the_return_is_minus_tau_term_and_the_last_info_is_a_record():
    env = sg.ScoutEnv(SCENE, budget=5000.0, **KW)  # random targets: time for a verdict
    for rng_seed in range(3):
        rewards, info, _, term, trunc = rollout(env, 0, rng_seed=rng_seed, check_space=True)
        rec = env.result()
        assert term and not trunc and info["status"] in ("OPTIMAL", "INFEASIBLE")
        assert sum(rewards) == pytest.approx(-rec.tau_term, rel=1e-12, abs=1e-9)
        assert info["tau_term"] == rec.tau_term and info["status"] == rec.status.name
        for key in ("follower_cost", "tau_first", "tau_opt", "coverage"):
            assert info[key] == getattr(rec, key)
        # the verdict is right whatever the targets were
        assert rec.follower_cost == rec.exact_optimal_cost
        assert all(r <= 0 for r in rewards)


def test_a_budget_truncates_and_the_return_is_minus_the_budget():
    env = sg.ScoutEnv(SCENE, budget=20.0, **KW)
    rewards, info, _, term, trunc = rollout(env, 1, actions=[(0.9, 0.9), (-0.9, -0.9)] * 50)
    assert trunc and not term and info["status"] == "BUDGET_EXHAUSTED"
    assert sum(rewards) == pytest.approx(-20.0, rel=1e-12)
    assert env.result().sim_time_s == 20.0
    with pytest.raises(sp.PlanningError, match="reset"):
        env.step((0.0, 0.0))


def test_auto_budget_is_ten_lawnmower_covers():
    scene = sp.load_scene(SCENE)  # 192 x 128 m, 40 m footprint, 10 m/s
    assert sg.auto_budget(scene) == pytest.approx(10 * 192 * 128 / (40 * 10))
    assert sg.auto_budget(scene, v_max=5.0) == pytest.approx(2 * sg.auto_budget(scene))


def test_same_seed_same_actions_same_episode():
    a, b = sg.ScoutEnv(GEN, **KW), sg.ScoutEnv(GEN, **KW)
    ra, ia, acts, *_ = rollout(a, 7, rng_seed=3)
    rb, ib, *_ = rollout(b, 7, actions=acts)
    assert ra == rb and ia == ib and record(a) == record(b)
    # another seed draws another scene from the generator
    b.reset(seed=8)
    assert b.unwrapped._drawn[0] != ia["scene"]


def test_scenes_from_a_list_and_from_a_generator_follow_the_seed():
    specs = [SCENE, "mars:1?size=48x32&resolution=4"]
    env = sg.ScoutEnv(specs, **KW)
    drawn = {env.reset(seed=s)[1]["scene"] for s in range(12)}
    assert drawn == set(specs)
    gen = sg.ScoutEnv(GEN, scene_seeds=(5, 7), **KW)
    seen = [gen.reset(seed=s)[1]["scene"] for s in range(10)]
    assert set(seen) == {GEN.replace("{seed}", "5"), GEN.replace("{seed}", "6")}
    assert seen == [gen.reset(seed=s)[1]["scene"] for s in range(10)]
    _, info = gen.reset(seed=0, options={"scene": SCENE})
    assert info["scene"] == SCENE


def test_pickles_fresh_and_mid_episode():
    fresh = pickle.loads(pickle.dumps(sg.ScoutEnv(GEN, **KW)))
    assert fresh.reset(seed=2)[1]["scene"] == sg.ScoutEnv(GEN, **KW).reset(seed=2)[1]["scene"]
    env = sg.ScoutEnv(GEN, **KW)
    env.reset(seed=4)
    for a in [(0.5, 0.5), (-0.5, 0.2)]:
        env.step(np.asarray(a, dtype=np.float32))
    copy = pickle.loads(pickle.dumps(env))
    for a in [(0.9, -0.9), (-0.9, 0.9)] * 40:
        x, y = env.step(a), copy.step(a)
        assert x[1:] == y[1:]
        assert all(np.array_equal(x[0][k], y[0][k]) for k in ("image", "vector"))
        if x[2] or x[3]:
            break
    assert record(env) == record(copy)
    assert env.np_random.integers(10**9) == copy.np_random.integers(10**9)


def test_runs_vectorised_in_subprocesses():
    venv = gymnasium.make_vec(sg.ENV_ID, num_envs=2, vectorization_mode="async", scene=GEN,
                              **KW)
    try:
        obs, _ = venv.reset(seed=0)
        assert obs["image"].shape == (2, 5, 16, 24)
        for _ in range(3):
            obs, r, term, trunc, _ = venv.step(venv.action_space.sample())
            assert r.shape == (2,) and (r <= 0).all()
            assert venv.observation_space.contains(obs)
    finally:
        venv.close()


def test_the_observation_by_hand():
    """A 4 x 6 map of 10 m cells under a 2 x 3 image: 2 x 2 blocks."""
    cost = np.array([[1., 2., 3., 4., 1., 1.],
                     [2., 2., 4., 4., 1., 1.],
                     [1., 1., 1., 1., 1., 1.],
                     [1., 1., 1., 1., 1., 1.]])
    trav = np.ones_like(cost, dtype=bool)
    trav[1, 1] = False
    cost[1, 1] = np.inf
    scene = sp.Scene("hand", sp.GridMap(cost, trav, 10.0), (5.0, 5.0), (55.0, 35.0))
    obs = sg.Observer(scene, c_min=1.0, c_max=4.0, obs_size=(2, 3))
    explored = np.zeros((4, 6), dtype=bool)
    explored[0, :3] = explored[1, 0] = explored[1, 1] = True
    state = sp.ScoutState(t=30.0, pose=(25.0, 5.0), explored=explored, cost=cost,
                          optimistic_path=np.array([[5.0, 5.0], [55.0, 5.0]]),
                          feasible_path=None, lower_bound=80.0, upper_bound=math.inf,
                          mode="c_min", coverage=explored.mean(), time_limit=120.0,
                          resolution=10.0, origin=(0.0, 0.0), start=scene.start,
                          goal=scene.goal)
    o = obs(state)
    img = o["image"]
    np.testing.assert_allclose(img[0], [[1.0, 0.25, 0.0], [0.0, 0.0, 0.0]])
    # block (0, 0): costs 1, 2, 2 and blocked (1) over c_max 4; block (0, 1): 3 / 4
    np.testing.assert_allclose(img[1], [[(0.25 + 0.5 + 0.5 + 1.0) / 4, 0.75, 0.0],
                                        [0.0, 0.0, 0.0]])
    np.testing.assert_array_equal(img[2], [[1, 1, 1], [0, 0, 0]])
    assert not img[3].any()
    np.testing.assert_array_equal(img[4], [[0, 1, 0], [0, 0, 0]])
    ref = 1.0 * math.dist(scene.start, scene.goal)
    np.testing.assert_allclose(o["vector"], [ref / 80.0, 0, 0, 1, 0.25, explored.mean(),
                                             25 / 30 - 1, 5 / 20 - 1, 55 / 30 - 1, 35 / 20 - 1,
                                             5 / 30 - 1, 5 / 20 - 1], rtol=1e-6)
    assert obs.to_world((-1, -1)) == (0.0, 0.0) and obs.to_world((1, 1)) == (60.0, 40.0)
    assert obs.to_world((3, -7)) == (60.0, 0.0)  # clipped onto the map


def test_an_image_larger_than_the_map_repeats_cells():
    env = sg.ScoutEnv(scene="mars:0?size=16x16&resolution=10", obs_size=(32, 32))
    o, _ = env.reset(seed=0)
    explored = env.unwrapped._episode.state.explored
    assert explored.shape == (16, 16) and 0 < explored.mean() < 1
    # every image pixel shows its cell: 2 x 2 pixels per cell
    np.testing.assert_array_equal(o["image"][0], np.kron(explored, np.ones((2, 2))))


def _greedy(obs):
    """A deterministic 'model': fly to the far end of the optimistic path's seen part."""
    img = obs["image"]
    todo = np.argwhere((img[2] > 0) & (img[0] < 1))
    if len(todo) == 0:
        todo = np.argwhere(img[0] < 1)
    if len(todo) == 0:
        return np.zeros(2, dtype=np.float32)
    i, j = todo[len(todo) // 2]
    h, w = img.shape[1:]
    return np.array([2 * (j + 0.5) / w - 1, 2 * (i + 0.5) / h - 1], dtype=np.float32)


def test_a_learned_policy_flies_the_envs_episode():
    env = sg.ScoutEnv(SCENE, **KW)
    obs, _ = env.reset(seed=0, options={"scene": SCENE})
    ep_seed = env.unwrapped._drawn[1]
    total = 0.0
    while True:
        obs, r, term, trunc, info = env.step(_greedy(obs))
        total += r
        if term or trunc:
            break
    scene = sp.load_scene(SCENE)
    rec = sp.scout(scene, method=sg.LearnedPolicy(predict=_greedy, obs_size=KW["obs_size"]),
                   seed=ep_seed, budget=sg.auto_budget(scene))
    env_rec = env.result()
    assert rec.status == env_rec.status and rec.tau_term == env_rec.tau_term
    np.testing.assert_array_equal(rec.scout_path, env_rec.scout_path)
    assert total == pytest.approx(-rec.tau_term)


@pytest.fixture
def model_module(tmp_path, monkeypatch) -> str:
    """A module outside the repository holding a numpy 'model' (on sys.path and
    PYTHONPATH, for sweep workers)."""
    d = tmp_path / "models"
    d.mkdir()
    src = Path(__file__).read_text()
    start, end = src.index("def _greedy"), src.index("def test_a_learned_policy")
    (d / "greedy_model.py").write_text("import numpy as np\n\n\n" + src[start:end])
    monkeypatch.syspath_prepend(str(d))
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(
        [str(d)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    monkeypatch.delitem(sys.modules, "greedy_model", raising=False)
    return "greedy_model:_greedy"


def test_a_learned_policy_in_run_and_in_a_sweep(model_module, tmp_path, capsys):
    out = tmp_path / "run.json"
    assert main(["run", "--scene", SCENE, "--method", "scoutplan.gym:LearnedPolicy",
                 "--scout-option", f"predict={model_module}", "--scout-option",
                 "obs_size=16x24", "--out", str(out), "--quiet"]) == 0, capsys.readouterr()
    rec = json.loads(out.read_text())
    assert rec["status"] in ("OPTIMAL", "INFEASIBLE")
    assert rec["follower_cost"] == rec["exact_optimal_cost"]
    cfg = {"scenes": [SCENE], "followers": {"astar": {"plugin": "grid_astar"}}, "seeds": [0],
           "methods": {"learned": {"plugin": "scoutplan.gym:LearnedPolicy",
                                   "predict": model_module, "obs_size": [16, 24]},
                       "path_aware": {}}}
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(cfg))
    summary = run_sweep(path, tmp_path / "out", jobs=1)
    assert summary.total == 2 and summary.done == 2
    runs = {r["method"]: r for r in load_runs(tmp_path / "out")}
    assert runs["learned"]["tau_term"] == rec["tau_term"]
    assert runs["learned"]["exact_optimal_cost"] == runs["path_aware"]["exact_optimal_cost"]


def test_a_learned_policy_loads_a_saved_ppo_model(tmp_path):
    sb3 = pytest.importorskip("stable_baselines3")
    env = sg.ScoutEnv(SCENE, budget=30.0, **KW)
    model = sb3.PPO("MultiInputPolicy", env, n_steps=16, batch_size=16, seed=0, device="cpu")
    model.save(tmp_path / "m.zip")
    policy = sp.make_policy("scoutplan.gym:LearnedPolicy", model=str(tmp_path / "m.zip"))
    assert policy.obs_size == KW["obs_size"]
    obs, _ = env.reset(seed=0)
    while True:
        a, _ = model.predict(obs, deterministic=True)
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    rec = sp.scout(sp.load_scene(SCENE), method=policy, seed=env.unwrapped._drawn[1],
                   budget=30.0)
    assert rec.status == env.result().status
    np.testing.assert_array_equal(rec.scout_path, env.result().scout_path)


@pytest.mark.parametrize("kwargs, match", [
    ({"render_mode": "human"}, "render_mode"),
    ({"budget": -3}, "budget"),
    ({"obs_size": "48"}, "obs_size"),
    ({"obs_size": (0, 4)}, "obs_size"),
    ({"v_mxa": 3}, "v_mxa"),
    ({"scene": []}, "scene"),
])
def test_bad_arguments_are_one_clear_error(kwargs, match):
    with pytest.raises(sp.ScoutplanError, match=match):
        sg.ScoutEnv(**{"scene": SCENE, **kwargs})


def test_step_before_reset_and_a_bad_action():
    env = sg.ScoutEnv(SCENE, **KW)
    with pytest.raises(sp.PlanningError, match="reset"):
        env.step((0.0, 0.0))
    env.reset(seed=0)
    with pytest.raises(sp.PolicyError, match="2 numbers"):
        env.step((0.0, 0.0, 1.0))
    with pytest.raises(sp.PolicyError, match="not finite"):
        env.step((math.nan, 0.0))
    with pytest.raises(sp.PolicyError, match="one of model"):
        sg.LearnedPolicy()
