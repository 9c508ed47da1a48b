"""One scouting episode: the paper's Alg. 1 loop and its result."""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["EpisodeResult", "EpisodeStatus", "scout"]


class EpisodeStatus(enum.Enum):
    """How an episode terminated."""

    OPTIMAL = "optimal"
    """The c_min optimistic path lies in explored space: it is the optimum (Cor. 1)."""
    INFEASIBLE = "infeasible"
    """No optimistic path exists: no path can exist (Prop. 2)."""
    BUDGET_EXHAUSTED = "budget_exhausted"
    """The scout's time budget ran out first."""


@dataclass
class EpisodeResult:
    """Everything an episode produced; ``to_dict`` gives the JSON of the CLI's ``run``.

    Times are simulated scout seconds (flight time); ``None`` if never reached.

    Attributes
    ----------
    scene, method, follower : str
        Scene spec, gain method name, follower name (or instance id).
    seed : int
    status : EpisodeStatus
    tau_first : float or None
        First time a feasible path existed.
    tau_opt : float or None
        First time the feasible path's cost equalled ``optimal_cost`` (within the
        follower's tolerance).
    tau_term : float or None
        Termination time (set for OPTIMAL and INFEASIBLE).
    coverage : float
        Explored fraction of the scene's cells at termination, in [0, 1].
    follower_cost : float
        Cost of the final feasible path (inf if none).
    optimal_cost : float
        The same follower on the fully known map (inf if the goal is unreachable).
    follower_path, optimistic_path : ndarray (N, 2)
        Final feasible path and last optimistic path, world (x, y).
    scout_path : ndarray (K, 3)
        The scout's flown trajectory as (t, x, y) samples.
    frames : ndarray (F, 3)
        (t, x, y) of every camera frame.
    history : list of dict
        One entry per update: t, coverage, ub, lb, mode ("c_max" or "c_min").
    sim_time_s, wall_time_s : float
    timings : dict
        Wall seconds per part (follower planning, gains, tree growth, sensing).
    config : dict
        The resolved scout configuration.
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

    def to_dict(self, *, arrays: bool = True) -> dict[str, Any]:
        """A JSON-ready dict (inf costs become ``None``... see ``_json_float``)."""
        d: dict[str, Any] = {
            "scene": self.scene,
            "method": self.method,
            "follower": self.follower,
            "seed": self.seed,
            "status": self.status.name,
            "tau_first": self.tau_first,
            "tau_opt": self.tau_opt,
            "tau_term": self.tau_term,
            "coverage": self.coverage,
            "follower_cost": _json_float(self.follower_cost),
            "optimal_cost": _json_float(self.optimal_cost),
            "sim_time_s": self.sim_time_s,
            "wall_time_s": self.wall_time_s,
            "timings": dict(self.timings),
            "config": dict(self.config),
            "history": list(self.history),
        }
        if arrays:
            d["follower_path"] = np.asarray(self.follower_path).tolist()
            d["optimistic_path"] = np.asarray(self.optimistic_path).tolist()
            d["scout_path"] = np.asarray(self.scout_path).tolist()
            d["frames"] = np.asarray(self.frames).tolist()
        return d


def _json_float(x: float) -> float | str:
    """JSON has no inf: write ``"inf"`` so the value survives a round trip."""
    return "inf" if math.isinf(x) else float(x)


def scout(scene: Any, method: str = "path_aware", follower: Any = "grid_astar", seed: int = 0,
          **options: Any) -> EpisodeResult:
    """Run one scouting episode (being implemented; see issue 4)."""
    raise NotImplementedError("scout() is being implemented")
