"""How an episode's cost grows with the map: procedural scenes at several sizes.

Each run (size, seed, code, method) is one episode of a scout method (``--methods``,
default ``path_aware``) + ``grid_astar`` on
``mars:1?size=WxH`` at the authors' 0.5 m/cell, in a fresh subprocess, so that its peak
memory (``ru_maxrss``, which includes the interpreter and the compiled kernels) is its
own. The child first runs a small episode of the same method and follower
(``mars:1?size=160x120``: a first path, then a proof phase) so that compiling, or
loading from numba's cache, the kernels the timed episode calls is not timed (a
path_aware episode on a 64 x 48 map, the warm-up before stop 37, left about 13 of
anytime's and grid A*'s kernels to the timed episode: 0.06-0.18 s, 7-11 % of its wall
time at 640 x 480). Printed per
run: simulated flight time over wall time (the real-time factor) and over CPU time, wall
time per camera frame, peak memory, the split of wall time (the episode's
``timings``), and grid A*'s hint fields: their seconds of work in the worker thread and
the share of the wall time the frames waited for them (the follower's share includes
those waits).

``--replan step`` runs this checkout's episodes with the scout option ``replan="step"``
(the follower re-plans at the scout's planning steps instead of at every frame; the
verdicts keep their guarantees, and come at the end of the flight in which they became
possible), recorded as code ``step``; ``--replan hold`` with per-frame re-planning
(code ``hold``). The default, ``replan="auto"``, is "step" on maps of more than
``scoutplan.core.episode.AUTO_STEP_CELLS`` cells (2**21: so at 2560 x 1920) and "hold" on
smaller ones; each record of this checkout notes the mode it ran (``replan``). The
printout gives the speed-up of a run re-planned per step over the per-frame run of the
same size and seed (code ``hold``, else ``new`` or ``ref`` when they re-planned per
frame), and both episodes' tau_inf. ``--replan hold --ref .`` compares the two in the
same run.

``--ref PATH`` also runs every episode with the code of another checkout (e.g. a
worktree of main before a change), with that checkout's own ``.venv/bin/python`` (an
editable install there; without one, the checkout is put first on ``PYTHONPATH``),
alternating with this checkout's runs, so that the two are compared under the same
machine load (the machine these figures come from is shared: compare the ratios, not
the absolute times). ``--together`` runs the two at the same time instead, one per
core: for long episodes, where load changes between two runs in a row.

``--repeat N`` runs every (size, seed, method, code) N times, the methods of one size
and seed one after another in each round, and ends the printout with each method's
real-time factor over all its runs (median, lowest, highest) and the median of its
same-round ratios to path_aware's: a single short episode's timing scatters with the
load of this shared machine, by 2x between runs, and the median is the figure to read.

Results are appended to ``--out`` (JSON lines) as they come, and runs already there are
skipped: an interrupted benchmark resumes where it stopped. Print the table of a saved
file with ``--table``; plot it with ``experiments/plot_scale.py``.

    python experiments/bench_scale.py --out results/scale/auto_step.jsonl \\
        --runs 640x480:0,1 1280x960:0,1 2560x1920:0 --ref ../wt-before
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

DEFAULT_RUNS = ["640x480:0,1", "1280x960:0,1", "2560x1920:0,1"]
_MODES = ("hold", "step")  # --replan modes other than auto, each its own code
PARTS = ["follower_s", "gains_s", "tree_s", "sensing_s", "reference_s"]


def _child(size: str, seed: int, budget: float | None, replan: str,
           method: str = "path_aware") -> None:
    """Run one episode here and print its record as one JSON line on stdout."""
    import scoutplan as sp

    # Warm up with the measured method, so that its kernels are compiled (or loaded).
    sp.scout(sp.load_scene("mars:1?size=160x120"), method=method, follower="grid_astar",
             seed=0)
    scene = sp.load_scene(f"mars:1?size={size}")
    opts = {} if replan == "auto" else {"replan": replan}  # the ref may predate the option
    try:  # the mode "auto" resolves to (a ref may predate replan_mode: then per frame)
        from scoutplan.core.episode import replan_mode
        mode = replan_mode(replan, True, scene.grid.cost.size)
    except ImportError:
        mode = "hold" if replan == "auto" else replan
    w0, c0 = time.perf_counter(), time.process_time()
    r = sp.scout(scene, method=method, follower="grid_astar", seed=seed, budget=budget,
                 **opts)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    h, w = scene.grid.shape
    print(json.dumps({
        "size": size, "cells": h * w, "seed": seed, "budget": budget, "method": method,
        "status": r.status.name,
        "sim_s": r.sim_time_s, "wall_s": wall, "cpu_s": cpu, "frames": len(r.frames),
        "timings": r.timings, "tau_term": r.tau_term, "coverage": r.coverage, "replan": mode,
        "maxrss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
    }))


def _run(size: str, seed: int, code: str, ref: str | None, budget: float | None,
         method: str = "path_aware") -> dict:
    env = dict(os.environ)
    python = sys.executable
    if code == "ref":
        own = Path(ref) / ".venv" / "bin" / "python"
        if own.exists():
            python = str(own)
        else:
            env["PYTHONPATH"] = os.pathsep.join(filter(None, [ref, env.get("PYTHONPATH")]))
    out = subprocess.run(
        [python, os.path.abspath(__file__), "--child", size, str(seed),
         "none" if budget is None else repr(budget), code if code in _MODES else "auto",
         method],
        env=env, capture_output=True, text=True, check=False,
    )
    if out.returncode != 0:
        raise RuntimeError(f"{size} seed {seed} ({code}) failed: {out.stderr.strip()[-500:]}")
    rec = json.loads(out.stdout.strip().splitlines()[-1])
    rec["code"] = code
    return rec


def _parse_runs(items: list[str]) -> list[tuple[str, int]]:
    runs = []
    for item in items:
        size, _, seeds = item.partition(":")
        w, _, h = size.partition("x")
        if not (w.isdigit() and h.isdigit() and seeds):
            raise SystemExit(f"bench_scale: bad run {item!r} (want WxH:SEED[,SEED...])")
        runs += [(size, int(s)) for s in seeds.split(",")]
    return runs


def _load(path: Path) -> list[dict]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def table(records: list[dict]) -> str:
    """The printout: one line per run, then the same-run ratios against ``ref``."""
    lines = [f"{'size':>10} {'cells':>9} {'seed':>4} {'code':>4} {'method':>11} "
             f"{'budget':>6} {'status':>8} "
             f"{'sim s':>7} {'wall s':>8} {'cpu s':>8} {'sim/wall':>8} {'sim/cpu':>8} "
             f"{'ms/frame':>8} {'peak MiB':>8}  wall split (follower/gains/tree/sensing/ref %)"
             "  hint fields: s in all / % of wall waited for"]
    for r in records:
        t = r["timings"]
        parts = "/".join(f"{100 * t.get(p, 0.0) / r['wall_s']:.0f}" for p in PARTS)
        lines.append(
            f"{r['size']:>10} {r['cells']:>9} {r['seed']:>4} {r['code']:>4} "
            f"{_method(r):>11} "
            f"{'-' if r.get('budget') is None else format(r['budget'], 'g'):>6} "
            f"{r['status'][:8]:>8} {r['sim_s']:7.1f} {r['wall_s']:8.1f} {r['cpu_s']:8.1f} "
            f"{r['sim_s'] / r['wall_s']:8.1f} {r['sim_s'] / r['cpu_s']:8.1f} "
            f"{1000 * r['wall_s'] / r['frames']:8.2f} {r['maxrss_mib']:8.0f}  {parts:22s}"
            f"  {_fields(t, r['wall_s'])}")
    pairs = {}
    for r in records:  # the --ref and --replan comparisons: path_aware's runs
        if _method(r) == "path_aware":
            pairs.setdefault((r["size"], r["seed"], r.get("budget")), {})[r["code"]] = r
    ratio_lines, step_lines = [], []
    for (size, seed, budget), p in pairs.items():
        upto = "" if budget is None else f" (first {budget:g} s)"
        frame = next((r for r in (p.get(c) for c in ("hold", "new", "ref"))
                      if r is not None and _mode(r) != "step"), None)
        stepped = next((r for r in (p.get(c) for c in ("step", "new", "ref"))
                        if r is not None and _mode(r) == "step"), None)
        # (new re-planned per step against another checkout's ref: the ratio line below)
        if frame is not None and stepped is not None and not (
                frame is p.get("ref") and stepped is p.get("new")):
            n, s_ = frame, stepped
            step_lines.append(
                f"{size:>10} seed {seed}{upto}: per-frame/step cpu "
                f"{n['cpu_s'] / s_['cpu_s']:.2f}x, wall {n['wall_s'] / s_['wall_s']:.2f}x; "
                f"tau_inf {_tau(n)} vs {_tau(s_)}, coverage {n['coverage']:.3f} vs "
                f"{s_['coverage']:.3f}")
        if "new" in p and "ref" in p:
            n, o = p["new"], p["ref"]
            same = "same episode" if (n["sim_s"], n["frames"], n["status"]) == (
                o["sim_s"], o["frames"], o["status"]) else "EPISODES DIFFER"
            if _mode(n) != _mode(o):
                same = f"replan {_mode(n)} here against {_mode(o)}: {same.lower()}"
            ratio_lines.append(
                f"{size:>10} seed {seed}{upto}: ref/new wall {o['wall_s'] / n['wall_s']:.2f}x, "
                f"cpu {o['cpu_s'] / n['cpu_s']:.2f}x ({same})")
    if ratio_lines:
        lines += ["", "speed-up of this code over --ref, same run:"] + ratio_lines
        lines += _mean_ratios(pairs)
    method_lines = _method_lines(records)
    if method_lines:
        lines += ["", "methods in the same run (this code): sim/wall, their ratio to "
                  "path_aware's, peak memory"] + method_lines
    summary = _repeat_lines(records)
    if summary:
        lines += ["", "over all runs of this code (seeds and --repeat rounds): sim/wall "
                  "median [lowest, highest], and the median ratio to path_aware's of the "
                  "same round"] + summary
    if step_lines:
        lines += ["", "speed-up of replan=step over per-frame re-planning (this code; "
                  "the episodes differ: verdicts wait for the end of a flight):"] + step_lines
    return "\n".join(lines)


def _method(r: dict) -> str:
    """The run's scout method (records from before ``--methods`` ran path_aware)."""
    return r.get("method", "path_aware")


