"""Speed of the exact cost-to-go flood (the grid A* hint and the proof-aware fields).

On large terrains the scout's lower-bound hints are a whole-map Dijkstra flood per
flight segment (issue 13: before this flood, 354 s of the follower's 741 s over a whole
2560 x 1920 episode). This prints, per map, the median wall time per cell of:

- ``bucket``: this checkout's bucket-queue flood (:func:`_bucket_flood`);
- ``heap``: the same field on the binary heap of the A* search (the bit-for-bit
  reference the tests compare against);
- ``ref``: with ``--ref PATH``, the bucket flood of another checkout (its own
  ``.venv/bin/python``), run in a subprocess alternating with this one, so that the
  ratio is taken under the same machine load.

Each code runs ``--rounds`` times per map, alternating (the machine these figures come
from is shared, and one round's ratio can be off by 2x); the table gives the medians
over rounds and the lowest and highest round's ratio.

Every field is checked against the heap flood bit for bit before it is timed. Maps:
``truth`` is the cost map of ``mars:1?size=WxH`` (0.5 m/cell); ``hint`` is a map like
the scout's c_max-mode hint: the true cost on the third of the map nearest the start,
the dearest cost elsewhere, and a 40 m window at the cheapest.

    python experiments/dev/bench_flood.py --sizes 640x480 1280x960 2560x1920 \\
        --reps 5 --rounds 5 --ref ../wt-before --out bench_flood.txt
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np


def _maps(size: str) -> dict[str, tuple[np.ndarray, int, int]]:
    import scoutplan as sp

    scene = sp.load_scene(f"mars:1?size={size}")
    grid = scene.grid
    gi, gj = grid.cell_of(*scene.goal)
    cost = grid.cost
    finite = cost[np.isfinite(cost)]
    hint = np.full(cost.shape, float(finite.max()))
    h, w = cost.shape
    hint[: h // 3, : w // 3] = cost[: h // 3, : w // 3]
    win = int(round(40.0 / grid.resolution))
    hint[h // 3 : h // 3 + win, w // 3 : w // 3 + win] = float(finite.min())
    hint[gi, gj] = cost[gi, gj]
    return {"truth": (cost, gi, gj), "hint": (hint, gi, gj)}


def _time(f, reps: int) -> float:
    ts = []
    for _ in range(reps):
        t0 = time.perf_counter()
        f()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def _child(size: str, kind: str, reps: int, with_heap: bool) -> None:
    """Time this checkout's floods on one map; print one JSON line."""
    from scoutplan.planners import _grid_search as gs

    cost, gi, gj = _maps(size)[kind]
    h, w = cost.shape
    ws = gs.new_workspace(h, w)
    gs._search(cost, gi, gj, -1, -1, False, 0.5, 0.0, gs.NO_FIELD, ws)
    heap = ws[1].copy()
    bucket = gs.padded_cost_to_go(cost, gi, gj, False, 0.5)
    if not np.array_equal(bucket, heap):
        raise SystemExit(f"error: {size} {kind}: the bucket flood differs from the heap flood")
    out = {"bucket_s": _time(lambda: gs.padded_cost_to_go(cost, gi, gj, False, 0.5), reps)}
    if with_heap:
        def heap_flood() -> None:
            ws2 = gs.new_workspace(h, w)
            gs._search(cost, gi, gj, -1, -1, False, 0.5, 0.0, gs.NO_FIELD, ws2)
        out["heap_s"] = _time(heap_flood, max(1, reps // 2))
    out["cells"] = h * w
    print(json.dumps(out))


def _run(python: str, size: str, kind: str, reps: int, with_heap: bool) -> dict:
    args = [python, str(Path(__file__).resolve()), "--child", size, kind, str(reps)]
    if with_heap:
        args.append("heap")
    res = subprocess.run(args, capture_output=True, text=True)
    if res.returncode != 0:
        lines = (res.stderr.strip() or res.stdout.strip() or "failed").splitlines()
        raise SystemExit(f"error: flood run {size} {kind} with {python}: {lines[-1]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def _ratios(x: np.ndarray) -> str:
    if np.isnan(x).all():
        return "-"
    return f"{np.median(x):.2f}x [{x.min():.2f}, {x.max():.2f}]"


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--child"]:
        _child(argv[1], argv[2], int(argv[3]), argv[4:5] == ["heap"])
        return 0
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", default=["640x480", "1280x960", "2560x1920"])
    ap.add_argument("--reps", type=int, default=5, help="timed floods per map and code")
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds per map")
    ap.add_argument("--ref", help="another checkout whose bucket flood to time alongside")
    ap.add_argument("--out", help="also write the printed table to this file")
    a = ap.parse_args(argv)
    if a.reps < 1 or a.rounds < 1:
        ap.error("--reps and --rounds must be >= 1")
    for size in a.sizes:
        w, _, h = size.partition("x")
        if not (w.isdigit() and h.isdigit()):
            ap.error(f"--sizes: bad size {size!r} (want WxH, e.g. 640x480)")
    ref_python = None
    if a.ref:
        ref_python = Path(a.ref) / ".venv" / "bin" / "python"
        if not ref_python.exists():
            ap.error(f"--ref {a.ref}: no .venv/bin/python there")
    lines = [f"# python experiments/dev/bench_flood.py {' '.join(argv)}",
             "# median wall time per cell (ns) over rounds; ratios are ref (or heap) / bucket,"
             " same round: median [lowest, highest round]",
             f"{'size':>10} {'map':>6} {'bucket':>8} {'heap':>8} {'ref':>8} "
             f"{'heap/bucket':>20} {'ref/bucket':>20}"]
    print("\n".join(lines), flush=True)
    for size in a.sizes:
        for kind in ("truth", "hint"):
            rows = []
            for _ in range(a.rounds):
                new = _run(sys.executable, size, kind, a.reps, True)
                ref = _run(str(ref_python), size, kind, a.reps, False) if ref_python else None
                n = new["cells"]
                rows.append((1e9 * new["bucket_s"] / n, 1e9 * new["heap_s"] / n,
                             1e9 * ref["bucket_s"] / n if ref else float("nan")))
            b, hp, r = np.array(rows).T
            line = (f"{size:>10} {kind:>6} {np.median(b):8.0f} {np.median(hp):8.0f} "
                    f"{np.median(r):8.0f} {_ratios(hp / b):>20} {_ratios(r / b):>20}")
            print(line, flush=True)
            lines.append(line)
    if a.out:
        Path(a.out).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
