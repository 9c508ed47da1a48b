"""Issue 29's study: every method's tau_1 / tau* / tau_inf per scene class, the bars of
the anytime scout against path_aware, and the limit (the lower bound on any scout's
tau_inf, and the offline clairvoyant planner).

Reads the sweeps below a study folder (each subfolder holding a ``config.json``: the
``experiments/configs/anytime*.yaml`` sweeps) and writes beside them:

* ``report.md``: per class and method the runs, verdicts checked against the exact
  optimum (``exact_optimal_cost``: Dijkstra on the true map), mean tau_1, tau*, tau_inf;
  each method's three ratios to path_aware (ratios of the means over the (scene, seed)
  pairs both finished); tau_inf as a multiple of the lower bound
  (:func:`scoutplan.proof_lower_bound`, per scene) and of the offline planner; the
  bracket (offline / bound) and whether the bound held on every run;
* ``bounds.json``: the bound per scene (computed once, then read: it takes seconds a
  scene);
* ``tau1_tauinf.png``: tau_1 against tau_inf, a panel per feasible class, each run a
  dot and each method's mean a large marker: the trade-off at a glance.

    python experiments/anytime_report.py results/sweeps/anytime
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

import scoutplan as sp
from scoutplan.runs.results_io import atomic_output, load_runs, write_text_atomic

HERE = Path(__file__).resolve().parent
# Report order; a method the sweeps lack is left out.
METHODS = ["anytime", "path_aware", "proof_aware", "oracle", "offline", "lawnmower"]
CLASSES = ["640x480, corners", "640x480, other placements", "1280x960", "2560x1920",
           "authors' maps", "closed boxes (infeasible)"]
REFERENCE = "path_aware"
NEW = "anytime"
BARS = {"tau_first": 1.1, "tau_opt": 0.8, "tau_term": 0.65}  # the issue's, new / reference
TAUS = ("tau_first", "tau_opt", "tau_term")
# Layouts added to the study after the anytime scout's design was chosen, never flown
# before (stops 36 and 37): the bars are also given for each addition alone and for the
# earlier layouts (in none of them) alone.
ADDED = {"stop 36": range(317, 333), "stop 37": range(333, 343)}
MARKERS = {"anytime": "*", "path_aware": "o", "proof_aware": "s", "oracle": "^",
           "offline": "D", "lawnmower": "v"}


def scene_class(spec: str) -> str:
    """The study's class of a scene spec."""
    if spec.startswith("paper:"):
        return "authors' maps"
    if spec.startswith("box:"):
        return "closed boxes (infeasible)"
    if "size=2560x1920" in spec:
        return "2560x1920"
    if "size=1280x960" in spec:
        return "1280x960"
    if "placement=" in spec and "placement=corners" not in spec:
        return "640x480, other placements"
    return "640x480, corners"


def verdict_right(run: dict[str, Any]) -> bool:
    """OPTIMAL at the exact optimum (relative 1e-9), or INFEASIBLE where none exists."""
    exact = run.get("exact_optimal_cost")
    if exact is None:
        return False
    exact = float(exact)  # JSON keeps inf as the string "inf"
    if run["status"] == "INFEASIBLE":
        return math.isinf(exact)
    if run["status"] == "OPTIMAL":
        cost = run.get("follower_cost")
        return cost is not None and math.isclose(cost, exact, rel_tol=1e-9)
    return False


def load_study(root: Path) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """Every complete run of the sweeps below ``root``, and each scene's maps folder."""
    runs: list[dict[str, Any]] = []
    maps_dirs: dict[str, Any] = {}
    for cfg in sorted(root.glob("*/config.json")):
        folder = cfg.parent
        config = json.loads(cfg.read_text())
        for r in load_runs(folder):
            r["class"] = scene_class(r["scene"])
            r["sweep"] = folder.name
            runs.append(r)
            maps_dirs[r["scene"]] = config.get("maps_dir")
    return runs, maps_dirs


def scene_bounds(runs: list[dict[str, Any]], maps_dirs: dict[str, Any], path: Path
                 ) -> dict[str, float]:
    """``proof_lower_bound`` per scene (scout options of the sweeps: the defaults), read
    from ``path`` where known, computed and saved otherwise."""
    known = json.loads(path.read_text()) if path.exists() else {}
    bounds = dict(known.get("seconds", {}))
    walls = dict(known.get("wall_s", {}))
    for spec in sorted({r["scene"] for r in runs} - set(bounds)):
        md = maps_dirs.get(spec)
        scene = sp.load_scene(spec, maps_dir=(HERE.parent / md) if md else None)
        t0 = time.perf_counter()
        bounds[spec] = float(sp.proof_lower_bound(scene))
        walls[spec] = round(time.perf_counter() - t0, 2)
        print(f"bound {spec}: {bounds[spec]:.1f} s ({walls[spec]} s)", file=sys.stderr)
    write_text_atomic(path, json.dumps({"seconds": bounds, "wall_s": walls}, indent=1,
                                       sort_keys=True) + "\n")
    return bounds


