"""Follower speed inside a scouting episode: sim/wall ratio, time per plan, plans per
episode and the split of wall time, per follower, on the authors' map_112.

Runs one path-aware episode per follower and seed (no budget: each runs to its verdict)
and prints one row per run plus a mean row per follower. The columns:

* ``ratio``: simulated scout seconds per wall second of the whole episode (the
  reference plans on the known map included);
* ``plans``: follower calls during the episode (optimistic + feasible), ``ms/plan`` the
  mean wall time of one;
* ``follow% ref% gains% tree% sense% other%``: the split of wall time between the
  follower's calls in the loop, its reference plans on the fully known map (plus the
  exact grid A* reference), the gain updates, the viewpoint tree, sensing and the rest;
* ``cost/exact``: final cost over the exact 8-connected optimum (grid A*).

``--log FILE`` also writes the runs in OMPL's benchmark log format, which
``ompl_benchmark_statistics.py FILE -d results.db`` turns into a database that Planner
Arena (plannerarena.org) reads: one experiment (the episodes on the scene), one
"planner" per follower, one run per episode. When OMPL's parser is installed the log is
parsed once to check it.

    nice -n 10 python experiments/bench_followers.py --maps-dir ../shared/data/scouting-ipp-maps \\
        --out results/bench/bench_followers.txt --log results/bench/bench_followers.log
"""

from __future__ import annotations

import argparse
import datetime as dt
import math
import os
import platform
import socket
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import scoutplan as sp

HERE = Path(__file__).resolve().parent
DEFAULT_MAPS = HERE.parent.parent / "shared" / "data" / "scouting-ipp-maps"
DEFAULT_FOLLOWERS = ["astar=grid_astar", "rrtstar=rrtstar,iterations=1000",
                     "prmstar=ompl_prmstar,iterations=16000", "ompl_rrtstar=ompl_rrtstar"]

_STATUSES = [s.name for s in sp.EpisodeStatus]
# Run properties of the benchmark log: (name as Planner Arena shows it, type, getter).
_PROPS: list[tuple[str, str, Any]] = [
    ("time", "REAL", lambda r: r.wall_time_s),
    ("solved", "BOOLEAN", lambda r: int(r.status.name in ("OPTIMAL", "INFEASIBLE"))),
    ("status", "ENUM", lambda r: _STATUSES.index(r.status.name)),
    ("sim time", "REAL", lambda r: r.sim_time_s),
    ("sim wall ratio", "REAL", lambda r: r.sim_time_s / r.wall_time_s),
    ("tau first", "REAL", lambda r: r.tau_first),
    ("tau opt", "REAL", lambda r: r.tau_opt),
    ("tau term", "REAL", lambda r: r.tau_term),
    ("best cost", "REAL", lambda r: r.follower_cost),
    ("cost ratio to exact", "REAL", lambda r: r.cost_ratio_to_exact),
    ("coverage", "REAL", lambda r: r.coverage),
    ("plans", "INTEGER", lambda r: int(_plans(r))),
    ("time per plan", "REAL", lambda r: r.timings["follower_s"] / max(_plans(r), 1)),
    ("follower time", "REAL", lambda r: r.timings["follower_s"]),
    ("reference time", "REAL", lambda r: r.timings["reference_s"]),
]


def _plans(r: sp.EpisodeResult) -> float:
    return r.timings["optimistic_plans"] + r.timings["feasible_plans"]


def _parse_follower(text: str) -> tuple[str, str, dict[str, Any]]:
    """``ID=PLUGIN[,key=value...]`` -> (id, plugin, options)."""
    ident, _, rest = text.partition("=")
    plugin, *opts = rest.split(",")
    options: dict[str, Any] = {}
    for o in opts:
        k, _, v = o.partition("=")
        try:
            options[k] = int(v)
        except ValueError:
            try:
                options[k] = float(v)
            except ValueError:
                options[k] = {"true": True, "false": False}.get(v.lower(), v)
    return ident, plugin, options


