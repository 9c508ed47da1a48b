"""One path-aware episode per shared authors' map (seed 0): its result JSON (with arrays),
its picture, its bounds figure and its animation, under results/episodes/.

    python experiments/make_episode_gifs.py --maps-dir ../shared/data/scouting-ipp-maps

Prints (and writes to OUT/gifs.txt) one line per map: verdict, taus, and the GIF's frame
count, stride and size. Without --maps-dir the maps come from $SCOUTPLAN_MAPS or the data
cache (``scoutplan data fetch``). An episode whose JSON already holds path snapshots is not
re-run (delete it to re-run); the pictures are always redrawn.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from scoutplan.cli import main as scoutplan
from scoutplan.pictures.animation import animate_episode, plot_bounds
from scoutplan.pictures.plotting import plot_episode
from scoutplan.runs.results_io import load_result
from scoutplan.scenes import load_scene

MAPS = ("map_102", "map_112", "map_115", "map_116", "map_122")


def _t(v: float | None) -> str:
    return "never" if v is None else f"{v:.1f} s"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps-dir", help="folder of the authors' maps")
    ap.add_argument("--out", type=Path, default=Path("results/episodes"))
    ap.add_argument("--maps", nargs="+", default=list(MAPS))
    ap.add_argument("--dpi", type=int, default=70)
    ap.add_argument("--max-frames", type=int, default=60)
    a = ap.parse_args(argv)
    lines = ["map      verdict  tau_first  tau_opt  tau_term  coverage  gif_frames  stride  "
             "gif_MB"]
    print(lines[0], flush=True)
    for name in a.maps:
        js = a.out / f"{name}.json"
        if not (js.is_file() and "path_snapshots" in load_result(js)):
            # path_aware by name: the default method changed (issue 29), these stay the
            # paper's method's episodes.
            argv_run = ["run", "--scene", f"paper:{name}", "--method", "path_aware", "--seed",
                        "0", "-q", "--out", str(js)]
            if a.maps_dir:
                argv_run += ["--maps-dir", a.maps_dir]
            if scoutplan(argv_run) != 0:
                return 2
        record = load_result(js)
        scene = load_scene(f"paper:{name}", maps_dir=a.maps_dir or record.get("maps_dir"))
        plot_episode(record, scene, a.out / f"{name}.png")
        plot_bounds(record, a.out / f"{name}_bounds.png")
        info = animate_episode(record, scene, a.out / f"{name}.gif", dpi=a.dpi,
                               max_frames=a.max_frames)
        line = (f"{name}  {record['status']:<8} {_t(record['tau_first']):>9}  "
                f"{_t(record['tau_opt']):>8}  {_t(record['tau_term']):>8}  "
                f"{record['coverage']:8.1%}  {info.frames:10d}  {info.stride:6d}  "
                f"{info.bytes / 1e6:6.2f}")
        print(line, flush=True)
        lines.append(line)
    (a.out / "gifs.txt").write_text("\n".join(lines) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
