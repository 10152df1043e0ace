"""A recording as one self-contained HTML page (``buzzpy view run.bzr``).

The page needs no server: the viewer's script and style are inlined, and the run is one
gzip-compressed, base64-encoded block that the browser unpacks with its own
``DecompressionStream``. The block is a small JSON index followed by binary arrays (poses,
radio links, map cells) that the script reads as typed arrays without copying.

Long runs are thinned for the page, never for the recording: poses are kept every
``every``-th step so that the page holds at most ``MAX_ROBOT_FRAMES`` robot positions (a
3-hour run of 128 robots plays at 2.5 frames per simulated second); every change of a value,
message, stigmergy entry or map cell is kept with its own step.
"""
from __future__ import annotations

import base64
import gzip
import json
import math
import struct
from importlib import resources

import numpy as np

from buzzpy.replay.format import POSE_SCALE, Recording

MAX_ROBOT_FRAMES = 4_000_000
MAX_SENT_LISTS = 400_000    # messages-sent lists the page keeps (a mission's change every step)
LINK_KEY_EVERY = 50         # frames between full link sets (the page replays deltas from the last one)
PHASE_SAMPLES = 400         # points of the mission-phase timeline


class _Blobs:
    """Binary arrays laid end to end, 8-byte aligned; the index says where each lies."""

    def __init__(self) -> None:
        self.parts: list[bytes] = []
        self.size = 0
        self.index: dict[str, list] = {}

    def add(self, name: str, array: np.ndarray) -> None:
        data = np.ascontiguousarray(array).tobytes()
        self.index[name] = [self.size, str(array.dtype.newbyteorder("<").str.lstrip("<|")), int(array.size)]
        pad = -len(data) % 8
        self.parts.append(data + b"\0" * pad)
        self.size += len(data) + pad


def frame_steps(steps: int, robots: int, max_robot_frames: int = MAX_ROBOT_FRAMES) -> tuple[int, np.ndarray]:
    """(every, the steps shown): every ``every``-th step, and always the last one."""
    every = max(1, math.ceil(steps * max(robots, 1) / max_robot_frames))
    shown = np.arange(1, steps + 1, every)
    if steps and shown[-1] != steps:
        shown = np.append(shown, steps)
    return every, shown


