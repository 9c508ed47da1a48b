"""Scout policies: the scout's decision "where to fly next", and how a method is found.

A :class:`ScoutPolicy` is given a read-only :class:`ScoutState` at each decision point of
an episode and returns the next flight target, world ``(x, y)`` in metres. The episode
flies straight there under the motion model with the camera on, updating the follower
side frame by frame; the verdict (OPTIMAL, INFEASIBLE) is the follower side's alone, so
whatever a policy does, a verdict is right: a policy only decides how soon it comes.

Every built-in method is a policy: :class:`GainPolicy` wraps a gain strategy (path_aware,
proof_aware, the baselines, the oracle, the lawnmower) on today's viewpoint tree and
:class:`~scoutplan.scout.planner.SegmentPlanner`, and flies exactly the episodes the
gain flew before policies existed.

A method is named in one of these ways (:func:`make_policy`):

- a built-in or registered name (``path_aware``, ``scoutplan.register_method``);
- the name of an entry point of the group ``scoutplan.methods`` of an installed package;
- an import path ``package.module:Name`` of a :class:`ScoutPolicy` subclass or a
  factory that returns one (or a :class:`~scoutplan.scout.gains.GainStrategy`);
- a :class:`ScoutPolicy` instance (in Python: ``scoutplan.scout(scene, method=obj)``).

A policy from outside the package that fails to import, is not a policy, raises, or
returns a target that is not a finite pair on the map stops the episode with
:class:`PolicyError`, one line naming it (``scoutplan run`` exits 2, a sweep records
that run FAILED and completes the others).
"""

from __future__ import annotations

import abc
import importlib
import inspect
import math
from collections.abc import Callable, Mapping
from importlib.metadata import entry_points
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from scoutplan._text import closest, did_you_mean, one_line
from scoutplan.errors import PlanningError, ScoutplanError, UnknownNameError
from scoutplan.followers import is_import_path
from scoutplan.scout import gains as _gains

if TYPE_CHECKING:
    from scoutplan.scenes import Scene
    from scoutplan.scout.gains import GainStrategy

__all__ = [
    "DEFAULT_METHOD",
    "ENTRY_POINT_GROUP",
    "GainPolicy",
    "PolicyError",
    "ScoutPolicy",
    "ScoutState",
    "check_target",
    "default_method",
    "list_methods",
    "make_policy",
    "method_label",
    "policy_parameters",
    "register_method",
    "split_options",
]

ENTRY_POINT_GROUP = "scoutplan.methods"

#: The method a run flies when it names none (``scoutplan run``, :func:`scoutplan.scout`):
#: the anytime scout, which on the held-out study (``results/sweeps/anytime/report.md``)
#: finds the first path, the optimum and the proof sooner than path_aware on every scene
#: class (issue 29's bars: tau_first <= 1.1x, tau* <= 0.8x, tau_inf <= 0.65x path_aware's,
#: no worse on infeasible scenes).
DEFAULT_METHOD = "anytime"
#: The paper's own method, which ``preset=paper`` flies when no method is named.
PAPER_METHOD = "path_aware"


def default_method(options: Mapping[str, Any] | None = None) -> str:
    """The method of a run that names none, given its flat scout options.

    ``preset=paper`` asks for the paper's scout, method included: then the paper's
    ``path_aware``; otherwise :data:`DEFAULT_METHOD`.
    """
    preset = (options or {}).get("preset")
    return PAPER_METHOD if isinstance(preset, str) and preset.strip().lower() == "paper" \
        else DEFAULT_METHOD


class PolicyError(ScoutplanError):
    """A scout policy could not be loaded or misbehaved: its module fails to import, it is
    not a :class:`ScoutPolicy`, it raised, or it returned a target that is not a finite
    ``(x, y)`` on the map. The message names the policy."""


# -- the state a policy sees -------------------------------------------------------------
def _frozen(a: np.ndarray | None) -> np.ndarray | None:
    """A read-only view of ``a`` (the episode's own array stays writable for it)."""
    if a is None:
        return None
    v = a.view()
    v.flags.writeable = False
    return v


