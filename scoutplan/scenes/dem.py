"""``dem:PATH``: a slope cost from a height map (GeoTIFF, .npz, .npy or matplotlib's sample)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage

from scoutplan._text import one_line
from scoutplan.errors import SceneError, ScoutplanError
from scoutplan.maps.grid import GridMap
from scoutplan.maps.io import read_npz
from scoutplan.maps.limits import check_cells, max_cells, read_npy, scalar
from scoutplan.scenes.endpoints import endpoints
from scoutplan.scenes.spec import (
    C_MIN,
    Scene,
    _gradient,
    _Option,
    _path,
    _point,
    _positive,
    _text,
    scene_kind,
)

__all__: list[str] = []


_EARTH_M_PER_DEG = 111_320.0  # metres per degree of latitude (and of longitude at the equator)


def _read_heights(path_or_name: str, cell: float | None
                  ) -> tuple[np.ndarray, float, float, tuple[float, float], dict[str, Any]]:
    """Heights with rows along +y: ``(height, dx_m, dy_m, origin, meta)``."""
    if path_or_name == "jacksboro":
        import matplotlib.cbook as cbook

        sample = cbook.get_sample_data("jacksboro_fault_dem.npz", asfileobj=False)
        return _from_npz(read_npz(sample), "jacksboro", cell)
    path = _path(path_or_name)
    if not path.is_file():
        raise SceneError(f"no such file {path} (or use dem:jacksboro, matplotlib's sample DEM)")
    suffix = path.suffix.lower()
    if suffix in (".tif", ".tiff"):
        return _from_geotiff(path, cell)
    if suffix == ".npy":
        if cell is None:
            raise SceneError(f"{path.name}: a .npy height array needs cell=METRES")
        h = read_npy(path)  # checked before it is read, as the npz members
        return h.astype(np.float64), cell, cell, (0.0, 0.0), {"path": str(path)}
    if suffix == ".npz":
        return _from_npz(read_npz(path), str(path), cell)
    raise SceneError(f"{path.name}: unsupported height map type {suffix!r} "
                     "(use .tif, .npz or .npy)")


def _from_npz(arrays: dict[str, np.ndarray], source: str, cell: float | None
              ) -> tuple[np.ndarray, float, float, tuple[float, float], dict[str, Any]]:
    key = next((k for k in ("height", "elevation", "dem") if k in arrays), None)
    if key is None:
        raise SceneError(f"{source}: no 'height' or 'elevation' array "
                         f"(has: {', '.join(sorted(arrays))})")
    if arrays[key].dtype.kind not in "biuf":
        raise SceneError(f"{source}: {key!r} must hold numbers, got {arrays[key].dtype}")
    h = arrays[key].astype(np.float64)
    meta: dict[str, Any] = {"path": source}
    if cell is not None:
        return h, cell, cell, (0.0, 0.0), meta
    if "resolution" in arrays:
        r = _cell_side(scalar(arrays, "resolution", source), "resolution", source)
        return h, r, r, (0.0, 0.0), meta
    if {"dx", "dy", "ymin", "ymax"} <= set(arrays):
        # matplotlib's sample layout: geographic degrees, row 0 at 'ymin' (which is the
        # northern edge there: ymin > ymax). Cells become metres at the mean latitude.
        ymin, ymax = (scalar(arrays, k, source) for k in ("ymin", "ymax"))
        lat = 0.5 * (ymin + ymax)
        dy = abs(scalar(arrays, "dy", source)) * _EARTH_M_PER_DEG
        dx = abs(scalar(arrays, "dx", source)) * _EARTH_M_PER_DEG * math.cos(math.radians(lat))
        dx, dy = _cell_side(dx, "dx", source), _cell_side(dy, "dy", source)
        if ymin > ymax:
            h = h[::-1]
        meta["geographic"] = True
        return h, dx, dy, (0.0, 0.0), meta
    raise SceneError(f"{source}: no 'resolution' (metres per cell); pass cell=METRES")


def _cell_side(v: float, key: str, source: str) -> float:
    if not (math.isfinite(v) and v > 0):
        raise SceneError(f"{source}: {key!r} must be a cell side in metres > 0, got {v:g}")
    return v


def _from_geotiff(path: Path, cell: float | None
                  ) -> tuple[np.ndarray, float, float, tuple[float, float], dict[str, Any]]:
    # Pillow cannot decode 64-bit float TIFFs (the Mars-yard height map is one).
    try:
        import tifffile
    except ImportError:
        raise SceneError(f"{path.name}: reading GeoTIFF height maps needs the 'tifffile' "
                         "package (pip install tifffile), or convert it to .npz") from None
    try:
        with tifffile.TiffFile(path) as tif:
            if not tif.pages:
                raise SceneError(f"{path.name}: the TIFF holds no image")
            page = tif.pages[0]
            # What the header claims, checked before anything of that size is decoded.
            if len(page.shape) != 2:
                raise SceneError(f"{path.name}: expected one band of heights, got shape "
                                 f"{page.shape}")
            if np.dtype(page.dtype).kind not in "biuf":
                raise SceneError(f"{path.name}: heights must be numbers, got {page.dtype}")
            check_cells(page.shape, str(path))
            h = np.asarray(page.asarray(), dtype=np.float64)
            scale = page.tags.get("ModelPixelScaleTag")
            tie = page.tags.get("ModelTiepointTag")
            scale_v = tuple(scale.value) if scale is not None else None
            tie_v = tuple(tie.value) if tie is not None else None
    except ScoutplanError:
        raise
    except Exception as e:  # noqa: BLE001 - tifffile raises many kinds on damaged files
        raise SceneError(f"cannot read {path}: {one_line(e)}") from None
    if h.shape != tuple(page.shape):
        raise SceneError(f"{path.name}: decoded shape {h.shape} is not the header's "
                         f"{page.shape}")
    dx = dy = cell
    origin = (0.0, 0.0)
    try:
        if cell is None:
            if scale_v is None:
                raise SceneError(f"{path.name}: no ModelPixelScaleTag; pass cell=METRES")
            dx = _cell_side(float(scale_v[0]), "ModelPixelScaleTag", path.name)
            dy = _cell_side(float(scale_v[1]), "ModelPixelScaleTag", path.name)
        if tie_v is not None and len(tie_v) >= 6 and cell is None:
            # GeoTIFF rows run north to south: the tie point is the top-left corner.
            origin = (float(tie_v[3]), float(tie_v[4]) - h.shape[0] * dy)
    except (TypeError, ValueError, IndexError):
        raise SceneError(f"{path.name}: malformed GeoTIFF tags (ModelPixelScaleTag "
                         f"{scale_v!r}, ModelTiepointTag {tie_v!r})") from None
    assert dx is not None and dy is not None
    return h[::-1].copy(), dx, dy, origin, {"path": str(path)}


@scene_kind("dem", "dem:PATH", "height map (.tif, .npz with height+resolution, .npy with cell=, "
       "or jacksboro) to slope cost; slopes over max_slope blocked", "path",
       {"path": _Option(_text, None, "height map file, or 'jacksboro'"),
        "max_slope": _Option(_positive, 25.0, "steepest drivable slope, degrees"),
        "cost_ratio": _Option(_gradient, 8.0, "cost at max_slope / cost on flat ground"),
        "resolution": _Option(_positive, None, "resample to this cell side, m"),
        "scale": _Option(_positive, 1.0, "scale the terrain (x, y and z) by this factor"),
        "cell": _Option(_positive, None, "source cell side in metres (overrides the file)"),
        "start": _Option(_point, None, "x,y in metres"),
        "goal": _Option(_point, None, "x,y in metres")})
def _dem(spec: str, path: str, max_slope: float, cost_ratio: float, resolution: float | None,
         scale: float, cell: float | None, start: tuple[float, float] | None,
         goal: tuple[float, float] | None) -> Scene:
    if max_slope >= 90.0:
        raise SceneError(f"{spec}: option 'max_slope' must be < 90 degrees, got {max_slope:g}")
    height, dx, dy, origin, meta = _read_heights(path, cell)
    if height.ndim != 2 or min(height.shape) < 2:
        raise SceneError(f"{spec}: height map must be a 2D array, got shape {height.shape}")
    if not np.all(np.isfinite(height)):
        raise SceneError(f"{spec}: height map has NaN or infinite values")
    # Uniform scaling keeps slopes: heights scale with the horizontal extent.
    height, dx, dy = height * scale, dx * scale, dy * scale
    origin = (origin[0] * scale, origin[1] * scale)
    target = resolution if resolution is not None else min(dx, dy)
    if not (math.isfinite(dx * dy) and dx > 0 and dy > 0):
        raise SceneError(f"{spec}: cell sides {dx:g} x {dy:g} m (after scale) are not usable")
    if not (math.isclose(dx, target) and math.isclose(dy, target)):
        # GridMap cells are square: resample (bilinear) to the target cell side.
        zy, zx = height.shape[0] * dy / target, height.shape[1] * dx / target
        # The resampled grid must fit the cell limit before it is allocated.
        if not (math.isfinite(zy * zx) and zy * zx <= max_cells()):
            raise SceneError(f"{spec}: resampling to {target:g} m cells gives {zx:.3g} x "
                             f"{zy:.3g} cells, more than the limit of {max_cells():,}")
        shape = (max(int(round(zy)), 2), max(int(round(zx)), 2))
        height = ndimage.zoom(height, (shape[0] / height.shape[0], shape[1] / height.shape[1]),
                              order=1, mode="nearest", grid_mode=True)
    gy, gx = np.gradient(height, target)
    slope = np.degrees(np.arctan(np.hypot(gx, gy)))
    traversable = slope <= max_slope
    cost = C_MIN * (1.0 + (cost_ratio - 1.0) * np.minimum(slope / max_slope, 1.0))
    grid = GridMap(cost, traversable, target, origin)
    start, goal = endpoints(grid, start, goal)
    meta.update({"kind": "dem", "max_slope": max_slope, "cost_ratio": cost_ratio,
                 "scale": scale, "blocked_fraction": float(1.0 - traversable.mean()),
                 "height_range": [float(height.min()), float(height.max())]})
    return Scene(spec, grid, start, goal, meta)
