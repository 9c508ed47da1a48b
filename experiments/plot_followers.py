"""A* vs RRT* (and any other follower) from saved results: the design card's
"A* vs RRT" script.

Reads, never runs:

* ``--episodes A.json B.json ...``: run records written with arrays (``scoutplan run``),
  one per follower on the same scene and seed. Draws their final paths on the true map
  with their costs (and the exact 8-connected optimum) -> ``followers_paths.png``, and
  each one's Q_F(t)/Q_F* over scout time -> ``followers_episode_cost_ratio.png``.
* ``--sweep DIR``: a sweep folder (``results/sweeps/followers``). Draws each follower's
  Q_F(t)/Q_F* over scout time, per scene (median and inter-quartile band over seeds;
  Q_F* is the exact 8-connected optimum, the same reference for every follower, so a
  sampling follower's any-angle path can end below 1) -> ``followers_cost_ratio.png``;
  and writes the study table (mean ± std of τ1, τ*, τ∞, coverage and the final cost
  over the exact optimum, per follower, over all scenes and per scene) ->
  ``followers_table.md``, also printed.

    python experiments/plot_followers.py --maps-dir ../shared/data/scouting-ipp-maps \\
        --episodes results/sweeps/followers/episodes/map_112_astar.json \\
                   results/sweeps/followers/episodes/map_112_rrtstar.json \\
        --sweep results/sweeps/followers --out results/sweeps/followers/figures
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

import scoutplan as sp
from scoutplan.runs.sweep import load_runs

HERE = Path(__file__).resolve().parent
DEFAULT_MAPS = HERE.parent.parent / "shared" / "data" / "scouting-ipp-maps"
_TAUS = (("tau_first", "τ1"), ("tau_opt", "τ*"), ("tau_term", "τ∞"))


def _num(v: Any) -> float | None:
    if v is None or v == "inf":
        return math.inf if v == "inf" else None
    return float(v)


def _fid(run: dict[str, Any]) -> str:
    return str(run.get("follower_id") or run.get("follower"))


def plot_paths(episodes: list[dict[str, Any]], maps_dir: str, out: Path) -> Path:
    scene = sp.load_scene(episodes[0]["scene"], maps_dir=maps_dir)
    for e in episodes[1:]:
        if e["scene"] != episodes[0]["scene"]:
            raise SystemExit(f"episodes are on different scenes: {e['scene']!r}")
    g = scene.grid
    xmin, ymin, xmax, ymax = g.bounds
    fig = Figure(figsize=(9, 9 * (ymax - ymin) / (xmax - xmin) + 1.0))
    ax = fig.subplots()
    cost = np.where(g.traversable, g.cost, np.nan)
    cmap = colormaps["RdYlGn_r"].with_extremes(bad="#1b1b1b")
    im = ax.imshow(cost, origin="lower", extent=(xmin, xmax, ymin, ymax), cmap=cmap,
                   interpolation="nearest", alpha=0.85)
    colors = ["black", "#1f5fbf", "#d633d6", "#ff7f0e"]
    exact = _num(episodes[0].get("exact_optimal_cost"))
    for k, e in enumerate(episodes):
        p = np.asarray(e.get("follower_path") or [], dtype=float)
        if p.ndim != 2 or p.shape[0] < 2:
            raise SystemExit(f"{_fid(e)}: the record has no follower_path (write it with "
                             "arrays, i.e. `scoutplan run`)")
        c = sp.path_cost(g, p)
        ratio = f", {c / exact:.4f}× exact" if exact and math.isfinite(exact) else ""
        ax.plot(p[:, 0], p[:, 1], color="white", lw=3.4)
        ax.plot(p[:, 0], p[:, 1], color=colors[k % len(colors)], lw=1.8,
                ls=["-", "--", ":", "-."][k % 4],
                label=f"{_fid(e)} ({e['status']}): Q_F = {c:.0f}{ratio}, "
                      f"τ∞ {e.get('tau_term') or float('nan'):.0f} s")
    ax.plot(*scene.start, marker="D", ms=9, color="white", mec="black", ls="none",
            clip_on=False, zorder=5)
    ax.plot(*scene.goal, marker="X", ms=11, color="white", mec="black", ls="none",
            clip_on=False, zorder=5)
    ax.set_xlim(xmin, xmax)
    ax.set_ylim(ymin, ymax)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{scene.name} · path_aware · seed {episodes[0]['seed']}: final paths "
                 f"(exact 8-connected optimum {exact:.0f})", fontsize=10)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    fig.colorbar(im, ax=ax, fraction=0.035, pad=0.02, label="follower cost $C_F$")
    out.mkdir(parents=True, exist_ok=True)
    path = out / "followers_paths.png"
    fig.savefig(path, dpi=120, bbox_inches="tight")
    return path


def _ratio_curve(run: dict[str, Any], grid: np.ndarray) -> np.ndarray:
    """Q_F(t) / exact optimum on ``grid`` (NaN before the first feasible path), held
    after the run's end."""
    ref = _num(run.get("exact_optimal_cost"))
    hist = run.get("history") or []
    out = np.full(grid.shape, np.nan)
    if not hist or ref is None or not math.isfinite(ref):
        return out
    ts = np.array([float(h["t"]) for h in hist])
    ub = np.array([np.nan if h.get("ub") is None else float(h["ub"]) for h in hist])
    idx = np.searchsorted(ts, grid, side="right") - 1
    ok = idx >= 0
    out[ok] = ub[idx[ok]] / ref
    return out


