"""One scouting episode: the paper's Alg. 1 loop and its result."""

from __future__ import annotations

import copy
import dataclasses
import enum
import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from scoutplan._text import did_you_mean
from scoutplan.core.compact import encode_path_snapshots, thin_history
from scoutplan.core.knowledge import PartialMap
from scoutplan.core.verdict import FollowerSide, Verdict
from scoutplan.errors import OutputError, PlanningError, ScoutplanError
from scoutplan.followers import FollowerPlanner, make_follower
from scoutplan.scenes import Scene
from scoutplan.scout.gains import GainConfig, with_scout_defaults
from scoutplan.scout.motion import MotionModel
from scoutplan.scout.policy import (
    GainPolicy,
    PolicyError,
    ScoutPolicy,
    ScoutState,
    check_target,
    default_method,
    make_policy,
    method_label,
    scout_defaults,
    split_options,
)
from scoutplan.scout.presets import apply_preset, list_presets
from scoutplan.scout.sensor import Camera
from scoutplan.scout.tree import TreeConfig

__all__ = ["AUTO_STEP_CELLS", "EpisodeResult", "EpisodeStatus", "ScoutConfig", "ScoutEpisode",
           "make_config", "reachable_cells", "replan_mode", "scout", "scout_option_names",
           "start_episode"]

#: ``replan="auto"`` re-plans an exactly optimal follower at every frame (as "hold") on
#: maps of at most this many cells, and at the scout's planning steps (as "step") on
#: larger ones. Per-frame planning keeps every verdict exact to the frame, as the
#: paper's Alg. 1 and its scenes (640 x 480) have it, and costs little there; on large
#: terrains its whole-map work per update dominates the episode while a verdict one
#: flight segment later is a tiny share of it (issue 13, results/scale/auto_step*.txt:
#: 2560 x 1920 episodes 1.22-1.35x faster, tau_inf later by 0 to 2.2 s in 4900 to 6500
#: s, the same verdicts). 2**21 cells (about 1448 x 1448)
#: keeps per-frame planning on every scene of the studies in results/ (the largest are
#: 1280 x 960) and on every map in ../shared/data.
AUTO_STEP_CELLS = 1 << 21

# tau* read as the authors read it: the feasible cost within these fractions of the optimum.
_OPT_TOLERANCES = {"tau_opt_1pct": 0.01, "tau_opt_5pct": 0.05}


class EpisodeStatus(enum.Enum):
    """How an episode terminated.

    ``OPTIMAL`` and ``INFEASIBLE`` are verdicts (proofs); the other three say why the
    episode stopped without one. With a complete follower (grid A*) an episode without
    a budget always ends in a verdict; ``EXPLORED_NO_VERDICT`` and ``MAX_TIME_REACHED``
    arise with incomplete followers (sampling planners on a short budget).
    """

    OPTIMAL = "optimal"
    """The follower's c_min optimistic path lies in explored space, and no cell it
    depends on was revealed since it was planned. For an exactly optimal follower (grid
    A*) that path is the optimum (Cor. 1). For an asymptotically optimal one (RRT*,
    PRM*) it is *the follower's* optimum: the best path it found with every unknown cell
    at the lowest possible cost is now known to be feasible at that cost, so the scout
    can tell it nothing more; how far that is from the true optimum depends on the
    follower's own search, and every record says so in ``cost_ratio_to_exact``."""
    INFEASIBLE = "infeasible"
    """No optimistic path exists: no path can exist (Prop. 2)."""
    BUDGET_EXHAUSTED = "budget_exhausted"
    """The scout's time budget (``budget=``, ``--budget``) ran out first."""
    EXPLORED_NO_VERDICT = "explored_no_verdict"
    """The whole map was seen and still no verdict: the follower found no path although
    one may exist (an incomplete follower), so there was nothing left to learn."""
    MAX_TIME_REACHED = "max_time_reached"
    """No budget was given and the safety cap ``ScoutConfig.max_time`` ran out first."""


