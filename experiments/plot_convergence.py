"""Plot RRT* and PRM* cost over planning time on map_112 from saved benchmark data.

Reads the JSON written by experiments/bench_ompl.py (parts ``map112`` and ``reuse``) and
writes

* ``<out>.png``: cost / grid A* cost over planning time, one line per seed and planner
  (OMPL's own cost, before shortcutting; RRT*: the best cost as the tree grows, sampled
  every 10 ms; PRM*: one fresh plan per milestone budget, the same seed, each roadmap a
  prefix of the next, at its total plan time including the build), the shortcut results
  of the 10 s runs as markers, and the 8-connected grid A* optimum as the line y = 1;
* ``<out>.csv``: exactly the points plotted;
* ``<reuse>.png`` / ``<reuse>.csv`` (when the data has the ``reuse`` part): PRM* time per
  plan over a scout-like sequence of maps, roadmap reused vs rebuilt every call.

Usage (from the repository root)::

    .venv/bin/python experiments/plot_convergence.py results/ompl/ompl_bench.json \
        --out results/ompl/ompl_convergence --reuse-out results/ompl/ompl_reuse
"""

from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]


def _points(data: dict[str, Any]) -> list[dict[str, Any]]:
    m = data["map112"]
    a = m["grid_astar"]
    rows: list[dict[str, Any]] = []
    for run in m["rrtstar"]:
        for t, c in run["trace"]:
            rows.append(
                {
                    "series": "RRT* (OMPL cost)",
                    "seed": run["seed"],
                    "time_s": t,
                    "cost": c,
                    "ratio": c / a,
                }
            )
        rows.append(
            {
                "series": "RRT* 10 s, shortcut",
                "seed": run["seed"],
                "time_s": run["plan_time_s"],
                "cost": run["cost"],
                "ratio": run["cost"] / a,
            }
        )
    for curve in m["prmstar_anytime"]:
        for p in curve["points"]:
            if math.isfinite(p["raw_cost"]):
                rows.append(
                    {
                        "series": "PRM* (roadmap cost)",
                        "seed": curve["seed"],
                        "time_s": p["plan_time_s"],
                        "cost": p["raw_cost"],
                        "ratio": p["raw_cost"] / a,
                    }
                )
    for run in m["prmstar"]:
        rows.append(
            {
                "series": "PRM* 10 s, shortcut",
                "seed": run["seed"],
                "time_s": run["plan_time_s"],
                "cost": run["cost"],
                "ratio": run["cost"] / a,
            }
        )
    return rows


def plot(data: dict[str, Any], out: Path) -> tuple[Path, Path]:
    """Write ``out.png`` and ``out.csv``; return their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = _points(data)
    out.parent.mkdir(parents=True, exist_ok=True)
    csv_path = out.with_suffix(".csv")
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["series", "seed", "time_s", "cost", "ratio"])
        w.writeheader()
        w.writerows(rows)

    colours = {"RRT*": "tab:blue", "PRM*": "tab:red"}
    fig, ax = plt.subplots(figsize=(8, 5))
    seeds = sorted({r["seed"] for r in rows})
    styles = ["-", "--", ":", "-.", (0, (5, 1))]
    for series, kind in (("RRT* (OMPL cost)", "step"), ("PRM* (roadmap cost)", "line")):
        col = colours[series[:4]]
        for k, seed in enumerate(seeds):
            pts = sorted(
                (r["time_s"], r["ratio"])
                for r in rows
                if r["series"] == series and r["seed"] == seed
            )
            if not pts:
                continue
            xs, ys = zip(*pts, strict=True)
            label = f"{series}, seed {seed}"
            ls = styles[k % len(styles)]
            if kind == "step":
                ax.step(xs, ys, where="post", color=col, ls=ls, lw=1.2, label=label)
            else:
                ax.plot(xs, ys, color=col, ls=ls, lw=1.2, marker="o", ms=3, label=label)
    for series, marker in (("RRT* 10 s, shortcut", "^"), ("PRM* 10 s, shortcut", "s")):
        pts = [(r["time_s"], r["ratio"]) for r in rows if r["series"] == series]
        if pts:
            xs, ys = zip(*pts, strict=True)
            ax.scatter(
                xs,
                ys,
                marker=marker,
                color=colours[series[:4]],
                zorder=5,
                label=f"{series} (final path)",
            )
    ax.axhline(1.0, color="k", lw=1.0, label="grid A* optimum (8-connected)")
    m = data["map112"]
    ax.set_xscale("log")
    ax.set_xlim(0.1, 15)
    ax.set_xlabel("planning time [s] (PRM*: whole plan incl. roadmap build)")
    ax.set_ylabel("path cost / grid A* cost")
    ax.set_ylim(0.93, 1.25)
    ax.set_title(f"map_112 at 0.5 m/cell: grid A* = {m['grid_astar']:.0f} cost*m")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    fig.tight_layout()
    png = out.with_suffix(".png")
    fig.savefig(png, dpi=130)
    plt.close(fig)
    return png, csv_path


def plot_reuse(data: dict[str, Any], out: Path) -> tuple[Path, Path]:
    """Write ``out.png`` and ``out.csv`` for the reuse-vs-rebuild part."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = data["reuse"]
    rows = [
        {
            "call": k,
            "map": r["map"],
            "reuse_s": r["reuse_s"],
            "rebuild_s": r["rebuild_s"],
            "reweighted_edges": r["reweighted_edges"],
            "edges": r["edges"],
            "identical": r["identical"],
        }
        for k, r in enumerate(d["rows"])
    ]
    out.parent.mkdir(parents=True, exist_ok=True)
    csv_path = out.with_suffix(".csv")
    with csv_path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    fig, ax = plt.subplots(figsize=(8, 4))
    xs = [r["call"] for r in rows]
    ax.plot(
        xs,
        [r["rebuild_s"] for r in rows],
        "o-",
        color="tab:gray",
        label="roadmap rebuilt every call",
    )
    ax.plot(
        xs,
        [r["reuse_s"] for r in rows],
        "o-",
        color="tab:red",
        label="roadmap reused, changed edges re-weighted",
    )
    ax.set_yscale("log")
    labels = [
        r["map"].replace("step", "").replace(":feasible", " feas.").replace(":optimistic", " opt.")
        for r in rows
    ]
    ax.set_xticks(xs, labels, fontsize=7, rotation=60)
    ax.set_xlabel("scout step and map (feasible: unknown = blocked; optimistic: unknown = c_min)")
    ax.set_ylabel("time per plan [s]")
    ax.set_title(
        f"PRM* on map_112, {d['milestones']} milestones, seed {d['seed']}: median "
        f"re-plan {1e3 * d['reuse_median_s']:.0f} ms vs {d['rebuild_median_s']:.1f} s "
        f"({d['speedup_median']:.0f}x); same paths: {d['all_identical']}",
        fontsize=9,
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = out.with_suffix(".png")
    fig.savefig(png, dpi=130)
    plt.close(fig)
    return png, csv_path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("data", type=Path, nargs="?",
                    default=REPO / "results" / "ompl" / "ompl_bench.json")
    ap.add_argument("--out", type=Path, default=REPO / "results" / "ompl" / "ompl_convergence")
    ap.add_argument("--reuse-out", type=Path, default=REPO / "results" / "ompl" / "ompl_reuse")
    args = ap.parse_args(argv)
    data = json.loads(args.data.read_text())
    if "map112" in data:
        png, csv_path = plot(data, args.out)
        print(f"wrote {png} and {csv_path}")
    if "reuse" in data:
        png, csv_path = plot_reuse(data, args.reuse_out)
        print(f"wrote {png} and {csv_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