def _mean(xs: list[float]) -> float:
    return float(np.mean(xs)) if xs else math.nan


def _fmt(x: float, digits: int = 0) -> str:
    return "–" if x is None or not math.isfinite(x) else f"{x:.{digits}f}"


def report(runs: list[dict[str, Any]], bounds: dict[str, float] | None) -> str:
    """The study's Markdown report."""
    by = defaultdict(list)
    for r in runs:
        by[r["class"], r["method"]].append(r)
    methods = [m for m in METHODS if any(r["method"] == m for r in runs)]
    methods += sorted({r["method"] for r in runs} - set(methods))
    lines = ["# The anytime study (issue 29)", "",
             "Held-out scenes only (the anytime scout was tuned on mars:20-29, proof_aware "
             "on mars:21-26). Grid A* follower, our scout defaults. Times are simulated "
             "scout seconds, means over the runs. `python experiments/anytime_report.py "
             "results/sweeps/anytime` wrote this file.", ""]
    bad = [r["run_key"] for r in runs if not verdict_right(r)]
    lines += [f"Verdicts checked against the exact optimum: {len(runs) - len(bad)} of "
              f"{len(runs)} right" + (f"; WRONG or no verdict: {', '.join(bad)}" if bad else "")
              + ".", ""]
    if bounds is not None:
        under = [r["run_key"] for r in runs
                 if r["tau_term"] is not None and r["tau_term"] < bounds[r["scene"]] - 1e-9]
        lines += [f"The lower bound held on {len(runs) - len(under)} of {len(runs)} runs "
                  "(tau_inf >= bound)" + (f"; BROKEN on {', '.join(under)}" if under else "")
                  + ".", ""]
    lines += ["## The bars: the anytime scout against path_aware", "",
              "Ratios of the means over the (scene, seed) pairs both finished; the issue's "
              "bars: tau_1 <= 1.1x, tau* <= 0.8x, tau_inf <= 0.65x (on the infeasible boxes: "
              "tau_inf no worse, <= 1x).", "",
              "| class | runs | tau_1 | tau* | tau_inf | met |", "|---|---|---|---|---|---|"]
    for cls in CLASSES:
        row = _bars_row(by, cls)
        if row:
            lines.append(row)
    first = next(iter(ADDED))
    parts = [(f"the layouts added at {name} (mars:{numbers[0]}-{numbers[-1]}) alone",
              (lambda n, numbers=numbers: n in numbers)) for name, numbers in ADDED.items()]
    parts.append((f"the earlier ones (before {first}) alone",
                  lambda n: not any(n in numbers for numbers in ADDED.values())))
    for label, keep in parts:
        part = defaultdict(list)
        for r in runs:
            n = _layout(r["scene"])
            if n is not None and keep(n):
                part[r["class"], r["method"]].append(r)
        rows = [row for cls in CLASSES if (row := _bars_row(part, cls))]
        if rows:
            lines += ["", f"The same, {label}:", "",
                      "| class | runs | tau_1 | tau* | tau_inf | met |",
                      "|---|---|---|---|---|---|", *rows]
    lines += ["", "## Every method per class", "",
              "tau_inf as a multiple of the lower bound (mean over runs of tau_inf / bound) "
              "and of the offline planner (ratio of the means); ratios to path_aware as "
              "above.", "",
              "| class | method | runs | right | tau_1 | tau* | tau_inf | "
              "/ path_aware (tau_1, tau*, tau_inf) | x bound | x offline |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    brackets = []
    for cls in CLASSES:
        offline = by.get((cls, "offline"), [])
        off_mean = _mean([r["tau_term"] for r in offline if r["tau_term"] is not None])
        for m in methods:
            rs = by.get((cls, m), [])
            if not rs:
                continue
            means = [_mean([r[k] for r in rs if r[k] is not None]) for k in TAUS]
            rel = _ratios(by, cls, m)
            xb = math.nan
            if bounds is not None:
                xb = _mean([r["tau_term"] / bounds[r["scene"]] for r in rs
                            if r["tau_term"] is not None and bounds[r["scene"]] > 0])
            xo = means[2] / off_mean if math.isfinite(off_mean) and off_mean > 0 else math.nan
            lines.append(
                f"| {cls} | {m} | {len(rs)} | {sum(map(verdict_right, rs))} | "
                + " | ".join(_fmt(x) for x in means)
                + " | " + ", ".join(_fmt(x, 2) for x in rel)
                + f" | {_fmt(xb, 2)} | {_fmt(xo, 2)} |")
        if bounds is not None and offline:
            scenes = sorted({r["scene"] for r in offline})
            b = _mean([bounds[s] for s in scenes])
            best = min((_mean([r["tau_term"] for r in by[cls, m] if r["tau_term"] is not None]),
                        m) for m in methods if m != "offline" and by.get((cls, m)))
            bracket = off_mean / b if b > 0 else math.inf
            brackets.append(f"| {cls} | {_fmt(b)} | {_fmt(off_mean)} | {_fmt(bracket, 2)} "
                            f"| {best[1]} | {_fmt(best[0] / off_mean, 2)} |")
    if brackets:
        lines += ["", "## The limit: lower bound and offline planner", "",
                  "The bracket is the offline planner's mean tau_inf over the mean bound of "
                  "the class's scenes (goal <= 2x); the best online method's mean tau_inf "
                  "over the offline planner's (goal <= 1.5x).", "",
                  "| class | bound (s) | offline tau_inf (s) | bracket | best method | "
                  "best / offline |", "|---|---|---|---|---|---|", *brackets]
    return "\n".join(lines) + "\n"


def _paired(by: dict, cls: str, m: str, ref: str, key: str) -> tuple[list, list]:
    """Values of ``key`` of ``m`` and ``ref`` over the (scene, seed) pairs both have."""
    a = {(r["scene"], r["seed"]): r[key] for r in by.get((cls, m), []) if r[key] is not None}
    b = {(r["scene"], r["seed"]): r[key] for r in by.get((cls, ref), []) if r[key] is not None}
    common = sorted(set(a) & set(b))
    return [a[k] for k in common], [b[k] for k in common]


def _ratios(by: dict, cls: str, m: str) -> list[float]:
    out = []
    for key in TAUS:
        a, b = _paired(by, cls, m, REFERENCE, key)
        out.append(_mean(a) / _mean(b) if a and _mean(b) > 0 else math.nan)
    return out


def _layout(spec: str) -> int | None:
    """The layout number of a ``mars:N...`` spec (None for other kinds)."""
    head = spec.split("?", 1)[0]
    return int(head[5:]) if head.startswith("mars:") and head[5:].isdigit() else None


def _bars_row(by: dict, cls: str) -> str | None:
    if not by.get((cls, NEW)) or not by.get((cls, REFERENCE)):
        return None
    rel = _ratios(by, cls, NEW)
    infeasible = cls.startswith("closed boxes")
    if infeasible:
        met = math.isfinite(rel[2]) and rel[2] <= 1.0
    else:
        met = all(math.isfinite(x) and x <= BARS[k] for x, k in zip(rel, TAUS, strict=True))
    n = len(_paired(by, cls, NEW, REFERENCE, "tau_term")[0])
    return (f"| {cls} | {n} | " + " | ".join(_fmt(x, 2) for x in rel)
            + f" | {'yes' if met else 'NO'} |")


def figure(runs: list[dict[str, Any]], path: Path) -> None:
    """tau_1 against tau_inf per feasible class (see the module docstring)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    classes = [c for c in CLASSES if not c.startswith("closed")
               and any(r["class"] == c for r in runs)]
    methods = [m for m in METHODS if any(r["method"] == m for r in runs)]
    ncol = min(3, len(classes))
    nrow = -(-len(classes) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(max(4.2 * ncol, 8.0), 3.8 * nrow + 0.6),
                             layout="constrained", squeeze=False)
    colors = {m: f"C{k}" for k, m in enumerate(methods)}
    for ax, cls in zip(axes.flat, classes, strict=False):
        for m in methods:
            rs = [r for r in runs if r["class"] == cls and r["method"] == m
                  and r["tau_first"] is not None and r["tau_term"] is not None]
            if not rs:
                continue
            x = [r["tau_first"] for r in rs]
            y = [r["tau_term"] for r in rs]
            ax.scatter(x, y, s=10, alpha=0.3, color=colors[m], marker=MARKERS.get(m, "o"))
            ax.scatter([np.mean(x)], [np.mean(y)], s=120, color=colors[m],
                       marker=MARKERS.get(m, "o"), edgecolor="k", label=m, zorder=3)
        ax.set_title(cls)
        ax.set_xlabel("tau_1: first path (s)")
        ax.set_ylabel("tau_inf: verdict (s)")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(classes):]:
        ax.set_visible(False)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=min(len(methods), 6))
    fig.suptitle("First path against verdict, lower left is better (large markers: means)")
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=110, format="png")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("study", type=Path, help="folder of the anytime sweeps")
    ap.add_argument("--no-bound", action="store_true",
                    help="leave out the lower bound (it takes seconds a scene)")
    args = ap.parse_args(argv)
    try:
        runs, maps_dirs = load_study(args.study)
    except sp.ScoutplanError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not runs:
        print(f"error: no sweeps (subfolders with config.json) in {args.study}",
              file=sys.stderr)
        return 2
    bounds = None if args.no_bound else scene_bounds(runs, maps_dirs,
                                                     args.study / "bounds.json")
    write_text_atomic(args.study / "report.md", report(runs, bounds))
    figure(runs, args.study / "tau1_tauinf.png")
    print(f"wrote {args.study / 'report.md'} and {args.study / 'tau1_tauinf.png'} "
          f"({len(runs)} runs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
