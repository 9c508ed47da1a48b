"""Shared machinery of the OMPL followers (``ompl_rrtstar``, ``ompl_prmstar``).

What lives here
---------------
* **Cost kernels** (numba): the line integral of the piecewise-constant cost along one
  straight segment (:func:`segment_cost`), bit-identical to
  :func:`scoutplan.path_cost` on that segment, and its batched form for roadmap edges.
  These are the one definition of "motion cost" and "motion validity" (a motion is valid
  iff its cost is finite) used by both planners.
* **OMPL problem pieces** for a :class:`~scoutplan.GridMap` (built lazily inside the
  worker so that merely importing a planner does not import OMPL): a 2D real-vector
  state space over the map's world bounds, a state validity checker on the traversable
  mask, a :class:`MotionValidator` that checks a whole motion with one compiled call, and
  an optimization objective whose ``motionCost`` is that same integral, with the
  admissible cost-to-go heuristic ``distance * c_min``.
* **Options** common to both planners (:class:`OMPLOptions`): budgets, seed,
  simplification, guard.
* **The guard** (:func:`run_guarded`): every OMPL call runs in a short-lived worker
  process forked from a clean, pre-warmed "zygote" process. The worker arms a
  ``SIGALRM`` timer at the guard timeout (the default action kills it even when it is
  stuck in C++ holding the GIL, which is how ``PRMstar.solve`` deadlocks), the parent
  waits on the zygote's report with a timeout, and a killed or crashed worker becomes an
  outcome with a reason instead of a stalled or dead run. Forking per call also gives
  each plan a fresh OMPL random number generator, so ``ou.RNG.setSeed`` (which works only
  once per process) seeds every call.
* **Path simplification** (:func:`shortcut_path`): a cost-aware shortcut over points of
  the path; it never increases the cost (OMPL's own ``reduceVertices`` ignores the
  objective and can).

Reproducibility
---------------
A plan's OMPL stage always runs in a fresh process seeded with ``seed + 1`` (OMPL rejects
seed 0). Hence, with ``guard="subprocess"`` (the default):

* the same options and the same seed give the same OMPL result in any process, in any
  order of calls, as long as the *iteration* budget is what stops the planner (a
  ``time_limit`` that binds first makes the result depend on machine speed);
* ``seed=None`` draws a fresh seed per call and reports it in ``info["seed"]``, so any
  result can be replayed.

With ``guard="inline"`` (no process, for debugging and profiling) OMPL's generator is
seeded once per process, at the first OMPL call; a sequence of calls is then reproducible
only as a whole, from a fresh process.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import math
import os
import pickle
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import traceback
from collections.abc import Mapping
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from typing import Any, ClassVar

import numba
import numpy as np

from scoutplan.errors import PlanningError
from scoutplan.followers import FollowerPlanner
from scoutplan.maps import _BORDER_EPS, GridMap, segment_cost

__all__ = [
    "GUARD_MODES",
    "GuardOutcome",
    "OMPLFollower",
    "OMPLOptions",
    "OMPLWorkerError",
    "edge_costs",
    "ompl_seed",
    "run_guarded",
    "segment_cost",
    "shortcut_path",
]

GUARD_MODES = ("subprocess", "inline")

# Seconds the parent waits beyond the worker's own SIGALRM deadline before it kills the
# worker itself and restarts the zygote (covers a worker that blocks SIGALRM).
_GUARD_GRACE = 5.0
# Seconds allowed for the zygote to fork a worker and say so.
_FORK_TIMEOUT = 30.0
# Zygote start-up (python + numpy + numba cache load + ompl import) is ~0.5 s here.
_ZYGOTE_START_TIMEOUT = 120.0

_MAX_SEED = 2**32 - 2  # OMPL seeds are uint_fast32_t and must be non-zero: seed + 1.


class OMPLWorkerError(PlanningError):
    """The OMPL stage raised a Python exception (a bug, not a hang or crash).

    The message carries the worker's traceback. Hangs and crashes do not raise: they
    return NOT_FOUND with ``info["guard"]`` set to ``"timeout"`` or ``"crash"``.
    """


# ======================================================================================
# Cost kernels
# ======================================================================================
@numba.njit(cache=True)
def edge_costs(
    cost: np.ndarray,
    uv: np.ndarray,
    ea: np.ndarray,
    eb: np.ndarray,
    idx: np.ndarray,
    eps: float,
    scale: float,
    out: np.ndarray,
) -> None:
    """``out[e] = scale * segment_cost(uv[ea[e]] -> uv[eb[e]])`` for every ``e`` in ``idx``."""
    for k in range(idx.shape[0]):
        e = idx[k]
        a = ea[e]
        b = eb[e]
        out[e] = scale * segment_cost(cost, uv[a, 0], uv[a, 1], uv[b, 0], uv[b, 1], eps)


@numba.njit(cache=True)
def _point_costs(
    cost: np.ndarray, u: float, v: float, uv: np.ndarray, nb: np.ndarray, eps: float
) -> np.ndarray:
    """Cost (cell units) of the segments from ``(u, v)`` to ``uv[nb[k]]``."""
    out = np.empty(nb.shape[0])
    for k in range(nb.shape[0]):
        j = nb[k]
        out[k] = segment_cost(cost, u, v, uv[j, 0], uv[j, 1], eps)
    return out


@numba.njit(cache=True)
def _shortcut_dp(
    cost: np.ndarray, uv: np.ndarray, window: int, c_min: float, eps: float
) -> np.ndarray:
    """Cheapest sub-polyline of ``uv`` (keeping both ends), jumps of at most ``window``.

    The one-step jump from ``j - 1`` is scored first; then longer jumps, longest first,
    each skipped without integrating it when even the bound ``c_min * length`` cannot
    beat the best way to ``j`` so far. Among jumps that tie (to 1e-12, e.g. along a
    straight run of points) the longest wins, so the result has few vertices.
    """
    m = uv.shape[0]
    best = np.full(m, np.inf)
    prev = np.full(m, -1, dtype=np.int64)
    best[0] = 0.0
    for j in range(1, m):
        if best[j - 1] < np.inf:
            best[j] = best[j - 1] + segment_cost(
                cost, uv[j - 1, 0], uv[j - 1, 1], uv[j, 0], uv[j, 1], eps
            )
            prev[j] = j - 1
        for i in range(max(0, j - window), j - 1):
            if best[i] == np.inf:
                continue
            tol = 1e-12 * best[j] if best[j] < np.inf else 0.0
            d = math.hypot(uv[j, 0] - uv[i, 0], uv[j, 1] - uv[i, 1])
            if best[i] + c_min * d > best[j] + tol:
                continue
            c = best[i] + segment_cost(cost, uv[i, 0], uv[i, 1], uv[j, 0], uv[j, 1], eps)
            if c <= best[j] + tol:
                best[j] = c
                prev[j] = i
    n = 1
    k = m - 1
    while prev[k] >= 0:
        n += 1
        k = prev[k]
    keep = np.empty(n, dtype=np.int64)
    k = m - 1
    for q in range(n - 1, -1, -1):
        keep[q] = k
        k = prev[k]
    return keep


def _densify(uv: np.ndarray, step: float) -> np.ndarray:
    """Insert points so that no segment is longer than ``step`` (cell units)."""
    seg = np.diff(uv, axis=0)
    n = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]) / step).astype(np.int64))
    parts = [uv[:1]]
    for k in range(seg.shape[0]):
        t = (np.arange(1, n[k] + 1) / n[k])[:, None]
        parts.append(uv[k] + t * seg[k])
    out = np.concatenate(parts)
    out[-1] = uv[-1]  # keep the end bit-exact
    return out


def shortcut_path(
    grid: GridMap, path: np.ndarray, rounds: int = 2, step: float = 2.0, window: int = 32
) -> np.ndarray:
    """Cost-aware shortcutting of a world-coordinate polyline on ``grid``.

    Each round subdivides the path into pieces of at most ``step`` cells and keeps the
    cheapest sub-sequence of those points (dynamic programming over jumps of at most
    ``window`` points, each jump scored by the exact line integral). The ends are kept
    exactly. The result is accepted only if it is not more expensive than the input, so
    the cost never goes up.

    Parameters
    ----------
    grid : GridMap
    path : numpy.ndarray, shape (N, 2)
        World ``(x, y)``; a valid (finite-cost) path.
    rounds, step, window : int, float, int
        Subdivide-and-shortcut rounds, subdivision length (cells), longest jump (points).

    Returns
    -------
    numpy.ndarray, shape (M, 2)
    """
    from scoutplan.maps import path_cost

    p = np.ascontiguousarray(path, dtype=np.float64)
    if p.shape[0] < 3:
        return p
    r = grid.resolution
    ox, oy = grid.origin
    best = p
    best_cost = path_cost(grid, p)
    if not math.isfinite(best_cost):
        return p
    for _ in range(rounds):
        uv = np.column_stack(((best[:, 0] - ox) / r, (best[:, 1] - oy) / r))
        dense = _densify(uv, step)
        keep = _shortcut_dp(grid.cost, dense, window, grid.c_min, _BORDER_EPS)
        cand_uv = dense[keep]
        cand = np.column_stack((ox + cand_uv[:, 0] * r, oy + cand_uv[:, 1] * r))
        cand[0] = p[0]
        cand[-1] = p[-1]
        c = path_cost(grid, cand)
        if not c <= best_cost:
            break
        improved = c < best_cost * (1.0 - 1e-12)
        best, best_cost = cand, c
        if not improved:
            break
    return best


def ompl_seed(seed: int) -> int:
    """The OMPL generator seed used for ``seed``: ``seed + 1`` (OMPL rejects 0)."""
    return int(seed) + 1


def _warm_kernels() -> None:
    """Compile (or load from numba's cache) every kernel once."""
    c = np.ones((2, 2))
    uv = np.array([[0.5, 0.5], [1.5, 1.2]])
    segment_cost(c, 0.5, 0.5, 1.5, 1.5, _BORDER_EPS)
    out = np.empty(1)
    z = np.zeros(1, dtype=np.int64)
    edge_costs(c, uv, z, z + 1, z, _BORDER_EPS, 1.0, out)
    _point_costs(c, 0.1, 0.1, uv, z, _BORDER_EPS)
    _shortcut_dp(c, uv, 4, 1.0, _BORDER_EPS)


# ======================================================================================
# OMPL problem pieces (imported and defined only where OMPL runs: in the worker)
# ======================================================================================
_OMPL: dict[str, Any] = {}


def ompl_modules() -> tuple[Any, Any, Any]:
    """``(ompl.base, ompl.geometric, ompl.util)``, imported on first use, Info logs off."""
    if not _OMPL:
        from ompl import base as ob
        from ompl import geometric as og
        from ompl import util as ou

        ou.setLogLevel(ou.LogLevel.LOG_WARN)
        _OMPL.update(ob=ob, og=og, ou=ou)
    return _OMPL["ob"], _OMPL["og"], _OMPL["ou"]


@dataclass
class MapProblem:
    """OMPL objects of one planning problem on a cost map (worker side).

    Attributes
    ----------
    space, si, pdef, objective
        The real-vector state space over the map's world bounds, its space information
        (validity from ``traversable``, motions checked by :func:`segment_cost`), the
        problem definition (start, goal) and the line-integral objective.
    keep : list
        Python objects OMPL holds raw pointers to; kept alive with the problem.
    """

    space: Any
    si: Any
    pdef: Any | None
    objective: Any | None
    keep: list[Any] = field(default_factory=list)


def make_map_problem(
    cost: np.ndarray,
    traversable: np.ndarray,
    resolution: float,
    origin: tuple[float, float],
    start: tuple[float, float] | None,
    goal: tuple[float, float] | None,
    *,
    map_validity: bool = True,
) -> MapProblem:
    """Build the OMPL space, validity, motion validator and objective for a cost map.

    Parameters
    ----------
    cost, traversable, resolution, origin
        The map's arrays and geometry (``cost`` is inf on blocked cells).
    start, goal : (float, float) or None
        World coordinates; both None builds a space without a problem definition.
    map_validity : bool
        False installs OMPL's C++ all-valid checker instead of the map's (a purely
        geometric roadmap, weighted by the caller; no Python callbacks at all).
    """
    ob, _, _ = ompl_modules()
    h, w = cost.shape
    r = float(resolution)
    ox, oy = float(origin[0]), float(origin[1])
    cost = np.ascontiguousarray(cost, dtype=np.float64)
    trav = np.ascontiguousarray(traversable, dtype=np.bool_)
    eps = _BORDER_EPS
    c_min = float(cost.min())

    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, ox)
    bounds.setHigh(0, ox + w * r)
    bounds.setLow(1, oy)
    bounds.setHigh(1, oy + h * r)
    space.setBounds(bounds)
    si = ob.SpaceInformation(space)
    keep: list[Any] = [bounds]

    if not map_validity:
        checker = ob.AllValidStateValidityChecker(si)
        si.setStateValidityChecker(checker)
        keep.append(checker)
        si.setup()
        return MapProblem(space, si, None, None, keep)

    def is_valid(s: Any) -> bool:
        # Cell lookup; the sampler's upper bound x = ox + w*r is outside the half-open map.
        j = math.floor((s[0] - ox) / r)
        i = math.floor((s[1] - oy) / r)
        return 0 <= i < h and 0 <= j < w and bool(trav[i, j])

    # checkMotion and motionCost below spell out the same segment_cost call on purpose:
    # they run once per motion inside OMPL's loop, and a shared Python helper measured
    # 50-70 ms slower per 3000-iteration RRT* plan (one more Python frame per motion).
    class MapMotionValidator(ob.MotionValidator):
        """A motion is valid iff its line integral is finite: one compiled call."""

        def checkMotion(self, s1: Any, s2: Any) -> bool:  # noqa: N802 (OMPL's name)
            return (
                segment_cost(
                    cost,
                    (s1[0] - ox) / r,
                    (s1[1] - oy) / r,
                    (s2[0] - ox) / r,
                    (s2[1] - oy) / r,
                    eps,
                )
                < math.inf
            )

    gx, gy = goal if goal is not None else (ox, oy)

    class LineIntegralObjective(ob.OptimizationObjective):
        """Q_F: the exact integral of the piecewise-constant cost along each motion."""

        def stateCost(self, s: Any) -> Any:  # noqa: N802
            j = min(max(math.floor((s[0] - ox) / r), 0), w - 1)
            i = min(max(math.floor((s[1] - oy) / r), 0), h - 1)
            return ob.Cost(float(cost[i, j]))

        def motionCost(self, s1: Any, s2: Any) -> Any:  # noqa: N802
            return ob.Cost(
                r
                * segment_cost(
                    cost,
                    (s1[0] - ox) / r,
                    (s1[1] - oy) / r,
                    (s2[0] - ox) / r,
                    (s2[1] - oy) / r,
                    eps,
                )
            )

        def isSymmetric(self) -> bool:  # noqa: N802
            # The integral does not depend on direction; saying so lets RRT* reuse each
            # neighbour's motion cost when rewiring (it halves the Python callbacks).
            return True

        def motionCostHeuristic(self, s1: Any, s2: Any) -> Any:  # noqa: N802
            return ob.Cost(c_min * math.hypot(s1[0] - s2[0], s1[1] - s2[1]))

        def costToGo(self, s: Any, g: Any) -> Any:  # noqa: N802
            return ob.Cost(c_min * math.hypot(s[0] - gx, s[1] - gy))

    si.setStateValidityChecker(is_valid)
    mv = MapMotionValidator(si)
    si.setMotionValidator(mv)
    si.setup()
    keep += [is_valid, mv]
    pdef = None
    obj = LineIntegralObjective(si)
    if start is not None and goal is not None:
        pdef = ob.ProblemDefinition(si)
        s0 = space.allocState()
        s0[0], s0[1] = float(start[0]), float(start[1])
        s1 = space.allocState()
        s1[0], s1[1] = float(goal[0]), float(goal[1])
        # The default threshold (machine epsilon) means only the exact goal state ends a
        # path, so paths end exactly at the goal; RRT*'s goal bias samples it.
        pdef.setStartAndGoalStates(s0, s1)
        pdef.setOptimizationObjective(obj)
        keep += [s0, s1]
    keep.append(obj)
    return MapProblem(space, si, pdef, obj, keep)


