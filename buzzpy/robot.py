"""A robot: one Buzz VM, its swarm state, and the control step every host uses.

The step order is the reference ARGoS controller's:

1. take the packets that arrived since the last step and the neighbour data
   (who was heard, at what distance, azimuth and elevation);
2. process the incoming messages (listeners, stigmergy, swarm memberships);
3. let the host publish its sensor readings (``before_step`` hook);
4. call the script's ``step()``;
5. process the out-queue (the periodic swarm-list announcement);
6. build this step's packet under the byte budget.

The harness, the simulator and the hardware host differ only in where packets
and neighbour data come from and where the packet goes.
"""
from __future__ import annotations

from typing import Callable, NamedTuple

from buzzpy.errors import BuzzRuntimeError, PacketError
from buzzpy.bytecode.program import Program
from buzzpy.stdlib.neighborslib import set_neighbors
from buzzpy.swarm.counters import TrafficCounters
from buzzpy.swarm.inbox import process_messages
from buzzpy.swarm.packet import DEFAULT_BUDGET, PacketDecoder, build_packet
from buzzpy.swarm.state import SwarmState, swarm_state
from buzzpy.vm.api import VM
from buzzpy.vm.values import Closure, NativeClosure


OVERSIZE_MARGIN = 64   # bytes a received packet may exceed the byte budget by before it is dropped


class Delivery(NamedTuple):
    """A packet heard this step, with where its sender was (ARGoS range-and-bearing units).

    A named tuple, so that a host may as well hand plain tuples in this field order: the
    simulator does, as it makes one per packet and receiver every step (10,000 a step
    in a packed swarm of 128)."""

    packet: bytes
    distance: float      # centimetres, as ARGoS reports it
    azimuth: float       # radians, in the receiver's frame
    elevation: float = 0.0


class Robot:
    def __init__(self, rid: int, program: Program, output: Callable[[str], None] | None = None,
                 budget: int = DEFAULT_BUDGET, rng_seed: int | None = None,
                 natives: dict[str, Callable] | None = None, max_instructions: int | None = None,
                 warning: Callable[[str], None] | None = None, decoder: PacketDecoder | None = None,
                 max_memory: int | None = None):
        vm_args = dict(robot_id=rid, output=output, rng_seed=rng_seed, warning=warning, max_memory=max_memory)
        if max_instructions:
            vm_args["max_instructions"] = max_instructions
        self.rid = rid
        self.vm = VM(**vm_args)
        self.budget = budget
        self.decoder = decoder or PacketDecoder()  # a host may share one among its robots
        self.vm.load(program)
        for name, fn in (natives or {}).items():
            self.vm.register(name, fn)
        self.error: BuzzRuntimeError | None = None
        self.steps = 0
        self.last_heard: list = []            # the last step's deliveries and packet (for debuggers)
        self.last_sent: bytes | None = None

    @property
    def swarm(self) -> SwarmState:
        return swarm_state(self.vm)

    @property
    def counters(self) -> TrafficCounters:
        return self.swarm.counters

    @property
    def alive(self) -> bool:
        return self.error is None

    def start(self) -> None:
        """Run the top-level code, then ``init()`` if the script defines it."""
        self._guard(self._start)

    def _start(self) -> None:
        self.vm.run_script()
        if self.vm.has_function("init"):
            self.vm.call("init")

    def control_step(self, deliveries: list[Delivery],
                     before_step: Callable[["Robot"], None] | None = None) -> bytes | None:
        """One control step; returns this step's packet (None once the script has failed).

        ``deliveries`` are ``Delivery`` tuples, or plain tuples in its field order."""
        if self.error is not None:
            return None
        self.steps += 1
        self.last_heard = deliveries
        vm = self.vm
        swarm = self.swarm
        messages, neighbours = self._receive(deliveries, swarm.counters)
        set_neighbors(vm, neighbours)
        self._guard(process_messages, vm, swarm, messages)
        if self.error is None and before_step is not None:
            before_step(self)
        step = vm.globals.get("step")
        if self.error is None and type(step) in (Closure, NativeClosure):
            self._guard(vm.call_closure, step, ())
        if self.error is not None:
            return None
        swarm.tick_list_timer()
        packet = build_packet(vm, self.rid, swarm.out, swarm.counters, self.budget, swarm.repairs)
        self._guard(vm.maintain)      # collect dead strings, hold the memory limit
        self.last_sent = packet if self.error is None else None
        return self.last_sent

    def stop(self) -> None:
        """Call ``destroy()`` if the script defines it."""
        if self.error is None and self.vm.has_function("destroy"):
            self._guard(self.vm.call, "destroy")

    def _receive(self, deliveries: list[Delivery], counters: TrafficCounters):
        messages = []
        neighbours: dict[int, tuple[float, float, float]] = {}
        decoded, decode, vm, rid = self.decoder.decoded, self.decoder.decode, self.vm, self.rid
        received = malformed_packets = malformed_messages = oversized = 0
        longest = self.budget + OVERSIZE_MARGIN
        for packet, distance, azimuth, elevation in deliveries:
            received += len(packet)
            if len(packet) > longest:
                oversized += 1          # no robot of this swarm sends that much: not read at all
                continue
            found = decoded.get(packet)     # another receiver decoded it already (the common case)
            if type(found) is tuple:
                sender, msgs, bad = found
            else:
                try:
                    sender, msgs, bad = decode(vm, packet)
                except PacketError:
                    malformed_packets += 1
                    continue
            malformed_messages += bad
            if sender == rid:
                continue
            neighbours[sender] = (distance, azimuth, elevation)
            for m in msgs:
                messages.append((sender, m))
        counters.bytes_received += received
        counters.packets_received += len(deliveries)
        counters.malformed_packets += malformed_packets
        counters.malformed_messages += malformed_messages
        counters.oversized_packets += oversized
        return messages, neighbours

    def _guard(self, fn, *args) -> None:
        try:
            fn(*args)
        except BuzzRuntimeError as err:
            self.error = err
