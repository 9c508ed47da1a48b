"""Tuning the offline planner's proof set: its greedy step on the tuning scenes.

:func:`~scoutplan.scout.proof.sufficient_set` grows the proof set in rounds, each adding
the dearer cells whose bound lies in the lowest ``step`` of the gap to the optimum; the
planner's lanes then fly over it (``scoutplan.scout.offline``). A smaller step adds
fewer cells per round (the bounds behind them rise before the next round), so the set is
smaller, at the cost of more rounds. ``run`` flies the ``offline`` method with each step
(:data:`~scoutplan.scout.offline.PROOF_STEP` is the default) on anytime's tuning scenes
(``experiments/dev/anytime_tune.py``: mars:20-29 corner to corner and with the other
placements, mars:40-59 with the other placements, closed boxes 10-19; seed 0 only, the
planner draws nothing at random) and appends one JSON line per episode to ``--out``
(episodes already there are skipped); ``summary`` prints per set and step the mean
tau_inf, its ratio to step 0.2's (the planner before stop 37), the mean share of the
map in the proof set, and the mean planning seconds.

    python experiments/dev/offline_tune.py run --out /tmp/offline_tuning.jsonl
    python experiments/dev/offline_tune.py summary /tmp/offline_tuning.jsonl
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import scoutplan as sp
from scoutplan.scout.offline import Offline

sys.path.insert(0, str(Path(__file__).resolve().parent))
from anytime_tune import scenes as anytime_scenes  # noqa: E402

STEPS = (0.2, 0.1, 0.05, 0.02)


def scenes() -> list[tuple[str, str]]:
    """(set, spec) of the tuning scenes, seed 0, without the larger maps."""
    return [(group, spec) for group, spec, seed in anytime_scenes()
            if seed == 0 and group != "large"]


def run(out: Path, steps: list[float]) -> None:
    done = set()
    if out.exists():
        for line in out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["step"], r["spec"]))
    for step in steps:
        for group, spec in scenes():
            if (step, spec) in done:
                continue
            method = Offline(proof_step=step)
            t0 = time.perf_counter()
            res = sp.scout(sp.load_scene(spec), method=method, seed=0)
            plan = method.plan
            row = {"step": step, "set": group, "spec": spec, "status": res.status.name,
                   "tau_term": res.tau_term, "coverage": res.coverage,
                   "proof_share": float(np.mean(plan.proof_set)) if plan else None,
                   "plan_s": plan.seconds if plan else None,
                   "fallback": method.n_fallback, "wall_s": time.perf_counter() - t0}
            with out.open("a") as f:
                f.write(json.dumps(row) + "\n")
            print(f"{step} {spec} {row['status']} {row['tau_term']} "
                  f"{row['proof_share']:.3f}", file=sys.stderr, flush=True)


def summary(path: Path) -> str:
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    by = {(r["step"], r["spec"]): r for r in rows}
    steps = sorted({r["step"] for r in rows}, reverse=True)
    lines = ["offline planner, proof-set step: means over the scenes every step ran; "
             "ratio = mean tau_inf / step 0.2's", ""]
    groups = dict.fromkeys(g for g, _ in scenes())
    for group in groups:
        specs = [s for g, s in scenes() if g == group and all((st, s) in by for st in steps)]
        if not specs:
            continue
        lines.append(f"set {group}: {len(specs)} scenes")
        lines.append(f"{'step':>6s} {'tau_inf':>8s} {'ratio':>6s} {'worse':>5s} "
                     f"{'proof set':>9s} {'plan s':>7s} {'fallback':>8s}")
        ref = [by[(0.2, s)]["tau_term"] for s in specs] if 0.2 in steps else None
        for st in steps:
            mine = [by[(st, s)] for s in specs]
            tau = [r["tau_term"] for r in mine]
            mean = sum(tau) / len(tau)
            ratio = mean / (sum(ref) / len(ref)) if ref else float("nan")
            worse = sum(a > b for a, b in zip(tau, ref, strict=True)) if ref else 0
            lines.append(f"{st:6g} {mean:8.1f} {ratio:6.3f} {worse:5d} "
                         f"{np.mean([r['proof_share'] for r in mine]):9.3f} "
                         f"{np.mean([r['plan_s'] for r in mine]):7.1f} "
                         f"{sum(r['fallback'] > 0 for r in mine):8d}")
        lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--out", type=Path, required=True)
    r.add_argument("--steps", type=float, nargs="*", default=list(STEPS))
    s = sub.add_parser("summary")
    s.add_argument("path", type=Path)
    args = ap.parse_args(argv)
    if args.cmd == "run":
        run(args.out, args.steps)
    else:
        print(summary(args.path))
    return 0


if __name__ == "__main__":
    sys.exit(main())