# ======================================================================================
# Options
# ======================================================================================
def _check_number(name: str, v: Any, *, low: float, low_open: bool, none_ok: bool) -> None:
    if v is None:
        if none_ok:
            return
        raise PlanningError(f"{name} must be a number, got None")
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise PlanningError(f"{name} must be a finite number, got {v!r}")
    if v < low or (low_open and v == low):
        op = ">" if low_open else ">="
        raise PlanningError(f"{name} must be {op} {low:g}, got {v!r}")


def _check_int(name: str, v: Any, *, low: int, high: int | None = None, none_ok: bool) -> None:
    if v is None:
        if none_ok:
            return
        raise PlanningError(f"{name} must be an integer, got None")
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise PlanningError(f"{name} must be an integer, got {v!r}")
    if v < low or (high is not None and v > high):
        rng = f"in [{low}, {high}]" if high is not None else f">= {low}"
        raise PlanningError(f"{name} must be {rng}, got {v!r}")


def _check_bool(name: str, v: Any) -> None:
    if not isinstance(v, bool):
        raise PlanningError(f"{name} must be True or False, got {v!r}")


@dataclass(frozen=True)
class OMPLOptions:
    """Options shared by the OMPL followers.

    Attributes
    ----------
    time_limit : float or None
        Wall-clock budget of the OMPL stage, seconds (> 0). Default: 1.0 when
        ``iterations`` is not given either, otherwise no time limit.
    iterations : int or None
        Iteration budget (>= 1): planner iterations for RRT*, roadmap milestones for
        PRM*. With both budgets the planner stops at whichever comes first. Results are
        reproducible under a seed when this budget is what stops the planner.
    seed : int or None
        0 <= seed < 2**32 - 1. OMPL's generator is seeded with ``seed + 1`` in a fresh
        worker for every call. None draws a fresh seed per call (see ``info["seed"]``).
    simplify : bool
        Cost-aware shortcutting of the returned path (:func:`shortcut_path`); never
        increases the cost. Default True.
    guard : {"subprocess", "inline"}
        "subprocess" (default) runs the OMPL stage in a worker process that is killed at
        ``guard_timeout``; "inline" runs it in this process (no protection against hangs
        or crashes; seeding holds only once per process). For debugging and profiling.
    guard_timeout : float or None
        Seconds after which a running OMPL stage is killed and the plan returns
        NOT_FOUND with ``info["guard"] == "timeout"``. Default: ``2 * time_limit + 30``,
        or 600 without a time limit.
    """

    time_limit: float | None = None
    iterations: int | None = None
    seed: int | None = None
    simplify: bool = True
    guard: str = "subprocess"
    guard_timeout: float | None = None

    def __post_init__(self) -> None:
        _check_number("time_limit", self.time_limit, low=0.0, low_open=True, none_ok=True)
        _check_int("iterations", self.iterations, low=1, none_ok=True)
        _check_int("seed", self.seed, low=0, high=_MAX_SEED, none_ok=True)
        _check_bool("simplify", self.simplify)
        if self.guard not in GUARD_MODES:
            raise PlanningError(f"guard must be one of {GUARD_MODES}, got {self.guard!r}")
        _check_number("guard_timeout", self.guard_timeout, low=0.0, low_open=True, none_ok=True)
        if self.time_limit is None and self.iterations is None:
            object.__setattr__(self, "time_limit", 1.0)
        if self.iterations is not None:
            object.__setattr__(self, "iterations", int(self.iterations))
        if self.time_limit is not None:
            object.__setattr__(self, "time_limit", float(self.time_limit))

    @property
    def effective_guard_timeout(self) -> float:
        """The guard timeout in seconds, with the default filled in."""
        if self.guard_timeout is not None:
            return float(self.guard_timeout)
        if self.time_limit is not None:
            return 2.0 * self.time_limit + 30.0
        return 600.0

    def as_dict(self) -> dict[str, Any]:
        """The options as a plain dict (JSON-friendly)."""
        from dataclasses import asdict

        return asdict(self)


