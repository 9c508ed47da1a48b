"""scoutplan: cooperative scout-follower planning in unknown terrain.

The whole public API is re-exported here; see ``__all__``.
"""

from .errors import MapError, PlanningError, SceneError, ScoutplanError, UnknownNameError
from .followers import (
    Capabilities,
    FollowerPlanner,
    PlanResult,
    PlanStatus,
    list_followers,
    make_follower,
    register_follower,
)
from .maps import GridMap, path_cost

__version__ = "0.1.0"

__all__ = [
    "Capabilities",
    "FollowerPlanner",
    "GridMap",
    "MapError",
    "PlanResult",
    "PlanStatus",
    "PlanningError",
    "SceneError",
    "ScoutplanError",
    "UnknownNameError",
    "list_followers",
    "make_follower",
    "path_cost",
    "register_follower",
]
