"""Scenes: a true map with the follower's start and goal, built from a spec string.

A spec is ``KIND:BODY?key=value&key=value`` (the ``--scene`` argument of the CLI):

========================  =================================================================
``paper:NAME``            the authors' label map ``NAME.png`` + ``cfg/NAME.yaml`` from a maps
                          folder, at the paper's 0.5 m/cell (start/goal scaled x8)
``mars:SEED``             procedural Mars-like scene: three soils, rocks (``gradient``,
                          ``obstacles``, ``size``, ``resolution``)
``box:open|closed``       the paper's box experiment: a walled box around the start, with a
                          gap (open) or without (closed: infeasible)
``file:PATH.npz``         arrays ``cost``, ``traversable``, ``resolution``, ``start``, ``goal``
``ros:PATH.yaml``         a ROS map_server map; ``start=x,y&goal=x,y`` (default: corners)
``dem:PATH``              a height map (.tif, .npz, .npy, or ``jacksboro``) turned into a
                          slope cost; slopes above ``max_slope`` are blocked
``default``               the built-in scene: ``mars:0?gradient=medium&obstacles=0.2``
========================  =================================================================

Every malformed spec, unknown option or missing file raises :class:`SceneError` with a
one-line message.
"""

from __future__ import annotations

import difflib
import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numba
import numpy as np
from scipy import ndimage

from .errors import SceneError, ScoutplanError
from .maps import GridMap

__all__ = [
    "DEFAULT_SCENE",
    "Scene",
    "list_paper_maps",
    "list_scene_kinds",
    "load_scene",
    "make_scene",
    "parse_spec",
    "scene_kind_help",
]

MAPS_ENV = "SCOUTPLAN_MAPS"
"""Environment variable naming the folder of the authors' maps (``paper:`` scenes)."""

DEFAULT_SCENE = "mars:0?gradient=medium&obstacles=0.2"
"""What the spec ``default`` stands for: needs no external data."""

C_MIN = 30.0
"""Cost of the cheapest soil: the authors' lowest soil label (their maps use 30/60/120)."""

GRADIENTS = {"low": 2.0, "medium": 4.0, "high": 8.0}
"""C_max / C_min of the paper's cost gradients (the authors' maps 102, 112, 122)."""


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


# -- option parsing ---------------------------------------------------------------------
@dataclass(frozen=True)
class _Option:
    parse: Callable[[Any], Any]
    default: Any
    doc: str


def _int(v: Any) -> int:
    if isinstance(v, bool):
        raise ValueError("expected an integer")
    if isinstance(v, (int, np.integer)):
        return int(v)
    s = str(v).strip()
    try:
        return int(s)
    except ValueError:
        raise ValueError(f"expected an integer, got {v!r}") from None


def _seed(v: Any) -> int:
    x = _int(v)
    if x < 0:
        raise ValueError(f"a seed must be >= 0, got {v!r}")
    return x


