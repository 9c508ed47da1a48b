"""The proof lower bound's wall time and value, and (``--tightness``) how it compares
with the tau_inf of the methods.

    python experiments/bench_bound.py                   # timing: mars:20-29, 640x480, 1280x960
    python experiments/bench_bound.py --tightness       # + episodes of path_aware,
        # proof_aware, oracle on mars:20-29 (640x480, seed 0): bound / tau_inf per run;
        # --out results/proof/bound_tightness.txt keeps the table

Uses the tuning scenes mars:20-29 and two tuning boxes (infeasible: the bound of the
blocking walks) only (mars:300-399, the boxes of seeds 300-304 and the authors' maps are
held out).
The first call pays the JIT compilation of the floods; it is timed apart.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import scoutplan as sp
from scoutplan.runs.results_io import write_text_atomic
from scoutplan.scout.limit import limit_parts

SCENES = [f"mars:{k}" for k in range(20, 30)]
BOXES = ["box:closed?seed=10", "box:closed?seed=11&around=goal"]  # 640 x 480 only
SIZES = ["640x480", "1280x960"]
METHODS = ["path_aware", "proof_aware", "oracle"]


def _spec(scene: str, size: str) -> str:
    return scene if size == "640x480" else f"{scene}?size={size}"


def timing(scenes: list[str], sizes: list[str]) -> list[str]:
    """One line per scene and size: the bound, its parts and its wall time."""
    t0 = time.perf_counter()
    limit_parts(sp.load_scene(scenes[0]))
    lines = [f"first call (JIT warm-up included): {time.perf_counter() - t0:.2f} s"]
    for size in sizes:
        walls = []
        for scene in scenes + (BOXES if size == "640x480" else []):
            s = sp.load_scene(_spec(scene, size))
            t0 = time.perf_counter()
            p = limit_parts(s)
            walls.append(time.perf_counter() - t0)
            lines.append(f"{_spec(scene, size):31s} bound {p['bound']:7.1f} s  reach "
                         f"{p['reach']:6.1f}  tour {p['tour']:6.1f}  sweep {p['sweep']:6.1f}"
                         f"  stops {p['stops']:6.1f}"
                         f"  must-see {p['must_see']:6d}  wall {walls[-1]:.2f} s")
        lines.append(f"{size}: wall mean {statistics.mean(walls):.2f} s, max {max(walls):.2f} s")
    return lines


def tightness(scenes: list[str], seed: int) -> list[str]:
    """bound / tau_inf per scene and method (640x480), and the means."""
    lines = [f"{'scene':31s}  bound  " + "  ".join(f"{m:>22s}" for m in METHODS),
             " " * 40 + "  ".join(f"{'tau_inf   ratio':>22s}" for _ in METHODS)]
    ratios: dict[str, list[float]] = {m: [] for m in METHODS}
    for scene in scenes:
        s = sp.load_scene(scene)
        bound = sp.proof_lower_bound(s)
        cells = []
        for m in METHODS:
            r = sp.scout(s, m, seed=seed)
            if r.tau_term is None:
                cells.append(f"{'no verdict':>22s}")
                continue
            if bound > r.tau_term * (1 + 1e-9):
                raise AssertionError(f"bound {bound} above tau_inf {r.tau_term} ({scene}, {m})")
            ratios[m].append(bound / r.tau_term)
            cells.append(f"{r.tau_term:14.1f}  {bound / r.tau_term:6.3f}")
        lines.append(f"{scene:31s} {bound:6.1f}  " + "  ".join(cells))
    lines.append("mean ratio bound / tau_inf: " + ", ".join(
        f"{m} {statistics.mean(v):.3f}" for m, v in ratios.items() if v))
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tightness", action="store_true")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", help="also write the tightness table here")
    args = ap.parse_args(argv)
    for line in timing(SCENES, SIZES):
        print(line, flush=True)
    if args.tightness:
        lines = tightness(SCENES, args.seed) + [""] + tightness(BOXES, args.seed)
        print("\n".join(lines))
        if args.out:
            write_text_atomic(args.out, "\n".join(
                ["# python experiments/bench_bound.py --tightness --out " + args.out,
                 f"# seed {args.seed}, grid A*, default scout options", *lines]) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
