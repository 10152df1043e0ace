"""Recording a simulated run for replay (``buzzpy run ... --record run.bzr``).

``RunRecorder`` is a world reporter: after every step it takes the robots' poses and
whatever changed (LEDs, watched globals, who heard whom, log lines, messages sent,
stigmergy entries, guides' maps) and writes it in chunks (``buzzpy/replay/format.py``).
It only reads: packets are decoded in a VM of its own, so a recorded run is the same
run as an unrecorded one.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from buzzpy.replay.format import CHUNK_STEPS, POSE_SCALE, RecordingWriter
from buzzpy.swarm.messages import TYPE_NAMES, Broadcast, SwarmList, VstigEntryMessage
from buzzpy.swarm.packet import PacketDecoder, sender_of
from buzzpy.swarm.state import swarm_state
from buzzpy.vm.values import describe

DEFAULT_WATCH = ("state", "mission")
TEXT_LIMIT = 120           # longest text kept for a value, message or log line
LINK_WINDOW = 10           # steps a radio link stays shown after the last packet across it

MapSource = Callable[[], dict[int, np.ndarray]]    # guide id -> int8 log-odds grid (> 0 occupied, < 0 free)


def plain(value) -> object:
    """A Buzz value as the recording keeps it: nil, numbers and strings as they are,
    anything else (tables, closures) as the text a person reads."""
    if value is None or type(value) in (int, float, str):
        return value if type(value) is not str else value[:TEXT_LIMIT]
    return describe(value)[:TEXT_LIMIT]


def message_summary(message) -> list:
    """[type, what, value] for one message: a broadcast's topic, a stigmergy's id.key, a swarm id."""
    kind = TYPE_NAMES[message.kind]
    if isinstance(message, Broadcast):
        return [kind, plain(message.topic), plain(message.value)]
    if isinstance(message, VstigEntryMessage):
        return [kind, f"{message.vstig_id}.{describe(message.key)}", plain(message.data)]
    if isinstance(message, SwarmList):
        return [kind, "", " ".join(map(str, message.swarm_ids))]
    return [kind, str(message.swarm_id), None]


class RunRecorder:
    """Reporter writing the run to ``path``; ``finish`` writes the outcome and closes it."""

    def __init__(self, world, path: str, watch: tuple[str, ...] = DEFAULT_WATCH, maps: MapSource | None = None,
                 zone_m: float | None = None, map_every_s: float = 5.0, stig_every_s: float = 1.0):
        hz = world.scenario.step_hz
        self.watch = tuple(dict.fromkeys(watch))
        self.maps = maps
        self.map_every = max(1, int(round(map_every_s * hz)))
        self.stig_every = max(1, int(round(stig_every_s * hz)))
        self.index = {r.rid: r.index for r in world.robots}
        self.writer = RecordingWriter(path, self._header(world, zone_m))
        self._poses: list[np.ndarray] = []
        self._events: dict[str, list] = {}
        self._leds = [(0, 0, 0)] * len(world.robots)
        self._values: list[list] = [[object()] * len(self.watch) for _ in world.robots]
        self._heard: dict[int, int] = {}         # link code (a << 16 | b) -> last step a packet crossed it
        self._links: set[int] = set()
        self._sent: list = [None] * len(world.robots)
        self._stig: dict[tuple, tuple] = {}
        self._grids: dict[int, np.ndarray] = {}
        self._unsent: dict[int, bytes] = {}       # last step's packets, decoded once receivers have
        self._scratch_vm = None
        self._decoder = PacketDecoder()
        self._world_decoder = world.decoder
        self._chunk_start = 1
        self._wrap_log(world)

    # ------------------------------------------------------------ set-up
    def _header(self, world, zone_m: float | None) -> dict:
        arena = world.arena
        from buzzpy.sim.robots import RADIUS_M
        header = {"scenario": world.scenario.to_dict(), "step_hz": world.scenario.step_hz, "robot_radius_m": RADIUS_M,
                  "comm_range_m": world.scenario.comm_range_m, "zone_m": zone_m,
                  "arena": {"name": arena.name, "size_m": arena.size_m, "cell_m": arena.cell_m,
                            "shape": list(arena.grid.shape), "grid": np.packbits(arena.grid.ravel()).tobytes(),
                            "home": list(arena.home), "targets": [list(t) for t in arena.targets]},
                  "robots": [{"id": r.rid, "kind": r.kind.name} for r in world.robots],
                  "watched": list(self.watch), "maps": None}
        grids = self.maps() if self.maps else {}
        if grids:
            some = next(iter(grids.values()))
            header["maps"] = {"shape": list(some.shape), "cell_m": arena.size_m / some.shape[1],
                              "every_steps": self.map_every}
        return header

    def _wrap_log(self, world) -> None:
        """Log lines pass through to the world's sink and into the recording."""
        sink = world.log

        def log(t: float, rid: int, text: str) -> None:
            self._add("logs", [world.steps, self.index.get(rid, rid), text[:TEXT_LIMIT]])
            sink(t, rid, text)
        world.log = log

    # ------------------------------------------------------------ every step
    def record(self, world) -> None:
        step = world.steps
        self._poses.append(np.round(world.poses * POSE_SCALE).astype("<i2"))
        self._record_leds(world, step)
        self._record_values(world, step)
        self._record_links(world, step)
        self._record_sent(step)
        self._unsent = {self.index[rid]: p for rid, p in world.packets.items()}
        if step % self.stig_every == 0:
            self._record_stigmergy(world, step)
        if self.maps is not None and step % self.map_every == 0:
            self._record_maps(step)
        if len(self._poses) >= CHUNK_STEPS:
            self._flush()

    def _add(self, kind: str, item: list) -> None:
        self._events.setdefault(kind, []).append(item)

    def _record_leds(self, world, step: int) -> None:
        for r in world.robots:
            leds = r.wheels.leds
            if leds != self._leds[r.index]:
                self._leds[r.index] = leds
                self._add("leds", [step, r.index, *leds])

    def _record_values(self, world, step: int) -> None:
        for r in world.robots:
            last = self._values[r.index]
            g = r.robot.vm.globals
            for k, name in enumerate(self.watch):
                value = plain(g.get(name))
                if value != last[k] or type(value) is not type(last[k]):
                    last[k] = value
                    self._add("values", [step, r.index, k, value])

    def _record_links(self, world, step: int) -> None:
        """Radio links as pairs (a, b), a < b: a link while either robot heard the other in the
        last ``LINK_WINDOW`` steps, so a lossy channel does not make links flicker. Recorded
        as the pairs added and removed at each step."""
        heard = self._heard
        for r in world.robots:
            if r.powered:
                for delivery in r.robot.last_heard:
                    sender = self.index.get(sender_of(delivery[0]))
                    if sender is not None:
                        a, b = (r.index, sender) if r.index < sender else (sender, r.index)
                        heard[a << 16 | b] = step
        expired = [code for code, seen in heard.items() if step - seen >= LINK_WINDOW]
        for code in expired:
            del heard[code]
        now = set(heard)
        added, removed = now - self._links, self._links - now
        if added or removed:
            self._links = now
            self._add("links", [step, np.array(sorted(added), dtype="<u4").tobytes(),
                                np.array(sorted(removed), dtype="<u4").tobytes()])

    def _record_sent(self, step: int) -> None:
        """Last step's packets, as the messages they carried (decoded by now, by their receivers);
        a robot's list only when it differs from the one before (most robots repeat themselves)."""
        for index, packet in self._unsent.items():
            decoded = self._world_decoder.cached(packet)
            if decoded is None:
                decoded = self._decode(packet)
            summary = [message_summary(m) for m in decoded[1]] if decoded is not None else []
            if summary != self._sent[index]:
                self._sent[index] = summary
                self._add("sent", [step - 1, index, summary])

    def _decode(self, packet: bytes):
        if self._scratch_vm is None:
            from buzzpy.vm.api import VM
            self._scratch_vm = VM(robot_id=0)
        try:
            return self._decoder.decode(self._scratch_vm, packet)
        except Exception:   # a malformed packet: the robots counted it, the recording skips it
            return None

    def _record_stigmergy(self, world, step: int) -> None:
        for r in world.robots:
            for sid, stig in swarm_state(r.robot.vm).stigmergies.items():
                for key, entry in stig.entries.items():
                    seen = (entry.timestamp, entry.robot)
                    where = (r.index, sid, key)
                    if self._stig.get(where) != seen:
                        self._stig[where] = seen
                        self._add("stig", [step, r.index, sid, describe(key)[:TEXT_LIMIT], plain(entry.data),
                                           entry.timestamp, entry.robot])

    def _record_maps(self, step: int) -> None:
        """Each guide's map as cells unknown (0), free (1), occupied (2): the cells that
        changed since its last snapshot."""
        for rid, logodds in self.maps().items():
            cells = (np.where(logodds > 0, 2, np.where(logodds < 0, 1, 0))).astype(np.uint8).ravel()
            before = self._grids.get(rid)
            changed = np.flatnonzero(cells) if before is None else np.flatnonzero(cells != before)
            self._grids[rid] = cells
            if len(changed):
                self._add("maps", [step, self.index[rid], changed.astype("<u4").tobytes(), cells[changed].tobytes()])

    # ------------------------------------------------------------ output
    def _flush(self) -> None:
        if not self._poses and not self._events:
            return
        n = len(self._poses)
        chunk = {"chunk": self._chunk_start, "steps": n,
                 "poses": np.stack(self._poses).tobytes() if n else b"", **self._events}
        self.writer.write(chunk)
        self._chunk_start += n
        self._poses, self._events = [], {}

    def finish(self, outcome: dict, record: dict) -> None:
        """The run's end: what is left, the outcome and the run record."""
        self._record_sent(self._chunk_start + len(self._poses))
        self._unsent = {}
        self._flush()
        self.writer.end(outcome, record)
        self.writer.close()

    def close(self) -> None:
        """Close without an end (the run stopped early): the chunks so far stay readable."""
        self._flush()
        self.writer.close()
