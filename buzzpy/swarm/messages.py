"""The six Buzz message types, as Python objects (REFERENCE §13.1)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

BROADCAST, SWARM_LIST, VSTIG_PUT, VSTIG_QUERY, SWARM_JOIN, SWARM_LEAVE = range(6)
TYPE_NAMES = ["broadcast", "swarm_list", "vstig_put", "vstig_query", "swarm_join", "swarm_leave"]


@dataclass(slots=True)
class Broadcast:
    topic: str
    value: Any
    kind: int = BROADCAST


@dataclass(slots=True)
class SwarmList:
    swarm_ids: list[int]
    kind: int = SWARM_LIST


@dataclass(slots=True)
class VstigEntryMessage:
    """A PUT or QUERY: a stigmergy entry (data, Lamport timestamp, writer)."""

    kind: int
    vstig_id: int
    key: Any
    data: Any
    timestamp: int
    robot: int


@dataclass(slots=True)
class SwarmJoin:
    swarm_id: int
    kind: int = SWARM_JOIN


@dataclass(slots=True)
class SwarmLeave:
    swarm_id: int
    kind: int = SWARM_LEAVE


Message = Broadcast | SwarmList | VstigEntryMessage | SwarmJoin | SwarmLeave


def newer(a: int, b: int) -> bool:
    """Whether timestamp ``a`` is newer than ``b``. Timestamps are u16 and wrap, so they compare
    as serial numbers (RFC 1982): newer means ahead by less than half the range. A writer that
    wraps past 65535 stays newer, and a forged far-future stamp (65535 on a young key) is older,
    so no single packet can freeze a key: the next local put, one ahead, wins again."""
    d = (a - b) & 0xFFFF
    return 0 < d < 0x8000