class ScoutState:
    """What the scout knows at a decision point, read-only.

    Arrays are read-only views of the episode's own (no copies): valid for the call of
    :meth:`ScoutPolicy.next_target` they are given to; copy what you keep (``explored``
    grows as the episode goes on). :attr:`known_cost` is built on first access only (a
    policy that never reads it pays nothing for it).

    Attributes
    ----------
    t : float
        Scout time now, simulated seconds since the start.
    pose : (float, float)
        The scout's position now, world (x, y) in metres.
    explored : ndarray of bool, shape (H, W)
        Cells seen so far; row index grows with y (see :class:`scoutplan.GridMap`).
    optimistic_path, feasible_path : ndarray (N, 2) or None
        The follower's optimistic path (unknown cells at the mode's cost) and its
        feasible path (through explored cells only), world (x, y); None while there is
        none.
    lower_bound : float
        In ``c_min`` mode the cost of the optimistic path, a lower bound on the optimum
        (``inf`` when no optimistic path exists); in ``c_max`` mode nothing is proven
        yet and it is ``0.0``.
    upper_bound : float
        Cost of the feasible path, an upper bound on the optimum (``inf`` while none).
    mode : {"c_max", "c_min"}
        The follower side's mode (the cost unknown cells are given).
    coverage : float
        Explored fraction of the map's cells, in [0, 1].
    time_limit : float
        The episode ends without a verdict at this scout time (the budget, else
        ``max_time``).
    resolution : float
        Metres per cell.
    origin : (float, float)
        World (x, y) of the map's corner at cell [0, 0].
    shape : (int, int)
        (H, W) cells.
    extent : (float, float, float, float)
        ``(xmin, ymin, xmax, ymax)``: a target must lie in this closed rectangle.
    start, goal : (float, float)
        The follower's start and goal, world (x, y).
    """

    __slots__ = ("t", "pose", "explored", "optimistic_path", "feasible_path", "lower_bound",
                 "upper_bound", "mode", "coverage", "time_limit", "resolution", "origin",
                 "shape", "extent", "start", "goal", "_cost", "_known_cost", "_episode")

    def __init__(self, *, t: float, pose: tuple[float, float], explored: np.ndarray,
                 cost: np.ndarray, optimistic_path: np.ndarray | None,
                 feasible_path: np.ndarray | None, lower_bound: float, upper_bound: float,
                 mode: str, coverage: float, time_limit: float, resolution: float,
                 origin: tuple[float, float], start: tuple[float, float],
                 goal: tuple[float, float], episode: Any = None) -> None:
        h, w = explored.shape
        ox, oy = origin
        values = {
            "t": float(t), "pose": (float(pose[0]), float(pose[1])),
            "explored": _frozen(explored), "optimistic_path": _frozen(optimistic_path),
            "feasible_path": _frozen(feasible_path), "lower_bound": float(lower_bound),
            "upper_bound": float(upper_bound), "mode": str(mode),
            "coverage": float(coverage), "time_limit": float(time_limit),
            "resolution": float(resolution), "origin": (float(ox), float(oy)),
            "shape": (int(h), int(w)),
            "extent": (float(ox), float(oy), float(ox + w * resolution),
                       float(oy + h * resolution)),
            "start": (float(start[0]), float(start[1])),
            "goal": (float(goal[0]), float(goal[1])),
            # The true costs, private: known_cost shows them only where explored.
            "_cost": cost, "_known_cost": None,
            # The episode, for the built-in policies (GainPolicy); None when the state
            # was built outside an episode.
            "_episode": episode,
        }
        for k, v in values.items():
            object.__setattr__(self, k, v)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"ScoutState is read-only (cannot set {name!r})")

    def __delattr__(self, name: str) -> None:
        raise AttributeError(f"ScoutState is read-only (cannot delete {name!r})")

    @property
    def known_cost(self) -> np.ndarray:
        """(H, W) float, read-only: the true follower cost where explored, ``nan`` where
        not, ``inf`` on explored blocked cells. Built on first access (one pass over the
        map), then kept for this state."""
        if self._known_cost is None:
            kc = np.where(self.explored, self._cost, np.nan)  # blocked cells hold inf
            kc.flags.writeable = False
            object.__setattr__(self, "_known_cost", kc)
        return self._known_cost

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """The cell ``(i, j)`` that contains world point ``(x, y)`` (clipped to the map)."""
        h, w = self.shape
        i = int(math.floor((y - self.origin[1]) / self.resolution))
        j = int(math.floor((x - self.origin[0]) / self.resolution))
        return min(max(i, 0), h - 1), min(max(j, 0), w - 1)

    def cell_to_world(self, i: int, j: int) -> tuple[float, float]:
        """World (x, y) of the centre of cell ``(i, j)``."""
        r = self.resolution
        return self.origin[0] + (j + 0.5) * r, self.origin[1] + (i + 0.5) * r

    def __repr__(self) -> str:
        return (f"ScoutState(t={self.t:g}, pose={self.pose}, mode={self.mode!r}, "
                f"coverage={self.coverage:.3f}, lower_bound={self.lower_bound:g}, "
                f"upper_bound={self.upper_bound:g})")


