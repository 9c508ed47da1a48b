"""Issue 29's tuning trials: anytime variants against path_aware on the tuning scenes.

The variants: ``anytime`` the method's defaults (route ``beeline``: straight along the
line from start to goal, then route ``corridor`` to the first feasible path; then the
whole threat set swept on lanes parallel to that line from the middle out, route
``aligned``, bound fields on 4 x 4 blocks, then legs at penalty 8); ``beeline_axis`` the
beeline before the axis lanes' sweep (route ``band``), ``corridor_aligned`` the corridor
before the aligned sweep; ``corridor`` the previous defaults (the corridor from the
start, flights of at most 120 m and half the way to the goal, before the axis sweep);
``share_inf`` and ``share0.33`` that corridor with other limits to the share of the way
(with ``share_inf``, the corridor's first trials: ``reach60`` and ``reach200`` other reaches;
``least64`` and ``least256`` lane ends cut where a view holds fewer threat cells than
that);
``legs_h40``, ``legs_h120``, ``legs_h200`` and ``legs_hinf`` fly route ``legs`` to the
first path instead, over the path-aware gain with that horizon (inf: eq. 7). The first
trials flew path_aware's own first phase (``first_route=None``) and varied the proof
phase: ``anytime_pa`` the defaults' proof phase; ``pb_band`` flies
proof_aware's way after the first path, its band as proof_aware draws it (below 1.1 LB,
not cut to the threat set: the obvious first design); ``anytime_b1`` exact fields;
``gap0.5`` the sweep over the threat set's deeper half only (bound below LB + 0.5 (UB -
LB)); ``lanes`` the nearest-stretch lanes route over the proof-aware gain instead of the
band's sweep; ``legs8`` no sweep, threat-weighted legs at penalty 8. ``path_aware`` and
``proof_aware`` are the references. ``band1.1`` and ``band1.2`` (stop 36) sweep the
aligned lanes over the cells whose bound is below that multiple of LB only, as
proof_aware's band: no better (corners tau_inf 0.53x and 0.48x against 0.47x). Two more
tried at stop 36 on branches, not merged: choosing the lane beside the flown ones by its
depth-weighted threat per metre (branch ``order-worth``: tau_inf 0.457x, 0.465x,
0.449x, 0.429x against 0.473x, 0.487x, 0.459x, 0.433x on corners, placed, placed2,
large; tau* mixed), and sweeping proof_aware's band once the goal is seen with no path
(branch ``stuck-phase``: closed boxes around the goal 68.5 s -> 103.5 s). Three more at
stop 37 for the short ways (start and goal under 7 footprints apart, where anytime's
tau* was worse than path_aware's in 5 of 12 placed episodes), flown on those 12 only:
``pa_aligned`` path_aware's own first phase before the aligned sweep (tau_first, tau*,
tau_inf over path_aware's: 1.00x, 0.61x, 0.61x; tau* worse in 3), ``beeline_pb`` the
beeline before proof_aware's band sweep (0.65x, 0.68x, 0.54x; 6) and ``corr_pb`` the
corridor before it (0.89x, 0.71x, 0.62x; 3), against anytime's 0.65x, 0.56x, 0.48x (5):
none better. And legs instead of the corridor where there is no beeline (the boxes):
better with seed 0 only (see ``scoutplan.scout.aligned.BEELINE_LEAST``). (Lanes at 45
degrees were tried on branch ``diag``, not merged: tau_inf 0.84x on the corners set
with the corridor first; an elbow, across axis lanes to the goal's lane and along it,
before the axis sweep on branch ``elbow-route``: 0.73x, 0.63x, 0.56x on the corners
set.)

The tuning scenes are ``mars:20``-``mars:29`` (seeds 0-2, start and goal in opposite
corners: set ``corners``), the same layouts with the other placements (seed 0: set
``placed``; and ``mars:40``-``mars:59``, set ``placed2``, added when ``placed`` had met
the bars where the held-out placements did not) and closed boxes
``box:closed?seed=10``-``19`` (set ``boxes``, infeasible: only tau_inf means anything
there, the other times count as the budget), and for the
first-phase variants (``LARGE``) ``mars:20``-``24`` at 1280 x 960 (seed 0: set
``large``); none of them is in the held-out study. ``run`` appends one JSON line per
episode to ``--out`` (a killed run resumes: episodes already there are skipped);
``summary`` prints per variant and set the means of tau_first, tau* and tau_inf and
their ratios to path_aware's means over the same episodes.

    python experiments/dev/anytime_tune.py run --out /tmp/anytime_tuning.jsonl
    python experiments/dev/anytime_tune.py summary /tmp/anytime_tuning.jsonl

``speed`` flies ``path_aware`` and ``anytime`` (built-in, defaults) in turn on the same
scenes, each episode in a fresh subprocess (its peak memory, ``ru_maxrss``, is its
own; a tiny episode first, so that compilation is not timed), and prints each one's
real-time factor (simulated over wall seconds) and the ratio anytime / path_aware per
scene: the machine is shared, so compare the ratios of the same run.

    python experiments/dev/anytime_tune.py speed --runs mars:20 mars:21 \
        "mars:20?size=2560x1920" --budget 1500
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np

import scoutplan as sp
from scoutplan.scout.anytime import Anytime
from scoutplan.scout.gains import GainContext, GainStrategy, PathAware, Scorer
from scoutplan.scout.policy import GainPolicy
from scoutplan.scout.proof import ProofAware

BUDGET = 1500.0
PLACEMENTS = ("flipped", "sides", "vertical", "random")


class _UncutBand(Anytime):
    """The obvious first design: proof_aware's band (no cut to the threat set)."""

    band_scorer = ProofAware.band_scorer


