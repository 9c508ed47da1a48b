"""``paper:NAME``: the authors' label maps (``NAME.png`` + ``cfg/NAME.yaml``)."""

from __future__ import annotations

import os
from pathlib import Path

from .._text import did_you_mean
from ..errors import SceneError
from ..mapio import load_authors_map
from .endpoints import check_endpoints
from .spec import Scene, _Option, _path, _positive, _text, scene_kind

__all__ = ["MAPS_ENV", "list_paper_maps"]


MAPS_ENV = "SCOUTPLAN_MAPS"
"""Environment variable naming the folder of the authors' maps (``paper:`` scenes)."""


def list_paper_maps(maps_dir: str | os.PathLike[str] | None = None) -> list[str]:
    """Names ``NAME`` with both ``NAME.png`` and ``cfg/NAME.yaml`` in the maps folder.

    ``maps_dir`` defaults to the ``SCOUTPLAN_MAPS`` variable; an absent folder gives [].
    """
    d = maps_dir if maps_dir is not None else os.environ.get(MAPS_ENV)
    if not d or not Path(d).is_dir():
        return []
    root = Path(d)
    return sorted(p.stem for p in root.glob("*.png") if (root / "cfg" / f"{p.stem}.yaml").is_file())


@scene_kind("paper", "paper:NAME", "the authors' label map NAME (maps folder: --maps-dir or "
       f"${MAPS_ENV})", "name",
       {"name": _Option(_text, None, "map name, e.g. map_112"),
        "resolution": _Option(_positive, 0.5, "cell side in metres (paper: 0.5)"),
        "_maps_dir": _Option(_path, None, "folder of NAME.png and cfg/NAME.yaml")})
def _paper(spec: str, name: str, resolution: float, _maps_dir: Path | None) -> Scene:
    if _maps_dir is None:
        env = os.environ.get(MAPS_ENV)
        if not env:
            raise SceneError(
                f"{spec}: no maps folder given: pass --maps-dir DIR (maps_dir=...) or set "
                f"{MAPS_ENV} to a folder holding {name}.png and cfg/{name}.yaml"
            )
        _maps_dir = Path(env)
    root = Path(_maps_dir)
    if not root.is_dir():
        raise SceneError(f"{spec}: maps folder {root} does not exist")
    png, cfg = root / f"{name}.png", root / "cfg" / f"{name}.yaml"
    if not png.is_file() or not cfg.is_file():
        available = list_paper_maps(root)
        missing = png if not png.is_file() else cfg
        raise SceneError(
            f"{spec}: {missing.name} not found in {missing.parent}"
            f"{did_you_mean(name, available)} "
            f"(available: {', '.join(available) or 'none'})"
        )
    amap = load_authors_map(png, resolution=resolution)
    start = tuple(float(v) for v in amap.start)
    goal = tuple(float(v) for v in amap.goal)
    # The authors' YAML fields (their reference costs, at 0.0625 m/cell) stay apart.
    meta = {"kind": "paper", "map": name, "png": str(png), "cfg": str(cfg),
            "resolution": resolution, "authors": dict(getattr(amap, "meta", {}) or {})}
    check_endpoints(amap.grid, start, goal)  # type: ignore[arg-type]
    return Scene(spec, amap.grid, start, goal, meta)  # type: ignore[arg-type]
