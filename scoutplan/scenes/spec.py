"""Scene specs: the language ``KIND:BODY?key=value&key=value`` and the registry of kinds.

This module parses a spec (:func:`parse_spec`), checks and converts its options (the
option parsers below), and builds the scene with the kind's builder (:func:`load_scene`,
:func:`make_scene`). Each kind's builder lives in a module of its own in this package and
registers itself with :func:`scene_kind`; the kinds are listed in the package docstring
(:mod:`scoutplan.scenes`). Every malformed spec, unknown option or missing file raises
:class:`SceneError` with a one-line message.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from scoutplan._text import did_you_mean, one_line
from scoutplan.errors import SceneError, ScoutplanError
from scoutplan.maps.grid import GridMap
from scoutplan.scenes.default import DEFAULT_SCENE, is_default

__all__ = [
    "C_MIN",
    "GRADIENTS",
    "Scene",
    "list_scene_kinds",
    "load_scene",
    "make_scene",
    "parse_spec",
    "scene_kind",
    "scene_kind_help",
]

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


def _path(v: Any) -> Path:
    return Path(os.path.expanduser(str(v)))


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

def scene_kind(name: str, usage: str, doc: str, positional: str | None,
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
            f"unknown scene kind {kind!r}{did_you_mean(str(kind), list(_KINDS))} "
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
                f"{did_you_mean(key, public)} (known: {', '.join(public) or 'none'})"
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
            f"scene spec {spec!r} is not KIND:BODY{did_you_mean(kind, list(_KINDS))} "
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
    if is_default(spec):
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
        raise SceneError(f"{name}: {one_line(e)}") from None
    scene.meta.setdefault("kind", k.name)
    return scene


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