class _GapBand(Anytime):
    """The threat set's deeper half only: bound below LB + 0.5 (UB - LB)."""

    def band_scorer(self, ctx: GainContext) -> Scorer | None:
        if not math.isfinite(ctx.upper_bound):
            return super().band_scorer(ctx)
        lb = float(self._fields(ctx).bound(ctx.partial, ctx.c_min).min())
        return super().band_scorer(replace(ctx, upper_bound=lb + 0.5 * (ctx.upper_bound - lb)))


class _LeastBand(Anytime):
    """Lane ends cut where a view holds fewer than ``least`` threat cells (the legs
    finish what is left)."""

    least = 64

    def band_scorer(self, ctx: GainContext) -> Scorer | None:
        score = super().band_scorer(ctx)
        if score is None or not math.isfinite(ctx.upper_bound):
            return score
        least = self.least
        return lambda windows: np.maximum(score(windows) - least, 0.0)


def _least(n: int) -> Callable[[], GainStrategy]:
    def make() -> GainStrategy:
        g = _LeastBand(share=math.inf, **_C)
        g.least = n
        return g
    return make


# name -> (gain factory, scout options). The proof-phase variants after path_aware's
# own first phase (first_route=None) were the first trials; then the corridor and other
# first phases, all with the axis lanes' sweep (then_route="band"); then the defaults
# ("anytime": the beeline, then lanes aligned with the line from start to goal).
_C = {"first_route": "corridor", "then_route": "band"}  # the previous defaults
_PA = {"first_route": None, "first_horizon": 40.0}
_B = {"then_route": "band"}
VARIANTS: dict[str, tuple[Callable[[], GainStrategy], dict]] = {
    "path_aware": (PathAware, {}),
    "proof_aware": (ProofAware, ProofAware.scout_defaults),
    "anytime": (Anytime, {}),  # its defaults: the beeline, then the aligned lanes' sweep
    "beeline_axis": ((lambda: Anytime(then_route="band")), {}),  # axis lanes after it
    "corridor_aligned": ((lambda: Anytime(first_route="corridor")), {}),
    # The aligned sweep over the cells whose bound is below band x LB only (stop 36):
    "band1.1": ((lambda: Anytime(band=1.1)), {}),
    "band1.2": ((lambda: Anytime(band=1.2)), {}),
    # The corridor from the start and the axis lanes' sweep (the previous defaults):
    "corridor": ((lambda: Anytime(**_C)), {}),
    "share_inf": ((lambda: Anytime(share=math.inf, **_C)), {}),
    "share0.33": ((lambda: Anytime(share=1 / 3, **_C)), {}),
    # With share=inf (the corridor's first trials):
    "reach60": ((lambda: Anytime(reach=60.0, share=math.inf, **_C)), {}),
    "reach200": ((lambda: Anytime(reach=200.0, share=math.inf, **_C)), {}),
    "least64": (_least(64), {}),
    "least256": (_least(256), {}),
    "legs_h40": ((lambda: Anytime(first_route="legs", first_horizon=40.0, **_B)), {}),
    "legs_h120": ((lambda: Anytime(first_route="legs", first_horizon=120.0, **_B)), {}),
    "legs_h200": ((lambda: Anytime(first_route="legs", first_horizon=200.0, **_B)), {}),
    "legs_hinf": ((lambda: Anytime(first_route="legs", first_horizon=math.inf, **_B)), {}),
    # path_aware's flight to the first path:
    "anytime_pa": ((lambda: Anytime(**_PA, **_B)), {}),
    "pb_band": ((lambda: _UncutBand(band=1.1, **_PA, **_B)), {}),
    "anytime_b1": ((lambda: Anytime(block=1, **_PA, **_B)), {}),
    "gap0.5": ((lambda: _GapBand(**_PA, **_B)), {}),
    "lanes": ((lambda: Anytime(then_route="lanes", **_PA)), {}),
    "legs8": ((lambda: Anytime(then_route="legs", then_penalty=8.0, **_PA)), {}),
    # Stop 37, on the short ways only (see the docstring):
    "pa_aligned": ((lambda: Anytime(first_route=None)), {}),
    "beeline_pb": ((lambda: Anytime(then_route="band", band=1.1)), {}),
    "corr_pb": ((lambda: Anytime(first_route="corridor", then_route="band", band=1.1)), {}),
}


