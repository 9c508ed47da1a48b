"""Reading and writing grid maps.

Formats read by :func:`load_map` (dispatch on the file extension):

``.png``
    The paper authors' label PNG (ethz-asl/scouting-ipp). Label
    ``round(B*15/255) + 15*round(G*15/255) + 225*round(R*15/255)``; label 0 is an
    obstacle, 3599 unknown (both not traversable), any other label is the follower cost.
    PNG row ``i`` is ``y = i*r`` and column ``j`` is ``x = j*r``: no flip. The channels
    must hold the label's base-15 digits times 17 (B and G at most 238, R at most 255)
    and every pixel be opaque; any other PNG (a plot, a photo, a ROS map's picture) is
    refused as not a label map. The YAML at
    ``<dir>/cfg/<stem>.yaml`` or ``<dir>/<stem>.yaml`` gives the native resolution
    (``width`` metres over ``resolution[0]`` pixels, 0.0625 m/cell for the authors' maps).
``.yaml`` / ``.yml``
    A ROS map_server map (the image path is relative to the YAML). Read as nav2's
    ``map_io`` does: modes ``trinary``, ``scale``, ``raw``; ``negate``;
    ``occupied_thresh``/``free_thresh``; ``origin``; the image is flipped so that row 0
    is the bottom row of the image.
``.map``
    A MovingAI grid benchmark map. Row 0 is the file's first map line and column 0 its
    first character, so MovingAI ``(x, y)`` = (column, row) is cell ``[y, x]`` whose
    centre is world ``(x + 0.5, y + 0.5)`` at the default resolution 1. Our y axis thus
    points "down" the file; distances and paths are unchanged by that relabelling.
``.npz``
    Arrays ``cost``, optional ``traversable``, scalar ``resolution``, optional
    ``origin``; written by :func:`save_npz`.

Every failure to read a file raises :class:`~scoutplan.errors.MapError` with a one-line
message that starts with the file name and names the problem.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from scoutplan._text import one_line
from scoutplan.errors import MapError
from scoutplan.maps.grid import GridMap, check_resolution
from scoutplan.maps.limits import check_cells, max_cells, scalar
from scoutplan.maps.limits import read_npz as _read_npz_checked

__all__ = [
    "AUTHORS_NATIVE_RESOLUTION",
    "AuthorsMap",
    "load_authors_map",
    "load_map",
    "read_movingai_scen",
    "read_npz",
    "read_ros_occupancy",
    "save_npz",
]

PathLike = str | os.PathLike

AUTHORS_NATIVE_RESOLUTION = 0.0625
"""Metres per cell of the authors' label maps (640 px over 40 m)."""

_AUTHORS_OBSTACLE = 0
_AUTHORS_UNKNOWN = 3599

# MovingAI terrain symbols, following ../shared/data/README.md (S = swamp is passable,
# W = water is blocked for a ground follower).
_MOVINGAI_PASSABLE = frozenset(".GS")
_MOVINGAI_BLOCKED = frozenset("@OTW")

_NPZ_RESERVED = frozenset({"cost", "traversable", "resolution", "origin"})

_ROS_OPTIONS = frozenset(
    {"unknown_traversable", "unknown_cost", "lethal_threshold", "occupancy_weight", "yaw"}
)


# -- helpers ----------------------------------------------------------------------------
def _fail(path: PathLike, problem: str) -> MapError:
    return MapError(f"{os.fspath(path)}: {one_line(problem)}")


def _check_file(path: Path) -> None:
    if not path.exists():
        raise _fail(path, "no such file")
    if not path.is_file():
        raise _fail(path, "is not a regular file")
    if path.stat().st_size == 0:
        raise _fail(path, "file is empty")


