"""Gantry motion: three axes move at once, each with a trapezoidal speed
profile (accelerate, cruise, decelerate), so a move lasts as long as its
slowest axis. Defaults follow a stock FarmBot Genesis (farmbot-mqtt.md):
800 steps/s on X/Y at 5 steps/mm = 160 mm/s, 1000 steps/s on Z at 25 steps/mm
= 40 mm/s, and a ramp of 300 steps at each end of a move."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Tuple, Union

from farmbot_rosplan.errors import InputError

Vec = Tuple[float, float, float]
SpeedArg = Union[float, Tuple[float, float, float]]


@dataclass(frozen=True)
class AxisMotion:
    """One axis: top speed (mm/s) and acceleration (mm/s^2)."""

    max_speed: float
    acceleration: float

    def __post_init__(self) -> None:
        if self.max_speed <= 0 or self.acceleration <= 0:
            raise InputError(f"axis speed and acceleration must be positive: {self}", "AxisMotion")

    @classmethod
    def from_steps(cls, steps_per_s: float, steps_per_mm: float, ramp_steps: float) -> "AxisMotion":
        """FarmBot firmware settings: max speed (steps/s), resolution, "accelerate for" (steps).
        The firmware ramps linearly from a low start speed to the maximum over
        ``ramp_steps``; treated here as uniform acceleration from 0."""
        v = steps_per_s / steps_per_mm
        ramp_mm = ramp_steps / steps_per_mm
        return cls(v, v * v / (2.0 * ramp_mm))

    def duration(self, distance: float, speed_percent: float = 100.0) -> float:
        """Seconds to travel ``distance`` mm from rest to rest."""
        d = abs(distance)
        if d == 0:
            return 0.0
        v = self.max_speed * max(1.0, min(100.0, speed_percent)) / 100.0
        a = self.acceleration
        ramp = v * v / a          # distance spent accelerating plus decelerating
        if d <= ramp:             # triangular profile: never reaches v
            return 2.0 * math.sqrt(d / a)
        return 2.0 * v / a + (d - ramp) / v

    def travelled(self, distance: float, t: float, speed_percent: float = 100.0) -> float:
        """Distance (signed like ``distance``) covered ``t`` s into the move."""
        d = abs(distance)
        total = self.duration(d, speed_percent)
        if t >= total or d == 0:
            return distance
        if t <= 0:
            return 0.0
        v = self.max_speed * max(1.0, min(100.0, speed_percent)) / 100.0
        a = self.acceleration
        if d <= v * v / a:
            half = total / 2.0
            s = 0.5 * a * t * t if t <= half else d - 0.5 * a * (total - t) ** 2
        else:
            ta = v / a
            if t <= ta:
                s = 0.5 * a * t * t
            elif t <= total - ta:
                s = 0.5 * a * ta * ta + v * (t - ta)
            else:
                s = d - 0.5 * a * (total - t) ** 2
        return math.copysign(s, distance)


@dataclass(frozen=True)
class MotionModel:
    x: AxisMotion = AxisMotion.from_steps(800, 5, 300)
    y: AxisMotion = AxisMotion.from_steps(800, 5, 300)
    z: AxisMotion = AxisMotion.from_steps(1000, 25, 300)

    def duration(self, start: Vec, end: Vec, speed_percent: SpeedArg = 100.0) -> float:
        """Seconds for a move from ``start`` to ``end`` (axes simultaneous);
        ``speed_percent`` is one % for all axes or one per axis."""
        return max(axis.duration(e - s, v)
                   for axis, s, e, v in zip((self.x, self.y, self.z), start, end, _per_axis(speed_percent)))

    def position(self, start: Vec, end: Vec, t: float, speed_percent: SpeedArg = 100.0) -> Vec:
        """Where the gantry is ``t`` s after starting the move."""
        return tuple(s + axis.travelled(e - s, t, v)  # type: ignore[return-value]
                     for axis, s, e, v in zip((self.x, self.y, self.z), start, end, _per_axis(speed_percent)))


def _per_axis(speed: SpeedArg) -> Tuple[float, float, float]:
    if isinstance(speed, (int, float)):
        return (float(speed),) * 3
    return tuple(float(v) for v in speed)  # type: ignore[return-value]
