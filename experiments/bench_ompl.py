"""Benchmark the OMPL followers and print the figures of issue 3.

Parts (``--parts``, default all):

``guard``   zygote start-up, per-call overhead of the guarded worker vs in-process, and
            OMPL's own PRMstar.solve deadlock contained by the guard.
``disc``    OMPL's optimal-planning demo on a cost map: 200 m square at 0.5 m/cell, disc
            obstacle of radius 50 m at the centre, uniform cost, start and goal in the
            corner cells; both planners with ``time_limit=5``; analytic optimum
            1.503559 x side (exact corners) and the optimum for the cell-centre ends.
``map112``  the authors' map_112 at 0.5 m/cell with 10 s: RRT* and PRM* against the
            8-connected grid A* cost; RRT* throughput (radius vs k-nearest rewiring,
            informed); PRM* anytime curve (same seed, growing milestone budgets; each
            roadmap is a prefix of the next); the data of the convergence plot.
``reuse``   a scout-like sequence of maps on map_112 (cells revealed around a moving
            scout; each step plans on the feasible map, unknown = blocked, and on the
            optimistic map, unknown = c_min): PRM* per-plan time with the roadmap reused
            vs rebuilt every call (same seed and milestone budget, so the same roadmap).

Writes every measured number to ``--out`` (JSON; default results/ompl/ompl_bench.json), which
experiments/plot_convergence.py reads. Run from the repository root::

    .venv/bin/python experiments/bench_ompl.py --out results/ompl/ompl_bench.json
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import scoutplan as sp  # noqa: E402
from scoutplan.maps.io import load_authors_map  # noqa: E402
from scoutplan.planners import ompl_base  # noqa: E402

DEFAULT_MAPS = REPO.parent / "shared" / "data" / "scouting-ipp-maps"
DISC_REF = 1.503559  # OMPL demos/OptimalPlanning.py: unit square, disc r = 0.25


def _say(*a: Any) -> None:
    print(*a, flush=True)


def _ratio(a: float, b: float) -> float:
    return a / b if math.isfinite(a) and b > 0 else math.inf


# -- guard ------------------------------------------------------------------------------
def part_guard(m112: Any) -> dict[str, Any]:
    _say("\n== guard: worker process per call ==")
    ompl_base._shutdown_zygote()
    t = time.perf_counter()
    ompl_base.run_guarded("math:sqrt", (2.0,), 60.0)
    start_up = time.perf_counter() - t
    trivial = []
    for _ in range(20):
        t = time.perf_counter()
        ompl_base.run_guarded("math:sqrt", (2.0,), 60.0)
        trivial.append(time.perf_counter() - t)
    g, s, e = m112.grid, m112.start, m112.goal
    per_call = {}
    for guard in ("subprocess", "inline"):
        f = sp.make_follower("ompl_rrtstar", iterations=200, seed=0, guard=guard)
        f.plan(g, s, e)
        times = []
        for _ in range(10):
            r = f.plan(g, s, e)
            times.append(r.planning_time)
        per_call[guard] = statistics.median(times)
    payload = {
        "cost": g.cost,
        "traversable": g.traversable,
        "resolution": g.resolution,
        "origin": g.origin,
        "start": s,
        "goal": e,
        "time_limit": 0.5,
    }
    t = time.perf_counter()
    hang = ompl_base.run_guarded("scoutplan.planners.ompl_prmstar:native_solve_job",
                                 (payload,), 2.0)
    hang_s = time.perf_counter() - t
    out = {
        "zygote_start_s": start_up,
        "trivial_call_median_s": statistics.median(trivial),
        "rrtstar_200_iterations_map112_median_s": per_call,
        "guard_overhead_s": per_call["subprocess"] - per_call["inline"],
        "native_prmstar_solve": {
            "status": hang.status,
            "detail": hang.detail,
            "returned_after_s": hang_s,
            "guard_timeout_s": 2.0,
        },
    }
    _say(f"zygote start-up (python+numba+ompl, warm kernels): {start_up:.2f} s")
    _say(
        f"guarded trivial call (fork + round trip): median "
        f"{1e3 * out['trivial_call_median_s']:.1f} ms"
    )
    _say(
        f"RRT* 200 iterations on map_112, median plan time: subprocess "
        f"{1e3 * per_call['subprocess']:.1f} ms, inline {1e3 * per_call['inline']:.1f} ms "
        f"-> guard overhead {1e3 * out['guard_overhead_s']:.1f} ms per call "
        "(map sent to the worker: 2.7 MB)"
    )
    _say(
        f"OMPL PRMstar.solve(0.5 s) with Python callbacks under a 2 s guard: "
        f"{hang.status} ({hang.detail}), returned after {hang_s:.2f} s"
    )
    return out


# -- disc -------------------------------------------------------------------------------
def disc_map(side: float = 200.0, r: float = 0.5, radius: float = 50.0):
    n = int(round(side / r))
    c = (np.arange(n) + 0.5) * r
    x, y = np.meshgrid(c, c)
    trav = np.hypot(x - side / 2, y - side / 2) > radius
    m = sp.GridMap(np.ones((n, n)), trav, resolution=r)
    start, goal = (r / 2, r / 2), (side - r / 2, side - r / 2)
    d = math.dist(start, (side / 2, side / 2))
    opt_ends = 2 * math.sqrt(d * d - radius**2) + radius * (math.pi - 2 * math.acos(radius / d))
    return m, start, goal, DISC_REF * side, opt_ends


def part_disc(seeds: list[int], time_limit: float) -> dict[str, Any]:
    _say(
        f"\n== disc demo: 200 m square, 0.5 m/cell, disc r = 50 m, time_limit = {time_limit:g} s =="
    )
    m, start, goal, ref, opt_ends = disc_map()
    a = sp.make_follower("grid_astar").plan(m, start, goal)
    _say(
        f"analytic optimum 1.503559 x 200 = {ref:.3f} m (exact corners); "
        f"for the cell-centre ends {start} -> {goal}: {opt_ends:.3f} m"
    )
    _say(f"grid A* (8-connected): {a.cost:.3f} = {a.cost / ref:.4f} x ref")
    rows = []
    _say(
        f"{'planner':14s} {'seed':>4s} {'cost':>9s} {'/ref':>7s} {'/opt_ends':>9s} "
        f"{'raw/ref':>8s} {'plan s':>7s}  size"
    )
    for name in ("ompl_rrtstar", "ompl_prmstar"):
        for seed in seeds:
            r = sp.make_follower(name, time_limit=time_limit, seed=seed).plan(m, start, goal)
            raw = r.info.get("ompl_cost", r.info.get("graph_cost", math.inf))
            size = r.info.get("iterations", r.info.get("milestones"))
            row = {
                "planner": name,
                "seed": seed,
                "cost": r.cost,
                "raw_cost": raw,
                "ratio_ref": _ratio(r.cost, ref),
                "ratio_opt_ends": _ratio(r.cost, opt_ends),
                "raw_ratio_ref": _ratio(raw, ref),
                "plan_time_s": r.planning_time,
                "size": size,
            }
            rows.append(row)
            _say(
                f"{name:14s} {seed:4d} {r.cost:9.3f} {row['ratio_ref']:7.4f} "
                f"{row['ratio_opt_ends']:9.4f} {row['raw_ratio_ref']:8.4f} "
                f"{r.planning_time:7.2f}  {size}"
            )
    return {
        "ref": ref,
        "opt_cell_centre_ends": opt_ends,
        "grid_astar": a.cost,
        "time_limit": time_limit,
        "runs": rows,
    }


# -- map_112 ----------------------------------------------------------------------------
def part_map112(
    m112: Any, seeds: list[int], time_limit: float, prm_budgets: list[int]
) -> dict[str, Any]:
    g, s, e = m112.grid, m112.start, m112.goal
    _say(f"\n== map_112 at 0.5 m/cell (640x480), {s} -> {e}, time_limit = {time_limit:g} s ==")
    a = sp.make_follower("grid_astar").plan(g, s, e)
    astar = a.cost
    _say(f"grid A* 8-connected: {astar:.2f} (cost*m), {1e3 * a.planning_time:.0f} ms")
    _say(
        f"authors' figures x8 (0.0625 -> 0.5 m/cell): grid graph {2692.22 * 8:.0f} "
        f"({2692.22 * 8 / astar:.3f} x A*), their C++ RRT* {2459.78 * 8:.0f} "
        f"({2459.78 * 8 / astar:.3f} x A*)"
    )
    out: dict[str, Any] = {
        "grid_astar": astar,
        "time_limit": time_limit,
        "rrtstar": [],
        "prmstar": [],
        "rrtstar_variants": [],
        "prmstar_anytime": [],
    }
    _say(
        f"{'planner':14s} {'seed':>4s} {'cost/A*':>8s} {'raw/A*':>7s} {'plan s':>7s} "
        f"{'1st sol s':>9s} {'iter/s':>7s} {'vert/s':>7s}"
    )
    for seed in seeds:
        r = sp.make_follower("ompl_rrtstar", time_limit=time_limit, seed=seed).plan(g, s, e)
        i = r.info
        row = {
            "seed": seed,
            "cost": r.cost,
            "ratio": _ratio(r.cost, astar),
            "raw_cost": i["ompl_cost"],
            "raw_ratio": _ratio(i["ompl_cost"], astar),
            "plan_time_s": r.planning_time,
            "first_solution_s": i["first_solution_time"],
            "iterations": i["iterations"],
            "tree_size": i["tree_size"],
            "solve_time_s": i["solve_time"],
            "trace": i["trace"],
        }
        out["rrtstar"].append(row)
        _say(
            f"{'ompl_rrtstar':14s} {seed:4d} {row['ratio']:8.4f} {row['raw_ratio']:7.4f} "
            f"{r.planning_time:7.2f} {i['first_solution_time'] or math.nan:9.2f} "
            f"{i['iterations'] / i['solve_time']:7.0f} {i['tree_size'] / i['solve_time']:7.0f}"
        )
    for seed in seeds:
        r = sp.make_follower("ompl_prmstar", time_limit=time_limit, seed=seed).plan(g, s, e)
        i = r.info
        row = {
            "seed": seed,
            "cost": r.cost,
            "ratio": _ratio(r.cost, astar),
            "raw_cost": i["graph_cost"],
            "raw_ratio": _ratio(i["graph_cost"], astar),
            "plan_time_s": r.planning_time,
            "milestones": i["milestones"],
            "edges": i["edges"],
            "build": i["build"],
            "weights_time_s": i["weights_time"],
            "query_time_s": i["query_time"],
        }
        out["prmstar"].append(row)
        b = i["build"]
        _say(
            f"{'ompl_prmstar':14s} {seed:4d} {row['ratio']:8.4f} {row['raw_ratio']:7.4f} "
            f"{r.planning_time:7.2f}   milestones {i['milestones']}, edges {i['edges']}: "
            f"grow {b['grow_time']:.2f} s, copy {b['copy_time']:.2f} s, index "
            f"{b['index_time']:.2f} s, weights {i['weights_time']:.2f} s, query "
            f"{1e3 * i['query_time']:.0f} ms"
        )
    _say("RRT* variants (seed 0):")
    for kw in ({"use_k_nearest": True}, {"informed": True}):
        r = sp.make_follower("ompl_rrtstar", time_limit=time_limit, seed=seeds[0], **kw).plan(
            g, s, e
        )
        i = r.info
        row = {
            "options": kw,
            "cost": r.cost,
            "ratio": _ratio(r.cost, astar),
            "raw_ratio": _ratio(i["ompl_cost"], astar),
            "first_solution_s": i["first_solution_time"],
            "iterations": i["iterations"],
            "tree_size": i["tree_size"],
            "solve_time_s": i["solve_time"],
            "trace": i["trace"],
        }
        out["rrtstar_variants"].append(row)
        _say(
            f"  {kw}: cost {row['ratio']:.4f} x A* (raw {row['raw_ratio']:.4f}), first "
            f"solution {i['first_solution_time'] or math.nan:.2f} s, "
            f"{i['iterations'] / i['solve_time']:.0f} iterations/s, "
            f"{i['tree_size'] / i['solve_time']:.0f} vertices/s"
        )
    _say("PRM* anytime curve (one seed per row, milestone budgets; plan time includes the build):")
    for seed in seeds:
        pts = []
        for n in prm_budgets:
            r = sp.make_follower(
                "ompl_prmstar", iterations=n, seed=seed, max_milestones=max(prm_budgets)
            ).plan(g, s, e)
            pts.append(
                {
                    "milestones": n,
                    "plan_time_s": r.planning_time,
                    "cost": r.cost,
                    "raw_cost": r.info.get("graph_cost", math.inf),
                }
            )
        out["prmstar_anytime"].append({"seed": seed, "points": pts})
        _say(
            f"  seed {seed}: "
            + ", ".join(
                f"{p['milestones']}: {p['plan_time_s']:.1f} s {_ratio(p['raw_cost'], astar):.3f}"
                f"/{_ratio(p['cost'], astar):.3f}"
                for p in pts
            )
            + "  (raw/simplified x A*)"
        )
    return out


# -- reuse ------------------------------------------------------------------------------
def scout_maps(m112: Any, steps: int, radius_cells: int = 40) -> list[tuple[str, Any]]:
    """Feasible and optimistic maps as a scout flies along the grid A* optimum.

    At each step an 80x80-cell footprint around the scout's next point is revealed (the
    paper's camera); the goal's surroundings are known from the start.
    """
    g = m112.grid
    h, w = g.shape
    route = sp.make_follower("grid_astar").plan(g, m112.start, m112.goal).path
    known = np.zeros((h, w), dtype=bool)
    gi, gj = g.cell_of(*m112.goal)
    known[gi - 2 : gi + 3, gj - 2 : gj + 3] = True
    maps = []
    for k in range(steps):
        x, y = route[round(k * (len(route) - 1) / max(steps - 1, 1))]
        ci, cj = g.cell_of(x, y)
        known[
            max(ci - radius_cells, 0) : ci + radius_cells,
            max(cj - radius_cells, 0) : cj + radius_cells,
        ] = True
        feasible = g.replace(
            cost=np.where(known & g.traversable, g.cost, 1.0), traversable=known & g.traversable
        )
        optimistic = g.replace(
            cost=np.where(known, np.where(g.traversable, g.cost, 1.0), g.c_min),
            traversable=np.where(known, g.traversable, True),
        )
        maps += [(f"step{k}:feasible", feasible), (f"step{k}:optimistic", optimistic)]
    return maps


def part_reuse(m112: Any, steps: int, milestones: int, seed: int) -> dict[str, Any]:
    _say(
        f"\n== PRM* roadmap reuse vs rebuild: {steps} scout steps x (feasible, "
        f"optimistic), {milestones} milestones, seed {seed} =="
    )
    maps = scout_maps(m112, steps)
    s, e = m112.start, m112.goal
    reuse = sp.make_follower("ompl_prmstar", iterations=milestones, seed=seed)
    rebuild = sp.make_follower("ompl_prmstar", iterations=milestones, seed=seed, reuse=False)
    rows = []
    for label, m in maps:
        a = reuse.plan(m, s, e)
        b = rebuild.plan(m, s, e)
        same = a.status == b.status and np.array_equal(a.path, b.path)
        rows.append(
            {
                "map": label,
                "reuse_s": a.planning_time,
                "rebuild_s": b.planning_time,
                "status": a.status.name,
                "cost": a.cost,
                "identical": bool(same),
                "reused": a.info.get("roadmap_reused"),
                "changed_cells": a.info.get("changed_cells"),
                "reweighted_edges": a.info.get("reweighted_edges"),
                "edges": a.info.get("edges"),
                "weights_time_s": a.info.get("weights_time"),
                "query_time_s": a.info.get("query_time"),
            }
        )
        r = rows[-1]
        _say(
            f"{label:18s} {r['status']:9s} reuse {r['reuse_s']:6.3f} s  rebuild "
            f"{r['rebuild_s']:6.2f} s  re-weighted {r['reweighted_edges']}/{r['edges']} "
            f"edges  identical={same}"
        )
    later = rows[1:]
    re_med = statistics.median(r["reuse_s"] for r in later)
    rb_med = statistics.median(r["rebuild_s"] for r in rows)
    out = {
        "milestones": milestones,
        "seed": seed,
        "steps": steps,
        "rows": rows,
        "first_call_s": rows[0]["reuse_s"],
        "reuse_median_s": re_med,
        "rebuild_median_s": rb_med,
        "speedup_median": rb_med / re_med,
        "all_identical": all(r["identical"] for r in rows),
    }
    _say(
        f"first call (builds): {rows[0]['reuse_s']:.2f} s; later calls with reuse: median "
        f"{1e3 * re_med:.0f} ms; rebuilding every call: median {rb_med:.2f} s -> "
        f"{rb_med / re_med:.0f}x faster per re-plan; identical paths: "
        f"{out['all_identical']}"
    )
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, default=REPO / "results" / "ompl" / "ompl_bench.json")
    ap.add_argument(
        "--maps-dir", type=Path, default=Path(os.environ.get("SCOUTPLAN_MAPS", DEFAULT_MAPS))
    )
    ap.add_argument("--parts", default="guard,disc,map112,reuse")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--disc-time", type=float, default=5.0)
    ap.add_argument("--map-time", type=float, default=10.0)
    ap.add_argument(
        "--prm-budgets", type=int, nargs="+", default=[1000, 2000, 4000, 8000, 16000, 32000]
    )
    ap.add_argument("--reuse-steps", type=int, default=12)
    ap.add_argument("--reuse-milestones", type=int, default=20000)
    args = ap.parse_args(argv)
    parts = set(args.parts.split(","))
    m112 = load_authors_map(args.maps_dir / "map_112.png", resolution=0.5)
    result: dict[str, Any] = {
        "machine": {
            "python": platform.python_version(),
            "platform": platform.platform(),
            "cpus": os.cpu_count(),
            # Other processes share the machine: timings and time-budgeted results move
            # with the load.
            "loadavg_start": os.getloadavg(),
        },
        "command": " ".join([Path(sys.executable).name, *sys.argv]),
    }
    # Warm numba's caches and the zygote so that no part pays one-off compilation.
    sp.make_follower("ompl_prmstar", iterations=500, seed=0).plan(m112.grid, m112.start, m112.goal)
    sp.make_follower("ompl_rrtstar", iterations=200, seed=0).plan(m112.grid, m112.start, m112.goal)
    if "guard" in parts:
        result["guard"] = part_guard(m112)
    if "disc" in parts:
        result["disc"] = part_disc(args.seeds, args.disc_time)
    if "map112" in parts:
        result["map112"] = part_map112(m112, args.seeds, args.map_time, args.prm_budgets)
    if "reuse" in parts:
        result["reuse"] = part_reuse(m112, args.reuse_steps, args.reuse_milestones, args.seeds[0])
    result["machine"]["loadavg_end"] = os.getloadavg()
    _say(
        f"\nload average (1, 5, 15 min) at start {result['machine']['loadavg_start']}, at "
        f"end {result['machine']['loadavg_end']} on {os.cpu_count()} CPUs"
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(".tmp")
    tmp.write_text(json.dumps(result, indent=1, default=float))
    tmp.replace(args.out)
    _say(f"\nwrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
