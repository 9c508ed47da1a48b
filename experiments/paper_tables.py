"""The paper's evaluation from result folders: Table I with both presets, the claim table,
the density figure (Fig. 7) and the gradient figure (Fig. 6).

Reads the run records of one or more sweep folders (``results/sweeps/...``), groups runs
by method plugin and preset (``path_aware`` with ``preset=paper`` is "path_aware
(paper)", with our defaults "path_aware (ours)"), and prints or draws:

- ``table1 DIR...``: mean ± std over runs like the paper's Table I, once with the plain
  std over all runs and once as the authors pool it (each run's deviation from its own
  map's mean, so the spread between maps is left out); per scene set.
- ``claims DIR...``: the numbers behind the seven claims of the paper, paper preset and
  our defaults side by side.
- ``density DIR --out PNG``: tau1 / tau* / tau_inf against the obstacle fraction.
- ``gradients DIR --out PNG``: Q_F(t)/Q_F* over scout time, one curve per cost gradient.
- ``scenes DIR...``: tau1 / tau* / tau_inf / coverage, mean ± std per scene and method
  (the tau tables of the gradient, density and follower studies).
- ``heldout DIR``: issue 9's bars on the held-out layouts: path-aware (ours) against the
  fastest baseline (by mean tau_inf), tau* and tau_inf below it, mean coverage.

Records written before the authors' measures existed lack ``tau_opt_1pct`` /
``tau_opt_5pct``: they are read off the run's history (the same rule the episode uses).
A run found in two folders is counted once; the script says so if the copies disagree.

    python experiments/paper_tables.py table1 results/sweeps/gradients \
        results/sweeps/table1 results/sweeps/table1_paper results/sweeps/paper_maps
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from collections import defaultdict
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from scoutplan.errors import ResultFileError
from scoutplan.runs.results_io import atomic_output, write_text_atomic
from scoutplan.runs.sweep import load_runs

Run = dict[str, Any]

TAUS = (("tau_first", "τ1"), ("tau_opt", "τ*"), ("tau_opt_1pct", "τ* (1 %)"),
        ("tau_opt_5pct", "τ* (5 %)"), ("tau_term", "τ∞"))
COVERAGES = (("coverage", "coverage [%]"), ("reachable_coverage", "reachable free space [%]"))
ORDER = ("path_aware", "goal_aware", "exploration", "cost_aware", "frontier_cost")
BASELINES_COVERAGE = ("exploration", "cost_aware", "frontier_cost")  # "coverage-based"
AUTHORS = ("paper:map_102", "paper:map_112", "paper:map_122")
# The procedural stand-ins of Table I (table1.yaml): map_112's gradient and rock cover.
STAND_INS = ("mars:1?gradient=medium&obstacles=0.23", "mars:2?gradient=medium&obstacles=0.23")


class NoTableError(ValueError):
    """The runs hold nothing the asked-for table is made of (exit code 2)."""


# -- reading -----------------------------------------------------------------------------
def _num(v: Any) -> float | None:
    if v is None:
        return None
    if isinstance(v, str):
        return math.inf if v == "inf" else None
    return float(v)


def preset_of(run: Run) -> str:
    """The run's preset: the record's, or (older records) read off its settings."""
    cfg = run.get("config") or {}
    if cfg.get("preset"):
        return str(cfg["preset"])
    tree = cfg.get("tree") or {}
    if tree.get("route", "direct") == "direct" and run.get("method") != "path_aware_eq7":
        return "default"
    return "custom"


def plugin_of(run: Run) -> str:
    return str(run.get("method_plugin") or run.get("method"))


def label(run: Run) -> str:
    """Column name: ``path_aware (paper)`` or ``path_aware (ours)``."""
    p = preset_of(run)
    return f"{plugin_of(run)} ({'ours' if p == 'default' else p})"


def _tau_within(run: Run, tol: float) -> float | None:
    opt = _num(run.get("optimal_cost"))
    if opt is None or not math.isfinite(opt):
        return None
    for h in run.get("history") or []:
        ub = _num(h.get("ub"))
        if ub is not None and math.isfinite(ub) and ub <= opt * (1 + tol):
            return float(h["t"])
    return None


def load(folders: Iterable[str | Path]) -> list[Run]:
    """Runs of the folders, each (scene, method instance, follower, seed) once."""
    seen: dict[tuple[str, str, str, int], Run] = {}
    disagree = 0
    for folder in folders:
        try:
            runs = load_runs(folder)
        except ResultFileError:
            print(f"note: {folder} holds no runs (not run yet?)", file=sys.stderr)
            continue
        for r in runs:
            for key, tol in (("tau_opt_1pct", 0.01), ("tau_opt_5pct", 0.05)):
                if key not in r:
                    r[key] = _tau_within(r, tol)
            k = (str(r["scene"]), label(r), str(r.get("follower_id") or r.get("follower")),
                 int(r["seed"]))
            if k in seen:
                if seen[k].get("tau_term") != r.get("tau_term"):
                    disagree += 1
                if "reachable_coverage" in r and "reachable_coverage" not in seen[k]:
                    seen[k] = r  # keep the record with the newer fields
                continue
            seen[k] = r
    if disagree:
        print(f"warning: {disagree} runs found twice with different results",
              file=sys.stderr)
    return list(seen.values())


# -- statistics --------------------------------------------------------------------------
def _value(run: Run, key: str) -> float | None:
    v = _num(run.get(key))
    if key.startswith("tau_opt"):
        opt = _num(run.get("optimal_cost"))
        if opt is None or not math.isfinite(opt):
            return None
    if v is None or not math.isfinite(v):
        return None
    return 100.0 * v if "coverage" in key else v


def stats(runs: Sequence[Run], key: str) -> tuple[float, float, float, int, int]:
    """(mean, plain std, pooled std, reached, runs) of ``key`` over ``runs``; the pooled
    std is the rms of each run's deviation from the mean of its own scene."""
    by_scene: dict[str, list[float]] = defaultdict(list)
    for r in runs:
        v = _value(r, key)
        if v is not None:
            by_scene[str(r["scene"])].append(v)
    xs = [v for vs in by_scene.values() for v in vs]
    if not xs:
        return math.nan, math.nan, math.nan, 0, len(runs)
    dev = [v - float(np.mean(vs)) for vs in by_scene.values() for v in vs]
    return (float(np.mean(xs)), float(np.std(xs)), float(np.sqrt(np.mean(np.square(dev)))),
            len(xs), len(runs))