def _read_yaml(path: Path) -> dict[str, Any]:
    """Parse a YAML mapping; tolerates tabs before comments (yaml-cpp does, PyYAML not)."""
    import yaml

    _check_file(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise _fail(path, f"cannot read YAML: {e}") from None
    # PyYAML also raises ValueError (an impossible date, "!!float abc") and RecursionError
    # (deep nesting), not only YAMLError.
    bad_yaml = (yaml.YAMLError, ValueError, TypeError, RecursionError)
    # libyaml's loader where PyYAML has it: the same safe types, and it refuses deep
    # nesting at once where the pure-Python one takes seconds to hit the recursion limit.
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    try:
        data = yaml.load(text, Loader=loader)
    except bad_yaml as e:
        if "\t" not in text:
            raise _fail(path, f"corrupt YAML: {e}") from None
        try:
            data = yaml.load(text.replace("\t", " "), Loader=loader)
        except bad_yaml as e2:
            raise _fail(path, f"corrupt YAML: {e2}") from None
    if not isinstance(data, dict):
        raise _fail(path, f"YAML must be a mapping of keys, got {type(data).__name__}")
    return data


def _open_image(path: Path) -> Any:
    """Open and decode an image, refusing one whose header claims too many pixels before
    any pixel is decoded."""
    import warnings

    from PIL import Image

    _check_file(path)
    try:
        with warnings.catch_warnings():
            # Our own cell limit (below) is stricter than Pillow's bomb warning.
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            img = Image.open(path)
    except Image.DecompressionBombError as e:
        raise _fail(path, f"image too large ({e}); more than the limit of {max_cells():,} "
                    "cells") from None
    except Exception as e:  # noqa: BLE001 - Pillow's decoders raise many kinds on bad bytes
        raise _fail(path, f"cannot read image (corrupt or unsupported): {e}") from None
    check_cells((img.height, img.width), os.fspath(path))
    try:
        img.load()
    except Exception as e:  # noqa: BLE001 - as above: truncated data, bad chunks, ...
        raise _fail(path, f"cannot read image (corrupt or unsupported): {e}") from None
    return img


def _number(path: Path, data: Mapping[str, Any], key: str, default: Any = None) -> float:
    if key not in data:
        if default is None:
            raise _fail(path, f"missing key {key!r}")
        return float(default)
    v = data[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise _fail(path, f"key {key!r} must be a finite number, got {v!r}")
    return float(v)


def _resolution_override(resolution: float | None) -> float | None:
    return None if resolution is None else check_resolution(resolution)


# -- the authors' label PNGs --------------------------------------------------------------
def _not_a_label_map(path: Path, problem: str) -> MapError:
    return _fail(path, f"is not a label map: {problem}; the authors' label maps write the "
                 "label's base-15 digits as channel levels (label = B/17 + 15*G/17 + "
                 "225*R/17; R in 0, 17, ..., 255, G and B in 0, 17, ..., 238), fully opaque "
                 "(a ROS map_server image: load its .yaml instead)")


def _check_label_pixels(path: Path, mode: str, rgba: np.ndarray) -> None:
    """Refuse an image that is not one of the authors' label maps (a plot, a photo, a ROS
    map's picture), which would otherwise load silently as a map of nonsense costs.

    The authors' encoding writes the label's base-15 digits as channel levels times 17
    (B and G a digit 0..14, R the rest, up to 15 for the unknown label 3599), so that
    ``round(v * 15 / 255)`` gives the digit back exactly. Any other channel value (a
    white 255 in G or B, an antialiased edge), or a pixel that is not opaque, comes from
    somewhere else."""
    if rgba.shape[-1] == 4:
        clear = rgba[..., 3] != 255
        if clear.any():
            i, j = (int(v) for v in np.argwhere(clear)[0])
            raise _not_a_label_map(path, f"{int(clear.sum()):,} of {clear.size:,} pixels "
                                   f"are not opaque (alpha {int(rgba[i, j, 3])} at row {i}, "
                                   f"column {j})")
    rgb = rgba[..., :3]
    off = (rgb % 17 != 0).any(axis=-1) | (rgb[..., 1:] > 14 * 17).any(axis=-1)
    if off.any():
        i, j = (int(v) for v in np.argwhere(off)[0])
        px = tuple(int(v) for v in rgb[i, j])
        raise _not_a_label_map(path, f"{int(off.sum()):,} of {off.size:,} pixels have "
                               f"channel values off the authors' levels ({mode} image; "
                               f"RGB {px} at row {i}, column {j})")


def _decode_labels(path: Path) -> np.ndarray:
    img = _open_image(path)
    mode = img.mode
    if mode not in ("RGB", "RGBA"):
        target = "RGBA" if mode in ("LA", "PA") or "transparency" in img.info else "RGB"
        try:
            img = img.convert(target)
        except (OSError, ValueError) as e:
            raise _fail(path, f"cannot convert {mode} image to RGB: {e}") from None
    rgba = np.asarray(img, dtype=np.int64)
    if rgba.ndim != 3 or rgba.shape[-1] not in (3, 4):
        raise _fail(path, f"cannot read a {mode} image as RGB")
    _check_label_pixels(path, mode, rgba)
    r, g, b = (np.rint(rgba[..., k] * 15 / 255).astype(np.int64) for k in range(3))
    return b + 15 * g + 225 * r


def _authors_yaml_path(png: Path) -> Path | None:
    for cand in (png.parent / "cfg" / f"{png.stem}.yaml", png.parent / f"{png.stem}.yaml"):
        if cand.is_file():
            return cand
    return None


def _authors_native_resolution(ypath: Path, meta: Mapping[str, Any], shape: tuple) -> float:
    px = meta.get("resolution")
    if (
        not isinstance(px, (list, tuple))
        or len(px) != 2
        or not all(isinstance(v, int) and not isinstance(v, bool) and v > 0 for v in px)
    ):
        raise _fail(ypath, f"key 'resolution' must be [width_px, height_px], got {px!r}")
    h, w = shape
    if (px[0], px[1]) != (w, h):
        raise _fail(ypath, f"resolution {list(px)} px does not match the image's {w}x{h} px")
    width = _number(ypath, meta, "width")
    height = _number(ypath, meta, "height", default=width * h / w)
    r = width / w
    if not r > 0:
        raise _fail(ypath, f"key 'width' must be > 0, got {width!r}")
    if not math.isclose(height / h, r, rel_tol=1e-9):
        raise _fail(ypath, f"cells are not square: {width} m / {w} px vs {height} m / {h} px")
    return r


def _load_label_png(
    path: Path, resolution: float | None
) -> tuple[GridMap, dict[str, Any], Path | None]:
    labels = _decode_labels(path)
    ypath = _authors_yaml_path(path)
    meta: dict[str, Any] = {}
    native = AUTHORS_NATIVE_RESOLUTION
    if ypath is not None:
        meta = _read_yaml(ypath)
        native = _authors_native_resolution(ypath, meta, labels.shape)
    obstacles = meta.get("obstacle_ids_rov", [_AUTHORS_OBSTACLE])
    unknown = meta.get("unknown_id", _AUTHORS_UNKNOWN)
    if not isinstance(obstacles, list) or not all(isinstance(v, int) for v in obstacles):
        raise _fail(
            ypath or path, f"key 'obstacle_ids_rov' must be a list of ints, got {obstacles!r}"
        )
    if not isinstance(unknown, int):
        raise _fail(ypath or path, f"key 'unknown_id' must be an int, got {unknown!r}")
    traversable = ~np.isin(labels, obstacles) & (labels != unknown) & (labels > 0)
    r = native if resolution is None else resolution
    meta = {**meta, "native_resolution": native}
    return GridMap(labels.astype(np.float64), traversable, resolution=r), meta, ypath


@dataclass(frozen=True)
class AuthorsMap:
    """One of the paper authors' scenes: the map and the follower's start and goal.

    Attributes
    ----------
    grid : GridMap
        The label map at the chosen resolution (cost = label).
    start, goal : (float, float)
        World ``(x, y)`` in metres at that resolution: the YAML's values (metres at the
        native 0.0625 m/cell) times ``resolution / native_resolution``.
    meta : dict
        Every field of the authors' YAML (``optimal_rrt_rov_path_cost``,
        ``optimal_prm_rov_path_cost``, ``resolution`` in pixels, ... unchanged, i.e. at
        the native resolution), plus ``native_resolution`` (m/cell), ``scale``
        (= ``grid.resolution / native_resolution``; a path cost scales by it), ``name``
        (the YAML's, else the file stem), ``image_path`` and ``yaml_path``.
    """

    grid: GridMap
    start: tuple[float, float]
    goal: tuple[float, float]
    meta: dict[str, Any] = field(default_factory=dict)


def load_authors_map(png_path: PathLike, resolution: float | None = None) -> AuthorsMap:
    """Load an authors' label PNG with the start and goal of its YAML.

    Parameters
    ----------
    png_path : path
        ``NAME.png``; its YAML must be at ``cfg/NAME.yaml`` or ``NAME.yaml`` beside it.
    resolution : float, optional
        Metres per cell; default the native one from the YAML (0.0625). The paper
        uses 0.5.

    Raises
    ------
    MapError
        If the image or YAML is missing, unreadable or inconsistent, or start/goal lie
        outside the map.

    Examples
    --------
    >>> m = load_authors_map("scouting-ipp-maps/map_112.png", resolution=0.5)  # doctest: +SKIP
    >>> m.start, m.goal  # doctest: +SKIP
    ((4.0, 4.0), (316.0, 236.0))
    """
    path = Path(png_path)
    r = _resolution_override(resolution)
    grid, meta, ypath = _load_label_png(path, r)
    if ypath is None:
        raise _fail(
            path, f"no YAML with start/goal found at cfg/{path.stem}.yaml or {path.stem}.yaml"
        )
    scale = grid.resolution / meta["native_resolution"]
    ends = []
    for key in ("start_location", "goal_location"):
        v = meta.get(key)
        if (
            not isinstance(v, (list, tuple))
            or len(v) < 2
            or not all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in v[:2])
        ):
            raise _fail(ypath, f"key {key!r} must be [x, y] in metres, got {v!r}")
        p = (float(v[0]) * scale, float(v[1]) * scale)
        if not grid.contains(*p):
            raise _fail(ypath, f"{key} {list(v)} m lies outside the {grid.bounds} map")
        ends.append(p)
    meta.setdefault("name", path.stem)
    meta.update(scale=scale, image_path=str(path), yaml_path=str(ypath))
    return AuthorsMap(grid, ends[0], ends[1], meta)


# -- ROS map_server -----------------------------------------------------------------------
def _ros_params(path: Path) -> tuple[dict[str, Any], Path]:
    y = _read_yaml(path)
    if "image" not in y:
        hint = ""
        if "start_location" in y or "present_ids" in y:
            hint = " (this looks like an authors' map config: load the PNG instead)"
        raise _fail(path, f"missing key 'image'{hint}")
    if not isinstance(y["image"], str) or not y["image"]:
        raise _fail(path, f"key 'image' must be a file name, got {y['image']!r}")
    res = _number(path, y, "resolution")
    if res <= 0:
        raise _fail(path, f"key 'resolution' must be > 0, got {res!r}")
    origin = y.get("origin")
    if origin is None:
        raise _fail(path, "missing key 'origin'")
    if (
        not isinstance(origin, (list, tuple))
        or len(origin) not in (2, 3)
        or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in origin
        )
    ):
        raise _fail(path, f"key 'origin' must be [x, y, yaw] numbers, got {origin!r}")
    occ_t = _number(path, y, "occupied_thresh")
    free_t = _number(path, y, "free_thresh")
    for key, v in (("occupied_thresh", occ_t), ("free_thresh", free_t)):
        if not 0.0 <= v <= 1.0:
            raise _fail(path, f"key {key!r} must be in [0, 1], got {v!r}")
    if free_t > occ_t:
        raise _fail(path, f"free_thresh {free_t} exceeds occupied_thresh {occ_t}")
    mode = y.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise _fail(path, f"key 'mode' must be 'trinary', 'scale' or 'raw', got {mode!r}")
    negate = y.get("negate", 0)
    if negate not in (0, 1):  # True/False compare equal to 1/0
        raise _fail(path, f"key 'negate' must be 0 or 1, got {negate!r}")
    image = Path(y["image"])
    if not image.is_absolute():
        image = path.parent / image
    theta = float(origin[2]) if len(origin) == 3 else 0.0
    params = {
        "resolution": res,
        "origin": (float(origin[0]), float(origin[1]), theta),
        "occupied_thresh": occ_t,
        "free_thresh": free_t,
        "mode": mode,
        "negate": bool(negate),
    }
    return params, image