def scenes() -> list[tuple[str, str, int]]:
    """(set, spec, seed) of the tuning episodes."""
    out = [("corners", f"mars:{n}", s) for n in range(20, 30) for s in range(3)]
    out += [("placed", f"mars:{n}?placement={PLACEMENTS[n % 4]}", 0) for n in range(20, 30)]
    # More layouts with the other placements (seed 0): the set above met the bars where
    # the held-out placements did not, so it did not predict them.
    out += [("placed2", f"mars:{n}?placement={PLACEMENTS[n % 4]}", 0) for n in range(40, 60)]
    # Infeasible: walls around the start (even seeds) or the goal (odd), seed 0.
    out += [("boxes", f"box:closed?seed={n}" + ("&around=goal" if n % 2 else ""), 0)
            for n in range(10, 20)]
    # Larger maps (seed 0), for the variants of the first phase only (LARGE).
    out += [("large", f"mars:{n}?size=1280x960", 0) for n in range(20, 25)]
    return out


# The variants flown on the larger maps too (each episode costs about ten at 640 x 480).
LARGE = ("path_aware", "proof_aware", "anytime", "beeline_axis", "corridor_aligned",
         "corridor", "share_inf", "share0.33", "legs_h40",
         "legs_h120", "legs_h200", "legs_hinf")


def run(out: Path, names: list[str]) -> None:
    done = set()
    if out.exists():
        for line in out.read_text().splitlines():
            r = json.loads(line)
            done.add((r["variant"], r["spec"], r["seed"]))
    for name in names:
        factory, options = VARIANTS[name]
        for group, spec, seed in scenes():
            if (name, spec, seed) in done or (group == "large" and name not in LARGE):
                continue
            t0 = time.perf_counter()
            res = sp.scout(sp.load_scene(spec), method=GainPolicy(factory(), name),
                           seed=seed, budget=BUDGET, **options)
            row = {"variant": name, "set": group, "spec": spec, "seed": seed,
                   "status": res.status.name, "tau_first": res.tau_first,
                   "tau_opt": res.tau_opt, "tau_term": res.tau_term,
                   "sim_s": res.sim_time_s, "wall_s": time.perf_counter() - t0}
            with out.open("a") as f:
                f.write(json.dumps(row) + "\n")
            print(f"{name} {spec} {seed} {row['status']} {row['tau_first']} "
                  f"{row['tau_opt']} {row['tau_term']}", file=sys.stderr, flush=True)


def _time(r: dict, key: str) -> float:
    # Not reached within the budget: counted as the budget (a floor on the real time).
    return BUDGET if r[key] is None else float(r[key])


