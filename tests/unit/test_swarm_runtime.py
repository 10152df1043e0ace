"""The swarm runtime through the harness: gossip, conflicts, memberships, budgets, bad packets."""
from __future__ import annotations


import pytest
from hypothesis import given, settings, strategies as st

from buzzpy.compiler.driver import compile_source
from buzzpy.harness import SwarmHarness, graph_harness
from buzzpy.media import GraphMedium, make_topology
from buzzpy.robot import Delivery, Robot
from buzzpy.swarm.codec import Decoding, encode_message, from_wire, message_from_wire, to_wire
from buzzpy.swarm.messages import Broadcast
from buzzpy.vm.values import Table


def program(src: str):
    return compile_source(src, "swarm_test.bzz")


GOSSIP = """
v = stigmergy.create(1)
function init() { if(id == 0) v.put("goal", 42) }
function step() { got = v.get("goal") }
"""


def reached(h: SwarmHarness) -> int:
    return sum(1 for r in h.robots.values() if r.vm.get_global("got") == 42)


@pytest.mark.parametrize("loss", [0.0, 0.2])
def test_stigmergy_value_spreads_along_a_20_robot_line(loss):
    h = graph_harness(program(GOSSIP), 20, "line", loss=loss, seed=3)
    steps = 0
    while reached(h) < 20 and steps < 300:
        h.step()
        steps += 1
    assert reached(h) == 20
    if loss == 0.0:
        assert steps == 20  # one hop per step: the far end hears it after 19 hops, reads it on step 20
    entries = [r.swarm.stigmergies[1].entries["goal"] for r in h.robots.values()]
    assert {(e.data, e.timestamp, e.robot) for e in entries} == {(42, 1, 0)}


CONFLICT = """
v = stigmergy.create(1)
lost = 0
function init() {
  if(id == 0) v.put("k", "from 0")
  if(id == 1) v.put("k", "from 1")
  if(CUSTOM) v.onconflict(function(key, local, remote) {
      if(local.robot < remote.robot) return local
      return remote
  })
  v.onconflictlost(function(key, old) { lost = lost + 1 })
}
function step() { final = v.get("k") }
"""


@pytest.mark.parametrize("custom, winner", [(0, "from 1"), (1, "from 0")])
def test_same_timestamp_conflict_resolution_and_the_loser_is_told(custom, winner):
    src = CONFLICT.replace("CUSTOM", str(custom))
    h = graph_harness(program(src), 2, "line", seed=1)
    h.run(5)
    assert [r.vm.get_global("final") for r in h.robots.values()] == [winner, winner]
    losers = [rid for rid, r in h.robots.items() if r.vm.get_global("lost") > 0]
    assert losers == ([0] if custom == 0 else [1])


KIN = """
s = swarm.create(1)
function init() { s.select(id % 2 == 0) }
function step() {
  if(id == 5 and LEAVE_AT > 0 and steps_done == LEAVE_AT) s.select(0)
  steps_done = steps_done + 1
  kin = s.exec(function() { return neighbors.kin().count() })
  nonkin = s.exec(function() { return neighbors.nonkin().count() })
  all = neighbors.kin().count()
}
steps_done = 0
"""


def test_swarm_membership_seen_through_kin_and_nonkin():
    h = graph_harness(program(KIN.replace("LEAVE_AT", "0")), 9, "full", seed=2)
    h.run(12)
    even = h.robots[4].vm
    assert (even.get_global("kin"), even.get_global("nonkin"), even.get_global("all")) == (4, 4, 8)
    assert h.robots[3].vm.get_global("kin") is None  # not a member: exec does not run


def test_a_robot_that_leaves_stops_being_kin():
    src = KIN.replace("s.select(id % 2 == 0)", "s.select(id % 2 == 0 or id == 5)").replace("LEAVE_AT", "15")
    h = graph_harness(program(src), 9, "full", seed=2)
    h.run(12)
    assert h.robots[4].vm.get_global("kin") == 5  # 0 2 6 8 and 5
    h.run(10)
    assert h.robots[4].vm.get_global("kin") == 4


class SilencingMedium(GraphMedium):
    """Loses every packet of one robot after a given step."""

    def __init__(self, topology, silent: int, after: int):
        super().__init__(topology)
        self.silent, self.after = silent, after

    def transmit(self, step, packets):
        if step > self.after:
            packets = {rid: p for rid, p in packets.items() if rid != self.silent}
        super().transmit(step, packets)


