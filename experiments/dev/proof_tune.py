"""Issue 10's tuning trials: proof_aware variants against path_aware on tuning scenes.

The variants: proof_aware's route and reveal penalty (``pa`` is its defaults: the
``band`` route, its band at 1.1, legs at penalty 8 after it; ``bandB`` the band at B;
``pa_legs`` the legs route alone at penalty 8, its defaults of stop 14; ``pa_direct``
the direct route at our default penalty 2, its defaults before; ``legsP`` the legs route
at penalty P), its threat weight on legs at 8 (``twX``), the legs route under the path-aware gain
(``path_legs``), the clairvoyant ``oracle`` on its direct flights and on legs at
penalty 8 (``oracle_legs``), and the ``lanes`` route (a boustrophedon sweep) under the
path-aware gain, the proof-aware gain and the exploration gain (``mower``: the
lawnmower). (Stop 10's weight variants on the direct route, ``tw01``, ``p6`` and
``fr20``, are in this file's history; none beat the defaults.)

The tuning scenes (``mars:21``-``mars:26``, seeds 0-2) are not in
``experiments/configs/proof.yaml``, whose procedural scenes stay held out. ``run`` appends
one JSON line per episode to ``--out`` (a killed run resumes: episodes already in the
file are skipped); ``summary`` prints each variant's mean tau_inf and tau* as multiples
of path_aware's over the (scene, seed) pairs both finished, and its coverage.

    python experiments/dev/proof_tune.py run --out results/proof/tuning.jsonl
    python experiments/dev/proof_tune.py summary results/proof/tuning.jsonl
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

import scoutplan as sp
from scoutplan.scout.gains import Exploration, GainStrategy, PathAware, register_method
from scoutplan.scout.proof import Oracle, ProofAware

# The variants tried (ProofAware's defaults: threat_weight 0.05, power 2, band 1.1;
# flown on route "band" at reveal penalty 8, its scout defaults).
VARIANTS: dict[str, Callable[..., GainStrategy]] = {
    "pa": ProofAware,
    **{f"band{b:g}": (lambda b=b: ProofAware(band=b)) for b in (1.02, 1.05, 1.2)},
    "pa_legs": ProofAware,
    "pa_direct": ProofAware,
    **{f"legs{p:g}": ProofAware for p in (0.0, 2.0, 4.0, 16.0, 32.0)},
    **{f"tw{w:g}": (lambda w=w: ProofAware(threat_weight=w)) for w in (0.01, 0.02, 0.2)},
    "path_legs": PathAware,
    # The clairvoyant reference on its direct flights, and on proof_aware's legs.
    "oracle": Oracle,
    "oracle_legs": Oracle,
    # The sweep route (TreeConfig route="lanes") under three gains; the exploration
    # gain makes it the lawnmower baseline. The classes take the scout's gain options.
    "path_lanes": PathAware,
    "proof_lanes": ProofAware,
    "mower": Exploration,
}
# Scout options of a variant besides its gain (default: none beyond the method's own).
OPTIONS: dict[str, dict[str, object]] = {
    "pa_legs": {"route": "legs"},
    # Flown on proof_aware's defaults of their time (legs at 8) and the oracle's then
    # (direct at 2).
    **{f"tw{w:g}": {"route": "legs"} for w in (0.01, 0.02, 0.2)},
    "oracle": {"route": "direct", "reveal_penalty": 2.0},
    "pa_direct": {"route": "direct", "reveal_penalty": 2.0},
    **{f"legs{p:g}": {"route": "legs", "reveal_penalty": p} for p in (0.0, 2.0, 4.0, 16.0, 32.0)},
    "path_legs": {"route": "legs"},
    "oracle_legs": {"route": "legs", "reveal_penalty": 8.0},
    **{k: {"route": "lanes"} for k in ("path_lanes", "proof_lanes", "mower")},
}
SCENES = [f"mars:{k}" for k in range(21, 27)]


def run(out: Path, methods: list[str], scenes: list[str], seeds: list[int]) -> None:
    for k, f in VARIANTS.items():
        register_method(k, f)
    done = {(r["scene"], r["seed"], r["method"]) for r in read(out)}
    with out.open("a", encoding="utf-8") as f:
        for scene in scenes:
            sc = sp.load_scene(scene)
            for seed in seeds:
                for m in methods:
                    if (scene, seed, m) in done:
                        continue
                    t0 = time.process_time()
                    r = sp.scout(sc, method=m, seed=seed, budget=1500, **OPTIONS.get(m, {}))
                    f.write(json.dumps({
                        "scene": scene, "seed": seed, "method": m, "status": r.status.name,
                        "tau_first": r.tau_first, "tau_opt": r.tau_opt,
                        "tau_term": r.tau_term, "coverage": round(r.coverage, 3),
                        "cpu_s": round(time.process_time() - t0, 1)}) + "\n")
                    f.flush()


def read(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()
            if line.strip()]


def summary(path: Path, common: list[str]) -> list[str]:
    by: dict[tuple[str, int], dict[str, dict]] = {}
    for r in read(path):
        by.setdefault((r["scene"], r["seed"]), {})[r["method"]] = r
    out = [f"# python experiments/dev/proof_tune.py summary {path}"
           + (f" --common {' '.join(common)}" if common else "")]
    ran = [m for m in VARIANTS if any(m in v for v in by.values())]
    out += _ratios(by, ran, [], "each variant over the pairs it and path_aware finished")
    if common:
        out += _ratios(by, common, common, "over the pairs path_aware and all of "
                       f"{', '.join(common)} finished (like for like)")
    out.append("# per pair: tau_inf [s] of path_aware and each variant ran")
    for (scene, seed), v in sorted(by.items()):
        cells = " ".join(f"{m}={v[m]['tau_term']:.1f}" if m in v and
                         math.isfinite(v[m]["tau_term"]) else f"{m}=–"
                         for m in ["path_aware", *ran])
        out.append(f"{scene} seed {seed}: {cells}")
    return out


def _ratios(by: dict[tuple[str, int], dict[str, dict]], methods: list[str],
            need: list[str], title: str) -> list[str]:
    out = [f"# {title}: mean tau_inf and tau* / path_aware's, mean coverage",
           f"{'variant':11} {'pairs':>5} {'tau_inf':>8} {'tau*':>7} {'coverage':>17}"]
    for m in methods:
        ps = [v for v in by.values() if all(k in v for k in ("path_aware", m, *need))]
        if not ps:
            continue
        mean = {k: (np.mean([p[m][k] for p in ps]), np.mean([p["path_aware"][k] for p in ps]))
                for k in ("tau_term", "tau_opt", "coverage")}
        out.append(f"{m:11} {len(ps):5d} {mean['tau_term'][0] / mean['tau_term'][1]:7.3f}x "
                   f"{mean['tau_opt'][0] / mean['tau_opt'][1]:6.3f}x "
                   f"{mean['coverage'][0]:.3f} vs {mean['coverage'][1]:.3f}")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run")
    r.add_argument("--out", type=Path, required=True)
    r.add_argument("--methods", nargs="+", default=["path_aware", *VARIANTS])
    r.add_argument("--scenes", nargs="+", default=SCENES)
    r.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    s = sub.add_parser("summary")
    s.add_argument("file", type=Path)
    s.add_argument("--common", nargs="*", default=[], help="also compare these variants "
                   "over the pairs all of them finished")
    a = ap.parse_args(argv)
    if a.cmd == "run":
        unknown = sorted(set(a.methods) - {"path_aware", *VARIANTS})
        if unknown:
            print(f"error: unknown variant {unknown[0]!r} (known: path_aware, "
                  f"{', '.join(VARIANTS)})", file=sys.stderr)
            return 2
        run(a.out, a.methods, a.scenes, a.seeds)
        return 0
    unknown = sorted(set(a.common) - set(VARIANTS)) if a.cmd == "summary" else []
    if unknown:
        print(f"error: unknown variant {unknown[0]!r} (known: {', '.join(VARIANTS)})",
              file=sys.stderr)
        return 2
    print("\n".join(summary(a.file, a.common)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