def _ros_pixels(image: Path) -> tuple[np.ndarray, np.ndarray | None, float]:
    """(mean of the colour channels, alpha or None, full-scale value) of an image."""
    img = _open_image(image)
    mode = img.mode
    if mode in ("I;16", "I;16B", "I;16L", "I"):
        return np.asarray(img, dtype=np.float64), None, 65535.0
    if mode == "1":
        img, mode = img.convert("L"), "L"
    if mode == "P":
        mode = "RGBA" if "transparency" in img.info else "RGB"
        img = img.convert(mode)
    if mode in ("L", "LA", "RGB", "RGBA"):
        a = np.asarray(img, dtype=np.float64)
        if mode == "L":
            return a, None, 255.0
        if mode == "LA":
            return a[..., 0], a[..., 1], 255.0
        colour = a[..., :3].mean(axis=2)
        return colour, (a[..., 3] if mode == "RGBA" else None), 255.0
    raise _fail(image, f"unsupported image mode {mode!r} for a ROS map")


def _ros_occupancy(params: Mapping[str, Any], image: Path) -> np.ndarray:
    colour, alpha, full = _ros_pixels(image)
    mode = params["mode"]
    occ_t, free_t = params["occupied_thresh"], params["free_thresh"]
    if mode == "trinary" and alpha is not None:
        # nav2 averages the alpha channel in with the colours in trinary mode.
        shade = (colour * 3 + alpha) / 4 / full
    else:
        shade = colour / full
    occ = shade if params["negate"] else 1.0 - shade
    out = np.empty(colour.shape, dtype=np.int8)
    if mode == "raw":
        v = np.rint(shade * 255)
        out[...] = -1
        ok = (v >= 0) & (v <= 100)
        out[ok] = v[ok].astype(np.int8)
    else:
        out[...] = -1
        occupied = occ > occ_t
        free = occ < free_t
        out[occupied] = 100
        out[free] = 0
        if mode == "scale":
            mid = ~occupied & ~free
            if occ_t > free_t:
                out[mid] = np.rint((occ[mid] - free_t) / (occ_t - free_t) * 100).astype(np.int8)
            if alpha is not None:
                out[alpha != full] = -1
    # Image row 0 is the top; the occupancy grid's row 0 is the bottom (y grows up).
    return np.ascontiguousarray(out[::-1])


