"""The out-queue: one FIFO per message type, served in strict priority (REFERENCE §13.1-13.2).

Priority: broadcast > swarm list > stigmergy put > stigmergy query > join > leave.
De-duplication: at most one queued stigmergy message per (stigmergy, key), the
newer timestamp winning; a swarm list absorbs queued joins and leaves; a join
cancels a queued leave of the same swarm and vice versa.
"""
from __future__ import annotations

from collections import deque
from typing import Any

from buzzpy.swarm.messages import (BROADCAST, SWARM_JOIN, SWARM_LEAVE, SWARM_LIST, VSTIG_PUT, VSTIG_QUERY,
                                   Broadcast, Message, SwarmJoin, SwarmLeave, SwarmList, VstigEntryMessage, newer)


class OutQueue:
    def __init__(self, queued: list[int] | None = None):
        self.queues: list[deque] = [deque() for _ in range(6)]
        self.queued = queued if queued is not None else [0] * 6  # messages accepted, by type
        self._vstig: dict[tuple[int, Any], VstigEntryMessage] = {}  # int 1 and float 1.0 are one key

    def __len__(self) -> int:
        return sum(len(q) for q in self.queues)

    def is_empty(self) -> bool:
        return not any(self.queues)

    def pop(self, kind: int) -> Message:
        """Take the first message of one type (the packet builder serves the types in order)."""
        msg = self.queues[kind].popleft()
        if kind == VSTIG_PUT or kind == VSTIG_QUERY:
            self._vstig.pop((msg.vstig_id, msg.key), None)
        return msg

    # ------------------------------------------------------------- appends
    def broadcast(self, topic: str, value: Any) -> None:
        self.queues[BROADCAST].append(Broadcast(topic, value))
        self.queued[BROADCAST] += 1

    def vstig(self, msg: VstigEntryMessage) -> bool:
        """Queue a PUT/QUERY unless an equally new one for the same key is queued."""
        slot = (msg.vstig_id, msg.key)
        waiting = self._vstig.get(slot)
        if waiting is not None:
            if not newer(msg.timestamp, waiting.timestamp):
                return False
            self.queues[waiting.kind].remove(waiting)
        self._vstig[slot] = msg
        self.queues[msg.kind].append(msg)
        self.queued[msg.kind] += 1
        return True

    def swarm_list(self, swarm_ids: list[int]) -> None:
        for kind in (SWARM_LIST, SWARM_JOIN, SWARM_LEAVE):
            self.queues[kind].clear()
        self.queues[SWARM_LIST].append(SwarmList(list(swarm_ids)))
        self.queued[SWARM_LIST] += 1

    def swarm_join(self, swarm_id: int) -> None:
        self._membership(swarm_id, joining=True)

    def swarm_leave(self, swarm_id: int) -> None:
        self._membership(swarm_id, joining=False)

    def _membership(self, swarm_id: int, joining: bool) -> None:
        lists = self.queues[SWARM_LIST]
        if lists:
            ids = lists[0].swarm_ids
            if joining and swarm_id not in ids:
                ids.append(swarm_id)
            elif not joining and swarm_id in ids:
                ids.remove(swarm_id)
            return
        mine = self.queues[SWARM_JOIN if joining else SWARM_LEAVE]
        other = self.queues[SWARM_LEAVE if joining else SWARM_JOIN]
        for msg in list(other):
            if msg.swarm_id == swarm_id:
                other.remove(msg)
        if not any(m.swarm_id == swarm_id for m in mine):
            mine.append(SwarmJoin(swarm_id) if joining else SwarmLeave(swarm_id))
            self.queued[SWARM_JOIN if joining else SWARM_LEAVE] += 1
