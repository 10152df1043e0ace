"""Buzz packets over Zenoh: the hardware host's ``buzzpy.media.Medium``.

Each robot is a Zenoh peer. It publishes its packet of each step on
``buzz/SWARM/packet/RID`` and subscribes to ``buzz/SWARM/packet/*``; the subscriber is a
FIFO channel drained by the control loop (no callback thread, so the VM needs no locks
and the process never hangs on exit). Who is a neighbour, and at what range and bearing,
comes from a ``hal.neighbours`` source: a packet from a robot out of range, or of which
nothing says where it is, is not heard.

The payload is an envelope around the Buzz packet::

    0x42 ('B', the version) | flags (1 byte) | sender id (uint32, big-endian) | [tag, 16 bytes] | packet

With a swarm key the tag is an HMAC-SHA256 (first 16 bytes) of swarm name, sender id and
packet, so a stranger cannot forge a neighbour or a stigmergy entry; without one there is
no tag. Everything that fails (a short or unknown envelope, a packet over the byte budget
plus a margin, a bad or missing tag, a sender not in the accepted set, a packet whose own
sender id is not the envelope's) is dropped and counted in ``stats``; the robot goes on.
"""
from __future__ import annotations

import hashlib
import hmac
import json
import struct
from collections import Counter
from typing import Iterable

from buzzpy.robot import OVERSIZE_MARGIN, Delivery
from buzzpy.swarm.packet import header

VERSION = 0x42
FLAG_SIGNED = 0x01
TAG_BYTES = 16
_HEAD = struct.Struct(">BBI")


DEFAULT_SEED = "tcp/127.0.0.1:17447"


def session_config(listen: Iterable[str] | None = None, connect: Iterable[str] | None = None,
                   multicast: bool = False, gossip: bool = True, seed: str = DEFAULT_SEED,
                   extra: dict | None = None, mode: str = "peer"):
    """A Zenoh config. With no endpoints: loopback only, no multicast. Every robot on the
    machine connects to a seed endpoint (and the first to start also listens on it); gossip
    then links every peer to every other, and a robot that leaves and comes back (or takes
    the seed over) is picked up again. ``extra`` sets any other Zenoh setting by its path
    (``{"transport/link/tls/root_ca_certificate": "ca.pem"}``: TLS, see the README)."""
    import zenoh
    config = {"mode": mode,
              "listen": {"endpoints": list(listen) if listen is not None else [seed, "tcp/127.0.0.1:0"]},
              "connect": {"endpoints": list(connect) if connect is not None else [seed],
                          "retry": {"period_init_ms": 200, "period_max_ms": 1000, "period_increase_factor": 2}},
              "scouting": {"multicast": {"enabled": multicast}, "gossip": {"enabled": gossip}}}
    made = zenoh.Config.from_json5(json.dumps(config))
    for path, value in (extra or {}).items():
        made.insert_json5(path, json.dumps(value))
    return made


def open_session(zenoh_settings: dict | None = None):
    """Open a session from a robot's ``[zenoh]`` settings (listen, connect, multicast, gossip,
    seed, extra); with the default endpoints, fall back to a port of its own when another
    robot already holds the seed."""
    import zenoh
    z = dict(zenoh_settings or {})
    args = dict(listen=z.get("listen"), connect=z.get("connect"), multicast=z.get("multicast", False),
                gossip=z.get("gossip", True), seed=z.get("seed", DEFAULT_SEED), extra=z.get("extra"))
    try:
        return zenoh.open(session_config(**args))
    except Exception:   # noqa: BLE001 - zenoh raises its own error type when a port is taken
        if args["listen"] is not None:
            raise
        return zenoh.open(session_config(**{**args, "listen": ["tcp/127.0.0.1:0"]}))


def seal(swarm: str, sender: int, packet: bytes, key: bytes | None) -> bytes:
    """The envelope around one packet."""
    if key is None:
        return _HEAD.pack(VERSION, 0, sender) + packet
    return _HEAD.pack(VERSION, FLAG_SIGNED, sender) + _tag(key, swarm, sender, packet) + packet