def read_ros_occupancy(
    yaml_path: PathLike,
) -> tuple[np.ndarray, float, tuple[float, float, float]]:
    """Read a ROS map_server map into an OccupancyGrid-style array, as nav2 does.

    Parameters
    ----------
    yaml_path : path
        The map's YAML (keys ``image``, ``resolution``, ``origin``,
        ``occupied_thresh``, ``free_thresh``; optional ``mode`` (default trinary) and
        ``negate`` (default 0)).

    Returns
    -------
    occupancy : numpy.ndarray of int8, shape (H, W)
        Row 0 is the image's bottom row. ``trinary``: -1 unknown, 0 free, 100 occupied.
        ``scale``: 0 below ``free_thresh``, 100 above ``occupied_thresh``, linear in
        between, -1 where the pixel is not opaque. ``raw``: ``round(shade*255)`` where
        that lies in 0..100, else -1 (``negate`` is ignored, as in nav2).
        With ``shade`` the pixel brightness in [0, 1] (mean of its colour channels) and
        occupancy ``1 - shade`` (``shade`` if negated); the thresholds are strict.
    resolution : float
        Metres per cell.
    origin : (float, float, float)
        ``(x, y, yaw)`` of the outer corner of cell ``[0, 0]``.

    Raises
    ------
    MapError
        If the YAML or image is missing, unreadable, corrupt or has bad keys.
    """
    path = Path(yaml_path)
    params, image = _ros_params(path)
    return _ros_occupancy(params, image), params["resolution"], params["origin"]