@dataclass
class EpisodeResult:
    """Everything an episode produced; ``to_dict`` gives the JSON of the CLI's ``run``.

    Times are simulated scout seconds (flight time); ``None`` if never reached.

    Attributes
    ----------
    scene, method, follower : str
        Scene spec, method name (or, in a sweep, the method instance id), follower name
        (or instance id).
    seed : int
    status : EpisodeStatus
    tau_first : float or None
        First time a feasible path existed.
    tau_opt : float or None
        First time the feasible path's cost equalled ``optimal_cost`` (within the
        follower's tolerance).
    tau_term : float or None
        Termination time (set for OPTIMAL and INFEASIBLE).
    tau_opt_1pct, tau_opt_5pct : float or None
        First time the feasible path's cost was within 1 % / 5 % of ``optimal_cost``
        (the authors read tau* so; they sample every 10 s, we at every frame).
    coverage : float
        Explored fraction of the scene's cells at termination, in [0, 1].
    free_coverage : float
        Explored fraction of the follower-traversable cells at termination (the paper's
        "explored free space"), in [0, 1].
    reachable_coverage : float
        Explored fraction of the free space reachable from the start (the authors' flood
        fill: traversable cells 4-connected to the start cell, which is what an
        8-connected follower without corner cutting can reach), in [0, 1].
    method_plugin : str
        The registered method that ran (equal to ``method`` outside a sweep).
    follower_cost : float
        Cost of the final feasible path (inf if none).
    optimal_cost : float
        The same follower on the fully known map (inf if the goal is unreachable).
    exact_optimal_cost : float
        The exact 8-connected optimum on the true map (grid A*, no corner cutting), the
        same reference for every follower; ``cost_ratio_to_exact`` is
        ``follower_cost / exact_optimal_cost`` (below 1 is possible for any-angle paths).
    follower_path, optimistic_path : ndarray (N, 2)
        Final feasible path and last optimistic path, world (x, y).
    scout_path : ndarray (K, 3)
        The scout's flown trajectory as (t, x, y) samples.
    frames : ndarray (F, 3)
        (t, x, y) of every camera frame.
    history : list of dict
        One entry per update: t, coverage, ub, lb, mode ("c_max" or "c_min").
    path_snapshots : dict
        ``{"optimistic": [(t, path), ...], "feasible": [...]}``: each path (N, 2) as it
        was from time t on, recorded only when it changed (for animations).
    sim_time_s, wall_time_s : float
    timings : dict
        Wall seconds per part (follower planning, gains, tree growth, sensing).
    config : dict
        The resolved scout configuration (the method's gain parameters included).
    follower_options, scout_options : dict
        The options given for the follower and the scout (as passed to :func:`scout`;
        a plug-in method's own options are among the scout options).
    follower_settings : dict
        Every option of the follower that ran, defaults included (its ``options``
        dataclass; the given options for a follower without one).
    non_default_options : dict
        ``{"follower": {...}, "scout": {...}}``: the settings that differ from the
        defaults (the follower's seed aside), for titles and tables.
    reproducible : bool
        True when nothing that depends on wall time was in force: the same seed gives
        the same record (wall-clock fields aside) on any machine under any load. False
        when the follower says its answers can depend on wall time
        (:attr:`FollowerPlanner.reproducible`, e.g. a ``time_limit`` budget).
    """

    scene: str
    method: str
    follower: str
    seed: int
    status: EpisodeStatus
    tau_first: float | None
    tau_opt: float | None
    tau_term: float | None
    coverage: float
    follower_cost: float
    optimal_cost: float
    follower_path: np.ndarray
    optimistic_path: np.ndarray
    scout_path: np.ndarray
    frames: np.ndarray
    history: list[dict[str, Any]]
    sim_time_s: float
    wall_time_s: float
    timings: dict[str, float] = field(default_factory=dict)
    config: dict[str, Any] = field(default_factory=dict)
    free_coverage: float = math.nan
    exact_optimal_cost: float = math.nan
    reachable_coverage: float = math.nan
    tau_opt_1pct: float | None = None
    tau_opt_5pct: float | None = None
    method_plugin: str = ""
    path_snapshots: dict[str, list[tuple[float, np.ndarray]]] = field(default_factory=dict)
    follower_options: dict[str, Any] = field(default_factory=dict)
    scout_options: dict[str, Any] = field(default_factory=dict)
    follower_settings: dict[str, Any] = field(default_factory=dict)
    non_default_options: dict[str, dict[str, Any]] = field(default_factory=dict)
    reproducible: bool = True

    def save(self, path: str | os.PathLike[str], *, arrays: bool = True) -> Path:
        """Write the result as the JSON record ``scoutplan run`` writes (with this code's
        provenance), atomically: no partial file is ever left.

        Parameters
        ----------
        path : path
            A ``.json`` file; its folder is created.
        arrays : bool
            Include the paths, frames and snapshots (default; ``plot`` and ``animate``
            need them).

        Returns
        -------
        Path
            The written file.

        Raises
        ------
        OutputError
            If the file cannot be written (one line naming it).
        """
        from scoutplan.runs.provenance import provenance
        from scoutplan.runs.results_io import to_jsonable, write_json_atomic

        out = Path(path)
        if out.suffix.lower() != ".json":
            raise OutputError(f"cannot write {out}: give a file ending in .json")
        record = {**self.to_dict(arrays=arrays), **provenance()}
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            return write_json_atomic(out, to_jsonable(record))
        except OSError as e:
            raise OutputError(f"cannot write {out}: {e.strerror or e}") from None

    def plot(self, path: str | os.PathLike[str], scene: Scene | None = None) -> Path:
        """Draw the episode over its scene as a PNG (the picture of ``scoutplan run
        --plot``): cost map, explored area, scout flight, optimistic and feasible paths,
        and a title with the verdict, the three taus and the non-default options.

        Parameters
        ----------
        path : path
            The PNG file; its folder is created.
        scene : Scene, optional
            The scene the episode ran on; by default rebuilt from :attr:`scene` (a spec
            such as ``"mars:3"``), so pass it for a scene built in Python.

        Returns
        -------
        Path
            The written file.
        """
        from scoutplan.pictures.plotting import plot_episode
        from scoutplan.scenes import load_scene

        if scene is None:
            try:
                scene = load_scene(self.scene)
            except ScoutplanError as e:
                raise PlanningError(f"cannot rebuild scene {self.scene!r} to plot it ({e}); "
                                    "pass scene=") from None
        return plot_episode(self.to_dict(arrays=True), scene, path)

    @property
    def cost_ratio_to_exact(self) -> float | None:
        """``follower_cost / exact_optimal_cost``; None when either is not finite."""
        a, b = self.follower_cost, self.exact_optimal_cost
        if not (math.isfinite(a) and math.isfinite(b)) or b <= 0:
            return None
        return a / b

    def to_dict(self, *, arrays: bool = True) -> dict[str, Any]:
        """A JSON-ready dict: infinite costs become the string ``"inf"`` (JSON has no inf;
        see ``_json_float``), never-reached times stay ``None`` (``null``)."""
        d: dict[str, Any] = {
            "scene": self.scene,
            "method": self.method,
            "method_plugin": self.method_plugin or self.method,
            "follower": self.follower,
            "seed": self.seed,
            "status": self.status.name,
            "tau_first": self.tau_first,
            "tau_opt": self.tau_opt,
            "tau_term": self.tau_term,
            "tau_opt_1pct": self.tau_opt_1pct,
            "tau_opt_5pct": self.tau_opt_5pct,
            "coverage": self.coverage,
            "free_coverage": self.free_coverage,
            "reachable_coverage": self.reachable_coverage,
            "follower_cost": _json_float(self.follower_cost),
            "optimal_cost": _json_float(self.optimal_cost),
            "exact_optimal_cost": _json_float(self.exact_optimal_cost),
            "cost_ratio_to_exact": self.cost_ratio_to_exact,
            "sim_time_s": self.sim_time_s,
            "wall_time_s": self.wall_time_s,
            "timings": dict(self.timings),
            "config": dict(self.config),
            "follower_options": dict(self.follower_options),
            "follower_settings": dict(self.follower_settings),
            "scout_options": dict(self.scout_options),
            "non_default_options": {k: dict(v) for k, v in self.non_default_options.items()},
            "reproducible": bool(self.reproducible),
            # Without arrays the history keeps what its step-function reading needs
            # (UB, LB, mode exact; coverage within 0.5 %): sweep files stay small.
            "history": list(self.history) if arrays else thin_history(self.history),
            "arrays": bool(arrays),
        }
        if arrays:
            d["follower_path"] = np.asarray(self.follower_path).tolist()
            d["optimistic_path"] = np.asarray(self.optimistic_path).tolist()
            d["scout_path"] = np.asarray(self.scout_path).tolist()
            d["frames"] = np.asarray(self.frames).tolist()
            d["path_snapshots"] = {kind: encode_path_snapshots(snaps)
                                   for kind, snaps in self.path_snapshots.items()}
        return d


