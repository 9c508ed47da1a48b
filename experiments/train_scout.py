"""Train a scout with PPO (Stable-Baselines3, CPU) on small procedural scenes.

The env is ``scoutplan/Scout-v0`` on ``mars:{seed}?size=80x60&resolution=2`` (160 x 120 m,
80 x 60 cells) with training scene seeds from 1000 on; every ``--eval-every`` steps the
deterministic policy flies the held-out scenes (seeds 0..N-1, never trained on) through
``scoutplan.scout`` as :class:`scoutplan.gym.LearnedPolicy`, on the same budget as the
env, beside a random policy, path_aware and proof_aware on the same scenes and seeds.

Writes into ``--out`` (default ``results/gym``): ``train_curve.csv`` (rewritten at every
evaluation, so a stopped run leaves its curve), ``baselines.csv``, ``train_curve.png``,
``train_table.md`` and the model ``scout_ppo.zip``. ``--resume`` continues from the
saved model and curve.

Needs the extra ``learn`` (``pip install -e '.[learn]'``)::

    python experiments/train_scout.py --steps 150000 --eval-every 10000 --held-out 16
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
import time
from pathlib import Path

import numpy as np

import scoutplan as sp
from scoutplan.gym import LearnedPolicy, ScoutEnv, auto_budget

TRAIN = "mars:{seed}?size=80x60&resolution=2"
TRAIN_SEEDS = (1000, 1_000_000)
OBS_SIZE = (15, 20)
REWARD_SCALE = 0.01  # returns of a few hundred seconds -> a few units for PPO's value net


class RandomScout(sp.ScoutPolicy):
    """Uniform random targets over the map (seeded by the episode's seed)."""

    name = "random"

    def reset(self, scene, seed):
        self.rng = np.random.default_rng(seed)

    def next_target(self, state):
        xmin, ymin, xmax, ymax = state.extent
        return (float(self.rng.uniform(xmin, xmax)), float(self.rng.uniform(ymin, ymax)))


def held_out(n: int) -> list[str]:
    return [TRAIN.replace("{seed}", str(k)) for k in range(n)]


def evaluate(method, scenes: list[str], seed: int = 0) -> dict[str, float]:
    """Fly ``method`` on each scene with the env's budget; mean return and verdict rate."""
    rets, verdicts, taus = [], 0, []
    for spec in scenes:
        scene = sp.load_scene(spec)
        r = sp.scout(scene, method=method, seed=seed, budget=auto_budget(scene))
        rets.append(-r.sim_time_s)
        if r.status.name in ("OPTIMAL", "INFEASIBLE"):
            verdicts += 1
            taus.append(r.tau_term)
    return {"mean_return": float(np.mean(rets)), "median_return": float(np.median(rets)),
            "verdict_rate": verdicts / len(scenes),
            "mean_tau_term_verdicts": float(np.mean(taus)) if taus else math.nan}


def make_env(seed: int):
    import gymnasium

    def thunk():
        env = ScoutEnv(scene=TRAIN, scene_seeds=TRAIN_SEEDS, obs_size=OBS_SIZE)
        env = gymnasium.wrappers.TransformReward(env, _scale)
        env.reset(seed=seed)
        return env
    return thunk


def _scale(r: float) -> float:
    return r * REWARD_SCALE


def write_csv(path: Path, rows: list[dict]) -> None:
    if not rows:
        return
    tmp = path.with_suffix(".tmp")
    with tmp.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)


def read_csv(path: Path) -> list[dict]:
    if not path.exists():
        return []
    with path.open() as f:
        return [{k: float(v) if k != "method" else v for k, v in r.items()}
                for r in csv.DictReader(f)]


def baselines(out: Path, scenes: list[str]) -> list[dict]:
    path = out / "baselines.csv"
    rows = read_csv(path)
    if len(rows) == 3:
        return rows
    rows = []
    for name, method in (("random", RandomScout()), ("path_aware", "path_aware"),
                         ("proof_aware", "proof_aware")):
        t0 = time.perf_counter()
        rows.append({"method": name, **evaluate(method, scenes)})
        print(f"baseline {name}: {rows[-1]} ({time.perf_counter() - t0:.0f} s)", flush=True)
    write_csv(path, rows)
    return rows


def plot(out: Path, curve: list[dict], base: list[dict]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot([r["step"] for r in curve], [r["mean_return"] for r in curve], "o-",
            label="PPO (deterministic)")
    colors = {"random": "grey", "path_aware": "tab:green", "proof_aware": "tab:red"}
    for b in base:
        ax.axhline(b["mean_return"], ls="--", color=colors[b["method"]], label=b["method"])
    ax.set_xlabel("environment steps")
    ax.set_ylabel("mean return on held-out scenes (= -mean scout s)")
    ax.set_title(f"Scout-v0, {TRAIN.split(':')[0]} 160x120 m, {len(held_out_scenes)} held-out "
                 "scenes")
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "train_curve.png", dpi=120)
    plt.close(fig)


