"""The host contract: what a robot's devices look like to everything above them.

A host (the simulator, the hardware layer) gives each robot a ``Devices`` with the
devices that robot's kind carries and ``None`` for the rest. Everything above the
devices is shared: ``buzzpy.publish`` turns readings into Buzz globals and wheel
natives into commands, and the mission's natives (``buzzpy.behaviours.agent``) are
bound to one robot's ``Devices`` only. A worker has no ``positioning``, so no code
running for a worker can read its position in the arena: not by convention, by
construction.

Units are SI (metres, radians, counter-clockwise, 0 = the robot's front) except
wheel speeds, which are cm/s as in ARGoS. Readings are read once per control step,
after the host has refreshed them; a device never blocks.

Two kinds of readings: full precision, for the behaviours in Python (``distances``,
``scan``), and the float32 values Buzz stores (``buzz_rows``, ``buzz_scan``), which
a host may compute in bulk for all its robots (the simulator does). ``RangeRingBase``
and ``LidarBase`` derive the float32 ones for hosts that have only the first kind.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, Sequence, runtime_checkable

from buzzpy.numeric import f32_many

WHEELBASE_M = 0.1054      # Khepera IV: distance between the wheels
SOFT_TURN_RAD = 0.1       # below this heading error, gotoc drives straight
HARD_TURN_RAD = math.pi / 2  # above it, gotoc turns on the spot


class DriveCommand:
    """What a robot's script last asked its wheels and LEDs to do (differential drive).

    Every host uses this one class: the simulator reads ``motion()`` into its physics,
    the hardware host sends ``left_cms``/``right_cms`` to its base every step."""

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

    def drive(self, v_mps: float, w_radps: float) -> None:
        """Forward speed (m/s) and turn rate (rad/s) as wheel speeds."""
        half = w_radps * WHEELBASE_M / 2
        self.set_wheels((v_mps - half) * 100.0, (v_mps + half) * 100.0)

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

    def halt(self) -> None:
        """Stop for good (the script's ``stop()``, or a robot whose script failed)."""
        self.stopped = True
        self.set_wheels(0, 0)

    def motion(self) -> tuple[float, float]:
        """(forward m/s, turn rad/s) of the wheel speeds."""
        if self.stopped:
            return 0.0, 0.0
        v = (self.left_cms + self.right_cms) / 200.0
        w = (self.right_cms - self.left_cms) / 100.0 / WHEELBASE_M
        return v, w


@runtime_checkable
class RangeRing(Protocol):
    """A ring of rangers (infrared proximity, ultrasound)."""

    angles: Sequence[float]       # each ranger's direction, float32 values
    max_m: float                  # nothing is reported beyond this

    def distances(self) -> list[float]:
        """Metres per ranger, ``math.inf`` where nothing is in range."""

    def buzz_rows(self) -> tuple[list[float], list[float] | None]:
        """(distances, ARGoS-style values or None) as float32, for the Buzz table."""


class Lidar(Protocol):
    rays: int
    range_m: float

    def scan(self) -> Sequence[float]:
        """Metres per ray over 360 degrees, ray 0 ahead, counter-clockwise; inf for no hit."""

    def mapping_scan(self) -> Sequence[float]:
        """The scan to build a map from (the simulator leaves passing robots out; hardware
        returns ``scan()``)."""

    def fresh(self) -> bool:
        """Whether a new scan came in this step (lidars are slower than the control loop)."""

    def buzz_scan(self) -> list[float]:
        """The scan as float32, clipped to ``range_m``, for the Buzz table."""


class RadiationSensor(Protocol):
    def read(self) -> tuple[bool, float]:
        """(detected, intensity): intensity 1 / (1 + d^2) within detection range, else 0."""


class HomeBeacon(Protocol):
    def strength(self) -> float:
        """The home beacon's signal in |dBm| (lower is closer)."""


class Compass(Protocol):
    def heading(self) -> float:
        """Yaw in radians."""


class Positioning(Protocol):
    def pose(self) -> tuple[float, float, float]:
        """(x m, y m, yaw rad) in the arena's frame: only robots with a positioning system."""


class Odometry(Protocol):
    def motion(self) -> tuple[float, float, float] | None:
        """(forward m, left m, turn rad) since the previous control step, in the robot's
        frame at that step; None before there is a previous step."""


class Clock(Protocol):
    dt_s: float

    def now(self) -> float:
        """Seconds since the mission started."""


@dataclass
class Devices:
    """One robot's devices; ``None`` for what its kind does not carry."""

    wheels: DriveCommand
    clock: Clock
    proximity: RangeRing | None = None
    ultrasound: RangeRing | None = None
    lidar: Lidar | None = None
    radiation: RadiationSensor | None = None
    beacon: HomeBeacon | None = None
    compass: Compass | None = None
    positioning: Positioning | None = None
    odometry: Odometry | None = None

    def need(self, *names: str) -> None:
        """Fail clearly when a behaviour asks for a device this robot does not carry."""
        missing = [n for n in names if getattr(self, n) is None]
        if missing:
            raise ValueError(f"this robot has no {', '.join(missing)}")


# ---------------------------------------------------------------- helpers for hosts
class RangeRingBase:
    """A ranger ring from plain distances; ``buzz_rows`` derived (proximity rings also get
    the ARGoS value: 0 when nothing is near, rising to 1 at contact)."""

    def __init__(self, angles: Sequence[float], max_m: float, with_values: bool):
        self.angles = f32_many(angles)
        self.max_m = max_m
        self.with_values = with_values

    def distances(self) -> list[float]:  # pragma: no cover - hosts override
        raise NotImplementedError

    def buzz_rows(self) -> tuple[list[float], list[float] | None]:
        d = self.distances()
        rows = f32_many(d)
        if not self.with_values:
            return rows, None
        return rows, f32_many([min(max(1.0 - x / self.max_m, 0.0), 1.0) for x in d])


class LidarBase:
    def __init__(self, rays: int, range_m: float):
        self.rays = rays
        self.range_m = range_m

    def scan(self) -> Sequence[float]:  # pragma: no cover - hosts override
        raise NotImplementedError

    def mapping_scan(self) -> Sequence[float]:
        return self.scan()

    def buzz_scan(self) -> list[float]:
        r = self.range_m
        return f32_many([min(d, r) for d in self.scan()])
