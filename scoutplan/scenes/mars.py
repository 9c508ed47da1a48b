"""``mars:SEED``: procedural Mars-like terrain (three soils, clustered rocks)."""

from __future__ import annotations

import math

import numba
import numpy as np
from scipy import ndimage

from scoutplan.errors import SceneError
from scoutplan.maps.grid import GridMap
from scoutplan.scenes.spec import (
    C_MIN,
    Scene,
    _bool,
    _choice,
    _fraction,
    _gradient,
    _Option,
    _positive,
    _seed,
    _size,
    scene_kind,
)

__all__ = ["soil_costs"]


# Scale of the soil patches and the rock radii, in metres, so that a scene looks the
# same at any resolution. Chosen to resemble the authors' map_112 (soil patches tens of
# metres across, ~250 rocks with a median of ~30 m^2 and a few of >1000 m^2).
_SOIL_FEATURE_M = 45.0
_ROCK_R_MIN_M, _ROCK_R_MAX_M, _ROCK_ALPHA = 1.5, 18.0, 1.6
_ROCK_FIELD_AREA_M2, _ROCK_FIELD_SPREAD_M, _ROCK_CLUSTERED = 6400.0, 15.0, 0.6
_SOIL_BLEND_M = 8.0  # soil transitions: a third of map_112's cells hold blended costs
_CLEARANCE_M = 6.0  # no rock within this distance of start and goal
_CORNER_M = 4.0  # start/goal this far from their corners, like the authors' (4, 4) m


def soil_costs(rng: np.random.Generator, shape: tuple[int, int], resolution: float,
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


#: Where ``mars:`` puts start and goal (option ``placement``): near opposite corners
#: (the authors' maps' way; ``flipped``: the other diagonal), at the middles of the left
#: and right (``sides``) or top and bottom (``vertical``) edges, or drawn from the scene's
#: seed (``random``: at least half the map's diagonal apart).
PLACEMENTS = ("corners", "flipped", "sides", "vertical", "random")


def _endpoints(placement: str, seed: int, w: int, h: int, resolution: float
               ) -> tuple[tuple[int, int], tuple[int, int]]:
    """Start and goal cells, (col, row) each, for ``placement`` (see :data:`PLACEMENTS`)."""
    m = int(min(_CORNER_M / resolution, 0.1 * min(w, h)))
    lo_x, hi_x = min(m, w - 1), max(w - 1 - m, 0)
    lo_y, hi_y = min(m, h - 1), max(h - 1 - m, 0)
    if placement == "corners":
        return (lo_x, lo_y), (hi_x, hi_y)
    if placement == "flipped":
        return (lo_x, hi_y), (hi_x, lo_y)
    if placement == "sides":
        return (lo_x, h // 2), (hi_x, h // 2)
    if placement == "vertical":
        return (w // 2, lo_y), (w // 2, hi_y)
    # random: a stream of its own (the 18th child), so soil and rocks stay the seed's.
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(18)[17])
    while True:  # about 1 in 4 pairs is far enough apart
        sx, gx = rng.integers(lo_x, hi_x + 1, size=2)
        sy, gy = rng.integers(lo_y, hi_y + 1, size=2)
        if math.hypot(gx - sx, gy - sy) >= 0.5 * math.hypot(w, h):
            return (int(sx), int(sy)), (int(gx), int(gy))


_MARS_OPTIONS = {
    "seed": _Option(_seed, 0, "generator seed"),
    "gradient": _Option(_gradient, 4.0, "low (2x), medium (4x), high (8x) or C_max/C_min"),
    "obstacles": _Option(_fraction, 0.2, "fraction of the area blocked by rocks"),
    "size": _Option(_size, (640, 480), "WIDTHxHEIGHT in cells"),
    "resolution": _Option(_positive, 0.5, "cell side in metres"),
    "feasible": _Option(_bool, True, "redraw rocks until start and goal are connected"),
    "placement": _Option(_choice(*PLACEMENTS), "corners",
                         "start and goal: " + ", ".join(PLACEMENTS)),
}


@scene_kind("mars", "mars:SEED", "procedural Mars-like scene: three soils and rocks; start and "
       "goal near opposite corners (or see placement)", "seed", _MARS_OPTIONS)
def _mars(spec: str, seed: int, gradient: float, obstacles: float, size: tuple[int, int],
          resolution: float, feasible: bool, placement: str) -> Scene:
    w, h = size
    # Independent streams: changing the obstacle fraction keeps the soil, and a redraw
    # of the rocks (to make the scene feasible) keeps both deterministic.
    soil_seq, *rock_seqs = np.random.SeedSequence(seed).spawn(17)
    cost = soil_costs(np.random.default_rng(soil_seq), (h, w), resolution, gradient)
    s_cell, g_cell = _endpoints(placement, seed, w, h, resolution)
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
            "placement": placement,
            "obstacle_fraction": float(blocked.mean()), "rock_draws": tries,
            "soil_costs": [C_MIN * gradient ** (k / 2) for k in range(3)]}
    return Scene(spec, grid, start, goal, meta)