# -- the interface -------------------------------------------------------------------------
class ScoutPolicy(abc.ABC):
    """The scout's decision: where to fly next.

    Subclass it and implement :meth:`next_target`; :meth:`reset` is optional. A policy
    is used for one episode at a time: the episode calls ``reset(scene, seed)`` once, then
    ``next_target(state)`` at each decision point (at the start and after each flight
    that ended without a verdict within the time limit) and flies straight to the
    target, taking a camera frame at every tick. A target at the scout's own position
    hovers until the next tick, so time always passes.

    Attributes
    ----------
    name : str
        What run records call the method when it is given as an instance (default: the
        class's import path).
    scout_defaults : Mapping
        Flat scout options this policy flies best with (like
        :attr:`scoutplan.scout.gains.GainStrategy.scout_defaults`); the caller's win.
    reproducible : bool
        False if the policy's targets can depend on wall time (a time-bounded search,
        a clock-seeded generator); the run record's ``reproducible`` says so then.
        Default True.

    Examples
    --------
    >>> class Straight(ScoutPolicy):
    ...     '''Fly to the goal and hover there.'''
    ...     def next_target(self, state):
    ...         return state.goal
    """

    name: str = ""
    scout_defaults: ClassVar[Mapping[str, Any]] = {}
    reproducible: bool = True

    def reset(self, scene: Scene, seed: int) -> None:  # noqa: B027 - optional hook
        """Called once before an episode's first :meth:`next_target`. The default does
        nothing."""

    @abc.abstractmethod
    def next_target(self, state: ScoutState) -> tuple[float, float]:
        """The next flight target, world ``(x, y)`` in metres, inside ``state.extent``."""


