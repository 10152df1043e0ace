"""A differential-drive base emulated on a pseudo-terminal, speaking ``hal.frames``.

``FakeBase`` opens a pty and answers on its master side; the robot host opens the slave
path (``port``) with pyserial as it would a USB serial port. Each ``service`` call reads the
host's frames (wheel speeds, stop, heartbeat), applies its watchdog (wheels to zero when
the host has been silent past ``timeout_s``), moves its model and sends one SENSORS frame.
Faults on demand: ``garbage`` (probability of random bytes before a frame), ``drop``
(probability of not sending a frame), ``silent_after_s`` (stop sending altogether).

The model is ``Kinematic`` (a unicycle in free space: nothing in range) for ``buzzpy
fake-base``; in hardware-in-the-loop runs the simulator's physics stands behind it.
"""
from __future__ import annotations

import math
import os
import random
import time
import tty
from typing import Protocol

from buzzpy.devices import WHEELBASE_M
from buzzpy.hal import frames


class BaseModel(Protocol):
    def drive(self, left_cms: float, right_cms: float) -> None: ...

    def advance(self, dt_s: float) -> tuple[float, float, float]:
        """Move; returns (forward m, left m, turn rad) in the robot's frame."""

    def ranges(self) -> tuple[list[float], list[float]]:
        """(8 proximity, 5 ultrasound) distances in metres, inf for nothing."""


class Kinematic:
    """Free space: the wheels move the pose exactly, the rangers see nothing."""

    def __init__(self, x: float = 0.0, y: float = 0.0, yaw: float = 0.0):
        self.x, self.y, self.yaw = x, y, yaw
        self.left = self.right = 0.0

    def drive(self, left_cms: float, right_cms: float) -> None:
        self.left, self.right = left_cms, right_cms

    def advance(self, dt_s: float) -> tuple[float, float, float]:
        v = (self.left + self.right) / 200.0
        w = (self.right - self.left) / 100.0 / WHEELBASE_M
        forward, turn = v * dt_s, w * dt_s
        self.x += forward * math.cos(self.yaw + turn / 2)
        self.y += forward * math.sin(self.yaw + turn / 2)
        self.yaw = math.remainder(self.yaw + turn, 2 * math.pi)
        return forward, 0.0, turn

    def ranges(self) -> tuple[list[float], list[float]]:
        return [math.inf] * frames.N_PROXIMITY, [math.inf] * frames.N_ULTRASOUND


class FakeBase:
    def __init__(self, model: BaseModel | None = None, timeout_s: float = 0.5, garbage: float = 0.0,
                 drop: float = 0.0, silent_after_s: float | None = None, seed: int = 0, link: str | None = None):
        self.model = model or Kinematic()
        self.timeout_s, self.garbage, self.drop, self.silent_after_s = timeout_s, garbage, drop, silent_after_s
        self.rng = random.Random(seed)
        self.master, self._slave = os.openpty()
        tty.setraw(self._slave)
        os.set_blocking(self.master, False)
        self.port = os.ttyname(self._slave)
        self.link = link
        if link:
            if os.path.lexists(link):
                os.remove(link)
            os.symlink(self.port, link)
        self.reader = frames.FrameReader()
        self.seq = 0
        self.started = time.monotonic()
        self.last_heard: float | None = None
        self.wheels = (0.0, 0.0)
        self.stopped = False
        self.status = 0
        self.watchdog_stops = 0
        self.frames_sent = 0
        self._last_service: float | None = None

    # ------------------------------------------------------------ one tick
    def service(self, now: float | None = None) -> None:
        """One tick: the host's commands to the model, the model moves, its readings back."""
        now = time.monotonic() if now is None else now
        dt = 0.0 if self._last_service is None else now - self._last_service
        self._last_service = now
        self.model.drive(*self.receive(now))
        odometry = self.model.advance(dt)
        proximity, ultrasound = self.model.ranges()
        self.send(frames.SensorFrame(tuple(proximity), tuple(ultrasound), odometry, self.status), now)

    def receive(self, now: float) -> tuple[float, float]:
        """Read the host's frames and apply the watchdog; the wheel speeds to drive now."""
        self._read(now)
        silent = now - (self.last_heard if self.last_heard is not None else self.started) > self.timeout_s
        self.status = 0
        if silent and self.wheels != (0.0, 0.0):
            self.watchdog_stops += 1
        if silent:
            self.wheels = (0.0, 0.0)
            self.status |= frames.STATUS_WATCHDOG
        if self.stopped:
            self.status |= frames.STATUS_STOPPED
        return (0.0, 0.0) if self.stopped else self.wheels

    def _read(self, now: float) -> None:
        try:
            data = os.read(self.master, 4096)
        except (BlockingIOError, OSError):
            data = b""
        for kind, _, payload in self.reader.feed(data):
            self.last_heard = now
            if kind == frames.WHEELS:
                self.wheels = frames.parse_wheels(payload)
                self.stopped = False
            elif kind == frames.STOP:
                self.wheels, self.stopped = (0.0, 0.0), True

    def send(self, frame: frames.SensorFrame, now: float) -> None:
        if self.silent_after_s is not None and now - self.started > self.silent_after_s:
            return
        if self.drop and self.rng.random() < self.drop:
            self.seq = (self.seq + 1) & 0xFF       # lost on the line: the host sees a gap
            return
        data = frames.encode(frames.SENSORS, self.seq, frames.sensors_payload(frame))
        self.seq = (self.seq + 1) & 0xFF
        if self.garbage and self.rng.random() < self.garbage:
            data = bytes(self.rng.randrange(256) for _ in range(self.rng.randint(1, 24))) + data
        try:
            os.write(self.master, data)
            self.frames_sent += 1
        except (BlockingIOError, OSError):
            pass        # nobody is reading: the frame is lost, as on a real line

    def close(self) -> None:
        for fd in (self.master, self._slave):
            try:
                os.close(fd)
            except OSError:
                pass
        if self.link and os.path.islink(self.link):
            os.remove(self.link)

    def stats(self) -> dict:
        return {**self.reader.stats(), "frames_sent": self.frames_sent, "watchdog_stops": self.watchdog_stops}


def serve(base: FakeBase, rate_hz: float = 20.0, duration_s: float | None = None, running=lambda: True) -> None:
    """Service the base at ``rate_hz`` until ``duration_s`` or ``running()`` is false."""
    period = 1.0 / rate_hz
    end = None if duration_s is None else time.monotonic() + duration_s
    while running() and (end is None or time.monotonic() < end):
        base.service()
        time.sleep(period)