def _float(v: Any) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise ValueError(f"expected a number, got {v!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"expected a finite number, got {v!r}")
    return x


def _positive(v: Any) -> float:
    x = _float(v)
    if x <= 0:
        raise ValueError(f"must be > 0, got {v!r}")
    return x


def _fraction(v: Any) -> float:
    x = _float(v)
    if not 0.0 <= x <= 0.6:
        raise ValueError(f"must be a fraction in [0, 0.6], got {v!r}")
    return x


def _gradient(v: Any) -> float:
    """``low``/``medium``/``high`` or a number > 1: C_max / C_min."""
    if isinstance(v, str) and v.strip().lower() in GRADIENTS:
        return GRADIENTS[v.strip().lower()]
    try:
        x = _float(v)
    except ValueError:
        raise ValueError(
            f"expected low, medium, high or a ratio > 1, got {v!r}"
        ) from None
    if x < 1.0:
        raise ValueError(f"the ratio C_max/C_min must be >= 1, got {v!r}")
    return x


def _size(v: Any) -> tuple[int, int]:
    """``WxH`` in cells (width along x, height along y)."""
    if isinstance(v, str):
        parts = v.lower().replace("*", "x").split("x")
    else:
        parts = list(v) if isinstance(v, (tuple, list)) else [v]
    if len(parts) != 2:
        raise ValueError(f"expected WIDTHxHEIGHT in cells, e.g. 640x480, got {v!r}")
    w, h = (_int(p) for p in parts)
    if not (16 <= w <= 8192 and 16 <= h <= 8192):
        raise ValueError(f"width and height must be in [16, 8192] cells, got {v!r}")
    return w, h


def _point(v: Any) -> tuple[float, float]:
    parts = v.split(",") if isinstance(v, str) else list(v)
    if len(parts) != 2:
        raise ValueError(f"expected x,y in metres, got {v!r}")
    x, y = (_float(p) for p in parts)
    return x, y


def _bool(v: Any) -> bool:
    if isinstance(v, bool):
        return v
    s = str(v).strip().lower()
    if s in ("1", "true", "yes", "on"):
        return True
    if s in ("0", "false", "no", "off"):
        return False
    raise ValueError(f"expected true or false, got {v!r}")


def _choice(*names: str) -> Callable[[Any], str]:
    def parse(v: Any) -> str:
        s = str(v).strip().lower()
        if s not in names:
            raise ValueError(f"expected one of {', '.join(names)}, got {v!r}")
        return s

    return parse


def _text(v: Any) -> str:
    s = str(v).strip()
    if not s:
        raise ValueError("must not be empty")
    return s


def _did_you_mean(name: str, known: list[str]) -> str:
    close = difflib.get_close_matches(name, known, n=1)
    return f"; did you mean {close[0]!r}?" if close else ""


# -- the kinds --------------------------------------------------------------------------
@dataclass(frozen=True)
class _Kind:
    name: str
    usage: str
    doc: str
    positional: str | None  # option name that BODY of KIND:BODY sets
    options: Mapping[str, _Option]
    build: Callable[..., Scene]


_KINDS: dict[str, _Kind] = {}


def _kind(name: str, usage: str, doc: str, positional: str | None,
          options: Mapping[str, _Option]) -> Callable[[Callable[..., Scene]], Callable[..., Scene]]:
    def register(build: Callable[..., Scene]) -> Callable[..., Scene]:
        _KINDS[name] = _Kind(name, usage, doc, positional, dict(options), build)
        return build

    return register


def list_scene_kinds() -> list[str]:
    """Names of the scene kinds (the ``KIND`` of ``KIND:BODY?options``), sorted.

    Examples
    --------
    >>> "mars" in list_scene_kinds()
    True
    """
    return sorted(_KINDS)


def scene_kind_help(kind: str) -> str:
    """One line: the usage of ``kind`` and its options with their defaults.

    Raises
    ------
    SceneError
        For an unknown kind (with a "did you mean").
    """
    k = _get_kind(kind)
    opts = ", ".join(
        f"{n}={_show(o.default)}" for n, o in k.options.items()
        if n != k.positional and not n.startswith("_")
    )
    return f"{k.usage}  {k.doc}" + (f" [options: {opts}]" if opts else "")


def _show(v: Any) -> str:
    if v is None:
        return "none"
    if isinstance(v, tuple):
        return "x".join(str(p) for p in v) if all(isinstance(p, int) for p in v) else \
            ",".join(f"{p:g}" for p in v)
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def _get_kind(kind: str) -> _Kind:
    if kind not in _KINDS:
        raise SceneError(
            f"unknown scene kind {kind!r}{_did_you_mean(str(kind), list(_KINDS))} "
            f"(known: {', '.join(sorted(_KINDS))}, or 'default')"
        )
    return _KINDS[kind]


def _resolve_options(k: _Kind, given: Mapping[str, Any], where: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    public = [n for n in k.options if not n.startswith("_")]
    for key, raw in given.items():
        if key not in k.options:
            raise SceneError(
                f"{where}: unknown option {key!r} for {k.name} scenes"
                f"{_did_you_mean(key, public)} (known: {', '.join(public) or 'none'})"
            )
        try:
            out[key] = k.options[key].parse(raw)
        except ValueError as e:
            raise SceneError(f"{where}: option {key!r}: {e}") from None
    for key, opt in k.options.items():
        out.setdefault(key, opt.default)
    if k.positional is not None and out[k.positional] is None:
        raise SceneError(f"{where}: missing {k.positional!r}; usage: {k.usage}")
    return out


def parse_spec(spec: str) -> tuple[str, str, dict[str, str]]:
    """Split ``KIND:BODY?k=v&k=v`` into ``(kind, body, {k: v})`` (strings, unvalidated).

    Raises
    ------
    SceneError
        On an empty spec, a missing ``KIND:``, or a malformed/duplicate option.

    Examples
    --------
    >>> parse_spec("mars:3?gradient=high&obstacles=0.3")
    ('mars', '3', {'gradient': 'high', 'obstacles': '0.3'})
    """
    if not isinstance(spec, str) or not spec.strip():
        raise SceneError(f"scene spec must be a non-empty string, got {spec!r}")
    s = spec.strip()
    head, sep, query = s.partition("?")
    kind, colon, body = head.partition(":")
    kind = kind.strip().lower()
    if not colon and kind not in _KINDS:
        raise SceneError(
            f"scene spec {spec!r} is not KIND:BODY{_did_you_mean(kind, list(_KINDS))} "
            f"(kinds: {', '.join(sorted(_KINDS))}, or 'default')"
        )
    opts: dict[str, str] = {}
    if sep:
        for item in query.split("&"):
            if not item:
                continue
            key, eq, value = item.partition("=")
            key = key.strip()
            if not eq or not key or not value.strip():
                raise SceneError(f"{spec}: option {item!r} is not key=value")
            if key in opts:
                raise SceneError(f"{spec}: option {key!r} is given twice")
            opts[key] = value.strip()
    return kind, body.strip(), opts


def load_scene(spec: str, maps_dir: str | os.PathLike[str] | None = None) -> Scene:
    """Build the scene a spec string names (the ``--scene`` argument).

    Parameters
    ----------
    spec : str
        ``KIND:BODY?key=value&...`` (see the module docstring and
        :func:`list_scene_kinds`), or ``"default"``.
    maps_dir : path, optional
        Folder of the authors' maps for ``paper:`` specs; default: the environment
        variable ``SCOUTPLAN_MAPS``.

    Returns
    -------
    Scene
        ``name`` is ``spec`` (for ``default``: the spec it stands for).

    Raises
    ------
    SceneError
        For any malformed spec, unknown kind or option, bad value, or missing file; the
        message is one line and names the problem.

    Examples
    --------
    >>> s = load_scene("mars:3?gradient=high&size=64x48")
    >>> s.grid.shape, s.meta["kind"]
    ((48, 64), 'mars')
    """
    if isinstance(spec, str) and spec.strip().lower() == "default":
        scene = load_scene(DEFAULT_SCENE)
        return Scene(scene.name, scene.grid, scene.start, scene.goal,
                     {**scene.meta, "alias": "default"})
    kind, body, raw = parse_spec(spec)
    k = _get_kind(kind)
    given: dict[str, Any] = dict(raw)
    if k.positional is not None and body:
        given[k.positional] = body
    elif body:
        raise SceneError(f"{spec}: {kind} scenes take no value after ':'; usage: {k.usage}")
    if "_maps_dir" in k.options and maps_dir is not None:
        given["_maps_dir"] = maps_dir
    return _build(k, given, spec.strip())


def make_scene(kind: str, **options: Any) -> Scene:
    """Build a scene of ``kind`` from keyword options (the Python twin of a spec).

    Parameters
    ----------
    kind : str
        One of :func:`list_scene_kinds`.
    **options
        The kind's options as Python values, e.g. ``make_scene("mars", seed=3,
        gradient="high", obstacles=0.3, size=(640, 480))``; the value after ``KIND:``
        in a spec has a name too (``seed``, ``variant``, ``name``, ``path``). ``paper``
        also takes ``maps_dir``.

    Returns
    -------
    Scene
        Its ``name`` is the equivalent spec string, so the result can be rebuilt with
        :func:`load_scene`.

    Raises
    ------
    SceneError
        For an unknown kind or option, or a bad value.

    Examples
    --------
    >>> make_scene("box", variant="closed", size=(64, 48)).name
    'box:closed?size=64x48'
    """
    k = _get_kind(kind)
    given = dict(options)
    if "maps_dir" in given and "_maps_dir" in k.options:
        given["_maps_dir"] = given.pop("maps_dir")
    return _build(k, given, None)


def _build(k: _Kind, given: dict[str, Any], spec: str | None) -> Scene:
    where = spec if spec is not None else f"{k.name} scene"
    opts = _resolve_options(k, given, where)
    name = spec if spec is not None else _spec_of(k, opts, given)
    try:
        scene = k.build(name, **opts)
    except SceneError as e:
        msg = str(e)
        raise SceneError(msg if msg.startswith(name) else f"{name}: {msg}") from None
    except (ScoutplanError, OSError) as e:
        # Map and planning errors of the source become scene errors naming the spec.
        raise SceneError(f"{name}: {_one_line(e)}") from None
    scene.meta.setdefault("kind", k.name)
    return scene


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__


def _spec_of(k: _Kind, opts: dict[str, Any], given: Mapping[str, Any]) -> str:
    body = "" if k.positional is None else str(opts[k.positional])
    if k.name == "paper" and isinstance(opts.get("name"), str):
        body = opts["name"]
    names = {v: n for n, v in GRADIENTS.items()}
    shown = {n: names.get(v, v) if n == "gradient" else v for n, v in opts.items()}
    query = "&".join(
        f"{n}={_show(shown[n])}" for n in k.options
        if n in given and n != k.positional and not n.startswith("_")
        and opts[n] != k.options[n].default
    )
    return f"{k.name}:{body}" + (f"?{query}" if query else "")


# -- helpers shared by the kinds ----------------------------------------------------------
def _check_endpoints(grid: GridMap, start: tuple[float, float],
                     goal: tuple[float, float]) -> None:
    grid.free_cell_of(*start, what="start")
    grid.free_cell_of(*goal, what="goal")


def _corner_pair(grid: GridMap) -> tuple[tuple[float, float], tuple[float, float]]:
    """Traversable cell centres nearest the (xmin, ymin) and (xmax, ymax) corners.

    Both are taken from the largest 4-connected traversable region, so that a path
    between them exists whenever the map has any sizeable free region.
    """
    labels, n = ndimage.label(grid.traversable)
    if n == 0:
        raise SceneError("the map has no traversable cell")
    sizes = np.bincount(labels.ravel())[1:]
    ii, jj = np.nonzero(labels == 1 + int(np.argmax(sizes)))
    h, w = grid.shape
    a = int(np.argmin(ii**2 + jj**2))
    b = int(np.argmin((h - 1 - ii) ** 2 + (w - 1 - jj) ** 2))
    return grid.cell_center(ii[a], jj[a]), grid.cell_center(ii[b], jj[b])


def _endpoints(grid: GridMap, start: tuple[float, float] | None,
               goal: tuple[float, float] | None
               ) -> tuple[tuple[float, float], tuple[float, float]]:
    if start is None or goal is None:
        s, g = _corner_pair(grid)
        start = s if start is None else start
        goal = g if goal is None else goal
    _check_endpoints(grid, start, goal)
    return start, goal


def _path(v: Any) -> Path:
    p = Path(os.path.expanduser(str(v)))
    return p


# -- paper: the authors' label maps -------------------------------------------------------
def list_paper_maps(maps_dir: str | os.PathLike[str] | None = None) -> list[str]:
    """Names ``NAME`` with both ``NAME.png`` and ``cfg/NAME.yaml`` in the maps folder.

    ``maps_dir`` defaults to the ``SCOUTPLAN_MAPS`` variable; an absent folder gives [].
    """
    d = maps_dir if maps_dir is not None else os.environ.get(MAPS_ENV)
    if not d or not Path(d).is_dir():
        return []
    root = Path(d)
    return sorted(p.stem for p in root.glob("*.png") if (root / "cfg" / f"{p.stem}.yaml").is_file())


@_kind("paper", "paper:NAME", "the authors' label map NAME (maps folder: --maps-dir or "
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
            f"{_did_you_mean(name, available)} "
            f"(available: {', '.join(available) or 'none'})"
        )
    try:
        from .mapio import load_authors_map
    except ImportError as e:  # the loader module is another part of the package
        raise SceneError(f"{spec}: the authors' map loader is unavailable ({e})") from None
    amap = load_authors_map(png, resolution=resolution)
    start = tuple(float(v) for v in amap.start)
    goal = tuple(float(v) for v in amap.goal)
    # The authors' YAML fields (their reference costs, at 0.0625 m/cell) stay apart.
    meta = {"kind": "paper", "map": name, "png": str(png), "cfg": str(cfg),
            "resolution": resolution, "authors": dict(getattr(amap, "meta", {}) or {})}
    _check_endpoints(amap.grid, start, goal)  # type: ignore[arg-type]
    return Scene(spec, amap.grid, start, goal, meta)  # type: ignore[arg-type]


# -- file: a saved scene -------------------------------------------------------------------
@_kind("file", "file:PATH.npz", "arrays cost, traversable, resolution, start, goal (world x,y)"
       ", optional origin", "path", {"path": _Option(_path, None, "the .npz file")})
def _file(spec: str, path: Path) -> Scene:
    if not path.is_file():
        raise SceneError(f"{spec}: no such file {path}")
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: np.asarray(z[k]) for k in z.files}
    except (OSError, ValueError, EOFError) as e:
        raise SceneError(f"{spec}: cannot read {path} as .npz ({_one_line(e)})") from None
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
        raise SceneError(f"{spec}: {_one_line(e)} (resolution must be a scalar, start and "
                         "goal two numbers each)") from None
    grid = GridMap(arrays["cost"], arrays.get("traversable"), res, origin)
    _check_endpoints(grid, start, goal)
    return Scene(spec, grid, start, goal, {"kind": "file", "path": str(path)})


# -- mars: procedural Mars-like terrain ------------------------------------------------------
# Scale of the soil patches and the rock radii, in metres, so that a scene looks the
# same at any resolution. Chosen to resemble the authors' map_112 (soil patches tens of
# metres across, ~250 rocks with a median of ~30 m^2 and a few of >1000 m^2).
_SOIL_FEATURE_M = 45.0
_ROCK_R_MIN_M, _ROCK_R_MAX_M, _ROCK_ALPHA = 1.5, 18.0, 1.6
_ROCK_FIELD_AREA_M2, _ROCK_FIELD_SPREAD_M, _ROCK_CLUSTERED = 6400.0, 15.0, 0.6
_SOIL_BLEND_M = 8.0  # soil transitions: a third of map_112's cells hold blended costs
_CLEARANCE_M = 6.0  # no rock within this distance of start and goal
_CORNER_M = 4.0  # start/goal this far from their corners, like the authors' (4, 4) m


def _soil_costs(rng: np.random.Generator, shape: tuple[int, int], resolution: float,
                ratio: float) -> np.ndarray:
    """Three soils of cost C_MIN * ratio**(k/2), k = 0, 1, 2, in smooth patches.

    Costs form the paper's exponential set (30/60/120 for ratio 4); patch boundaries
    are blended over ~8 m, so that about a third of the cells hold intermediate costs,
    as in the authors' maps.
    """
    field = np.zeros(shape)
    for feature_m, weight in ((_SOIL_FEATURE_M, 1.0), (_SOIL_FEATURE_M / 3.0, 0.35)):
        field += weight * _smooth_noise(rng, shape, max(feature_m / resolution, 2.0))
    # Equal thirds of the area per soil.
    t1, t2 = np.quantile(field, [1 / 3, 2 / 3])
    level = (field > t1).astype(np.float64) + (field > t2)
    cost = C_MIN * ratio ** (level / 2.0)
    blend = max(int(round(_SOIL_BLEND_M / resolution)), 1)
    return ndimage.uniform_filter(cost, size=blend, mode="nearest") if blend > 1 else cost


def _smooth_noise(rng: np.random.Generator, shape: tuple[int, int], spacing: float
                  ) -> np.ndarray:
    """Smooth random field: white noise on nodes ``spacing`` cells apart, Gaussian-blended.

    Separable (two small matrix products), so a 640x480 field takes about a millisecond,
    where spline zooming takes a hundred.
    """
    h, w = shape
    mats = []
    for n in (h, w):
        nodes = np.arange(-2.0, n / spacing + 3.0) * spacing
        d = (np.arange(n)[:, None] + 0.5) - nodes[None, :]
        k = np.exp(-0.5 * (d / (0.6 * spacing)) ** 2)
        mats.append(k / np.sqrt((k * k).sum(axis=1, keepdims=True)))
    coarse = rng.standard_normal((mats[0].shape[1], mats[1].shape[1]))
    return mats[0] @ coarse @ mats[1].T


def _place_rocks(rng: np.random.Generator, blocked: np.ndarray, keep_free: np.ndarray,
                 fraction: float, resolution: float) -> None:
    """Add elliptic rocks of power-law sizes to ``blocked`` until ``fraction`` is reached."""
    h, w = blocked.shape
    target = int(round(fraction * h * w))
    count = int(blocked.sum())
    r_min = max(_ROCK_R_MIN_M / resolution, 1.0)
    r_max = max(_ROCK_R_MAX_M / resolution, r_min)
    # Rock fields cluster (ejecta, outcrops), as in the authors' maps: a share of the
    # rocks scatters around a few field centres, the rest anywhere.
    n_fields = max(int(round(h * w * resolution**2 / _ROCK_FIELD_AREA_M2)), 1)
    fields = rng.random((n_fields, 2)) * (h, w)
    spread = _ROCK_FIELD_SPREAD_M / resolution
    while count < target:
        # A batch of radii (truncated Pareto): many pebbles, a few large boulders.
        u = rng.random(256)
        radii = r_min * (1.0 - u * (1.0 - (r_min / r_max) ** _ROCK_ALPHA)) ** (-1.0 / _ROCK_ALPHA)
        near = fields[rng.integers(n_fields, size=256)] + rng.normal(0.0, spread, (256, 2))
        anywhere = rng.random((256, 2)) * (h, w)
        centre = np.where((rng.random(256) < _ROCK_CLUSTERED)[:, None], near, anywhere)
        cy, cx = centre[:, 0], centre[:, 1]
        squash = rng.uniform(0.5, 1.0, 256)
        angle = rng.uniform(0.0, math.pi, 256)
        count = _paint_rocks(blocked, keep_free, cy, cx, radii, squash, angle, count, target)


@numba.njit(cache=True)
def _paint_rocks(blocked: np.ndarray, keep_free: np.ndarray, cy: np.ndarray, cx: np.ndarray,
                 radii: np.ndarray, squash: np.ndarray, angle: np.ndarray, count: int,
                 target: int) -> int:
    """Rasterise rotated ellipses into ``blocked`` until ``count`` reaches ``target``.

    Compiled: a full-size scene places about a thousand rocks, which costs ~0.1 s as
    NumPy slices and ~1 ms here.
    """
    h, w = blocked.shape
    for k in range(radii.shape[0]):
        r, y0, x0 = radii[k], cy[k], cx[k]
        ca, sa, q = math.cos(angle[k]), math.sin(angle[k]), squash[k]
        i0, i1 = max(int(y0 - r) - 1, 0), min(int(y0 + r) + 2, h)
        j0, j1 = max(int(x0 - r) - 1, 0), min(int(x0 + r) + 2, w)
        for i in range(i0, i1):
            yy = i + 0.5 - y0
            for j in range(j0, j1):
                if blocked[i, j] or keep_free[i, j]:
                    continue
                xx = j + 0.5 - x0
                u = ca * xx + sa * yy
                v = (-sa * xx + ca * yy) / q
                if u * u + v * v <= r * r:
                    blocked[i, j] = True
                    count += 1
        if count >= target:
            return count
    return count


def _disc(shape: tuple[int, int], cx: float, cy: float, radius: float) -> np.ndarray:
    h, w = shape
    yy = np.arange(h)[:, None] + 0.5 - cy
    xx = np.arange(w)[None, :] + 0.5 - cx
    return xx * xx + yy * yy <= radius * radius


def _connected(traversable: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    # 4-connectivity: a conservative test, since the grid follower forbids corner cutting.
    labels, _ = ndimage.label(traversable)
    return labels[a] != 0 and labels[a] == labels[b]


_MARS_OPTIONS = {
    "seed": _Option(_seed, 0, "generator seed"),
    "gradient": _Option(_gradient, 4.0, "low (2x), medium (4x), high (8x) or C_max/C_min"),
    "obstacles": _Option(_fraction, 0.2, "fraction of the area blocked by rocks"),
    "size": _Option(_size, (640, 480), "WIDTHxHEIGHT in cells"),
    "resolution": _Option(_positive, 0.5, "cell side in metres"),
    "feasible": _Option(_bool, True, "redraw rocks until start and goal are connected"),
}


@_kind("mars", "mars:SEED", "procedural Mars-like scene: three soils and rocks; start and "
       "goal near opposite corners", "seed", _MARS_OPTIONS)
def _mars(spec: str, seed: int, gradient: float, obstacles: float, size: tuple[int, int],
          resolution: float, feasible: bool) -> Scene:
    w, h = size
    # Independent streams: changing the obstacle fraction keeps the soil, and a redraw
    # of the rocks (to make the scene feasible) keeps both deterministic.
    soil_seq, *rock_seqs = np.random.SeedSequence(seed).spawn(17)
    cost = _soil_costs(np.random.default_rng(soil_seq), (h, w), resolution, gradient)
    corner = min(_CORNER_M / resolution, 0.1 * min(w, h))
    s_cell = (min(int(corner), w - 1), min(int(corner), h - 1))  # (col, row)
    g_cell = (max(w - 1 - int(corner), 0), max(h - 1 - int(corner), 0))
    clear_r = min(_CLEARANCE_M / resolution, 0.25 * min(w, h))
    keep_free = _disc((h, w), s_cell[0] + 0.5, s_cell[1] + 0.5, clear_r) | _disc(
        (h, w), g_cell[0] + 0.5, g_cell[1] + 0.5, clear_r)
    tries = 0
    for tries, seq in enumerate(rock_seqs, start=1):  # noqa: B007 - recorded in meta
        blocked = np.zeros((h, w), dtype=bool)
        _place_rocks(np.random.default_rng(seq), blocked, keep_free, obstacles, resolution)
        if not feasible or _connected(~blocked, s_cell[::-1], g_cell[::-1]):
            break
    else:
        raise SceneError(f"{spec}: no feasible rock layout in {len(rock_seqs)} draws "
                         "(lower 'obstacles' or pass feasible=false)")
    grid = GridMap(cost, ~blocked, resolution)
    start = grid.cell_center(s_cell[1], s_cell[0])
    goal = grid.cell_center(g_cell[1], g_cell[0])
    meta = {"kind": "mars", "seed": seed, "gradient": gradient, "obstacles": obstacles,
            "obstacle_fraction": float(blocked.mean()), "rock_draws": tries,
            "soil_costs": [C_MIN * gradient ** (k / 2) for k in range(3)]}
    return Scene(spec, grid, start, goal, meta)


# -- box: the paper's stopping-criteria experiment -------------------------------------------
# The authors' map_115/116 walls, in cells of their 640x480 map: (row0, row1, col0, col1).
_BOX_WALLS = (
    (160, 190, 160, 320), (290, 320, 160, 320),  # the box around the start: top, bottom
    (190, 290, 160, 190), (190, 290, 290, 320),  # left (the gap's side), right
    (145, 175, 370, 530), (305, 335, 370, 530), (200, 280, 515, 545),  # pocket at the goal
)
_BOX_GAP = (220, 260, 160, 190)  # the open box's door, on the side away from the goal
_BOX_START, _BOX_GOAL = (240.0, 240.0), (425.0, 240.0)  # (col, row): (120, 120), (212.5, 120) m


@_kind("box", "box:open|closed", "the paper's box experiment: walls around the start, with "
       "a door (open) or none (closed: infeasible)", "variant",
       {"variant": _Option(_choice("open", "closed"), None, "open or closed"),
        "seed": _Option(_seed, 0, "soil seed"),
        "gradient": _Option(_gradient, 4.0, "C_max/C_min of the soils"),
        "around": _Option(_choice("start", "goal"), "start",
                          "what the box encloses (authors: start)"),
        "size": _Option(_size, (640, 480), "WIDTHxHEIGHT in cells"),
        "resolution": _Option(_positive, 0.5, "cell side in metres")})
def _box(spec: str, variant: str, seed: int, gradient: float, around: str,
         size: tuple[int, int], resolution: float) -> Scene:
    w, h = size
    sy, sx = h / 480.0, w / 640.0

    def rows(a: float, b: float) -> slice:
        return slice(int(round(a * sy)), max(int(round(b * sy)), int(round(a * sy)) + 1))

    def cols(a: float, b: float) -> slice:
        return slice(int(round(a * sx)), max(int(round(b * sx)), int(round(a * sx)) + 1))

    blocked = np.zeros((h, w), dtype=bool)
    for r0, r1, c0, c1 in _BOX_WALLS:
        blocked[rows(r0, r1), cols(c0, c1)] = True
    if variant == "open":
        r0, r1, c0, c1 = _BOX_GAP
        blocked[rows(r0, r1), cols(c0, c1)] = False
    cost = _soil_costs(np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0]),
                       (h, w), resolution, gradient)
    grid = GridMap(cost, ~blocked, resolution)
    start = grid.cell_center(int(_BOX_START[1] * sy), int(_BOX_START[0] * sx))
    goal = grid.cell_center(int(_BOX_GOAL[1] * sy), int(_BOX_GOAL[0] * sx))
    if around == "goal":
        start, goal = goal, start
    _check_endpoints(grid, start, goal)
    meta = {"kind": "box", "variant": variant, "around": around, "seed": seed,
            "gradient": gradient, "feasible": variant == "open"}
    return Scene(spec, grid, start, goal, meta)