def _method_lines(records: list[dict]) -> list[str]:
    """Per (size, seed, budget, code) run with several methods: each method's real-time
    factor beside path_aware's of the same run, and its peak memory."""
    groups: dict[tuple, dict[str, dict]] = {}
    for r in records:
        groups.setdefault((r["size"], r["seed"], r.get("budget"), r["code"],
                           r.get("repeat", 0)), {})[_method(r)] = r
    out = []
    for (size, seed, _, code, k), g in groups.items():
        if len(g) < 2:
            continue
        ref = g.get("path_aware")
        parts = []
        for m, r in g.items():
            rt = r["sim_s"] / r["wall_s"]
            rel = "" if ref is None or m == "path_aware" else \
                f" ({rt / (ref['sim_s'] / ref['wall_s']):.2f}x path_aware's)"
            parts.append(f"{m} {rt:.0f}x{rel}, tau_inf {_tau(r)}, {r['maxrss_mib']:.0f} MiB")
        again = f" round {k}" if k else ""
        out.append(f"{size:>10} seed {seed} {code}{again}: " + "; ".join(parts))
    return out


def _repeat_lines(records: list[dict]) -> list[str]:
    """Per size and method (this code, whole episodes) with more than one run: the
    real-time factor's median, lowest and highest, and the median of its ratios to
    path_aware's in the same (seed, round)."""
    factors: dict[tuple[str, str], list[float]] = {}
    ratios: dict[tuple[str, str], list[float]] = {}
    rounds: dict[tuple, dict[str, float]] = {}
    for r in records:
        if r["code"] == "ref" or r.get("budget") is not None:
            continue
        rt = r["sim_s"] / r["wall_s"]
        factors.setdefault((r["size"], _method(r)), []).append(rt)
        rounds.setdefault((r["size"], r["seed"], r["code"], r.get("repeat", 0)), {})[
            _method(r)] = rt
    for (size, *_), g in rounds.items():
        if "path_aware" in g:
            for m, rt in g.items():
                ratios.setdefault((size, m), []).append(rt / g["path_aware"])
    out = []
    for (size, m), fs in factors.items():
        if len(fs) < 2:
            continue
        rel = ratios.get((size, m))
        rel_s = "" if m == "path_aware" or not rel else \
            f", {statistics.median(rel):.2f}x path_aware's"
        out.append(f"{size:>10} {m:>11}: {len(fs)} runs, {statistics.median(fs):.0f}x "
                   f"[{min(fs):.0f}x, {max(fs):.0f}x]{rel_s}")
    return out


