"""Options common to the OMPL followers (:class:`OMPLOptions`) and their checks."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from scoutplan.errors import PlanningError

from .ompl_guard import GUARD_MODES

__all__ = ["MAX_SEED", "OMPLOptions", "check_bool", "check_int", "check_number", "ompl_seed"]

MAX_SEED = 2**32 - 2  # OMPL seeds are uint_fast32_t and must be non-zero: seed + 1.


def ompl_seed(seed: int) -> int:
    """The OMPL generator seed used for ``seed``: ``seed + 1`` (OMPL rejects 0)."""
    return int(seed) + 1


def check_number(name: str, v: Any, *, low: float, low_open: bool, none_ok: bool) -> None:
    if v is None:
        if none_ok:
            return
        raise PlanningError(f"{name} must be a number, got None")
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise PlanningError(f"{name} must be a finite number, got {v!r}")
    if v < low or (low_open and v == low):
        op = ">" if low_open else ">="
        raise PlanningError(f"{name} must be {op} {low:g}, got {v!r}")


def check_int(name: str, v: Any, *, low: int, high: int | None = None, none_ok: bool) -> None:
    if v is None:
        if none_ok:
            return
        raise PlanningError(f"{name} must be an integer, got None")
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)):
        raise PlanningError(f"{name} must be an integer, got {v!r}")
    if v < low or (high is not None and v > high):
        rng = f"in [{low}, {high}]" if high is not None else f">= {low}"
        raise PlanningError(f"{name} must be {rng}, got {v!r}")


def check_bool(name: str, v: Any) -> None:
    if not isinstance(v, bool):
        raise PlanningError(f"{name} must be True or False, got {v!r}")


@dataclass(frozen=True)
class OMPLOptions:
    """Options shared by the OMPL followers.

    Attributes
    ----------
    time_limit : float or None
        Opt-in wall-clock budget of the OMPL stage, seconds (> 0). Default None: no
        clock. A time limit makes the answers depend on the machine's speed and load
        (the follower's ``reproducible`` is then False).
    iterations : int or None
        Iteration budget (>= 1): planner iterations for RRT*, roadmap milestones for
        PRM*. With both budgets the planner stops at whichever comes first. Default:
        the planner's :attr:`default_iterations` when neither budget is given, so that
        the defaults are reproducible (one seed, one answer, on any machine).
    seed : int or None
        0 <= seed < 2**32 - 1. The ``k``-th OMPL stage of an instance uses
        ``scoutplan.planners.seeds.call_seed(seed, k)`` (``seed`` itself for the first),
        and OMPL's generator is seeded with that + 1 in a fresh worker. None draws a
        fresh seed per call (see ``info["seed"]``).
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
        or 600 without a time limit (far above any iteration-budgeted call, so it only
        catches hangs; a follower that was cut by it says so in ``reproducible``).
    """

    #: The iteration budget when neither ``iterations`` nor ``time_limit`` is given.
    default_iterations: ClassVar[int] = 4000

    time_limit: float | None = None
    iterations: int | None = None
    seed: int | None = None
    simplify: bool = True
    guard: str = "subprocess"
    guard_timeout: float | None = None

    def __post_init__(self) -> None:
        check_number("time_limit", self.time_limit, low=0.0, low_open=True, none_ok=True)
        check_int("iterations", self.iterations, low=1, none_ok=True)
        check_int("seed", self.seed, low=0, high=MAX_SEED, none_ok=True)
        check_bool("simplify", self.simplify)
        if self.guard not in GUARD_MODES:
            raise PlanningError(f"guard must be one of {GUARD_MODES}, got {self.guard!r}")
        check_number("guard_timeout", self.guard_timeout, low=0.0, low_open=True, none_ok=True)
        if self.time_limit is None and self.iterations is None:
            object.__setattr__(self, "iterations", int(self.default_iterations))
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

