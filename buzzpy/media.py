"""Media: who hears whom, and from where (part of the host contract).

A medium takes each robot's packet of this step and returns, for every
receiver, the deliveries that reach it later: ``Medium.transmit(step, packets)``
and ``Medium.receive(step) -> {rid: [Delivery]}``. Every host uses this one
protocol: ``GraphMedium`` (the no-physics harness) uses a fixed graph with robot
positions (line, ring, grid, full, random geometric), an independent loss
probability per packet and receiver, and a latency in whole steps; the simulator's
``sim.comms.RangeMedium`` uses range and line of sight in the arena; the hardware
host's ``buzzpy.hal.zenoh_medium.ZenohMedium`` puts packets on the air.
"""
from __future__ import annotations

import math
import random
from collections import defaultdict
from dataclasses import dataclass, field
from typing import Protocol

from buzzpy.robot import Delivery

TOPOLOGIES = ("line", "ring", "grid", "full", "random")


class Medium(Protocol):
    def transmit(self, step: int, packets: dict[int, bytes]) -> None:
        """This step's packet of each robot that sent one, by robot id."""

    def receive(self, step: int) -> dict[int, list[Delivery]]:
        """What each robot hears at this step (robots that hear nothing may be left out)."""


@dataclass
class Topology:
    positions: dict[int, tuple[float, float]]   # metres
    links: dict[int, set[int]]                   # who hears whom (symmetric)


def _links_within(positions: dict[int, tuple[float, float]], range_m: float) -> dict[int, set[int]]:
    links: dict[int, set[int]] = {rid: set() for rid in positions}
    ids = sorted(positions)
    for i, a in enumerate(ids):
        ax, ay = positions[a]
        for b in ids[i + 1:]:
            bx, by = positions[b]
            if (ax - bx) ** 2 + (ay - by) ** 2 <= range_m ** 2:
                links[a].add(b)
                links[b].add(a)
    return links


def make_topology(kind: str, n: int, spacing_m: float = 1.0, seed: int = 0,
                  range_m: float | None = None) -> Topology:
    """Positions and links for ``n`` robots with ids 0..n-1.

    line, ring and grid link robots ``spacing_m`` apart (4-neighbour grid);
    full links everyone; random scatters robots uniformly at one robot per
    square metre and links those within ``range_m`` (default 2 m).
    """
    ids = list(range(n))
    if kind == "line":
        pos = {i: (i * spacing_m, 0.0) for i in ids}
        return Topology(pos, _links_within(pos, spacing_m * 1.01))
    if kind == "ring":
        radius = spacing_m / (2 * math.sin(math.pi / n)) if n > 2 else spacing_m / 2
        pos = {i: (radius * math.cos(2 * math.pi * i / n), radius * math.sin(2 * math.pi * i / n)) for i in ids}
        links = {i: ({(i - 1) % n, (i + 1) % n} - {i}) if n > 1 else set() for i in ids}
        return Topology(pos, links)
    if kind == "grid":
        cols = max(1, math.ceil(math.sqrt(n)))
        pos = {i: ((i % cols) * spacing_m, (i // cols) * spacing_m) for i in ids}
        return Topology(pos, _links_within(pos, spacing_m * 1.01))
    if kind == "full":
        radius = spacing_m * max(n, 1) / (2 * math.pi)
        pos = {i: (radius * math.cos(2 * math.pi * i / max(n, 1)), radius * math.sin(2 * math.pi * i / max(n, 1)))
               for i in ids}
        return Topology(pos, {i: set(ids) - {i} for i in ids})
    if kind == "random":
        rng = random.Random(seed)
        side = math.sqrt(n) * spacing_m
        pos = {i: (rng.uniform(0, side), rng.uniform(0, side)) for i in ids}
        return Topology(pos, _links_within(pos, range_m or 2.0 * spacing_m))
    raise ValueError(f"unknown topology {kind!r}; choose one of {', '.join(TOPOLOGIES)}")


@dataclass
class GraphMedium:
    topology: Topology
    loss: float = 0.0        # probability that one receiver misses one packet
    latency: int = 1         # steps between sending and hearing (at least 1)
    seed: int = 0
    _in_flight: dict[int, dict[int, list[Delivery]]] = field(default_factory=lambda: defaultdict(dict))

    def __post_init__(self) -> None:
        if not 0.0 <= self.loss <= 1.0:
            raise ValueError("loss must be a probability between 0 and 1")
        if self.latency < 1:
            raise ValueError("latency must be at least one step")
        self._rng = random.Random(self.seed)

    def geometry(self, receiver: int, sender: int) -> tuple[float, float]:
        """(distance in cm, azimuth in radians) of sender as seen from receiver."""
        rx, ry = self.topology.positions[receiver]
        sx, sy = self.topology.positions[sender]
        return math.hypot(sx - rx, sy - ry) * 100.0, math.atan2(sy - ry, sx - rx)

    def transmit(self, step: int, packets: dict[int, bytes]) -> None:
        arrivals = self._in_flight[step + self.latency]
        for sender in sorted(packets):
            packet = packets[sender]
            for receiver in sorted(self.topology.links.get(sender, ())):
                if self.loss and self._rng.random() < self.loss:
                    continue
                distance, azimuth = self.geometry(receiver, sender)
                arrivals.setdefault(receiver, []).append(Delivery(packet, distance, azimuth, 0.0))

    def receive(self, step: int) -> dict[int, list[Delivery]]:
        return self._in_flight.pop(step, {})
