"""The runtime does not trust the air: forged or wrapped stigmergy stamps, oversized packets,
and a decoder that stays small under a flood of distinct bad packets."""
from __future__ import annotations

import os

from buzzpy.compiler.driver import compile_source
from buzzpy.robot import Delivery, Robot
from buzzpy.swarm.codec import encode_message
from buzzpy.swarm.messages import VSTIG_PUT, VstigEntryMessage
from buzzpy.swarm.packet import MAX_CACHED, PacketDecoder, header, sender_of
from buzzpy.swarm.messages import newer

SCRIPT = ("s = stigmergy.create(1)\nfunction step() { if (write != nil) { s.put('k', write) write = nil } "
          "seen = s.get('k') }\n")


def robot(rid: int = 1) -> Robot:
    r = Robot(rid, compile_source(SCRIPT, "s.bzz"))
    r.start()
    return r


def forged_put(vm, sender: int, value, timestamp: int) -> bytes:
    msg = VstigEntryMessage(VSTIG_PUT, 1, vm.new_string("k"), value, timestamp, sender)
    return header(sender) + encode_message(vm, msg)


def test_timestamps_compare_as_serial_numbers():
    assert newer(2, 1) and not newer(1, 2) and not newer(5, 5)
    assert newer(0, 65535) and newer(3, 65534)          # a writer that wraps stays newer
    assert not newer(65535, 5)                           # a far-future stamp on a young key is older


def test_one_forged_packet_cannot_freeze_a_key():
    r = robot()
    r.vm.set_global("write", 10)
    r.control_step([])
    assert r.vm.get_global("seen") == 10
    # a stranger claims a far-future stamp: older than the key's, so ignored
    r.control_step([Delivery(forged_put(r.vm, 99, 666, 65535), 100.0, 0.0)])
    assert r.vm.get_global("seen") == 10
    # one just ahead wins once ...
    stamp = r.swarm.stigmergies[1].entries["k"].timestamp
    r.control_step([Delivery(forged_put(r.vm, 99, 777, stamp + 1), 100.0, 0.0)])
    assert r.vm.get_global("seen") == 777
    # ... and the next local put is newer again: the key is not frozen
    r.vm.set_global("write", 11)
    r.control_step([])
    assert r.vm.get_global("seen") == 11


def test_a_key_written_past_65535_puts_keeps_spreading():
    a, b = robot(1), robot(2)
    a.vm.set_global("write", 1)
    a.control_step([])
    a.swarm.stigmergies[1].entries["k"].timestamp = 65534          # as if written 65,533 times
    for value in (2, 3, 4):                                          # stamps 65535, 0, 1
        a.vm.set_global("write", value)
        packet = a.control_step([])
        b.control_step([Delivery(packet, 100.0, 0.0)])
        assert b.vm.get_global("seen") == value


def test_oversized_packets_are_dropped_unread_and_counted():
    r = robot()
    big = forged_put(r.vm, 7, "x" * 700, 1)
    r.control_step([Delivery(big, 100.0, 0.0)])
    assert r.counters.oversized_packets == 1 and r.vm.get_global("seen") is None
    assert r.counters.malformed_packets == 0 and r.swarm.members == {}


def test_the_decoder_cache_stays_bounded_under_a_flood_of_bad_packets():
    r = robot()
    decoder = PacketDecoder()
    for _ in range(3 * MAX_CACHED):
        try:
            decoder.decode(r.vm, b"\x01" + os.urandom(30))
        except Exception:   # noqa: BLE001 - most are malformed: what matters is the cache's size
            pass
    assert len(decoder.decoded) <= MAX_CACHED


def test_lost_puts_are_repaired_under_loss_within_the_budget():
    from buzzpy.harness import graph_harness
    program = compile_source("function init() { s = stigmergy.create(1)  s.put(id, id * 10) }\n"
                             "function step() { }\n", "put.bzz")

    def held(repair: bool) -> int:
        swarm = graph_harness(program, 20, "line", loss=0.2, seed=4, budget=100)
        for r in swarm.robots.values():
            r.swarm.repairs_per_step = 1 if repair else 0
        swarm.run(400)
        assert all(r.counters.oversized_packets == 0 for r in swarm.robots.values())
        return sum(len(r.swarm.stigmergies[1].entries) for r in swarm.robots.values())

    assert held(False) < 300          # PUTs lost on the air are never sent again
    assert held(True) == 400          # every robot holds every entry


def test_a_packets_sender_is_read_from_its_header_alone():
    for rid in (0, 1, 127, 128, 255, 256, 65535):
        assert sender_of(header(rid) + b"\x01\x02") == rid
    assert sender_of(b"") is None and sender_of(b"\xa3abc") is None and sender_of(b"\xcd\x01") is None