def summary(path: Path) -> str:
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    by = {(r["variant"], r["spec"], r["seed"]): r for r in rows}
    keys = ("tau_first", "tau_opt", "tau_term")
    lines = [f"anytime tuning: means over the episodes both ran (budget {BUDGET:g} s; a "
             "time not reached counts as the budget); ratios = mean / path_aware's mean",
             ""]
    for group in ("corners", "placed", "placed2", "boxes", "large"):
        eps = [(spec, seed) for g, spec, seed in scenes() if g == group]
        lines.append(f"set {group}: {len(eps)} episodes")
        lines.append(f"{'variant':14s} {'n':>3s} {'tau1':>7s} {'tau*':>7s} {'tauinf':>7s}"
                     f" {'r1':>6s} {'r*':>6s} {'rinf':>6s} {'unproven':>8s}")
        for name in VARIANTS:
            both = [e for e in eps if (name, *e) in by and ("path_aware", *e) in by]
            if not both:
                continue
            mine = [by[(name, *e)] for e in both]
            ref = [by[("path_aware", *e)] for e in both]
            m = [sum(_time(r, k) for r in mine) / len(mine) for k in keys]
            p = [sum(_time(r, k) for r in ref) / len(ref) for k in keys]
            open_ = sum(r["tau_term"] is None for r in mine)
            lines.append(f"{name:14s} {len(both):3d} {m[0]:7.1f} {m[1]:7.1f} {m[2]:7.1f} "
                         f"{m[0] / p[0]:6.3f} {m[1] / p[1]:6.3f} {m[2] / p[2]:6.3f} "
                         f"{open_:8d}")
        lines.append("")
    return "\n".join(lines)


def _speed_child(method: str, spec: str, budget: float) -> None:
    """One episode here; its record as one JSON line on stdout."""
    sp.scout(sp.load_scene("mars:1?size=64x48"), method=method, seed=0)  # compile
    scene = sp.load_scene(spec)
    w0 = time.perf_counter()
    r = sp.scout(scene, method=method, seed=0, budget=budget)
    wall = time.perf_counter() - w0
    print(json.dumps({"method": method, "spec": spec, "sim_s": r.sim_time_s,
                      "wall_s": wall, "status": r.status.name, "tau_term": r.tau_term,
                      "maxrss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
                      / 1024.0}))


def speed(runs: list[str], budget: float) -> str:
    lines = [f"real-time factor (sim s / wall s), seed 0, budget {budget:g} s; "
             "peak memory of the episode's process",
             f"{'scene':28s} {'method':11s} {'sim_s':>7s} {'wall_s':>7s} {'x real':>7s} "
             f"{'MiB':>6s} {'status':>8s}"]
    for spec in runs:
        rate = {}
        for method in ("path_aware", "anytime"):
            out = subprocess.run([sys.executable, os.path.abspath(__file__), "speed-child",
                                  method, spec, repr(budget)], capture_output=True,
                                 text=True, check=True)
            rec = json.loads(out.stdout.strip().splitlines()[-1])
            rate[method] = rec["sim_s"] / rec["wall_s"]
            lines.append(f"{spec:28s} {method:11s} {rec['sim_s']:7.1f} {rec['wall_s']:7.1f} "
                         f"{rate[method]:7.1f} {rec['maxrss_mib']:6.0f} {rec['status']:>8s}")
        lines.append(f"{spec:28s} anytime / path_aware: {rate['anytime'] / rate['path_aware']:.2f}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--out", type=Path, required=True)
    r.add_argument("--variants", nargs="*", default=list(VARIANTS), choices=list(VARIANTS))
    s = sub.add_parser("summary")
    s.add_argument("path", type=Path)
    v = sub.add_parser("speed")
    v.add_argument("--runs", nargs="+", default=["mars:20", "mars:21"])
    v.add_argument("--budget", type=float, default=BUDGET)
    c = sub.add_parser("speed-child")
    c.add_argument("method")
    c.add_argument("spec")
    c.add_argument("budget", type=float)
    args = ap.parse_args(argv)
    if args.cmd == "run":
        run(args.out, args.variants)
    elif args.cmd == "speed":
        print(speed(args.runs, args.budget))
    elif args.cmd == "speed-child":
        _speed_child(args.method, args.spec, args.budget)
    else:
        print(summary(args.path))
    return 0


if __name__ == "__main__":
    sys.exit(main())
