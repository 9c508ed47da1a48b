"""The ``scoutplan`` command: ``run``, ``sweep``, ``plot``, ``animate``, ``export``,
``data``, ``list``.

Exit codes: 0 success; 2 bad input (unknown scene, method or follower, a bad file or
option: a :class:`~scoutplan.ScoutplanError` or a command-line usage error), one line on
stderr naming the problem; 1 anything else (a failed sweep run, or an internal error: a
bug, reported in one line that says so; ``SCOUTPLAN_DEBUG=1`` adds the traceback);
130 on Ctrl-C. No partial output file is ever left.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from scoutplan._text import one_line
from scoutplan.errors import OutputError, ScoutplanError
from scoutplan.scout.policy import DEFAULT_METHOD, PAPER_METHOD, default_method

if TYPE_CHECKING:  # the CLI imports the library lazily, per command
    from scoutplan.core.episode import ScoutConfig
    from scoutplan.scout.sensor import Camera

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2

DEBUG_ENV = "SCOUTPLAN_DEBUG"
"""Set to 1 to get the traceback of an internal error on stderr."""


class _UsageError(Exception):
    """Bad command-line input: reported as one line, exit code 2."""


class _Parser(argparse.ArgumentParser):
    """argparse, but an error is one line on stderr (no usage block) and exit code 2."""

    def error(self, message: str) -> NoReturn:
        raise _UsageError(f"{self.prog}: {message}")


def _err(line: str) -> None:
    sys.stderr.write(one_line(line) + "\n")
    sys.stderr.flush()


def _number(text: str, convert: type, ok: Callable[[Any], bool], expected: str) -> Any:
    """``convert(text)`` if ``ok`` of it, else an argparse error naming what was expected."""
    try:
        v = convert(text)
    except ValueError:
        v = None
    if v is None or not ok(v):
        raise argparse.ArgumentTypeError(f"{expected}, got {text!r}")
    return v


def _seed(text: str) -> int:
    return _number(text, int, lambda v: v >= 0, "seed must be an integer >= 0")


def _positive_float(text: str) -> float:
    return _number(text, float, lambda v: math.isfinite(v) and v > 0, "expected seconds > 0")


def _positive_int(text: str) -> int:
    return _number(text, int, lambda v: v >= 1, "expected an integer >= 1")


def _key_value(text: str) -> tuple[str, Any]:
    """``KEY=VALUE`` with VALUE read as a YAML scalar (5 -> int, 0.5, true, text)."""
    import yaml

    key, eq, value = text.partition("=")
    if not eq or not key.strip():
        raise argparse.ArgumentTypeError(f"expected KEY=VALUE, got {text!r}")
    try:
        parsed = yaml.safe_load(value) if value.strip() else ""
    except (yaml.YAMLError, ValueError, TypeError, RecursionError):  # "2001-13-45" too
        parsed = value
    if isinstance(parsed, (dict, list)):
        parsed = value  # only scalars; keep the text as given
    elif isinstance(parsed, str) and parsed.strip().lower() in ("inf", "+inf", "infinity"):
        parsed = math.inf  # horizon=inf (eq. 7 as written); YAML spells it .inf
    return key.strip(), parsed


def _options(pairs: Sequence[tuple[str, Any]] | None, flag: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs or []:
        if k in out:
            raise _UsageError(f"{flag} {k} is given twice")
        out[k] = v
    return out


def _build_parser() -> _Parser:
    p = _Parser(prog="scoutplan", description="Cooperative scout-follower planning: a scout "
                "drone explores unknown terrain so a rover finds its minimum-cost path.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser,
                           metavar="{run,sweep,plot,animate,export,pack,data,list}")

    r = sub.add_parser("run", help="one scouting episode -> JSON",
                       description="Run one scouting episode and write its result as JSON.")
    r.add_argument("--scene", default="default",
                   help="scene spec (default: %(default)s; see 'scoutplan list scenes')")
    r.add_argument("--method", default=None,
                   help="scout method: a name ('scoutplan list methods') or the import path "
                        f"package.module:Name of a ScoutPolicy (default: {DEFAULT_METHOD}; "
                        f"{PAPER_METHOD} with --scout-option preset=paper)")
    r.add_argument("--follower", default="grid_astar",
                   help="follower planner (default: %(default)s)")
    r.add_argument("--seed", type=_seed, default=0, help="seed (default: %(default)s)")
    r.add_argument("--maps-dir", help="folder of the authors' maps (paper: scenes; "
                   "default: $SCOUTPLAN_MAPS, then the data cache)")
    r.add_argument("--out", required=True, metavar="FILE.json", help="result file")
    r.add_argument("--plot", metavar="FILE.png", help="also draw the episode")
    r.add_argument("--budget", type=_positive_float, metavar="SECONDS",
                   help="scout time budget (simulated seconds)")
    r.add_argument("--follower-option", type=_key_value, action="append", metavar="KEY=VALUE",
                   help="follower option, repeatable (e.g. time_limit=5)")
    r.add_argument("--scout-option", type=_key_value, action="append", metavar="KEY=VALUE",
                   help="scout option, repeatable (e.g. preset=paper, v_max=8, a_max=2; "
                   "an explicit option overrides the preset's value)")
    r.add_argument("--no-arrays", action="store_true",
                   help="leave paths, frames and the trajectory out of the JSON")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")

    s = sub.add_parser("sweep", help="every combination of a YAML config -> result folder",
                       description="Run a sweep config; re-running resumes.")
    s.add_argument("config", metavar="CONFIG.yaml")
    s.add_argument("--out", required=True, metavar="DIR", help="result folder")
    s.add_argument("--jobs", type=_positive_int, help="worker processes (default: CPUs)")
    s.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler address, or 'local' (needs dask.distributed)")
    s.add_argument("--run-timeout", type=_positive_float, metavar="SECONDS",
                   help="wall-time bound per run (overrides the config's run_timeout_s); "
                   "an overrun is stopped and recorded as FAILED")
    s.add_argument("--skip-failed", action="store_true",
                   help="keep runs recorded as FAILED instead of retrying them")
    s.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")

    pl = sub.add_parser("plot", help="figures from a result folder or one run's JSON",
                        description="Draw the paper's figures from a sweep folder, or one "
                        "episode from its JSON.")
    pl.add_argument("source", metavar="DIR_OR_JSON")
    pl.add_argument("--out", metavar="FIGDIR", help="output folder (default: DIR/figures, "
                    "or beside the JSON)")
    pl.add_argument("--maps-dir", help="folder of the authors' maps (to redraw paper: scenes)")

    an = sub.add_parser("animate", help="one run's JSON -> GIF or MP4 of the episode",
                        description="Animate an episode from a result written with arrays: "
                        "explored area, scout track, optimistic and feasible paths, UB and "
                        "LB over time with the taus.")
    an.add_argument("result", metavar="RESULT.json")
    an.add_argument("--out", required=True, metavar="FILE.gif",
                    help="output: .gif (Pillow) or .mp4 (needs ffmpeg)")
    an.add_argument("--stride", type=_positive_int, metavar="N",
                    help="camera frames (2 Hz) per animation frame (default: at most "
                    "--max-frames frames)")
    an.add_argument("--max-frames", type=_positive_int, default=60, metavar="N",
                    help="frame cap when --stride is not given (default: %(default)s)")
    an.add_argument("--dpi", type=_positive_int, default=70,
                    help="resolution of the 8 x 3.6 in figure (default: %(default)s)")
    an.add_argument("--fps", type=_positive_int, default=10,
                    help="frames per second (default: %(default)s)")
    an.add_argument("--maps-dir", help="folder of the authors' maps (to redraw paper: scenes)")
    an.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")

    ex = sub.add_parser("export", help="a result folder or run JSON -> one table row per run",
                        description="Write a result folder's runs (or one run's JSON, "
                        "`scoutplan run --out`) as a table: one row per run, the scalar "
                        "fields as columns (nested ones as a.b).")
    ex.add_argument("source", metavar="DIR_OR_JSON")
    ex.add_argument("--out", required=True, metavar="FILE.csv",
                    help="output: .csv, or .parquet (needs pyarrow)")

    pk = sub.add_parser("pack", help="a finished sweep folder's run files -> one runs.jsonl.gz",
                        description="Pack DIR/runs/*.json into DIR/runs.jsonl.gz (about ten "
                        "times smaller; how the committed studies are stored). The folder "
                        "reads, plots and resumes as before; packing again merges new runs.")
    pk.add_argument("folder", metavar="DIR")

    da = sub.add_parser("data", help="the authors' maps: download into the data cache",
                        description="Data sets scoutplan can download (checked against the "
                        "sha256 registry shipped with the package).")
    dsub = da.add_subparsers(dest="data_command", required=True, parser_class=_Parser,
                             metavar="{fetch}")
    fe = dsub.add_parser("fetch", help="download the authors' maps and their YAMLs",
                         description="Download the authors' maps (default: all ten) from "
                         "$SCOUTPLAN_DATA_URL or the authors' repository, verify each "
                         "against the shipped sha256 registry, and keep them in the data "
                         "cache ($SCOUTPLAN_CACHE or the user cache), or in --dir.")
    fe.add_argument("names", nargs="*", metavar="NAME",
                    help="map names (map_112) or registry files (cfg/map_112.yaml)")
    fe.add_argument("--dir", metavar="DIR", help="put the files here instead of the cache")
    fe.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")

    ls = sub.add_parser("list", help="followers and methods with their options, scene kinds")
    ls.add_argument("what", choices=["followers", "methods", "scenes"])
    ls.add_argument("--maps-dir", help="also list the paper: maps in this folder")
    ls.add_argument("--names", action="store_true",
                    help="names only, one a line (followers, methods)")
    return p


# -- commands ---------------------------------------------------------------------------
def _cmd_run(a: argparse.Namespace) -> int:
    from scoutplan.core.episode import scout
    from scoutplan.runs.provenance import provenance
    from scoutplan.runs.results_io import to_jsonable, write_json_atomic
    from scoutplan.scenes import load_scene

    out = Path(a.out)
    if out.exists() and out.is_dir():
        raise _UsageError(f"--out {out} is a folder, not a file")
    _check_output(out, "--out", suffixes=(".json",))  # before minutes of scouting
    if a.plot:
        _check_output(Path(a.plot), "--plot")
    follower_options = _options(a.follower_option, "--follower-option")
    scout_options = _options(a.scout_option, "--scout-option")
    if a.method is None:
        a.method = default_method(scout_options)
    config = _check_run_names(a.method, a.follower, follower_options, scout_options)
    # Progress starts only once the input is known good: a bad-input failure stays a
    # single line on stderr.
    t0 = time.perf_counter()
    scene = load_scene(a.scene, maps_dir=a.maps_dir)
    say = (lambda _line: None) if a.quiet else _err
    h, w = scene.grid.shape
    say(f"scene {scene.name}: {w}x{h} cells at {scene.grid.resolution:g} m, start "
        f"({scene.start[0]:g}, {scene.start[1]:g}), goal ({scene.goal[0]:g}, "
        f"{scene.goal[1]:g}) [{time.perf_counter() - t0:.1f} s]")
    last = [time.perf_counter()]

    def progress(sim_t: float, coverage: float, mode: str) -> None:
        now = time.perf_counter()
        if now - last[0] >= 2.0:  # a line every couple of seconds is plenty
            last[0] = now
            say(f"  scouting: t={sim_t:7.1f} s  coverage {coverage:5.1%}  mode {mode}")

    note = _footprint_note(scene, config.camera)
    if note:
        _err(note)  # even with --quiet: the result says little about scouting
    say(f"scouting with {a.method}, follower {a.follower}, seed {a.seed}"
        + (f", budget {a.budget:g} s" if a.budget else ""))
    result = scout(scene, method=a.method, follower=a.follower, seed=a.seed,
                   follower_options=follower_options, budget=a.budget,
                   progress=None if a.quiet else progress, **scout_options)
    if not result.reproducible:
        _err(f"warning: not reproducible: follower {a.follower}'s answers can depend on "
             "wall time (a time_limit budget?); give it an iteration budget to repeat this "
             "run (the record says 'reproducible': false)")
    record = result.to_dict(arrays=not a.no_arrays)
    if a.scene.strip().lower() == "default":
        record["scene_alias"] = "default"
    if a.maps_dir:  # lets `scoutplan plot run.json` rebuild a paper: scene
        record["maps_dir"] = str(Path(a.maps_dir).resolve())
    record.update(provenance())
    record = to_jsonable(record)
    try:
        write_json_atomic(out, record)
    except OSError as e:
        raise OutputError(f"cannot write --out {out}: {e.strerror or one_line(e)}") from None

    def fmt(v: Any) -> str:
        return "never" if v is None else f"{v:.1f} s"

    def cost(v: Any) -> str:
        return str(v) if isinstance(v, str) else f"{v:.6g}"

    print(f"{record['status']}: tau_first {fmt(record['tau_first'])}, tau_opt "
          f"{fmt(record['tau_opt'])}, tau_term {fmt(record['tau_term'])}, coverage "
          f"{record['coverage']:.1%}, follower cost {cost(record['follower_cost'])}, "
          f"optimum {cost(record['optimal_cost'])} -> {out}")
    if a.plot:
        if a.no_arrays:
            say("--plot needs the arrays; drawing without paths and explored area")
        from scoutplan.pictures.plotting import plot_episode

        png = _writing(a.plot, lambda: plot_episode(record, scene, a.plot))
        say(f"episode drawn -> {png}")
    return EXIT_OK


def _check_output(out: Path, flag: str, suffixes: Sequence[str] = ()) -> None:
    """Fail in one line, before any work, on an output that cannot be written: a suffix
    the command does not write, or a folder that is not one or refuses a new file.

    Nothing is left behind: the probe file is removed, missing folders are not created
    (the writer creates them at the end)."""
    import tempfile

    if suffixes and out.suffix.lower() not in suffixes:
        hint = ""
        if out.suffix.lower() in (".csv", ".parquet"):
            hint = (f"; for a table row write the JSON, then `scoutplan export "
                    f"{out.with_suffix('.json')} --out {out}`")
        raise _UsageError(f"{flag} {out}: this command writes JSON; give a file ending in "
                          f"{' or '.join(suffixes)}{hint}")
    folder = out.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent  # the writer creates the missing ones
    if not folder.is_dir():
        raise OutputError(f"cannot write {flag} {out}: {folder} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".scoutplan-probe-")
    except OSError as e:
        raise OutputError(f"cannot write {flag} {out}: no new file can be made in {folder} "
                          f"({e.strerror or one_line(e)})") from None
    os.close(fd)
    os.unlink(probe)


_FOOTPRINT_SHARE = 0.5
"""A first frame that sees at least this share of the map gets a note (see below)."""


def _footprint_note(scene: Any, camera: Camera) -> str | None:
    """A one-line note when ``camera``'s first frame, at the start, already sees most of
    the map (a 19 m ROS map under the 40 m footprint): the episode is then decided before
    the scout flies, and its taus say nothing about scouting. None otherwise."""
    grid = scene.grid
    i0, i1, j0, j1 = camera.window(*scene.start, grid.origin, grid.resolution, grid.shape)
    share = (i1 - i0) * (j1 - j0) / grid.cost.size
    if share < _FOOTPRINT_SHARE:
        return None
    xmin, ymin, xmax, ymax = grid.bounds
    side = min(xmax - xmin, ymax - ymin)
    # An altitude whose footprint is a quarter of the map's shorter side.
    altitude = camera.altitude * side / 4 / camera.footprint
    seen = (f"all of this {xmax - xmin:g} x {ymax - ymin:g} m map from the start, so the "
            "episode is decided in the first frame" if share == 1 else
            f"{share:.0%} of this {xmax - xmin:g} x {ymax - ymin:g} m map from the start, so "
            "the scout has little left to explore")
    return (f"note: the camera's {camera.footprint:g} m footprint (altitude "
            f"{camera.altitude:g} m, fov_deg {camera.fov_deg:g}) sees {seen}; a smaller "
            f"footprint, e.g. --scout-option altitude={altitude:.3g}, makes the scout explore")


def _writing(target: Any, write: Callable[[], Any]) -> Any:
    """``write()``, with an OS error (unwritable folder, disk full) made an OutputError."""
    try:
        return write()
    except OSError as e:
        raise OutputError(f"cannot write {target}: {e.strerror or one_line(e)}") from None


def _check_run_names(method: str, follower: str, follower_options: dict[str, Any],
                     scout_options: dict[str, Any]) -> ScoutConfig:
    """Fail fast on a bad method, follower or option, before any scene is built (a
    plug-in method is imported and built here: one that cannot be is one line, exit 2).
    Returns the scout settings the run will fly: the method's scout defaults beneath the
    given options, a plug-in's own options split off."""
    from scoutplan.core.episode import make_config
    from scoutplan.followers import make_follower
    from scoutplan.scout.gains import with_scout_defaults
    from scoutplan.scout.policy import make_policy, scout_defaults, split_options

    own, rest = split_options(method, scout_options)
    policy = make_policy(method, **own)
    make_follower(follower, **follower_options)
    return make_config(**with_scout_defaults(scout_defaults(policy), rest))


