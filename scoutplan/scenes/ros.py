"""``ros:PATH.yaml``: a ROS map_server map."""

from __future__ import annotations

from pathlib import Path

from scoutplan.errors import SceneError
from scoutplan.maps.grid import GridMap
from scoutplan.maps.io import load_map
from scoutplan.scenes.endpoints import endpoints
from scoutplan.scenes.spec import Scene, _Option, _path, _point, scene_kind

__all__: list[str] = []


@scene_kind("ros", "ros:PATH.yaml", "a ROS map_server map (start=x,y&goal=x,y in metres; default: "
       "free cells nearest opposite corners)", "path",
       {"path": _Option(_path, None, "the map_server YAML"),
        "start": _Option(_point, None, "x,y in metres"),
        "goal": _Option(_point, None, "x,y in metres")})
def _ros(spec: str, path: Path, start: tuple[float, float] | None,
         goal: tuple[float, float] | None) -> Scene:
    if not path.is_file():
        raise SceneError(f"{spec}: no such file {path}")
    loaded = load_map(path)
    grid = loaded if isinstance(loaded, GridMap) else loaded.grid
    start, goal = endpoints(grid, start, goal)
    return Scene(spec, grid, start, goal, {"kind": "ros", "path": str(path)})
