"""The simulated world: arena, physics, robots running Buzz, and the step order.

One control step (``World.step``), after ARGoS: act (wheel commands become
velocities), physics substeps, media (last step's packets reach robots in range),
sense (all sensors, vectorised), then control (each robot's Buzz step through
``buzzpy.robot.Robot.control_step``), then the reporters record what happened.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from buzzpy import publish
from buzzpy.bytecode.program import Program
from buzzpy.devices import Devices, DriveCommand
from buzzpy.robot import Robot
from buzzpy.sim import sensors
from buzzpy.sim.arena import Arena
from buzzpy.sim.arenas import build
from buzzpy.sim.comms import RangeMedium
from buzzpy.sim.devices import sim_devices
from buzzpy.sim.faults import FaultInjector
from buzzpy.sim.metrics import CoverageReporter, NeighbourReporter
from buzzpy.sim.physics import Physics
from buzzpy.sim.robots import KINDS, RADIUS_M, RobotKind
from buzzpy.sim.scenario import Scenario
from buzzpy.swarm.counters import TrafficCounters
from buzzpy.swarm.packet import PacketDecoder

LogSink = Callable[[float, int, str], None]   # (time s, robot id, text)


@dataclass
class SimRobot:
    rid: int
    kind: RobotKind
    robot: Robot
    devices: Devices
    index: int
    publish_readings: Callable[[Robot], None] | None = None   # the control step's hook: sensor globals
    error_logged: bool = False
    powered: bool = True     # faults (sim/faults.py): a killed robot runs nothing and sends nothing
    mute: bool = False
    deaf: bool = False

    @property
    def wheels(self) -> DriveCommand:
        return self.devices.wheels


@dataclass
class Trajectories:
    """Reporter: every robot's position each ``every`` steps."""

    every: int = 1
    times: list[float] = field(default_factory=list)
    positions: list[np.ndarray] = field(default_factory=list)

    def record(self, world: "World") -> None:
        if world.steps % self.every == 0:
            self.times.append(world.time_s)
            self.positions.append(world.poses[:, :2].copy())


def random_positions(arena: Arena, n: int, rng: np.random.Generator, clearance_m: float = 0.3) -> list[tuple[float, float]]:
    """Free, reachable spots anywhere in the arena, at least ``clearance_m`` from walls and each other."""
    spots: list[tuple[float, float]] = []
    free = np.argwhere(~arena.grid)
    attempts = 0
    while len(spots) < n and attempts < 100 * n:
        attempts += 1
        iy, ix = free[int(rng.integers(len(free)))]
        x, y = arena.centre_of(int(ix), int(iy))
        ok = all(arena.is_free(x + ox, y + oy) for ox in (-clearance_m, 0, clearance_m)
                 for oy in (-clearance_m, 0, clearance_m))
        if ok and all((x - sx) ** 2 + (y - sy) ** 2 > (2 * clearance_m) ** 2 for sx, sy in spots):
            spots.append((x, y))
    if len(spots) < n:
        raise ValueError(f"no room for {n} robots in the arena")
    return spots


def start_positions(arena: Arena, n: int, spacing_m: float = 0.7) -> list[tuple[float, float]]:
    """Free spots on a square spiral around home, ``spacing_m`` apart, those in plain view
    of home first: in a maze a spot just behind the wall beside home is near as the crow
    flies but a long way round, and a worker parked there loses the chain it must follow."""
    hx, hy = arena.home
    spots, ring = [], 0
    while len(spots) < 4 * n and ring < 200:   # enough candidates to choose the n in view
        cells = [(0, 0)] if ring == 0 else (
            [(dx, -ring) for dx in range(-ring, ring + 1)] + [(ring, dy) for dy in range(-ring + 1, ring + 1)] +
            [(dx, ring) for dx in range(ring - 1, -ring - 1, -1)] + [(-ring, dy) for dy in range(ring - 1, -ring, -1)])
        for dx, dy in cells:
            x, y = hx + dx * spacing_m, hy + dy * spacing_m
            if all(arena.is_free(x + ox, y + oy) for ox in (-RADIUS_M, RADIUS_M) for oy in (-RADIUS_M, RADIUS_M)):
                spots.append((x, y))
        ring += 1
    if len(spots) < n:
        raise ValueError(f"no room for {n} robots around home")
    in_view = sensors.line_of_sight(arena, np.array(spots), np.array([arena.home] * len(spots)))
    ordered = [s for s, seen in zip(spots, in_view) if seen] + [s for s, seen in zip(spots, in_view) if not seen]
    return ordered[:n]