class GainPolicy(ScoutPolicy):
    """A gain-based method as a policy: the viewpoint tree and :class:`SegmentPlanner`.

    Each call re-roots the tree at the node the scout just reached (for every call after
    the first), re-scores and grows it and returns the chosen node's position, exactly
    what the episode loop did before policies existed (so its episodes are the same bit
    for bit). It needs the episode's internals (its partial map, the follower side's
    optimistic cells, its timings), which the episode hands over in the state's private
    handle; it cannot be driven from a bare :class:`ScoutState`.

    Parameters
    ----------
    gain : GainStrategy
        The method's gain.
    name : str, optional
        The method's name (default: the gain's).
    builtin : bool
        A gain of scoutplan's own (its exceptions are bugs of ours and propagate as
        they are); False for a plug-in's gain (they become :class:`PolicyError`).
    """

    def __init__(self, gain: GainStrategy, name: str | None = None,
                 builtin: bool = True) -> None:
        self.gain = gain
        self.builtin = builtin
        self.name = name or gain.name
        self.scout_defaults = dict(getattr(gain, "scout_defaults", {}))
        self._seed = 0
        self._episode: Any = None
        self.tree: Any = None
        self.planner: Any = None
        self._node: int | None = None

    def reset(self, scene: Scene, seed: int) -> None:
        """Forget the last episode's tree; the next one samples with ``seed``."""
        self._seed = int(seed)
        self._episode = self.tree = self.planner = None
        self._node = None

    def _bind(self, ep: Any) -> None:
        from scoutplan.scout.planner import SegmentPlanner
        from scoutplan.scout.tree import ViewpointTree

        scene, config = ep.scene, ep.config
        self._episode = ep
        self.tree = ViewpointTree(scene.start, scene.grid.bounds, config.motion.flight_time,
                                  config.tree)
        self.planner = SegmentPlanner(self.tree, self.gain, ep.partial, config.camera,
                                      config.motion, scene.goal,
                                      np.random.default_rng(self._seed), ep.timings,
                                      scene.start, ep.c_min)
        self._node = None

    def next_target(self, state: ScoutState) -> tuple[float, float]:
        ep = state._episode
        if ep is None:
            raise PolicyError(f"method {self.name!r} plans on the episode's viewpoint tree; "
                              "run it through scoutplan.scout, not on a bare ScoutState")
        if ep is not self._episode:
            self._bind(ep)
        elif self._node is not None:
            # Called again: the last flight reached its node (a flight cut short by a
            # verdict or the time limit ends the episode), so the scout is there.
            self.tree.reroot(self._node)
        side = ep.side
        self._node = self.planner.step(side.optimistic_cells, side.optimistic.path,
                                       side.upper_bound)
        return self.tree.pos[self._node].copy()


# -- checking a target ---------------------------------------------------------------------
def check_target(label: str, target: Any, extent: tuple[float, float, float, float]
                 ) -> np.ndarray:
    """``target`` as a float (2,) array, or :class:`PolicyError` naming ``label``.

    A target must be a pair of finite numbers inside the closed rectangle ``extent``
    (``xmin <= x <= xmax``, ``ymin <= y <= ymax``); anything else is the policy's error,
    not something to clip silently (a policy that aims off the map is broken).
    """
    try:
        a = np.asarray(target, dtype=np.float64)
    except (TypeError, ValueError):
        raise PolicyError(f"method {label!r}: next_target returned {_show(target)}, not "
                          "an (x, y) pair of numbers") from None
    if a.shape != (2,):
        raise PolicyError(f"method {label!r}: next_target returned {_show(target)}, not "
                          "an (x, y) pair of numbers")
    if not np.isfinite(a).all():
        raise PolicyError(f"method {label!r}: next_target returned a target that is not "
                          f"finite: ({a[0]!r}, {a[1]!r})")
    xmin, ymin, xmax, ymax = extent
    if not (xmin <= a[0] <= xmax and ymin <= a[1] <= ymax):
        raise PolicyError(f"method {label!r}: target ({a[0]:g}, {a[1]:g}) is off the map "
                          f"(x in [{xmin:g}, {xmax:g}], y in [{ymin:g}, {ymax:g}])")
    return a


def _show(v: Any, limit: int = 60) -> str:
    text = one_line(repr(v))
    return text if len(text) <= limit else text[: limit - 1] + "…"


# -- the registry --------------------------------------------------------------------------
Factory = Callable[..., Any]

# name -> policy factory or "module:attribute" (imported on first use). Gain methods stay
# in scoutplan.scout.gains (their own registry, which tests and tools read).
_POLICIES: dict[str, Factory | str] = {
    "offline": "scoutplan.scout.offline:Offline",  # built-in: the clairvoyant planner
}
_entry_points_loaded = False


def _load_entry_points() -> None:
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.name not in _gains._METHODS:  # a package cannot shadow a built-in
            _POLICIES.setdefault(ep.name, ep.value)