def plot_cost_ratio(runs: list[dict[str, Any]], out: Path,
                    name: str = "followers_cost_ratio.png") -> Path:
    scenes = sorted({r["scene"] for r in runs})
    followers = sorted({_fid(r) for r in runs})
    fig = Figure(figsize=(4.2 * len(scenes), 3.6))
    axes = fig.subplots(1, len(scenes), squeeze=False)[0]
    for ax, s in zip(axes, scenes, strict=True):
        sub = [r for r in runs if r["scene"] == s]
        t_end = max(float(r.get("tau_term") or r.get("sim_time_s") or 0) for r in sub)
        grid = np.linspace(0, max(t_end, 1.0), 400)
        for k, f in enumerate(followers):
            curves = np.array([_ratio_curve(r, grid) for r in sub if _fid(r) == f])
            if curves.size == 0:
                continue
            with np.errstate(all="ignore"):
                import warnings

                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)
                    med = np.nanmedian(curves, axis=0)
                    lo, hi = np.nanpercentile(curves, [25, 75], axis=0)
            col = colormaps["tab10"](k)
            ax.plot(grid, med, color=col, label=f)
            ax.fill_between(grid, lo, hi, color=col, alpha=0.2)
        ax.axhline(1.0, color="grey", lw=0.8, ls=":")
        ax.set_title(s, fontsize=9)
        ax.set_xlabel("scout time [s]")
        ax.set_ylim(0.9, 2.0)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("Q_F(t) / exact 8-connected optimum")
    axes[0].legend(fontsize=8)
    out.mkdir(parents=True, exist_ok=True)
    path = out / name
    fig.savefig(path, dpi=120, bbox_inches="tight")
    return path


def _ms(xs: list[float], fmt: str = "{:.0f}") -> str:
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    if not xs:
        return "N/A"
    sd = float(np.std(xs, ddof=1)) if len(xs) > 1 else 0.0
    return f"{fmt.format(float(np.mean(xs)))} ± {fmt.format(sd)}"


def study_table(runs: list[dict[str, Any]]) -> str:
    followers = sorted({_fid(r) for r in runs})
    scenes = sorted({r["scene"] for r in runs})
    parts = []
    for title, sub in [("All scenes", runs)] + [(s, [r for r in runs if r["scene"] == s])
                                               for s in scenes]:
        per = defaultdict(list)
        for r in sub:
            per[_fid(r)].append(r)
        parts.append(f"### {title}\n")
        parts.append("| follower | runs | τ1 [s] | τ* [s] | τ∞ [s] | coverage [%] | "
                     "cost / exact | status |")
        parts.append("|---|---|---|---|---|---|---|---|")
        for f in followers:
            rs = per.get(f, [])
            n = len(rs)
            cells = []
            for key, _ in _TAUS:
                vals = [_num(r.get(key)) for r in rs]
                k = sum(v is not None for v in vals)
                cells.append(_ms([v for v in vals if v is not None])
                             + ("" if k == n else f" ({k}/{n})"))
            cov = _ms([100 * float(r["coverage"]) for r in rs])
            ratio = _ms([_num(r.get("cost_ratio_to_exact")) for r in rs], "{:.3f}")
            st: dict[str, int] = defaultdict(int)
            for r in rs:
                st[str(r["status"])] += 1
            status = ", ".join(f"{k} {v}" for k, v in sorted(st.items()))
            parts.append(f"| {f} | {n} | {' | '.join(cells)} | {cov} | {ratio} | {status} |")
        parts.append("")
    return "\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps-dir", default=os.environ.get("SCOUTPLAN_MAPS", DEFAULT_MAPS))
    ap.add_argument("--episodes", nargs="*", default=[])
    ap.add_argument("--sweep")
    ap.add_argument("--out", required=True, help="folder for the figures and the table")
    a = ap.parse_args(argv)
    out = Path(a.out)
    if not a.episodes and not a.sweep:
        print("plot_followers: give --episodes and/or --sweep", file=sys.stderr)
        return 2
    if a.episodes:
        eps = [json.loads(Path(p).read_text()) for p in a.episodes]
        print(f"wrote {plot_paths(eps, str(a.maps_dir), out)}")
        print(f"wrote {plot_cost_ratio(eps, out, 'followers_episode_cost_ratio.png')}")
    if a.sweep:
        runs = [r for r in load_runs(a.sweep) if r.get("status") != "FAILED"]
        print(f"wrote {plot_cost_ratio(runs, out)}")
        table = study_table(runs)
        (out / "followers_table.md").write_text(
            "# Follower study: mean ± std over runs (times in scout seconds; (k/n): "
            "reached in k of n runs)\n\n" + table)
        print(table)
        print(f"wrote {out / 'followers_table.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
