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

The language and the registry are in :mod:`~scoutplan.scenes.spec`; each kind is built
by a module of its own (``paper``, ``mars``, ``box``, ``file``, ``ros``, ``dem``; the
``default`` alias in ``default``). Every malformed spec, unknown option or missing file
raises :class:`SceneError` with a one-line message.
"""

from __future__ import annotations

# Importing a kind's module registers it.
from scoutplan.scenes import box, dem, file, mars, paper, ros  # noqa: F401
from scoutplan.scenes.default import DEFAULT_SCENE
from scoutplan.scenes.paper import MAPS_ENV, list_paper_maps
from scoutplan.scenes.spec import (
    C_MIN,
    GRADIENTS,
    Scene,
    list_scene_kinds,
    load_scene,
    make_scene,
    parse_spec,
    scene_kind_help,
)

__all__ = [
    "C_MIN",
    "DEFAULT_SCENE",
    "GRADIENTS",
    "MAPS_ENV",
    "Scene",
    "list_paper_maps",
    "list_scene_kinds",
    "load_scene",
    "make_scene",
    "parse_spec",
    "scene_kind_help",
]
