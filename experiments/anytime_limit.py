"""The clairvoyant limit of a scout's proof after its first path (issue 29).

For each scene, fly ``--method`` until its first feasible path; there, with what it has
seen, where it is and the camera's clock, the offline clairvoyant planner
(:func:`scoutplan.scout.offline.plan_flight`, ``scout_at``) plans the rest of the flight
from the true map. Its verdict time is what no scout with that first phase could beat by
much: the offline planner is the fastest method of the study on every class
(``results/sweeps/anytime/report.md``), though it is greedy, so not an exact bound. Set
against path_aware's tau_inf it says whether the issue's bar (tau_inf <= 0.65x path_aware's
with tau_first <= 1.1x) is within reach of a scout that first flies this way.

One JSON line per scene to ``--out`` (a killed run resumes); ``--summary`` prints the
means per class: tau_first, the method's tau_inf, the limit, path_aware's tau_inf, and
the ratios limit / path_aware and method / limit. The authors' maps are read from the
data cache or ``$SCOUTPLAN_MAPS``.

    SCOUTPLAN_MAPS=../shared/data/scouting-ipp-maps \
        python experiments/anytime_limit.py --out results/proof/anytime_limit.jsonl
    python experiments/anytime_limit.py --out results/proof/anytime_limit.jsonl --summary
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

import scoutplan as sp
from scoutplan.scout.gains import make_gain
from scoutplan.scout.offline import plan_flight
from scoutplan.scout.policy import GainPolicy

# The anytime study's held-out feasible scenes at 640 x 480 and the authors' maps
# (experiments/configs/anytime.yaml, anytime_paper.yaml), with their class.
SCENES = [("640x480, corners", f"mars:{n}?{q}") for n, q in (
    (300, "gradient=medium&obstacles=0.2"), (301, "gradient=low&obstacles=0.3"),
    (302, "gradient=high&obstacles=0.1"), (303, "gradient=medium&obstacles=0.25"),
    (304, "gradient=high&obstacles=0.2"))]
SCENES += [("640x480, other placements", f"mars:{n}?placement={q}") for n, q in (
    (305, "flipped&gradient=medium&obstacles=0.2"), (306, "sides&gradient=high&obstacles=0.2"),
    (307, "vertical&gradient=low&obstacles=0.25"),
    (308, "random&gradient=medium&obstacles=0.15"), (309, "random&gradient=high&obstacles=0.3"))]
SCENES += [("authors' maps", f"paper:map_{n}") for n in (102, 112, 122)]


class _NotingFirstPath(GainPolicy):
    """A built-in method's policy that notes, at its first decision with a feasible path,
    what the offline planner needs to take over from there (and flies on unchanged)."""

    first: dict | None = None

    def next_target(self, state):
        if self.first is None and np.isfinite(state.upper_bound):
            ep = state._episode
            self.first = {"t": float(state.t),
                          "pose": (float(state.pose[0]), float(state.pose[1])),
                          "explored": np.array(state.explored),
                          "next_frame": getattr(ep, "_next_frame", None),
                          "c_min": float(ep.c_min), "config": ep.config}
        return super().next_target(state)


def limit_row(spec: str, method: str, seed: int) -> dict:
    """The method's episode, path_aware's, and the clairvoyant rest after the method's
    first path, on one scene."""
    scene = sp.load_scene(spec)
    policy = _NotingFirstPath(make_gain(method), method)
    full = sp.scout(scene, method=policy, seed=seed)
    ref = sp.scout(scene, method="path_aware", seed=seed)
    f = policy.first
    if f is not None:
        cfg = f["config"]
        plan = plan_flight(scene.grid, scene.start, scene.goal, f["explored"], cfg.camera,
                           cfg.motion, f["c_min"], f["t"], f["next_frame"], scout_at=f["pose"])
        limit, switch = plan.verdict_time, f["t"]
    else:  # no feasible path before the verdict (infeasible, or proven at once)
        limit, switch = full.tau_term, None
    return {"spec": spec, "method": method, "seed": seed, "switch_t": switch,
            "tau_first": full.tau_first, "tau_term": full.tau_term, "limit": limit,
            "path_aware_tau_first": ref.tau_first, "path_aware_tau_term": ref.tau_term,
            "status": full.status.name}


def summary(rows: list[dict]) -> str:
    lines = ["clairvoyant rest after the first path: means per class (s); ratios of means",
             f"{'class':28s} {'method':10s} {'n':>2s} {'tau1':>6s} {'tauinf':>7s} "
             f"{'limit':>7s} {'pa_tau1':>7s} {'pa_inf':>7s} {'lim/pa':>6s} "
             f"{'tau1/pa':>7s} {'meth/lim':>8s}"]
    classes = dict.fromkeys(c for c, _ in SCENES)
    by_spec = {s: c for c, s in SCENES}
    for c in classes:
        for method in sorted({r["method"] for r in rows}):
            rs = [r for r in rows if by_spec.get(r["spec"]) == c and r["method"] == method]
            if not rs:
                continue
            m = {k: float(np.mean([r[k] for r in rs])) for k in (
                "tau_first", "tau_term", "limit", "path_aware_tau_first",
                "path_aware_tau_term")}
            lines.append(
                f"{c:28s} {method:10s} {len(rs):2d} {m['tau_first']:6.1f} "
                f"{m['tau_term']:7.1f} {m['limit']:7.1f} {m['path_aware_tau_first']:7.1f} "
                f"{m['path_aware_tau_term']:7.1f} "
                f"{m['limit'] / m['path_aware_tau_term']:6.2f} "
                f"{m['tau_first'] / m['path_aware_tau_first']:7.2f} "
                f"{m['tau_term'] / m['limit']:8.2f}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--methods", nargs="+", default=["anytime"])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--summary", action="store_true")
    args = ap.parse_args(argv)
    rows = [json.loads(x) for x in args.out.read_text().splitlines()] if args.out.exists() \
        else []
    if args.summary:
        print(summary(rows))
        return 0
    done = {(r["spec"], r["method"], r["seed"]) for r in rows}
    for method in args.methods:
        for _, spec in SCENES:
            if (spec, method, args.seed) in done:
                continue
            row = limit_row(spec, method, args.seed)
            with args.out.open("a") as f:
                f.write(json.dumps(row) + "\n")
            print(f"{method} {spec}: tau1 {row['tau_first']} tauinf {row['tau_term']} "
                  f"limit {row['limit']}", file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
