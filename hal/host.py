"""The robot host: one Buzz VM on a real robot, at the control rate, over Zenoh and serial.

Each step, in the swarm runtime's order (``buzzpy.robot``): read the base and the sensor
feeds, take the packets heard since the last step (``hal.zenoh_medium``), process the
messages, publish the sensor globals, run ``step()``, send the wheel command to the base and
one packet (within the byte budget) to the swarm. A step that runs past its period is
counted and logged, and the loop keeps its rate (it does not try to catch up). SIGINT or
SIGTERM ends the loop: ``destroy()``, wheels stopped, session closed.

The host imports neither the compiler nor numpy: a robot's computer runs a precompiled
``.bo`` with only the ``[hal]`` extra installed (guides' mapping natives need numpy).
"""
from __future__ import annotations

import math
import signal
import time
from dataclasses import dataclass
from typing import Callable

from buzzpy import publish
from buzzpy.behaviours.agent import MissionAgent, MissionConfig, uses_mission
from buzzpy.devices import Devices, DriveCommand
from buzzpy.robot import Robot
from buzzpy.hal.config import RobotConfig
from buzzpy.hal.neighbours import Detections, PublishedPoses
from buzzpy.hal.serial_base import BaseOdometry, BaseRangers, SerialBase
from buzzpy.hal.zenoh_devices import FeedBeacon, FeedCompass, FeedLidar, FeedRadiation, SensorFeed, TopicPositioning
from buzzpy.hal.zenoh_medium import ZenohMedium, open_session


class HostClock:
    def __init__(self, dt_s: float):
        self.dt_s = dt_s
        self.started = time.monotonic()

    def now(self) -> float:
        return time.monotonic() - self.started


class StillOdometry:
    heading = 0.0

    def advance(self) -> None:
        pass

    def motion(self):
        return (0.0, 0.0, 0.0)


class OwnPose:
    """This robot's pose as it knows it: fixed, or integrated from odometry from a start."""

    def __init__(self, start: tuple[float, float, float], odometry):
        self.x, self.y, self.yaw = start
        self.odometry = odometry

    def advance(self) -> None:
        moved = self.odometry.motion()
        if moved:
            forward, left, turn = moved
            c, s = math.cos(self.yaw), math.sin(self.yaw)
            self.x += c * forward - s * left
            self.y += s * forward + c * left
            self.yaw = math.remainder(self.yaw + turn, 2 * math.pi)

    def pose(self) -> tuple[float, float, float]:
        return self.x, self.y, self.yaw


@dataclass
class HostStats:
    steps: int = 0
    overruns: int = 0
    worst_step_s: float = 0.0