# -- ros: a ROS map_server map ---------------------------------------------------------------
@_kind("ros", "ros:PATH.yaml", "a ROS map_server map (start=x,y&goal=x,y in metres; default: "
       "free cells nearest opposite corners)", "path",
       {"path": _Option(_path, None, "the map_server YAML"),
        "start": _Option(_point, None, "x,y in metres"),
        "goal": _Option(_point, None, "x,y in metres")})
def _ros(spec: str, path: Path, start: tuple[float, float] | None,
         goal: tuple[float, float] | None) -> Scene:
    if not path.is_file():
        raise SceneError(f"{spec}: no such file {path}")
    try:
        from .mapio import load_map
    except ImportError as e:
        raise SceneError(f"{spec}: the map loader is unavailable ({e})") from None
    loaded = load_map(path)
    grid = loaded if isinstance(loaded, GridMap) else loaded.grid
    start, goal = _endpoints(grid, start, goal)
    return Scene(spec, grid, start, goal, {"kind": "ros", "path": str(path)})


# -- dem: slope cost from a height map --------------------------------------------------------
_EARTH_M_PER_DEG = 111_320.0  # metres per degree of latitude (and of longitude at the equator)


def _read_heights(path_or_name: str, cell: float | None
                  ) -> tuple[np.ndarray, float, float, tuple[float, float], dict[str, Any]]:
    """Heights with rows along +y: ``(height, dx_m, dy_m, origin, meta)``."""
    if path_or_name == "jacksboro":
        import matplotlib.cbook as cbook

        z = cbook.get_sample_data("jacksboro_fault_dem.npz")
        return _from_npz({k: np.asarray(z[k]) for k in z.files}, "jacksboro", cell)
    path = _path(path_or_name)
    if not path.is_file():
        raise SceneError(f"no such file {path} (or use dem:jacksboro, matplotlib's sample DEM)")
    suffix = path.suffix.lower()
    if suffix in (".tif", ".tiff"):
        return _from_geotiff(path, cell)
    try:
        if suffix == ".npy":
            h = np.load(path, allow_pickle=False)
            if cell is None:
                raise SceneError(f"{path.name}: a .npy height array needs cell=METRES")
            return np.asarray(h, dtype=np.float64), cell, cell, (0.0, 0.0), {"path": str(path)}
        if suffix == ".npz":
            with np.load(path, allow_pickle=False) as z:
                arrays = {k: np.asarray(z[k]) for k in z.files}
            return _from_npz(arrays, str(path), cell)
    except (OSError, ValueError, EOFError) as e:
        raise SceneError(f"cannot read {path}: {_one_line(e)}") from None
    raise SceneError(f"{path.name}: unsupported height map type {suffix!r} "
                     "(use .tif, .npz or .npy)")


