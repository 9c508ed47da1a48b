"""The scout's downward camera: a square footprint on the ground."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scoutplan.errors import PlanningError

__all__ = ["Camera", "square_windows"]


def square_windows(points: np.ndarray, side: float, origin: tuple[float, float],
                   resolution: float, shape: tuple[int, int]) -> np.ndarray:
    """The cells whose centres lie inside the axis-aligned square of ``side`` m centred
    on each of an (N, 2) array of points, as (N, 4) int64 windows ``(i0, i1, j0, j1)``
    (rows ``i0:i1``, columns ``j0:j1``), clipped to a grid of ``shape``."""
    p = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    half = 0.5 * side
    h, w = shape
    r = resolution
    u = (p[:, 0] - origin[0]) / r - 0.5
    v = (p[:, 1] - origin[1]) / r - 0.5
    j0 = np.maximum(np.ceil(u - half / r), 0)
    j1 = np.minimum(np.floor(u + half / r) + 1, w)
    i0 = np.maximum(np.ceil(v - half / r), 0)
    i1 = np.minimum(np.floor(v + half / r) + 1, h)
    out = np.column_stack((i0, np.maximum(i1, i0), j0, np.maximum(j1, j0)))
    return out.astype(np.int64)


@dataclass(frozen=True)
class Camera:
    """A downward camera at constant altitude taking frames at a fixed rate.

    Attributes
    ----------
    altitude : float
        Flight height above ground, m (paper: 20).
    fov_deg : float
        Full field of view, degrees, the same along both image axes (paper: 90).
    frame_rate : float
        Frames per second along the flight (authors: 2 Hz), one frame also at the start.

    A cell is observed when its centre lies inside the axis-aligned square footprint of
    side ``2 * altitude * tan(fov / 2)`` centred below the scout (40 m in the paper).
    Observations are exact: the cell's true cost and traversability are revealed.
    """

    altitude: float = 20.0
    fov_deg: float = 90.0
    frame_rate: float = 2.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.altitude) and self.altitude > 0):
            raise PlanningError(f"altitude must be > 0, got {self.altitude!r}")
        if not (0 < self.fov_deg < 180):
            raise PlanningError(f"fov_deg must be in (0, 180), got {self.fov_deg!r}")
        if not (math.isfinite(self.frame_rate) and self.frame_rate > 0):
            raise PlanningError(f"frame_rate must be > 0, got {self.frame_rate!r}")

    @property
    def footprint(self) -> float:
        """Side of the square footprint on the ground, m."""
        # Rounded so that 90 degrees at 20 m is exactly 40 m, not 39.99999999999999.
        return round(2.0 * self.altitude * math.tan(math.radians(self.fov_deg) / 2.0), 9)

    def window(
        self, x: float, y: float, origin: tuple[float, float], resolution: float,
        shape: tuple[int, int],
    ) -> tuple[int, int, int, int]:
        """Cell index window ``(i0, i1, j0, j1)`` (half-open) observed from ``(x, y)``.

        Cells whose centres ``ox + (j + 0.5) r`` lie within ``[x - F/2, x + F/2]``.
        """
        x, y = float(x), float(y)
        if not (math.isfinite(x) and math.isfinite(y)):
            i0, i1, j0, j1 = self.windows(np.array([[x, y]]), origin, resolution, shape)[0]
            return int(i0), int(i1), int(j0), int(j1)
        # square_windows' expressions on one point, in Python floats (the same IEEE
        # operations, so the same window): the episode asks this at every camera frame,
        # and NumPy's per-call overhead on (1, 2) arrays was ~20 times the arithmetic.
        half = 0.5 * self.footprint
        h, w = shape
        r = resolution
        u = (x - origin[0]) / r - 0.5
        v = (y - origin[1]) / r - 0.5
        j0 = max(math.ceil(u - half / r), 0)
        j1 = min(math.floor(u + half / r) + 1, w)
        i0 = max(math.ceil(v - half / r), 0)
        i1 = min(math.floor(v + half / r) + 1, h)
        return int(i0), int(max(i1, i0)), int(j0), int(max(j1, j0))

    def windows(
        self, points: np.ndarray, origin: tuple[float, float], resolution: float,
        shape: tuple[int, int],
    ) -> np.ndarray:
        """:meth:`window` for an (N, 2) array of points at once: (N, 4) int64."""
        return square_windows(points, self.footprint, origin, resolution, shape)
