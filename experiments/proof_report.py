"""Issue 10's tables: proof_aware vs path_aware vs the oracle (and the lawnmower, when
the sweep has it), from a saved sweep.

Reads the run records of ``results/sweeps/proof`` (``scoutplan sweep
experiments/configs/proof.yaml``), keeps their scalar fields in ``runs.csv`` beside them
(the committed form: no per-run arrays or histories), and writes ``summary.md``:

* per scene and pooled: mean tau_1, tau*, tau_inf and coverage per method, over the
  (scene, seed) pairs every method finished;
* proof_aware / path_aware (and lawnmower / path_aware) ratios and each method's proof
  phase (mean tau_inf - tau*), pooled over all scenes, over the procedural scenes (never
  used for tuning: held out) and over the authors' maps;
* each method's tau_inf as a multiple of the oracle's, and the oracle's against a lower
  bound on any scout's tau_inf (:func:`scoutplan.scout.proof.time_lower_bound`);
* how much of the map a proof needs: the must-see cells and two clairvoyant greedy
  proofs (:func:`scoutplan.scout.proof.sufficient_set`,
  :func:`scoutplan.scout.proof.footprint_proof_set`) against each method's coverage at
  termination;
* which seeds ran, against the folder's ``config.json`` (a gap is said, not hidden);
* the Table I layout (maps 102/112/122, and those with the stand-ins ``mars:1``/``mars:2``)
  with proof_aware and the oracle as extra columns, the other methods (our defaults) read
  from the Table I folders (``--baselines``, by default ``results/sweeps/paper_maps`` and
  ``results/sweeps/table1``, as in ``results/paper/table1_presets.md``).

    python experiments/proof_report.py results/sweeps/proof
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path
from typing import NamedTuple

import numpy as np

import scoutplan as sp
from scoutplan.core.episode import make_config
from scoutplan.core.knowledge import PartialMap
from scoutplan.runs.results_io import PACKED, atomic_output, load_runs, write_text_atomic
from scoutplan.scout.proof import (
    footprint_proof_set,
    must_see_cells,
    sufficient_set,
    time_lower_bound,
)

HERE = Path(__file__).resolve().parent
FIELDS = ["scene", "method", "seed", "status", "tau_first", "tau_opt", "tau_term",
          "coverage", "free_coverage", "follower_cost", "optimal_cost", "wall_time_s"]
METHODS = ["path_aware", "proof_aware", "oracle", "lawnmower"]
OPTIONAL = ("oracle", "lawnmower")  # a sweep may leave these out
LABEL = {"oracle": "oracle (clairvoyant reference)", "lawnmower": "lawnmower (coverage sweep)"}
BASELINES = ["cost_aware", "frontier_cost", "goal_aware", "exploration"]
TABLE1_MAPS = ["paper:map_102", "paper:map_112", "paper:map_122"]
# Table I's scenes here: the authors' maps and the stand-ins for their 212/312.
TABLE1_ALL = TABLE1_MAPS + ["mars:1?gradient=medium&obstacles=0.23",
                            "mars:2?gradient=medium&obstacles=0.23"]


def _num(v: object) -> float:
    try:
        return float(v)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return math.nan


def read(folder: Path) -> list[dict]:
    """Scalar records: from the run files (``runs/`` or the packed ``runs.jsonl.gz``; then
    written to ``runs.csv``) or ``runs.csv``."""
    csv_path = folder / "runs.csv"
    if (folder / "runs").is_dir() or (folder / PACKED).is_file():
        runs = [{k: r.get(k) for k in FIELDS} for r in load_runs(folder)]
        runs.sort(key=lambda r: (r["scene"], r["method"], r["seed"]))
        with atomic_output(csv_path) as tmp, open(tmp, "w", newline="") as f:
            w = csv.DictWriter(f, FIELDS)
            w.writeheader()
            w.writerows(runs)
    with csv_path.open() as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["seed"] = int(r["seed"])
        for k in FIELDS[4:]:
            r[k] = _num(r[k])
    return rows


def complete(rows: list[dict], methods: list[str]) -> dict[tuple[str, int], dict[str, dict]]:
    """(scene, seed) -> method -> record, for pairs every method finished."""
    by: dict[tuple[str, int], dict[str, dict]] = {}
    for r in rows:
        by.setdefault((r["scene"], r["seed"]), {})[r["method"]] = r
    return {k: v for k, v in by.items() if all(m in v for m in methods)}


def mean(vals: list[float]) -> float:
    v = [x for x in vals if math.isfinite(x)]
    return float(np.mean(v)) if v else math.nan


def cell(vals: list[float], pct: bool = False) -> str:
    v = np.array([x for x in vals if math.isfinite(x)])
    if not v.size:
        return "–"
    if pct:
        return f"{100 * v.mean():.0f} ± {100 * v.std():.0f}"
    return f"{v.mean():.0f} ± {v.std():.0f}"


def table(pairs: dict, methods: list[str], extra: dict[str, list[dict]] | None = None
          ) -> list[str]:
    cols = [LABEL.get(m, m) for m in methods] + list(extra or {})
    out = ["| metric | " + " | ".join(cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for key, name, pct in [("tau_first", "τ1 [s]", False), ("tau_opt", "τ* [s]", False),
                           ("tau_term", "τ∞ [s]", False), ("coverage", "coverage [%]", True)]:
        vals = [cell([p[m][key] for p in pairs.values()], pct) for m in methods]
        vals += [cell([r[key] for r in rs], pct) for rs in (extra or {}).values()]
        out.append(f"| {name} | " + " | ".join(vals) + " |")
    return out


def ratios(pairs: dict, title: str, methods: list[str]) -> list[str]:
    if not pairs:
        return []
    m = {k: {meth: mean([p[meth][k] for p in pairs.values()]) for meth in methods}
         for k in ("tau_first", "tau_opt", "tau_term", "coverage")}
    pa, pr, orc = "path_aware", "proof_aware", "oracle"
    out = [
        f"**{title}** ({len(pairs)} scene-seed pairs):",
        f"- proof_aware / path_aware: mean τ∞ {m['tau_term'][pr] / m['tau_term'][pa]:.3f}×, "
        f"mean τ* {m['tau_opt'][pr] / m['tau_opt'][pa]:.3f}×, "
        f"coverage {m['coverage'][pr]:.3f} vs {m['coverage'][pa]:.3f}",
    ]
    if "lawnmower" in methods:
        lm = "lawnmower"
        out.append(f"- lawnmower / path_aware: mean τ∞ "
                   f"{m['tau_term'][lm] / m['tau_term'][pa]:.3f}×, mean τ* "
                   f"{m['tau_opt'][lm] / m['tau_opt'][pa]:.3f}×, mean τ1 "
                   f"{m['tau_first'][lm] / m['tau_first'][pa]:.3f}×, coverage "
                   f"{m['coverage'][lm]:.3f} vs {m['coverage'][pa]:.3f}")
    if orc in methods:
        out.append(f"- τ∞ as a multiple of the oracle's: path_aware "
                   f"{m['tau_term'][pa] / m['tau_term'][orc]:.2f}×, proof_aware "
                   f"{m['tau_term'][pr] / m['tau_term'][orc]:.2f}×"
                   + (f", lawnmower {m['tau_term']['lawnmower'] / m['tau_term'][orc]:.2f}×"
                      if "lawnmower" in methods else ""))
    out.append("- proof phase, mean τ∞ − τ*: " + ", ".join(
        f"{meth} {m['tau_term'][meth] - m['tau_opt'][meth]:.0f} s" for meth in methods))
    return out + [""]


def coverage_of_config(folder: Path, rows: list[dict]) -> list[str]:
    """Which (method, seed) runs exist against the folder's config: the gap, stated."""
    path = folder / "config.json"
    if not path.is_file():
        return []
    cfg = json.loads(path.read_text(encoding="utf-8"))
    methods, scenes, seeds = list(cfg["methods"]), cfg["scenes"], cfg["seeds"]
    done = {(r["scene"], r["method"], r["seed"]) for r in rows}
    want = len(methods) * len(scenes) * len(seeds)
    have = sum((s, m, k) in done for s in scenes for m in methods for k in seeds)
    out = [f"Runs: {have} of the config's {want} ({len(scenes)} scenes × {len(seeds)} "
           f"seeds × {len(methods)} methods)."]
    if have < want:
        for m in methods:
            groups: dict[str, list[str]] = {}
            for s in scenes:
                ran = _spans(sorted(k for k in seeds if (s, m, k) in done)) or "none"
                groups.setdefault(ran, []).append(s)
            n = sum((s, m, k) in done for s in scenes for k in seeds)
            out.append(f"- {m}: {n} runs; " + "; ".join(
                f"seeds {ran} on {len(ss)} scene(s)" if ran != "none" else
                f"none on {len(ss)} scene(s)" for ran, ss in groups.items()))
        out.append("The rest did not run (not enough CPU in the session); re-running the "
                   "sweep resumes.")
    return out + [""]


