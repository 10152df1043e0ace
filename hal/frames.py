"""The serial protocol between a robot's computer (the host) and its differential-drive base.

Every frame is::

    0xB5 0x62 | length (1 byte) | sequence (1 byte) | type (1 byte) | payload | CRC-16 (2 bytes, big-endian)

``length`` counts the payload; the CRC (CRC-CCITT, ``binascii.crc_hqx`` with initial value
0xFFFF) covers length, sequence, type and payload. Each side numbers its frames 0..255 and
wraps; a receiver counts the frames missing between two sequence numbers. Bytes that do not
make a valid frame (noise, a cut frame) are skipped up to the next sync pair and counted.

| type | direction | payload (little-endian) |
|---|---|---|
| ``WHEELS`` 0x01 | host -> base | left, right wheel speeds: 2 x float32, cm/s |
| ``STOP`` 0x02 | host -> base | none: wheels to zero now |
| ``HEARTBEAT`` 0x03 | both | none: "I am here" (the host sends WHEELS every step, which counts too) |
| ``SENSORS`` 0x10 | base -> host | 8 proximity + 5 ultrasound ranges: 13 x uint16 mm (0xFFFF: nothing in range); odometry since the last SENSORS: forward m, left m, turn rad (3 x float32); status (1 byte) |

Status bits: 0x01 the base stopped its wheels because the host went silent (its watchdog),
0x02 the wheels are stopped by a STOP.

The base stops its wheels when no valid frame has come from the host for its timeout
(0.5 s by default); the host marks the base lost when no SENSORS frame has come for its own.
"""
from __future__ import annotations

import math
import struct
from binascii import crc_hqx
from dataclasses import dataclass

SYNC = b"\xb5\x62"
WHEELS, STOP, HEARTBEAT, SENSORS = 0x01, 0x02, 0x03, 0x10
STATUS_WATCHDOG, STATUS_STOPPED = 0x01, 0x02
N_PROXIMITY, N_ULTRASOUND = 8, 5
_WHEELS = struct.Struct("<ff")
_SENSORS = struct.Struct(f"<{N_PROXIMITY + N_ULTRASOUND}H3fB")
PAYLOAD_SIZES = {WHEELS: _WHEELS.size, STOP: 0, HEARTBEAT: 0, SENSORS: _SENSORS.size}
NOTHING_MM = 0xFFFF


@dataclass(frozen=True)
class SensorFrame:
    proximity_m: tuple[float, ...]      # math.inf where nothing is in range
    ultrasound_m: tuple[float, ...]
    odometry: tuple[float, float, float]   # forward m, left m, turn rad since the last frame
    status: int = 0


def encode(kind: int, seq: int, payload: bytes = b"") -> bytes:
    body = bytes((len(payload), seq & 0xFF, kind)) + payload
    return SYNC + body + crc_hqx(body, 0xFFFF).to_bytes(2, "big")


def wheels_payload(left_cms: float, right_cms: float) -> bytes:
    return _WHEELS.pack(left_cms, right_cms)


def parse_wheels(payload: bytes) -> tuple[float, float]:
    return _WHEELS.unpack(payload)


def _mm(distance_m: float) -> int:
    if not math.isfinite(distance_m) or distance_m < 0:
        return NOTHING_MM
    return min(int(round(distance_m * 1000)), NOTHING_MM - 1)


def sensors_payload(frame: SensorFrame) -> bytes:
    ranges = [_mm(d) for d in frame.proximity_m] + [_mm(d) for d in frame.ultrasound_m]
    return _SENSORS.pack(*ranges, *frame.odometry, frame.status)


def parse_sensors(payload: bytes) -> SensorFrame:
    values = _SENSORS.unpack(payload)
    ranges = [math.inf if v == NOTHING_MM else v / 1000.0 for v in values[:N_PROXIMITY + N_ULTRASOUND]]
    odometry = tuple(values[N_PROXIMITY + N_ULTRASOUND:N_PROXIMITY + N_ULTRASOUND + 3])
    return SensorFrame(tuple(ranges[:N_PROXIMITY]), tuple(ranges[N_PROXIMITY:]), odometry, values[-1])


class FrameReader:
    """Turns a byte stream into (type, sequence, payload) frames, counting what it drops."""

    def __init__(self) -> None:
        self._buf = bytearray()
        self.frames = 0
        self.bad_frames = 0          # a sync pair whose frame failed its CRC, length or type
        self.skipped_bytes = 0       # bytes outside any valid frame
        self.lost_frames = 0         # sequence numbers skipped by the sender's frames we got
        self._last_seq: int | None = None

    def feed(self, data: bytes) -> list[tuple[int, int, bytes]]:
        buf = self._buf
        buf.extend(data)
        out = []
        while True:
            start = buf.find(SYNC)
            if start < 0:
                keep = 1 if buf.endswith(SYNC[:1]) else 0   # a sync pair may be cut in two
                self.skipped_bytes += len(buf) - keep
                del buf[:len(buf) - keep]
                return out
            if start:
                self.skipped_bytes += start
                del buf[:start]
            if len(buf) < 5:
                return out
            length, seq, kind = buf[2], buf[3], buf[4]
            if PAYLOAD_SIZES.get(kind) != length:
                self._reject(buf)
                continue
            end = 5 + length + 2
            if len(buf) < end:
                return out
            body = bytes(buf[2:5 + length])
            if crc_hqx(body, 0xFFFF) != int.from_bytes(buf[5 + length:end], "big"):
                self._reject(buf)
                continue
            payload = bytes(buf[5:5 + length])
            del buf[:end]
            self._count_sequence(seq)
            self.frames += 1
            out.append((kind, seq, payload))

    def _reject(self, buf: bytearray) -> None:
        """Not a frame after all: skip this sync byte and look for the next pair."""
        self.bad_frames += 1
        self.skipped_bytes += 1
        del buf[:1]

    def _count_sequence(self, seq: int) -> None:
        if self._last_seq is not None:
            self.lost_frames += (seq - self._last_seq - 1) % 256
        self._last_seq = seq

    def stats(self) -> dict:
        return {"frames": self.frames, "bad_frames": self.bad_frames, "skipped_bytes": self.skipped_bytes,
                "lost_frames": self.lost_frames}
