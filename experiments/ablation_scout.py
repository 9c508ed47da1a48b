"""Scout design choices, one at a time: flight times and coverage per configuration.

Runs path-aware episodes with grid A* on the open box (map_115) and map_112 under the
configurations below and prints, per map and configuration, the mean (and range) of
tau_first, tau_opt, tau_term, coverage (of the scene) and free-space coverage (of the
follower-traversable cells, the paper's measure for the box scenes), and how many runs
ended with the right verdict. The first row is the paper's planner as written (Schmid
et al.'s tree, eq. 7), the last one our default.

    python experiments/ablation_scout.py --maps-dir ../shared/data/scouting-ipp-maps \
        --out results/ablation/ablation_scout.txt
"""

from __future__ import annotations

import argparse
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

import scoutplan as sp

HERE = Path(__file__).resolve().parent
DEFAULT_MAPS = HERE.parent.parent / "shared" / "data" / "scouting-ipp-maps"

# name -> (method, scout options)
CONFIGS: dict[str, tuple[str, dict[str, Any]]] = {
    "tree, eq. 7 (paper)": ("path_aware_eq7", {"route": "tree", "reveal_penalty": 0.0}),
    "direct, eq. 7": ("path_aware_eq7", {"route": "direct", "reveal_penalty": 0.0}),
    "direct + reveal 2, eq. 7": ("path_aware_eq7", {"route": "direct", "reveal_penalty": 2.0}),
    "direct, horizon 40 m": ("path_aware", {"route": "direct", "reveal_penalty": 0.0}),
    "direct + reveal 1, horizon 40 m": ("path_aware", {"reveal_penalty": 1.0}),
    "observed samples, default": ("path_aware", {"sample_space": "observed"}),
    "direct + reveal 2, horizon 40 m (default)": ("path_aware", {}),
}
EXPECTED = {"map_115": "optimal", "map_112": "optimal"}


def _run(task: tuple[str, str, str, str, dict[str, Any], int]) -> dict[str, Any]:
    maps_dir, scene_name, config, method, options, seed = task
    scene = sp.load_scene(f"paper:{scene_name}", maps_dir=maps_dir)
    r = sp.scout(scene, method=method, seed=seed, **options)
    return {"scene": scene_name, "config": config, "seed": seed, "status": r.status.value,
            "tau_first": r.tau_first, "tau_opt": r.tau_opt, "tau_term": r.tau_term,
            "coverage": r.coverage, "free_coverage": r.free_coverage}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps-dir", default=os.environ.get("SCOUTPLAN_MAPS", DEFAULT_MAPS))
    ap.add_argument("--seeds-115", type=int, default=10, help="seeds 0..N-1 on map_115")
    ap.add_argument("--seeds-112", type=int, default=5, help="seeds 0..N-1 on map_112")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", help="also write the printed table to this file")
    a = ap.parse_args(argv)
    if not Path(a.maps_dir, "map_115.png").is_file():
        print(f"error: no authors' maps in {a.maps_dir} (give --maps-dir)", file=sys.stderr)
        return 2

    tasks = [(str(a.maps_dir), scene, name, method, opts, seed)
             for scene, n in (("map_115", a.seeds_115), ("map_112", a.seeds_112))
             for name, (method, opts) in CONFIGS.items() for seed in range(n)]
    with ProcessPoolExecutor(max_workers=a.jobs) as pool:
        rows = list(pool.map(_run, tasks))

    lines = [f"# scout ablation, path-aware family + grid_astar, seeds 0-{a.seeds_115 - 1} "
             f"on map_115, 0-{a.seeds_112 - 1} on map_112",
             f"# command: python experiments/ablation_scout.py {' '.join(argv or sys.argv[1:])}",
             f"{'scene':8} {'configuration':42} {'right':>5} {'tau_1':>6} {'tau_*':>6} "
             f"{'tau_inf':>7} {'coverage (min-max)':>20} {'free':>6}"]
    for scene in ("map_115", "map_112"):
        for name in CONFIGS:
            rs = [r for r in rows if r["scene"] == scene and r["config"] == name]
            right = sum(r["status"] == EXPECTED[scene] for r in rs)

            def mean(key: str, rs: list[dict[str, Any]] = rs) -> float:
                return float(np.mean([np.nan if r[key] is None else r[key] for r in rs]))

            cov = [r["coverage"] for r in rs]
            lines.append(
                f"{scene:8} {name:42} {right:>2}/{len(rs):<2} {mean('tau_first'):6.1f} "
                f"{mean('tau_opt'):6.1f} {mean('tau_term'):7.1f} "
                f"{np.mean(cov):8.3f} ({min(cov):.3f}-{max(cov):.3f}) {mean('free_coverage'):6.3f}"
            )
    print("\n".join(lines))
    if a.out:
        Path(a.out).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