def _load_ros(
    path: Path,
    resolution: float | None,
    *,
    unknown_traversable: bool = False,
    unknown_cost: float = 1.0,
    lethal_threshold: int = 100,
    occupancy_weight: float = 0.0,
    yaw: str = "ignore",
) -> GridMap:
    if yaw not in ("ignore", "error"):
        raise MapError(f"yaw must be 'ignore' or 'error', got {yaw!r}")
    if not (
        isinstance(unknown_cost, (int, float)) and math.isfinite(unknown_cost) and unknown_cost > 0
    ):
        raise MapError(f"unknown_cost must be finite and > 0, got {unknown_cost!r}")
    if not (
        isinstance(occupancy_weight, (int, float))
        and math.isfinite(occupancy_weight)
        and occupancy_weight >= 0
    ):
        raise MapError(f"occupancy_weight must be finite and >= 0, got {occupancy_weight!r}")
    if (
        isinstance(lethal_threshold, bool)
        or not isinstance(lethal_threshold, int)
        or not (1 <= lethal_threshold <= 101)
    ):
        raise MapError(f"lethal_threshold must be an int in 1..101, got {lethal_threshold!r}")
    params, image = _ros_params(path)
    ox, oy, theta = params["origin"]
    if theta != 0.0 and yaw == "error":
        raise _fail(path, f"origin yaw {theta} is not zero; a GridMap cannot be rotated")
    occ = _ros_occupancy(params, image).astype(np.int64)
    known = (occ >= 0) & (occ < lethal_threshold)
    cost = 1.0 + occupancy_weight * np.clip(occ, 0, 100) / 100.0
    traversable = known.copy()
    if unknown_traversable:
        unknown = occ < 0
        traversable |= unknown
        cost[unknown] = float(unknown_cost)
    r = params["resolution"] if resolution is None else resolution
    return GridMap(cost, traversable, resolution=r, origin=(ox, oy))