def _in_round(rec: dict, k: int) -> dict:
    """The record of round ``k`` of ``--repeat`` (round 0 carries no key: the records of
    a run without ``--repeat``)."""
    return {**rec, "repeat": k} if k else rec


def _append(path: Path, records: list[dict]) -> None:
    with path.open("a") as f:
        f.writelines(json.dumps(rec) + "\n" for rec in records)


def _mean_ratios(pairs: dict) -> list[str]:
    """Per size with several (new, ref) pairs: the geometric mean of their ratios, the
    figure to read when single short runs scatter by more than the change."""
    by_size: dict[str, list[tuple[float, float]]] = {}
    for (size, _, budget), p in pairs.items():
        if budget is None and "new" in p and "ref" in p:
            n, o = p["new"], p["ref"]
            by_size.setdefault(size, []).append((o["wall_s"] / n["wall_s"],
                                                 o["cpu_s"] / n["cpu_s"]))
    out = []
    for size, rs in by_size.items():
        if len(rs) > 1:
            wall = statistics.geometric_mean(w for w, _ in rs)
            cpu = statistics.geometric_mean(c for _, c in rs)
            out.append(f"{size:>10} geometric mean over {len(rs)} seeds: ref/new wall "
                       f"{wall:.2f}x, cpu {cpu:.2f}x")
    return out