def _from_npz(arrays: dict[str, np.ndarray], source: str, cell: float | None
              ) -> tuple[np.ndarray, float, float, tuple[float, float], dict[str, Any]]:
    key = next((k for k in ("height", "elevation", "dem") if k in arrays), None)
    if key is None:
        raise SceneError(f"{source}: no 'height' or 'elevation' array "
                         f"(has: {', '.join(sorted(arrays))})")
    h = arrays[key].astype(np.float64)
    meta: dict[str, Any] = {"path": source}
    if cell is not None:
        return h, cell, cell, (0.0, 0.0), meta
    if "resolution" in arrays:
        r = float(arrays["resolution"])
        return h, r, r, (0.0, 0.0), meta
    if {"dx", "dy", "ymin", "ymax"} <= set(arrays):
        # matplotlib's sample layout: geographic degrees, row 0 at 'ymin' (which is the
        # northern edge there: ymin > ymax). Cells become metres at the mean latitude.
        lat = 0.5 * (float(arrays["ymin"]) + float(arrays["ymax"]))
        dy = abs(float(arrays["dy"])) * _EARTH_M_PER_DEG
        dx = abs(float(arrays["dx"])) * _EARTH_M_PER_DEG * math.cos(math.radians(lat))
        if float(arrays["ymin"]) > float(arrays["ymax"]):
            h = h[::-1]
        meta["geographic"] = True
        return h, dx, dy, (0.0, 0.0), meta
    raise SceneError(f"{source}: no 'resolution' (metres per cell); pass cell=METRES")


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
            page = tif.pages[0]
            h = np.asarray(page.asarray(), dtype=np.float64)
            scale = page.tags.get("ModelPixelScaleTag")
            tie = page.tags.get("ModelTiepointTag")
            scale_v = tuple(scale.value) if scale is not None else None
            tie_v = tuple(tie.value) if tie is not None else None
    except (OSError, ValueError, tifffile.TiffFileError) as e:  # type: ignore[attr-defined]
        raise SceneError(f"cannot read {path}: {_one_line(e)}") from None
    if h.ndim != 2:
        raise SceneError(f"{path.name}: expected one band of heights, got shape {h.shape}")
    dx = dy = cell
    origin = (0.0, 0.0)
    if cell is None:
        if scale_v is None:
            raise SceneError(f"{path.name}: no ModelPixelScaleTag; pass cell=METRES")
        dx, dy = float(scale_v[0]), float(scale_v[1])
    if tie_v is not None and len(tie_v) >= 6 and cell is None:
        # GeoTIFF rows run north to south: the tie point is the top-left corner.
        origin = (float(tie_v[3]), float(tie_v[4]) - h.shape[0] * dy)
    assert dx is not None and dy is not None
    return h[::-1].copy(), dx, dy, origin, {"path": str(path)}


@_kind("dem", "dem:PATH", "height map (.tif, .npz with height+resolution, .npy with cell=, "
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
    if not (math.isclose(dx, target) and math.isclose(dy, target)):
        # GridMap cells are square: resample (bilinear) to the target cell side.
        zy, zx = height.shape[0] * dy / target, height.shape[1] * dx / target
        shape = (max(int(round(zy)), 2), max(int(round(zx)), 2))
        height = ndimage.zoom(height, (shape[0] / height.shape[0], shape[1] / height.shape[1]),
                              order=1, mode="nearest", grid_mode=True)
    gy, gx = np.gradient(height, target)
    slope = np.degrees(np.arctan(np.hypot(gx, gy)))
    traversable = slope <= max_slope
    cost = C_MIN * (1.0 + (cost_ratio - 1.0) * np.minimum(slope / max_slope, 1.0))
    grid = GridMap(cost, traversable, target, origin)
    start, goal = _endpoints(grid, start, goal)
    meta.update({"kind": "dem", "max_slope": max_slope, "cost_ratio": cost_ratio,
                 "scale": scale, "blocked_fraction": float(1.0 - traversable.mean()),
                 "height_range": [float(height.min()), float(height.max())]})
    return Scene(spec, grid, start, goal, meta)
