"""Range-limited communication: who hears whom in the simulator.

Every robot's packet of the last step reaches every robot within ``range_m``
(optionally only with a clear line of sight, optionally lossy), together with
the range and bearing that the receiver's range-and-bearing sensor measures.
``RangeMedium`` is a ``buzzpy.media.Medium``: the world hands it each step's
packets (``transmit``) and asks what each robot hears at the next (``receive``),
where the robots are then.
"""
from __future__ import annotations

import math
from itertools import repeat
from typing import Callable

import numpy as np

from buzzpy.robot import Delivery
from buzzpy.sim.arena import Arena
from buzzpy.sim.sensors import close_pairs, line_of_sight


class RangeMedium:
    def __init__(self, arena: Arena, range_m: float = 10.0, loss: float = 0.0, line_of_sight: bool = False,
                 rng: np.random.Generator | None = None,
                 where: Callable[[], tuple[np.ndarray, list[int]]] | None = None, latency: int = 1):
        if latency < 1:
            raise ValueError("latency must be at least one step")
        self.arena = arena
        self.where = where       # () -> (poses by robot index, robot ids), as they are now
        self.latency = latency   # steps from sending to hearing
        self._in_flight: dict[int, dict[int, bytes]] = {}
        self.range_m = range_m
        self.loss = loss
        self.line_of_sight = line_of_sight
        self.rng = rng or np.random.default_rng(0)

    def links(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(receiver, sender, distance in m) for every pair that can hear each other now."""
        i, j, d = close_pairs(poses, self.range_m)
        if self.line_of_sight and len(i):
            # a line of sight is the same both ways: test each pair once, from the lower index
            once = i < j
            a, b = i[once], j[once]
            clear = np.zeros((len(poses), len(poses)), dtype=bool)
            clear[a, b] = line_of_sight(self.arena, poses[a, :2], poses[b, :2])
            clear |= clear.T
            keep = clear[i, j]
            i, j, d = i[keep], j[keep], d[keep]
        return i, j, d

    def transmit(self, step: int, packets: dict[int, bytes]) -> None:
        self._in_flight[step + self.latency] = packets

    def receive(self, step: int) -> dict[int, list[Delivery]]:
        """What each robot hears now of the packets sent ``latency`` steps ago, by robot id
        (range and bearing as they are now)."""
        poses, rids = self.where()
        packets = self._in_flight.pop(step, {})
        return dict(zip(rids, self.deliver(poses, packets, rids)))

    def deliver(self, poses: np.ndarray, packets: dict[int, bytes], rids: list[int]) -> list[list[Delivery]]:
        """The deliveries each robot (by index) receives, given last step's packets by robot id:
        (packet, distance in cm, azimuth, elevation) tuples, in ``Delivery``'s field order."""
        n = len(rids)
        if not packets:
            return [[] for _ in range(n)]
        i, j, d = self.links(poses)
        if self.loss and len(i):
            keep = self.rng.random(len(i)) >= self.loss
            i, j, d = i[keep], j[keep], d[keep]
        sent = [packets.get(rid) for rid in rids]
        carried = np.array([p is not None for p in sent], dtype=bool)[j]
        i, j, d = i[carried], j[carried], d[carried]
        bearing = np.arctan2(poses[j, 1] - poses[i, 1], poses[j, 0] - poses[i, 0]) - poses[i, 2]
        bearing = (bearing + math.pi) % (2 * math.pi) - math.pi
        # Plain tuples in Delivery's field order, made by zip: a packed swarm hears 10,000
        # packets a step, and a named tuple costs eight times as much to make. Pairs come
        # receiver by receiver (senders ascending), so each inbox is a slice.
        arrivals = list(zip([sent[s] for s in j.tolist()], (d * 100.0).tolist(), bearing.tolist(), repeat(0.0)))
        bounds = np.searchsorted(i, np.arange(n + 1)).tolist()
        return [arrivals[a:b] for a, b in zip(bounds, bounds[1:])]
