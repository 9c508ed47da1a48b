"""The scout's 2D constant-acceleration motion model.

Every tree edge is flown on a straight line from rest to rest with a trapezoidal speed
profile: accelerate at ``a_max`` up to ``v_max``, cruise, brake at ``a_max``. Stopping at
each viewpoint is the simple, conservative reading of the paper's "2D constant
acceleration motion model" (the authors' planner also executes one segment, then
re-plans); edge cost = flight time, since the scout's cost is C_S = 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from scoutplan.errors import PlanningError

__all__ = ["Leg", "MotionModel"]


class Leg(NamedTuple):
    """One straight flight and the camera frames taken on it (:meth:`MotionModel.leg`)."""

    distance: float  # m
    duration: float  # s, rest to rest (or the hover to the next tick)
    direction: np.ndarray  # unit (2,), zeros for a hover
    ticks: np.ndarray  # frame times (s), from the next tick to the end or the limit
    flown: np.ndarray  # distance covered (m) at each tick


@dataclass(frozen=True)
class MotionModel:
    """Rest-to-rest straight flights with bounded speed and acceleration.

    Attributes
    ----------
    v_max : float
        Top speed, m/s (paper: 10).
    a_max : float
        Acceleration and braking, m/s^2. The paper leaves it open; 3 m/s^2 is a
        moderate value for a small multicopter carrying a camera (full speed after
        3.3 s and 16.7 m).
    """

    v_max: float = 10.0
    a_max: float = 3.0

    def __post_init__(self) -> None:
        for name in ("v_max", "a_max"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise PlanningError(f"{name} must be a finite number > 0, got {v!r}")

    def flight_time(self, distance: float | np.ndarray) -> float | np.ndarray:
        """Time (s) to fly ``distance`` metres from rest to rest."""
        d = np.asarray(distance, dtype=np.float64)
        d_ramp = self.v_max**2 / self.a_max  # accelerate + brake to/from v_max
        t = np.where(
            d >= d_ramp,
            d / self.v_max + self.v_max / self.a_max,
            2.0 * np.sqrt(np.maximum(d, 0.0) / self.a_max),
        )
        return float(t) if t.ndim == 0 else t

    def progress(self, distance: float, t: np.ndarray) -> np.ndarray:
        """Distance covered after ``t`` seconds of a rest-to-rest flight of ``distance`` m."""
        t = np.asarray(t, dtype=np.float64)
        a, v = self.a_max, self.v_max
        total = self.flight_time(distance)
        t = np.clip(t, 0.0, total)
        if distance >= v * v / a:
            t1 = v / a  # end of acceleration
            t2 = total - t1  # start of braking
            s = np.where(
                t <= t1,
                0.5 * a * t * t,
                np.where(
                    t <= t2,
                    0.5 * v * t1 + v * (t - t1),
                    distance - 0.5 * a * (total - t) ** 2,
                ),
            )
        else:
            th = 0.5 * total
            s = np.where(t <= th, 0.5 * a * t * t, distance - 0.5 * a * (total - t) ** 2)
        return np.clip(s, 0.0, distance)

    def leg(self, start: np.ndarray, target: np.ndarray, t0: float, next_frame: float,
            frame_dt: float, limit: float = math.inf) -> Leg:
        """The flight from ``start`` (at rest at time ``t0``) straight to ``target``, and
        its camera ticks from ``next_frame`` on, ``frame_dt`` apart, up to the end of the
        flight or ``limit``. A flight too short to reach the next tick (a target at or
        next to the scout) hovers until the tick, so that time passes and a frame is
        taken. The one rule for the episode's flights and for plans that predict them
        (the offline planner)."""
        dist = float(np.hypot(*(target - start)))
        duration = float(self.flight_time(dist))
        if t0 + duration < next_frame:
            duration = next_frame - t0
        direction = (target - start) / dist if dist > 0 else np.zeros(2)
        ticks = np.arange(next_frame, min(t0 + duration, limit) + 1e-9, frame_dt)
        return Leg(dist, duration, direction, ticks, self.progress(dist, ticks - t0))