def _cmd_sweep(a: argparse.Namespace) -> int:
    from scoutplan.runs.sweep import SweepWorkerError, load_config, run_sweep

    cfg = load_config(a.config)
    try:
        summary = run_sweep(cfg, a.out, jobs=a.jobs, scheduler=a.scheduler,
                            progress=None if a.quiet else _err, run_timeout=a.run_timeout,
                            retry_failed=not a.skip_failed, warn=_err)
    except SweepWorkerError as e:  # the environment, not the input: exit 1
        _err(f"error: {e}")
        return EXIT_FAILED
    if summary.failed:
        retry = "re-run without --skip-failed" if a.skip_failed else "re-run the same command"
        _err(f"{len(summary.failed)} run(s) failed (recorded as FAILED in "
             f"{Path(a.out) / 'runs'}, details in {Path(a.out) / 'errors'}); {retry} to "
             "retry them")
        return EXIT_FAILED
    if not a.quiet:
        _err(f"sweep complete: {summary.total} runs in {a.out} ({summary.done} new)")
    return EXIT_OK


def _cmd_plot(a: argparse.Namespace) -> int:
    from scoutplan.pictures.plotting import plot_episode, plot_results

    src = Path(a.source)
    if src.is_dir():
        written = _writing(a.out or src, lambda: plot_results(src, a.out))
        for p in written:
            print(p)
        return EXIT_OK
    if not src.is_file():
        raise _UsageError(f"no such result folder or file {src}")
    from scoutplan.pictures.animation import plot_bounds
    from scoutplan.runs.results_io import load_result
    from scoutplan.scenes import load_scene

    record = load_result(src)

    scene = load_scene(str(record["scene"]), maps_dir=a.maps_dir or record.get("maps_dir"))
    out = Path(a.out) / f"{src.stem}.png" if a.out else src.with_suffix(".png")
    print(_writing(out, lambda: plot_episode(record, scene, out)))
    if record.get("history"):  # the bounds over time beside it
        bounds = out.with_name(f"{out.stem}_bounds.png")
        print(_writing(bounds, lambda: plot_bounds(record, bounds)))
    return EXIT_OK


