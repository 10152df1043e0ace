"""Devices whose drivers publish over Zenoh instead of the serial base.

A radiation detector, a UWB home beacon, a compass or a lidar runs its own driver (or, in
hardware-in-the-loop runs, the simulator stands in for it) and publishes its readings on
``buzz/SWARM/sensors/RID`` as a msgpack map, any subset of::

    {"radiation": [detected, intensity], "beacon": dBm, "yaw": rad,
     "lidar": [m, ...], "lidar_seq": n}

The robot's host keeps the newest of each (``SensorFeed.update`` once per step) and gives
them to the VM through the protocols of ``buzzpy.devices``. Positioning (where the robot
has it) reads the robot's own entry of the published poses (``hal.neighbours``).
"""
from __future__ import annotations

import math

from buzzpy.devices import LidarBase
from buzzpy.hal.neighbours import _number, drain


class SensorFeed:
    def __init__(self, session, swarm: str, rid: int):
        import zenoh
        self.values: dict = {}
        self.malformed = 0
        self._sub = session.declare_subscriber(f"buzz/{swarm}/sensors/{rid}", zenoh.handlers.RingChannel(16))

    def update(self) -> None:
        for _, value in drain(self._sub):
            if not isinstance(value, dict) or not all(isinstance(k, str) for k in value):
                self.malformed += 1
                continue
            self.values.update(value)

    def close(self) -> None:
        self._sub.undeclare()


class FeedRadiation:
    def __init__(self, feed: SensorFeed):
        self.feed = feed

    def read(self) -> tuple[bool, float]:
        value = self.feed.values.get("radiation")
        if isinstance(value, list) and len(value) == 2 and _number(value[1]):
            return bool(value[0]), float(value[1])
        return False, 0.0


class FeedBeacon:
    def __init__(self, feed: SensorFeed):
        self.feed = feed

    def strength(self) -> float:
        value = self.feed.values.get("beacon")
        return float(value) if _number(value) else math.inf


class FeedCompass:
    def __init__(self, feed: SensorFeed, fallback=None):
        self.feed, self.fallback = feed, fallback   # fallback: the heading integrated from odometry

    def heading(self) -> float:
        value = self.feed.values.get("yaw")
        if _number(value):
            return float(value)
        return self.fallback.heading if self.fallback is not None else 0.0


class FeedLidar(LidarBase):
    def __init__(self, feed: SensorFeed, rays: int = 128, range_m: float = 4.0):
        super().__init__(rays, range_m)
        self.feed = feed
        self._seen_seq = None
        self._fresh = False

    def step(self) -> None:
        """Once per step: is the scan new?"""
        seq = self.feed.values.get("lidar_seq")
        self._fresh = seq is not None and seq != self._seen_seq
        self._seen_seq = seq

    def scan(self):
        value = self.feed.values.get("lidar")
        if isinstance(value, list) and len(value) == self.rays and all(
                isinstance(v, (int, float)) and v == v for v in value):     # inf: nothing hit
            return [float(v) for v in value]
        return [math.inf] * self.rays

    def fresh(self) -> bool:
        return self._fresh


class TopicPositioning:
    """The robot's own pose, as the positioning system publishes it."""

    def __init__(self, poses, rid: int):
        self.poses, self.rid = poses, rid

    def pose(self) -> tuple[float, float, float]:
        return self.poses.pose_of(self.rid) or (math.nan, math.nan, 0.0)
