"""Benchmark: grid A* (``make_follower("grid_astar")``) against scikit-image's MCP_Geometric.

Usage::

    .venv/bin/python experiments/bench_grid_astar.py --out results/bench/bench_grid_astar.txt

For each map size, a seeded random-cost map (costs uniform in [1, 10], all traversable)
is searched corner to corner, cell [0, 0] to cell [H-1, W-1]:

- ours: ``GridAStar().plan(map, start, goal)``, the full public call (request checks,
  A*, path to world coordinates, ``path_cost`` of the path). A fresh follower per call, so
  no work cached by an earlier call is reused. Best of ``--repeats`` after one warm-up
  call that compiles the numba kernels.
- MCP: ``MCP_Geometric(cost, fully_connected=True)`` (built outside the timing, its
  build time printed apart), then ``find_costs(starts, ends)`` (stops once the end is
  reached) and ``traceback(end)``, timed together. Best of ``--repeats``.
- ratio = ours / MCP (target: at most 0.75 at 640x480).
- memory: peak resident-set growth of one query, in a fresh subprocess per (size,
  method), after imports, a JIT warm-up on a small map and building the map: the peak
  mark is reset (``/proc/self/clear_refs``), and the peak after the query (``VmHWM``)
  minus the resident set before it is printed. tracemalloc would miss numba's
  allocations; RSS sees them all. MCP's figure includes building the MCP object, ours
  the whole ``plan`` call. (Without clear_refs the script falls back to ``ru_maxrss``
  growth, a lower bound, and says so.)

Also printed: a uniform-cost reference row (the octile heuristic is then nearly exact)
and short queries (start and goal at most 20 cells apart on the 640x480 map), mean
per query, with a fresh follower per query and with one follower reused (it keeps its
search buffers, as the MCP object is reused). Both methods compute the same optimum;
the relative difference is printed.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
if str(REPO) not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, str(REPO))

from scoutplan.maps.grid import GridMap  # noqa: E402
from scoutplan.planners.grid_astar import GridAStar  # noqa: E402

SIZES = [(640, 480), (1280, 960), (2560, 1920)]  # width x height, as the paper writes them


def make_cost(w: int, h: int, seed: int, kind: str = "random") -> np.ndarray:
    """The benchmark map's cost array, (h, w)."""
    if kind == "uniform":
        return np.ones((h, w))
    return np.random.default_rng(seed).uniform(1.0, 10.0, (h, w))


def ours_query(
    m: GridMap, s: tuple[int, int], g: tuple[int, int], follower: GridAStar | None = None
) -> float:
    res = (follower or GridAStar()).plan(m, m.cell_center(*s), m.cell_center(*g))
    return res.cost


def mcp_query(mcp, resolution: float, s: tuple[int, int], g: tuple[int, int]) -> float:
    cum, _ = mcp.find_costs([s], [g])
    mcp.traceback(g)
    return float(cum[g]) * resolution


def best_of(fn: Callable[[], float], repeats: int) -> tuple[float, float]:
    """(best wall seconds, value) over ``repeats`` calls."""
    best = float("inf")
    value = float("nan")
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - t0)
    return best, value


def _proc_status_mib(key: str) -> float:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0  # kB
    raise OSError(f"{key} not in /proc/self/status")