# ======================================================================================
# The guard
# ======================================================================================
@dataclass(frozen=True)
class GuardOutcome:
    """What a guarded call produced.

    Attributes
    ----------
    status : {"ok", "error", "timeout", "crash"}
        "ok": ``value`` holds the return value; "error": the callee raised (``detail``
        has the traceback); "timeout": killed at the guard timeout; "crash": the worker
        died (signal or exit code in ``detail``).
    value : Any
    detail : str
    log : str
        What OMPL printed (stdout/stderr of the worker), at most 4 kB.
    seconds : float
        Wall time of the call as seen by the caller, including the fork.
    """

    status: str
    value: Any = None
    detail: str = ""
    log: str = ""
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        """True if the callee returned normally."""
        return self.status == "ok"


def _resolve_target(target: str) -> Any:
    module, _, attr = target.partition(":")
    return getattr(importlib.import_module(module), attr)


def _zygote_main(fd: int, workdir: str) -> None:  # pragma: no cover - zygote process
    """Serve jobs: fork a worker per job, report its pid and its exit status.

    Only the zygote writes to the socket (workers write their results to files), so
    messages never interleave and a worker killed mid-write cannot corrupt the stream.
    The zygote exits when the parent's end of the socket closes (also when the parent is
    killed), removing the parent's scratch directory.
    """
    conn = Connection(fd)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # Pre-load what every worker needs so that a fork starts warm.
    ompl_modules()
    _warm_kernels()
    for name in ("planners.ompl_rrtstar", "planners.ompl_prmstar"):
        with contextlib.suppress(Exception):
            importlib.import_module(name)
    conn.send(("ready", os.getpid()))
    while True:
        try:
            target, args, result_path, timeout = conn.recv()
        except (EOFError, OSError):
            shutil.rmtree(workdir, ignore_errors=True)
            os._exit(0)
        pid = os.fork()
        if pid == 0:
            _worker(fd, target, args, result_path, timeout)
        try:
            conn.send(("forked", pid))
        except OSError:
            os.kill(pid, signal.SIGKILL)
            os._exit(0)
        _, status = os.waitpid(pid, 0)
        try:
            conn.send(("exit", pid, status))
        except OSError:
            os._exit(0)