def test_memberships_of_a_silent_robot_age_out_after_50_steps():
    medium = SilencingMedium(make_topology("full", 3), silent=2, after=20)
    h = SwarmHarness(program("s = swarm.create(7)\nfunction init() { s.join() }"), 3, medium)
    h.run(20)
    assert h.robots[0].swarm.robot_in(2, 7)
    h.run(45)
    assert h.robots[0].swarm.robot_in(2, 7)  # 44 steps of silence: still remembered
    h.run(10)
    assert not h.robots[0].swarm.robot_in(2, 7)
    assert h.robots[0].swarm.robot_in(1, 7)


STARVE = """
v = stigmergy.create(1)
function step() {
  neighbors.broadcast("big", string.concat("0123456789012345678901234567890123456789", string.tostring(id)))
  neighbors.broadcast("big", string.concat("0123456789012345678901234567890123456789", string.tostring(id)))
  v.put(id, id)
}
"""


def test_broadcasts_starve_stigmergy_under_a_tight_budget():
    h = graph_harness(program(STARVE), 2, "line", budget=100)
    h.run(10)
    c = h.robots[0].counters
    assert c.sent[0] == 20 and c.sent[2] == 0 and c.deferred[2] == 10
    h2 = graph_harness(program(STARVE), 2, "line", budget=200)
    h2.run(10)
    assert h2.robots[0].counters.sent[2] > 0


def test_a_message_larger_than_the_budget_is_discarded_and_counted():
    src = """
    function step() {
      if(id == 0) {
        var s = "x"
        var i = 0
        while(i < 10) { s = string.concat(s, s) i = i + 1 }
        neighbors.broadcast("huge", s)
        neighbors.broadcast("small", 1)
      }
    }
    neighbors.listen("small", function(t, v, r) { small = small + 1 })
    small = 0
    """
    h = graph_harness(program(src), 2, "line", budget=500)
    h.run(3)
    c = h.robots[0].counters
    assert c.dropped[0] == 3 and c.sent[0] == 3
    assert h.robots[1].vm.get_global("small") == 2  # the step-3 packet is still in flight


def test_byte_accounting_matches_the_packets_exactly():
    src = """
    v = stigmergy.create(2)
    s = swarm.create(3)
    function init() { s.join() }
    function step() {
      neighbors.broadcast("pos", {.x = 1.5 * id, .y = -2, .name = "r"})
      v.put(id % 3, {.a = id})
      v.get(7)
    }
    """
    sent: dict[int, int] = {}
    delivered_by_step: dict[int, int] = {}

    class Recording(GraphMedium):
        def transmit(self, step, packets):
            for rid, p in packets.items():
                assert len(p) <= 120
                sent[rid] = sent.get(rid, 0) + len(p)
                delivered_by_step[step] = delivered_by_step.get(step, 0) + len(p) * len(self.topology.links[rid])
            super().transmit(step, packets)

    medium = Recording(make_topology("random", 12, seed=4))
    h = SwarmHarness(program(src), 12, medium, budget=120)
    h.run(30)
    for rid, robot in h.robots.items():
        assert robot.counters.bytes_sent == sent[rid]
    # what was sent on steps 1..29 has arrived (latency 1), byte for byte
    received = sum(r.counters.bytes_received for r in h.robots.values())
    assert received == sum(n for step, n in delivered_by_step.items() if step < 30)
    assert h.totals().malformed_packets == 0 and h.totals().sent[0] == 12 * 30


def make_robot(src: str = "x = 1") -> Robot:
    robot = Robot(5, program(src))
    robot.start()
    return robot


@settings(max_examples=300, deadline=None)
@given(st.lists(st.binary(max_size=60), max_size=5))
def test_malformed_packets_never_crash_a_robot(packets):
    robot = make_robot("function step() { n = n + 1 }\nn = 0\nneighbors.listen('t', function(a, b, c) { })")
    out = robot.control_step([Delivery(p, 100.0, 0.0) for p in packets])
    assert robot.alive and out is not None
    assert robot.vm.get_global("n") == 1
    assert robot.counters.packets_received == len(packets)


