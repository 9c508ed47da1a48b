"""Scenes: a true map with the follower's start and goal, built from a spec string."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .maps import GridMap

__all__ = ["Scene"]


@dataclass(frozen=True)
class Scene:
    """The ground truth of one scouting problem.

    Attributes
    ----------
    name : str
        The spec it was built from, e.g. ``"paper:map_112"``.
    grid : GridMap
        The true map (cost and traversability the scout will discover).
    start, goal : (float, float)
        World ``(x, y)`` in metres of the follower's start (the scout starts there too)
        and goal.
    meta : dict
        Facts of the source (file paths, the authors' reference costs, generator options).
    """

    name: str
    grid: GridMap
    start: tuple[float, float]
    goal: tuple[float, float]
    meta: dict[str, Any] = field(default_factory=dict)