class World:
    def __init__(self, scenario: Scenario, program: Program, log: LogSink | None = None,
                 natives: Callable[["World", SimRobot], dict] | None = None, arena: Arena | None = None):
        self.scenario = scenario
        self.arena = arena or build(scenario.arena)
        self.rng = np.random.default_rng(scenario.seed)
        self.physics = Physics(self.arena, RADIUS_M, scenario.substeps)
        self.medium = RangeMedium(self.arena, scenario.comm_range_m, scenario.comm_loss, scenario.line_of_sight,
                                  np.random.default_rng(scenario.seed + 1), where=lambda: (self.poses, self.rids),
                                  latency=scenario.latency_steps)
        self.lidar_every = max(1, int(round(scenario.step_hz / scenario.lidar_hz)))
        self.decoder = PacketDecoder()
        self.log = log or (lambda t, rid, text: None)
        self.time_s = 0.0
        self.steps = 0
        self.robots: list[SimRobot] = []
        self.previous_poses: np.ndarray | None = None   # before the last step's motion (odometry)
        kinds = [KINDS["guide"]] * scenario.guides + [KINDS["worker"]] * scenario.workers
        if scenario.placement == "random":
            spots = random_positions(self.arena, len(kinds), self.rng)
        else:
            # workers wait at home, guides must get out: guides take the outer spots
            inner = start_positions(self.arena, len(kinds))
            spots = inner[len(kinds) - scenario.guides:] + inner[:len(kinds) - scenario.guides]
        for index, (kind, (x, y)) in enumerate(zip(kinds, spots)):
            yaw = float(self.rng.uniform(-math.pi, math.pi))
            self.physics.add_robot(x, y, yaw)
            self.robots.append(self._make_robot(index, kind, program, natives))
        self.poses = self.physics.poses()
        self.rids = [r.rid for r in self.robots]
        self._carrying: dict[tuple[str, bool], tuple[np.ndarray, list[int]]] = {}
        # each robot's radiation detection range, by its kind
        self.sensing_m = np.array([scenario.guide_sensing_m if r.kind.name == "guide" else scenario.worker_sensing_m
                                  for r in self.robots])
        # Buzz reads globals only by names compiled into the program, so a sensor whose
        # global the script never names need not be published; it is computed only if
        # natives need it too (``require``), and then still not published.
        self.published = publish.used_globals(program.strings)
        self.used = self.published
        self.packets: dict[int, bytes] = {}
        self._scans: np.ndarray | None = None
        self.coverage = CoverageReporter.paper(self)           # the paper's explored area
        self.fine_coverage = CoverageReporter(self)            # 0.5 m cells, robot centres
        self.neighbours = NeighbourReporter(self)
        self.reporters: list = [Trajectories(), self.coverage, self.fine_coverage, self.neighbours]
        # objects with before_control(world): run after sensing, before the robots' steps
        self.faults = FaultInjector(list(scenario.faults), set(self.rids))
        self.hooks: list = [self.faults] if scenario.faults else []
        self._readings = self._sense()
        self.started = False

    def require(self, devices, publish: bool = False) -> None:
        """Compute these devices even if the script never names their globals (natives read
        them); ``publish`` also sets their globals every step (a prompt may name any of them)."""
        self.used = self.used | frozenset(devices)
        if publish:
            self.published = self.published | frozenset(devices)
        self._readings = self._sense()

    def start(self) -> None:
        """Run every robot's top-level code and init(); done by the first step if not before."""
        if self.started:
            return
        self.started = True
        for r in self.robots:
            r.robot.start()
            self._note_error(r)

    @property
    def readings(self) -> list[dict]:
        """This step's sensor readings, by robot index: device name -> reading; the rangers
        also as ``proximity_rows``/``ultrasound_rows``, float32 lists for the Buzz tables."""
        return self._readings

    # ------------------------------------------------------------ set-up
    def _make_robot(self, index: int, kind: RobotKind, program: Program, natives) -> SimRobot:
        rid = index
        output = lambda text, rid=rid: self.log(self.time_s, rid, text)  # noqa: E731
        robot = Robot(rid, program, output=output, budget=self.scenario.budget_bytes,
                      rng_seed=self.scenario.seed * 100_003 + rid, warning=output, decoder=self.decoder)
        wheels = DriveCommand(self.scenario.max_speed_mps)
        sim_robot = SimRobot(rid, kind, robot, sim_devices(self, index, kind, wheels), index)
        devices = sim_robot.devices
        # made once per robot, not every step; reads the sensor globals to publish as they are
        # then (``require`` may add some)
        sim_robot.publish_readings = lambda robot: publish.publish(robot.vm, devices, self.published)
        publish.install(robot.vm, kind.name, wheels, self.scenario.params, output)
        if natives is not None:
            for name, fn in natives(self, sim_robot).items():
                robot.vm.register(name, fn, raw=True)
        return sim_robot

    def _note_error(self, r: SimRobot) -> None:
        if r.robot.error is not None and not r.error_logged:
            r.error_logged = True
            err = r.robot.error
            self.log(self.time_s, r.rid, f"error: {err.one_line()}")

    # ------------------------------------------------------------ stepping
    def step(self) -> None:
        self.start()
        self.advance()
        inboxes = self.medium.receive(self.steps)
        self.decoder.new_step()
        self.perceive()
        self.control(inboxes)
        self.report()

    def advance(self) -> None:
        """Act and move: the wheel commands through the physics, one control period."""
        dt = self.scenario.dt_s
        motion = np.array([r.wheels.motion() for r in self.robots]) if self.robots else np.zeros((0, 2))
        self.physics.drive(motion[:, 0], motion[:, 1], self.poses[:, 2])
        self.physics.advance(dt)
        self.previous_poses = self.poses if self.steps else None
        self.poses = self.physics.poses()
        self.time_s += dt
        self.steps += 1

    def perceive(self) -> None:
        """Every robot's sensors, then the hooks that read them (the mission's agents)."""
        self._readings = self._sense()
        for hook in self.hooks:
            hook.before_control(self)

    def control(self, inboxes: dict) -> None:
        """Every robot's control step (its Buzz ``step()``), and its packet onto the medium."""
        packets: dict[int, bytes] = {}
        publishing = bool(self.published)       # no hook at all when the script reads no sensor global
        for r in self.robots:
            if not r.powered:
                continue
            packet = r.robot.control_step(() if r.deaf else inboxes.get(r.rid, ()),
                                          before_step=r.publish_readings if publishing else None)
            self._note_error(r)
            if not r.robot.alive:
                r.wheels.halt()        # a robot whose script stopped does not drive on
            elif packet is not None and not r.mute:
                packets[r.rid] = packet
        self.packets = packets          # this step's packets, by robot id (what it sent)
        self.medium.transmit(self.steps, packets)

    def report(self) -> None:
        for reporter in self.reporters:
            reporter.record(self)

    def _sense(self) -> list[dict]:
        poses = self.poses
        n = len(poses)
        noise = self.scenario.noise
        near = None     # pairs close enough to block a ranger's rays, found if a ranger is used
        out: list[dict] = [{} for _ in range(n)]
        if "pose" in self.used:
            for k, p in enumerate(poses.tolist()):
                out[k]["pose"] = tuple(p)
        if "wheels" in self.used:
            for k in range(n):
                out[k]["wheels"] = True
        if "pose" in self.used and noise.get("pose_m"):
            jitter = self.rng.normal(0.0, noise["pose_m"], (n, 2))
            for k in range(n):
                x, y, yaw = out[k]["pose"]
                out[k]["pose"] = (x + jitter[k, 0], y + jitter[k, 1], yaw)

        def wanted(device: str) -> np.ndarray:
            return self._carriers(device)[0]

        def fill(device: str, values) -> None:
            for k in self._carriers(device)[1]:
                out[k][device] = values[k] if not isinstance(values, tuple) else (values[0][k], values[1][k])

        def fill_ranger(device: str, spec: sensors.RangerSpec) -> None:
            # only robots this close can block a ray (it starts on the body, at RADIUS_M)
            nonlocal near
            if near is None:
                near = sensors.close_pairs(poses, 2.0 + 2 * RADIUS_M + 0.1)
            close = near[2] <= spec.max_m + 3 * RADIUS_M
            pairs = (near[0][close], near[1][close])
            distances = sensors.rangers(self.arena, poses, spec, RADIUS_M, pairs, self.rng)
            carriers = self._carriers(device)[1]
            for k in carriers:
                out[k][device] = distances[k]
            if device in self.published:     # the same, as float32 lists for the Buzz tables
                rows = ranger_rows(distances, spec.max_m, device == "proximity")
                for k in carriers:
                    out[k][device + "_rows"] = rows[k]

        if wanted("proximity").any():
            fill_ranger("proximity",
                        sensors.RangerSpec(sensors.IR.angles, 0.0, sensors.IR.max_m, noise.get("proximity_m", 0.0)))
        if wanted("ultrasound").any():
            fill_ranger("ultrasound", sensors.RangerSpec(sensors.ULTRASOUND.angles, sensors.ULTRASOUND.min_m,
                                                         sensors.ULTRASOUND.max_m, noise.get("ultrasound_m", 0.0)))
        if wanted("radiation").any():
            fill("radiation", sensors.radiation(poses, self.arena.targets, self.sensing_m))
        if wanted("beacon").any():
            fill("beacon", sensors.beacon(poses, self.arena.home, self.rng, noise_db=noise.get("beacon_db", 0.0)))
        lidar_robots = np.flatnonzero(wanted("lidar"))
        if len(lidar_robots):
            if self._scans is None or self.steps % self.lidar_every == 0:
                self._scans = self._lidar(poses, lidar_robots, self.robots[int(lidar_robots[0])].kind)
            for row, k in enumerate(lidar_robots.tolist()):
                out[k]["lidar"] = self._scans[1][row]
                out[k]["lidar_static"] = self._scans[0][row]
        return out

    def _carriers(self, device: str) -> tuple[np.ndarray, list[int]]:
        """(mask, indices) of the robots that carry ``device``, if the script uses it at all."""
        key = (device, device in self.used)
        found = self._carrying.get(key)
        if found is None:
            mask = np.array([key[1] and r.kind.has(device) for r in self.robots], dtype=bool)
            found = self._carrying[key] = (mask, np.flatnonzero(mask).tolist())
        return found

    def _lidar(self, poses: np.ndarray, who: np.ndarray, kind: RobotKind) -> tuple[np.ndarray, np.ndarray]:
        """(scans of the static world, scans that other robots also block), both [len(who), rays].

        Mapping uses the first: a guide's map keeps walls, not the robots that pass by."""
        angles = poses[who, 2, None] + (2 * math.pi * np.arange(kind.lidar_rays) / kind.lidar_rays)[None, :]
        static = sensors.cast_rays(self.arena, poses[who, :2], angles, RADIUS_M, kind.lidar_range_m)
        d = static
        i, j, _ = sensors.close_pairs(poses, kind.lidar_range_m + 2 * RADIUS_M)
        row_of = np.full(len(poses), -1)          # each scanner's row in the scans, -1 for the others
        row_of[who] = np.arange(len(who))
        keep = row_of[i] >= 0
        if keep.any():
            # other robots block the scan: rows of the scanners first, then every robot as a body
            scanner_rows = row_of[i[keep]]
            bodies = np.vstack([poses[who, :2], poses[:, :2]])
            ray_angles = np.vstack([angles, np.zeros((len(poses), angles.shape[1]))])
            occl = sensors.robot_occlusion(bodies, ray_angles, RADIUS_M, kind.lidar_range_m, RADIUS_M,
                                           (scanner_rows, j[keep] + len(who)))
            d = np.minimum(d, occl[:len(who)])
        noise = self.scenario.noise.get("lidar_m", 0.0)
        if noise:
            jitter = self.rng.normal(0.0, noise, d.shape)
            static, d = static + jitter, d + jitter
        return static, d

    # ------------------------------------------------------------ queries
    def all_stopped(self) -> bool:
        return all(r.wheels.stopped or not r.robot.alive or not r.powered for r in self.robots)

    def traffic(self) -> TrafficCounters:
        total = TrafficCounters()
        for r in self.robots:
            total.add(r.robot.counters)
        return total

    def stop(self) -> None:
        for r in self.robots:
            r.robot.stop()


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