def _worker(
    fd: int, target: str, args: tuple[Any, ...], result_path: str, timeout: float
) -> None:  # pragma: no cover - runs in a forked worker
    code = 0
    try:
        os.close(fd)
        signal.signal(signal.SIGALRM, signal.SIG_DFL)  # default action: terminate
        signal.setitimer(signal.ITIMER_REAL, max(timeout, 1e-3))
        log_fd = os.open(result_path + ".log", os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
        os.dup2(log_fd, 1)
        os.dup2(log_fd, 2)
        try:
            value: tuple[str, Any] = ("ok", _resolve_target(target)(*args))
        except BaseException:  # noqa: BLE001 - everything goes back to the parent
            value = ("error", traceback.format_exc())
        tmp = result_path + ".tmp"
        with open(tmp, "wb") as f:
            try:
                pickle.dump(value, f, protocol=pickle.HIGHEST_PROTOCOL)
            except Exception:  # noqa: BLE001 - e.g. an unpicklable return value
                f.seek(0)
                f.truncate()
                pickle.dump(("error", traceback.format_exc()), f)
        os.replace(tmp, result_path)
    except BaseException:  # noqa: BLE001
        code = 70
    finally:
        os._exit(code)


def _recv_within(conn: Connection, seconds: float) -> Any:
    """Receive one message, or raise TimeoutError after ``seconds``."""
    if not conn.poll(seconds):
        raise TimeoutError
    return conn.recv()


class _Zygote:
    """The parent's handle on one zygote process (see :func:`_zygote_main`)."""

    def __init__(self) -> None:
        self.owner = os.getpid()
        self.dir = tempfile.mkdtemp(
            prefix="scoutplan-ompl-", dir="/dev/shm" if os.path.isdir("/dev/shm") else None
        )
        ours, theirs = socket.socketpair()
        env = dict(os.environ)
        paths = [p if p else os.getcwd() for p in sys.path]
        env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
        code = f"import planners.ompl_base as b; b._zygote_main({theirs.fileno()}, {self.dir!r})"
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-c", code],
                pass_fds=(theirs.fileno(),),
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                env=env,
                start_new_session=True,  # terminal Ctrl-C goes to the parent only
            )
        finally:
            theirs.close()
        self.conn = Connection(ours.detach())
        self.jobs = 0
        try:
            msg = _recv_within(self.conn, _ZYGOTE_START_TIMEOUT)
        except (TimeoutError, EOFError, OSError) as e:
            self.close()
            raise OMPLWorkerError(f"the OMPL worker process did not start ({e!r})") from None
        if msg[0] != "ready":
            self.close()
            raise OMPLWorkerError(f"the OMPL worker process sent {msg!r} instead of ready")

    def alive(self) -> bool:
        return self.owner == os.getpid() and self.proc.poll() is None

    def close(self) -> None:
        if self.owner == os.getpid():
            with contextlib.suppress(Exception):
                self.conn.close()
            with contextlib.suppress(Exception):
                self.proc.kill()
                self.proc.wait(5)
        shutil.rmtree(self.dir, ignore_errors=True)

    def _abandon(self, pid: int) -> None:
        """Kill a worker whose answer will not come, and drop this zygote with it."""
        with contextlib.suppress(OSError):
            os.kill(pid, signal.SIGKILL)
        self.close()
        _drop_zygote(self)

    def run(self, target: str, args: tuple[Any, ...], timeout: float) -> GuardOutcome:
        t0 = time.perf_counter()
        self.jobs += 1
        result_path = os.path.join(self.dir, f"job{self.jobs}")
        try:
            self.conn.send((target, args, result_path, timeout))
            msg = _recv_within(self.conn, _FORK_TIMEOUT)
        except (TimeoutError, EOFError, OSError) as e:
            raise _ZygoteBroken(repr(e)) from None
        if msg[0] != "forked":
            raise _ZygoteBroken(f"unexpected message {msg!r}")
        pid = msg[1]
        try:
            msg = _recv_within(self.conn, timeout + _GUARD_GRACE)
        except TimeoutError:
            # The worker outlived its own SIGALRM deadline: kill it ourselves and drop the
            # zygote (its stream may be in any state).
            self._abandon(pid)
            return GuardOutcome(
                "timeout",
                detail=f"killed after {timeout + _GUARD_GRACE:.3g} s",
                log=_read_log(result_path),
                seconds=time.perf_counter() - t0,
            )
        except (EOFError, OSError) as e:
            self._abandon(pid)
            return GuardOutcome(
                "crash",
                detail=f"the OMPL worker process died ({e!r})",
                seconds=time.perf_counter() - t0,
            )
        except BaseException:
            # KeyboardInterrupt and friends: do not leave the worker running.
            self._abandon(pid)
            raise
        status = msg[2]
        log = _read_log(result_path)
        seconds = time.perf_counter() - t0
        if os.WIFSIGNALED(status):
            sig = os.WTERMSIG(status)
            _cleanup(result_path)
            if sig == signal.SIGALRM:
                return GuardOutcome(
                    "timeout",
                    detail=f"stopped at the guard timeout of {timeout:.3g} s",
                    log=log,
                    seconds=seconds,
                )
            return GuardOutcome(
                "crash",
                detail=f"the OMPL worker was killed by {signal.Signals(sig).name}",
                log=log,
                seconds=seconds,
            )
        code = os.WEXITSTATUS(status)
        try:
            with open(result_path, "rb") as f:
                kind, value = pickle.load(f)
        except (OSError, EOFError, pickle.UnpicklingError) as e:
            return GuardOutcome(
                "crash",
                detail=f"the OMPL worker exited with code {code} and no result "
                f"({e.__class__.__name__})",
                log=log,
                seconds=seconds,
            )
        finally:
            _cleanup(result_path)
        if kind == "error":
            return GuardOutcome("error", detail=value, log=log, seconds=seconds)
        return GuardOutcome("ok", value=value, log=log, seconds=seconds)


