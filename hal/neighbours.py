"""Where the neighbours are: range and bearing for the packets a robot hears.

A real robot has no range-and-bearing board, so the hardware host asks a source:

- ``PublishedPoses``: every robot's pose is published on ``buzz/SWARM/pose/RID`` (msgpack
  ``[x m, y m, yaw rad]``), by a positioning system (a motion-capture or UWB server, or the
  simulator in hardware-in-the-loop runs) or by each robot itself (from odometry, or a fixed
  ``--pose`` on a bench); range and bearing follow from the receiver's and the sender's poses.
- ``Detections``: a tag detector on the robot publishes what it sees on
  ``buzz/SWARM/detections/RID`` (msgpack ``{sender: [distance m, bearing rad]}``).

Either way a sender farther than the range limit (10 m by default), or one of which
nothing recent says where it is, is not a neighbour: its packets are not heard.
"""
from __future__ import annotations

import math
import time
from typing import Callable, Protocol

import msgpack

Pose = tuple[float, float, float]


class NeighbourSource(Protocol):
    def update(self) -> None:
        """Take in what arrived since the last step (called once per step)."""

    def geometry(self, receiver: int, sender: int) -> tuple[float, float] | None:
        """(distance cm, azimuth rad in the receiver's frame), or None: not a neighbour."""


def drain(subscriber):
    """Every sample waiting on a channel subscriber, as (key, decoded msgpack or None if malformed)."""
    while True:
        sample = subscriber.try_recv()
        if sample is None:
            return
        yield str(sample.key_expr), _decode(sample.payload.to_bytes())


def _decode(payload: bytes):
    try:
        return msgpack.unpackb(payload, strict_map_key=False)
    except Exception:   # noqa: BLE001 - any malformed payload: dropped, counted by the caller
        return None


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class PublishedPoses:
    def __init__(self, session, swarm: str, range_m: float = 10.0, max_age_s: float = 2.0,
                 clock: Callable[[], float] = time.monotonic):
        import zenoh
        self.session, self.swarm, self.range_m, self.max_age_s, self.clock = session, swarm, range_m, max_age_s, clock
        self.poses: dict[int, tuple[Pose, float]] = {}
        self.malformed = 0
        self._sub = session.declare_subscriber(f"buzz/{swarm}/pose/*", zenoh.handlers.RingChannel(1024))
        self._publishers: dict[int, object] = {}

    def publish(self, rid: int, pose: Pose) -> None:
        """Say where robot ``rid`` is (the robot itself, or a positioning system)."""
        pub = self._publishers.get(rid)
        if pub is None:
            pub = self._publishers[rid] = self.session.declare_publisher(f"buzz/{self.swarm}/pose/{rid}")
        pub.put(msgpack.packb([float(v) for v in pose]))
        self.poses[rid] = (tuple(pose), self.clock())

    def update(self) -> None:
        for key, value in drain(self._sub):
            rid = _rid_of(key)
            if rid is None or not (isinstance(value, list) and len(value) == 3 and all(map(_number, value))):
                self.malformed += 1
                continue
            self.poses[rid] = (tuple(float(v) for v in value), self.clock())

    def pose_of(self, rid: int) -> Pose | None:
        entry = self.poses.get(rid)
        if entry is None or self.clock() - entry[1] > self.max_age_s:
            return None
        return entry[0]

    def geometry(self, receiver: int, sender: int) -> tuple[float, float] | None:
        me, other = self.pose_of(receiver), self.pose_of(sender)
        if me is None or other is None:
            return None
        dx, dy = other[0] - me[0], other[1] - me[1]
        distance = math.hypot(dx, dy)
        if distance > self.range_m:
            return None
        return distance * 100.0, math.remainder(math.atan2(dy, dx) - me[2], 2 * math.pi)

    def close(self) -> None:
        for pub in self._publishers.values():
            pub.undeclare()
        self._sub.undeclare()


class Detections:
    def __init__(self, session, swarm: str, rid: int, range_m: float = 10.0, max_age_s: float = 1.0,
                 clock: Callable[[], float] = time.monotonic):
        import zenoh
        self.range_m, self.max_age_s, self.clock = range_m, max_age_s, clock
        self.seen: dict[int, tuple[float, float, float]] = {}     # sender -> (distance m, bearing, when)
        self.malformed = 0
        self._sub = session.declare_subscriber(f"buzz/{swarm}/detections/{rid}", zenoh.handlers.RingChannel(64))

    def update(self) -> None:
        for _, value in drain(self._sub):
            if not isinstance(value, dict):
                self.malformed += 1
                continue
            now = self.clock()
            for sender, where in value.items():
                if isinstance(sender, int) and isinstance(where, list) and len(where) == 2 and all(map(_number, where)):
                    self.seen[sender] = (float(where[0]), float(where[1]), now)
                else:
                    self.malformed += 1

    def geometry(self, receiver: int, sender: int) -> tuple[float, float] | None:
        entry = self.seen.get(sender)
        if entry is None or self.clock() - entry[2] > self.max_age_s or entry[0] > self.range_m:
            return None
        return entry[0] * 100.0, entry[1]

    def close(self) -> None:
        self._sub.undeclare()


def _rid_of(key: str) -> int | None:
    tail = key.rsplit("/", 1)[-1]
    return int(tail) if tail.isdigit() else None
