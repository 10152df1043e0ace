"""The ``.bzr`` run recording: what a replay needs, written as the run goes.

A recording is a gzip stream of msgpack objects, so a run that stops half-way (a crash,
Ctrl-C) leaves every chunk written before it readable:

1. the header: the arena (obstacle grid, home, targets), the robots, the watched globals;
2. chunks of ``CHUNK_STEPS`` steps: every robot's pose at every step (int16: centimetres
   and 1/10,000 rad, so positions read back to the nearest centimetre), and what changed
   in those steps: LED colours, watched globals, radio links, log lines, the messages each
   robot sent, stigmergy entries and guides' map cells;
3. the end: the outcome and the run record (the same as ``buzzpy run --json``).

Changes are ``[step, robot index, ...]`` lists, so a reader finds the state at any step
by taking the last change at or before it. Nothing here imports the simulator: a
recording is read (and viewed) anywhere msgpack is.
"""
from __future__ import annotations

import gzip
from dataclasses import dataclass, field
from typing import Any, BinaryIO

import msgpack

FORMAT = "buzzpy-run"
VERSION = 1
CHUNK_STEPS = 100
POSE_SCALE = (100.0, 100.0, 10_000.0)   # cm, cm, 1/10,000 rad: each fits an int16 in a 120 m arena
EVENT_KINDS = ("leds", "values", "links", "logs", "sent", "stig", "maps")


class RecordingError(ValueError):
    """A file that is not a buzzpy recording, or one this version cannot read."""


class RecordingWriter:
    """Writes a recording object by object; ``close`` without ``end`` leaves it incomplete."""

    def __init__(self, path: str, header: dict):
        self._file: BinaryIO = gzip.open(path, "wb", compresslevel=6)
        self._packer = msgpack.Packer(use_bin_type=True)
        self.write({"format": FORMAT, "version": VERSION, **header})

    def write(self, obj: dict) -> None:
        self._file.write(self._packer.pack(obj))

    def end(self, outcome: dict, record: dict) -> None:
        self.write({"end": {"outcome": outcome, "record": record}})

    def close(self) -> None:
        self._file.close()


@dataclass
class Recording:
    """A recording read back: the header, every step's poses, the change lists, the end."""

    header: dict
    pose_codes: Any                              # numpy int16 [steps, robots, 3], as stored (POSE_SCALE)
    events: dict[str, list] = field(default_factory=dict)
    outcome: dict | None = None                  # None: the run stopped before its end was written
    record: dict | None = None

    @property
    def poses(self) -> Any:
        """Every step's poses, [steps, robots, 3]: x m, y m, yaw rad (step k at index k - 1)."""
        import numpy as np
        return self.pose_codes.astype(np.float64) / np.array(POSE_SCALE)

    @property
    def steps(self) -> int:
        return len(self.pose_codes)

    @property
    def complete(self) -> bool:
        return self.outcome is not None

    def value(self, robot: int, name: str, step: int) -> Any:
        """A watched global's value on robot index ``robot`` after ``step`` (1-based), or None."""
        k = self.header["watched"].index(name)
        found = None
        for s, r, key, v in self.events["values"]:
            if s > step:
                break
            if r == robot and key == k:
                found = v
        return found


def read_recording(path: str) -> Recording:
    """Read a whole recording; an unreadable or foreign file is a ``RecordingError``."""
    import numpy as np
    try:
        with gzip.open(path, "rb") as f:
            objects = list(_objects(f))
    except (OSError, EOFError, ValueError, msgpack.UnpackException) as err:
        raise RecordingError(f"{path}: not a readable buzzpy recording ({err})") from None
    if not objects or not isinstance(objects[0], dict) or objects[0].get("format") != FORMAT:
        raise RecordingError(f"{path}: not a buzzpy recording")
    header = objects[0]
    if header.get("version") != VERSION:
        raise RecordingError(f"{path}: recording format {header.get('version')}, this buzzpy reads {VERSION}")
    n = len(header["robots"])
    pose_parts, events = [], {kind: [] for kind in EVENT_KINDS}
    outcome = record = None
    for obj in objects[1:]:
        if "chunk" in obj:
            raw = np.frombuffer(obj["poses"], dtype="<i2").reshape(-1, n, 3)
            pose_parts.append(raw)
            for kind in EVENT_KINDS:
                events[kind].extend(obj.get(kind, ()))
        elif "end" in obj:
            outcome, record = obj["end"]["outcome"], obj["end"]["record"]
    codes = np.concatenate(pose_parts) if pose_parts else np.zeros((0, n, 3), dtype="<i2")
    return Recording(header, codes, events, outcome, record)


def _objects(f: BinaryIO):
    """The msgpack objects of a recording; a stream cut short ends at the last whole object."""
    unpacker = msgpack.Unpacker(raw=False, strict_map_key=False, max_buffer_size=1 << 30)
    while True:
        try:
            data = f.read(1 << 20)
        except EOFError:          # gzip cut short: keep what was whole
            data = b""
        if not data:
            break
        unpacker.feed(data)
        yield from unpacker