def _json_float(x: float) -> float | str:
    """JSON has no inf: write ``"inf"`` so the value survives a round trip."""
    return "inf" if math.isinf(x) else float(x)


@dataclass(frozen=True)
class ScoutConfig:
    """Settings of the scout and its planner.

    The defaults are ours (``preset="default"``): the paper's sensor and speed and the
    authors' tree ranges, but straight flights with a reveal penalty and path-aware's
    40 m horizon, which the paper does not have. ``make_config(preset="paper")`` gives
    the planner as the paper describes it (see :mod:`scoutplan.scout.presets`).

    Attributes
    ----------
    motion : MotionModel
        v_max 10 m/s (paper), a_max 3 m/s^2 (our choice; the paper gives none).
    camera : Camera
        20 m altitude, 90 deg FoV (40 x 40 m footprint), 2 Hz (paper).
    tree : TreeConfig
        The authors' tree ranges (paper); ``route`` and ``reveal_penalty`` are ours.
    gain : GainConfig
        Gain parameters (path-aware's ``horizon``, ours; ``inf`` is eq. 7 as written).
    preset : str
        The preset these settings started from (``"default"`` or ``"paper"``); explicit
        options given beside it may have changed some of its values.
    switch_rule : {"paper", "goal_seen"}
        See :class:`scoutplan.core.verdict.FollowerSide`.
    c_min, c_max : float or None
        A-priori follower cost bounds, finite and > 0, ``c_min <= c_max``; None takes
        them from the true map (the paper assumes the range of C_F is known). Both
        verdicts rest on ``c_min`` being a lower bound: a revealed cell cheaper than it
        stops the episode with :class:`~scoutplan.errors.CostBoundError`. ``c_max`` only
        guides the scout before the switch to c_min mode (no verdict rests on it), so a
        revealed cell dearer than ``c_max`` is allowed.
    opt_rtol : float or None
        Relative tolerance for "the feasible path is optimal" (tau_opt), in [0, 1).
        None: 1e-9 for followers that are exactly optimal, 3e-2 for asymptotically
        optimal ones (whose ``optimal_cost`` is their best over repeated calls on the
        known map).
    defer_c_max : bool
        In c_max mode, re-plan the optimistic path once per flight segment, not at every
        frame, when the revealed cells leave it valid (see
        :class:`scoutplan.core.verdict.FollowerSide`); c_min mode re-plans at every changing
        frame (with ``replan="hold"``, at every frame where the held path stops being a
        witness, which keeps its verdicts exact to the frame).
    replan : {"auto", "hold", "frame", "step"}
        When the follower re-plans. "frame": at every camera frame whose revealed cells
        change the optimistic path. "hold": likewise, except that a path still valid and
        cheaper than the feasible one is kept until the scout's next planning step (see
        ``hold`` in :class:`scoutplan.core.verdict.FollowerSide`): with an exactly optimal
        follower, for the same flight, every verdict comes at the frame it does with
        "frame" (and the switch, exactly so without ``defer_c_max``), for about half the
        re-plans; the recorded lower bound between two re-plans is the last one
        planned. "step": at the scout's planning steps (once per flight segment; the
        paths at hand are still checked at every frame, see ``lazy`` there).
        "auto" (default): "hold" for exactly optimal followers (grid A*) on maps of up
        to :data:`AUTO_STEP_CELLS` cells (2**21: every scene of the paper's size), "step"
        on larger maps and for sampling followers (RRT*, PRM*), whose calls are dear
        (:func:`replan_mode`). Verdicts stay sound either way; "step" can only make
        ``tau_*`` later.
    max_time : float
        Safety cap on simulated scout seconds when no budget is given.
    """

    motion: MotionModel = field(default_factory=MotionModel)
    camera: Camera = field(default_factory=Camera)
    tree: TreeConfig = field(default_factory=TreeConfig)
    gain: GainConfig = field(default_factory=GainConfig)
    preset: str = "default"
    switch_rule: str = "paper"
    c_min: float | None = None
    c_max: float | None = None
    opt_rtol: float | None = None
    defer_c_max: bool = True
    replan: str = "auto"
    max_time: float = 36000.0

    def __post_init__(self) -> None:
        if self.preset not in list_presets():
            raise PlanningError(f"unknown preset {self.preset!r} (choices: "
                                f"{', '.join(list_presets())})")
        if self.switch_rule not in ("paper", "goal_seen"):
            raise PlanningError(
                f"switch_rule must be 'paper' or 'goal_seen', got {self.switch_rule!r}"
            )
        if self.replan not in ("auto", "hold", "frame", "step"):
            raise PlanningError(
                f"replan must be 'auto', 'hold', 'frame' or 'step', got {self.replan!r}"
            )
        if not isinstance(self.defer_c_max, bool):
            raise PlanningError(f"defer_c_max must be true or false, got {self.defer_c_max!r}")
        if not (math.isfinite(self.max_time) and self.max_time > 0):
            raise PlanningError(f"max_time must be > 0, got {self.max_time!r}")
        for name in ("c_min", "c_max"):
            v = getattr(self, name)
            if v is not None and not (_is_number(v) and math.isfinite(v) and v > 0):
                raise PlanningError(f"{name} must be a finite number > 0 (a follower cost "
                                    f"per metre), got {v!r}")
        if self.c_min is not None and self.c_max is not None and self.c_max < self.c_min:
            raise PlanningError(f"c_max ({self.c_max!r}) must be >= c_min ({self.c_min!r})")
        r = self.opt_rtol
        if r is not None and not (_is_number(r) and math.isfinite(r) and 0 <= r < 1):
            raise PlanningError(f"opt_rtol must be a number in [0, 1), got {r!r}")

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["footprint_m"] = self.camera.footprint
        return d


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


_CONFIG_FIELDS = {
    "v_max": ("motion", "v_max"),
    "a_max": ("motion", "a_max"),
    "altitude": ("camera", "altitude"),
    "fov_deg": ("camera", "fov_deg"),
    "frame_rate": ("camera", "frame_rate"),
    **{f: ("tree", f) for f in TreeConfig.__dataclass_fields__},
    **{f: ("gain", f) for f in GainConfig.__dataclass_fields__},
}


def scout_option_names() -> list[str]:
    """Every flat option :func:`make_config` takes, sorted (``preset`` included)."""
    top = set(ScoutConfig.__dataclass_fields__) - {"motion", "camera", "tree", "gain"}
    return sorted(set(_CONFIG_FIELDS) | top)