# -- MovingAI -----------------------------------------------------------------------------
def _load_movingai(path: Path, resolution: float | None) -> GridMap:
    _check_file(path)
    try:
        text = path.read_bytes().decode("ascii")
    except (OSError, UnicodeDecodeError) as e:
        raise _fail(path, f"cannot read MovingAI map: {e}") from None
    lines = text.splitlines()
    header: dict[str, str] = {}
    k = 0
    while k < len(lines):
        line = lines[k].strip()
        k += 1
        if line == "map":
            break
        if not line:
            continue
        key, _, value = line.partition(" ")
        header[key.lower()] = value.strip()
    else:
        raise _fail(path, "not a MovingAI map: no 'map' line after the header")
    try:
        h, w = int(header["height"]), int(header["width"])
    except KeyError as e:
        raise _fail(path, f"MovingAI header lacks {e.args[0]!r}") from None
    except ValueError:
        raise _fail(path, f"MovingAI header has a non-integer height/width: {header}") from None
    if h < 1 or w < 1:
        raise _fail(path, f"MovingAI header has height {h}, width {w}; both must be >= 1")
    check_cells((h, w), os.fspath(path))
    rows = lines[k : k + h]
    if len(rows) < h:
        raise _fail(path, f"truncated: header says {h} rows, found {len(rows)}")
    extra = [ln for ln in lines[k + h :] if ln.strip()]
    if extra:
        raise _fail(path, f"{len(extra)} non-empty line(s) after the {h} map rows")
    grid = np.empty((h, w), dtype=bool)
    for i, row in enumerate(rows):
        row = row.rstrip()
        if len(row) != w:
            raise _fail(path, f"map row {i} has {len(row)} characters, header says width {w}")
        for j, ch in enumerate(row):
            if ch in _MOVINGAI_PASSABLE:
                grid[i, j] = True
            elif ch in _MOVINGAI_BLOCKED:
                grid[i, j] = False
            else:
                raise _fail(path, f"unknown terrain symbol {ch!r} at row {i}, column {j}")
    r = 1.0 if resolution is None else resolution
    return GridMap(np.ones((h, w)), grid, resolution=r)


