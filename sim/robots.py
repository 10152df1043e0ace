"""Robot kinds: the Khepera IV body, and what each kind carries and costs.

A kind lists its devices; the simulator computes and publishes only those, so a
script on a worker cannot read a position or a map it would not have (the
paper's workers know proximity and ultrasound ranges, neighbours' range and
bearing, radiation, the home beacon and their own heading).
"""
from __future__ import annotations

from dataclasses import dataclass

from buzzpy.devices import WHEELBASE_M  # noqa: F401 (the body's wheelbase, shared with the hardware host)

RADIUS_M = 0.0704       # Khepera IV base radius

# The names of buzzpy.devices.Devices' fields (range_bearing is the radio: every robot hears its neighbours).
DEVICES = ("proximity", "ultrasound", "radiation", "beacon", "compass", "range_bearing", "positioning", "lidar")


@dataclass(frozen=True)
class RobotKind:
    name: str
    cost: int
    devices: frozenset[str]
    lidar_rays: int = 128
    lidar_range_m: float = 4.0

    def has(self, device: str) -> bool:
        return device in self.devices


WORKER = RobotKind("worker", 1, frozenset({"proximity", "ultrasound", "radiation", "beacon", "compass",
                                           "range_bearing"}))
GUIDE = RobotKind("guide", 3, frozenset(DEVICES))
KINDS = {"worker": WORKER, "guide": GUIDE}
