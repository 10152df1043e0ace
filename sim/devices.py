"""The simulator's side of the host contract: each robot's devices as views of the world.

The world senses for all robots at once (numpy, ``World._sense``); these views hand one
robot its share of that step's readings through the protocols of ``buzzpy.devices``.
A robot gets a view only for what its kind carries (``sim.robots``), so the mission's
natives for a worker are given no positioning at all.
"""
from __future__ import annotations

import math

import numpy as np

from buzzpy.devices import Devices, DriveCommand
from buzzpy.sim import sensors
from buzzpy.sim.robots import RobotKind

IR_ANGLES = np.asarray(sensors.IR.angles, dtype=np.float32).tolist()
US_ANGLES = np.asarray(sensors.ULTRASOUND.angles, dtype=np.float32).tolist()


class _View:
    __slots__ = ("world", "index")

    def __init__(self, world, index: int):
        self.world = world
        self.index = index

    def _reading(self):
        return self.world.readings[self.index]


class SimRangeRing(_View):
    __slots__ = ("name", "angles", "max_m")

    def __init__(self, world, index: int, name: str, angles: list[float], max_m: float):
        super().__init__(world, index)
        self.name, self.angles, self.max_m = name, angles, max_m

    def distances(self) -> list[float]:
        return self._reading()[self.name].tolist()

    def buzz_rows(self):
        return self._reading()[self.name + "_rows"]   # made for all robots at once by the world


class SimLidar(_View):
    __slots__ = ("rays", "range_m")

    def __init__(self, world, index: int, kind: RobotKind):
        super().__init__(world, index)
        self.rays, self.range_m = kind.lidar_rays, kind.lidar_range_m

    def scan(self):
        return self._reading()["lidar"]

    def mapping_scan(self):
        return self._reading()["lidar_static"]   # walls only: passing robots are left out

    def fresh(self) -> bool:
        w = self.world
        return w.steps % w.lidar_every == 0 or w.steps == 1

    def buzz_scan(self) -> list[float]:
        return np.minimum(self.scan(), self.range_m).astype(np.float32).tolist()


class SimRadiation(_View):
    def read(self) -> tuple[bool, float]:
        detected, intensity = self._reading()["radiation"]
        return bool(detected), float(intensity)


class SimBeacon(_View):
    def strength(self) -> float:
        return float(self._reading()["beacon"])


class SimCompass(_View):
    def heading(self) -> float:
        return self._reading()["pose"][2]


class SimPositioning(_View):
    def pose(self) -> tuple[float, float, float]:
        return self._reading()["pose"]     # with the scenario's pose noise, if any


class SimOdometry(_View):
    """Wheel odometry: the robot's displacement over the last step, in its own frame."""

    def motion(self) -> tuple[float, float, float] | None:
        w = self.world
        if w.previous_poses is None:
            return None
        x0, y0, yaw0 = w.previous_poses[self.index]
        x1, y1, yaw1 = w.poses[self.index]
        c, s = math.cos(yaw0), math.sin(yaw0)
        dx, dy = x1 - x0, y1 - y0
        return c * dx + s * dy, -s * dx + c * dy, math.remainder(yaw1 - yaw0, 2 * math.pi)


class SimClock:
    __slots__ = ("world", "dt_s")

    def __init__(self, world):
        self.world = world
        self.dt_s = world.scenario.dt_s

    def now(self) -> float:
        return self.world.time_s


def sim_devices(world, index: int, kind: RobotKind, wheels: DriveCommand) -> Devices:
    """The devices robot ``index`` of the world carries."""
    has = kind.has
    return Devices(
        wheels=wheels, clock=SimClock(world),
        proximity=SimRangeRing(world, index, "proximity", IR_ANGLES, sensors.IR.max_m) if has("proximity") else None,
        ultrasound=(SimRangeRing(world, index, "ultrasound", US_ANGLES, sensors.ULTRASOUND.max_m)
                    if has("ultrasound") else None),
        lidar=SimLidar(world, index, kind) if has("lidar") else None,
        radiation=SimRadiation(world, index) if has("radiation") else None,
        beacon=SimBeacon(world, index) if has("beacon") else None,
        compass=SimCompass(world, index) if has("compass") else None,
        positioning=SimPositioning(world, index) if has("positioning") else None,
        odometry=SimOdometry(world, index),      # every Khepera has wheel encoders
    )