def _cmd_animate(a: argparse.Namespace) -> int:
    from scoutplan.pictures.animation import animate_episode, check_request
    from scoutplan.runs.results_io import load_result
    from scoutplan.scenes import load_scene

    record = load_result(a.result)
    check_request(record, a.out)  # before the scene is built or anything is drawn
    scene = load_scene(str(record["scene"]), maps_dir=a.maps_dir or record.get("maps_dir"))
    last = [time.perf_counter()]

    def progress(k: int, n: int) -> None:
        now = time.perf_counter()
        if not a.quiet and (now - last[0] >= 2.0 or k == n):
            last[0] = now
            _err(f"  drawing frame {k}/{n}")

    info = _writing(a.out, lambda: animate_episode(
        record, scene, a.out, stride=a.stride, max_frames=a.max_frames, dpi=a.dpi, fps=a.fps,
        progress=progress))
    print(f"{info.frames} frames (stride {info.stride}), {info.bytes / 1e6:.2f} MB -> "
          f"{info.path}")
    return EXIT_OK


def _cmd_export(a: argparse.Namespace) -> int:
    from scoutplan.runs.export import export_runs

    src = Path(a.source)
    if not src.exists():
        raise _UsageError(f"no such result folder or run file {src} (export reads a sweep "
                          "folder or one run's JSON)")
    info = _writing(a.out, lambda: export_runs(src, a.out))
    print(f"{info.rows} runs x {len(info.columns)} columns -> {info.path}")
    return EXIT_OK


