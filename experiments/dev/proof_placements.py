"""proof_aware away from the study's corner-to-corner problems: the same terrain with
the start and the goal placed elsewhere.

Every scene of the proof study (``experiments/configs/proof.yaml``) puts the start near
one corner and the goal near the opposite one. Here the terrain of ``mars:3``, ``mars:8``
and ``mars:11`` (the last in no study) gets three other placements: ``along`` (from the
middle of the left edge to the middle of the right one, along the map's longer side),
``across`` (bottom middle to top middle) and ``near`` (two points 150 m apart inside the
map), each moved to the nearest free cell. No default was tuned on them. ``run`` appends
one JSON line per episode to ``--out`` (resumes: episodes in the file are skipped);
``summary`` prints, per case, path_aware's mean over its seeds against proof_aware and
the lawnmower (which draw no random numbers on these maps: their seeds repeat one
episode), and the pooled tau_inf ratio.

    python experiments/dev/proof_placements.py run --out results/proof/placements.jsonl
    python experiments/dev/proof_placements.py summary results/proof/placements.jsonl
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

import scoutplan as sp

TERRAINS = ["mars:3", "mars:8", "mars:11"]
PLACEMENTS = {"along": ((4.0, 120.0), (316.0, 120.0)),
              "across": ((160.0, 4.0), (160.0, 236.0)),
              "near": ((60.0, 60.0), (200.0, 120.0))}
RUNS = [("path_aware", [0, 1, 2]), ("proof_aware", [0, 1]), ("lawnmower", [0])]


def free_near(grid: sp.GridMap, x: float, y: float) -> tuple[float, float]:
    """The centre of the free cell nearest (x, y) (by rings of cells)."""
    i, j = grid.cell_of(x, y)
    h, w = grid.shape
    for r in range(max(h, w)):
        ring = [(i + di, j + dj) for di in range(-r, r + 1) for dj in range(-r, r + 1)
                if max(abs(di), abs(dj)) == r]
        for a, b in ring:
            if 0 <= a < h and 0 <= b < w and np.isfinite(grid.cost[a, b]):
                return grid.cell_center(a, b)
    raise sp.PlanningError(f"no free cell on the map near ({x}, {y})")


def scenes() -> list[sp.Scene]:
    out = []
    for name in TERRAINS:
        grid = sp.load_scene(name).grid
        for label, (s, g) in PLACEMENTS.items():
            out.append(sp.Scene(f"{name}/{label}", grid, free_near(grid, *s),
                                free_near(grid, *g)))
    return out


def read(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()
            if line.strip()]


def run(out: Path) -> None:
    done = {(r["scene"], r["method"], r["seed"]) for r in read(out)}
    with out.open("a", encoding="utf-8") as f:
        for scene in scenes():
            for method, seeds in RUNS:
                for seed in seeds:
                    if (scene.name, method, seed) in done:
                        continue
                    r = sp.scout(scene, method=method, seed=seed, budget=1500)
                    f.write(json.dumps({
                        "scene": scene.name, "method": method, "seed": seed,
                        "status": r.status.name, "tau_first": r.tau_first,
                        "tau_opt": r.tau_opt, "tau_term": r.tau_term,
                        "coverage": round(r.coverage, 3)}) + "\n")
                    f.flush()
                    print(f"{scene.name} {method} seed {seed}: {r.status.name} "
                          f"tau_inf {r.tau_term}", file=sys.stderr, flush=True)


def summary(path: Path) -> list[str]:
    by: dict[str, dict[str, list[dict]]] = {}
    for r in read(path):
        by.setdefault(r["scene"], {}).setdefault(r["method"], []).append(r)
    methods = [m for m, _ in RUNS]
    out = [f"# python experiments/dev/proof_placements.py summary {path}",
           "# mean over seeds: tau_1 / tau* / tau_inf [s], coverage; ratio = proof_aware's "
           "tau_inf / path_aware's",
           f"{'case':16} " + " ".join(f"{m:>30}" for m in methods) + f" {'ratio':>6}"]
    tot = {m: 0.0 for m in methods}
    for case, v in by.items():
        if not all(m in v for m in methods):
            continue
        mean = {m: {k: float(np.mean([r[k] for r in v[m]]))
                    for k in ("tau_first", "tau_opt", "tau_term", "coverage")}
                for m in methods}
        for m in methods:
            tot[m] += mean[m]["tau_term"]
        out.append(f"{case:16} " + " ".join(
            f"{mean[m]['tau_first']:6.1f}/{mean[m]['tau_opt']:6.1f}/{mean[m]['tau_term']:6.1f}"
            f" {100 * mean[m]['coverage']:3.0f}%" for m in methods)
            + f" {mean['proof_aware']['tau_term'] / mean['path_aware']['tau_term']:5.3f}x")
    if tot["path_aware"] > 0:
        out.append(f"pooled tau_inf / path_aware's: proof_aware "
                   f"{tot['proof_aware'] / tot['path_aware']:.3f}x, lawnmower "
                   f"{tot['lawnmower'] / tot['path_aware']:.3f}x")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    sub.add_parser("run").add_argument("--out", type=Path, required=True)
    sub.add_parser("summary").add_argument("file", type=Path)
    a = ap.parse_args(argv)
    if a.cmd == "run":
        run(a.out)
    else:
        if not a.file.is_file():
            print(f"error: no such file: {a.file}", file=sys.stderr)
            return 2
        print("\n".join(summary(a.file)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