def _fmt(v: Any) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "inf" if isinstance(v, float) and math.isinf(v) else ""
    return f"{v:.6g}" if isinstance(v, float) else str(v)


def write_log(path: Path, scene: str, runs: dict[str, list[sp.EpisodeResult]],
              settings: dict[str, dict[str, Any]], seeds: list[int], total: float,
              started: str) -> None:
    """OMPL's benchmark log format (what ompl::tools::Benchmark::saveResultsToFile
    writes and ompl_benchmark_statistics.py parses)."""
    n = max((len(v) for v in runs.values()), default=0)
    lines = [
        f"scoutplan version {getattr(sp, '__version__', '0')}",
        f"Experiment {scene.replace(' ', '_')}_path_aware_episodes",
        "0 experiment properties",
        f"Running on {socket.gethostname()}",
        f"Starting at {started}",
        "<<<|",
        f"path-aware scouting episodes on {scene}, no budget; one run = one episode",
        "|>>>",
        "<<<|",
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores",
        "|>>>",
        f"{seeds[0] if seeds else 0} is the random seed",
        "0 seconds per run",
        "0 MB per run",
        f"{n} runs per planner",
        f"{total:.3f} seconds spent to collect the data",
        "1 enum types",
        "status|" + "|".join(_STATUSES),
        f"{len(runs)} planners",
    ]
    for ident, rs in runs.items():
        lines.append(f"scoutplan_{ident}")
        opts = settings[ident]
        lines.append(f"{len(opts)} common properties")
        lines += [f"{k} = {v}" for k, v in opts.items()]
        lines.append(f"{len(_PROPS)} properties for each run")
        lines += [f"{name} {kind}" for name, kind, _ in _PROPS]
        lines.append(f"{len(rs)} runs")
        for r in rs:
            lines.append("".join(f"{_fmt(get(r))}; " for _, _, get in _PROPS))
        lines.append(".")
    path.write_text("\n".join(lines) + "\n")


