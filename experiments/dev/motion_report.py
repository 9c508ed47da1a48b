"""The lawnmower against path-aware scouting under three motion models, from a sweep.

Reads ``results/sweeps/lawnmower_motion`` (``scoutplan sweep
experiments/configs/lawnmower_motion.yaml``): method instances ``path_aware[_SUFFIX]`` and
``lawnmower[_SUFFIX]``, one suffix per motion model. Writes ``summary.md`` beside the runs:
per motion model, the mean tau_1, tau*, tau_inf and coverage of both over the (scene,
seed) pairs both finished, and the lawnmower's as multiples of path-aware's; then the
same per scene.

    python experiments/dev/motion_report.py results/sweeps/lawnmower_motion
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from scoutplan.errors import ResultFileError
from scoutplan.runs.results_io import load_runs, write_text_atomic

KEYS = [("tau_first", "τ1 [s]"), ("tau_opt", "τ* [s]"), ("tau_term", "τ∞ [s]"),
        ("coverage", "coverage")]
MODELS = {"": "our default (v_max 10 m/s, a_max 3 m/s², 40 m footprint)",
          "_a100": "near-free stops (a_max 100 m/s²)",
          "_authors": "the authors' code scale (v_max 8 m/s, a_max 100 m/s², altitude 16 m: "
                      "32 m footprint)"}


def pairs(runs: list[dict], suffix: str) -> dict[tuple[str, int], dict[str, dict]]:
    """(scene, seed) -> {"path_aware": run, "lawnmower": run} for the motion model."""
    by: dict[tuple[str, int], dict[str, dict]] = {}
    for r in runs:
        for m in ("path_aware", "lawnmower"):
            if r["method"] == m + suffix and r["status"] == "OPTIMAL":
                by.setdefault((r["scene"], int(r["seed"])), {})[m] = r
    return {k: v for k, v in by.items() if len(v) == 2}


def block(ps: dict[tuple[str, int], dict[str, dict]]) -> list[str]:
    out = ["| | path_aware | lawnmower | lawnmower / path_aware |", "|---|---|---|---|"]
    for key, name in KEYS:
        a = np.mean([p["path_aware"][key] for p in ps.values()])
        b = np.mean([p["lawnmower"][key] for p in ps.values()])
        fmt = "{:.2f}" if key == "coverage" else "{:.0f}"
        out.append(f"| {name} | {fmt.format(a)} | {fmt.format(b)} | {b / a:.2f}× |")
    return out


def report(folder: Path, argv: list[str]) -> list[str]:
    runs = load_runs(folder)
    lines = ["# The lawnmower against path-aware scouting, three motion models", "",
             f"`python experiments/dev/motion_report.py {' '.join(argv)}`; simulated scout "
             "seconds, means over the (scene, seed) pairs both methods finished OPTIMAL; "
             "grid A* follower. The lawnmower draws no random numbers (its seeds repeat "
             "one episode).", ""]
    for suffix, title in MODELS.items():
        ps = pairs(runs, suffix)
        if not ps:
            continue
        scenes = sorted({s for s, _ in ps})
        lines += [f"## {title}", "", f"{len(ps)} pairs on {len(scenes)} scenes.", ""]
        lines += block(ps) + [""]
        lines += ["| scene | path_aware τ∞ | lawnmower τ∞ | ratio |", "|---|---|---|---|"]
        for s in scenes:
            sp_ = {k: v for k, v in ps.items() if k[0] == s}
            a = np.mean([p["path_aware"]["tau_term"] for p in sp_.values()])
            b = np.mean([p["lawnmower"]["tau_term"] for p in sp_.values()])
            lines.append(f"| {s} | {a:.0f} | {b:.0f} | {b / a:.2f}× |")
        lines.append("")
    return lines


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", default="results/sweeps/lawnmower_motion")
    a = ap.parse_args(argv)
    folder = Path(a.folder)
    try:
        lines = report(folder, argv)
    except ResultFileError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if len(lines) <= 5:
        print(f"error: {folder} holds no finished path_aware/lawnmower pairs", file=sys.stderr)
        return 2
    write_text_atomic(folder / "summary.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
