"""One packet per robot per step, filled under a byte budget (DECISIONS §3, REFERENCE §13.5).

A packet is the sender id followed by its messages, each a self-delimiting msgpack
object, so a message costs exactly its encoded size and the packet is exactly the
header plus the messages. Messages are taken in strict priority order; the first
one that does not fit stops the filling and waits for the next step with all behind
it. A message that could never fit, even alone, is discarded and counted.
"""
from __future__ import annotations

from typing import Any

import msgpack

from buzzpy.errors import PacketError
from buzzpy.swarm.codec import Decoding, Unserializable, encode_message, message_from_wire, unpacker
from buzzpy.swarm.counters import TrafficCounters
from buzzpy.swarm.messages import Message
from buzzpy.swarm.outqueue import OutQueue

DEFAULT_BUDGET = 500
MAX_CACHED = 4096      # decoded packets a PacketDecoder keeps (one step's worth in a packed swarm)


_HEADERS: dict[int, bytes] = {}


def header(sender: int) -> bytes:
    """The packet's first object, the sender id (cached: it is the same every step)."""
    data = _HEADERS.get(sender)
    if data is None:
        data = _HEADERS[sender] = msgpack.packb(sender)
    return data


def sender_of(packet: bytes) -> int | None:
    """The sender id a packet starts with (``header``'s msgpack unsigned int), without
    decoding the rest; None if it does not start with one."""
    if not packet:
        return None
    first = packet[0]
    if first < 0x80:
        return first
    if first == 0xCC and len(packet) > 1:
        return packet[1]
    if first == 0xCD and len(packet) > 2:
        return int.from_bytes(packet[1:3], "big")
    return None


def build_packet(vm, sender: int, out: OutQueue, counters: TrafficCounters,
                 budget: int = DEFAULT_BUDGET, spare=None) -> bytes:
    """Take messages from ``out`` while they fit; return the packet's bytes. When everything
    queued has gone and room is left, ``spare()`` (if given) may add messages that only use
    idle bytes: the stigmergy's re-announcements (``SwarmState.repairs``)."""
    head = header(sender)
    parts = [head]
    used = len(head)
    sent, dropped = counters.sent, counters.dropped
    full = False
    for kind, queue in enumerate(out.queues):     # in priority order: the first one left is served
        while queue:
            msg = queue[0]
            try:
                data = encode_message(vm, msg)
            except Unserializable:
                out.pop(kind)
                dropped[kind] += 1
                continue
            if len(head) + len(data) > budget:
                out.pop(kind)  # it could never fit, even in an empty packet
                dropped[kind] += 1
                continue
            if used + len(data) > budget:
                full = True
                break
            out.pop(kind)
            parts.append(data)
            used += len(data)
            sent[kind] += 1
        if full:
            break
    if full:
        deferred = counters.deferred
        for kind, queue in enumerate(out.queues):
            deferred[kind] += len(queue)
    elif spare is not None:
        for msg in spare():
            try:
                data = encode_message(vm, msg)
            except Unserializable:
                continue
            if used + len(data) > budget:
                break
            parts.append(data)
            used += len(data)
            sent[msg.kind] += 1
            counters.repairs += 1
    packet = b"".join(parts)
    counters.bytes_sent += len(packet)
    counters.packets_sent += 1
    return packet


def parse_packet(vm, data: bytes) -> tuple[int, list[Message], int]:
    """Decode a packet: (sender id, valid messages, number of malformed messages).

    Raises PacketError when the packet itself cannot be read; one bad message
    inside a readable packet is skipped and counted instead.
    """
    return _parse(Decoding(vm), data)


def _parse(ctx: Decoding, data: bytes, u: msgpack.Unpacker | None = None) -> tuple[int, list[Message], int]:
    """Decode with ``u`` (an unpacker that has consumed everything fed to it so far) or a new
    one. A PacketError leaves ``u`` holding part of an object: the caller must drop it."""
    if not isinstance(data, (bytes, bytearray)):
        raise PacketError("a packet must be bytes")
    if u is None:
        u = unpacker()
    try:
        start = end = u.tell()  # positions count every byte ever fed
        u.feed(data)
        objects: list[Any] = []
        for obj in u:
            objects.append(obj)
            end = u.tell()  # where the last complete object ended
        if end - start != len(data):
            raise PacketError("truncated packet")
    except (ValueError, TypeError, msgpack.UnpackException, PacketError, UnicodeDecodeError) as err:
        raise PacketError(f"undecodable packet: {err}") from None
    if not objects or type(objects[0]) is not int or not 0 <= objects[0] <= 0xFFFF:
        raise PacketError("a packet must start with the sender's robot id")
    messages, bad = [], 0
    for obj in objects[1:]:
        try:
            messages.append(message_from_wire(ctx, obj))
        except PacketError:
            bad += 1
    return objects[0], messages, bad


class PacketDecoder:
    """Decodes each packet once and shares the result among its receivers.

    A host that hands the same packet to many robots (the harness, the
    simulator) gives them one decoder and calls ``new_step()`` every step.
    Decoded messages may be shared and are read-only: the inbox copies a table
    inside one when it hands it to Buzz code. A packet carrying closures is
    decoded for each receiver.
    """

    def __init__(self) -> None:
        # this step's decodings by packet; a receiver looks a packet up here first, and
        # calls ``decode`` for what is missing (or is a PacketError to raise)
        self.decoded: dict[bytes, tuple[int, list[Message], int] | PacketError] = {}
        self._unpacker: msgpack.Unpacker | None = None  # reused: making one costs as much as a parse

    def new_step(self) -> None:
        self.decoded.clear()

    def cached(self, data: bytes) -> tuple[int, list[Message], int] | None:
        """This step's decoding of a packet if some robot decoded it already, else None.
        For onlookers (a recorder) that must not register strings in any robot's VM."""
        found = self.decoded.get(data)
        return None if isinstance(found, PacketError) else found

    def decode(self, vm, data: bytes) -> tuple[int, list[Message], int]:
        cached = self.decoded.get(data)
        if cached is None:
            if len(self.decoded) >= MAX_CACHED:
                self.decoded.clear()   # a host that never calls new_step (one robot), or a flood
            ctx = Decoding(vm)
            if self._unpacker is None:
                self._unpacker = unpacker()
            try:
                result = _parse(ctx, data, self._unpacker)
            except PacketError as err:
                self._unpacker = None
                self.decoded[data] = err.with_traceback(None)   # no frames pinned by the cache
                raise
            if ctx.vm_specific:
                return result
            self.decoded[data] = cached = result
            return result
        if isinstance(cached, PacketError):
            raise cached
        return cached
