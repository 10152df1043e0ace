"""The radiation-cleanup mission in the simulator: agents on simulated devices, the guides'
channel, and the success criteria and metrics (research/MISSION.md §1, §3, §4).

The robots' side lives in ``buzzpy.behaviours.agent``: one ``MissionAgent`` per robot,
bound to that robot's devices (``sim.devices``), exactly as the hardware host binds it
to real ones. What stays here is what only a simulator can do: the guides' map
exchange and goal sharing by true distance (their own radio channel), and the criteria
and metrics, which read the world's ground truth and are never seen by a robot.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from buzzpy.behaviours.agent import MissionAgent, MissionConfig
from buzzpy.behaviours.give_way import GiveWayParams
from buzzpy.sim.arena import way_m
from buzzpy.sim.runner import Outcome

STRATEGIES = ("hierarchical", "egalitarian", "heterogeneous")   # scripts/mission.bzz's params.strategy
# When a run ends with success: "cleaned", the required workers reached every target (the
# mission); "found", every target was within some robot's detection range. The paper's
# measure with several targets is the time to find them (C18), and each target's find time
# is the same whether the run goes on afterwards or not: "found" ends such runs hours sooner.
ENDS_WHEN = ("cleaned", "found")
# What the world must sense every step for the agents (their natives read it).
SENSED = ("pose", "proximity", "ultrasound", "radiation", "beacon", "lidar")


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
    ends_when: str = "cleaned"            # one of ENDS_WHEN

    def __post_init__(self) -> None:
        if self.ends_when not in ENDS_WHEN:
            raise ValueError(f"unknown ends_when {self.ends_when!r}: a mission run ends when every target is "
                             f"{' or '.join(ENDS_WHEN)}")


@dataclass
class Detection:
    time_s: float | None = None
    by: int | None = None


class GuideChannel:
    """The guides' own channel in the simulator: guides within radio range share their goals
    and merge their maps (``exchange_maps``)."""

    def __init__(self, world, agents: dict[int, MissionAgent], params: MissionParams):
        self.world = world
        self.agents = agents
        self.params = params
        self.cells_sent = 0
        self._index: dict[int, int] | None = None

    def _guides(self) -> list[tuple[int, MissionAgent]]:
        return [(rid, a) for rid, a in self.agents.items() if a.explorer is not None]

    def in_range(self, rid_a: int, rid_b: int) -> bool:
        if self._index is None:
            self._index = {r.rid: r.index for r in self.world.robots}
        poses, index = self.world.poses, self._index
        a, b = poses[index[rid_a], :2], poses[index[rid_b], :2]
        return float(np.hypot(*(a - b))) <= self.world.scenario.comm_range_m

    def goals(self, rid: int) -> list[tuple[float, float]]:
        return [a.explorer.goal for other, a in self._guides() if other != rid and a.explorer.goal is not None
                and self.in_range(rid, other)]

    def exchange_maps(self) -> None:
        """Guides within communication range merge their maps."""
        guides = self._guides()
        for k, (rid_a, a) in enumerate(guides):
            for rid_b, b in guides[k + 1:]:
                if not self.in_range(rid_a, rid_b):
                    continue
                la, lb = a.explorer.grid.logodds.ravel(), b.explorer.grid.logodds.ravel()
                differ = np.flatnonzero(la != lb)
                if self.params.map_bandwidth_cells is not None:
                    differ = differ[:self.params.map_bandwidth_cells]
                if len(differ):
                    va, vb = la[differ].copy(), lb[differ].copy()
                    a.explorer.grid.merge(differ, vb)
                    b.explorer.grid.merge(differ, va)
                    self.cells_sent += 2 * len(differ)


class MissionHost:
    """The mission in a World: makes each robot's agent (``natives``), senses for them every
    step (a world hook), and judges the run (criteria and metrics)."""

    def __init__(self, params: MissionParams | None = None):
        self.params = params or MissionParams()
        self.agents: dict[int, MissionAgent] = {}
        self.channel: GuideChannel | None = None
        self.first_detection = Detection()
        self.done_at: dict[int, float] = {}
        self.found_at: dict[int, float] = {}    # per target, when a robot first detected it
        self.most_in_zone: list[int] = []       # per target, the most workers in its zone at once
        self.first_in_state: dict[str, float] = {}   # the script's states, when a robot first was in each
        self.estimator: MissionAgent | None = None   # the first guide to give a place for a source

    # ------------------------------------------------------------ set-up
    def attach(self, world) -> None:
        world.require(SENSED)
        world.hooks.append(self)

    def natives(self, world, r) -> dict:
        """Make robot ``r``'s agent from its own devices and install it in the robot's VM
        (its globals and natives); nothing is left for the world to register."""
        if self.channel is None:
            self.channel = GuideChannel(world, self.agents, self.params)
        s, p = world.scenario, self.params
        config = MissionConfig(role=r.kind.name, rid=r.rid, n_guides=s.guides, n_workers=s.workers,
                               n_targets=len(world.arena.targets), arena_size_m=world.arena.size_m,
                               home=world.arena.home, seed=s.seed, max_speed_mps=s.max_speed_mps,
                               detection_range_m=p.zone_m, home_radius_m=p.home_radius_m,
                               home_sight_m=p.home_sight_m, give_way=p.give_way)
        agent = self.agents[r.rid] = MissionAgent(config, r.devices, self.channel)
        agent.install(r.robot.vm)
        return {}

    # ------------------------------------------------------------ every step
    def before_control(self, world) -> None:
        for r in world.robots:
            agent = self.agents.get(r.rid)     # none when the robots run elsewhere (hardware in the loop)
            if agent is not None:
                agent.sense()
            if self.first_detection.time_s is None and r.devices.radiation.read()[0]:
                self.first_detection = Detection(world.time_s, r.rid)
        if self.channel is not None and world.steps % self.params.map_exchange_every == 0:
            self.channel.exchange_maps()

    def guide_maps(self) -> dict[int, np.ndarray]:
        """Each guide's occupancy grid (log-odds), by robot id: for recordings."""
        return {rid: a.explorer.grid.logodds for rid, a in self.agents.items() if a.explorer is not None}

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
        self._note_found(world)
        counts = self.workers_in_zone(world)
        self.most_in_zone = [max(c, m) for c, m in zip(counts, self.most_in_zone or [0] * len(counts))]
        self._note_states(world)
        for k, c in enumerate(counts):
            if c >= self.params.workers_needed and k not in self.done_at:
                self.done_at[k] = world.time_s
        if counts and len(self.done_at) == len(counts):
            return Outcome("success", "the required workers reached every target")
        if self.params.ends_when == "found" and counts and len(self.found_at) == len(counts):
            return Outcome("success", "every target was found")
        if world.steps >= int(round(world.scenario.time_limit_s * world.scenario.step_hz)) - 10:
            return Outcome("failure", self._failure_reason(world, counts))
        return None

    def _note_found(self, world) -> None:
        """When each target was first within some robot's detection range (to the second):
        the paper's time to find the targets with several of them (C18, Fig. 6 G), which the
        first detection alone cannot give."""
        targets = world.arena.targets
        if len(self.found_at) == len(targets):
            return
        pos = world.poses[:, :2]
        for k, (tx, ty) in enumerate(targets):
            if k not in self.found_at and (np.hypot(pos[:, 0] - tx, pos[:, 1] - ty) <= world.sensing_m).any():
                self.found_at[k] = round(world.time_s, 1)

    def _note_states(self, world) -> None:
        """When some robot was first seen (every second) in each of the script's states: where a
        mission's time goes (search, the finder's way home, the quorum, the chain's walk) is
        read off these. Reading a global changes nothing in the robot; a robot whose VM runs
        elsewhere (hardware in the loop) has none here."""
        for r in world.robots:
            vm = getattr(r.robot, "vm", None)
            state = vm.get_global("state") if vm is not None else None
            if isinstance(state, str) and state not in self.first_in_state:
                self.first_in_state[state] = round(world.time_s, 1)
        if self.estimator is None:
            self.estimator = next((a for a in self.agents.values() if a.source_estimate is not None), None)

    def _estimate_error(self, world) -> float | None:
        """How far from the nearest source lay the place the first guide to find one last gave
        for it (where the chain is led); None when no guide gave one."""
        if self.estimator is None or not world.arena.targets:
            return None
        x, y = self.estimator.source_estimate
        return round(min(math.hypot(x - tx, y - ty) for tx, ty in world.arena.targets), 2)

    def _failure_reason(self, world, counts) -> str:
        if self.first_detection.time_s is None:
            return "no target found"
        if self.params.ends_when == "found":
            return f"timeout: {len(self.found_at)} of {len(counts)} targets found"
        alive = [r for r in world.robots if r.robot.alive]
        if len(alive) < len(world.robots):
            return "robot errors"
        # a chain can reach the zone and drift out of it over hours: say so, it is not the same failure
        now, most = max(counts, default=0), max(self.most_in_zone, default=0)
        reason = f"timeout: {now} of {self.params.workers_needed} workers at the target"
        return reason + (f" ({most} at most, earlier)" if most > now else "")

    def metrics(self, world) -> dict:
        counts = self.workers_in_zone(world)
        first = self.first_detection.time_s
        guides = {rid: a for rid, a in self.agents.items() if a.explorer is not None}
        ways = [way_m(world.arena, world.arena.home, t) for t in world.arena.targets]
        return {"first_detection_s": None if first is None else round(first, 1), "first_detection_by": self.first_detection.by,
                "target_done_s": {k: round(v, 1) for k, v in sorted(self.done_at.items())},
                "target_found_s": dict(sorted(self.found_at.items())),
                "target_way_m": [None if w is None else round(w, 2) for w in ways],
                "first_in_state_s": dict(self.first_in_state),
                "estimate_error_m": self._estimate_error(world),
                "workers_at_targets": counts, "most_workers_at_targets": list(self.most_in_zone),
                "map_cells_exchanged": self.channel.cells_sent if self.channel else 0,
                "guide_map_known": {rid: round(float(a.explorer.grid.known().mean()), 3) for rid, a in guides.items()}}