def _check_log(path: Path) -> str:
    try:
        from ompl import _benchmark_statistics as bs
    except ImportError:
        return "OMPL's log parser is not installed: log not checked"
    import contextlib
    import io
    import sqlite3

    with tempfile.TemporaryDirectory() as d:
        db = os.path.join(d, "b.db")
        with contextlib.redirect_stdout(io.StringIO()):
            bs.readBenchmarkLog(db, [str(path)], False)
        with sqlite3.connect(db) as c:
            nruns = c.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
            nplan = c.execute("SELECT COUNT(*) FROM plannerConfigs").fetchone()[0]
    return f"OMPL's ompl_benchmark_statistics parsed the log: {nplan} planners, {nruns} runs"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps-dir", default=os.environ.get("SCOUTPLAN_MAPS", DEFAULT_MAPS))
    ap.add_argument("--scene", default="paper:map_112")
    ap.add_argument("--followers", nargs="+", default=DEFAULT_FOLLOWERS,
                    help="ID=PLUGIN[,key=value...] (default: %(default)s)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--budget", type=float, default=None,
                    help="scout seconds per episode (default: none, run to the verdict)")
    ap.add_argument("--out", help="also write the printed table to this file")
    ap.add_argument("--log", help="also write the runs in OMPL's benchmark log format")
    a = ap.parse_args(argv)

    lines: list[str] = []

    def say(s: str = "") -> None:
        print(s, flush=True)
        lines.append(s)

    load0 = os.getloadavg()
    started = dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S")
    say(f"# follower speed in the loop, path_aware on {a.scene}, "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"python {platform.python_version()}")
    say(f"# command: python experiments/bench_followers.py {' '.join(argv or sys.argv[1:])}")
    followers = [_parse_follower(f) for f in a.followers]
    # Compile every kernel (numba caches them) and start the OMPL worker before timing
    # anything: a short episode per plugin on a tiny scene with small budgets.
    warm = sp.load_scene("mars:0?size=64x48")
    small = {"rrtstar": {"iterations": 100}, "ompl_prmstar": {"iterations": 300},
             "ompl_rrtstar": {"iterations": 100}}
    for _, plugin, _ in followers:
        sp.scout(warm, method="path_aware", follower=plugin,
                 follower_options=small.get(plugin, {}), seed=0, budget=10)
    scene = sp.load_scene(a.scene, maps_dir=a.maps_dir)
    hdr = (f"{'follower':9} {'seed':>4} {'status':10} {'sim_s':>6} {'wall_s':>7} "
           f"{'ratio':>6} {'plans':>5} {'ms/plan':>7} {'follow%':>7} {'ref%':>5} "
           f"{'gains%':>6} {'tree%':>5} {'sense%':>6} {'other%':>6} {'cost/exact':>10}")
    say(hdr)
    runs: dict[str, list[sp.EpisodeResult]] = {}
    t_all = time.perf_counter()
    for ident, plugin, opts in followers:
        runs[ident] = []
        for seed in a.seeds:
            # path_aware, as the committed results were measured (not the default
            # method, which changed with issue 29).
            r = sp.scout(scene, method="path_aware", follower=plugin, follower_options=opts,
                         seed=seed, budget=a.budget)
            runs[ident].append(r)
            tm, wall = r.timings, r.wall_time_s
            plans = _plans(r)
            parts = [tm["follower_s"], tm["reference_s"], tm["gains_s"], tm["tree_s"],
                     tm["sensing_s"]]
            other = wall - sum(parts)
            pct = [100 * p / wall for p in (*parts, other)]
            ratio = r.cost_ratio_to_exact
            say(f"{ident:9} {seed:>4} {r.status.name[:10]:10} {r.sim_time_s:>6.0f} "
                f"{wall:>7.1f} {r.sim_time_s / wall:>6.1f} {plans:>5.0f} "
                f"{1000 * tm['follower_s'] / max(plans, 1):>7.0f} "
                + " ".join(f"{p:>{w}.0f}" for p, w in zip(pct, (7, 5, 6, 5, 6, 6),
                                                           strict=True))
                + f" {ratio if ratio is not None else math.inf:>10.4f}")
    total = time.perf_counter() - t_all
    say("")
    say("mean per follower (sim/wall over the summed times of its runs):")
    for ident, rs in runs.items():
        sim = sum(r.sim_time_s for r in rs)
        wall = sum(r.wall_time_s for r in rs)
        plans = [_plans(r) for r in rs]
        ms = 1000 * sum(r.timings["follower_s"] for r in rs) / max(sum(plans), 1)
        ratios = [r.cost_ratio_to_exact for r in rs if r.cost_ratio_to_exact is not None]
        status = ", ".join(f"{s} {sum(r.status.name == s for r in rs)}"
                           for s in _STATUSES if any(r.status.name == s for r in rs))
        say(f"  {ident:9} sim/wall {sim / wall:6.1f}x  plans/episode "
            f"{statistics.mean(plans):5.1f}  ms/plan {ms:6.0f}  cost/exact "
            f"{(max(ratios) if ratios else math.inf):.4f} (worst)  {status}")
    load1 = os.getloadavg()
    say(f"load average (1, 5, 15 min) at start {tuple(round(x, 2) for x in load0)}, at end "
        f"{tuple(round(x, 2) for x in load1)} on {os.cpu_count()} CPUs")
    if a.log:
        settings = {ident: {"plugin": plugin, **opts} for ident, plugin, opts in followers}
        write_log(Path(a.log), a.scene, runs, settings, a.seeds, total, started)
        say(f"wrote {a.log} (OMPL benchmark log format); {_check_log(Path(a.log))}")
    if a.out:
        Path(a.out).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
