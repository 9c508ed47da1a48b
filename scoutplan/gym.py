"""A Gymnasium environment of the scout's decision, and learned scouts as methods.

Importing this module (it needs the extra ``scoutplan[gym]``, Gymnasium 1.x) registers
``scoutplan/Scout-v0``::

    import gymnasium
    import scoutplan.gym  # noqa: F401 - registers scoutplan/Scout-v0

    env = gymnasium.make("scoutplan/Scout-v0", scene="mars:{seed}?size=160x120&resolution=1")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

One step is one flight segment of :func:`scoutplan.start_episode`: the action is the next
flight target, the scout flies straight there with the camera on (the follower side
updated frame by frame, so a verdict can end a flight part-way), and the reward is minus
the scout seconds that took. The return of an episode is therefore ``-t`` at its end:
``-tau_term`` (τ∞) for a verdict, ``-budget`` for a truncated one.

Spaces
------
action : ``Box(-1, 1, (2,), float32)``
    The target over the map: ``-1`` is the map's low edge (``xmin``/``ymin``), ``+1`` its
    high edge; values outside are clipped to the map.
observation : ``Dict(image=Box(0, 1, (5, h, w), float32), vector=Box(.., (12,), float32))``
    ``image`` (channel first; ``obs_size=(h, w)``, default ``(48, 64)``; row index grows
    with y like the map's), each map cell block of the downsampled grid holding:

    0. explored: the fraction of its cells seen;
    1. known cost: the mean over its explored cells of the follower cost divided by
       ``c_max`` (clipped to 1), blocked cells counted as 1; 0 where nothing is seen;
    2. optimistic path: 1 on blocks the follower's optimistic path crosses;
    3. feasible path: 1 on blocks its feasible path (through explored cells) crosses;
    4. scout: 1 on the block of the scout's position.

    ``vector`` (all in [0, 1] but the positions, in [-1, 1] like the action), with
    ``ref = c_min * |goal - start|`` (a lower bound on any path's cost):

    0. ``ref / lower_bound`` (0 in c_max mode or when no optimistic path exists);
    1. ``ref / upper_bound`` (0 while no feasible path exists);
    2. ``lower_bound / upper_bound``, the proof's progress (1 at the OPTIMAL verdict);
    3. mode: 0 in c_max mode, 1 in c_min mode;
    4. time: ``t / time_limit`` (the budget);
    5. coverage;
    6-7. the scout's position, 8-9. the goal, 10-11. the start.

Episodes
--------
``terminated`` on a verdict (OPTIMAL, INFEASIBLE) and when the whole map is seen without
one (EXPLORED_NO_VERDICT: nothing is left to learn); ``truncated`` when the budget runs
out (BUDGET_EXHAUSTED). The default budget (``budget="auto"``) is :func:`auto_budget`:
ten lawnmower covers of the map, long enough for a random policy to reach a verdict on
most scenes and short enough that a policy that hovers ends. Every step's ``info``
holds ``t``, ``coverage``, ``mode`` and ``scene`` (its spec); the last one also
``status`` (the verdict's name, as a run record has it), ``follower_cost``,
``tau_first``, ``tau_opt``, ``tau_term``, ``optimal_cost`` and ``exact_optimal_cost``,
and the env's :meth:`ScoutEnv.result` is the episode's full record.

Scenes: ``scene`` is a spec (``"default"``, ``"paper:map_112"``), a list of specs (one is
drawn per reset), or a generator, a spec with ``{seed}`` in it (``"mars:{seed}?..."``:
each reset draws a scene seed from ``scene_seeds``). ``reset(seed=s)`` draws the scene and
the episode's own seed from the env's generator, so one seed gives one episode for the
same actions; ``reset(options={"scene": SPEC})`` runs that scene instead.

Learned scouts
--------------
:class:`LearnedPolicy` is a :class:`~scoutplan.ScoutPolicy` that builds the same
observation and asks a model for the action, so a learned scout runs as a method in
``scoutplan run`` and in sweeps (``--method scoutplan.gym:LearnedPolicy --scout-option
model=PATH.zip``; ``plugin: scoutplan.gym:LearnedPolicy`` with ``model: PATH.zip``).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Sequence
from typing import Any

import gymnasium
import numba
import numpy as np
from gymnasium import spaces

from scoutplan.core.episode import EpisodeStatus, make_config, start_episode
from scoutplan.errors import PlanningError
from scoutplan.scenes import Scene, load_scene
from scoutplan.scout.policy import PolicyError, ScoutPolicy, ScoutState

__all__ = ["ENV_ID", "LearnedPolicy", "Observer", "ScoutEnv", "auto_budget",
           "observation_space", "register_envs"]

ENV_ID = "scoutplan/Scout-v0"
CHANNELS = ("explored", "known_cost", "optimistic_path", "feasible_path", "scout")
VECTOR = ("ref_over_lb", "ref_over_ub", "lb_over_ub", "mode", "time", "coverage",
          "scout_x", "scout_y", "goal_x", "goal_y", "start_x", "start_y")
DEFAULT_OBS_SIZE = (48, 64)
_TERMINAL = (EpisodeStatus.OPTIMAL, EpisodeStatus.INFEASIBLE,
             EpisodeStatus.EXPLORED_NO_VERDICT)
_SCENE_CACHE = 8  # scenes kept per env (a list of specs is loaded once each)


# -- the observation ---------------------------------------------------------------------
def observation_space(obs_size: tuple[int, int] = DEFAULT_OBS_SIZE) -> spaces.Dict:
    """The observation space for an image of ``obs_size = (h, w)`` (see the module)."""
    h, w = obs_size
    low = np.zeros(len(VECTOR), dtype=np.float32)
    low[6:] = -1.0
    return spaces.Dict({
        "image": spaces.Box(0.0, 1.0, (len(CHANNELS), h, w), dtype=np.float32),
        "vector": spaces.Box(low, np.ones(len(VECTOR), dtype=np.float32), dtype=np.float32),
    })


def _obs_size(v: Any) -> tuple[int, int]:
    """``(h, w)`` from a pair or an ``"HxW"`` string (a CLI option), both >= 1."""
    if isinstance(v, str):
        parts = v.lower().split("x")
        if len(parts) != 2:
            raise PlanningError(f"obs_size must be HxW (e.g. 48x64), got {v!r}")
        v = parts
    try:
        h, w = (int(x) for x in v)
    except (TypeError, ValueError):
        raise PlanningError(f"obs_size must be a pair (h, w) of integers, got {v!r}") from None
    if h < 1 or w < 1:
        raise PlanningError(f"obs_size must be >= 1 in both, got {(h, w)}")
    return h, w


@numba.njit(cache=True)
def _block_stats(explored: np.ndarray, cnorm: np.ndarray, block_of_row: np.ndarray,
                 block_of_col: np.ndarray, h: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """Per block: the number of explored cells and the sum of their normalised costs (one
    pass over the map; each cell belongs to one block)."""
    seen = np.zeros((h, w), dtype=np.float64)
    known = np.zeros((h, w), dtype=np.float64)
    H, W = explored.shape
    for i in range(H):
        bi = block_of_row[i]
        for j in range(W):
            if explored[i, j]:
                bj = block_of_col[j]
                seen[bi, bj] += 1.0
                known[bi, bj] += cnorm[i, j]
    return seen, known


def _starts(n_cells: int, n_blocks: int) -> np.ndarray:
    """First cell of each of ``n_blocks`` near-equal blocks over ``n_cells`` cells (a block
    repeats a cell when there are more blocks than cells)."""
    return (np.arange(n_blocks) * n_cells) // n_blocks


class Observer:
    """Builds observations for one scene (the costs normalised once, block indices kept).

    Parameters
    ----------
    scene : Scene
        The scene of the episode.
    c_min, c_max : float
        The episode's cost bounds (its follower side's).
    obs_size : (int, int)
        ``(h, w)`` of the image.
    """

    def __init__(self, scene: Scene, c_min: float, c_max: float,
                 obs_size: tuple[int, int] = DEFAULT_OBS_SIZE) -> None:
        grid = scene.grid
        self.h, self.w = h, w = obs_size
        self.H, self.W = H, W = grid.shape
        self.origin = (float(grid.origin[0]), float(grid.origin[1]))
        self.size_m = (W * grid.resolution, H * grid.resolution)
        self.rows, self.cols = _starts(H, h), _starts(W, w)
        # No larger than the map: each cell is in one block, and one compiled pass sums
        # them (4x faster than NumPy's reductions at 640 x 480). Larger: reduceat, a
        # block that repeats a cell holding that cell.
        self.one_pass = H >= h and W >= w
        self.block_of_row = np.searchsorted(self.rows, np.arange(H), side="right") - 1
        self.block_of_col = np.searchsorted(self.cols, np.arange(W), side="right") - 1
        nr = np.maximum(np.diff(np.append(self.rows, H)), 1)
        nc = np.maximum(np.diff(np.append(self.cols, W)), 1)
        nr[:-1][self.rows[:-1] == self.rows[1:]] = 1
        nc[:-1][self.cols[:-1] == self.cols[1:]] = 1
        self.area = (nr[:, None] * nc[None, :]).astype(np.float32)
        cost = grid.cost
        with np.errstate(invalid="ignore", divide="ignore"):
            cn = np.where(np.isfinite(cost), cost / c_max, 1.0)
        self.cnorm = np.clip(cn, 0.0, 1.0).astype(np.float32)
        self.ref = c_min * math.dist(scene.start, scene.goal)
        self.start = self.to_unit(scene.start)
        self.goal = self.to_unit(scene.goal)

    def to_unit(self, p: Sequence[float]) -> tuple[float, float]:
        """World (x, y) -> the action's frame, [-1, 1] over the map."""
        return (2.0 * (p[0] - self.origin[0]) / self.size_m[0] - 1.0,
                2.0 * (p[1] - self.origin[1]) / self.size_m[1] - 1.0)

    def to_world(self, a: Any) -> tuple[float, float]:
        """An action (clipped to [-1, 1]) -> world (x, y) on the map."""
        a = np.clip(np.asarray(a, dtype=np.float64).reshape(2), -1.0, 1.0)
        x = self.origin[0] + (a[0] + 1.0) / 2.0 * self.size_m[0]
        y = self.origin[1] + (a[1] + 1.0) / 2.0 * self.size_m[1]
        # Rounding must not put the corner a hair off the closed extent.
        x = min(max(x, self.origin[0]), self.origin[0] + self.size_m[0])
        y = min(max(y, self.origin[1]), self.origin[1] + self.size_m[1])
        return float(x), float(y)

    def _block_sum(self, a: np.ndarray) -> np.ndarray:
        r = np.add.reduceat(a, self.rows, axis=0, dtype=np.float64)
        return np.add.reduceat(r, self.cols, axis=1, dtype=np.float64)

    def _blocks(self, explored: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(explored cells, sum of their normalised costs) per block."""
        if self.one_pass:
            return _block_stats(explored, self.cnorm, self.block_of_row, self.block_of_col,
                                self.h, self.w)
        return (self._block_sum(explored),
                self._block_sum(np.where(explored, self.cnorm, np.float32(0.0))))

    def _mark(self, img: np.ndarray, path: np.ndarray | None) -> None:
        """Set the blocks ``path`` (world (N, 2)) crosses to 1 (sampled every half block)."""
        if path is None or len(path) == 0:
            return
        u = (path[:, 0] - self.origin[0]) * (self.w / self.size_m[0])
        v = (path[:, 1] - self.origin[1]) * (self.h / self.size_m[1])
        if len(path) > 1:
            s = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(u), np.diff(v)))))
            at = np.arange(0.0, s[-1], 0.5)
            u, v = np.append(np.interp(at, s, u), u[-1]), np.append(np.interp(at, s, v), v[-1])
        img[np.clip(v.astype(np.int64), 0, self.h - 1),
            np.clip(u.astype(np.int64), 0, self.w - 1)] = 1.0

    def __call__(self, state: ScoutState) -> dict[str, np.ndarray]:
        """The observation at ``state`` (a new dict of new arrays)."""
        img = np.zeros((len(CHANNELS), self.h, self.w), dtype=np.float32)
        seen, known = self._blocks(state.explored)
        img[0] = seen / self.area
        img[1] = known / np.maximum(seen, 1.0)
        np.clip(img[:2], 0.0, 1.0, out=img[:2])
        self._mark(img[2], state.optimistic_path)
        self._mark(img[3], state.feasible_path)
        px, py = state.pose
        i = int((py - self.origin[1]) * (self.h / self.size_m[1]))
        j = int((px - self.origin[0]) * (self.w / self.size_m[0]))
        img[4, min(max(i, 0), self.h - 1), min(max(j, 0), self.w - 1)] = 1.0
        return {"image": img, "vector": self.vector(state)}

    def vector(self, state: ScoutState) -> np.ndarray:
        """The vector part of the observation (see the module)."""
        lb, ub, ref = state.lower_bound, state.upper_bound, self.ref

        def ratio(a: float, b: float) -> float:
            return min(a / b, 1.0) if 0 < b < math.inf and a < math.inf else 0.0

        c_min = state.mode == "c_min"
        pose = self.to_unit(state.pose)
        v = [ratio(ref, lb) if c_min else 0.0, ratio(ref, ub),
             ratio(lb, ub) if c_min else 0.0, 1.0 if c_min else 0.0,
             min(state.t / state.time_limit, 1.0), state.coverage,
             *pose, *self.goal, *self.start]
        out = np.asarray(v, dtype=np.float32)
        np.clip(out[6:], -1.0, 1.0, out=out[6:])
        return out


def auto_budget(scene: Scene, **scout_options: Any) -> float:
    """The default budget: ten lawnmower covers of the map, in scout seconds.

    One cover is the map's area over the camera footprint's side times ``v_max`` (the
    sweep's length at full speed); ten leave a random policy time for a verdict on most
    scenes (see ``results/gym``) and end the episodes of a policy that hovers.
    """
    cfg = make_config(**scout_options)
    xmin, ymin, xmax, ymax = scene.grid.bounds
    side = min(cfg.camera.footprint, xmax - xmin, ymax - ymin)
    return 10.0 * (xmax - xmin) * (ymax - ymin) / (side * cfg.motion.v_max)


# -- the environment ---------------------------------------------------------------------
class ScoutEnv(gymnasium.Env):
    """The scout's decision as a Gymnasium environment (see :mod:`scoutplan.gym`).

    Parameters
    ----------
    scene : str or sequence of str
        A scene spec, a list of specs (one drawn per reset), or a generator: a spec
        with ``{seed}`` in it, formatted with a seed drawn from ``scene_seeds``.
    follower : str
        The follower (default grid A*); ``follower_options`` its options.
    budget : float, "auto" or None
        Scout seconds per episode (``truncated`` when they run out); "auto" (default):
        :func:`auto_budget` of each scene; None: the scout option ``max_time``.
    obs_size : (int, int) or "HxW"
        Size of the observation's image, default ``(48, 64)``.
    scene_seeds : (int, int) or sequence of int, optional
        For a generator: the scene seeds drawn from (a pair is ``range(lo, hi)``);
        default ``(0, 2**31 - 1)``.
    maps_dir : str, optional
        Folder of the authors' maps (``paper:`` scenes).
    render_mode : None
        No rendering (the record's ``scoutplan plot`` and ``animate`` draw episodes).
    **scout_options
        Scout options (``v_max``, ``frame_rate``, ``c_min``...), as for
        :func:`scoutplan.scout`.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, scene: str | Sequence[str] = "default", *,
                 follower: str = "grid_astar", follower_options: dict[str, Any] | None = None,
                 budget: float | str | None = "auto",
                 obs_size: tuple[int, int] | str = DEFAULT_OBS_SIZE,
                 scene_seeds: tuple[int, int] | Sequence[int] | None = None,
                 maps_dir: str | None = None, render_mode: str | None = None,
                 **scout_options: Any) -> None:
        if render_mode is not None:
            raise PlanningError(f"ScoutEnv renders nothing; render_mode must be None, got "
                                f"{render_mode!r}")
        self._kwargs = dict(scene=scene, follower=follower, follower_options=follower_options,
                            budget=budget, obs_size=obs_size, scene_seeds=scene_seeds,
                            maps_dir=maps_dir, **scout_options)
        specs = [scene] if isinstance(scene, str) else list(scene)
        if not specs or not all(isinstance(s, str) for s in specs):
            raise PlanningError(f"scene must be a spec or a non-empty list of specs, got "
                                f"{scene!r}")
        self.specs = specs
        if scene_seeds is None:
            scene_seeds = (0, 2**31 - 1)
        self.scene_seeds = (range(*scene_seeds) if len(scene_seeds) == 2
                            and not isinstance(scene_seeds, range) else scene_seeds)
        if len(self.scene_seeds) == 0:
            raise PlanningError("scene_seeds must not be empty")
        if not (budget is None or budget == "auto" or (isinstance(budget, (int, float))
                                                        and budget > 0)):
            raise PlanningError(f"budget must be seconds > 0, 'auto' or None, got {budget!r}")
        self.budget_option = budget
        make_config(**scout_options)  # a bad option fails here, not at the first reset
        self.scout_options = dict(scout_options)
        self.follower, self.follower_options = follower, dict(follower_options or {})
        self.maps_dir = maps_dir
        self.obs_size = _obs_size(obs_size)
        self.render_mode = None
        self.action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float32)
        self.observation_space = observation_space(self.obs_size)
        self._scenes: OrderedDict[str, Scene] = OrderedDict()
        self._episode: Any = None
        self._observer: Observer | None = None
        self._actions: list[np.ndarray] = []
        self._drawn: tuple[str, int] | None = None
        self._ended = False
        self._result: Any = None

    # -- scenes and episodes -----------------------------------------------------------
    def _scene(self, spec: str) -> Scene:
        if spec not in self._scenes:
            self._scenes[spec] = load_scene(spec, self.maps_dir)
            while len(self._scenes) > _SCENE_CACHE:
                self._scenes.popitem(last=False)
        return self._scenes[spec]

    def _draw(self) -> str:
        rng = self.np_random
        spec = self.specs[int(rng.integers(len(self.specs)))] if len(self.specs) > 1 \
            else self.specs[0]
        if "{seed}" in spec:
            seed = self.scene_seeds[int(rng.integers(len(self.scene_seeds)))]
            spec = spec.replace("{seed}", str(int(seed)))
        return spec

    def _open(self, spec: str, episode_seed: int) -> None:
        scene = self._scene(spec)
        budget = self.budget_option
        if budget == "auto":
            budget = auto_budget(scene, **self.scout_options)
        self._episode = start_episode(scene, self.follower, episode_seed,
                                      method="gym", follower_options=self.follower_options,
                                      budget=budget, **self.scout_options)
        ep = self._episode._ep
        self._observer = Observer(scene, ep.c_min, ep.c_max, self.obs_size)
        self._drawn = (spec, episode_seed)
        self._actions = []
        self._ended = False
        self._result = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None
              ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Draw a scene and an episode seed (``options={"scene": SPEC}``: that scene) and
        take the first camera frame."""
        super().reset(seed=seed)
        options = dict(options or {})
        spec = options.pop("scene", None)
        if options:
            raise PlanningError(f"unknown reset option(s) {sorted(options)} (known: scene)")
        drawn = self._draw()  # drawn either way: the generator's stream stays the same
        episode_seed = int(self.np_random.integers(2**31 - 1))
        self._open(spec if spec is not None else drawn, episode_seed)
        return self._observe(), self._info()

    def step(self, action: Any) -> tuple[dict[str, np.ndarray], float, bool, bool,
                                         dict[str, Any]]:
        """Fly one segment to the target ``action`` (see the module for the spaces)."""
        if self._episode is None or self._ended:
            raise PlanningError("call reset() first: the episode has "
                                + ("ended" if self._ended else "not started"))
        a = np.asarray(action, dtype=np.float64)
        if a.size != 2:
            raise PolicyError(f"action must be 2 numbers in [-1, 1], got shape {a.shape}")
        seconds = 0.0
        if not self._episode.done:  # a verdict at the first frame leaves nothing to fly
            seconds = self._episode.step(self._observer.to_world(a))
            self._actions.append(a.reshape(2).copy())
        terminated = truncated = False
        info = self._info()
        if self._episode.done:
            self._ended = True
            self._result = self._episode.result()
            terminated = self._result.status in _TERMINAL
            truncated = not terminated
            info.update(_final_info(self._result))
        return self._observe(), -float(seconds), terminated, truncated, info

    def _observe(self) -> dict[str, np.ndarray]:
        return self._observer(self._episode.state)

    def _info(self) -> dict[str, Any]:
        ep = self._episode._ep
        return {"t": float(ep.t), "coverage": float(ep.partial.coverage),
                "mode": ep.side.mode.value, "scene": self._drawn[0]}

    def result(self) -> Any:
        """The record of the episode that just ended (an :class:`EpisodeResult`, as
        :func:`scoutplan.scout` returns), None while it runs."""
        return self._result

    # -- pickling: the constructor's arguments, the generator, and the actions so far ---
    def __getstate__(self) -> dict[str, Any]:
        return {"kwargs": self._kwargs, "np_random": None if self._np_random is None
                else self._np_random.bit_generator.state,
                "np_random_seed": getattr(self, "_np_random_seed", None),
                "drawn": self._drawn, "actions": list(self._actions), "ended": self._ended}

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Rebuild the env and replay the episode's actions (episodes are deterministic,
        so the copy is where the original was)."""
        self.__init__(**state["kwargs"])
        if state["np_random"] is not None:
            from gymnasium.utils import seeding

            self._np_random, _ = seeding.np_random(0)
            self._np_random.bit_generator.state = state["np_random"]
            self._np_random_seed = state["np_random_seed"]
        if state["drawn"] is not None:
            self._open(*state["drawn"])
            for a in state["actions"]:
                self.step(a)
            if state["ended"] and not self._ended:  # a verdict at the first frame, stepped
                self.step(np.zeros(2))


def _final_info(result: Any) -> dict[str, Any]:
    return {"status": result.status.name, "follower_cost": float(result.follower_cost),
            "tau_first": result.tau_first, "tau_opt": result.tau_opt,
            "tau_term": result.tau_term, "coverage": float(result.coverage),
            "optimal_cost": float(result.optimal_cost),
            "exact_optimal_cost": float(result.exact_optimal_cost)}


# -- a learned scout as a method -----------------------------------------------------------
class LearnedPolicy(ScoutPolicy):
    """A model from observation to action as a scout method.

    It builds the observation :class:`ScoutEnv` gives (the same code) and flies to the
    action the model returns, mapped onto the map as the env maps it. Run it by its
    import path: ``scoutplan run --method scoutplan.gym:LearnedPolicy --scout-option
    model=PATH.zip`` or in a sweep ``{plugin: scoutplan.gym:LearnedPolicy, model: PATH}``.

    Parameters
    ----------
    model : str, optional
        Path of a Stable-Baselines3 PPO zip (``PPO.save``); stable-baselines3 is
        imported only then. Its observation space sets ``obs_size``.
    predict : callable, object or str, optional
        Instead of ``model``: a callable ``obs -> action``, an object with
        ``predict(obs, deterministic=True)`` (a Stable-Baselines3 model), or the import
        path ``package.module:name`` of either.
    obs_size : (int, int) or "HxW", optional
        The image size the model takes (default: the model's, else ``(48, 64)``).
    deterministic : bool
        Passed to a model's ``predict`` (default True).
    """

    name = "learned"

    def __init__(self, model: str | None = None, predict: Any = None,
                 obs_size: tuple[int, int] | str | None = None,
                 deterministic: bool = True) -> None:
        if (model is None) == (predict is None):
            raise PolicyError("LearnedPolicy takes one of model=PATH.zip or predict=CALLABLE")
        self.deterministic = bool(deterministic)
        size = None if obs_size is None else _obs_size(obs_size)
        if model is not None:
            try:
                from stable_baselines3 import PPO
            except ImportError:
                raise PolicyError("LearnedPolicy(model=...) needs stable-baselines3 "
                                  "(pip install 'scoutplan[learn]')") from None
            self.model: Any = PPO.load(str(model), device="cpu")
            shape = self.model.observation_space["image"].shape
            if size is not None and size != tuple(shape[1:]):
                raise PolicyError(f"obs_size {size} differs from the model's {shape[1:]}")
            size = tuple(int(s) for s in shape[1:])
            self.name = f"learned:{model}"
        else:
            if isinstance(predict, str):
                from scoutplan.followers import is_import_path
                if not is_import_path(predict):
                    raise PolicyError(f"predict must be a callable or a package.module:name "
                                      f"import path, got {predict!r}")
                import importlib
                mod, _, attr = predict.partition(":")
                predict = getattr(importlib.import_module(mod), attr)
            if not (callable(predict) or hasattr(predict, "predict")):
                raise PolicyError(f"predict must be callable or have .predict, got "
                                  f"{type(predict).__name__}")
            self.model = predict
        self.obs_size = size or DEFAULT_OBS_SIZE
        self._observer: Observer | None = None
        self._episode: Any = None

    def reset(self, scene: Scene, seed: int) -> None:
        self._observer = self._episode = None

    def observation(self, state: ScoutState) -> dict[str, np.ndarray]:
        """The env's observation at ``state`` (inside an episode of :func:`scoutplan.scout`)."""
        ep = state._episode
        if ep is None:
            raise PolicyError("LearnedPolicy needs the episode's cost bounds; run it through "
                              "scoutplan.scout, not on a bare ScoutState")
        if ep is not self._episode:
            self._observer = Observer(ep.scene, ep.c_min, ep.c_max, self.obs_size)
            self._episode = ep
        return self._observer(state)

    def next_target(self, state: ScoutState) -> tuple[float, float]:
        obs = self.observation(state)
        if hasattr(self.model, "predict"):
            out = self.model.predict(obs, deterministic=self.deterministic)
        else:
            out = self.model(obs)
        if isinstance(out, tuple):  # SB3: (action, recurrent state)
            out = out[0]
        a = np.asarray(out, dtype=np.float64)
        if a.size != 2 or not np.isfinite(a).all():
            raise PolicyError(f"method {self.name!r}: the model returned {a!r}, not 2 finite "
                              "numbers")
        return self._observer.to_world(a)


# -- registration --------------------------------------------------------------------------
def register_envs() -> None:
    """Register ``scoutplan/Scout-v0`` (once; importing this module does it)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="scoutplan.gym:ScoutEnv")


register_envs()