def _spans(seeds: list[int]) -> str:
    """[0, 1, 2, 5] -> '0–2, 5'."""
    out: list[str] = []
    for k in seeds:
        if out and out[-1][1] == k - 1:
            out[-1][1] = k
        else:
            out.append([k, k])
    return ", ".join(f"{a}–{b}" if b > a else f"{a}" for a, b in out)


def baselines(folders: list[str], scenes: list[str]) -> dict[str, list[dict]]:
    """The other methods' runs on ``scenes`` (each (scene, method, seed) once)."""
    seen: dict[tuple[str, str, int], dict] = {}
    for d in folders:
        if not Path(d).is_dir():
            continue
        for r in load_runs(d):
            if r["method"] in BASELINES and r["scene"] in scenes:
                seen.setdefault((r["scene"], r["method"], int(r["seed"])),
                                {k: _num(r.get(k)) for k in ("tau_first", "tau_opt",
                                                              "tau_term", "coverage")})
    extra: dict[str, list[dict]] = {}
    for (_, m, _), rec in sorted(seen.items()):
        extra.setdefault(m, []).append(rec)
    return {f"{m} ({len(rs)} runs)": rs for m, rs in sorted(extra.items())}


class SceneProof(NamedTuple):
    """What a scene's proof needs, from the first frame on (see :func:`scene_proofs`)."""

    t_reach: float  # s: the flight to see the farthest must-see cell
    t_sweep: float  # s: the frames to cover the must-see cells
    must_see: float  # fractions of the map's cells, the first frame's included
    sufficient: float
    footprint: float


