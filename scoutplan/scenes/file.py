"""``file:PATH.npz``: a scene saved as arrays (cost, traversable, resolution, start, goal)."""

from __future__ import annotations

import math
from pathlib import Path

from scoutplan._text import one_line
from scoutplan.errors import SceneError
from scoutplan.maps.grid import GridMap
from scoutplan.maps.io import read_npz
from scoutplan.scenes.endpoints import check_endpoints
from scoutplan.scenes.spec import Scene, _Option, _path, _point, scene_kind

__all__: list[str] = []


@scene_kind("file", "file:PATH.npz", "arrays cost, traversable, resolution, start, goal (world x,y)"
       ", optional origin", "path", {"path": _Option(_path, None, "the .npz file")})
def _file(spec: str, path: Path) -> Scene:
    if not path.is_file():
        raise SceneError(f"{spec}: no such file {path}")
    arrays = read_npz(path)  # MapError: _build names the spec
    missing = [k for k in ("cost", "resolution", "start", "goal") if k not in arrays]
    if missing:
        raise SceneError(f"{spec}: {path.name} lacks array(s) {', '.join(missing)} "
                         f"(has: {', '.join(sorted(arrays)) or 'none'})")
    try:
        res = float(arrays["resolution"].reshape(-1)[0]) if arrays["resolution"].size == 1 \
            else math.nan
        origin = tuple(arrays["origin"].reshape(-1).tolist()) if "origin" in arrays else (0, 0)
        start = _point(arrays["start"].reshape(-1).tolist())
        goal = _point(arrays["goal"].reshape(-1).tolist())
    except (TypeError, ValueError) as e:
        raise SceneError(f"{spec}: {one_line(e)} (resolution must be a scalar, start and "
                         "goal two numbers each)") from None
    grid = GridMap(arrays["cost"], arrays.get("traversable"), res, origin)
    check_endpoints(grid, start, goal)
    return Scene(spec, grid, start, goal, {"kind": "file", "path": str(path)})