def table(out: Path, final: dict, base: list[dict], steps: int, wall: float) -> None:
    lines = [f"PPO after {steps} env steps ({wall / 60:.0f} min on one core), "
             f"{len(held_out_scenes)} held-out scenes `{TRAIN}` with seed in "
             f"0..{len(held_out_scenes) - 1}, episode seed 0, budget auto_budget "
             "(480 s); return = -scout seconds (-tau_term on a verdict, -budget otherwise).",
             "", "| method | mean return | median return | verdict rate | mean tau_term "
             "(verdicts) |", "|---|---|---|---|---|"]
    for name, r in [("PPO (learned)", final)] + [(b["method"], b) for b in base]:
        lines.append(f"| {name} | {r['mean_return']:.1f} | {r['median_return']:.1f} | "
                     f"{r['verdict_rate']:.0%} | {r['mean_tau_term_verdicts']:.1f} |")
    (out / "train_table.md").write_text("\n".join(lines) + "\n")


def per_scene(out: Path, learned, scenes: list[str]) -> None:
    """Scout seconds per held-out scene: the learned scout beside path_aware and
    proof_aware (``per_scene.md``)."""
    lines = ["| scene | PPO (learned) | path_aware | proof_aware |", "|---|---|---|---|"]
    faster = slower = 0
    for spec in scenes:
        scene = sp.load_scene(spec)
        cells = []
        for method in (learned, "path_aware", "proof_aware"):
            r = sp.scout(scene, method=method, seed=0, budget=auto_budget(scene))
            cells.append((r.sim_time_s, r.status.name))
        faster += cells[0][0] < cells[1][0]
        slower += cells[0][0] > cells[1][0]
        lines.append(f"| {spec} | " + " | ".join(f"{t:.1f} s {st}" for t, st in cells) + " |")
    lines += ["", f"PPO sooner than path_aware on {faster} of {len(scenes)} scenes, later on "
              f"{slower}."]
    (out / "per_scene.md").write_text("\n".join(lines) + "\n")


held_out_scenes: list[str] = []


def main(argv: list[str] | None = None) -> int:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=150_000)
    ap.add_argument("--eval-every", type=int, default=10_000)
    ap.add_argument("--held-out", type=int, default=20)
    ap.add_argument("--n-envs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="results/gym")
    ap.add_argument("--max-minutes", type=float, default=60.0,
                    help="stop after the first evaluation past this wall time")
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--eval-only", action="store_true",
                    help="evaluate the saved model (as LearnedPolicy(model=PATH.zip)) and "
                         "write the table; no training")
    a = ap.parse_args(argv)
    torch.set_num_threads(1)  # a shared machine: one core
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    held_out_scenes[:] = held_out(a.held_out)
    base = baselines(out, held_out_scenes)

    model_path = out / "scout_ppo.zip"
    if a.eval_only:
        curve = read_csv(out / "train_curve.csv")
        final = evaluate(LearnedPolicy(model=str(model_path)), held_out_scenes)
        print(f"saved model: {final}", flush=True)
        table(out, final, base, int(curve[-1]["step"]), curve[-1]["wall_s"])
        per_scene(out, LearnedPolicy(model=str(model_path)), held_out_scenes)
        return 0

    venv = DummyVecEnv([make_env(a.seed * 100 + k) for k in range(a.n_envs)])
    curve = read_csv(out / "train_curve.csv") if a.resume else []
    if a.resume and model_path.exists():
        model = PPO.load(str(model_path), env=venv, device="cpu")
    else:
        curve = []
        model = PPO("MultiInputPolicy", venv, n_steps=512, batch_size=128, n_epochs=5,
                    gamma=0.995, gae_lambda=0.95, learning_rate=3e-4, ent_coef=0.0,
                    seed=a.seed, device="cpu", verbose=0)
    wall0 = time.perf_counter() - (curve[-1]["wall_s"] if curve else 0.0)

    def record() -> dict:
        t0 = time.perf_counter()
        r = evaluate(LearnedPolicy(predict=model, obs_size=OBS_SIZE), held_out_scenes)
        row = {"step": float(model.num_timesteps), "wall_s": time.perf_counter() - wall0, **r}
        curve.append(row)
        write_csv(out / "train_curve.csv", curve)
        model.save(str(model_path))
        plot(out, curve, base)
        print(f"step {model.num_timesteps}: {r} (eval {time.perf_counter() - t0:.0f} s, "
              f"wall {row['wall_s'] / 60:.1f} min)", flush=True)
        return row

    if not curve:
        record()
    while model.num_timesteps < a.steps and curve[-1]["wall_s"] < a.max_minutes * 60:
        model.learn(total_timesteps=a.eval_every, reset_num_timesteps=False)
        record()
    table(out, curve[-1], base, int(curve[-1]["step"]), curve[-1]["wall_s"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
