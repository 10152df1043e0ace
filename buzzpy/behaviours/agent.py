"""The radiation-cleanup mission's natives for one robot, bound to that robot's devices.

``scripts/mission.bzz`` decides what to do; these natives only do it. A ``MissionAgent``
is made per robot from its ``buzzpy.devices.Devices`` and nothing else, so it can use
only what that robot carries: a worker has rangers, a compass, radiation, the home
beacon, wheel odometry and its neighbours' range and bearing (``neighbors.poses``);
a guide also its position, its lidar and the map built from it. The simulator and the
hardware host make agents the same way (research/MISSION.md §1, §3, §4).

Worker natives: ``sgba_explore()``, ``sgba_home()``, ``seek_target()``,
``seek_neighbor(rid, stop_cm)``, ``follow(rid, stop_cm[, speed_mps])``, ``hold()``.
Guide natives: ``explore()``, ``go_home()``, ``approach_home()``, ``go_to(x, y[, speed])``,
``seek_target()``, ``target_estimate()``, ``forget_target()``, ``follow(rid, stop_cm[, speed_mps])``,
``hold()``, ``explored()``. ``follow`` integrates the robot's own wheel odometry (its
displacement each step, in its own frame): a worker never sees its position.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass, field, replace
from typing import Protocol

from buzzpy.behaviours.give_way import GiveWayParams, give_way
from buzzpy.behaviours.seeking import RadiationSeeker, toward
from buzzpy.behaviours.sgba import FORWARD, SGBA, Params as SGBAParams, fuse, wrap
from buzzpy.behaviours.trail import TrailFollower
from buzzpy.devices import Devices
from buzzpy.numeric import f32
from buzzpy.vm.native import expect_int, expect_number
from buzzpy.vm.values import Table

WORKER_DEVICES = ("proximity", "ultrasound", "radiation", "beacon", "compass", "odometry")
# A script that names any of these is a mission script: its hosts give it an agent.
DETOUR_AFTER_ROUNDS = 4   # a follower that backed off this often without passing a crumb ...
DETOUR_S = 5.0            # ... goes round the obstacle for this long (seek_neighbor too),
ROBOT_IN_THE_WAY_M = 0.4  # unless a robot this near (centre to centre) is what holds it up,
DETOUR_PARENT_M = 1.5     # or its parent is this near (a chain closing up, not one left behind);
DETOUR_GAIN_M = 0.3       # out of the parent's hearing, until this much nearer the crumb it chased
DETOUR_MAX_S = 60.0       # or for this long at most (then the other way round, next time)

MISSION_NATIVES = ("sgba_explore", "sgba_home", "explore", "go_home", "seek_target", "seek_neighbor", "follow", "retrace",
                   "target_estimate")
GUIDE_DEVICES = WORKER_DEVICES + ("positioning", "lidar")


@dataclass(frozen=True)
class MissionConfig:
    """What a robot is told about the mission before it starts (a scenario, or robot.toml)."""

    role: str                      # "guide" or "worker"
    rid: int
    n_guides: int
    n_workers: int
    n_targets: int = 1
    arena_size_m: float = 30.0     # a guide's map covers this square
    home: tuple[float, float] = (0.0, 0.0)   # in the guides' positioning frame
    seed: int = 0
    max_speed_mps: float = 0.75
    detection_range_m: float = 5.0     # a trilaterated fix farther than this from a reading is wrong
    home_radius_m: float = 2.0         # guides waiting at home edge on toward it until this close
    home_sight_m: float = 3.0          # homing ends this close to home, in plain view
    give_way: GiveWayParams = field(default_factory=GiveWayParams)


class GuidePeers(Protocol):
    """Other guides within radio range, over the guides' own channel (not Buzz's)."""

    def goals(self, rid: int) -> list[tuple[float, float]]:
        """The frontier goals other guides in range are heading for."""


class NoPeers:
    """A guide alone (or a host with no guide channel): nobody else's goals to avoid."""

    def goals(self, rid: int) -> list[tuple[float, float]]:
        return []


def uses_mission(program) -> bool:
    """Whether a program calls the mission's natives (their names are among its strings)."""
    strings = set(program.strings)
    return any(name in strings for name in MISSION_NATIVES)


def neighbour_poses(vm) -> Table | None:
    """The robot's ``neighbors.poses`` table (robot id -> {distance cm, azimuth, elevation})."""
    nb = vm.globals.get("neighbors")
    poses = nb.d.get("poses") if isinstance(nb, Table) else None
    return poses if isinstance(poses, Table) else None


