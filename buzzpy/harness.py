"""The swarm harness: N robots running one script over a medium, with no physics.

Each step: deliver the packets sent last step (and the neighbour data they
carry), then every robot runs its control step (``Robot.control_step``), and
the new packets go to the medium. Deterministic for a given seed: the medium's
losses and every robot's ``math.rng`` are seeded from it.
"""
from __future__ import annotations

import math
from typing import Callable

from buzzpy.bytecode.program import Program
from buzzpy.media import GraphMedium, Medium, make_topology
from buzzpy.robot import Robot
from buzzpy.swarm.counters import TrafficCounters
from buzzpy.swarm.packet import DEFAULT_BUDGET, PacketDecoder

LogSink = Callable[[int, int, str], None]  # (step, robot id, text)


class SwarmHarness:
    def __init__(self, program: Program, n_robots: int, medium: Medium, budget: int = DEFAULT_BUDGET,
                 seed: int = 0, log: LogSink | None = None, natives: dict | None = None,
                 max_instructions: int | None = None, setup: Callable[[Robot], None] | None = None,
                 faults: list | None = None, step_hz: float = 10.0):
        self.medium = medium
        # faults (buzzpy.faults.Fault: robot, at_s, kind) at the step their time falls in
        self.pending = sorted(((max(1, math.ceil(f.at_s * step_hz - 1e-9)), f.robot, f.kind) for f in faults or []))
        self.faults_applied: list[dict] = []
        self.down: set[int] = set()      # killed: no step, no packet
        self.mute: set[int] = set()
        self.deaf: set[int] = set()
        self.step_count = 0
        self._log = log or (lambda step, rid, text: None)
        self.errors: list[tuple[int, int, str]] = []
        self.robots: dict[int, Robot] = {}
        self.decoder = PacketDecoder()  # each packet is decoded once for all its receivers
        for rid in range(n_robots):
            self.robots[rid] = Robot(rid, program, output=self._output_of(rid), budget=budget,
                                     rng_seed=seed * 100_003 + rid, natives=natives,
                                     max_instructions=max_instructions, warning=self._output_of(rid),
                                     decoder=self.decoder)
        for robot in self.robots.values():
            if setup is not None:
                setup(robot)  # per-robot globals or natives, before the script's init()
            robot.start()
            self._note_error(robot)

    def _output_of(self, rid: int) -> Callable[[str], None]:
        return lambda text: self._log(self.step_count, rid, text)

    def _note_error(self, robot: Robot) -> None:
        if robot.error is not None and not any(r == robot.rid for _, r, _ in self.errors):
            err = robot.error
            self.errors.append((self.step_count, robot.rid, err.one_line()))
            self._log(self.step_count, robot.rid, f"error: {err.one_line()}")

    def step(self) -> None:
        self.step_count += 1
        self._apply_faults()
        inboxes = self.medium.receive(self.step_count)
        self.decoder.new_step()
        packets: dict[int, bytes] = {}
        for rid, robot in self.robots.items():
            if rid in self.down:
                continue
            packet = robot.control_step([] if rid in self.deaf else inboxes.get(rid, []))
            self._note_error(robot)
            if packet is not None and rid not in self.mute:
                packets[rid] = packet
        self.medium.transmit(self.step_count, packets)

    def _apply_faults(self) -> None:
        from buzzpy.errors import BuzzRuntimeError
        while self.pending and self.pending[0][0] <= self.step_count:
            _, rid, kind = self.pending.pop(0)
            if kind == "kill":
                self.down.add(rid)
            elif kind == "mute":
                self.mute.add(rid)
            elif kind == "deaf":
                self.deaf.add(rid)
            elif kind == "vm_error":
                self.robots[rid].error = BuzzRuntimeError("fault", "the script was stopped (injected fault)")
            # stuck: no wheels here, nothing to stop
            self.faults_applied.append({"robot": rid, "kind": kind, "step": self.step_count})
            self._log(self.step_count, rid, f"fault: {kind}")

    def run(self, steps: int) -> None:
        for _ in range(steps):
            self.step()

    def stop(self) -> None:
        for robot in self.robots.values():
            robot.stop()

    def totals(self) -> TrafficCounters:
        total = TrafficCounters()
        for robot in self.robots.values():
            total.add(robot.counters)
        return total


def graph_harness(program: Program, n_robots: int, topology: str = "line", loss: float = 0.0,
                  latency: int = 1, seed: int = 0, budget: int = DEFAULT_BUDGET, **kw) -> SwarmHarness:
    """A harness over one of the fixed topologies (see ``buzzpy.media.make_topology``)."""
    medium = GraphMedium(make_topology(topology, n_robots, seed=seed), loss=loss, latency=latency, seed=seed)
    return SwarmHarness(program, n_robots, medium, budget=budget, seed=seed, **kw)
