"""The Buzz interface of a simulated robot: the natives it can call and the globals
it reads, refreshed every step. Names follow ARGoS's Buzz controllers where ARGoS
has them (``set_wheels``, ``gotoc``, ``goto``, ``gotop``, ``set_leds``, ``pose``,
``proximity``, ``wheels``, ``debug.print``); docs/SIM_API.md lists every name.
"""
from __future__ import annotations

import math

import numpy as np

from buzzpy.numeric import f32
from buzzpy.sim import sensors
from buzzpy.sim.robots import WHEELBASE_M, RobotKind
from buzzpy.vm.native import expect_number
from buzzpy.vm.values import Table, to_text

SOFT_TURN_RAD = 0.1          # below this heading error, gotoc drives straight
HARD_TURN_RAD = math.pi / 2  # above it, gotoc turns on the spot
SENSOR_GLOBALS = ("pose", "wheels", "proximity", "ultrasound", "radiation", "beacon", "lidar")
KEYS = ("position", "orientation", "x", "y", "z", "yaw", "pitch", "roll", "value", "angle", "distance",
        "left", "right", "detected", "intensity", "print")


class Actuators:
    """What a robot's script last asked its body to do."""

    __slots__ = ("left_cms", "right_cms", "leds", "debug", "stopped", "max_cms")

    def __init__(self, max_speed_mps: float):
        self.left_cms = 0.0
        self.right_cms = 0.0
        self.leds = (0, 0, 0)
        self.debug = ""
        self.stopped = False
        self.max_cms = max_speed_mps * 100.0

    def set_wheels(self, left: float, right: float) -> None:
        m = self.max_cms
        self.left_cms = max(-m, min(m, float(left)))
        self.right_cms = max(-m, min(m, float(right)))

    def head_towards(self, x: float, y: float) -> None:
        """Differential-drive steering toward a vector in the robot's frame (length = speed, cm/s)."""
        speed = min(math.hypot(x, y), self.max_cms)
        angle = math.atan2(y, x)
        a = abs(angle)
        if a <= SOFT_TURN_RAD:
            inner = outer = speed
        elif a <= HARD_TURN_RAD:
            inner, outer = speed * (1.0 - (a - SOFT_TURN_RAD) / (HARD_TURN_RAD - SOFT_TURN_RAD)), speed
        else:
            inner, outer = -speed, speed
        if angle > 0:
            self.set_wheels(inner, outer)   # turning left: the left wheel is the inner one
        else:
            self.set_wheels(outer, inner)

    def motion(self) -> tuple[float, float]:
        """(forward m/s, turn rad/s) of the wheel speeds."""
        if self.stopped:
            return 0.0, 0.0
        v = (self.left_cms + self.right_cms) / 200.0
        w = (self.right_cms - self.left_cms) / 100.0 / WHEELBASE_M
        return v, w


def install(vm, kind: RobotKind, act: Actuators, params: dict, log) -> None:
    """Register a robot's natives and its constant globals."""
    for key in KEYS:
        vm.strings.register(key)

    def set_wheels(vm_, args):
        act.set_wheels(expect_number(args[1]), expect_number(args[2]))

    def gotoc(vm_, args):
        act.head_towards(expect_number(args[1]), expect_number(args[2]))

    def gotop(vm_, args):
        linear, angle = expect_number(args[1]), expect_number(args[2])
        act.head_towards(linear * math.cos(angle), linear * math.sin(angle))

    def set_leds(vm_, args):
        act.leds = tuple(int(expect_number(a)) for a in args[1:4])

    def debug_print(vm_, args):
        act.debug = "".join(to_text(a) for a in args[1:])
        log(f"debug: {act.debug}")

    def stop(vm_, args):
        act.stopped = True
        act.set_wheels(0, 0)

    for name, fn in (("set_wheels", set_wheels), ("gotoc", gotoc), ("goto", gotoc), ("gotop", gotop),
                     ("set_leds", set_leds), ("stop", stop)):
        vm.register(name, fn, raw=True)   # each returns None: nil to Buzz
    vm.strings.register("debug")
    vm.globals["debug"] = vm.table_of_natives([("print", debug_print)])
    vm.set_global("robot_type", kind.name)
    for name, value in params.items():
        vm.set_global(name, value)


def ranger_rows(distances: np.ndarray, window_m: float, proximity: bool) -> list[tuple[list, list | None]]:
    """Every robot's ranger readings as float32 Python lists: (distances, values or None).

    Converting the whole [N, R] array at once costs about as much as converting one
    robot's row, and this runs every step."""
    d32 = distances.astype(np.float32).tolist()
    if not proximity:
        return [(row, None) for row in d32]
    # ARGoS-style value: 0 when nothing is near, rising to 1 at contact
    values = np.minimum(np.maximum(1.0 - distances / window_m, 0.0), 1.0).astype(np.float32).tolist()
    return list(zip(d32, values))


def _ranges(rows: tuple[list, list | None], angles: list[float]) -> Table:
    """A 0-indexed table of {angle, distance (m, absent when nothing is in range)[, value]}."""
    distances, values = rows
    inf = math.inf
    if values is None:
        entries = [Table({"angle": a, "distance": dist}) if dist != inf else Table({"angle": a})
                   for a, dist in zip(angles, distances)]
    else:
        entries = [Table({"angle": a, "distance": dist, "value": v}) if dist != inf else Table({"angle": a, "value": v})
                   for a, dist, v in zip(angles, distances, values)]
    return Table(dict(enumerate(entries)))


IR_ANGLES = np.asarray(sensors.IR.angles, dtype=np.float32).tolist()
US_ANGLES = np.asarray(sensors.ULTRASOUND.angles, dtype=np.float32).tolist()


def publish(vm, kind: RobotKind, act: Actuators, readings: dict) -> None:
    """Refresh the robot's sensor globals from this step's readings (as ``World.readings``
    gives them: the ranger tables are built from the ``*_rows`` lists)."""
    g = vm.globals
    if "pose" in readings:
        x, y, yaw = readings["pose"]
        yaw = math.remainder(yaw, 2 * math.pi)
        orientation = Table({"yaw": f32(yaw), "pitch": 0.0, "roll": 0.0})
        if kind.has("positioning"):
            g["pose"] = Table({"position": Table({"x": f32(x), "y": f32(y), "z": 0.0}), "orientation": orientation})
        elif kind.has("compass"):
            g["pose"] = Table({"orientation": orientation})
    if "wheels" in readings:
        g["wheels"] = Table({"left": f32(act.left_cms), "right": f32(act.right_cms)})
    if "proximity" in readings:
        g["proximity"] = _ranges(readings["proximity_rows"], IR_ANGLES)
    if "ultrasound" in readings:
        g["ultrasound"] = _ranges(readings["ultrasound_rows"], US_ANGLES)
    if "radiation" in readings:
        detected, intensity = readings["radiation"]
        g["radiation"] = Table({"detected": 1 if detected else 0, "intensity": f32(intensity)})
    if "beacon" in readings:
        g["beacon"] = f32(readings["beacon"])
    if "lidar" in readings:
        scan = np.minimum(readings["lidar"], kind.lidar_range_m).astype(np.float32).tolist()
        g["lidar"] = Table(dict(enumerate(scan)))
