"""Speed of repairing the grid A* hint field instead of flooding it afresh (issue 13).

Runs a path-aware episode on a procedural scene, keeps every c_min map the scout hints
the follower (a pure view of the revealed cells: the repairable kind), and then, for
each hint after the first, times in the same process and round:

- ``flood``: the exact cost-to-goal flood of the new hint map with its tree and layout,
  into a kept buffer (:func:`planners._field_repair.flood_with_state`), as the follower
  floods;
- ``repair``: the last hint's layout and tree repaired in place into the new one
  (:func:`planners._field_repair.repair_field_in`, as the follower repairs; each timed
  run starts from fresh copies of the two, made outside the timing), with no cap on the
  cells it may touch.

Each repaired field is checked against the flood bit for bit before it is timed. It
prints per hint the fraction of the field that changed, both times and their ratio,
and a least-squares line ``ratio = a + b * changed`` (the rule the grid follower's
``_MAX_REPAIR`` cap comes from). Procedural scenes only: the shared maps are for
testing.

    python experiments/dev/bench_field_repair.py --size 1280x960 --seeds 0 1 \\
        --out results/scale/field_repair.txt
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

import scoutplan as sp
from scoutplan.planners import _field_repair as fr
from scoutplan.planners import grid_astar


def _hints(size: str, seed: int) -> list[tuple[np.ndarray, tuple[int, int], float]]:
    """The c_min hint maps of one episode, in order."""
    kept: list[tuple[np.ndarray, tuple[int, int], float]] = []
    original = grid_astar.GridAStar.hint_lower_bound

    def record(self, grid, goal):
        lineage = grid.lineage
        if lineage is not None and lineage.extra.size == 0:
            kept.append((grid.cost.copy(), grid.free_cell_of(*goal, "goal"), grid.resolution))
        return original(self, grid, goal)

    grid_astar.GridAStar.hint_lower_bound = record
    try:
        sp.scout(sp.load_scene(f"mars:1?size={size}"), method="path_aware", seed=seed)
    finally:
        grid_astar.GridAStar.hint_lower_bound = original
    return kept


def _best(fn, before, reps: int) -> float:
    """Best wall time of ``reps`` calls of ``fn``, each after an untimed ``before()``."""
    best = np.inf
    for _ in range(reps):
        if before is not None:
            before()
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1280x960")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--reps", type=int, default=3, help="timed runs per hint (best kept)")
    ap.add_argument("--out", help="also write the printed table to this file")
    a = ap.parse_args(argv)
    lines: list[str] = []

    def emit(line: str) -> None:
        lines.append(line)
        print(line, flush=True)

    emit(f"# python experiments/dev/bench_field_repair.py {' '.join(argv or sys.argv[1:])}")
    emit("# per c_min hint: fraction of the field that changed, best of --reps wall "
         "times (ms), repair / flood")
    emit(f"{'seed':>4} {'hint':>4} {'changed':>8} {'flood':>8} {'repair':>8} {'ratio':>6}")
    xs, ys = [], []
    for seed in a.seeds:
        hints = _hints(a.size, seed)
        last = None
        for k, (cost, (gi, gj), r) in enumerate(hints):
            # A new layout per hint: the last one is kept as the next repair's source,
            # as the follower keeps its last source's.
            field, tree, layout = fr.flood_with_state(cost, gi, gj, False, r, np.empty(0))
            if last is not None and field.size:
                w = cost.shape[1]
                i, j = np.nonzero(cost != last[0])
                changed = ((i + 1) * (w + 2) + j + 1).astype(np.int64)
                goal = (gi + 1) * (w + 2) + gj + 1
                copies: list[tuple[np.ndarray, np.ndarray]] = []

                def repair(last=last, cost=cost, changed=changed, goal=goal, r=r,
                           copies=copies):
                    pd, par = copies.pop()
                    return fr.repair_field_in(pd, cost, par, changed, goal, False, r,
                                              last[1].size)

                def fresh(last=last, copies=copies):
                    copies.append((last[3].copy(), last[2].copy()))

                fresh()
                d = repair()
                if not np.array_equal(d, field):
                    print(f"bench_field_repair: hint {k} of seed {seed}: the repair "
                          "differs from the flood", file=sys.stderr)
                    return 1
                work = np.empty_like(layout)
                t_flood = _best(lambda cost=cost, gi=gi, gj=gj, r=r, work=work:
                                fr.flood_with_state(cost, gi, gj, False, r, work),
                                None, a.reps)
                t_repair = _best(repair, fresh, a.reps)
                frac = float((d != last[1]).mean())
                xs.append(frac)
                ys.append(t_repair / t_flood)
                emit(f"{seed:>4} {k:>4} {frac:>8.3f} {t_flood * 1e3:>8.1f} "
                     f"{t_repair * 1e3:>8.1f} {t_repair / t_flood:>6.2f}")
            last = (cost, field, tree, layout) if field.size else None
    if len(xs) >= 2:
        b, c = np.polyfit(xs, ys, 1)
        emit(f"# {len(xs)} hints: ratio = {c:.2f} + {b:.2f} * changed; repairs pay "
             f"while changed < {(1 - c) / b:.2f}; mean ratio {np.mean(ys):.2f}")
    if a.out:
        with open(a.out, "w") as fh:
            fh.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
