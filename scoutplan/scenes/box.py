"""``box:open|closed``: the paper's stopping-criteria experiment (a walled box)."""

from __future__ import annotations

import numpy as np

from scoutplan.maps.grid import GridMap
from scoutplan.scenes.endpoints import check_endpoints
from scoutplan.scenes.mars import soil_costs
from scoutplan.scenes.spec import (
    Scene,
    _choice,
    _gradient,
    _Option,
    _positive,
    _seed,
    _size,
    scene_kind,
)

__all__: list[str] = []


# The authors' map_115/116 walls, in cells of their 640x480 map: (row0, row1, col0, col1).
_BOX_WALLS = (
    (160, 190, 160, 320), (290, 320, 160, 320),  # the box around the start: top, bottom
    (190, 290, 160, 190), (190, 290, 290, 320),  # left (the gap's side), right
    (145, 175, 370, 530), (305, 335, 370, 530), (200, 280, 515, 545),  # pocket at the goal
)
_BOX_GAP = (220, 260, 160, 190)  # the open box's door, on the side away from the goal
_BOX_START, _BOX_GOAL = (240.0, 240.0), (425.0, 240.0)  # (col, row): (120, 120), (212.5, 120) m


@scene_kind("box", "box:open|closed", "the paper's box experiment: walls around the start, with "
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
    cost = soil_costs(np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0]),
                       (h, w), resolution, gradient)
    grid = GridMap(cost, ~blocked, resolution)
    start = grid.cell_center(int(_BOX_START[1] * sy), int(_BOX_START[0] * sx))
    goal = grid.cell_center(int(_BOX_GOAL[1] * sy), int(_BOX_GOAL[0] * sx))
    if around == "goal":
        start, goal = goal, start
    check_endpoints(grid, start, goal)
    meta = {"kind": "box", "variant": variant, "around": around, "seed": seed,
            "gradient": gradient, "feasible": variant == "open"}
    return Scene(spec, grid, start, goal, meta)