class _ZygoteBroken(Exception):
    pass


def _read_log(result_path: str) -> str:
    try:
        with open(result_path + ".log", "rb") as f:
            text = f.read(4096).decode("utf-8", "replace")
    except OSError:
        return ""
    return text.strip()


def _cleanup(result_path: str) -> None:
    for suffix in ("", ".tmp", ".log"):
        with contextlib.suppress(OSError):
            os.unlink(result_path + suffix)


_zygote: _Zygote | None = None
_zygote_lock = threading.Lock()


def _drop_zygote(z: _Zygote) -> None:
    global _zygote
    if _zygote is z:
        _zygote = None


def _get_zygote() -> _Zygote:
    global _zygote
    if _zygote is not None and not _zygote.alive():
        if _zygote.owner == os.getpid():
            _zygote.close()
        else:
            # Inherited through fork(): drop our copy of the parent's socket (closing a
            # copy does not disturb the parent) and start a zygote of our own.
            with contextlib.suppress(Exception):
                _zygote.conn.close()
        _zygote = None
    if _zygote is None:
        _zygote = _Zygote()
    return _zygote


@atexit.register
def _shutdown_zygote() -> None:
    global _zygote
    if _zygote is not None and _zygote.owner == os.getpid():
        _zygote.close()
    _zygote = None


