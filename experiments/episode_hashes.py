"""Print a hash of each episode's result JSON (wall-clock fields left out).

A refactoring or a speed-up that claims "the same episodes bit for bit" is checked by
running this before and after the change and comparing the two printouts::

    python experiments/episode_hashes.py --maps-dir ../shared/data/scouting-ipp-maps > before.txt
    ... change ...
    python experiments/episode_hashes.py --maps-dir ../shared/data/scouting-ipp-maps > after.txt
    diff before.txt after.txt

Each line: scene, method, follower, seed, status, tau_term, and the sha256 of the JSON
record with ``wall_time_s`` and ``timings`` removed (the only fields that depend on the
machine), and the run's options and ``reproducible`` (facts about the run, not the
episode). Scenes whose data is missing are skipped with a note on stderr.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys

import scoutplan as sp
from scoutplan.core.episode import RUN_METADATA

SCENES = ["default", "mars:3?gradient=high&obstacles=0.25",
          "paper:map_102", "paper:map_112", "paper:map_115", "paper:map_116", "paper:map_122"]
METHODS = ["path_aware", "goal_aware"]


# Left out of the hash: the wall-clock fields (they depend on the machine), and what the
# record says about the run rather than the episode: the options as given and resolved,
# and `reproducible` (issue 30 added them; the episodes they describe are the same).
_NOT_EPISODE = ("wall_time_s", "timings", *RUN_METADATA)


def record_hash(res: sp.EpisodeResult) -> str:
    """sha256 of the result's JSON with the wall-clock fields removed."""
    d = res.to_dict(arrays=True)
    for key in _NOT_EPISODE:
        d.pop(key, None)
    text = json.dumps(d, sort_keys=True, allow_nan=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps-dir", default=None)
    ap.add_argument("--seeds", type=int, default=2, help="seeds 0..N-1 (default 2)")
    ap.add_argument("--scenes", nargs="*", default=SCENES)
    ap.add_argument("--methods", nargs="*", default=METHODS)
    ap.add_argument("--replan", choices=["auto", "hold", "frame", "step"], default="auto",
                    help="the scout's replan option (default auto; 'frame' gives the "
                         "episodes of the code before 'hold' existed)")
    a = ap.parse_args()
    opts = {} if a.replan == "auto" else {"replan": a.replan}
    for spec in a.scenes:
        try:
            scene = sp.load_scene(spec, maps_dir=a.maps_dir)
        except sp.ScoutplanError as e:
            print(f"skip {spec}: {e}", file=sys.stderr)
            continue
        for method in a.methods:
            for seed in range(a.seeds):
                r = sp.scout(scene, method=method, follower="grid_astar", seed=seed, **opts)
                print(f"{spec:40s} {method:12s} grid_astar {seed} {r.status.name:16s} "
                      f"{r.tau_term} {record_hash(r)}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