def read_movingai_scen(
    path: PathLike,
) -> list[tuple[tuple[int, int], tuple[int, int], float]]:
    """Read a MovingAI ``.scen`` file (version 1).

    Returns
    -------
    list of ``((sx, sy), (gx, gy), optimal_length)``
        MovingAI ``x`` = column, ``y`` = row, as in the file; on the map loaded by
        :func:`load_map` at resolution ``r`` the cell centre is
        ``((x + 0.5) * r, (y + 0.5) * r)``.

    Raises
    ------
    MapError
        If the file is missing or a line is malformed.
    """
    p = Path(path)
    _check_file(p)
    try:
        lines = p.read_text(encoding="ascii").splitlines()
    except (OSError, UnicodeDecodeError) as e:
        raise _fail(p, f"cannot read MovingAI scenario file: {e}") from None
    out = []
    for n, line in enumerate(lines, 1):
        line = line.strip()
        if not line or line.lower().startswith("version"):
            continue
        f = line.split("\t") if "\t" in line else line.split()
        if len(f) != 9:
            raise _fail(p, f"line {n}: expected 9 fields, got {len(f)}")
        try:
            sx, sy, gx, gy = (int(v) for v in f[4:8])
            opt = float(f[8])
        except ValueError:
            raise _fail(p, f"line {n}: non-numeric coordinates or length") from None
        out.append(((sx, sy), (gx, gy), opt))
    return out


# -- npz ----------------------------------------------------------------------------------
def read_npz(path: PathLike) -> dict[str, np.ndarray]:
    """Every array of an ``.npz`` archive (numbers and booleans only, no pickles).

    The one npz reader of scoutplan: ``load_map`` and the ``file:`` and ``dem:`` scenes
    use it. Each member's header is checked before its data is read
    (:func:`scoutplan.maps.limits.read_npz`): a member claiming more cells than the limit, an
    object or string array, a truncated or corrupt archive end in a MapError.

    Raises
    ------
    MapError
        With one line naming the file.
    """
    p = Path(path)
    _check_file(p)
    return _read_npz_checked(p)


def _load_npz(path: Path, resolution: float | None) -> GridMap:
    arrays = read_npz(path)
    if "cost" not in arrays:
        raise _fail(path, f"missing array 'cost' (has: {', '.join(sorted(arrays)) or 'none'})")
    cost = arrays["cost"]
    trav = arrays.get("traversable")
    if trav is None and cost.dtype.kind == "f":
        # Without a mask, +inf marks a blocked cell (how GridMap stores them).
        trav = ~np.isposinf(cost)
    if resolution is None:
        if "resolution" not in arrays:
            raise _fail(path, "missing scalar 'resolution'")
        resolution = scalar(arrays, "resolution", os.fspath(path))
    origin: Any = (0.0, 0.0)
    if "origin" in arrays:
        origin = arrays["origin"].reshape(-1)
        if origin.size != 2:
            raise _fail(path, f"'origin' must hold (x, y), got {origin.size} values")
        origin = tuple(float(v) for v in origin)
    try:
        return GridMap(cost, trav, resolution=resolution, origin=tuple(origin))
    except MapError as e:
        raise _fail(path, str(e)) from None


