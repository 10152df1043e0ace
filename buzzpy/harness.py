"""The swarm harness: N robots running one script over a medium, with no physics.

Each step: deliver the packets sent last step (and the neighbour data they
carry), then every robot runs its control step (``Robot.control_step``), and
the new packets go to the medium. Deterministic for a given seed: the medium's
losses and every robot's ``math.rng`` are seeded from it.
"""
from __future__ import annotations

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
                 max_instructions: int | None = None, setup: Callable[[Robot], None] | None = None):
        self.medium = medium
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
        inboxes = self.medium.receive(self.step_count)
        self.decoder.new_step()
        packets: dict[int, bytes] = {}
        for rid, robot in self.robots.items():
            packet = robot.control_step(inboxes.get(rid, []))
            self._note_error(robot)
            if packet is not None:
                packets[rid] = packet
        self.medium.transmit(self.step_count, packets)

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