def register_method(name: str, factory: Factory | str) -> None:
    """Make a scout method available under ``name`` (replacing one of that name).

    Parameters
    ----------
    name : str
        The method's name (``--method NAME``, a sweep's ``methods:``).
    factory : callable or str
        A :class:`~scoutplan.scout.gains.GainStrategy` subclass (a gain on the viewpoint
        tree, as before policies existed), a :class:`ScoutPolicy` subclass, a factory
        returning either, or a lazy ``"package.module:attribute"`` string.
    """
    if not (callable(factory) or is_import_path(factory)):
        raise PolicyError(f"factory for method {name!r} must be callable or a "
                          "'package.module:attribute' string")
    _load_entry_points()
    if inspect.isclass(factory) and issubclass(factory, _gains.GainStrategy):
        _POLICIES.pop(name, None)
        _gains.register_method(name, factory)
        return
    _gains._METHODS.pop(name, None)
    _POLICIES[name] = factory


def list_methods() -> list[str]:
    """Names of every method: built-in, registered and installed (entry points), sorted.
    Import paths (``package.module:Name``) work too without being listed."""
    _load_entry_points()
    return sorted(set(_gains.list_methods()) | set(_POLICIES))


def _resolve(name: str) -> Factory:
    """The factory of a registered, installed or import-path method."""
    _load_entry_points()
    if name not in _POLICIES and is_import_path(name):
        _POLICIES[name] = name
    if name not in _POLICIES:
        known = list_methods()
        raise UnknownNameError(f"unknown method {name!r}{did_you_mean(name, known)} "
                               f"(known: {', '.join(known)}; or a package.module:Name "
                               "import path)")
    factory = _POLICIES[name]
    if isinstance(factory, str):
        module_name, _, attr = factory.partition(":")
        try:
            factory = getattr(importlib.import_module(module_name), attr)
        except Exception as e:  # noqa: BLE001 - any import-time failure is the plug-in's
            what = "" if factory == name else f" from {factory!r}"
            raise PolicyError(f"method {name!r} cannot be loaded{what}: "
                              f"{type(e).__name__}: {one_line(e)}") from None
        if not callable(factory):
            raise PolicyError(f"method {name!r}: {factory!r} is not a ScoutPolicy subclass "
                              "or a factory")
        _POLICIES[name] = factory
    return factory


def policy_parameters(method: Any) -> tuple[str, ...]:
    """The options method ``method`` takes itself (its factory's keyword parameters; a
    gain's: those of :func:`scoutplan.scout.gains.gain_parameters`). ``()`` for an
    instance."""
    if isinstance(method, ScoutPolicy):
        return ()
    if isinstance(method, str) and method in _gains._METHODS:
        return _gains.gain_parameters(method)
    factory = _resolve(method)
    target = factory.__init__ if inspect.isclass(factory) else factory
    try:
        params = inspect.signature(target).parameters
    except (TypeError, ValueError):
        return ()
    kinds = (inspect.Parameter.POSITIONAL_OR_KEYWORD, inspect.Parameter.KEYWORD_ONLY)
    return tuple(p.name for p in params.values() if p.kind in kinds and p.name != "self")


def split_options(method: Any, options: Mapping[str, Any]) -> tuple[dict[str, Any],
                                                                     dict[str, Any]]:
    """``options`` as (the plug-in method's own options, the scout options).

    A plug-in's own options are those its factory takes that are no scout option (a
    scout option of the same name goes to both, as a gain's ``horizon`` does). A
    built-in method's own options are its gain's parameters that are no scout option
    (``anytime``'s ``first_route``, ``then_route``...; ``path_aware`` has none: its
    ``horizon`` and ``far_weight`` are scout options).

    Raises
    ------
    PlanningError
        For a built-in method with options of its own, on an option that is neither a
        scout option nor the method's but nearest to one of the method's (``then_rout``
        for anytime): named as the method's. Other unknown options are left for the
        scout options' own check, which offers those.
    """
    from scoutplan.core.episode import scout_option_names

    if isinstance(method, ScoutPolicy):
        return {}, dict(options)
    names = set(scout_option_names())
    if isinstance(method, str) and method in _gains._METHODS:
        accepted = _gain_own_options(method)
        for key in (k for k in options if k not in names and k not in accepted):
            if closest(key, [*accepted, *names]) in accepted:
                raise PlanningError(
                    f"unknown option {key!r} for method {method!r}"
                    f"{did_you_mean(key, accepted)} (its options: "
                    f"{', '.join(sorted(accepted))}; and the scout options)")
        return ({k: v for k, v in options.items() if k in accepted},
                {k: v for k, v in options.items() if k not in accepted})
    accepted = set(policy_parameters(method))
    own = {k: v for k, v in options.items() if k in accepted}
    rest = {k: v for k, v in options.items() if k in names or k not in accepted}
    return own, rest


