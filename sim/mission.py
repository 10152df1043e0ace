"""The radiation-cleanup mission's host side: natives for the behaviours, the guides'
map exchange, and the success criteria (research/MISSION.md §1, §3, §4).

``scripts/mission.bzz`` decides what to do; these natives only do it. Each robot uses
only what its kind has: workers get ranges, heading, radiation, the beacon and
neighbours; guides also their pose, lidar scans and the map built from them.

Worker natives: ``sgba_explore()``, ``sgba_home()``, ``seek_target()``,
``seek_neighbor(rid, stop_cm)``, ``follow(rid, stop_cm)``, ``hold()``.
Guide natives: ``explore()``, ``go_home()``, ``approach_home()``, ``go_to(x, y[, speed])``,
``seek_target()``, ``target_estimate()``, ``forget_target()``, ``follow(rid, stop_cm)``,
``hold()``, ``explored()``. ``follow`` uses the robot's wheel odometry (its own
displacement each step, in its own frame), which the host integrates from the
simulated motion: a worker never sees its position in the arena.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass, field

import numpy as np

from buzzpy.behaviours.explorer import Explorer, Params as ExplorerParams
from buzzpy.behaviours.give_way import GiveWayParams, give_way
from buzzpy.behaviours.seeking import RadiationSeeker, toward
from buzzpy.behaviours.sgba import FORWARD, SGBA, Params as SGBAParams, fuse, wrap
from buzzpy.behaviours.trail import TrailFollower
from buzzpy.sim.runner import Outcome
from buzzpy.vm.native import expect_int, expect_number
from buzzpy.vm.values import Table

DEVICES = ("pose", "proximity", "ultrasound", "radiation", "beacon", "lidar")


@dataclass
class MissionParams:
    workers_needed: int = 10
    zone_m: float = 5.0
    # Home is where the workers wait: never behind a mapped wall (in a maze the wall beside
    # home would leave a guide on the far side of it from its chain).
    home_radius_m: float = 2.0            # guides waiting at home edge on toward it until this close
    home_sight_m: float = 3.0             # homing ends this close to home, in plain view
    map_exchange_every: int = 10          # steps between map merges of guides in range
    map_bandwidth_cells: int | None = None  # cells per exchange, None = unlimited (as in the paper)
    give_way: GiveWayParams = field(default_factory=GiveWayParams)  # robots holding still make way


@dataclass
class Detection:
    time_s: float | None = None
    by: int | None = None


class MissionHost:
    """Owns the per-robot behaviours and plugs into the World (natives, hook, criteria)."""

    def __init__(self, params: MissionParams | None = None):
        self.params = params or MissionParams()
        self.sgba: dict[int, SGBA] = {}
        self.explorers: dict[int, Explorer] = {}
        self.seekers: dict[int, RadiationSeeker] = {}
        self.followers: dict[int, SGBA] = {}   # bug-style steering toward a neighbour, round obstacles
        self.trails: dict[int, TrailFollower] = {}   # following a parent along its way (chains)
        self._last_poses = None
        self.forgotten: set[int] = set()        # guides between rounds: the last source's readings are ignored
        self.approach: dict[int, list] = {}    # per robot: [best distance, when, bug mode until]
        self.first_detection = Detection()
        self.best_reading: dict[int, tuple[float, float, float]] = {}   # guide -> (intensity, x, y)
        self.ranges_to_source: dict[int, list[tuple[float, float, float]]] = {}  # guide -> [(x, y, d)]
        self.done_at: dict[int, float] = {}
        self.map_cells_sent = 0

    # ------------------------------------------------------------ set-up
    def attach(self, world) -> None:
        world.require(DEVICES)
        world.hooks.append(self)

    def natives(self, world, r) -> dict:
        rid, idx = r.rid, r.index
        self.seekers[rid] = RadiationSeeker(rng=random.Random(world.scenario.seed * 7919 + rid))
        self.followers[rid] = SGBA(preferred_rad=0.0, params=SGBAParams(
            ref_m=0.25, ahead_m=0.3, leave_clear_m=0.45, speed_mps=0.4, yield_m=0.0))
        n_guides = world.scenario.guides
        if r.kind.name == "guide":
            angle = 2 * math.pi * rid / max(n_guides, 1) + math.pi / 4
            self.explorers[rid] = Explorer(world.arena.size_m, world.arena.home, angle, ExplorerParams(
                speed_mps=min(0.6, world.scenario.max_speed_mps)))
        else:
            k = rid - n_guides
            n_workers = max(world.scenario.workers, 1)
            self.sgba[rid] = SGBA(preferred_rad=2 * math.pi * k / n_workers + 0.3)
        act = r.act
        dt = world.scenario.dt_s
        r.robot.vm.set_global("n_guides", n_guides)
        r.robot.vm.set_global("n_workers", world.scenario.workers)
        r.robot.vm.set_global("n_targets", len(world.arena.targets))

        def reading():
            return world.readings[idx]

        def ranges():
            rd = reading()
            return fuse(rd["proximity"].tolist(), rd["ultrasound"].tolist())

        def near():
            return np.minimum(reading()["proximity"], 9.0).tolist()

        def drive(v: float, w: float) -> None:
            from buzzpy.sim.robots import WHEELBASE_M
            half = w * WHEELBASE_M / 2
            act.set_wheels((v - half) * 100.0, (v + half) * 100.0)

        def neighbour(vm, rid_) -> tuple[float, float] | None:
            poses = neighbour_poses(vm)
            entry = poses.d.get(rid_) if poses is not None else None
            if not isinstance(entry, Table):
                return None
            return entry.d["distance"] / 100.0, entry.d["azimuth"]

        def make_way(vm) -> None:
            """Stay put, but edge away from a neighbour that comes too close (give way)."""
            poses = neighbour_poses(vm)
            around = [(e.d["distance"] / 100.0, e.d["azimuth"]) for e in poses.d.values()
                      if isinstance(e, Table)] if poses is not None else []
            drive(*give_way(around, near(), self.params.give_way))

        def hold(vm, args):
            make_way(vm)
            return None

        def seek_target(vm, args):
            self.forgotten.discard(rid)
            rd = reading()
            _, intensity = rd["radiation"]
            v, w, close = self.seekers[rid].step(float(intensity), ranges(), dt)
            drive(v, w)
            return 1 if close else 0

        def sighted(vm, args):
            """(rid, stop m, distance m, azimuth) of the neighbour named by (rid, stop_cm),
            or None, having stopped the wheels, when it is not heard."""
            other, stop_cm = expect_int(args[1]), expect_number(args[2]) if len(args) > 2 else 60.0
            seen = neighbour(vm, other)
            if seen is None:
                drive(0.0, 0.0)
                return None
            return other, stop_cm / 100.0, seen[0], seen[1]

        def seek_neighbor(vm, args):
            """Go toward neighbour ``rid`` until ``stop_cm`` from it, around obstacles
            (SGBA with the neighbour's bearing as its heading); returns the distance in cm."""
            target = sighted(vm, args)
            if target is None:
                return None
            _, stop, distance, azimuth = target
            if distance <= stop:
                drive(0.0, 0.0)
                return distance * 100.0
            yaw = reading()["pose"][2]
            bug = self.followers[rid]
            bug.wanted = wrap(yaw + azimuth)
            # head straight for it; only after 2 s without getting closer go round obstacles (5 s)
            now = world.time_s
            best, since, bug_until = self.approach.setdefault(rid, [distance, now, -1.0])
            if distance < best - 0.05:
                self.approach[rid] = [distance, now, bug_until]
            elif now - since > 2.0 and now > bug_until:
                self.approach[rid] = [distance, now, now + 5.0]
                bug.state = FORWARD
            if now < self.approach[rid][2]:
                v, w = bug.step(ranges(), yaw, dt)
                v *= min(1.0, (distance - stop) / 0.5 + 0.3)
            else:
                v, w = toward(distance, azimuth, ranges(), stop)
            drive(v, w)
            return distance * 100.0

        trail = self.trails[rid] = TrailFollower()

        def follow(vm, args):
            """Keep ``stop_cm`` behind neighbour ``rid`` along the way it went (breadcrumbs
            in this robot's odometry frame); returns the distance in cm, nil if out of sight."""
            target = sighted(vm, args)
            if target is None:
                return None
            other, stop, distance, azimuth = target
            trail.observe(other, distance, azimuth)
            if distance <= stop:
                make_way(vm)    # close enough: wait, out of the parent's way
            else:
                drive(*trail.step(distance, ranges(), stop, azimuth))
            return distance * 100.0

        natives = {"hold": hold, "seek_target": seek_target, "seek_neighbor": seek_neighbor, "follow": follow}
        if r.kind.name == "guide":
            natives.update(self._guide_natives(world, r, reading, near, drive))
        else:
            natives.update(self._worker_natives(world, r, reading, ranges, drive))
        return natives

    def _worker_natives(self, world, r, reading, ranges, drive) -> dict:
        sgba, dt = self.sgba[r.rid], world.scenario.dt_s

        def yield_distance(vm) -> float | None:
            poses = neighbour_poses(vm)
            if poses is None:
                return None
            ahead = [e.d["distance"] / 100.0 for k, e in poses.d.items() if k < r.rid and isinstance(e, Table)]
            return min(ahead) if ahead else None

        def step_sgba(vm, outbound: bool):
            if not outbound:
                sgba.go_inbound()
            rd = reading()
            yaw = rd["pose"][2]
            v, w = sgba.step(ranges(), yaw, dt, float(rd["beacon"]), yield_distance(vm))
            drive(v, w)

        def sgba_explore(vm, args):
            step_sgba(vm, True)
            return vm.new_string(sgba.state)

        def sgba_home(vm, args):
            if sgba.at_home(float(reading()["beacon"])):
                drive(0.0, 0.0)
                return 1
            step_sgba(vm, False)
            return 0

        return {"sgba_explore": sgba_explore, "sgba_home": sgba_home}

    def _guide_natives(self, world, r, reading, near, drive) -> dict:
        ex = self.explorers[r.rid]

        def pose():
            x, y, yaw = reading()["pose"]
            return x, y, yaw

        def others():
            return [e.goal for rid, e in self.explorers.items() if rid != r.rid and e.goal is not None
                    and self._in_range(world, r.index, rid)]

        def explore(vm, args):
            x, y, yaw = pose()
            v, w = ex.explore_step(x, y, yaw, world.time_s, near(), others())
            drive(v, w)
            return 0 if ex.exhausted else 1

        def go_to(vm, args):
            x, y, yaw = pose()
            dest = (float(expect_number(args[1])), float(expect_number(args[2])))
            speed = float(expect_number(args[3])) if len(args) > 3 else None
            v, w, arrived = ex.go_to_step(x, y, yaw, world.time_s, dest, near(), speed)
            drive(v, w)
            return 1 if arrived else 0

        def go_home(vm, args):
            x, y, yaw = pose()
            v, w, arrived = ex.go_to_step(x, y, yaw, world.time_s, world.arena.home, near(),
                                          tolerance_m=self.params.home_radius_m, sight_m=self.params.home_sight_m,
                                          tolerance_needs_sight=True)
            drive(v, w)
            return 1 if arrived else 0

        def approach_home(vm, args):
            """Edge on toward home while waiting there (quorum, free), so that a guide which
            counted as home from a distance does not block the street for the next one."""
            x, y, yaw = pose()
            v, w, arrived = ex.go_to_step(x, y, yaw, world.time_s, world.arena.home, near(),
                                          tolerance_m=self.params.home_radius_m, stall_arrive_m=0.0,
                                          tolerance_needs_sight=True)
            drive(v, w)           # (0, 0) once arrived
            return None

        def explored(vm, args):
            return float(ex.grid.known().mean())

        def target_estimate(vm, args):
            """Where the source is: trilaterated from the distances the intensity gives at the
            places this guide measured it, else where the reading was strongest; nil if never detected."""
            best = self.best_reading.get(r.rid)
            if best is None:
                return None
            x, y = best[1], best[2]
            fix = trilaterate(self.ranges_to_source.get(r.rid, []))
            if fix is not None and math.hypot(fix[0] - x, fix[1] - y) <= self.params.zone_m:
                x, y = fix     # a fix farther than the detection range from a reading is wrong
            for key in ("x", "y"):
                vm.strings.register(key)
            return Table({"x": float(np.float32(x)), "y": float(np.float32(y))})

        def forget_target(vm, args):
            """Start a new round: readings of the last source no longer say where the next one is."""
            self.best_reading.pop(r.rid, None)
            self.ranges_to_source.pop(r.rid, None)
            self.forgotten.add(r.rid)      # until it closes in on a source again (seek_target)
            return None

        return {"explore": explore, "go_to": go_to, "go_home": go_home, "explored": explored,
                "target_estimate": target_estimate, "forget_target": forget_target,
                "approach_home": approach_home}

    # ------------------------------------------------------------ every step
    def _in_range(self, world, index: int, other_rid: int) -> bool:
        other = next(r.index for r in world.robots if r.rid == other_rid)
        a, b = world.poses[index, :2], world.poses[other, :2]
        return float(np.hypot(*(a - b))) <= world.scenario.comm_range_m

    def _odometry(self, world) -> None:
        """Wheel odometry: each robot's displacement this step, in its own frame."""
        previous = self._last_poses
        self._last_poses = world.poses.copy()
        if previous is None:
            return
        for r in world.robots:
            trail = self.trails.get(r.rid)
            if trail is None:
                continue
            x0, y0, yaw0 = previous[r.index]
            x1, y1, yaw1 = self._last_poses[r.index]
            c, s = math.cos(yaw0), math.sin(yaw0)
            dx, dy = x1 - x0, y1 - y0
            trail.odometry.advance(c * dx + s * dy, -s * dx + c * dy, trail.odometry.yaw + wrap(yaw1 - yaw0))

    def before_control(self, world) -> None:
        self._odometry(world)
        for r, rd in zip(world.robots, world.readings):
            detected, intensity = rd.get("radiation", (False, 0.0))
            if detected and self.first_detection.time_s is None:
                self.first_detection = Detection(world.time_s, r.rid)
            if detected and r.rid in self.explorers and r.rid not in self.forgotten:
                x, y, _ = rd["pose"]
                best = self.best_reading.get(r.rid)
                if best is None or intensity > best[0]:
                    self.best_reading[r.rid] = (float(intensity), x, y)
                if intensity > 0:   # intensity 1 / (1 + d^2): the distance to the source
                    samples = self.ranges_to_source.setdefault(r.rid, [])
                    if not samples or math.hypot(x - samples[-1][0], y - samples[-1][1]) > 0.3:
                        samples.append((x, y, math.sqrt(max(1.0 / intensity - 1.0, 0.0))))
        lidar_fresh = world.steps % max(1, int(round(world.scenario.step_hz / world.scenario.lidar_hz))) == 0
        for r in world.robots:
            ex = self.explorers.get(r.rid)
            if ex is not None and (lidar_fresh or world.steps == 1):
                x, y, yaw = world.readings[r.index]["pose"]
                ex.observe(x, y, yaw, world.readings[r.index]["lidar_static"], r.kind.lidar_range_m)
        if world.steps % self.params.map_exchange_every == 0:
            self._exchange_maps(world)

    def _exchange_maps(self, world) -> None:
        """Guides within communication range merge their maps (their own channel, not Buzz's)."""
        guides = [r for r in world.robots if r.rid in self.explorers]
        for a_i, a in enumerate(guides):
            for b in guides[a_i + 1:]:
                if not self._in_range(world, a.index, b.rid):
                    continue
                ea, eb = self.explorers[a.rid], self.explorers[b.rid]
                la, lb = ea.grid.logodds.ravel(), eb.grid.logodds.ravel()
                differ = np.flatnonzero(la != lb)
                if self.params.map_bandwidth_cells is not None:
                    differ = differ[:self.params.map_bandwidth_cells]
                if len(differ):
                    va, vb = la[differ].copy(), lb[differ].copy()
                    ea.grid.merge(differ, vb)
                    eb.grid.merge(differ, va)
                    self.map_cells_sent += 2 * len(differ)

    # ------------------------------------------------------------ criteria
    def workers_in_zone(self, world) -> list[int]:
        pos = world.poses[:, :2]
        is_worker = np.array([r.kind.name == "worker" for r in world.robots])
        counts = []
        for tx, ty in world.arena.targets:
            d = np.hypot(pos[:, 0] - tx, pos[:, 1] - ty)
            counts.append(int(((d <= self.params.zone_m) & is_worker).sum()))
        return counts

    def check(self, world) -> Outcome | None:
        if world.steps % 10:
            return None
        counts = self.workers_in_zone(world)
        for k, c in enumerate(counts):
            if c >= self.params.workers_needed and k not in self.done_at:
                self.done_at[k] = world.time_s
        if counts and len(self.done_at) == len(counts):
            return Outcome("success", "the required workers reached every target")
        if world.steps >= int(round(world.scenario.time_limit_s * world.scenario.step_hz)) - 10:
            return Outcome("failure", self._failure_reason(world, counts))
        return None

    def _failure_reason(self, world, counts) -> str:
        if self.first_detection.time_s is None:
            return "no target found"
        alive = [r for r in world.robots if r.robot.alive]
        if len(alive) < len(world.robots):
            return "robot errors"
        best = max(counts) if counts else 0
        return f"timeout: {best} of {self.params.workers_needed} workers at the target"

    def metrics(self, world) -> dict:
        counts = self.workers_in_zone(world)
        first = self.first_detection.time_s
        return {"first_detection_s": None if first is None else round(first, 1), "first_detection_by": self.first_detection.by,
                "target_done_s": {k: round(v, 1) for k, v in sorted(self.done_at.items())},
                "workers_at_targets": counts, "map_cells_exchanged": self.map_cells_sent,
                "guide_map_known": {rid: round(float(e.grid.known().mean()), 3) for rid, e in self.explorers.items()}}


def neighbour_poses(vm) -> Table | None:
    """The robot's ``neighbors.poses`` table (robot id -> {distance cm, azimuth, elevation})."""
    nb = vm.globals.get("neighbors")
    poses = nb.d.get("poses") if isinstance(nb, Table) else None
    return poses if isinstance(poses, Table) else None


def trilaterate(samples: list[tuple[float, float, float]]) -> tuple[float, float] | None:
    """The point whose distances to the sample positions best match the measured ones
    (linear least squares), or None with too few or too collinear samples."""
    if len(samples) < 3:
        return None
    pts = np.array(samples[-60:])
    x0, y0, d0 = pts[0]
    a = 2 * (pts[1:, :2] - pts[0, :2])
    b = (pts[1:, 0] ** 2 - x0 ** 2) + (pts[1:, 1] ** 2 - y0 ** 2) - (pts[1:, 2] ** 2 - d0 ** 2)
    if np.linalg.matrix_rank(a, tol=0.2) < 2:
        return None
    solution, *_ = np.linalg.lstsq(a, b, rcond=None)
    return float(solution[0]), float(solution[1])