def _fields(t: dict, wall: float) -> str:
    """Grid A*'s hint fields: their seconds of work (a worker thread's, beside the
    frames) and the share of the wall time the queries waited for them ('-' in records
    of code that did not count them)."""
    if "hint_wait_s" not in t:
        return "-"
    return f"{t['hint_field_s']:.1f} s / {100 * t['hint_wait_s'] / wall:.0f} %"


def _mode(r: dict) -> str:
    """How a run re-planned: its record says so; older records re-planned per frame
    unless their code is ``step``."""
    return r.get("replan") or ("step" if r["code"] == "step" else "hold")


def _tau(r: dict) -> str:
    t = r.get("tau_term")
    return "-" if t is None else f"{t:.2f} s"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    # --child SIZE SEED [BUDGET [REPLAN [METHOD]]]
    ap.add_argument("--child", nargs="+", help=argparse.SUPPRESS)
    ap.add_argument("--budget", type=float, default=None,
                    help="simulated seconds per episode (default: to the verdict); a "
                         "budgeted run measures the first part of the episode only")
    ap.add_argument("--runs", nargs="*", default=DEFAULT_RUNS,
                    help="WxH:SEED[,SEED...] items (default: %(default)s)")
    ap.add_argument("--ref", default=None, help="checkout of the code to compare with")
    ap.add_argument("--out", default="bench_scale.jsonl", help="JSON lines, appended")
    ap.add_argument("--table", action="store_true", help="only print the table of --out")
    ap.add_argument("--replan", choices=["auto", *_MODES], default="auto",
                    help="step / hold: this checkout's runs re-plan at planning steps / at "
                         "every frame (code 'step' / 'hold'); auto: the scout's default")
    ap.add_argument("--methods", nargs="+", default=["path_aware"],
                    help="scout methods, each run per size and seed (default: %(default)s)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="rounds: every run this many times (default: %(default)s)")
    ap.add_argument("--together", action="store_true",
                    help="with --ref: run the two codes of a run at the same time, one per "
                         "core, so that both see the same load (for long runs)")
    a = ap.parse_args()
    if a.child:
        size, seed, *rest = a.child
        budget = rest[0] if rest else "none"
        replan = rest[1] if len(rest) > 1 else "auto"
        method = rest[2] if len(rest) > 2 else "path_aware"
        _child(size, int(seed), None if budget == "none" else float(budget), replan, method)
        return 0
    out = Path(a.out)
    if a.table:
        print(table(_load(out)))
        return 0
    if a.ref is not None and not (Path(a.ref) / "scoutplan").is_dir():
        print(f"bench_scale: --ref {a.ref!r} is not a checkout (no scoutplan/ in it)",
              file=sys.stderr)
        return 2
    runs = _parse_runs(a.runs)
    if a.budget is not None and not a.budget > 0:
        print(f"bench_scale: --budget must be > 0, got {a.budget}", file=sys.stderr)
        return 2
    if a.repeat < 1:
        print(f"bench_scale: --repeat must be >= 1, got {a.repeat}", file=sys.stderr)
        return 2
    done = {(r["size"], r["seed"], r["code"], r.get("budget"), _method(r),
             r.get("repeat", 0)) for r in _load(out)}
    out.parent.mkdir(parents=True, exist_ok=True)
    own = a.replan if a.replan in _MODES else "new"
    codes = [own, "ref"] if a.ref else [own]
    for k, (size, seed), method in ((k, r, m) for k in range(a.repeat) for r in runs
                                    for m in a.methods):
        todo = [c for c in codes if (size, seed, c, a.budget, method, k) not in done]
        if not todo:
            continue
        again = f" round {k}" if a.repeat > 1 else ""
        print(f"bench_scale: {size} seed {seed} {method}{again} ({', '.join(todo)}"
              f"{' together' if a.together else ''}) ...", file=sys.stderr, flush=True)
        if a.together:
            with ThreadPoolExecutor(len(todo)) as pool:
                futures = [pool.submit(_run, size, seed, c, a.ref, a.budget, method)
                           for c in todo]
                _append(out, [_in_round(f.result(), k) for f in futures])
        else:  # each record as it comes: an interrupted run resumes there
            for c in todo:
                _append(out, [_in_round(_run(size, seed, c, a.ref, a.budget, method), k)])
    print(table(_load(out)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
