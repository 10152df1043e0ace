"""Moving toward things a robot can only sense: a radiation source (by its intensity)
and a neighbour (by range and bearing), with close-range obstacle avoidance."""
from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

from buzzpy.behaviours.sgba import Ranges, wrap


def avoid(v: float, w: float, r: Ranges, clear_m: float = 0.35, turn: float = 1.5) -> tuple[float, float]:
    """Bend a command away from close obstacles: slow down and turn toward the freer side."""
    front = min(r.front, r.front_left + 0.05, r.front_right + 0.05)
    if front < clear_m:
        side = 1.0 if (r.left + r.front_left) >= (r.right + r.front_right) else -1.0
        return 0.0, side * turn
    if r.front_left < clear_m:
        w -= 0.8
    if r.front_right < clear_m:
        w += 0.8
    return v, max(-turn, min(turn, w))


@dataclass
class RadiationSeeker:
    """Run and tumble up the intensity: keep going while it rises, turn when it falls."""

    speed_mps: float = 0.3
    close_intensity: float = 0.5          # 1 / (1 + d^2) = 0.5 at d = 1 m
    rng: random.Random = field(default_factory=lambda: random.Random(0))
    last: float = 0.0
    turning: float = 0.0                  # radians still to turn

    def step(self, intensity: float, r: Ranges, dt: float) -> tuple[float, float, bool]:
        """(forward, turn, close enough)."""
        if intensity >= self.close_intensity:
            return 0.0, 0.0, True
        if self.turning > 0:
            self.turning -= 1.5 * dt
            self.last = intensity
            return 0.0, 1.5, False
        if intensity < self.last - 1e-6:
            self.turning = self.rng.uniform(math.pi / 2, math.pi)
        self.last = intensity
        v, w = avoid(self.speed_mps, 0.0, r)
        return v, w, False


def toward(distance_m: float, bearing: float, r: Ranges, stop_m: float, speed_mps: float = 0.4,
           turn: float = 1.5, clear_m: float = 0.15) -> tuple[float, float]:
    """Head for something seen at (distance, bearing in the robot frame); stop ``stop_m`` short.

    Only obstacles closer than ``clear_m`` deflect it, so that a robot in a packed group
    can still thread its way out behind the one it follows."""
    if distance_m <= stop_m:
        return 0.0, 0.0
    err = wrap(bearing)
    w = max(-turn, min(turn, 2.0 * err))
    v = speed_mps * max(0.0, math.cos(err)) * min(1.0, (distance_m - stop_m) / 0.5)
    return avoid(v, w, r, clear_m=clear_m)