def _col_key(name: str) -> tuple[int, int, str]:
    plugin, _, preset = name.partition(" (")
    return (ORDER.index(plugin) if plugin in ORDER else len(ORDER),
            0 if preset.startswith("paper") else 1, name)


def _cell(runs: Sequence[Run], key: str, pooled: bool) -> str:
    runs = [r for r in runs if key in r]  # records older than the field do not count
    if not runs:
        return "–"
    m, s, p, k, n = stats(runs, key)
    if k == 0:
        return "N/A" if n else "–"
    text = f"{m:.0f} ± {p if pooled else s:.0f}"
    return text if k == n else f"{text} ({k}/{n})"


def table(runs: Sequence[Run], scenes: Sequence[str], pooled: bool) -> str:
    sub = [r for r in runs if r["scene"] in scenes]
    groups: dict[str, list[Run]] = defaultdict(list)
    for r in sub:
        groups[label(r)].append(r)
    cols = sorted(groups, key=_col_key)
    lines = ["| metric | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for key, name in TAUS:
        lines.append(f"| {name} [s] | " + " | ".join(_cell(groups[c], key, pooled)
                                                  for c in cols) + " |")
    for key, name in COVERAGES:
        lines.append(f"| {name} | " + " | ".join(_cell(groups[c], key, pooled)
                                               for c in cols) + " |")
    lines.append("| runs (scenes) | " + " | ".join(
        f"{len(groups[c])} ({len({r['scene'] for r in groups[c]})})" for c in cols) + " |")
    return "\n".join(lines)


def cmd_table1(runs: Sequence[Run]) -> str:
    """Table I over the runs of its scenes (AUTHORS, STAND_INS); the runs of any other
    scene are left out, and a one-line note on stderr names those scenes."""
    unknown = sorted({str(r["scene"]) for r in runs} - set(AUTHORS) - set(STAND_INS))
    if unknown:
        n = sum(str(r["scene"]) in unknown for r in runs)
        print(f"note: table1 leaves out {n} run(s) of {len(unknown)} scene(s) that are not "
              f"Table I's ({', '.join(unknown)}); it reads {', '.join(AUTHORS + STAND_INS)} "
              "(per-scene tables of any scene: `scenes DIR...`)", file=sys.stderr)
    scenes_all = sorted({r["scene"] for r in runs if r["scene"] in AUTHORS
                         or r["scene"] in STAND_INS})
    if not scenes_all:
        raise NoTableError("table1: none of the runs is on a Table I scene")
    authors = [s for s in AUTHORS if s in scenes_all]
    out = []
    for title, scenes in ((f"authors' maps ({', '.join(authors)})", authors),
                          (f"all scenes ({', '.join(scenes_all)})", scenes_all)):
        if not scenes:
            continue
        for pooled in (False, True):
            how = ("± pooled as the authors do (each run's deviation from its own map's "
                   "mean)" if pooled else "± plain std over all runs")
            out += [f"### Table I, {title}; {how}", "", table(runs, scenes, pooled), ""]
    out.append("Times in simulated scout seconds; `(k/n)`: reached in k of n runs; "
               "N/A: never reached; –: not run or not recorded.")
    return "\n".join(out)


# -- claims ------------------------------------------------------------------------------
def _mean(runs: Iterable[Run], key: str) -> float:
    vals = [v for r in runs if (v := _value(r, key)) is not None]
    return float(np.mean(vals)) if vals else math.nan


def _pick(runs: Sequence[Run], plugin: str, preset: str, scenes: Sequence[str]) -> list[Run]:
    return [r for r in runs if plugin_of(r) == plugin and preset_of(r) == preset
            and r["scene"] in scenes]


def _fmt(x: float, unit: str = "") -> str:
    return "–" if not math.isfinite(x) else f"{x:.0f}{unit}"


def _matched(a: Sequence[Run], b: Sequence[Run]) -> tuple[list[Run], list[Run]]:
    """The runs of ``a`` and of ``b`` on the (scene, seed) pairs both hold: the sides may
    hold other seeds or scenes (e.g. the paper-preset baselines ran 5 seeds, path-aware
    10)."""
    keys = {(r["scene"], r["seed"]) for r in a} & {(r["scene"], r["seed"]) for r in b}
    return ([r for r in a if (r["scene"], r["seed"]) in keys],
            [r for r in b if (r["scene"], r["seed"]) in keys])


def cmd_claims(runs: Sequence[Run]) -> str:
    t1 = sorted({r["scene"] for r in runs if r["scene"] in AUTHORS or r["scene"] in STAND_INS})
    rows = []
    for preset, name in (("paper", "paper preset"), ("default", "our defaults")):
        pa = _pick(runs, "path_aware", preset, t1)
        scenes = sorted({r["scene"] for r in pa})
        ga = _pick(runs, "goal_aware", preset, scenes)
        cov = {m: _pick(runs, m, preset, scenes) for m in BASELINES_COVERAGE}
        # Compare on the (scene, seed) pairs both sides ran (see _matched).
        def below(base: Sequence[Run], key: str, pa: list[Run] = pa) -> tuple[float, int]:
            mine, theirs = _matched(pa, base)
            if not theirs:
                return math.nan, 0
            return 100 * (1 - _mean(mine, key) / _mean(theirs, key)), len(theirs)

        c1, n1 = below(ga, "tau_opt")
        fastest = min(((m, _mean(_matched(pa, v)[1], "tau_term")) for m, v in cov.items()
                       if _matched(pa, v)[1]), key=lambda x: x[1], default=(None, math.nan))
        c2, n2 = below(cov[fastest[0]], "tau_term") if fastest[0] else (math.nan, 0)
        def pm(scenes: Sequence[str], key: str, preset: str = preset) -> float:
            return _mean(_pick(runs, "path_aware", preset, scenes), key)
        rows.append((name, {
            "c1": f"{_fmt(c1, ' %')} ({n1} paired runs)",
            "c2": f"{_fmt(c2, ' %')} vs {fastest[0]} ({n2} paired runs)" if fastest[0] else "–",
            "c3": f"{_fmt(_mean(pa, 'coverage'), ' %')} ({len(pa)} runs)",
            "c4": " / ".join(f"{s}: {_fmt(pm([s], 'reachable_coverage'), ' %')}"
                             for s in ("paper:map_115", "box:open")),
            "c5": " / ".join(f"{s}: {_fmt(pm([s], 'coverage'), ' %')}"
                             for s in ("paper:map_116", "box:closed")),
            "c6": "; ".join(", ".join(_fmt(pm([s], "tau_opt")) for s in fam) + " s"
                            for fam in (AUTHORS, [f"mars:1?gradient={g}&obstacles=0.23"
                                                  for g in ("low", "medium", "high")])),
            "c7": ", ".join(_fmt(pm([f"mars:1?gradient=medium&obstacles={o}"], "tau_first"))
                            for o in ("0", "0.1", "0.23", "0.326")) + " s",
        }))
    claims = [
        ("c1", "τ* below goal-aware's (Table I)", "22.5 %"),
        ("c2", "τ∞ below the fastest coverage-based baseline (Table I)", "17 %"),
        ("c3", "scene explored at termination (Table I)", "77 %"),
        ("c4", "open box: reachable free space explored", "≈ 16 %"),
        ("c5", "closed box: scene explored to prove infeasibility", "18 %"),
        ("c6", "τ* at gradient 2×, 4×, 8× (authors' maps; procedural)", "similar"),
        ("c7", "τ1 at 0 / 10 / 23 / 32.6 % obstacles", "65 s → 111 s"),
    ]
    lines = ["| claim | paper | ours, paper preset | ours, our defaults |",
             "|---|---|---|---|"]
    for key, text, paper in claims:
        lines.append(f"| {text} | {paper} | {rows[0][1][key]} | {rows[1][1][key]} |")
    return "\n".join(lines)


# -- figures -----------------------------------------------------------------------------
def _density(scene: str) -> float | None:
    m = re.search(r"obstacles=([0-9.]+)", scene)
    return float(m.group(1)) if m else None


def cmd_density(runs: Sequence[Run], out: Path) -> Path:
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    labels = sorted({label(r) for r in runs}, key=_col_key)
    fig = Figure(figsize=(11, 3.8))
    axes = fig.subplots(1, 3, sharey=True)
    for ax, (key, name) in zip(axes, (TAUS[0], TAUS[1], TAUS[4]), strict=True):
        for k, lab in enumerate(labels):
            pts = defaultdict(list)
            for r in runs:
                d = _density(str(r["scene"]))
                if label(r) == lab and d is not None and (v := _value(r, key)) is not None:
                    pts[d].append(v)
            xs = sorted(pts)
            ax.errorbar([100 * x for x in xs], [np.mean(pts[x]) for x in xs],
                        yerr=[np.std(pts[x]) for x in xs], marker="o", capsize=3,
                        label=lab, color=colormaps["tab10"](k))
        ax.set_title(name)
        ax.set_xlabel("obstacle fraction [%]")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("scout time [s]")
    axes[0].legend(fontsize=8)
    with atomic_output(out, keep_suffix=True) as tmp:
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
    return out


def cmd_gradients(runs: Sequence[Run], out: Path) -> Path:
    from matplotlib import colormaps
    from matplotlib.figure import Figure

    from scoutplan.pictures.plotting import _curves

    fams = (("authors' maps", {"paper:map_102": "2×", "paper:map_112": "4×",
                               "paper:map_122": "8×"}),
            ("procedural (mars:1, 23 % obstacles)",
             {f"mars:1?gradient={g}&obstacles=0.23": x
              for g, x in (("low", "2×"), ("medium", "4×"), ("high", "8×"))}))
    labels = sorted({label(r) for r in runs}, key=_col_key)
    fig = Figure(figsize=(5 * len(labels), 7.5))
    axes = fig.subplots(2, len(labels), squeeze=False, sharex=True)
    tmax = max((float(_num(r.get("tau_term")) or 0) for r in runs), default=1.0) or 1.0
    grid = np.linspace(0, tmax, 400)
    for row, (fam, scenes) in enumerate(fams):
        for col, lab in enumerate(labels):
            ax = axes[row, col]
            for k, (scene, grad) in enumerate(scenes.items()):
                sub = [r for r in runs if r["scene"] == scene and label(r) == lab]
                if not sub:
                    continue
                ratio = np.array([_curves(r, grid)[0] for r in sub])
                with np.errstate(invalid="ignore"):
                    import warnings

                    with warnings.catch_warnings():
                        warnings.simplefilter("ignore", RuntimeWarning)
                        mean = np.nanmean(ratio, axis=0)
                ok = np.isfinite(mean)
                ax.plot(grid[ok], mean[ok], color=colormaps["viridis"](k / 2.5),
                        label=f"C_max = {grad} C_min ({len(sub)} runs)")
            ax.axhline(1.0, color="0.4", lw=0.8)
            ax.set_title(f"{lab}: {fam}", fontsize=10)
            ax.set_ylabel("$Q_F(t) / Q_F^*$ (mean over seeds)")
            ax.grid(alpha=0.3)
            if ax.get_legend_handles_labels()[0]:
                ax.legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel("scout time t [s]")
    with atomic_output(out, keep_suffix=True) as tmp:
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
    return out


# -- per-scene tables and the held-out bars ----------------------------------------------
def cmd_scenes(runs: Sequence[Run]) -> str:
    """Mean ± std of the taus and coverage per scene (rows) and method (columns)."""
    cols = sorted({label(r) for r in runs}, key=_col_key)
    followers = sorted({str(r.get("follower_id") or r.get("follower")) for r in runs})
    out = []
    for key, name in (TAUS[0], TAUS[1], TAUS[4], COVERAGES[0]):
        head = [f"{c} / {f}" if len(followers) > 1 else c for c in cols for f in followers]
        lines = [f"### {name}" + ("" if "coverage" in key else " [s]"), "",
                 "| scene | " + " | ".join(head) + " |", "|---|" + "---|" * len(head)]
        for scene in sorted({str(r["scene"]) for r in runs}):
            cells = [_cell([r for r in runs if r["scene"] == scene and label(r) == c
                            and str(r.get("follower_id") or r.get("follower")) == f],
                           key, False) for c in cols for f in followers]
            lines.append(f"| {scene} | " + " | ".join(cells) + " |")
        out += lines + [""]
    out.append("Mean ± std (ddof 0) over seeds; `(k/n)`: reached in k of n runs.")
    return "\n".join(out)


def cmd_heldout(runs: Sequence[Run]) -> str:
    """Path-aware (ours) against each baseline with our defaults on the same runs."""
    scenes = sorted({str(r["scene"]) for r in runs})
    pa = _pick(runs, "path_aware", "default", scenes)
    lines = ["| baseline | runs | τ* pa / base [s] | τ* below | τ∞ pa / base [s] | τ∞ below "
             "| layouts where pa's τ∞ is later |", "|---|---|---|---|---|---|---|"]
    for plugin in ORDER[1:]:
        mine, theirs = _matched(pa, _pick(runs, plugin, "default", scenes))
        if not theirs:
            continue
        m = {k: (_mean(mine, k), _mean(theirs, k)) for k in ("tau_opt", "tau_term")}
        later = [s for s in sorted({r["scene"] for r in theirs})
                 if _mean([r for r in mine if r["scene"] == s], "tau_term")
                 > _mean([r for r in theirs if r["scene"] == s], "tau_term")]
        lines.append(
            f"| {plugin} | {len(theirs)} | {m['tau_opt'][0]:.0f} / {m['tau_opt'][1]:.0f} | "
            f"{100 * (1 - m['tau_opt'][0] / m['tau_opt'][1]):.0f} % | "
            f"{m['tau_term'][0]:.0f} / {m['tau_term'][1]:.0f} | "
            f"{100 * (1 - m['tau_term'][0] / m['tau_term'][1]):.0f} % | "
            f"{', '.join(later) or 'none'} |")
    cov = _mean(pa, "coverage") / 100
    lines += ["", f"path_aware (ours): {len(pa)} runs on {len({r['scene'] for r in pa})} "
              f"layouts, mean coverage at termination {cov:.3f}. Issue 9's bars: τ* ≥ 30 % "
              "below goal-aware, τ∞ ≥ 20 % below the fastest baseline, coverage ≤ 0.70."]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("what", choices=["table1", "claims", "density", "gradients", "scenes",
                                    "heldout"])
    p.add_argument("folders", nargs="+", metavar="DIR")
    p.add_argument("--out", help="output file (figures: PNG; tables: markdown, default "
                   "stdout)")
    a = p.parse_args(argv)
    runs = load(a.folders)
    if not runs:
        print("error: no runs in the given folders", file=sys.stderr)
        return 2
    if a.what in ("density", "gradients"):
        if not a.out:
            print("error: --out PNG is required for figures", file=sys.stderr)
            return 2
        fn = cmd_density if a.what == "density" else cmd_gradients
        print(fn(runs, Path(a.out)))
        return 0
    try:
        text = {"table1": cmd_table1, "claims": cmd_claims, "scenes": cmd_scenes,
                "heldout": cmd_heldout}[a.what](runs)
    except NoTableError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if a.out:
        write_text_atomic(a.out, text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