def save_npz(path: PathLike, grid: GridMap, **extra: Any) -> None:
    """Write ``grid`` as the ``.npz`` that :func:`load_map` reads.

    Parameters
    ----------
    path : path
        Output file (``.npz`` is appended by NumPy if missing).
    grid : GridMap
    **extra : array_like
        Further arrays stored beside the map, e.g. ``start=(x, y)``, ``goal=(x, y)``
        for a ``file:`` scene. Must not be named ``cost``, ``traversable``,
        ``resolution`` or ``origin``, and must not be object arrays.

    Raises
    ------
    MapError
        If ``grid`` is not a GridMap or an extra array is reserved or not numeric.
    """
    if not isinstance(grid, GridMap):
        raise MapError(f"save_npz needs a GridMap, got {type(grid).__name__}")
    arrays: dict[str, np.ndarray] = {}
    for name, value in extra.items():
        if name in _NPZ_RESERVED:
            raise MapError(f"save_npz: extra array name {name!r} is reserved")
        a = np.asarray(value)
        if a.dtype.hasobject:
            raise MapError(f"save_npz: extra array {name!r} is not numeric ({a.dtype})")
        arrays[name] = a
    np.savez_compressed(
        os.fspath(path),
        cost=grid.cost,
        traversable=grid.traversable,
        resolution=np.float64(grid.resolution),
        origin=np.array(grid.origin, dtype=np.float64),
        **arrays,
    )


# -- dispatch -----------------------------------------------------------------------------
def load_map(path: PathLike, *, resolution: float | None = None, **kw: Any) -> GridMap:
    """Load a grid map; the format follows from the extension (see the module docs).

    Parameters
    ----------
    path : path
        ``.png`` (authors' label map), ``.yaml``/``.yml`` (ROS map_server), ``.map``
        (MovingAI) or ``.npz``.
    resolution : float, optional
        Metres per cell, overriding the file's (authors' PNG: the YAML's 0.0625, or
        0.0625 when there is no YAML; ROS: the YAML's; MovingAI: 1; npz: the stored one).
    **kw
        ROS maps only:

        - ``unknown_traversable`` (bool, default False): unknown cells (-1) are
          traversable at ``unknown_cost`` (default 1.0).
        - ``lethal_threshold`` (int, default 100, as nav2's costmap): cells with
          occupancy ``>= lethal_threshold`` are blocked; lower known ones traversable.
        - ``occupancy_weight`` (float, default 0): a traversable cell with occupancy
          ``v`` (0..100; only ``scale``/``raw`` modes give values between 0 and 100)
          costs ``1 + occupancy_weight * v / 100``. The default gives every traversable
          known cell cost 1.0 (nav2's ``trinary_costmap``).
        - ``yaw`` (``"ignore"`` or ``"error"``, default ``"ignore"``): a non-zero origin
          yaw cannot be represented by a GridMap; like nav2's costmap it is ignored by
          default (the grid stays axis-aligned at the origin's x, y), or rejected.

    Returns
    -------
    GridMap

    Raises
    ------
    MapError
        Unknown extension or option, missing/empty/unreadable/corrupt file, bad YAML
        keys, or a map that fails GridMap validation; the message names the file.

    Examples
    --------
    >>> m = load_map("rosmaps/nav2-testmap/testmap.yaml")  # doctest: +SKIP
    >>> m.shape, m.resolution, m.origin  # doctest: +SKIP
    ((10, 10), 0.1, (2.0, 3.0))
    """
    p = Path(path)
    r = _resolution_override(resolution)
    ext = p.suffix.lower()
    allowed = _ROS_OPTIONS if ext in (".yaml", ".yml") else frozenset()
    unexpected = sorted(set(kw) - allowed)
    if unexpected and ext in (".png", ".yaml", ".yml", ".map", ".npz"):
        raise _fail(
            p,
            f"unexpected option(s) {', '.join(unexpected)} for a {ext} map"
            + (f" (allowed: {', '.join(sorted(allowed))})" if allowed else ""),
        )
    if ext == ".png":
        return _load_label_png(p, r)[0]
    if ext in (".yaml", ".yml"):
        return _load_ros(p, r, **kw)
    if ext == ".map":
        return _load_movingai(p, r)
    if ext == ".npz":
        return _load_npz(p, r)
    raise _fail(
        p,
        f"unknown map format {ext or '(no extension)'!r}; expected .png (authors' label "
        "map), .yaml/.yml (ROS map_server), .map (MovingAI) or .npz",
    )