def _tag(key: bytes, swarm: str, sender: int, packet: bytes) -> bytes:
    message = swarm.encode() + b"\0" + sender.to_bytes(4, "big") + packet
    return hmac.new(key, message, hashlib.sha256).digest()[:TAG_BYTES]


class Envelopes:
    """Opens envelopes, counting every reason one is refused."""

    def __init__(self, swarm: str, key: bytes | None = None, accepted: set[int] | None = None,
                 budget: int = 500):
        self.swarm, self.key, self.accepted = swarm, key, accepted
        self.max_bytes = _HEAD.size + TAG_BYTES + budget + OVERSIZE_MARGIN
        self.stats: Counter = Counter()

    def open(self, data: bytes) -> tuple[int, bytes] | None:
        """(sender, packet), or None (counted) for anything that is not a good envelope."""
        stats = self.stats
        stats["received"] += 1
        if len(data) > self.max_bytes:
            stats["oversized"] += 1
            return None
        if len(data) < _HEAD.size:
            stats["malformed"] += 1
            return None
        version, flags, sender = _HEAD.unpack_from(data)
        if version != VERSION or flags & ~FLAG_SIGNED:
            stats["malformed"] += 1
            return None
        body = data[_HEAD.size:]
        if self.key is not None:
            if not flags & FLAG_SIGNED or len(body) < TAG_BYTES:
                stats["unsigned"] += 1
                return None
            tag, body = body[:TAG_BYTES], body[TAG_BYTES:]
            if not hmac.compare_digest(tag, _tag(self.key, self.swarm, sender, body)):
                stats["forged"] += 1
                return None
        elif flags & FLAG_SIGNED:
            body = body[TAG_BYTES:]        # signed by a keyed swarm: readable, not checked
        if self.accepted is not None and sender not in self.accepted:
            stats["rejected"] += 1
            return None
        if not body.startswith(header(sender)):
            stats["malformed"] += 1         # the Buzz packet names another sender
            return None
        stats["accepted"] += 1
        return sender, body


class ZenohMedium:
    """The Medium for the robots this process runs (normally one), over a Zenoh session."""

    def __init__(self, session, swarm: str, neighbours, key: bytes | None = None,
                 accepted: set[int] | None = None, budget: int = 500, queue: int = 4096):
        import zenoh
        self.session = session
        self.swarm = swarm
        self.neighbours = neighbours
        self.envelopes = Envelopes(swarm, key, accepted, budget)
        self.key = key
        self._publishers: dict[int, object] = {}
        self._subscriber = session.declare_subscriber(f"buzz/{swarm}/packet/*", zenoh.handlers.FifoChannel(queue))
        self.local: set[int] = set()

    @property
    def stats(self) -> Counter:
        return self.envelopes.stats

    def transmit(self, step: int, packets: dict[int, bytes]) -> None:
        for rid, packet in packets.items():
            pub = self._publishers.get(rid)
            if pub is None:
                pub = self._publishers[rid] = self.session.declare_publisher(f"buzz/{self.swarm}/packet/{rid}")
                self.local.add(rid)
            pub.put(seal(self.swarm, rid, packet, self.key))

    def receive(self, step: int) -> dict[int, list[Delivery]]:
        heard: dict[int, list[Delivery]] = {rid: [] for rid in self.local}
        self.neighbours.update()
        stats = self.envelopes.stats
        while True:
            sample = self._subscriber.try_recv()
            if sample is None:
                break
            opened = self.envelopes.open(sample.payload.to_bytes())
            if opened is None:
                continue
            sender, packet = opened
            for rid, inbox in heard.items():
                if rid == sender:
                    continue
                where = self.neighbours.geometry(rid, sender)
                if where is None:
                    stats["out_of_range"] += 1
                    continue
                inbox.append(Delivery(packet, where[0], where[1], 0.0))
        return heard

    def close(self) -> None:
        for pub in self._publishers.values():
            pub.undeclare()
        self._subscriber.undeclare()
