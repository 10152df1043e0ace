"""A robot's Buzz interface, from its devices: the natives it calls and the globals it reads.

Names follow ARGoS's Buzz controllers where ARGoS has them (``set_wheels``, ``gotoc``,
``goto``, ``gotop``, ``set_leds``, ``pose``, ``proximity``, ``wheels``, ``debug.print``);
docs/SIM_API.md lists every name. The simulator and the hardware host both use this
module, so a script sees the same names, units and table layouts on either.

``install`` registers the actuator natives once; ``publish`` refreshes the sensor
globals before every ``step()``, only those the script names (a host passes that set:
Buzz reads globals only by names compiled into the program).
"""
from __future__ import annotations

import math
from typing import Callable, Iterable

from buzzpy.devices import Devices, DriveCommand
from buzzpy.numeric import f32
from buzzpy.vm.native import expect_number
from buzzpy.vm.values import Table, to_text

SENSOR_GLOBALS = ("pose", "wheels", "proximity", "ultrasound", "radiation", "beacon", "lidar")
# Registered first, in this order: string ids decide the iteration order of tables.
KEYS = ("position", "orientation", "x", "y", "z", "yaw", "pitch", "roll", "value", "angle", "distance",
        "left", "right", "detected", "intensity", "print")


def used_globals(program_strings: Iterable[str]) -> frozenset[str]:
    """The sensor globals a program can read (those whose names it contains)."""
    strings = set(program_strings)
    return frozenset(name for name in SENSOR_GLOBALS if name in strings)


def install(vm, kind_name: str, wheels: DriveCommand, params: dict, log: Callable[[str], None]) -> None:
    """Register a robot's actuator natives and its constant globals."""
    for key in KEYS:
        vm.strings.register(key)

    def set_wheels(vm_, args):
        wheels.set_wheels(expect_number(args[1]), expect_number(args[2]))

    def gotoc(vm_, args):
        wheels.head_towards(expect_number(args[1]), expect_number(args[2]))

    def gotop(vm_, args):
        linear, angle = expect_number(args[1]), expect_number(args[2])
        wheels.head_towards(linear * math.cos(angle), linear * math.sin(angle))

    def set_leds(vm_, args):
        wheels.leds = tuple(int(expect_number(a)) for a in args[1:4])

    def debug_print(vm_, args):
        wheels.debug = "".join(to_text(a) for a in args[1:])
        log(f"debug: {wheels.debug}")

    def stop(vm_, args):
        wheels.halt()

    for name, fn in (("set_wheels", set_wheels), ("gotoc", gotoc), ("goto", gotoc), ("gotop", gotop),
                     ("set_leds", set_leds), ("stop", stop)):
        vm.register(name, fn, raw=True)   # each returns None: nil to Buzz
    vm.strings.register("debug")
    vm.globals["debug"] = vm.table_of_natives([("print", debug_print)])
    vm.set_global("robot_type", kind_name)
    for name, value in params.items():
        vm.set_global(name, value)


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


def publish(vm, devices: Devices, names: frozenset[str]) -> None:
    """Refresh the robot's sensor globals named in ``names`` from its devices."""
    g = vm.globals
    if "pose" in names:
        if devices.positioning is not None:
            x, y, yaw = devices.positioning.pose()
            g["pose"] = Table({"position": Table({"x": f32(x), "y": f32(y), "z": 0.0}),
                               "orientation": _orientation(yaw)})
        elif devices.compass is not None:
            g["pose"] = Table({"orientation": _orientation(devices.compass.heading())})
    if "wheels" in names:
        w = devices.wheels
        g["wheels"] = Table({"left": f32(w.left_cms), "right": f32(w.right_cms)})
    if "proximity" in names and devices.proximity is not None:
        g["proximity"] = _ranges(devices.proximity.buzz_rows(), devices.proximity.angles)
    if "ultrasound" in names and devices.ultrasound is not None:
        g["ultrasound"] = _ranges(devices.ultrasound.buzz_rows(), devices.ultrasound.angles)
    if "radiation" in names and devices.radiation is not None:
        detected, intensity = devices.radiation.read()
        g["radiation"] = Table({"detected": 1 if detected else 0, "intensity": f32(intensity)})
    if "beacon" in names and devices.beacon is not None:
        g["beacon"] = f32(devices.beacon.strength())
    if "lidar" in names and devices.lidar is not None:
        g["lidar"] = Table(dict(enumerate(devices.lidar.buzz_scan())))


def _orientation(yaw: float) -> Table:
    return Table({"yaw": f32(math.remainder(yaw, 2 * math.pi)), "pitch": 0.0, "roll": 0.0})