def _cmd_pack(a: argparse.Namespace) -> int:
    from scoutplan.runs.sweep import pack_folder

    n, before, after = pack_folder(a.folder)
    print(f"{n} runs -> {Path(a.folder) / 'runs.jsonl.gz'} "
          f"({before / 1e6:.2f} MB -> {after / 1e6:.2f} MB)")
    return EXIT_OK


def _cmd_data(a: argparse.Namespace) -> int:
    from scoutplan.maps import data

    dest = Path(a.dir) if a.dir else data.maps_cache_dir()
    data.files_of(a.names or None)  # an unknown name fails before any download
    got = data.fetch_maps(a.names or None, dest, progress=None if a.quiet else _err)
    new = sum(f.action == "downloaded" for f in got)
    print(f"{len(got)} file(s) verified in {dest} ({new} downloaded from {data.data_url()}, "
          f"{len(got) - new} already there)")
    return EXIT_OK


def _cmd_list(a: argparse.Namespace) -> int:
    from scoutplan import describe

    if a.what == "followers":
        if a.names:
            from scoutplan.followers import list_followers

            names = list_followers()
        else:
            names = describe.format_plugins(describe.describe_followers())
            names.append("(options: --follower-option KEY=VALUE, or under a follower id in a "
                         "sweep config)")
    elif a.what == "methods":
        if a.names:
            from scoutplan.scout.policy import list_methods

            names = list(list_methods())
        else:
            names = describe.format_plugins(describe.describe_methods())
            # The oracle knows the true map: a limit to compare with, marked as such.
            names = [f"oracle  (clairvoyant reference: knows the true map; not for real "
                     f"use) {line[len('oracle  '):]}" if line.startswith("oracle  ") else line
                     for line in names]
            names.append("scout options, for every method (--scout-option KEY=VALUE, or a "
                         "sweep's scout_options):")
            names.extend(describe.format_options(describe.describe_scout_options()))
    else:
        from scoutplan.maps import data
        from scoutplan.scenes import (
            DEFAULT_SCENE,
            list_paper_maps,
            list_scene_kinds,
            scene_kind_help,
        )

        names = [scene_kind_help(k) for k in list_scene_kinds()]
        names.append(f"default  the built-in scene: {DEFAULT_SCENE}")
        maps_dir = a.maps_dir or os.environ.get("SCOUTPLAN_MAPS")
        papers = set(list_paper_maps(maps_dir) if maps_dir else [])
        papers |= set(list_paper_maps(data.maps_cache_dir()))
        names.extend(f"paper:{n}" for n in sorted(papers))
    for n in names:
        print(n)
    return EXIT_OK


