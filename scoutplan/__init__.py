"""scoutplan: cooperative scout-follower planning in unknown terrain.

The whole public API is re-exported here; see ``__all__``.
"""

from scoutplan.core.episode import (
    EpisodeResult,
    EpisodeStatus,
    ScoutConfig,
    ScoutEpisode,
    make_config,
    scout,
    start_episode,
)
from scoutplan.errors import (
    ConfigError,
    CostBoundError,
    FollowerOutputError,
    MapError,
    OutputError,
    PlanningError,
    ResultFileError,
    SceneError,
    ScoutplanError,
    UnknownNameError,
)
from scoutplan.followers import (
    Capabilities,
    FollowerPlanner,
    PlanResult,
    PlanStatus,
    list_followers,
    make_follower,
    register_follower,
)
from scoutplan.maps.grid import GridMap, path_cells, path_cost
from scoutplan.maps.io import AuthorsMap, load_authors_map, load_map, read_ros_occupancy, save_npz
from scoutplan.runs.results_io import load_runs
from scoutplan.runs.sweep import run_sweep
from scoutplan.scenes import Scene, list_scene_kinds, load_scene, make_scene
from scoutplan.scout.limit import proof_lower_bound
from scoutplan.scout.policy import (
    PolicyError,
    ScoutPolicy,
    ScoutState,
    list_methods,
    make_policy,
    register_method,
)

__version__ = "0.1.0"

__all__ = [
    "AuthorsMap",
    "Capabilities",
    "ConfigError",
    "CostBoundError",
    "FollowerOutputError",
    "EpisodeResult",
    "EpisodeStatus",
    "FollowerPlanner",
    "GridMap",
    "MapError",
    "OutputError",
    "PlanResult",
    "PlanStatus",
    "PlanningError",
    "PolicyError",
    "ResultFileError",
    "SceneError",
    "ScoutplanError",
    "UnknownNameError",
    "Scene",
    "ScoutConfig",
    "ScoutEpisode",
    "ScoutPolicy",
    "ScoutState",
    "list_followers",
    "list_methods",
    "list_scene_kinds",
    "load_authors_map",
    "load_map",
    "load_runs",
    "load_scene",
    "make_config",
    "make_follower",
    "make_policy",
    "make_scene",
    "path_cells",
    "path_cost",
    "proof_lower_bound",
    "read_ros_occupancy",
    "register_follower",
    "run_sweep",
    "register_method",
    "save_npz",
    "scout",
    "start_episode",
]