def test_a_malformed_message_inside_a_good_packet_is_dropped_alone():
    import msgpack
    robot = make_robot("function step() { }\nneighbors.listen('t', function(a, v, s) { got = v })")
    good = msgpack.packb([0, "t", 7])
    bad = msgpack.packb([0, 12, 7])  # topic is not a string
    robot.control_step([Delivery(msgpack.packb(3) + bad + good, 50.0, 1.0)])
    assert robot.vm.get_global("got") == 7
    assert robot.counters.malformed_messages == 1 and robot.counters.malformed_packets == 0
    robot.control_step([Delivery(msgpack.packb(3) + good[:-1], 50.0, 1.0)])  # truncated
    assert robot.counters.malformed_packets == 1


buzz_values = st.recursive(
    st.one_of(st.none(), st.integers(-2**31, 2**31 - 1), st.floats(width=32, allow_nan=False),
              st.text(alphabet=st.characters(min_codepoint=1, max_codepoint=255), max_size=10)),
    lambda children: st.dictionaries(st.one_of(st.integers(-50, 50), st.text(max_size=4)), children, max_size=5),
    max_leaves=20)


def to_table(vm, v):
    if isinstance(v, dict):
        return Table({k: to_table(vm, x) for k, x in v.items() if x is not None})
    return v


def plain(vm, v):
    if isinstance(v, Table):
        return {k: plain(vm, x) for k, x in v.d.items()}
    return v


@settings(max_examples=200, deadline=None)
@given(buzz_values)
def test_codec_round_trips_buzz_values(value):
    import msgpack
    robot = make_robot()
    vm = robot.vm
    buzz = to_table(vm, value)
    data = encode_message(vm, Broadcast("t", buzz))
    back = message_from_wire(Decoding(vm), msgpack.unpackb(data, raw=False, strict_map_key=False))
    assert plain(vm, back.value) == plain(vm, buzz)


def test_floats_travel_as_float32_and_closures_without_captures_travel():
    robot = make_robot("function f() { return 3 }\ng = function() { return 4 }")
    vm = robot.vm
    assert from_wire(Decoding(vm), to_wire(vm, 1.5)) == 1.5
    f = vm.get_global("f")
    assert from_wire(Decoding(vm), to_wire(vm, f)).addr == f.addr
    size = len(encode_message(vm, Broadcast("t", 0.1)))
    assert size == 1 + 1 + 2 + 5  # fixarray, fixint type, "t" as a fixstr, a float32


def test_the_same_seed_gives_the_same_run():
    src = """
    v = stigmergy.create(1)
    function step() {
      var r = math.rng.uniform(100)
      neighbors.broadcast("r", r)
      if(r < 30) v.put(id, r)
      total = reduce(neighbors.poses, function(k, d, acc) { return acc + d.distance }, 0.0)
    }
    """

    def run(seed):
        logs = []
        h = graph_harness(program(src), 15, "random", loss=0.3, seed=seed, log=lambda *a: logs.append(a))
        h.run(25)
        return h.totals().as_dict(), [r.vm.get_global("total") for r in h.robots.values()]

    assert run(5) == run(5)
    assert run(5) != run(6)


packet_parts = st.lists(st.one_of(st.binary(max_size=12), st.sampled_from([
    b"\x03", b"\x92\x01", b"\x93\x00\xa1t\x07", b"\x93\x00\xa1t\x81\xa1k\x02", b"\xc1", b"\x93\x00"])),
    min_size=1, max_size=4).map(b"".join)


@settings(max_examples=300, deadline=None)
@given(st.lists(packet_parts, min_size=1, max_size=8))
def test_one_decoder_for_many_packets_reads_each_as_a_fresh_parse_would(packets):
    """The decoder reuses its unpacker; a truncated or bad packet must not spill into the next."""
    from buzzpy.errors import PacketError
    from buzzpy.swarm.packet import PacketDecoder, parse_packet
    vm = make_robot().vm
    decoder = PacketDecoder()

    def read(fn, data):
        try:
            sender, messages, bad = fn(vm, data)
        except PacketError:
            return "malformed"
        return sender, [(m.kind, plain(vm, getattr(m, "value", None))) for m in messages], bad

    for data in packets:
        decoder.new_step()  # no cached results: every packet is parsed
        assert read(decoder.decode, data) == read(parse_packet, data)