_COMMANDS = {"run": _cmd_run, "sweep": _cmd_sweep, "plot": _cmd_plot, "animate": _cmd_animate,
             "export": _cmd_export, "pack": _cmd_pack, "data": _cmd_data, "list": _cmd_list}


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``scoutplan`` command; returns the exit code.

    Parameters
    ----------
    argv : sequence of str, optional
        Arguments without the program name (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        0 on success; 2 on bad input (a :class:`~scoutplan.ScoutplanError` or a usage
        error; one line on stderr); 1 if some sweep runs failed or on an internal error
        (one line saying it is a bug; ``SCOUTPLAN_DEBUG=1`` adds the traceback); 130 on
        Ctrl-C.
    """
    parser = _build_parser()
    try:
        args = parser.parse_args(list(argv) if argv is not None else None)
        return _COMMANDS[args.command](args)
    except (_UsageError, ScoutplanError) as e:
        # Only our typed input errors are the user's fault.
        _err(f"error: {e}")
        return EXIT_USAGE
    except BrokenPipeError:  # `scoutplan list followers | head`: the reader left
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except KeyboardInterrupt:
        _err("interrupted")
        return 130
    except Exception as e:  # noqa: BLE001 - anything else is a bug of ours: say so
        return _internal_error(e)


def _internal_error(e: BaseException) -> int:
    """Report an unexpected exception in one line (the traceback with SCOUTPLAN_DEBUG=1)."""
    if os.environ.get(DEBUG_ENV, "").strip() not in ("", "0"):
        traceback.print_exc(file=sys.stderr)
    _err(f"internal error (a bug in scoutplan, not a problem with your input): "
         f"{type(e).__name__}: {one_line(e)}; run again with {DEBUG_ENV}=1 for the "
         "traceback, and please report it")
    return EXIT_FAILED


if __name__ == "__main__":  # python -m scoutplan.cli
    sys.exit(main())
