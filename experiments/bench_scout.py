"""Scout speed: simulated scout seconds per wall second, and where the wall time goes.

Runs path-aware episodes with the grid A* follower on the authors' maps and prints, per
run, the sim/wall ratio and the split of wall time between follower planning (including
the lower-bound fields it is hinted), gain updates, tree growth, sensing and the rest
(the loop, history, the full-map reference plan), and the CPU time of all the process's
threads (grid A* computes its hints' fields in a worker thread, beside the frames' work:
sim/wall can exceed sim/cpu). Issue 4 asks for >= 20x on map_112.

    python experiments/bench_scout.py --maps-dir ../shared/data/scouting-ipp-maps \
        --out results/bench/bench_scout.txt
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import scoutplan as sp

HERE = Path(__file__).resolve().parent
DEFAULT_MAPS = HERE.parent.parent / "shared" / "data" / "scouting-ipp-maps"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps-dir", default=os.environ.get("SCOUTPLAN_MAPS", DEFAULT_MAPS))
    ap.add_argument("--maps", nargs="+", default=["map_112", "map_102", "map_122", "map_115",
                                                   "map_116"])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--method", nargs="+", default=["path_aware"],
                    help="one or more methods, run interleaved (same load for each)")
    ap.add_argument("--out", help="also write the printed table to this file")
    a = ap.parse_args(argv)

    lines: list[str] = []

    def say(s: str = "") -> None:
        print(s, flush=True)
        lines.append(s)

    say(f"# scout speed, {' vs '.join(a.method)} + grid_astar, "
        f"{platform.processor() or platform.machine()}, "
        f"{os.cpu_count()} cores, python {platform.python_version()}")
    say(f"# command: python experiments/bench_scout.py {' '.join(argv or sys.argv[1:])}")
    # Compile the kernels before timing anything.
    warm = sp.load_scene("mars:0?size=120x90")
    for m in a.method:
        sp.scout(warm, method=m, seed=0)
    say("# fields% = the proof-aware bound fields (part of gains%)")
    hdr = (f"{'scene':8} {'method':12} {'seed':>4} {'status':10} {'sim_s':>7} "
           f"{'wall_s':>7} {'ratio':>6} {'cpu_s':>6} {'sim/cpu':>7} "
           f"{'follow%':>7} {'gains%':>6} {'tree%':>6} {'sense%':>6} {'other%':>6} "
           f"{'fields%':>7} {'plans':>6} {'ms/plan':>7}")
    say(hdr)
    ratios: dict[tuple[str, str], list[float]] = {}
    for name in a.maps:
        scene = sp.load_scene(f"paper:{name}", maps_dir=a.maps_dir)
        for seed, method in ((s, m) for s in range(a.seeds) for m in a.method):
            t0, c0 = time.perf_counter(), time.process_time()
            r = sp.scout(scene, method=method, follower="grid_astar", seed=seed)
            wall = time.perf_counter() - t0
            cpu = time.process_time() - c0  # every thread's: the hint fields' worker too
            tm = r.timings
            parts = {k: tm[k] for k in ("follower_s", "gains_s", "tree_s", "sensing_s")}
            other = wall - sum(parts.values())
            plans = int(tm["optimistic_plans"] + tm["feasible_plans"])
            ratio = r.sim_time_s / wall
            ratios.setdefault((name, method), []).append(ratio)
            pct = [100 * v / wall for v in parts.values()]
            fields = 100 * tm.get("fields_s", 0.0) / wall
            say(f"{name:8} {method:12} {seed:4d} {r.status.name:10} {r.sim_time_s:7.1f} "
                f"{wall:7.2f} {ratio:6.1f} {cpu:6.2f} {r.sim_time_s / cpu:7.1f} "
                f"{pct[0]:7.1f} {pct[1]:6.1f} {pct[2]:6.1f} "
                f"{pct[3]:6.1f} {100 * other / wall:6.1f} {fields:7.1f} {plans:6d} "
                f"{1000 * tm['follower_s'] / plans:7.2f}")
    say()
    for (name, method), rs in ratios.items():
        say(f"{name} {method}: sim/wall = {np.mean(rs):.1f} x (min {np.min(rs):.1f}, "
            f"max {np.max(rs):.1f})")
    if len(a.method) > 1:
        base = a.method[0]
        for (name, method), rs in ratios.items():
            if method != base:
                say(f"{name}: {method} / {base} speed = "
                    f"{np.mean(rs) / np.mean(ratios[(name, base)]):.2f}")
    if a.out:
        Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        Path(a.out).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
