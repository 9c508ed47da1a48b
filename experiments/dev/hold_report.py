"""replan="hold" (the default) against replan="frame" (the old default), from a sweep.

Reads ``results/sweeps/hold`` (``scoutplan sweep experiments/configs/hold.yaml``): method
instances ``M`` and ``M_frame`` per gain ``M``. Writes ``summary.md`` beside the runs:
per gain, how many (scene, seed) episodes are the same under both (equal status, times,
coverages and feasible cost), the mean times of both, and the follower's
re-plans and time as ratios (the re-plan counts are deterministic; the times are wall
seconds on a shared machine); then every episode that differs.

    python experiments/dev/hold_report.py results/sweeps/hold
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from scoutplan.errors import ResultFileError
from scoutplan.runs.results_io import load_runs, write_text_atomic

# The fields that tell two episodes apart without per-run arrays (the thinned history is
# no use: it keeps an entry where the lower bound changed, and "hold" records fewer).
SAME = ("status", "tau_first", "tau_opt", "tau_opt_1pct", "tau_opt_5pct", "tau_term",
        "sim_time_s", "coverage", "free_coverage", "reachable_coverage", "follower_cost")
TIMES = [("tau_first", "τ1 [s]"), ("tau_opt", "τ* [s]"), ("tau_term", "τ∞ [s]"),
         ("coverage", "coverage")]


def pairs(runs: list[dict], method: str) -> dict[tuple[str, int], dict[str, dict]]:
    """(scene, seed) -> {"hold": run, "frame": run} for one gain."""
    by: dict[tuple[str, int], dict[str, dict]] = {}
    for r in runs:
        kind = {method: "hold", method + "_frame": "frame"}.get(r["method"])
        if kind is not None and r["status"] != "FAILED":
            by.setdefault((r["scene"], int(r["seed"])), {})[kind] = r
    return {k: v for k, v in sorted(by.items()) if len(v) == 2}


def same(a: dict, b: dict) -> bool:
    return all(a.get(k) == b.get(k) for k in SAME)


def _mean(ps: list[dict[str, dict]], kind: str, key: str) -> float:
    vals = [p[kind][key] for p in ps if p[kind][key] is not None]
    return float(np.mean(vals)) if vals else float("nan")


def block(method: str, ps: dict[tuple[str, int], dict[str, dict]]) -> list[str]:
    runs = list(ps.values())
    n_same = sum(same(p["hold"], p["frame"]) for p in runs)
    out = [f"## {method}", "",
           f"{len(ps)} (scene, seed) pairs; **{n_same} the same episode** under both.", "",
           "| | frame | hold | hold / frame |", "|---|---|---|---|"]
    for key, name in TIMES:
        a, b = _mean(runs, "frame", key), _mean(runs, "hold", key)
        fmt = "{:.3f}" if key == "coverage" else "{:.1f}"
        out.append(f"| {name} | {fmt.format(a)} | {fmt.format(b)} | {b / a:.3f}× |")
    for key, name in (("optimistic_plans", "optimistic re-plans"),
                      ("follower_s", "follower time [s]")):
        a = sum(p["frame"]["timings"][key] for p in runs)
        b = sum(p["hold"]["timings"][key] for p in runs)
        out.append(f"| {name}, total | {a:.0f} | {b:.0f} | {b / a:.3f}× |")
    out += ["", "Episodes that differ (frame → hold):", ""]
    diff = [(k, p) for k, p in ps.items() if not same(p["hold"], p["frame"])]
    for (scene, seed), p in diff:
        f, h = p["frame"], p["hold"]
        out.append(f"- {scene} seed {seed}: τ* {f['tau_opt']} → {h['tau_opt']} s, "
                   f"τ∞ {f['tau_term']} → {h['tau_term']} s, coverage "
                   f"{f['coverage']:.3f} → {h['coverage']:.3f}, {f['status']} → {h['status']}")
    if not diff:
        out.append("- none")
    return out + [""]


def report(folder: Path, argv: list[str]) -> list[str]:
    runs = load_runs(folder)
    lines = ["# replan=\"hold\" (the default) against replan=\"frame\" (the old default)", "",
             f"`python experiments/dev/hold_report.py {' '.join(argv)}`; grid A* follower, "
             "simulated scout seconds, means over the pairs both ran.", ""]
    methods = sorted({r["method"] for r in runs if not r["method"].endswith("_frame")})
    for m in methods:
        ps = pairs(runs, m)
        if ps:
            lines += block(m, ps)
    return lines


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", default="results/sweeps/hold")
    a = ap.parse_args(argv)
    folder = Path(a.folder)
    try:
        lines = report(folder, argv)
    except ResultFileError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if len(lines) <= 4:
        print(f"error: {folder} holds no hold/frame pairs", file=sys.stderr)
        return 2
    write_text_atomic(folder / "summary.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