def replan_mode(replan: str, exact_follower: bool, cells: int) -> str:
    """The re-planning mode an episode runs with (see ``ScoutConfig.replan``).

    Parameters
    ----------
    replan : {"auto", "hold", "frame", "step"}
        The configured mode; every mode but "auto" is returned as it is.
    exact_follower : bool
        Whether the follower is exactly optimal (``capabilities.optimal``).
    cells : int
        The number of cells of the scene's map.

    Returns
    -------
    str
        "hold", "frame" or "step".
    """
    if replan != "auto":
        return replan
    return "hold" if exact_follower and cells <= AUTO_STEP_CELLS else "step"


def make_config(**options: Any) -> ScoutConfig:
    """A :class:`ScoutConfig` from flat keyword options (``v_max=8, rewire_k=20, ...``).

    ``preset="paper"`` (or ``"default"``) sets the preset's options first; every other
    option given overrides them (see :mod:`scoutplan.scout.presets`).

    Raises
    ------
    PlanningError
        For an unknown option name or preset (naming it, a suggestion and the choices)
        or a bad value.
    """
    for key in options:
        if key not in _CONFIG_FIELDS and key not in ScoutConfig.__dataclass_fields__ or \
                key in ("motion", "camera", "tree", "gain"):
            known = scout_option_names()
            raise PlanningError(f"unknown scout option {key!r}{did_you_mean(key, known)} "
                                f"(choices: {', '.join(known)})")
    preset, options = apply_preset(options)
    groups: dict[str, dict[str, Any]] = {"motion": {}, "camera": {}, "tree": {}, "gain": {}}
    top: dict[str, Any] = {"preset": preset}
    for key, value in options.items():
        if key in _CONFIG_FIELDS:
            g, f = _CONFIG_FIELDS[key]
            groups[g][f] = value
        else:
            top[key] = value
    try:
        return ScoutConfig(
            motion=MotionModel(**groups["motion"]),
            camera=Camera(**groups["camera"]),
            tree=TreeConfig(**groups["tree"]),
            gain=GainConfig(**groups["gain"]),
            **top,
        )
    except TypeError as e:
        raise PlanningError(f"bad scout option: {e}") from None


def scout(
    scene: Scene,
    method: str | ScoutPolicy | None = None,
    follower: str | FollowerPlanner = "grid_astar",
    seed: int = 0,
    *,
    follower_options: dict[str, Any] | None = None,
    budget: float | None = None,
    config: ScoutConfig | None = None,
    progress: Callable[[float, float, str], None] | None = None,
    **options: Any,
) -> EpisodeResult:
    """Run one scouting episode (the paper's Alg. 1) and return its result.

    Parameters
    ----------
    scene : Scene
        The true map, start and goal.
    method : str or ScoutPolicy, optional
        The scout policy. None (the default): :data:`scoutplan.scout.policy.DEFAULT_METHOD`,
        or the paper's ``path_aware`` under ``preset="paper"``
        (:func:`~scoutplan.scout.policy.default_method`). Else a built-in method
        (``path_aware``, the paper's, or a baseline, see :func:`scoutplan.list_methods`),
        a registered or installed one (entry point group ``scoutplan.methods``), an
        import path ``package.module:Name`` of a :class:`~scoutplan.ScoutPolicy` subclass
        or factory, or a policy instance (used as it is: ``reset(scene, seed)`` is called
        first). See :mod:`scoutplan.scout.policy`.
    follower : str or FollowerPlanner
        A registered follower name (built with ``follower_options``), or an instance
        (deep-copied). One instance plans the optimistic and the feasible problems (what
        it learns from one serves the other); a second plans the fully known map for
        ``optimal_cost``.
    seed : int
        Seeds the viewpoint sampling, the follower (when it takes a seed) and the
        policy (``reset(scene, seed)``).
    follower_options : dict, optional
        Options for :func:`scoutplan.make_follower`.
    budget : float, optional
        Scout time budget in simulated seconds; BUDGET_EXHAUSTED when it runs out
        (without a budget the episode runs to a verdict, to EXPLORED_NO_VERDICT when the
        whole map is seen without one, or to MAX_TIME_REACHED at ``max_time``).
    config : ScoutConfig, optional
        Scout settings; or give them flat as ``**options`` (``v_max=8``, ``a_max=2``...).
        Flat options start from the method's own defaults where it names some
        (``proof_aware``: ``route="band"``, ``reveal_penalty=8``; ``oracle``:
        ``route="legs"``, ``reveal_penalty=8``; see
        :attr:`~scoutplan.scout.gains.GainStrategy.scout_defaults`); a ``config`` is
        taken as it is. A plug-in method's own options (its factory's keyword
        parameters) are given here too.
    progress : callable, optional
        ``progress(sim_time, coverage, mode)`` called after each flight segment (the CLI
        prints from it; the algorithm itself never prints).

    Returns
    -------
    EpisodeResult

    Raises
    ------
    PlanningError, UnknownNameError
        On a scene that is not a :class:`~scoutplan.scenes.Scene`, a bad method,
        follower, option, budget or seed.
    PolicyError
        When a plug-in policy cannot be loaded, raises, or returns a target that is not
        a finite pair on the map (the message names it).
    """
    wall0 = time.perf_counter()
    if method is None:
        method = default_method(options)
    policy, config = _policy_and_config(method, config, options)
    label = method_label(method)
    episode = _open(scene, follower, seed, follower_options, budget, config, policy, label)
    episode.scout_options = dict(options)
    episode.begin(budget if budget is not None else config.max_time)
    while not episode.done:
        episode.step(episode.ask(policy, label), progress)
    return episode.result(label, episode.follower_name, int(seed), budget,
                          time.perf_counter() - wall0)


def _policy_and_config(method: Any, config: ScoutConfig | None, options: dict[str, Any]
                       ) -> tuple[ScoutPolicy, ScoutConfig]:
    """The policy of ``method`` and the scout configuration (``config``, or the flat
    ``options`` over the method's own scout defaults)."""
    if config is not None and options:
        own, rest = split_options(method, options)
        if rest:
            raise PlanningError("give scout options either as config= or as keywords, "
                                "not both")
        return make_policy(method, asdict(config.gain), **own), config
    if config is not None:
        return make_policy(method, asdict(config.gain)), config
    own, rest = split_options(method, options)
    if isinstance(method, str) and _is_gain(method):
        # A gain's scout defaults come with its name; its gain options with the config,
        # its own options (anytime's routes...) with the method.
        cfg = make_config(**with_scout_defaults(scout_defaults(make_policy(method)), rest))
        return make_policy(method, asdict(cfg.gain), **own), cfg
    policy = make_policy(method, **own)
    return policy, make_config(**with_scout_defaults(scout_defaults(policy), rest))


