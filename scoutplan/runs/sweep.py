"""Sweeps: every (scene, method, follower instance, seed) of a YAML config, resumable.

A config (see ``docs/interface.md``)::

    scenes: [paper:map_112, "mars:1?gradient=high"]
    maps_dir: ../shared/data/scouting-ipp-maps      # optional
    methods: [path_aware, goal_aware]            # or instance id -> method and options:
    # methods:
    #   path_aware: {}
    #   pa_paper: {plugin: path_aware, preset: paper}
    #   mine: {plugin: "mypkg.scouts:MyScout", my_option: 3}   # a ScoutPolicy plug-in
    followers:                                      # instance id -> plugin and options
      astar: {plugin: grid_astar}
      rrt_5s: {plugin: ompl_rrtstar, time_limit: 5}
    seeds: [0, 1, 2]
    budget: 1200             # optional: scout seconds per episode
    scout_options: {}        # optional: flat scout options (v_max, a_max, preset, ...)
    arrays: false            # optional: true keeps paths, frames, path snapshots and the
                             # full history in each run file (default: false, small files)
    run_timeout_s: 600       # optional: wall seconds per run; an overrun is stopped

Results: ``DIR/config.json`` (the resolved config) and one file per finished run,
``DIR/runs/<scene>__<method_id>__<follower_id>__<seed>.json``. A run's scout options are
the sweep's ``scout_options`` with its method's options laid over them (a method's
``preset`` replaces the sweep's preset values, its explicit options override both; see
:func:`scoutplan.scout.presets.layer_options`). A run file appears only by
an atomic rename of a complete temporary file, so a killed sweep loses at most the runs
in flight, never leaves a partial file, and re-running skips what is there. Runs are
computed by worker processes (or Dask workers) and written by the parent alone.
A finished folder can be packed (:func:`pack_folder`, ``scoutplan pack DIR``) into one
``DIR/runs.jsonl.gz``; it reads and resumes as before, new runs going to ``runs/`` again.

A run that raises, overruns ``run_timeout_s`` or kills its worker process is recorded
as ``{"status": "FAILED", "failure": "error"|"timeout"|"crash", "error": ...}`` in its
run file (traceback in ``DIR/errors/<key>.txt``); the sweep goes on. Re-running retries
failed runs unless ``retry_failed=False`` (``--skip-failed``).
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import re
import time
import traceback
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from scoutplan._text import did_you_mean, one_line
from scoutplan.errors import ConfigError, SceneError, ScoutplanError
from scoutplan.followers import is_import_path
from scoutplan.runs.provenance import provenance
from scoutplan.runs.results_io import (
    FAILED,
    is_failed,
    load_runs,
    pack_runs,
    run_records,
    to_jsonable,
    write_json_atomic,
)

__all__ = [
    "RunSpec",
    "SweepConfig",
    "SweepSummary",
    "load_config",
    "load_runs",
    "pack_folder",
    "run_key",
    "run_sweep",
    "to_jsonable",
    "validate_config",
    "write_json_atomic",
]

_KEYS = ("scenes", "maps_dir", "methods", "followers", "seeds", "budget", "scout_options",
         "arrays", "run_timeout_s")
_REQUIRED = ("scenes", "methods", "followers", "seeds")
_NAME_RE = re.compile(r"^[A-Za-z0-9_.=-]+$")
_MAX_STEM = 80  # longer scene names are cut and suffixed with a hash

Progress = Callable[[str], None]


# -- config -----------------------------------------------------------------------------
@dataclass(frozen=True)
class SweepConfig:
    """A validated sweep config.

    Attributes
    ----------
    scenes : tuple of str
    methods : dict
        Method instance id -> ``{"plugin": method name, **scout options}`` (a list of
        names in the YAML gives ``{name: {"plugin": name}}``).
    followers : dict
        Instance id -> ``{"plugin": name, **options}``.
    seeds : tuple of int
    maps_dir : str or None
        Absolute folder of the authors' maps.
    budget : float or None
        Scout seconds per episode.
    scout_options : dict
        Flat scout options passed to :func:`scoutplan.core.episode.scout`.
    arrays : bool
        Keep paths, frames, the scout trajectory, path snapshots and the full history in
        each run file (default False: a run file then holds the scalars and a thinned
        history, a few kB, see :mod:`scoutplan.core.compact`).
    run_timeout_s : float or None
        Wall seconds per run; a run that overruns is stopped and recorded as failed.
    """

    scenes: tuple[str, ...]
    methods: dict[str, dict[str, Any]]
    followers: dict[str, dict[str, Any]]
    seeds: tuple[int, ...]
    maps_dir: str | None = None
    budget: float | None = None
    scout_options: dict[str, Any] = field(default_factory=dict)
    arrays: bool = False
    run_timeout_s: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """The resolved config as written to ``DIR/config.json``."""
        return {
            "scenes": list(self.scenes), "maps_dir": self.maps_dir,
            "methods": {k: dict(v) for k, v in self.methods.items()},
            "followers": {k: dict(v) for k, v in self.followers.items()},
            "seeds": list(self.seeds), "budget": self.budget,
            "scout_options": dict(self.scout_options), "arrays": self.arrays,
            "run_timeout_s": self.run_timeout_s,
        }

    def runs(self) -> list[RunSpec]:
        """Every combination, scene-major (so a worker's scene cache is reused)."""
        return [
            RunSpec(s, m, fid, self.followers[fid]["plugin"],
                    {k: v for k, v in self.followers[fid].items() if k != "plugin"}, seed,
                    self.methods[m]["plugin"],
                    {k: v for k, v in self.methods[m].items() if k != "plugin"})
            for s in self.scenes for fid in self.followers for m in self.methods
            for seed in self.seeds
        ]


@dataclass(frozen=True)
class RunSpec:
    """One episode of a sweep (``method`` is the method instance id, ``plugin`` the
    follower's planner)."""

    scene: str
    method: str
    follower_id: str
    plugin: str
    follower_options: dict[str, Any]
    seed: int
    method_plugin: str = ""
    method_options: dict[str, Any] = field(default_factory=dict)

    @property
    def key(self) -> str:
        """File stem ``<scene>__<method>__<follower_id>__<seed>`` (names sanitised)."""
        return run_key(self.scene, self.method, self.follower_id, self.seed)


def _sanitise(name: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_.=-]+", "_", name).strip("_.") or "scene"
    if len(s) > _MAX_STEM:
        digest = hashlib.sha1(name.encode()).hexdigest()[:8]
        s = f"{s[: _MAX_STEM - 9]}-{digest}"
    return s


def run_key(scene: str, method: str, follower_id: str, seed: int) -> str:
    """The file stem of a run: ``<scene>__<method>__<follower_id>__<seed>``.

    Examples
    --------
    >>> run_key("mars:1?gradient=high", "path_aware", "astar", 3)
    'mars_1_gradient=high__path_aware__astar__3'
    """
    return f"{_sanitise(scene)}__{method}__{follower_id}__{int(seed)}"


def _fail(where: str, problem: str) -> ConfigError:
    return ConfigError(f"{where}: {problem}")


def _str_list(raw: Any, key: str, where: str) -> tuple[str, ...]:
    if isinstance(raw, str):
        raw = [raw]
    if not isinstance(raw, list) or not raw:
        raise _fail(where, f"{key!r} must be a non-empty list")
    out = []
    for i, v in enumerate(raw):
        if not isinstance(v, str) or not v.strip():
            raise _fail(where, f"{key}[{i}] must be a non-empty string, got {v!r}")
        out.append(v.strip())
    dup = sorted({v for v in out if out.count(v) > 1})
    if dup:
        raise _fail(where, f"{key!r} lists {dup[0]!r} twice")
    return tuple(out)


def validate_config(raw: Any, *, base_dir: str | os.PathLike[str] | None = None,
                    where: str = "config", check_scenes: bool = True) -> SweepConfig:
    """Check a parsed config mapping and resolve it.

    Parameters
    ----------
    raw : mapping
        The parsed YAML.
    base_dir : path, optional
        The config file's folder: a relative ``maps_dir`` is looked up in the working
        directory first, then there.
    where : str
        Prefix of error messages (the config file's name).
    check_scenes : bool
        Build every scene once, so a bad spec fails before any run starts.

    Raises
    ------
    ConfigError, SceneError
        With one line naming the bad key (and a "did you mean" for misspelt keys,
        methods and followers).
    """
    from scoutplan.core.episode import _is_gain, make_config
    from scoutplan.followers import list_followers, make_follower
    from scoutplan.scenes import load_scene
    from scoutplan.scout.presets import layer_options

    if not isinstance(raw, Mapping):
        raise _fail(where, "a sweep config must be a YAML mapping of scenes, methods, "
                    "followers, seeds")
    for key in raw:
        if key not in _KEYS:
            raise _fail(where, f"unknown key {key!r}{did_you_mean(str(key), _KEYS)} "
                        f"(known: {', '.join(_KEYS)})")
    for key in _REQUIRED:
        if key not in raw:
            raise _fail(where, f"missing key {key!r}")

    scenes = _str_list(raw["scenes"], "scenes", where)
    stems: dict[str, str] = {}
    for s in scenes:
        stem = _sanitise(s)
        if stem in stems:
            raise _fail(where, f"scenes {stems[stem]!r} and {s!r} give the same file name "
                        f"{stem!r}; write one of them differently")
        stems[stem] = s

    methods = _methods(raw["methods"], where)

    followers_raw = raw["followers"]
    if not isinstance(followers_raw, Mapping) or not followers_raw:
        raise _fail(where, "'followers' must be a non-empty mapping of instance id -> "
                    "{plugin: NAME, options...}")
    followers: dict[str, dict[str, Any]] = {}
    for fid, spec in followers_raw.items():
        fid = str(fid)
        if not _NAME_RE.match(fid) or "__" in fid:
            raise _fail(where, f"followers: instance id {fid!r} must be a plain name "
                        "(letters, digits, _ . - =, no '__')")
        if isinstance(spec, str):  # shorthand: `astar: grid_astar`
            spec = {"plugin": spec}
        if not isinstance(spec, Mapping) or "plugin" not in spec:
            raise _fail(where, f"followers.{fid} must be a mapping with a 'plugin' key")
        plugin = spec["plugin"]
        names = list_followers()
        if plugin not in names and not is_import_path(plugin):
            raise _fail(where, f"followers.{fid}.plugin: unknown follower {plugin!r}"
                        f"{did_you_mean(str(plugin), names)} (known: {', '.join(names)})")
        opts = {str(k): v for k, v in spec.items() if k != "plugin"}
        try:
            make_follower(plugin, **opts)
        except ScoutplanError as e:
            raise _fail(where, f"followers.{fid}: {one_line(e)}") from None
        followers[fid] = {"plugin": plugin, **opts}

    seeds_raw = raw["seeds"]
    if not isinstance(seeds_raw, list) or not seeds_raw:
        raise _fail(where, "'seeds' must be a non-empty list of integers >= 0")
    for i, s in enumerate(seeds_raw):
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise _fail(where, f"seeds[{i}] must be an integer >= 0, got {s!r}")
    if len(set(seeds_raw)) != len(seeds_raw):
        raise _fail(where, "'seeds' lists a seed twice")
    seeds = tuple(int(s) for s in seeds_raw)

    maps_dir = None
    if raw.get("maps_dir") is not None:
        maps_dir = _resolve_dir(str(raw["maps_dir"]), base_dir, where)

    budget = raw.get("budget")
    if budget is not None:
        if isinstance(budget, bool) or not isinstance(budget, (int, float)) or \
                not (math.isfinite(budget) and budget > 0):
            raise _fail(where, f"'budget' must be a number of seconds > 0, got {budget!r}")
        budget = float(budget)
    scout_options = raw.get("scout_options") or {}
    if not isinstance(scout_options, Mapping):
        raise _fail(where, "'scout_options' must be a mapping")
    scout_options = {str(k): v for k, v in scout_options.items()}
    try:
        make_config(**scout_options)
    except ScoutplanError as e:
        raise _fail(where, f"scout_options: {one_line(e)}") from None
    for mid, spec in methods.items():
        opts = {k: v for k, v in spec.items() if k != "plugin"}
        try:
            # A plug-in's own options are its own; one that cannot be loaded fails its
            # runs (recorded FAILED with the reason), not the whole sweep.
            own, opts = _split_method_options(spec["plugin"], opts)
            make_config(**layer_options([scout_options, opts]))
            if own and _is_gain(spec["plugin"]):  # checked now, not in each run
                from scoutplan.scout.policy import make_policy

                make_policy(spec["plugin"], **own)
        except ScoutplanError as e:
            raise _fail(where, f"methods.{mid}: {one_line(e)}") from None
    arrays = raw.get("arrays", False)
    if not isinstance(arrays, bool):
        raise _fail(where, f"'arrays' must be true or false, got {arrays!r}")
    run_timeout = raw.get("run_timeout_s")
    if run_timeout is not None:
        run_timeout = check_run_timeout(run_timeout, where)

    if check_scenes:
        for i, s in enumerate(scenes):
            try:
                load_scene(s, maps_dir=maps_dir)
            except SceneError as e:
                raise SceneError(f"{where}: scenes[{i}]: {e}") from None
    return SweepConfig(scenes, methods, followers, seeds, maps_dir, budget, scout_options,
                       arrays, run_timeout)


def check_run_timeout(value: Any, where: str = "config") -> float:
    """``value`` as a per-run wall-time bound in seconds (a finite number > 0)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not (math.isfinite(value) and value > 0):
        raise ConfigError(f"{where}: 'run_timeout_s' must be a number of seconds > 0, "
                          f"got {value!r}")
    return float(value)


def _split_method_options(plugin: str, opts: dict[str, Any]
                          ) -> tuple[dict[str, Any], dict[str, Any]]:
    """A method's options as (its own, scout options); all scout options when a plug-in
    cannot be loaded (its runs will fail and say why)."""
    from scoutplan.scout.policy import PolicyError, split_options

    try:
        return split_options(plugin, opts)
    except PolicyError:
        return {}, {k: v for k, v in opts.items() if k == "preset"}


def _methods(raw: Any, where: str) -> dict[str, dict[str, Any]]:
    """``methods:`` as instance id -> ``{"plugin": name, **options}``: a list of names
    (each its own id) or a mapping of ids (``{}`` or no ``plugin``: the id is the name)."""
    if isinstance(raw, (str, list)):
        raw = {m: {} for m in _str_list(raw, "methods", where)}
    if not isinstance(raw, Mapping) or not raw:
        raise _fail(where, "'methods' must be a non-empty list of method names or a "
                    "mapping of instance id -> {plugin: NAME, options...}")
    from scoutplan.scout.policy import list_methods

    known = list_methods()
    out: dict[str, dict[str, Any]] = {}
    for mid, spec in raw.items():
        mid = str(mid)
        if not _NAME_RE.match(mid) or "__" in mid:
            raise _fail(where, f"methods: {mid!r} is not a plain name (letters, digits, "
                        "_ . - =, no '__')")
        if spec is None:
            spec = {}
        if isinstance(spec, str):  # shorthand: `pa: path_aware`
            spec = {"plugin": spec}
        if not isinstance(spec, Mapping):
            raise _fail(where, f"methods.{mid} must be a mapping of options "
                        "({plugin: NAME, preset: ..., ...})")
        plugin = spec.get("plugin", mid)
        if not isinstance(plugin, str) or (plugin not in known and not is_import_path(plugin)):
            what = f"methods.{mid}.plugin" if "plugin" in spec else "methods"
            raise _fail(where, f"{what}: unknown method {plugin!r}"
                        f"{did_you_mean(str(plugin), known)} (known: {', '.join(known)}; "
                        "or a package.module:Name import path)")
        out[mid] = {"plugin": plugin, **{str(k): v for k, v in spec.items() if k != "plugin"}}
    return out


def _resolve_dir(d: str, base_dir: str | os.PathLike[str] | None, where: str) -> str:
    p = Path(os.path.expanduser(d))
    candidates = [p] if p.is_absolute() else [Path.cwd() / p] + (
        [Path(base_dir) / p] if base_dir is not None else [])
    for c in candidates:
        if c.is_dir():
            return str(c.resolve())
    looked = " or ".join(str(c) for c in candidates)
    raise _fail(where, f"maps_dir {d!r} is not a folder (looked for {looked})")


def load_config(path: str | os.PathLike[str]) -> SweepConfig:
    """Read and validate a sweep config YAML file (see :func:`validate_config`)."""
    import yaml

    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"no such config file {p}")
    try:
        # libyaml where available (refuses absurd nesting at once); PyYAML also raises
        # ValueError (an impossible date) and RecursionError, not only YAMLError.
        raw = yaml.load(p.read_text(encoding="utf-8"),
                        Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except (OSError, UnicodeDecodeError, yaml.YAMLError, ValueError, TypeError,
            RecursionError) as e:
        raise ConfigError(f"{p}: not a readable YAML file ({one_line(e)})") from None
    return validate_config(raw, base_dir=p.parent, where=p.name)


# -- running ----------------------------------------------------------------------------
@dataclass
class SweepSummary:
    """What a call of :func:`run_sweep` did."""

    total: int
    skipped: int
    done: int
    failed: list[str] = field(default_factory=list)
    out_dir: str = ""

    @property
    def ok(self) -> bool:
        """True when every run of the config has a result file."""
        return not self.failed and self.skipped + self.done == self.total


@functools.lru_cache(maxsize=4)
def _scene(spec: str, maps_dir: str | None) -> Any:
    from scoutplan.scenes import load_scene

    return load_scene(spec, maps_dir=maps_dir)


def run_one(task: dict[str, Any]) -> dict[str, Any]:
    """Run one episode of a sweep (in a worker) and return its record or the error.

    Returns ``{"key", "record"}`` on success, ``{"key", "error"}`` on failure; never
    raises, so one bad run cannot stop the others.
    """
    from scoutplan.core.episode import scout
    from scoutplan.scout.presets import layer_options

    key = task["key"]
    try:
        # The folder the client found the scene's maps in (see _scene_folders), so a
        # worker without the client's $SCOUTPLAN_MAPS or data cache reads the same files.
        scene = _scene(task["scene"], task.get("scene_maps_dir") or task["maps_dir"])
        plugin = task.get("method_plugin") or task["method"]
        method_options = dict(task.get("method_options") or {})
        options = layer_options([task["scout_options"], method_options])
        result = scout(scene, method=plugin, follower=task["plugin"],
                       seed=task["seed"], follower_options=dict(task["follower_options"]),
                       budget=task["budget"], **options)
        record = result.to_dict(arrays=task["arrays"])
        # The config's scene string (not an alias's expansion) identifies the run; the
        # method instance id names the method, the plugin what ran.
        record.update(scene=task["scene"], method=task["method"], method_plugin=plugin,
                      method_options=method_options, follower_id=task["follower_id"],
                      follower_options=dict(task["follower_options"]), run_key=key)
        if task["maps_dir"]:  # lets `scoutplan plot RUN.json` rebuild a paper: scene
            record["maps_dir"] = task["maps_dir"]
        record.update(provenance())  # of the code that ran it (a cluster's worker's own)
        return {"key": key, "record": to_jsonable(record)}
    except Exception as e:  # reported per run; the sweep goes on
        return {"key": key, "failure": "error", "error": f"{type(e).__name__}: {one_line(e)}",
                "traceback": traceback.format_exc()}


def _scene_folders(scenes: tuple[str, ...], maps_dir: str | None) -> dict[str, str]:
    """Scene spec -> the absolute folder its ``paper:`` map was found in, here on the
    client: the config's ``maps_dir``, else ``$SCOUTPLAN_MAPS``, else the data cache (whose
    files were checked against the registry when found).

    Baked into each task, so that the workers (a Dask cluster's, whose environment may lack
    the variable or the cache) do not look again and cannot find other files or none."""
    from scoutplan.scenes import load_scene, parse_spec

    out: dict[str, str] = {}
    for spec in scenes:
        try:
            kind = parse_spec(spec)[0]
        except ScoutplanError:
            continue
        if kind == "paper":
            png = load_scene(spec, maps_dir=maps_dir).meta["png"]
            out[spec] = str(Path(png).resolve().parent)
    return out


_WARM_SCENE = "mars:0?size=32x24&resolution=2"


def warm_up() -> None:
    """Load (or compile) the numba kernels with one tiny episode, so that a worker's first
    run does not pay for them against its time bound."""
    from scoutplan.core.episode import scout

    scout(_scene(_WARM_SCENE, None), method="path_aware", follower="grid_astar", seed=0)
    _scene.cache_clear()


def run_one_bounded(task: dict[str, Any], timeout: float) -> dict[str, Any]:
    """:func:`run_one` in a worker process of the calling thread, within ``timeout``
    seconds (the Dask path: the Dask worker's thread only waits)."""
    from scoutplan.runs.workers import run_bounded

    return _from_outcome(run_bounded(_TARGET, task, timeout, init=_INIT))


_TARGET, _INIT = "scoutplan.runs.sweep:run_one", "scoutplan.runs.sweep:warm_up"


def _from_outcome(o: Any) -> dict[str, Any]:
    """A ``run_one``-style result from a :class:`~scoutplan.runs.workers.TaskOutcome`."""
    if o.ok:
        return o.value
    return {"key": o.task["key"], "failure": o.status, "error": o.error,
            "traceback": o.detail or o.error, "wall_time_s": o.seconds}


def _check_same_config(out: Path, cfg: SweepConfig) -> dict[str, Any] | None:
    """Refuse to mix runs of different settings under the same names in one folder.

    Returns the folder's previous ``config.json`` (None for a new folder)."""
    path = out / "config.json"
    if not path.is_file():
        return None
    try:
        old = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(old, dict):
        return None
    new = to_jsonable(cfg.to_dict())
    for key in ("budget", "scout_options", "arrays"):
        if old.get(key) != new.get(key):
            raise ConfigError(f"{out} holds a sweep with {key}={old.get(key)!r}, not "
                             f"{new.get(key)!r}; use another --out folder")
    old_methods = old.get("methods") or {}
    if isinstance(old_methods, list):  # written before methods had instance ids
        old_methods = {m: {"plugin": m} for m in old_methods}
    for mid, spec in old_methods.items():
        if mid in new["methods"] and new["methods"][mid] != spec:
            raise ConfigError(f"{out} holds method {mid!r} as {spec}, not "
                             f"{new['methods'][mid]}; use another id or --out folder")
    for fid, spec in (old.get("followers") or {}).items():
        if fid in new["followers"] and new["followers"][fid] != spec:
            raise ConfigError(f"{out} holds follower {fid!r} as {spec}, not "
                             f"{new['followers'][fid]}; use another id or --out folder")
    return old


def pack_folder(out_dir: str | os.PathLike[str]) -> tuple[int, int, int]:
    """Pack a sweep folder's run files into ``DIR/runs.jsonl.gz`` (see
    :func:`scoutplan.runs.results_io.pack_runs`), holding the sweep lock so that no sweep
    writes the folder meanwhile.

    Raises
    ------
    ConfigError
        If ``out_dir`` is not a folder or a sweep is running on it.
    ResultFileError
        If it holds no runs.
    """
    out = Path(out_dir)
    if not out.is_dir():
        raise ConfigError(f"{out} is not a sweep folder (no such folder)")
    with _Lock(out):
        return pack_runs(out)


class _Lock:
    """An exclusive lock on ``DIR/.lock`` so two sweeps never write the same folder."""

    def __init__(self, out: Path) -> None:
        self.path = out / ".lock"
        self.fd: int | None = None

    def __enter__(self) -> _Lock:
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            import fcntl
        except ImportError:  # not POSIX: no lock, the atomic writes still hold
            return self
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(self.fd)
            self.fd = None
            raise ConfigError(f"another sweep is running on {self.path.parent}") from None
        return self

    def __exit__(self, *exc: Any) -> None:
        if self.fd is not None:
            os.close(self.fd)  # closing releases the flock
            self.fd = None


def _fmt_s(s: float) -> str:
    s = max(int(round(s)), 0)
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else \
        (f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s")


def _fmt_t(v: Any) -> str:
    return "-" if v is None else f"{float(v):.1f}s"


def run_sweep(config: SweepConfig | Mapping[str, Any] | str | os.PathLike[str],
              out_dir: str | os.PathLike[str],
              *, jobs: int | None = None, scheduler: str | None = None,
              progress: Progress | None = None, run_timeout: float | None = None,
              retry_failed: bool = True, warn: Progress | None = None) -> SweepSummary:
    """Run every unfinished combination of a sweep config into ``out_dir``.

    Parameters
    ----------
    config : SweepConfig, mapping or path
        A validated config, a config as a dict (the YAML's keys: ``scenes``,
        ``methods``, ``followers``, ``seeds``, ...; relative folders are read from the
        working folder), or the path of its YAML file. Followers and methods registered
        in this process only (``register_follower``, ``register_method``) are known to
        runs in this process: give ``jobs=1`` for them (worker processes and Dask
        workers know what they can import: names, entry points, import paths).
    out_dir : path
        Result folder; created if missing. Finished runs already in it are skipped.
    jobs : int, optional
        Local worker processes (default: the number of CPUs). With 1 and no time bound
        the runs execute in this process.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``), or ``"local"`` for a local
        Dask cluster of ``jobs`` workers; needs ``dask.distributed``.
    progress : callable, optional
        Receives one line of text per finished run (done/total, status, ETA).
    run_timeout : float, optional
        Wall seconds per run, overriding the config's ``run_timeout_s``. Each run then
        executes in a worker process that is stopped when the run overruns.
    retry_failed : bool
        Re-run runs recorded as failed (default); False keeps them as they are.
    warn : callable, optional
        Receives one-line warnings and notes (another scoutplan version made the finished
        runs, a moved maps folder).

    Returns
    -------
    SweepSummary
        ``failed`` lists the runs recorded as failed when the call ends (new failures,
        and the kept ones when ``retry_failed`` is False).

    Raises
    ------
    ConfigError
        For a bad config, a folder holding a different sweep (other settings or other
        map files under the same scene names), a sweep already running on the folder,
        or a missing Dask.
    """
    from scoutplan.runs.resume import check_inputs, check_provenance, scene_inputs

    if isinstance(config, SweepConfig):
        cfg = config
    elif isinstance(config, Mapping):
        cfg = validate_config(dict(config), base_dir=Path.cwd(), where="config")
    else:
        cfg = load_config(config)
    say: Progress = progress or (lambda _line: None)
    tell: Progress = warn or (lambda _line: None)
    if jobs is not None and (isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1):
        raise ConfigError(f"jobs must be an integer >= 1, got {jobs!r}")
    timeout = cfg.run_timeout_s if run_timeout is None else \
        check_run_timeout(run_timeout, "--run-timeout")
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {out} exists and is not a folder")
    runs_dir = out / "runs"
    try:
        runs_dir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ConfigError(f"cannot create the result folder {runs_dir}: "
                          f"{e.strerror or one_line(e)}") from None
    with _Lock(out):
        old = _check_same_config(out, cfg)
        inputs = scene_inputs(cfg.scenes, cfg.maps_dir)
        if old is not None:
            check_inputs(out, old, cfg.maps_dir, inputs, tell)
        for stray in runs_dir.glob(".*.tmp"):  # left by a killed sweep; never complete
            stray.unlink(missing_ok=True)
        stored = dict((old or {}).get("inputs") or {})
        write_json_atomic(out / "config.json", {**cfg.to_dict(), "inputs": {**stored, **inputs}})
        specs = cfg.runs()
        records = run_records(out)
        finished = {k for k, d in records.items() if not is_failed(d)}
        failed = {k: d for k, d in records.items() if is_failed(d)}
        if finished:
            check_provenance(out, (records[k] for k in finished), tell)
        todo = [s for s in specs if s.key not in finished
                and (retry_failed or s.key not in failed)]
        kept = [s.key for s in specs if s.key in failed and not retry_failed]
        summary = SweepSummary(len(specs), len(specs) - len(todo), 0, failed=list(kept),
                               out_dir=str(out))
        retried = sum(s.key in failed for s in todo)
        say(f"sweep {out}: {summary.total} runs, {summary.skipped} already done"
            + (f" ({len(kept)} of them failed, kept)" if kept else "")
            + f", {len(todo)} to go" + (f" ({retried} failed before, retried)" if retried
                                        else ""))
        if not todo:
            return summary
        by_key = {s.key: s for s in todo}
        folders = _scene_folders(tuple(dict.fromkeys(s.scene for s in todo)), cfg.maps_dir)
        tasks = [{"key": s.key, "scene": s.scene, "scene_maps_dir": folders.get(s.scene),
                  "method": s.method,
                  "method_plugin": s.method_plugin or s.method,
                  "method_options": s.method_options, "follower_id": s.follower_id,
                  "plugin": s.plugin,
                  "follower_options": s.follower_options, "seed": s.seed,
                  "maps_dir": cfg.maps_dir, "budget": cfg.budget,
                  "scout_options": cfg.scout_options, "arrays": cfg.arrays} for s in todo]
        t0 = time.perf_counter()
        errors_dir = out / "errors"
        for n, res in enumerate(_execute(tasks, jobs, scheduler, timeout), start=1):
            key = res["key"]
            if "record" in res:
                write_json_atomic(runs_dir / f"{key}.json", res["record"])
                (errors_dir / f"{key}.txt").unlink(missing_ok=True)
                summary.done += 1
                r = res["record"]
                what = (f"{r['status']} tau1={_fmt_t(r['tau_first'])} "
                        f"tau*={_fmt_t(r['tau_opt'])} tau_end={_fmt_t(r['tau_term'])}")
            else:
                errors_dir.mkdir(exist_ok=True)
                write_text_atomic(errors_dir / f"{key}.txt", res.get("traceback") or res["error"])
                attempts = int((failed.get(key) or {}).get("attempts", 0) or 0) + 1
                write_json_atomic(runs_dir / f"{key}.json",
                                  _failed_record(by_key[key], res, attempts, cfg.maps_dir))
                summary.failed.append(key)
                what = f"FAILED ({res.get('failure', 'error')}) {res['error']}"
            elapsed = time.perf_counter() - t0
            eta = elapsed / n * (len(tasks) - n)
            say(f"[{summary.skipped + n}/{summary.total}] {key}: {what}  "
                f"(elapsed {_fmt_s(elapsed)}, ETA {_fmt_s(eta)})")
        return summary


def _failed_record(spec: RunSpec, res: Mapping[str, Any], attempts: int,
                   maps_dir: str | None) -> dict[str, Any]:
    """The run file of a run that ended without a result: who it was and why."""
    rec: dict[str, Any] = {
        "scene": spec.scene, "method": spec.method, "follower": spec.plugin,
        "follower_id": spec.follower_id, "follower_options": dict(spec.follower_options),
        "seed": spec.seed, "run_key": spec.key, "status": FAILED,
        "failure": res.get("failure", "error"), "error": res["error"], "attempts": attempts,
    }
    if res.get("wall_time_s") is not None:
        rec["wall_time_s"] = float(res["wall_time_s"])
    if maps_dir:
        rec["maps_dir"] = maps_dir
    rec.update(provenance())
    return rec


def write_text_atomic(path: Path, text: str) -> None:
    """``path.write_text(text)`` without a window in which the file is partial."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def _execute(tasks: list[dict[str, Any]], jobs: int | None, scheduler: str | None,
             timeout: float | None) -> Iterator[dict[str, Any]]:
    """Results of ``run_one`` over ``tasks`` in completion order.

    In this process for one job without a time bound; otherwise in bounded worker
    processes (:mod:`scoutplan.runs.workers`), so that a crash or an overrun costs one run.
    """
    if scheduler:
        yield from _execute_dask(tasks, jobs, scheduler, timeout)
        return
    n = jobs if jobs is not None else (os.cpu_count() or 1)
    n = min(n, len(tasks))
    if n <= 1 and timeout is None:
        for t in tasks:
            yield run_one(t)
        return
    from scoutplan.runs.workers import BoundedPool, WorkerStartError

    pool = BoundedPool(_TARGET, workers=n, timeout=timeout, init=_INIT)
    try:
        for o in pool.map_unordered(tasks):
            yield _from_outcome(o)
    except WorkerStartError as e:
        raise SweepWorkerError(f"cannot start a sweep worker process: {e}") from None


class SweepWorkerError(RuntimeError):
    """A worker process of the sweep could not start (not a fault of one run)."""


def _execute_dask(tasks: list[dict[str, Any]], jobs: int | None, address: str,
                  timeout: float | None) -> Iterator[dict[str, Any]]:
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ConfigError("--scheduler needs dask.distributed "
                         "(pip install 'dask[distributed]')") from None
    if address == "local":
        # dashboard on a free port: the default 8787 may be taken by another cluster.
        cluster = LocalCluster(n_workers=jobs or (os.cpu_count() or 1), threads_per_worker=1,
                               processes=True, dashboard_address=":0")
        client = Client(cluster)
    else:
        cluster = None
        try:
            client = Client(address, timeout=30)
        except OSError as e:
            raise ConfigError(f"cannot reach the Dask scheduler {address!r}: "
                             f"{one_line(e)}") from None
    try:
        # With a bound, the Dask worker's thread hands the run to a process of its own
        # and only waits, so a hang cannot take the Dask worker with it.
        futures = {client.submit(run_one_bounded, t, timeout, key=f"scoutplan-{t['key']}",
                                 pure=False) if timeout is not None else
                   client.submit(run_one, t, key=f"scoutplan-{t['key']}", pure=False): t
                   for t in tasks}
        for fut in as_completed(futures):
            try:
                yield fut.result()
            except Exception as e:  # the Dask worker died (KilledWorker) or the task broke
                yield {"key": futures[fut]["key"], "failure": "crash",
                       "error": f"the Dask task failed: {type(e).__name__}: {one_line(e)}"}
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