def _links(events: list, shown: np.ndarray, blobs: _Blobs) -> None:
    """Link sets at the shown steps: a full set every LINK_KEY_EVERY frames, deltas between."""
    data: list[np.ndarray] = []
    offset = 0
    frames = np.zeros((len(shown), 3), dtype=np.uint32)      # per frame: start, added, removed
    keys = np.zeros((math.ceil(len(shown) / LINK_KEY_EVERY), 2), dtype=np.uint32)   # start, count
    current: set[int] = set()
    previous: set[int] = set()
    k = 0
    for f, step in enumerate(shown.tolist()):
        while k < len(events) and events[k][0] <= step:
            _, added, removed = events[k]
            current.difference_update(np.frombuffer(removed, dtype="<u4").tolist())
            current.update(np.frombuffer(added, dtype="<u4").tolist())
            k += 1
        if f % LINK_KEY_EVERY == 0:
            full = np.array(sorted(current), dtype=np.uint32)
            keys[f // LINK_KEY_EVERY] = (offset, len(full))
            data.append(full)
            offset += len(full)
        add = np.array(sorted(current - previous), dtype=np.uint32)
        rem = np.array(sorted(previous - current), dtype=np.uint32)
        frames[f] = (offset, len(add), len(rem))
        data += [add, rem]
        offset += len(add) + len(rem)
        previous = set(current)
    blobs.add("link_data", np.concatenate(data) if data else np.zeros(0, dtype=np.uint32))
    blobs.add("link_frames", frames.ravel())
    blobs.add("link_keys", keys.ravel())


def _maps(events: list, blobs: _Blobs) -> list:
    """Guides' map changes: their cells and values end to end, and [step, robot, start, count]."""
    index, cells, values, start = [], [], [], 0
    for step, robot, idx, val in events:
        n = len(val)
        index.append([step, robot, start, n])
        cells.append(np.frombuffer(idx, dtype="<u4"))
        values.append(np.frombuffer(val, dtype=np.uint8))
        start += n
    blobs.add("map_cells", np.concatenate(cells) if cells else np.zeros(0, dtype=np.uint32))
    blobs.add("map_values", np.concatenate(values) if values else np.zeros(0, dtype=np.uint8))
    return index


def sampled_sent(events: list, robots: int, shown: np.ndarray, limit: int = MAX_SENT_LISTS) -> tuple[list, int]:
    """(the sent lists the page keeps, every how many shown frames): all of them when they
    fit, else each robot's list as it was at every k-th shown frame."""
    if len(events) <= limit:
        return events, 0
    stride = max(1, math.ceil(robots * len(shown) / limit))
    at = shown[::stride]
    kept: list = []
    by_robot: list[list] = [[] for _ in range(robots)]
    for e in events:
        by_robot[e[1]].append(e)
    for mine in by_robot:
        if not mine:
            continue
        steps = np.array([e[0] for e in mine])
        picks = np.unique(np.searchsorted(steps, at, side="right") - 1)
        kept += [mine[k] for k in picks.tolist() if k >= 0]
    kept.sort(key=lambda e: e[0])
    return kept, stride


def phases(rec: Recording, name: str = "mission", samples: int = PHASE_SAMPLES) -> dict | None:
    """How many robots were in each value of ``name`` over the run, at ``samples`` steps."""
    watched = rec.header["watched"]
    if name not in watched or not rec.steps:
        return None
    k = watched.index(name)
    changes = [(s, r, v) for s, r, key, v in rec.events["values"] if key == k]
    at = np.unique(np.linspace(1, rec.steps, min(samples, rec.steps)).round().astype(int))
    labels: list = []
    current = [None] * len(rec.header["robots"])
    counts, c = [], 0
    for step in at.tolist():
        while c < len(changes) and changes[c][0] <= step:
            _, robot, value = changes[c]
            current[robot] = value
            if value not in labels:
                labels.append(value)
            c += 1
        counts.append([sum(1 for v in current if v == label) for label in labels])
    width = len(labels)
    return {"name": name, "labels": [str(v) for v in labels], "steps": at.tolist(),
            "counts": [row + [0] * (width - len(row)) for row in counts]}


def page_data(rec: Recording, max_robot_frames: int = MAX_ROBOT_FRAMES) -> bytes:
    """The page's data block: a JSON index, then the binary arrays it points into."""
    n = len(rec.header["robots"])
    every, shown = frame_steps(rec.steps, n, max_robot_frames)
    blobs = _Blobs()
    arena = dict(rec.header["arena"])
    blobs.add("grid", np.frombuffer(arena.pop("grid"), dtype=np.uint8))
    blobs.add("poses", rec.pose_codes[shown - 1] if len(shown) else np.zeros(0, dtype="<i2"))
    _links(rec.events["links"], shown, blobs)
    map_index = _maps(rec.events["maps"], blobs)
    record = rec.record or {}
    sent, sent_stride = sampled_sent(rec.events["sent"], n, shown, MAX_SENT_LISTS)
    meta = {
        "header": {**{k: v for k, v in rec.header.items() if k != "arena"}, "arena": arena},
        "steps": rec.steps, "every": every, "frames": shown.tolist(), "pose_scale": list(POSE_SCALE),
        "outcome": rec.outcome, "complete": rec.complete,
        "metrics": record.get("metrics", {}), "faults": record.get("faults", []),
        "events": {**{k: _finite(rec.events[k]) for k in ("values", "leds", "logs", "stig")}, "sent": _finite(sent)},
        "sent_every_s": sent_stride * every / rec.header["step_hz"] if sent_stride else 0,
        "maps": map_index, "phases": phases(rec), "blobs": blobs.index,
    }
    text = json.dumps(meta, separators=(",", ":"), default=str).encode()
    pad = -(len(text) + 4) % 8
    return struct.pack("<I", len(text) + pad) + text + b" " * pad + b"".join(blobs.parts)


def build_page(rec: Recording, title: str, max_robot_frames: int = MAX_ROBOT_FRAMES) -> str:
    """The whole page as HTML text."""
    data = base64.b64encode(gzip.compress(page_data(rec, max_robot_frames), compresslevel=6)).decode()
    folder = resources.files("buzzpy.replay")
    html = (folder / "viewer.html").read_text(encoding="utf-8")
    return (html.replace("{{TITLE}}", _escape(title))
                .replace("/*{{STYLE}}*/", (folder / "viewer.css").read_text(encoding="utf-8"))
                .replace("/*{{SCRIPT}}*/", (folder / "viewer.js").read_text(encoding="utf-8"))
                .replace("{{DATA}}", data))


def _finite(obj):
    """The same data with every NaN or infinity as text: JSON has no such numbers."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    if isinstance(obj, list):
        return [_finite(x) for x in obj]
    return obj


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