def _is_gain(method: str) -> bool:
    from scoutplan.scout.gains import _METHODS

    return method in _METHODS


def _open(scene: Scene, follower: str | FollowerPlanner, seed: Any,
          follower_options: dict[str, Any] | None, budget: float | None,
          config: ScoutConfig, policy: ScoutPolicy | None, label: str) -> _Episode:
    """Check the request and build the episode (the policy reset for it)."""
    if not isinstance(scene, Scene):  # a GridMap or a spec: say so, not an AttributeError
        hint = {"str": f": build it first, sp.scout(sp.load_scene({scene!r}))",
                "GridMap": ": give the map its start and goal, sp.Scene(name, grid, start, "
                           "goal)"}.get(type(scene).__name__, "")
        raise PlanningError(f"scene must be a Scene (from sp.load_scene or sp.make_scene), "
                            f"got {type(scene).__name__}{hint}")
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool) or seed < 0:
        raise PlanningError(f"seed must be an integer >= 0, got {seed!r}")
    if budget is not None and not (isinstance(budget, (int, float)) and budget > 0):
        raise PlanningError(f"budget must be a number of seconds > 0, got {budget!r}")
    follower_name, make = _follower_maker(follower, follower_options or {}, int(seed))
    scene.grid.free_cell_of(*scene.start, "scene start")
    scene.grid.free_cell_of(*scene.goal, "scene goal")
    episode = _Episode(scene, make, config, _plain_grid_astar(follower, follower_options or {}))
    episode.follower_name = follower_name
    # What the record says ran (_Episode.result): the follower as asked for, the given
    # options, and the scout settings the method starts from (for what differs).
    episode.follower_spec, episode.follower_options = follower, dict(follower_options or {})
    episode.base_config = make_config(**with_scout_defaults(scout_defaults(policy), {})
                                      ) if policy is not None else make_config()
    if policy is not None:
        _guarded(policy, label, lambda: policy.reset(scene, int(seed)))
    return episode


def _guarded(policy: ScoutPolicy, label: str, call: Callable[[], Any]) -> Any:
    """``call()``; a plug-in policy's exception becomes a :class:`PolicyError` naming it
    (a built-in's propagates: it would be a bug of ours, not bad input)."""
    if isinstance(policy, GainPolicy) and policy.builtin:
        return call()
    try:
        return call()
    except PolicyError:
        raise
    except Exception as e:  # noqa: BLE001 - whatever a plug-in raises is its failure
        raise PolicyError(f"method {label!r} raised {type(e).__name__}: "
                          f"{' '.join(str(e).split()) or type(e).__name__}") from None


class ScoutEpisode:
    """An episode driven from outside, one flight segment at a time (a Gymnasium
    environment, an interactive study): :func:`start_episode` makes one.

    The loop of :func:`scoutplan.scout` is ``while not ep.done:
    ep.step(policy.next_target(ep.state))``; the verdict stays the follower side's
    whatever the targets are.
    """

    def __init__(self, episode: _Episode, method: str, seed: int, budget: float | None,
                 wall0: float) -> None:
        self._ep, self._method, self._seed, self._budget = episode, method, seed, budget
        self._wall0 = wall0

    @property
    def done(self) -> bool:
        """True once the episode has ended (a verdict, the time limit, or everything
        seen); :meth:`result` then gives its record."""
        return self._ep.done

    @property
    def state(self) -> ScoutState:
        """The read-only state at the current decision point."""
        return self._ep.state()

    @property
    def t(self) -> float:
        """Scout time now (simulated seconds)."""
        return self._ep.t

    def step(self, target: Any) -> float:
        """Fly straight to ``target`` (world (x, y), checked as a policy's target is)
        with the camera on, to a verdict, the time limit or the target; returns the
        scout seconds that took.

        Raises
        ------
        PolicyError
            For a target that is not a finite pair on the map.
        PlanningError
            When the episode has ended.
        """
        if self._ep.done:
            raise PlanningError("the episode has ended; read its result()")
        t0 = self._ep.t
        self._ep.step(check_target(self._method, target, self._ep.scene.grid.bounds), None)
        return self._ep.t - t0

    def result(self) -> EpisodeResult:
        """The episode's record (as :func:`scoutplan.scout` returns it)."""
        return self._ep.result(self._method, self._ep.follower_name, self._seed,
                               self._budget, time.perf_counter() - self._wall0)


def start_episode(
    scene: Scene,
    follower: str | FollowerPlanner = "grid_astar",
    seed: int = 0,
    *,
    method: str = "external",
    follower_options: dict[str, Any] | None = None,
    budget: float | None = None,
    config: ScoutConfig | None = None,
    **options: Any,
) -> ScoutEpisode:
    """An episode whose flight targets come from outside (see :class:`ScoutEpisode`);
    its first camera frame (at the start, t = 0) is taken.

    Parameters are those of :func:`scout` (``**options`` are scout options only);
    ``method`` is what the record calls the targets' source.
    """
    wall0 = time.perf_counter()
    if config is None:
        config = make_config(**options)
    elif options:
        raise PlanningError("give scout options either as config= or as keywords, not both")
    episode = _open(scene, follower, seed, follower_options, budget, config, None, method)
    episode.scout_options = dict(options)
    episode.begin(budget if budget is not None else config.max_time)
    return ScoutEpisode(episode, method, int(seed), budget, wall0)


def _has_options(follower: FollowerPlanner) -> bool:
    opts = getattr(follower, "options", None)
    return dataclasses.is_dataclass(opts) and not isinstance(opts, type)


def _settings_of(follower: FollowerPlanner, given: dict[str, Any]) -> dict[str, Any]:
    """Every option of ``follower``: its ``options`` dataclass, else the given ones."""
    return dataclasses.asdict(follower.options) if _has_options(follower) else dict(given)


def _default_settings(follower: str | FollowerPlanner) -> dict[str, Any] | None:
    """The settings of ``follower`` built with no options, or None for an instance or a
    plug-in that needs options (there are no defaults to compare with then)."""
    if not isinstance(follower, str):
        return None
    try:
        return _settings_of(make_follower(follower), {})
    except ScoutplanError:
        return None