class RobotHost:
    def __init__(self, config: RobotConfig, program, output: Callable[[str], None] = print,
                 session=None):
        self.config = config
        self.output = output
        self.stats = HostStats()
        self.running = True
        rid = config.id
        self._own_session = session is None
        self.session = session or open_session(config.zenoh)
        nb = config.neighbours
        self.poses = PublishedPoses(self.session, config.swarm, config.range_m)
        source = (Detections(self.session, config.swarm, rid, config.range_m)
                  if nb.get("source", "poses") == "detections" else self.poses)
        self.medium = ZenohMedium(self.session, config.swarm, source, config.key(), config.accepted_ids(),
                                  config.budget_bytes)
        self.feed = SensorFeed(self.session, config.swarm, rid)
        port = config.base.get("port", "none")
        self.base = None if port in (None, "none") else SerialBase(port, config.base.get("timeout_s", 0.5),
                                                                    config.base.get("baudrate", 115200))
        self.devices = self._devices()
        self.pose_mode = nb.get("pose", "odometry")
        self.own_pose = OwnPose(tuple(float(v) for v in nb.get("start", (0.0, 0.0, 0.0))),
                                self.devices.odometry if self.pose_mode == "odometry" else StillOdometry())
        self.robot = Robot(rid, program, output=self._log, budget=config.budget_bytes, warning=self._log)
        vm = self.robot.vm
        publish.install(vm, config.kind, self.devices.wheels, config.params, self._log)
        self.agent = None
        if uses_mission(program):
            self.agent = MissionAgent(self._mission_config(), self.devices)
            self.agent.install(vm)
        self.names = publish.used_globals(program.strings)
        self.base_was_lost = False
        self.waiting = False       # for the positioning system (robots that have positioning)

    # ------------------------------------------------------------ set-up
    def _devices(self):
        c = self.config
        wheels = DriveCommand(c.max_speed_mps)
        odometry = (BaseOdometry(self.base, float(c.neighbours.get("start", (0, 0, 0))[2]))
                    if self.base is not None else StillOdometry())
        guide = c.kind == "guide"
        return Devices(   # without a base (a bench test) the rangers see nothing
            wheels=wheels, clock=HostClock(1.0 / c.rate_hz), proximity=BaseRangers(self.base, False),
            ultrasound=BaseRangers(self.base, True), radiation=FeedRadiation(self.feed),
            beacon=FeedBeacon(self.feed), compass=FeedCompass(self.feed, odometry), odometry=odometry,
            positioning=TopicPositioning(self.poses, c.id) if guide else None,
            lidar=FeedLidar(self.feed) if guide else None)

    def _mission_config(self) -> MissionConfig:
        m, c = self.config.mission, self.config
        return MissionConfig(role=c.kind, rid=c.id, n_guides=int(m.get("n_guides", 1)),
                             n_workers=int(m.get("n_workers", 1)), n_targets=int(m.get("n_targets", 1)),
                             arena_size_m=float(m.get("arena_size_m", 30.0)),
                             home=tuple(m.get("home", (0.0, 0.0))), seed=int(m.get("seed", 0)),
                             max_speed_mps=c.max_speed_mps)

    def _log(self, text: str) -> None:
        self.output(f"[step {self.stats.steps}] robot {self.config.id}: {text}")

    # ------------------------------------------------------------ running
    def start(self) -> None:
        self.robot.start()
        self._note_error()

    def step(self) -> None:
        """One control step."""
        self.stats.steps += 1
        if self.base is not None:
            self.base.poll()
            if self.base.lost != self.base_was_lost:
                self.base_was_lost = self.base.lost
                self._log("base silent: rangers report nothing" if self.base.lost else "base back")
        self.feed.update()
        self.devices.odometry.advance()
        if isinstance(self.devices.lidar, FeedLidar):
            self.devices.lidar.step()
        if self.pose_mode != "positioning":
            self.own_pose.advance()
            self.poses.publish(self.config.id, self.own_pose.pose())
        inbox = self.medium.receive(self.stats.steps).get(self.config.id, [])
        if self.devices.positioning is not None and self.poses.pose_of(self.config.id) is None:
            if not self.waiting:
                self.waiting = True
                self._log("waiting for the positioning system")
            if self.base is not None:
                self.base.send_wheels(0.0, 0.0)
            return          # a robot that needs its position does not move without it
        if self.waiting:
            self.waiting = False
            self._log("positioning received")
        if self.agent is not None and self.robot.alive:
            self.agent.sense()
        packet = self.robot.control_step(
            inbox, before_step=lambda r: publish.publish(r.vm, self.devices, self.names))
        self._note_error()
        wheels = self.devices.wheels
        if not self.robot.alive:
            wheels.halt()           # a robot whose script stopped does not drive on
        if self.base is not None:
            self.base.send_wheels(wheels.left_cms, wheels.right_cms)
        if packet is not None:
            self.medium.transmit(self.stats.steps, {self.config.id: packet})

    def _note_error(self) -> None:
        err = self.robot.error
        if err is not None and not getattr(self, "_error_logged", False):
            self._error_logged = True
            self._log(f"error: {err.one_line()}")

    def run(self, steps: int | None = None) -> HostStats:
        """Run at the control rate until ``steps`` steps, a signal or ``stop_soon()``."""
        period = 1.0 / self.config.rate_hz
        previous = {sig: signal.signal(sig, self._on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            self.start()
            deadline = time.monotonic()
            while self.running and (steps is None or self.stats.steps < steps):
                began = time.monotonic()
                self.step()
                took = time.monotonic() - began
                self.stats.worst_step_s = max(self.stats.worst_step_s, took)
                deadline += period
                now = time.monotonic()
                if now > deadline:
                    self.stats.overruns += 1
                    if self.stats.overruns <= 10 or self.stats.overruns % 100 == 0:
                        self._log(f"step overran its period: {took * 1000:.1f} ms of {period * 1000:.0f} ms "
                                  f"({self.stats.overruns} so far)")
                    deadline = now          # keep the rate from here; no burst to catch up
                else:
                    time.sleep(deadline - now)
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            self.close()
        return self.stats

    def _on_signal(self, signum, frame) -> None:
        self.running = False

    def stop_soon(self) -> None:
        self.running = False

    def close(self) -> None:
        """``destroy()``, wheels stopped, Zenoh closed."""
        self.robot.stop()
        self.devices.wheels.halt()
        if self.base is not None:
            self.base.close()
        self.medium.close()
        self.feed.close()
        self.poses.close()
        if self._own_session:
            self.session.close()

    def summary(self) -> list[str]:
        s, c = self.stats, self.robot.counters
        lines = [f"robot {self.config.id}: {s.steps} steps, {s.overruns} overran, worst {s.worst_step_s * 1000:.1f} ms; "
                 f"{c.packets_sent} packets sent, {c.packets_received} heard, {c.malformed_packets} malformed",
                 "dropped on arrival: " + (", ".join(f"{k} {v}" for k, v in sorted(self.medium.stats.items())
                                                     if k not in ("received", "accepted")) or "none")]
        if self.base is not None:
            lines.append("base: " + ", ".join(f"{k} {v}" for k, v in self.base.stats().items()))
        return lines
