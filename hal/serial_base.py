"""The host's side of the serial link to a robot's base (``hal.frames`` is the protocol).

``SerialBase`` is polled by the control loop, never by a thread of its own: each step the
host reads what has arrived (``poll``), sends the wheel command (``send_wheels``, which is
also the base's heartbeat) and reads the latest rangers and the odometry since the last
step. A base that stays silent past ``timeout_s`` is *lost*: its rangers then report
nothing and the host says so once; bytes that do not make frames are counted and skipped.
"""
from __future__ import annotations

import math
import time
from typing import Callable

from buzzpy.hal import frames
from buzzpy.devices import RangeRingBase

PROXIMITY_ANGLES = [k * math.pi / 4 for k in range(8)]                      # every 45 degrees
ULTRASOUND_ANGLES = [0.0, math.pi / 4, math.pi / 2, -math.pi / 2, -math.pi / 4]
PROXIMITY_MAX_M, ULTRASOUND_MAX_M = 0.25, 2.0


class SerialBase:
    def __init__(self, port: str, timeout_s: float = 0.5, baudrate: int = 115200,
                 clock: Callable[[], float] = time.monotonic):
        import serial  # pyserial, the [hal] extra
        self.serial = serial.Serial(port, baudrate, timeout=0, write_timeout=0.2)
        self.timeout_s = timeout_s
        self.clock = clock
        self.reader = frames.FrameReader()
        self.seq = 0
        self.latest: frames.SensorFrame | None = None
        self.last_heard: float | None = None
        self.started = clock()
        self.write_errors = 0
        self._odometry = [0.0, 0.0, 0.0]

    # ------------------------------------------------------------ each step
    def poll(self) -> None:
        """Read everything that has arrived; keep the newest rangers, add up the odometry."""
        try:
            data = self.serial.read(self.serial.in_waiting or 0)
        except OSError:
            data = b""
        for kind, _, payload in self.reader.feed(data):
            if kind != frames.SENSORS:
                continue
            frame = frames.parse_sensors(payload)
            self.latest = frame
            self.last_heard = self.clock()
            for k in range(3):
                self._odometry[k] += frame.odometry[k]

    def send_wheels(self, left_cms: float, right_cms: float) -> None:
        self._send(frames.WHEELS, frames.wheels_payload(left_cms, right_cms))

    def stop(self) -> None:
        self._send(frames.STOP)

    def _send(self, kind: int, payload: bytes = b"") -> None:
        try:
            self.serial.write(frames.encode(kind, self.seq, payload))
        except Exception:   # noqa: BLE001 - a vanished or stuck port: counted, the robot goes on
            self.write_errors += 1
        self.seq = (self.seq + 1) & 0xFF

    @property
    def lost(self) -> bool:
        since = self.last_heard if self.last_heard is not None else self.started
        return self.clock() - since > self.timeout_s

    def take_odometry(self) -> tuple[float, float, float]:
        moved, self._odometry = tuple(self._odometry), [0.0, 0.0, 0.0]
        return moved

    def stats(self) -> dict:
        return {**self.reader.stats(), "write_errors": self.write_errors, "lost": self.lost}

    def close(self) -> None:
        try:
            self.stop()
            self.serial.close()
        except Exception:   # noqa: BLE001
            pass


class BaseRangers(RangeRingBase):
    """The base's proximity or ultrasound ring; nothing in range while the base is lost, or
    when there is no base at all (``base=None``: a bench test)."""

    def __init__(self, base: SerialBase | None, ultrasound: bool):
        angles, max_m = (ULTRASOUND_ANGLES, ULTRASOUND_MAX_M) if ultrasound else (PROXIMITY_ANGLES, PROXIMITY_MAX_M)
        super().__init__(angles, max_m, with_values=not ultrasound)
        self.base, self.ultrasound = base, ultrasound

    def distances(self) -> list[float]:
        frame = self.base.latest if self.base is not None else None
        if frame is None or self.base.lost:
            return [math.inf] * len(self.angles)
        return list(frame.ultrasound_m if self.ultrasound else frame.proximity_m)


class BaseOdometry:
    """Wheel odometry from the base's frames: what it moved over the last step (the host
    calls ``advance`` once per step), and the heading integrated from it."""

    def __init__(self, base: SerialBase, heading: float = 0.0):
        self.base = base
        self.heading = heading     # integrated turn: the compass of a robot that has none
        self._last: tuple[float, float, float] | None = None

    def advance(self) -> None:
        self._last = self.base.take_odometry()
        self.heading = math.remainder(self.heading + self._last[2], 2 * math.pi)

    def motion(self) -> tuple[float, float, float] | None:
        return self._last
