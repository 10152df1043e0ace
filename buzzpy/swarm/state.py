"""Per-robot swarm state: swarms joined, what neighbours announced, stigmergies,
listeners and the out-queue. One ``SwarmState`` lives in each VM's extensions."""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Any

from buzzpy.swarm.counters import TrafficCounters
from buzzpy.swarm.messages import VSTIG_PUT, VstigEntryMessage
from buzzpy.swarm.outqueue import OutQueue

LIST_PERIOD = 10      # steps between swarm-list announcements
MEMBER_TIMEOUT = 50   # steps after which a silent neighbour's memberships are forgotten
REPAIRS_PER_STEP = 1  # stigmergy entries re-announced per step, in idle bytes only (0: none)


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
        self._repair_todo: deque = deque()     # (stigmergy id, key) still to re-announce this round
        self.repairs_per_step = REPAIRS_PER_STEP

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

    def repairs(self) -> list:
        """Up to ``repairs_per_step`` stigmergy entries to re-announce this step, round-robin over every
        entry this robot holds. A PUT lost on the air is not resent by anyone, so each robot
        re-announces what it holds in its packets' idle bytes: under loss every entry reaches
        every robot in the end, and nothing queued is ever delayed by it."""
        if not self.stigmergies and not self._repair_todo:
            return []                    # nothing held (most scripts use no stigmergy)
        picked, refilled = [], False
        count = self.repairs_per_step    # 0 turns repair off
        while len(picked) < count:
            if not self._repair_todo:
                if refilled:
                    break
                refilled = True
                self._repair_todo.extend((sid, key) for sid, st in self.stigmergies.items() for key in st.entries)
                continue
            sid, key = self._repair_todo.popleft()
            store = self.stigmergies.get(sid)
            entry = store.entries.get(key) if store is not None else None
            if entry is not None:
                picked.append(VstigEntryMessage(VSTIG_PUT, sid, key, entry.data, entry.timestamp, entry.robot))
        return picked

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