def run_guarded(
    target: str, args: tuple[Any, ...], timeout: float, mode: str = "subprocess"
) -> GuardOutcome:
    """Run ``target(*args)`` so that a hang or crash cannot stall or kill the caller.

    Parameters
    ----------
    target : str
        ``"module:function"``, importable in a fresh interpreter.
    args : tuple
        Picklable arguments (sent to the worker once; not copied again by the fork).
    timeout : float
        Seconds. The worker is terminated by ``SIGALRM`` at this deadline; the caller
        returns at most a few seconds later whatever the worker does.
    mode : {"subprocess", "inline"}
        "inline" calls the function in this process (no protection).

    Returns
    -------
    GuardOutcome
        The return value, or why there is none. Calls are serialised (one worker at a
        time per process).

    Examples
    --------
    >>> run_guarded("time:sleep", (60,), timeout=0.5).status  # doctest: +SKIP
    'timeout'
    """
    if mode == "inline":
        t0 = time.perf_counter()
        try:
            value = _resolve_target(target)(*args)
        except Exception:  # noqa: BLE001
            return GuardOutcome(
                "error", detail=traceback.format_exc(), seconds=time.perf_counter() - t0
            )
        return GuardOutcome("ok", value=value, seconds=time.perf_counter() - t0)
    if mode != "subprocess":
        raise PlanningError(f"guard must be one of {GUARD_MODES}, got {mode!r}")
    with _zygote_lock:
        for attempt in (0, 1):
            z = _get_zygote()
            try:
                return z.run(target, args, timeout)
            except _ZygoteBroken as e:
                # The zygote itself failed before forking (it should not): start a fresh
                # one and try once more.
                z.close()
                _drop_zygote(z)
                if attempt:
                    return GuardOutcome("crash", detail=f"OMPL worker unavailable: {e}")
            except BaseException:
                # Interrupted mid-protocol (e.g. KeyboardInterrupt): the stream may hold
                # unread messages, so this zygote cannot be trusted with the next job.
                z.close()
                _drop_zygote(z)
                raise
    raise AssertionError("unreachable")  # pragma: no cover


