"""The base class of the OMPL followers (``ompl_rrtstar``, ``ompl_prmstar``).

:class:`OMPLFollower` is the glue both planners share: the per-call seed, the guarded
OMPL stage and path simplification. The machinery it uses has a module each:

* :mod:`~scoutplan.planners.ompl_kernels`: the cost kernels (numba) built on
  :func:`scoutplan.maps.segment_cost`, the exact line integral of the cost along a
  straight segment, and cost-aware path shortcutting;
* :mod:`~scoutplan.planners.ompl_problem`: the OMPL state space, validity checker,
  motion validator and line-integral objective for a map (built inside the worker);
* :mod:`~scoutplan.planners.ompl_options`: :class:`OMPLOptions` and its checks;
* :mod:`~scoutplan.planners.ompl_guard`: the process guard (:func:`run_guarded`).

Their public names are re-exported here.

Reproducibility
---------------
The ``k``-th OMPL stage of an instance uses the seed ``call_seed(seed, k)``
(:mod:`~scoutplan.planners.seeds`; ``seed`` itself for the first), so that the re-plans
of an episode draw other samples, and runs in a fresh process seeded with that ``+ 1``
(OMPL rejects seed 0). Hence, with ``guard="subprocess"`` (the default):

* the same options and the same seed give the same sequence of OMPL results in any
  process, as long as the *iteration* budget is what stops the planner (the default:
  a ``time_limit`` is opt-in, and one that binds first makes the result depend on
  machine speed); a fresh instance's first call replays a plan by its ``info["seed"]``;
* ``seed=None`` draws a fresh seed per call and reports it in ``info["seed"]``, so any
  result can be replayed.

With ``guard="inline"`` (no process, for debugging and profiling) OMPL's generator is
seeded once per process, at the first OMPL call; a sequence of calls is then reproducible
only as a whole, from a fresh process.

Clocks
------
The only clock reads that can change an answer are the opt-in ``time_limit`` and the
guard timeout (:mod:`~scoutplan.planners.ompl_guard`), which kills a call that runs
longer than ``guard_timeout`` (default 600 s without a time limit: an iteration-budgeted
call takes seconds, so only a hang reaches it). Everything else that reads a clock
(``solve_time``, ``trace``, ``worker_time`` in ``info``) only reports. So
:attr:`OMPLFollower.reproducible` is False while a ``time_limit`` is set, and from the
first call the guard cut short (``info["guard"] == "timeout"``) on.
"""

from __future__ import annotations

import secrets
from collections.abc import Mapping
from dataclasses import fields
from typing import Any, ClassVar

import numpy as np

from scoutplan.followers import FollowerPlanner
from scoutplan.maps import GridMap

from .ompl_guard import GUARD_MODES, GuardOutcome, OMPLWorkerError, run_guarded
from .ompl_kernels import edge_costs, point_costs, segment_cost, shortcut_path
from .ompl_options import MAX_SEED, OMPLOptions, ompl_seed
from .ompl_problem import MapProblem, inline_seed, make_map_problem, ompl_modules
from .seeds import call_seed

__all__ = [
    "GUARD_MODES",
    "GuardOutcome",
    "MapProblem",
    "OMPLFollower",
    "OMPLOptions",
    "OMPLWorkerError",
    "edge_costs",
    "make_map_problem",
    "ompl_modules",
    "ompl_seed",
    "point_costs",
    "run_guarded",
    "segment_cost",
    "shortcut_path",
]


class OMPLFollower(FollowerPlanner):
    """Common glue of the OMPL followers: seeds, the guarded OMPL stage, simplification.

    Subclasses set :attr:`options`, implement :meth:`_plan`, and call :meth:`_guarded`
    for the OMPL stage.
    """

    options: OMPLOptions
    options_class: ClassVar[type[OMPLOptions]] = OMPLOptions

    _calls: int = 0
    # Set when the guard timeout cut a call short: from then on the answers depend on
    # how fast the machine was (see reproducible).
    _timed_out: bool = False

    @property
    def reproducible(self) -> bool:
        """False while a wall-clock ``time_limit`` is set, or once the guard timeout has
        cut a call of this instance short; True otherwise (iteration budgets only: one
        seed gives one sequence of answers on any machine under any load)."""
        return self.options.time_limit is None and not self._timed_out

    def _call_seed(self) -> int:
        """This call's seed (reported in ``info``): ``call_seed(seed, k)`` for the
        ``k``-th OMPL stage of this instance (call 0 uses ``seed`` itself), so re-plans
        draw other samples and one seed still gives one sequence of plans anywhere; a
        fresh random seed when the option is None."""
        k = self._calls
        self._calls = k + 1
        if self.options.seed is not None:
            return call_seed(self.options.seed, k)
        return secrets.randbelow(MAX_SEED + 1)

    def _guarded(self, target: str, payload: Mapping[str, Any]) -> GuardOutcome:
        o = self.options
        if o.guard == "inline":
            inline_seed(int(payload["seed"]))
        return run_guarded(target, (dict(payload),), o.effective_guard_timeout, o.guard)

    def _failure(self, outcome: GuardOutcome) -> tuple[None, dict[str, Any]]:
        """NOT_FOUND info for a timeout or crash; raise for a Python error."""
        if outcome.status == "error":
            raise OMPLWorkerError(f"the OMPL stage raised:\n{outcome.detail}")
        if outcome.status == "timeout":
            self._timed_out = True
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
        defaults = self.options_class()
        args = ", ".join(
            f"{f.name}={getattr(self.options, f.name)!r}"
            for f in fields(self.options)
            if getattr(self.options, f.name) != getattr(defaults, f.name)
        )
        return f"{type(self).__name__}({args})"