def _gain_own_options(method: str) -> set[str]:
    """A built-in gain method's own options: its gain's parameters that are no scout
    option (those reach it through the scout configuration)."""
    from scoutplan.core.episode import scout_option_names

    return set(_gains.gain_parameters(method)) - set(scout_option_names())


def _refuse_unknown(method: str, options: Mapping[str, Any], accepted: set[str]) -> None:
    """Raise PolicyError naming the first of ``options`` that ``method`` does not take."""
    unknown = sorted(set(options) - accepted)
    if unknown:
        raise PolicyError(f"unknown option {unknown[0]!r} for method {method!r}"
                          f"{did_you_mean(unknown[0], accepted)} (options: "
                          f"{', '.join(sorted(accepted)) or 'none'})")


def method_label(method: Any) -> str:
    """What a run record calls ``method``: its name or import path as given; for an
    instance its ``name``, else its class's ``module:qualname``."""
    if isinstance(method, str):
        return method
    name = getattr(method, "name", "")
    if isinstance(name, str) and name:
        return name
    cls = type(method)
    return f"{cls.__module__}:{cls.__qualname__}"


def make_policy(method: Any, gain_options: Mapping[str, Any] | None = None,
                **options: Any) -> ScoutPolicy:
    """The policy of ``method``.

    Parameters
    ----------
    method : str or ScoutPolicy
        A built-in or registered name, an entry point's name, an import path
        ``package.module:Name``, or a policy instance (returned as it is).
    gain_options : Mapping, optional
        For a gain method: the scout's gain options (:class:`GainConfig` fields); the
        gain takes those it has parameters for.
    **options
        The method's own options (see :func:`split_options`): a plug-in's, or a
        built-in gain's own parameters (``anytime``'s ``then_route``...).

    Raises
    ------
    UnknownNameError
        For a name nobody registered that is no import path.
    PolicyError
        When the plug-in cannot be imported, its factory raises, or it gives something
        that is not a :class:`ScoutPolicy` (or a gain strategy).
    """
    if isinstance(method, ScoutPolicy):
        if options:
            raise PolicyError(f"method options {sorted(options)} apply to a method name, "
                              "not an instance")
        return method
    if not isinstance(method, str):
        raise PolicyError(f"method must be a name, an import path or a ScoutPolicy, "
                          f"got {_show(method)}")
    if method in _gains._METHODS:
        _refuse_unknown(method, options, _gain_own_options(method))
        return GainPolicy(_gains.make_gain(method, **{**dict(gain_options or {}),
                                                      **options}), method)
    factory = _resolve(method)
    _refuse_unknown(method, options, set(policy_parameters(method)))
    try:
        obj = factory(**options)
    except ScoutplanError:
        raise
    except Exception as e:  # noqa: BLE001 - the plug-in's failure, named as such
        raise PolicyError(f"method {method!r} could not be built: {type(e).__name__}: "
                          f"{one_line(e)}") from None
    if isinstance(obj, _gains.GainStrategy):
        return GainPolicy(obj, method, builtin=False)
    if not isinstance(obj, ScoutPolicy):
        raise PolicyError(f"method {method!r} gave {type(obj).__name__}, not a ScoutPolicy "
                          "(subclass scoutplan.ScoutPolicy and implement next_target)")
    return obj


def scout_defaults(policy: ScoutPolicy) -> dict[str, Any]:
    """The policy's :attr:`ScoutPolicy.scout_defaults` as a dict ({} when it has none or
    they are not a mapping)."""
    d = getattr(policy, "scout_defaults", None)
    return dict(d) if isinstance(d, Mapping) else {}