def _with_options(result: EpisodeResult, episode: _Episode) -> EpisodeResult:
    """The result with what ran: the given and resolved options, what differs from the
    defaults, and whether anything time-dependent was in force."""
    ran, follower = episode.side.follower, episode.follower_spec
    settings = _settings_of(ran, episode.follower_options)
    defaults = _default_settings(follower) if _has_options(ran) else None
    if defaults is not None:
        follower_diff = {k: v for k, v in settings.items()
                         if k != "seed" and defaults.get(k) != v}
    else:  # an instance, a follower without an options dataclass or without defaults
        follower_diff = dict(episode.follower_options)
    base = _flat(episode.base_config.to_dict())
    scout_diff = {k: v for k, v in _flat(episode.config.to_dict()).items()
                  if base.get(k, v) != v}
    return dataclasses.replace(
        result, follower_options=dict(episode.follower_options),
        scout_options=dict(episode.scout_options), follower_settings=settings,
        non_default_options={"follower": follower_diff, "scout": scout_diff},
        reproducible=bool(ran.reproducible and episode.reference_reproducible
                          and getattr(episode.policy, "reproducible", True)))


def _flat(d: dict[str, Any]) -> dict[str, Any]:
    """``{"motion": {"v_max": 4}}`` -> ``{"v_max": 4}`` (scout option names are flat)."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v))
        else:
            out[k] = v
    return out


RUN_METADATA = ("follower_options", "scout_options", "follower_settings",
                "non_default_options", "reproducible")
"""Record fields that say how a run was asked for (the options as given and resolved,
what differs from the defaults, ``reproducible``), not what the episode did: two
spellings of the same settings (``replan="auto"`` and its resolved ``"hold"``, a
preset and its options) fly the same episode with other metadata."""


# Timings a follower may keep itself (grid A*'s hint fields: seconds of work, seconds
# waited for); an episode reports what it added to each.
_FOLLOWER_CLOCKS = ("hint_field_s", "hint_wait_s")


class _Episode:
    """The state of one episode and the two things it does: take a frame (sense, update
    the follower side, record) and fly a segment (a frame at every camera tick)."""

    def __init__(self, scene: Scene, make: Callable[[], FollowerPlanner],
                 config: ScoutConfig, plain_grid_astar: bool = False) -> None:
        self.scene, self.config = scene, config
        truth = scene.grid
        self.timings = {"follower_s": 0.0, "gains_s": 0.0, "tree_s": 0.0, "sensing_s": 0.0,
                        "reference_s": 0.0}
        t0 = time.perf_counter()
        reference_follower = make()
        self.reference_reproducible = reference_follower.reproducible
        exact = reference_follower.capabilities.optimal
        self.rtol = config.opt_rtol if config.opt_rtol is not None else (1e-9 if exact else 3e-2)
        self.optimal_cost = _reference_cost(reference_follower, scene)
        self.timings["reference_s"] = time.perf_counter() - t0
        self.c_min = config.c_min if config.c_min is not None else truth.c_min
        self.c_max = config.c_max if config.c_max is not None else truth.c_max
        if self.c_max < self.c_min:
            given = "c_max" if config.c_max is not None else "c_min"
            raise PlanningError(
                f"{given} {getattr(config, given)!r} leaves c_max ({self.c_max:g}) below "
                f"c_min ({self.c_min:g}) on {scene.name}")
        # A plain grid A* reference made exact_optimal_cost's own search: its cost is it.
        self.exact_optimal_cost = _exact_cost(
            scene, self.optimal_cost if plain_grid_astar else None)
        self.partial = PartialMap(truth)
        follower = make()
        # A follower's own clocks (grid A*'s hint fields) at the start: the episode
        # reports what it added (a given instance may have run before).
        self._follower_clock = {name: getattr(follower, name, 0.0)
                                for name in _FOLLOWER_CLOCKS}
        mode = replan_mode(config.replan, follower.capabilities.optimal, truth.cost.size)
        lazy, hold = mode == "step", mode == "hold"
        self.side = FollowerSide(self.partial, scene.start, scene.goal, follower, self.c_min,
                                 self.c_max, config.switch_rule, config.defer_c_max, lazy,
                                 hold)
        self.follower_name = ""
        self.policy: ScoutPolicy | None = None  # the last one asked (for its timings)
        self.history: list[dict[str, Any]] = []
        self.frames: list[tuple[float, float, float]] = []
        self.scout_path: list[tuple[float, float, float]] = [(0.0, *scene.start)]
        # Paths as they change, for animations: kind -> [(t, path)]; the PlanResult last
        # seen per kind, so that an unchanged path costs one identity check per frame.
        self.path_snapshots: dict[str, list[tuple[float, np.ndarray]]] = {
            "optimistic": [], "feasible": []}
        self._seen_plans: dict[str, Any] = {"optimistic": None, "feasible": None}
        self.tau_first: float | None = None
        self.tau_opt: float | None = None
        self.tau_within: dict[str, float | None] = dict.fromkeys(_OPT_TOLERANCES)
        self.reachable = reachable_cells(truth, scene.start)
        self.verdict: Verdict | None = None
        self.t = 0.0
        self.pos = np.asarray(scene.start, dtype=np.float64)
        self.limit = config.max_time
        self.done = False
        self._next_frame = 0.0

    def _window(self, x: float, y: float) -> tuple[int, int, int, int]:
        t = self.scene.grid
        return self.config.camera.window(x, y, t.origin, t.resolution, t.shape)

    def take_frame(self, t: float, x: float, y: float) -> None:
        """Observe from (x, y) at time t, update the follower side, record the bounds."""
        ts = time.perf_counter()
        new = self.partial.reveal(*self._window(x, y))
        self.timings["sensing_s"] += time.perf_counter() - ts
        self.frames.append((t, x, y))
        self.verdict = self.side.update(new)
        self._record(t)

    def _record(self, t: float) -> None:
        """Note the bounds at time t (and the first times a path, the optimum, existed)."""
        ub = self.side.upper_bound
        if self.tau_first is None and math.isfinite(ub):
            self.tau_first = t
        if (
            self.tau_opt is None
            and math.isfinite(ub)
            # An incomplete follower may miss the full-map path: then there is no optimum
            # to compare with, and tau_opt stays None.
            and math.isfinite(self.optimal_cost)
            and ub <= self.optimal_cost * (1 + self.rtol)
        ):
            self.tau_opt = t
        if math.isfinite(ub) and math.isfinite(self.optimal_cost):
            for key, tol in _OPT_TOLERANCES.items():
                if self.tau_within[key] is None and ub <= self.optimal_cost * (1 + tol):
                    self.tau_within[key] = t
        opt = self.side.optimistic
        self._snapshot("optimistic", opt, t)
        self._snapshot("feasible", self.side.feasible, t)
        self.history.append({
            "t": t,
            "coverage": self.partial.coverage,
            "ub": ub if math.isfinite(ub) else None,
            "lb": self.side.lower_bound,
            "optimistic_cost": opt.cost if opt.found else None,
            "mode": self.side.mode.value,
        })

    def _snapshot(self, kind: str, plan: Any, t: float) -> None:
        """Record ``plan``'s path from time t on if it differs from the last one recorded
        (only reads the plan: the episode is the same with or without snapshots)."""
        if plan is None or plan is self._seen_plans[kind]:
            return
        self._seen_plans[kind] = plan
        path = np.asarray(plan.path if plan.found else np.empty((0, 2)), dtype=np.float64)
        snaps = self.path_snapshots[kind]
        if snaps and np.array_equal(snaps[-1][1], path):
            return
        snaps.append((t, path))

    def fly(self, target: np.ndarray, next_frame: float, limit: float) -> float:
        """Fly rest to rest to ``target``, taking a frame at every camera tick from
        ``next_frame`` on; stop at a verdict or at ``limit``. Returns the next tick."""
        motion, frame_dt = self.config.motion, 1.0 / self.config.camera.frame_rate
        start, t0 = self.pos, self.t
        dist, duration, direction, ticks, flown = motion.leg(start, target, t0, next_frame,
                                                             frame_dt, limit)
        self.side.prepare(_sweep_window(self._window, start, target))
        for tick, s in zip(ticks, flown, strict=True):
            p = start + direction * s
            self.scout_path.append((float(tick), float(p[0]), float(p[1])))
            self.take_frame(float(tick), float(p[0]), float(p[1]))
            if self.verdict is not None:
                self.t, self.pos = float(tick), p
                return float(tick) + frame_dt
        if t0 + duration > limit:  # the budget ends mid-segment
            self.t = limit
            self.pos = start + direction * float(motion.progress(dist, np.array([limit - t0]))[0])
        else:
            self.t, self.pos = t0 + duration, target
        self.scout_path.append((self.t, float(self.pos[0]), float(self.pos[1])))
        return float(ticks[-1]) + frame_dt if len(ticks) else next_frame

    def begin(self, limit: float) -> None:
        """The first frame (at the start, t = 0), then on to the first decision point."""
        self.limit = limit
        self.side.prepare(self._window(*self.scene.start))
        self.take_frame(0.0, *self.scene.start)
        self._next_frame = 1.0 / self.config.camera.frame_rate  # ticks of a global clock
        self._settle()

    def _settle(self) -> None:
        """Advance to the next decision point of Alg. 1's loop, or end the episode: a
        verdict, the time limit, or everything seen (with everything seen there is
        nothing left to learn: only an incomplete follower that keeps finding no path
        gets there without a verdict)."""
        if self.verdict is None and self.t < self.limit:
            # Re-plan also when the last flight saw the rest of the map: with re-planning
            # at planning steps ("step") its frames did not, and the verdict they made
            # possible comes from this refresh (skipping it ended such episodes
            # EXPLORED_NO_VERDICT with an exact follower).
            self.verdict = self.side.refresh()
            if self.verdict is None and self.partial.coverage < 1.0:
                self.side.anticipate()  # the c_min hint, computed while the scout plans
                return
            if self.verdict is not None:
                self._record(self.t)
        self.done = True

    def state(self) -> ScoutState:
        """What a policy sees at this decision point (read-only views, no copies)."""
        side, grid = self.side, self.scene.grid
        opt, feas = side.optimistic, side.feasible
        lb = side.lower_bound
        return ScoutState(
            t=self.t, pose=(float(self.pos[0]), float(self.pos[1])),
            explored=self.partial.explored, cost=grid.cost,
            optimistic_path=opt.path if opt is not None and opt.found else None,
            feasible_path=feas.path if feas is not None and feas.found else None,
            lower_bound=0.0 if lb is None else lb, upper_bound=side.upper_bound,
            mode=side.mode.value, coverage=self.partial.coverage, time_limit=self.limit,
            resolution=grid.resolution, origin=grid.origin, start=self.scene.start,
            goal=self.scene.goal, episode=self)

    def ask(self, policy: ScoutPolicy, label: str) -> np.ndarray:
        """The policy's next target at this decision point, checked (finite, on the map);
        a plug-in's failure is a :class:`PolicyError` naming ``label``."""
        self.policy = policy
        state = self.state()
        target = _guarded(policy, label, lambda: policy.next_target(state))
        return check_target(label, target, self.scene.grid.bounds)

    def step(self, target: np.ndarray,
             progress: Callable[[float, float, str], None] | None) -> None:
        """Fly to ``target`` (a checked float (2,) array), then on to the next decision
        point."""
        self._next_frame = self.fly(target, self._next_frame, self.limit)
        if self.verdict is None and self.t < self.limit and progress is not None:
            progress(self.t, self.partial.coverage, self.side.mode.value)
        self._settle()

    def result(self, method: str, follower: str, seed: int, budget: float | None,
               wall_time: float) -> EpisodeResult:
        side = self.side
        if self.verdict is not None:
            status = {Verdict.OPTIMAL: EpisodeStatus.OPTIMAL,
                      Verdict.INFEASIBLE: EpisodeStatus.INFEASIBLE}[self.verdict]
        elif self.partial.coverage >= 1.0:
            status = EpisodeStatus.EXPLORED_NO_VERDICT
        elif budget is not None:
            status = EpisodeStatus.BUDGET_EXHAUSTED
        else:
            status = EpisodeStatus.MAX_TIME_REACHED
        timings = {**self.timings, "follower_s": side.plan_time,
                   "optimistic_plans": float(side.n_optimistic_plans),
                   "feasible_plans": float(side.n_feasible_plans),
                   "lower_bound_hints": float(side.n_hints),
                   "held_paths": float(side.n_held),
                   "repaired_paths": float(side.n_repaired)}
        fields = getattr(getattr(self.policy, "gain", None), "fields", None)
        if fields is not None:  # proof-aware gains: the bound fields' share of gains_s
            timings["fields_s"] = fields.seconds
        for name in _FOLLOWER_CLOCKS:
            if hasattr(side.follower, name):
                timings[name] = getattr(side.follower, name) - self._follower_clock[name]
        feasible = side.feasible
        return _with_options(EpisodeResult(
            scene=self.scene.name,
            method=method,
            method_plugin=method,
            follower=follower,
            seed=seed,
            status=status,
            tau_first=self.tau_first,
            tau_opt=self.tau_opt,
            tau_term=self.t if self.verdict is not None else None,
            coverage=self.partial.coverage,
            free_coverage=self.partial.free_coverage,
            reachable_coverage=float((self.partial.explored & self.reachable).sum()
                                     / max(int(self.reachable.sum()), 1)),
            tau_opt_1pct=self.tau_within["tau_opt_1pct"],
            tau_opt_5pct=self.tau_within["tau_opt_5pct"],
            follower_cost=side.upper_bound,
            optimal_cost=self.optimal_cost,
            exact_optimal_cost=self.exact_optimal_cost,
            follower_path=feasible.path if feasible is not None else np.empty((0, 2)),
            optimistic_path=side.optimistic.path,
            scout_path=np.asarray(self.scout_path),
            frames=np.asarray(self.frames),
            history=self.history,
            sim_time_s=self.t,
            wall_time_s=wall_time,
            timings=timings,
            path_snapshots=self.path_snapshots,
            config={**self.config.to_dict(), "c_min": self.c_min, "c_max": self.c_max,
                    "opt_rtol": self.rtol, "budget": budget},
        ), self)