def scene_proofs(scenes: list[str], maps_dir: str) -> dict[str, SceneProof]:
    """Scene -> what no scout can beat (the must-see cells and the time to see them) and
    how much of the map two clairvoyant greedy proofs see (:func:`sufficient_set`, cells
    one by one, and :func:`footprint_proof_set`, camera squares along the paths it
    cuts), as fractions of all the map's cells (as coverage is)."""
    cfg = make_config()
    out = {}
    for spec in scenes:
        s = sp.load_scene(spec, maps_dir=maps_dir)
        g = s.grid
        p = PartialMap(g)
        p.reveal(*cfg.camera.window(*s.start, g.origin, g.resolution, g.shape))
        b = must_see_cells(p, s.start, s.goal, g.c_min)
        t_reach, t_sweep = time_lower_bound(b, p, s.start, cfg.camera.footprint,
                                            cfg.motion.v_max, cfg.motion.a_max,
                                            cfg.camera.frame_rate)
        enough = sufficient_set(p, b, s.start, s.goal, g.c_min) | p.explored
        side = int(round(cfg.camera.footprint / g.resolution))
        flown = footprint_proof_set(p, s.start, s.goal, g.c_min, side)
        out[spec] = SceneProof(t_reach, t_sweep, float((b.must_see | p.explored).mean()),
                               float(enough.mean()), float(flown.mean()))
    return out


