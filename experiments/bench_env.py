"""Speed of the Gymnasium env beside ``scoutplan.scout`` flying the same targets.

For each map size, random targets (uniform over the map, seeded) are flown twice on the
same scenes in the same process: through ``ScoutEnv`` (reset + one step per target, the
observation built at every step) and through ``scoutplan.scout`` with a policy that
replays the same targets. Both fly the same episode (checked: same scout path), so the
difference is the env's overhead (observations, info, the action mapping). Building the
scene is left out of both clocks; each run computes the scene's reference optima itself. Runs
alternate env / scout per scene so that machine load hits both alike.

    python experiments/bench_env.py [--scenes 4] [--rounds 2]
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

import numpy as np

import scoutplan as sp
from scoutplan.core.episode import _EXACT_CACHE
from scoutplan.gym import DEFAULT_OBS_SIZE, ScoutEnv, auto_budget

SIZES = ("640x480", "320x240")


class Replay(sp.ScoutPolicy):
    """Flies a fixed list of world targets, in turn."""

    name = "replay"

    def __init__(self, targets):
        self.targets = list(targets)

    def reset(self, scene, seed):
        self.k = 0

    def next_target(self, state):
        self.k += 1
        return self.targets[self.k - 1]


def env_episode(env: ScoutEnv, spec: str, actions: np.ndarray) -> tuple[float, int, float, list]:
    """(wall s, steps, sim s, world targets) of one env episode on ``spec``."""
    t0 = time.perf_counter()
    env.reset(seed=0, options={"scene": spec})
    steps, targets = 0, []
    for a in actions:
        targets.append(env._observer.to_world(a))
        _, _, term, trunc, _ = env.step(a)
        steps += 1
        if term or trunc:
            break
    else:
        raise RuntimeError("ran out of actions; give more")
    wall = time.perf_counter() - t0
    return wall, steps, env.result().sim_time_s, targets


def first_targets(env: ScoutEnv, spec: str, actions: np.ndarray) -> list:
    """The world targets of ``actions`` on ``spec`` (the map's extent only, no flight)."""
    env.reset(seed=0, options={"scene": spec})
    return [env._observer.to_world(a) for a in actions]


def scout_episode(scene: sp.Scene, targets: list, seed: int) -> tuple[float, Any]:
    t0 = time.perf_counter()
    rec = sp.scout(scene, method=Replay(targets), seed=seed, budget=auto_budget(scene))
    return time.perf_counter() - t0, rec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", type=int, default=4)
    ap.add_argument("--rounds", type=int, default=2)
    a = ap.parse_args(argv)
    # compile the numba kernels first (not counted)
    warm = ScoutEnv("mars:0?size=64x48")
    warm.reset(seed=0)
    while True:
        _, _, term, trunc, _ = warm.step(warm.action_space.sample())
        if term or trunc:
            break
    print(f"random targets, grid_astar, budget auto_budget, obs_size {DEFAULT_OBS_SIZE}, "
          f"{a.scenes} scenes x {a.rounds} rounds per size")
    print(f"{'map':>9} {'runner':>8} {'episodes':>8} {'steps':>6} {'wall s':>8} "
          f"{'steps/s':>8} {'sim s/wall s':>12}")
    for size in SIZES:
        env = ScoutEnv(f"mars:0?size={size}")
        tot = {"env": [0.0, 0, 0.0], "scout": [0.0, 0, 0.0]}
        episodes = 0
        for rnd in range(a.rounds):
            for k in range(a.scenes):
                spec = f"mars:{k}?size={size}"
                scene = env._scene(spec)  # built once, outside the clocks, for both
                actions = np.random.default_rng(1000 * rnd + k).uniform(-1, 1, (5000, 2))
                # Each run computes the scene's exact optimum itself (not the other's
                # cached one), and neither always goes first.
                _EXACT_CACHE.clear()
                if (rnd + k) % 2 == 0:
                    w_env, steps, sim, targets = env_episode(env, spec, actions)
                    _EXACT_CACHE.clear()
                    w_sc, rec = scout_episode(scene, targets, env._drawn[1])
                else:
                    targets = first_targets(env, spec, actions)
                    _EXACT_CACHE.clear()
                    w_sc, rec = scout_episode(scene, targets, env._drawn[1])
                    _EXACT_CACHE.clear()
                    w_env, steps, sim, targets2 = env_episode(env, spec, actions)
                    if targets2 != targets[:len(targets2)]:
                        raise RuntimeError(f"{spec}: the targets differ")
                if not np.array_equal(rec.scout_path, env.result().scout_path):
                    raise RuntimeError(f"{spec}: env and scout() flew different episodes")
                for name, w in (("env", w_env), ("scout", w_sc)):
                    tot[name][0] += w
                    tot[name][1] += steps
                    tot[name][2] += sim
                episodes += 1
        for name in ("env", "scout"):
            w, n, s = tot[name]
            print(f"{size:>9} {name + ('()' if name == 'scout' else ''):>8} {episodes:>8} "
                  f"{n:>6} {w:>8.1f} {n / w:>8.1f} {s / w:>12.1f}")
        print(f"{size:>9} env speed / scout() speed: {tot['scout'][0] / tot['env'][0]:.2f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