# An asymptotically optimal follower's reference cost on the known map: up to this many
# calls of one instance (a follower that keeps work, like rrtstar, improves from call to
# call), stopping once a call improves the best by less than _REFERENCE_GAIN.
_REFERENCE_CALLS = 8
_REFERENCE_GAIN = 1e-3


def _reference_cost(follower: FollowerPlanner, scene: Scene) -> float:
    """``optimal_cost``: the follower's best on the fully known map. One call for an
    exact or deterministic follower; an asymptotically optimal one is given calls until
    it stops improving (so its optimum is not one budget-limited try)."""
    best = follower.plan(scene.grid, scene.start, scene.goal).cost
    caps = follower.capabilities
    if caps.optimal or caps.deterministic:
        return best
    for _ in range(_REFERENCE_CALLS - 1):
        c = follower.plan(scene.grid, scene.start, scene.goal).cost
        improved = c < best * (1 - _REFERENCE_GAIN) if math.isfinite(best) else c < best
        best = min(best, c)
        if not improved and math.isfinite(best):
            break
    return best


_EXACT_CACHE: dict[tuple[Any, ...], float] = {}


def exact_optimal_cost(scene: Scene) -> float:
    """The exact 8-connected optimum of ``scene`` (grid A*, no corner cutting, on the
    true map): the reference every run record compares its final cost with. Computed
    once per scene and process (keyed by the map's bytes, start and goal)."""
    return _exact_cost(scene, None)


