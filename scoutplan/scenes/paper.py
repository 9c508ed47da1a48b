"""``paper:NAME``: the authors' label maps (``NAME.png`` + ``cfg/NAME.yaml``)."""

from __future__ import annotations

import os
from pathlib import Path

from scoutplan._text import did_you_mean
from scoutplan.errors import SceneError
from scoutplan.maps.io import load_authors_map
from scoutplan.scenes.endpoints import check_endpoints
from scoutplan.scenes.spec import Scene, _Option, _path, _positive, _text, scene_kind

__all__ = ["MAPS_ENV", "find_paper_map", "list_paper_maps"]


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


def find_paper_map(name: str, maps_dir: str | os.PathLike[str] | None = None,
                   spec: str | None = None) -> Path:
    """The folder that holds map ``name`` (``NAME.png`` and ``cfg/NAME.yaml``).

    Looks in ``maps_dir`` (``--maps-dir``), then ``$SCOUTPLAN_MAPS``, then the data
    cache (:func:`scoutplan.maps.data.maps_cache_dir`, where ``scoutplan data fetch`` puts
    the maps; there the files must also match the shipped sha256 registry).

    Raises
    ------
    SceneError
        One line: a given folder that does not exist, a cached file that fails its
        hash, or a map found nowhere (naming the places looked in and, for a map of the
        registry, the command that fetches it).
    """
    from scoutplan.maps import data

    where = spec or f"paper:{name}"
    looked: list[str] = []
    seen: list[str] = []
    for label, d in (("--maps-dir", maps_dir), (f"${MAPS_ENV}", os.environ.get(MAPS_ENV))):
        if d is None or d == "":
            continue
        root = Path(os.path.expanduser(str(d)))
        if not root.is_dir():
            raise SceneError(f"{where}: maps folder {root} ({label}) does not exist")
        if (root / f"{name}.png").is_file() and (root / "cfg" / f"{name}.yaml").is_file():
            return root
        looked.append(f"{root} ({label})")
        seen.extend(list_paper_maps(root))
    cache = data.maps_cache_dir()
    needed = [f"{name}.png", f"cfg/{name}.yaml"]
    if all((cache / n).is_file() for n in needed):
        registry = data.registry()
        bad = [n for n in needed if n in registry and not data.verified(cache, n)]
        if bad:
            raise SceneError(f"{where}: {cache / bad[0]} in the data cache fails its sha256 "
                             f"check; run `scoutplan data fetch {name}` to download it again")
        return cache
    looked.append(f"{cache} (the data cache)")
    seen.extend(list_paper_maps(cache))
    known = sorted(set(seen) | set(data.map_names()))
    available = f" (available: {', '.join(sorted(set(seen))) or 'none'})"
    if name in data.map_names():
        how = (f"; run `scoutplan data fetch {name}` to download it, or give its folder "
               f"with --maps-dir or ${MAPS_ENV}")
    else:
        how = f"; it is not one of the authors' maps{did_you_mean(name, known)}"
    raise SceneError(f"{where}: map {name} not found in {', '.join(looked)}{available}{how}")


@scene_kind("paper", "paper:NAME", "the authors' label map NAME (looked for in --maps-dir, "
       f"${MAPS_ENV}, then the data cache: `scoutplan data fetch`)", "name",
       {"name": _Option(_text, None, "map name, e.g. map_112"),
        "resolution": _Option(_positive, 0.5, "cell side in metres (paper: 0.5)"),
        "_maps_dir": _Option(_path, None, "folder of NAME.png and cfg/NAME.yaml")})
def _paper(spec: str, name: str, resolution: float, _maps_dir: Path | None) -> Scene:
    root = find_paper_map(name, _maps_dir, spec)
    png, cfg = root / f"{name}.png", root / "cfg" / f"{name}.yaml"
    amap = load_authors_map(png, resolution=resolution)
    start = tuple(float(v) for v in amap.start)
    goal = tuple(float(v) for v in amap.goal)
    # The authors' YAML fields (their reference costs, at 0.0625 m/cell) stay apart.
    meta = {"kind": "paper", "map": name, "png": str(png), "cfg": str(cfg),
            "resolution": resolution, "authors": dict(getattr(amap, "meta", {}) or {})}
    check_endpoints(amap.grid, start, goal)  # type: ignore[arg-type]
    return Scene(spec, amap.grid, start, goal, meta)  # type: ignore[arg-type]