_inline_seeded: list[int] = []


def inline_seed(seed: int) -> None:
    """Seed OMPL in this process (inline mode), once: OMPL ignores (and complains about)
    any later ``setSeed``, so later calls keep the first seed's stream."""
    _, _, ou = ompl_modules()
    if not _inline_seeded:
        ou.RNG.setSeed(ompl_seed(seed))
        _inline_seeded.append(seed)


# ======================================================================================
# The follower base class
# ======================================================================================
class OMPLFollower(FollowerPlanner):
    """Common glue of the OMPL followers: seeds, the guarded OMPL stage, simplification.

    Subclasses set :attr:`options`, implement :meth:`_plan`, and call :meth:`_guarded`
    for the OMPL stage.
    """

    options: OMPLOptions
    options_class: ClassVar[type[OMPLOptions]] = OMPLOptions

    def _call_seed(self) -> int:
        """This call's seed: the option, or a fresh one (reported in ``info``)."""
        if self.options.seed is not None:
            return self.options.seed
        return secrets.randbelow(_MAX_SEED + 1)

    def _guarded(self, target: str, payload: Mapping[str, Any]) -> GuardOutcome:
        o = self.options
        if o.guard == "inline":
            inline_seed(int(payload["seed"]))
        return run_guarded(target, (dict(payload),), o.effective_guard_timeout, o.guard)

    @staticmethod
    def _failure(outcome: GuardOutcome) -> tuple[None, dict[str, Any]]:
        """NOT_FOUND info for a timeout or crash; raise for a Python error."""
        if outcome.status == "error":
            raise OMPLWorkerError(f"the OMPL stage raised:\n{outcome.detail}")
        info: dict[str, Any] = {
            "reason": f"OMPL stage {outcome.status}: {outcome.detail}",
            "guard": outcome.status,
        }
        if outcome.log:
            info["ompl_log"] = outcome.log
        return None, info

    def _finish_path(self, grid: GridMap, path: np.ndarray) -> np.ndarray:
        return shortcut_path(grid, path) if self.options.simplify else path

    def __repr__(self) -> str:
        from dataclasses import fields

        defaults = self.options_class()
        args = ", ".join(
            f"{f.name}={getattr(self.options, f.name)!r}"
            for f in fields(self.options)
            if getattr(self.options, f.name) != getattr(defaults, f.name)
        )
        return f"{type(self).__name__}({args})"