def _reset_peak() -> str:
    """Reset the peak-RSS mark (Linux >= 4.0) so that it starts at the current RSS."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return "VmHWM"
    except OSError:
        return "ru_maxrss"


def memory_child(method: str, w: int, h: int, seed: int, kind: str) -> dict[str, float | str]:
    """Run in a fresh process: peak-RSS growth of one corner-to-corner query."""
    from skimage.graph import MCP_Geometric

    small = GridMap(make_cost(20, 10, seed), resolution=0.5)
    ours_query(small, (0, 0), (9, 19))  # compile outside the measurement
    MCP_Geometric(small.cost, fully_connected=True).find_costs([(0, 0)], [(9, 19)])
    cost = make_cost(w, h, seed, kind)
    m = GridMap(cost, resolution=0.5)
    s, g = (0, 0), (h - 1, w - 1)
    how = _reset_peak()
    if how == "VmHWM":
        before = _proc_status_mib("VmRSS")
    else:  # the process's lifetime peak so far: growth is then a lower bound
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    if method == "ours":
        ours_query(m, s, g)
    else:
        mcp = MCP_Geometric(m.cost, fully_connected=True)
        mcp_query(mcp, m.resolution, s, g)
    if how == "VmHWM":
        peak = _proc_status_mib("VmHWM")
    else:
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    return {"peak_growth_mib": peak - before, "before_mib": before, "how": how}


def measure_memory(method: str, w: int, h: int, seed: int, kind: str) -> float:
    cmd = [sys.executable, __file__, "--memory-child", method, str(w), str(h), str(seed), kind]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    res = json.loads(out.strip().splitlines()[-1])
    _MEMORY_METHODS.add(res["how"])
    return res["peak_growth_mib"]


_MEMORY_METHODS: set[str] = set()


def run(args: argparse.Namespace) -> list[str]:
    import numba
    import skimage
    from skimage.graph import MCP_Geometric

    lines = [
        "grid A* (scoutplan grid_astar) vs scikit-image MCP_Geometric, corner to corner",
        f"python {platform.python_version()}, numpy {np.__version__}, numba {numba.__version__},"
        f" scikit-image {skimage.__version__}; {platform.machine()}, {os.cpu_count()} CPUs",
        f"costs uniform in [1, 10] (seed {args.seed}), resolution 0.5 m; best of "
        f"{args.repeats} after a warm-up; memory = peak RSS growth of one query "
        "(VmHWM after minus VmRSS before, fresh subprocess each)",
        "",
        f"{'map (W x H)':<20} {'ours s':>9} {'MCP s':>9} {'ratio':>6} {'MCP build s':>11} "
        f"{'ours MiB':>9} {'MCP MiB':>8} {'expansions':>11} {'rel. diff':>9}",
    ]
    rows = [(w, h, "random") for w, h in args.sizes] + [(640, 480, "uniform")]
    small = GridMap(make_cost(20, 10, args.seed), resolution=0.5)
    ours_query(small, (0, 0), (9, 19))  # JIT warm-up
    for w, h, kind in rows:
        m = GridMap(make_cost(w, h, args.seed, kind), resolution=0.5)
        s, g = (0, 0), (h - 1, w - 1)
        repeats = args.repeats if w * h <= 1280 * 960 else max(2, args.repeats // 2)
        ours_query(m, s, g)
        t_ours, c_ours = best_of(lambda m=m, s=s, g=g: ours_query(m, s, g), repeats)
        expansions = GridAStar().plan(m, m.cell_center(*s), m.cell_center(*g)).info.get(
            "expansions", -1
        )
        t0 = time.perf_counter()
        mcp = MCP_Geometric(m.cost, fully_connected=True)
        t_build = time.perf_counter() - t0
        t_mcp, c_mcp = best_of(lambda mcp=mcp, m=m, s=s, g=g: mcp_query(mcp, m.resolution, s, g),
                               repeats)
        if args.memory:
            mem_ours = f"{measure_memory('ours', w, h, args.seed, kind):9.1f}"
            mem_mcp = f"{measure_memory('mcp', w, h, args.seed, kind):8.1f}"
        else:
            mem_ours, mem_mcp = f"{'-':>9}", f"{'-':>8}"
        label = f"{w} x {h}" + (" uniform" if kind == "uniform" else "")
        lines.append(
            f"{label:<20} {t_ours:9.4f} {t_mcp:9.4f} {t_ours / t_mcp:6.2f} {t_build:11.4f} "
            f"{mem_ours} {mem_mcp} {expansions:11d} {abs(c_ours - c_mcp) / c_mcp:9.1e}"
        )

    # Short queries: many nearby pairs on the 640 x 480 random map.
    w, h = 640, 480
    m = GridMap(make_cost(w, h, args.seed), resolution=0.5)
    rng = np.random.default_rng(args.seed + 1)
    pairs = []
    for _ in range(args.short):
        si, sj = int(rng.integers(0, h)), int(rng.integers(0, w))
        gi = int(np.clip(si + rng.integers(-20, 21), 0, h - 1))
        gj = int(np.clip(sj + rng.integers(-20, 21), 0, w - 1))
        pairs.append(((si, sj), (gi, gj)))
    mcp = MCP_Geometric(m.cost, fully_connected=True)
    t0 = time.perf_counter()
    ours = [ours_query(m, s, g) for s, g in pairs]
    t_ours = (time.perf_counter() - t0) / len(pairs)
    # One follower for all pairs, as the MCP object is reused: it keeps its search
    # buffers; no answer carries over (every pair differs; no hints are given).
    reused = GridAStar()
    ours_query(m, *pairs[0], reused)
    t0 = time.perf_counter()
    ours_reused = [ours_query(m, s, g, reused) for s, g in pairs]
    t_reused = (time.perf_counter() - t0) / len(pairs)
    assert ours_reused == ours
    t0 = time.perf_counter()
    ref = [mcp_query(mcp, m.resolution, s, g) for s, g in pairs]
    t_mcp = (time.perf_counter() - t0) / len(pairs)
    diff = max(abs(a - b) / b for a, b in zip(ours, ref, strict=True) if b > 0)
    lines += [
        "",
        f"short queries on 640 x 480 ({len(pairs)} pairs, at most 20 cells apart), mean per "
        "query:",
        f"  ours {t_ours * 1e3:.3f} ms (fresh follower per query), "
        f"{t_reused * 1e3:.3f} ms (one follower reused), MCP {t_mcp * 1e3:.3f} ms "
        f"(MCP object reused); ratio fresh {t_ours / t_mcp:.2f}, reused "
        f"{t_reused / t_mcp:.2f}; max rel. diff {diff:.1e}",
    ]
    if _MEMORY_METHODS - {"VmHWM"}:
        lines.append("memory: clear_refs unavailable; figures are ru_maxrss growth (lower bounds)")
    return lines


def _size(text: str) -> tuple[int, int]:
    w, _, h = text.lower().partition("x")
    return int(w), int(h)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", type=lambda t: [_size(v) for v in t.split(",")],
                   default=SIZES, help="comma-separated WxH (default 640x480,1280x960,2560x1920)")
    p.add_argument("--repeats", type=int, default=5, help="timed calls per method (best kept)")
    p.add_argument("--short", type=int, default=200, help="number of short queries")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-memory", dest="memory", action="store_false",
                   help="skip the subprocess memory measurements")
    p.add_argument("--out", type=Path, help="also write the printed text to this file")
    p.add_argument("--memory-child", nargs=5, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.memory_child:
        method, w, h, seed, kind = args.memory_child
        print(json.dumps(memory_child(method, int(w), int(h), int(seed), kind)))
        return 0
    text = "\n".join(run(args)) + "\n"
    sys.stdout.write(text)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