class MissionAgent:
    """One robot's mission behaviours: natives for its VM, and ``sense()`` once per step."""

    def __init__(self, config: MissionConfig, devices: Devices, peers: GuidePeers | None = None):
        devices.need(*(GUIDE_DEVICES if config.role == "guide" else WORKER_DEVICES))
        self.config = config
        self.devices = devices
        self.give_way_closed_up = replace(config.give_way, radius_m=config.give_way.zone_radius_m)   # in a zone, or closed up
        self.peers = peers or NoPeers()
        self.seeker = RadiationSeeker(rng=random.Random(config.seed * 7919 + config.rid))
        self.follower = SGBA(preferred_rad=0.0, params=SGBAParams(   # bug-style steering toward a neighbour
            ref_m=0.25, ahead_m=0.3, leave_clear_m=0.45, speed_mps=0.4, yield_m=0.0, stall_s=math.inf))
        self.trail = TrailFollower()          # following a parent along its way (chains)
        self.approach: list | None = None      # [best distance, when, bug mode until]
        self.detour_until = -math.inf           # following: going round what stands between it and the trail ...
        self.detour_from = -math.inf            # ... lost: until nearer the crumb than this (-inf: for its time)
        self.forgotten = False                 # between rounds: the last source's readings are ignored
        self.best_reading: tuple[float, float, float] | None = None   # (intensity, x, y)
        self.ranges_to_source: list[tuple[float, float, float]] = []  # (x, y, distance)
        # target_estimate()'s latest answer for the first source this guide found (the place a
        # chain is led to, refined on the way home), for metrics; kept once a new round begins
        self.source_estimate: tuple[float, float] | None = None
        self.estimate_kept = False
        self.explorer = None
        self.sgba = None
        if config.role == "guide":
            from buzzpy.behaviours.explorer import Explorer, Params as ExplorerParams  # numpy: guides only
            angle = 2 * math.pi * config.rid / max(config.n_guides, 1) + math.pi / 4
            self.explorer = Explorer(config.arena_size_m, config.home, angle, ExplorerParams(
                speed_mps=min(0.6, config.max_speed_mps)))
        else:
            k = config.rid - config.n_guides
            self.sgba = SGBA(preferred_rad=2 * math.pi * k / max(config.n_workers, 1) + 0.3)

    # ------------------------------------------------------------ the VM side
    def install(self, vm) -> None:
        """Set the mission's globals and register this robot's natives."""
        c = self.config
        vm.set_global("n_guides", c.n_guides)
        vm.set_global("n_workers", c.n_workers)
        vm.set_global("n_targets", c.n_targets)
        for name, fn in self.natives().items():
            vm.register(name, fn, raw=True)

    def natives(self) -> dict:
        natives = {"hold": self._hold, "seek_target": self._seek_target, "seek_neighbor": self._seek_neighbor,
                   "follow": self._follow, "retrace": self._retrace}
        if self.config.role == "guide":
            natives.update({"explore": self._explore, "go_to": self._go_to, "go_home": self._go_home,
                            "explored": self._explored, "target_estimate": self._target_estimate,
                            "forget_target": self._forget_target, "approach_home": self._approach_home})
        else:
            natives.update({"sgba_explore": self._sgba_explore, "sgba_home": self._sgba_home})
        return natives

    # ------------------------------------------------------------ every step, before step()
    def sense(self) -> None:
        """Integrate odometry; guides also keep their radiation readings and map their scan."""
        d = self.devices
        moved = d.odometry.motion()
        if moved is not None:
            forward, left, turn = moved
            odo = self.trail.odometry
            odo.advance(forward, left, odo.yaw + turn)
        if self.explorer is None:
            return
        detected, intensity = d.radiation.read()
        if detected and not self.forgotten:
            x, y, _ = d.positioning.pose()
            if self.best_reading is None or intensity > self.best_reading[0]:
                self.best_reading = (intensity, x, y)
            if intensity > 0:   # intensity 1 / (1 + d^2): the distance to the source
                samples = self.ranges_to_source
                if not samples or math.hypot(x - samples[-1][0], y - samples[-1][1]) > 0.3:
                    samples.append((x, y, math.sqrt(max(1.0 / intensity - 1.0, 0.0))))
        if d.lidar.fresh():
            x, y, yaw = d.positioning.pose()
            self.explorer.observe(x, y, yaw, d.lidar.mapping_scan(), d.lidar.range_m)

    # ------------------------------------------------------------ helpers
    def _ranges(self):
        d = self.devices
        return fuse(d.proximity.distances(), d.ultrasound.distances())

    def _near(self) -> list[float]:
        return [min(x, 9.0) for x in self.devices.proximity.distances()]

    def _drive(self, v: float, w: float) -> None:
        self.devices.wheels.drive(v, w)

    def _neighbour(self, vm, rid: int) -> tuple[float, float] | None:
        poses = neighbour_poses(vm)
        entry = poses.d.get(rid) if poses is not None else None
        if not isinstance(entry, Table):
            return None
        return entry.d["distance"] / 100.0, entry.d["azimuth"]

    def _around(self, vm) -> list[tuple[float, float]]:
        """Every neighbour heard this step as (distance m, azimuth rad)."""
        poses = neighbour_poses(vm)
        return [(e.d["distance"] / 100.0, e.d["azimuth"]) for e in poses.d.values()
                if isinstance(e, Table)] if poses is not None else []

    def _make_way(self, vm, spacing_m: float = math.inf) -> None:
        """Stay put, but edge away from a neighbour that comes too close (give way); in a
        radiation zone, or when keeping closer to its parent than the give-way distance
        (``spacing_m``: a chain closed up behind its arrived leader), only from one closer
        than a closed-up chain's spacing: else each member would edge away from the
        follower closed up behind it, and the crowd would creep on."""
        closed_up = spacing_m < self.config.give_way.radius_m or self.devices.radiation.read()[0]
        params = self.give_way_closed_up if closed_up else self.config.give_way
        self._drive(*give_way(self._around(vm), self._near(), params))

    def _sighted(self, vm, args):
        """(rid, stop m, distance m, azimuth) of the neighbour named by (rid, stop_cm),
        or None, having stopped the wheels, when it is not heard."""
        other, stop_cm = expect_int(args[1]), expect_number(args[2]) if len(args) > 2 else 60.0
        seen = self._neighbour(vm, other)
        if seen is None:
            self._drive(0.0, 0.0)
            return None
        return other, stop_cm / 100.0, seen[0], seen[1]

    # ------------------------------------------------------------ natives of every robot
    def _hold(self, vm, args):
        """Stay put (giving way); ``hold(rid)`` also keeps neighbour ``rid``'s trail, as
        ``follow`` does: a chain member waiting for the robot behind it sees its parent go on
        round a corner, and chased the crumb beyond the corner across a maze wall once it
        moved on (60 m maze, seed 5: the chain broke there, 2 of 10 workers reached the source)."""
        if len(args) > 1 and args[1] is not None:
            rid = expect_int(args[1])
            seen = self._neighbour(vm, rid)
            if seen is not None:
                self.trail.observe(rid, *seen)
        self._make_way(vm)
        return None

    def _seek_target(self, vm, args):
        self.forgotten = False
        _, intensity = self.devices.radiation.read()
        v, w, close = self.seeker.step(float(intensity), self._ranges(), self.devices.clock.dt_s)
        self._drive(v, w)
        return 1 if close else 0

    def _seek_neighbor(self, vm, args):
        """Go toward neighbour ``rid`` until ``stop_cm`` from it, around obstacles
        (SGBA with the neighbour's bearing as its heading); returns the distance in cm."""
        target = self._sighted(vm, args)
        if target is None:
            return None
        _, stop, distance, azimuth = target
        if distance <= stop:
            self._drive(0.0, 0.0)
            return f32(distance * 100.0)
        # head straight for it; only after 2 s without getting closer go round obstacles
        now = self.devices.clock.now()
        if self.approach is None:
            self.approach = [distance, now, -1.0]
        best, since, bug_until = self.approach
        if distance < best - 0.05:
            self.approach = [distance, now, bug_until]
        elif now - since > 2.0 and now > bug_until:
            self.approach = [distance, now, now + DETOUR_S]
            self.follower.state = FORWARD
        if now < self.approach[2]:
            v, w = self._steer_round(azimuth)
            v *= min(1.0, (distance - stop) / 0.5 + 0.3)
        else:
            v, w = toward(distance, azimuth, self._ranges(), stop)
        self._drive(v, w)
        return f32(distance * 100.0)

    def _follow(self, vm, args):
        """Keep ``stop_cm`` behind neighbour ``rid`` along the way it went (breadcrumbs
        in this robot's odometry frame), at up to ``speed_mps`` if given and not nil (the
        trail's own top speed if not); returns the distance in cm, nil if out of sight."""
        target = self._sighted(vm, args)
        if target is None:
            return None
        other, stop, distance, azimuth = target
        speed = _optional_speed(args)
        self.trail.observe(other, distance, azimuth)
        if distance <= stop:
            self._make_way(vm, stop)    # close enough: wait, out of the parent's way
        else:
            self._drive(*self._along_trail(vm, distance, azimuth, stop, speed))
        return f32(distance * 100.0)

    def _along_trail(self, vm, distance: float, azimuth: float, stop: float, speed: float | None) -> tuple[float, float]:
        """The trail's command toward a parent heard ``distance`` m away, or a detour."""
        return self._round_or_along(vm, distance, False,
                                    lambda: self.trail.step(distance, self._ranges(), stop, azimuth, speed))

    def _round_or_along(self, vm, parent_m: float, lost: bool, trail_command) -> tuple[float, float]:
        """``trail_command()``; but when backing off has not got the robot past the crumb it
        chases ``DETOUR_AFTER_ROUNDS`` times (about 16 s pinned), go round what is in the way,
        bug-style toward that crumb, for ``DETOUR_S``. Parents are heard through walls, so
        a chain's first crumbs may lie beyond a building: on the street map Boston_0 with
        10 guides, the first worker of the chain drove into the building between it and
        its leader and pressed there, and the chain never left. Only a follower falling
        behind goes round, and only a wall: held up by another robot, or near its parent
        (a chain closing up at the target), it waits. (Going round after 2 s without
        getting nearer, or also near the parent, made the acceptance sweep's chains 3 to
        5 % slower: stalls behind robots are common and pass by themselves; after two
        backings-off, mazes were 6 % slower, their followers pinned at wall ends only
        briefly.)

        A follower ``lost`` (out of its parent's hearing, retracing the trail) goes round
        until ``DETOUR_GAIN_M`` nearer the crumb, ``DETOUR_MAX_S`` at most, then the other
        way round the next time: on a 60 m maze (seed 1) three workers on the far side of a
        thin wall from their guide, its end 4 m away, pressed into a corner of it for the rest
        of the mission, their trail 0.6 m beyond it. (Detours of up to 60 s also while the
        parent is heard took a 30 m maze chain's worker up to 8 m astray, and the chain
        behind it with it.)"""
        trail, now = self.trail, self.devices.clock.now()
        detouring = now < self.detour_until
        # where the crumb lies before the trail's step; only looked up when it can matter (a
        # step adds at most one backing-off)
        crumb = trail.chased() if detouring or trail.stuck_rounds >= DETOUR_AFTER_ROUNDS - 1 else None
        if detouring and crumb is not None and crumb[0] >= self.detour_from - DETOUR_GAIN_M:
            return self._steer_round(crumb[1])
        if self.detour_until > -math.inf:
            if self.detour_from > -math.inf and now >= self.detour_until:
                self.follower.reverse_next = True       # lost, and no nearer that way: the other, next time
            self.detour_until, self.detour_from = -math.inf, -math.inf
            trail.restart_progress()
        command = trail_command()
        if (trail.stuck_rounds >= DETOUR_AFTER_ROUNDS and crumb is not None and parent_m > DETOUR_PARENT_M
                and not self._robot_toward(vm, crumb[1])):
            self.detour_until = now + (DETOUR_MAX_S if lost else DETOUR_S)
            self.detour_from = crumb[0] if lost else -math.inf
            self.follower.state = FORWARD
        return command

    def _steer_round(self, bearing: float) -> tuple[float, float]:
        """Bug-style steering (SGBA's wall following) toward ``bearing`` in the robot's frame."""
        yaw = self.devices.compass.heading()
        self.follower.wanted = wrap(yaw + bearing)
        return self.follower.step(self._ranges(), yaw, self.devices.clock.dt_s)

    def _robot_toward(self, vm, bearing: float) -> bool:
        """A neighbour close by in about that direction (robot frame)."""
        return any(d < ROBOT_IN_THE_WAY_M and abs(wrap(azimuth - bearing)) < math.pi / 3
                   for d, azimuth in self._around(vm))

    def _retrace(self, vm, args):
        """Out of the parent's hearing: drive along its trail, at up to ``speed_mps`` if given
        and not nil, to where it was last heard; the distance left in cm, nil (stopped) at
        the trail's end or with no trail."""
        left = self.trail.left_m()
        if left is None:
            self._drive(0.0, 0.0)
            return None
        speed = _optional_speed(args, 1)
        # the parent is out of hearing, so not near: a trail through a wall is gone round
        self._drive(*self._round_or_along(vm, math.inf, True, lambda: self.trail.retrace(self._ranges(), speed)[0]))
        return f32(left * 100.0)

    # ------------------------------------------------------------ workers
    def _yield_distance(self, vm) -> float | None:
        poses = neighbour_poses(vm)
        if poses is None:
            return None
        rid = self.config.rid
        ahead = [e.d["distance"] / 100.0 for k, e in poses.d.items() if k < rid and isinstance(e, Table)]
        return min(ahead) if ahead else None

    def _step_sgba(self, vm, outbound: bool) -> None:
        sgba = self.sgba
        if not outbound:
            sgba.go_inbound()
        d = self.devices
        v, w = sgba.step(self._ranges(), d.compass.heading(), d.clock.dt_s, d.beacon.strength(),
                         self._yield_distance(vm))
        self._drive(v, w)

    def _sgba_explore(self, vm, args):
        self._step_sgba(vm, True)
        return vm.new_string(self.sgba.state)

    def _sgba_home(self, vm, args):
        if self.sgba.at_home(self.devices.beacon.strength()):
            self._drive(0.0, 0.0)
            return 1
        self._step_sgba(vm, False)
        return 0

    # ------------------------------------------------------------ guides
    def _go(self, dest, **options) -> bool:
        x, y, yaw = self.devices.positioning.pose()
        v, w, arrived = self.explorer.go_to_step(x, y, yaw, self.devices.clock.now(), dest, self._near(), **options)
        self._drive(v, w)
        return arrived

    def _explore(self, vm, args):
        x, y, yaw = self.devices.positioning.pose()
        ex = self.explorer
        v, w = ex.explore_step(x, y, yaw, self.devices.clock.now(), self._near(), self.peers.goals(self.config.rid))
        self._drive(v, w)
        return 0 if ex.exhausted else 1

    def _go_to(self, vm, args):
        """``go_to(x, y[, speed[, in_sight]])``: with ``in_sight`` true, arriving within the
        goal tolerance also needs no mapped wall in between (a robot heard through a thin maze
        wall is reached on its own side)."""
        dest = (float(expect_number(args[1])), float(expect_number(args[2])))
        in_sight = len(args) > 4 and args[4] not in (None, 0)
        return 1 if self._go(dest, speed_mps=_optional_speed(args), tolerance_needs_sight=in_sight) else 0

    def _go_home(self, vm, args):
        c = self.config
        arrived = self._go(c.home, tolerance_m=c.home_radius_m, sight_m=c.home_sight_m, tolerance_needs_sight=True)
        return 1 if arrived else 0

    def _approach_home(self, vm, args):
        """Edge on toward home while waiting there (quorum, free), so that a guide which
        counted as home from a distance does not block the street for the next one."""
        c = self.config
        self._go(c.home, tolerance_m=c.home_radius_m, stall_arrive_m=0.0, tolerance_needs_sight=True)
        return None     # the wheels are (0, 0) once arrived

    def _explored(self, vm, args):
        return f32(float(self.explorer.grid.known().mean()))

    def _target_estimate(self, vm, args):
        """Where the source is: trilaterated from the distances the intensity gives at the
        places this guide measured it, else where the reading was strongest; nil if never detected."""
        best = self.best_reading
        if best is None:
            return None
        from buzzpy.behaviours.explorer import trilaterate
        x, y = best[1], best[2]
        fix = trilaterate(self.ranges_to_source)
        if fix is not None and math.hypot(fix[0] - x, fix[1] - y) <= self.config.detection_range_m:
            x, y = fix     # a fix farther than the detection range from a reading is wrong
        if not self.estimate_kept:
            self.source_estimate = (x, y)
        for key in ("x", "y"):
            vm.strings.register(key)
        return Table({"x": f32(x), "y": f32(y)})

    def _forget_target(self, vm, args):
        """Start a new round: readings of the last source no longer say where the next one is."""
        self.best_reading = None
        self.ranges_to_source = []
        self.estimate_kept = self.source_estimate is not None
        self.forgotten = True      # until it closes in on a source again (seek_target)
        return None


def _optional_speed(args: list, index: int = 3) -> float | None:
    """A native's optional argument ``index`` (the third by default), a speed in m/s: None
    when absent or nil (the behaviour's own top speed), so that a script can pass a parameter
    that may be unset."""
    return float(expect_number(args[index])) if len(args) > index and args[index] is not None else None
