"""Per-robot traffic counters a user can read (and the harness prints)."""
from __future__ import annotations

from dataclasses import dataclass, field

from buzzpy.swarm.messages import TYPE_NAMES


def _per_type() -> list[int]:
    return [0] * len(TYPE_NAMES)


@dataclass
class TrafficCounters:
    bytes_sent: int = 0
    bytes_received: int = 0
    packets_sent: int = 0
    packets_received: int = 0
    malformed_packets: int = 0       # undecodable packets, dropped whole
    malformed_messages: int = 0      # well-framed messages with bad contents, dropped
    oversized_packets: int = 0       # longer than the byte budget allows (plus a margin), dropped unread
    repairs: int = 0                 # stigmergy entries re-announced in idle bytes (also in sent)
    queued: list[int] = field(default_factory=_per_type)
    sent: list[int] = field(default_factory=_per_type)
    received: list[int] = field(default_factory=_per_type)
    deferred: list[int] = field(default_factory=_per_type)   # waiting at the end of a step, once per step
    dropped: list[int] = field(default_factory=_per_type)    # could never fit, or could not be encoded

    def by_type(self) -> dict[str, dict[str, int]]:
        return {name: {"queued": self.queued[i], "sent": self.sent[i], "received": self.received[i],
                       "deferred": self.deferred[i], "dropped": self.dropped[i]}
                for i, name in enumerate(TYPE_NAMES)}

    def as_dict(self) -> dict:
        return {"bytes_sent": self.bytes_sent, "bytes_received": self.bytes_received,
                "packets_sent": self.packets_sent, "packets_received": self.packets_received,
                "malformed_packets": self.malformed_packets, "malformed_messages": self.malformed_messages,
                "oversized_packets": self.oversized_packets, "repairs": self.repairs,
                "messages": self.by_type()}

    def add(self, other: "TrafficCounters") -> None:
        for name in ("bytes_sent", "bytes_received", "packets_sent", "packets_received",
                     "malformed_packets", "malformed_messages", "oversized_packets", "repairs"):
            setattr(self, name, getattr(self, name) + getattr(other, name))
        for name in ("queued", "sent", "received", "deferred", "dropped"):
            mine, theirs = getattr(self, name), getattr(other, name)
            for i in range(len(mine)):
                mine[i] += theirs[i]
