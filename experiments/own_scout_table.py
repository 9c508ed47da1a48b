"""The README's "Your own scout" table: examples/nearest_scout.py beside path_aware.

    python experiments/own_scout_table.py --maps-dir ../shared/data/scouting-ipp-maps

Runs both methods (by name and by import path, as a user would) on each scene and seed
with grid A* and prints one Markdown row per (scene, method): verdicts, and the median
over seeds of tau_first, tau_opt, tau_term (scout seconds) and coverage at termination.
Deterministic: the same table on any machine.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

import scoutplan as sp

SCENES = ["default", "mars:3?gradient=high&obstacles=0.25", "paper:map_112"]
METHODS = ["path_aware", "nearest_scout:NearestOnPath"]


def _median(values: list[float | None]) -> str:
    vals = [v for v in values if v is not None]
    if len(vals) < len(values):
        return "—"
    return f"{statistics.median(vals):.1f}"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps-dir", default=None)
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 (default 3)")
    ap.add_argument("--scenes", nargs="*", default=SCENES)
    a = ap.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
    print("| scene | method | verdicts | tau_first (s) | tau_opt (s) | tau_term (s) | "
          "coverage |")
    print("|---|---|---|---|---|---|---|")
    for spec in a.scenes:
        try:
            scene = sp.load_scene(spec, maps_dir=a.maps_dir)
        except sp.ScoutplanError as e:
            print(f"skip {spec}: {e}", file=sys.stderr)
            continue
        for method in METHODS:
            runs = [sp.scout(scene, method=method, seed=s) for s in range(a.seeds)]
            right = sum(r.status.name in ("OPTIMAL", "INFEASIBLE")
                        and r.follower_cost == r.exact_optimal_cost for r in runs)
            print(f"| {spec} | {method} | {right}/{len(runs)} right | "
                  f"{_median([r.tau_first for r in runs])} | "
                  f"{_median([r.tau_opt for r in runs])} | "
                  f"{_median([r.tau_term for r in runs])} | "
                  f"{statistics.median(r.coverage for r in runs):.1%} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
