"""Per-robot swarm state: swarms joined, what neighbours announced, stigmergies,
listeners and the out-queue. One ``SwarmState`` lives in each VM's extensions."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from buzzpy.swarm.counters import TrafficCounters
from buzzpy.swarm.outqueue import OutQueue

LIST_PERIOD = 10      # steps between swarm-list announcements
MEMBER_TIMEOUT = 50   # steps after which a silent neighbour's memberships are forgotten


def djb2(s: str) -> int:
    h = 5381
    for byte in s.encode("latin-1", "replace"):
        h = (h * 33 + byte) & 0xFFFFFFFF
    return h


def stigmergy_bucket(key: Any) -> int:
    """The reference's stigmergy hash (``buzzobj_hash``) modulo its 10 buckets."""
    if type(key) is int:
        return (key & 0xFFFFFFFF) % 10
    if type(key) is float:
        return (int(key) & 0xFFFFFFFF) % 10 if key == key and abs(key) < 2 ** 63 else 0
    if type(key) is str:
        return djb2(key) % 10
    return id(key) % 10


def newer(a: int, b: int) -> bool:
    """Whether timestamp ``a`` is newer than ``b``. Timestamps are u16 and wrap, so they compare
    as serial numbers (RFC 1982): newer means ahead by less than half the range. A writer that
    wraps past 65535 stays newer, and a forged far-future stamp (65535 on a young key) is older,
    so no single packet can freeze a key: the next local put, one ahead, wins again."""
    d = (a - b) & 0xFFFF
    return 0 < d < 0x8000


@dataclass(slots=True)
class Entry:
    data: Any
    timestamp: int
    robot: int


@dataclass
class Stigmergy:
    id: int
    entries: dict = field(default_factory=dict)
    onconflict: Any = None
    onconflictlost: Any = None

    def ordered(self) -> list[tuple[Any, Entry]]:
        keys = sorted(self.entries, key=stigmergy_bucket)
        return [(k, self.entries[k]) for k in keys]


@dataclass
class Membership:
    swarm_ids: set[int]
    age: int = 0


class SwarmState:
    def __init__(self, robot_id: int):
        self.robot_id = robot_id
        self.swarms: dict[int, int] = {}           # swarm id -> 1 if this robot is a member
        self.members: dict[int, Membership] = {}   # neighbour id -> its announced swarms
        self.stigmergies: dict[int, Stigmergy] = {}
        self.listeners: dict[str, Any] = {}        # topic -> closure
        self.counters = TrafficCounters()
        self.out = OutQueue(self.counters.queued)
        self.list_timer = LIST_PERIOD

    # --------------------------------------------------------- membership
    def set_member(self, swarm_id: int, member: bool) -> None:
        self.swarms[swarm_id] = 1 if member else 0
        if member:
            self.out.swarm_join(swarm_id)
        else:
            self.out.swarm_leave(swarm_id)

    def robot_in(self, rid: int, swarm_id: int) -> bool:
        m = self.members.get(rid)
        return m is not None and swarm_id in m.swarm_ids

    def tick_list_timer(self) -> None:
        """Called once per step before messages go out: announce memberships every 10 steps."""
        if self.list_timer > 0:
            self.list_timer -= 1
        if self.list_timer == 0 and self.swarms:
            self.list_timer = LIST_PERIOD
            self.out.swarm_list([sid for sid, member in self.swarms.items() if member])

    def age_members(self) -> None:
        """Called after each batch of incoming messages: forget silent neighbours."""
        for rid in list(self.members):
            m = self.members[rid]
            m.age += 1
            if m.age > MEMBER_TIMEOUT:
                del self.members[rid]


def swarm_state(vm) -> SwarmState:
    state = vm.extensions.get("swarm")
    if state is None:
        state = vm.extensions["swarm"] = SwarmState(vm.robot_id)
    return state