def oracle_section(pairs: dict, scenes: list[str], maps_dir: str,
                   methods: list[str]) -> list[str]:
    """The oracle's tau_inf against the lower bound on any scout's, and each method's
    coverage against what a proof needs, per scene."""
    lb = scene_proofs(scenes, maps_dir)
    lines: list[str] = []
    lines += ["## The oracle against the best possible", "",
              "Lower bound on any scout's τ∞: the must-see cells (the optimal path and "
              "every cell whose bound stays below the optimum with all other cells "
              "known) must all be seen; `t_reach` = the flight to see the farthest, "
              "`t_sweep` = the frames needed to cover them all.", "",
              "| scene | seeds | oracle τ∞ [s] | t_reach [s] | t_sweep [s] | oracle / bound |",
              "|---|---|---|---|---|---|"]
    for s in scenes:
        ps = [v for k, v in pairs.items() if k[0] == s]
        t = mean([p["oracle"]["tau_term"] for p in ps])
        bound = max(lb[s].t_reach, lb[s].t_sweep)
        lines.append(f"| {s} | {len(ps)} | {t:.0f} | {lb[s].t_reach:.0f} | {lb[s].t_sweep:.0f} | "
                     f"{t / bound:.2f}× |" if bound > 0 else f"| {s} | {len(ps)} | {t:.0f} "
                     "| 0 | 0 | – |")
    lines += ["", "### How much of the map a proof needs", "",
              "Seen at the end, as a fraction of the map (the first frame included): the "
              "must-see cells; two proofs chosen greedily from the true map, each of "
              "which proves the optimum and neither minimal: `sufficient_set` (cells by "
              "their bound, one by one, no camera geometry) and `footprint_proof_set` "
              "(camera footprints along each cheaper optimistic path until none is left: "
              "what a clairvoyant scout cutting paths one by one would see, before any "
              "tour); and each method's coverage at termination (mean over seeds).", "",
              "| scene | must-see | sufficient set | footprint proof | "
              + " | ".join(f"{m} coverage" for m in methods) + " |",
              "|---|---|---|---|" + "---|" * len(methods)]
    for s in scenes:
        ps = [v for k, v in pairs.items() if k[0] == s]
        cov = [mean([p[m]["coverage"] for p in ps]) for m in methods]
        lines.append(f"| {s} | {100 * lb[s].must_see:.1f} % | {100 * lb[s].sufficient:.0f} % | "
                     f"{100 * lb[s].footprint:.0f} % | "
                     + " | ".join(f"{100 * c:.0f} %" for c in cov) + " |")
    cov = [mean([p[m]["coverage"] for p in pairs.values()]) for m in methods]
    lines.append(f"| mean over pairs | {100 * mean([lb[k[0]].must_see for k in pairs]):.1f} % | "
                 f"{100 * mean([lb[k[0]].sufficient for k in pairs]):.0f} % | "
                 f"{100 * mean([lb[k[0]].footprint for k in pairs]):.0f} % | "
                 + " | ".join(f"{100 * c:.0f} %" for c in cov) + " |")
    lines.append("")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", default="results/sweeps/proof")
    ap.add_argument("--maps-dir", default=str(HERE.parent.parent / "shared" / "data"
                                              / "scouting-ipp-maps"))
    ap.add_argument("--baselines", nargs="+",
                    default=["results/sweeps/paper_maps", "results/sweeps/table1"],
                    help="folders with the other methods' runs for the Table I layout")
    a = ap.parse_args(argv)
    folder = Path(a.folder)
    rows = read(folder)
    # path_aware and proof_aware are needed; the others are shown when the sweep has them.
    methods = [m for m in METHODS
               if m not in OPTIONAL or any(r["method"] == m for r in rows)]
    pairs = complete(rows, methods)
    scenes = sorted({k[0] for k in pairs}, key=lambda s: (not s.startswith("paper"), s))
    lines = ["# Proof-aware scouting (issue 10)", "",
             f"`python experiments/proof_report.py {' '.join(argv or sys.argv[1:])}`; "
             "times are simulated scout seconds, mean ± std over seeds; grid A* follower.",
             "Only (scene, seed) pairs that every method finished are counted.", ""]
    lines += coverage_of_config(folder, rows)
    procedural = {k: v for k, v in pairs.items() if not k[0].startswith("paper:")}
    paper = {k: v for k, v in pairs.items() if k[0].startswith("paper:")}
    lines += ratios(pairs, "All scenes", methods)
    lines += ratios(procedural, "Procedural scenes (held out: never used for tuning)",
                    methods)
    lines += ratios(paper, "The authors' maps 102/112/122", methods)
    if "oracle" in methods:
        lines += oracle_section(pairs, scenes, a.maps_dir, methods)
    # Table I layout, the proof study's own runs plus the other methods' (our defaults).
    for title, which in [("maps 102/112/122", TABLE1_MAPS),
                         ("maps 102/112/122 and the stand-ins mars:1, mars:2", TABLE1_ALL)]:
        t1 = {k: v for k, v in pairs.items() if k[0] in which}
        if not t1:
            continue
        lines += [f"## Table I layout: {title}", "",
                  f"{', '.join(methods)}: {len(t1)} scene-seed pairs of this "
                  "sweep; the other methods (our defaults) from "
                  f"{', '.join(a.baselines)}. The oracle knows the true map: a clairvoyant "
                  "limit, not a method.", ""]
        lines += table(t1, methods, baselines(a.baselines, which))
        lines.append("")
    lines += ["## Per scene", ""]
    for s in scenes:
        ps = {k: v for k, v in pairs.items() if k[0] == s}
        lines += [f"### {s} ({len(ps)} seeds)", ""] + table(ps, methods) + [""]
    write_text_atomic(folder / "summary.md", "\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