def _exact_cost(scene: Scene, known: float | None) -> float:
    """:func:`exact_optimal_cost`, taking ``known`` (the cost of that same search,
    made by the caller) instead of searching when the scene is not cached."""
    import hashlib

    g = scene.grid
    digest = hashlib.sha1(np.ascontiguousarray(g.cost).tobytes()).hexdigest()
    key = (digest, g.shape, g.resolution, g.origin, tuple(scene.start), tuple(scene.goal))
    if key not in _EXACT_CACHE:
        if known is None:
            known = make_follower("grid_astar").plan(g, scene.start, scene.goal).cost
        _EXACT_CACHE.clear()  # one scene at a time: sweeps run scene by scene
        _EXACT_CACHE[key] = known
    return _EXACT_CACHE[key]


def _plain_grid_astar(follower: str | FollowerPlanner, options: dict[str, Any]) -> bool:
    """True if the first plan of a fresh follower of this name and these options is the
    search :func:`exact_optimal_cost` makes: grid A* by name (a fresh instance, no kept
    work), corners not cut. Its other options do not change a first query's answer: LPA*
    (``incremental``) waits for a hint, a first search has nothing to resume, and
    ``background`` only moves hint fields to a thread. The episode then takes its
    reference cost for the exact optimum instead of searching the true map a second
    time (on a 640 x 480 scene that search is about 5 % of an episode)."""
    return (follower == "grid_astar" and not options.get("corner_cutting", False)
            and set(options) <= {"corner_cutting", "incremental", "resume", "background"})


def reachable_cells(grid: Any, start: tuple[float, float]) -> np.ndarray:
    """Traversable cells 4-connected to the cell of ``start``: the free space the authors
    flood-fill from the start. An 8-connected follower that may not cut corners reaches
    exactly these (each of its diagonal steps has both orthogonal steps free)."""
    from scipy import ndimage

    i, j = grid.cell_of(*start)
    labels, _ = ndimage.label(grid.traversable)  # 4-connectivity by default
    if labels[i, j] == 0:
        return np.zeros(grid.shape, dtype=bool)
    return labels == labels[i, j]


def _sweep_window(window: Callable[[float, float], tuple[int, int, int, int]],
                  a: np.ndarray, b: np.ndarray) -> tuple[int, int, int, int]:
    """Bounding cell window of every footprint along the straight flight a -> b."""
    wa = window(float(a[0]), float(a[1]))
    wb = window(float(b[0]), float(b[1]))
    return (min(wa[0], wb[0]), max(wa[1], wb[1]), min(wa[2], wb[2]), max(wa[3], wb[3]))


def _follower_maker(
    follower: str | FollowerPlanner, options: dict[str, Any], seed: int
) -> tuple[str, Callable[[], FollowerPlanner]]:
    """A name and a zero-argument factory of fresh, identically configured followers."""
    if isinstance(follower, FollowerPlanner):
        if options:
            raise PlanningError("follower_options apply to a follower name, not an instance")
        return follower.name, lambda: copy.deepcopy(follower)
    if not isinstance(follower, str):
        raise PlanningError(f"follower must be a name or a FollowerPlanner, got {follower!r}")
    opts = dict(options)
    probe = make_follower(follower, **opts)  # fail early on a bad name or option
    fields = getattr(getattr(probe, "options", None), "__dataclass_fields__", {})
    if "seed" in fields and "seed" not in opts:
        opts["seed"] = seed
    return follower, lambda: make_follower(follower, **opts)
