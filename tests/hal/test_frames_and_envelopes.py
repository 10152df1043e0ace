"""The serial protocol and the Zenoh envelope, without a line or a network."""
from __future__ import annotations

import math

from hypothesis import given, settings, strategies as st

from buzzpy.hal import frames
from buzzpy.hal.zenoh_medium import Envelopes, seal
from buzzpy.swarm.packet import header


def sensor_frame() -> frames.SensorFrame:
    return frames.SensorFrame((0.05,) + (math.inf,) * 7, (1.25, math.inf, 0.3, math.inf, 2.0), (0.01, 0.0, -0.02), 1)


def test_frames_round_trip_with_their_values():
    reader = frames.FrameReader()
    data = (frames.encode(frames.WHEELS, 7, frames.wheels_payload(12.5, -3.0)) + frames.encode(frames.STOP, 8)
            + frames.encode(frames.SENSORS, 9, frames.sensors_payload(sensor_frame())))
    got = reader.feed(data)
    assert [(k, s) for k, s, _ in got] == [(frames.WHEELS, 7), (frames.STOP, 8), (frames.SENSORS, 9)]
    assert frames.parse_wheels(got[0][2]) == (12.5, -3.0)
    parsed = frames.parse_sensors(got[2][2])
    assert parsed.proximity_m[0] == 0.05 and math.isinf(parsed.proximity_m[1])
    assert parsed.ultrasound_m == (1.25, math.inf, 0.3, math.inf, 2.0)
    assert parsed.odometry[2] == frames.parse_sensors(frames.sensors_payload(sensor_frame())).odometry[2]
    assert parsed.status == 1 and reader.stats()["bad_frames"] == 0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.one_of(st.binary(max_size=30), st.integers(0, 255)), max_size=12),
       st.integers(1, 7))
def test_garbage_between_frames_is_skipped_and_every_good_frame_survives(noise, chunk):
    """Random bytes (including stray sync bytes and cut frames) never lose a good frame
    that follows them, whatever the chunking of the stream."""
    good = [frames.encode(frames.WHEELS, n, frames.wheels_payload(n, -n)) for n in range(len(noise))]
    stream = b""
    for junk, frame in zip(noise, good):
        stream += (junk if isinstance(junk, bytes) else frames.SYNC + bytes([junk])) + frame
    reader = frames.FrameReader()
    got = []
    for k in range(0, len(stream), chunk):
        got += reader.feed(stream[k:k + chunk])
    wanted = [(frames.WHEELS, n, frames.wheels_payload(n, -n)) for n in range(len(noise))]
    assert [g for g in got if g in wanted] == wanted


def test_a_corrupted_frame_is_counted_and_a_gap_in_sequence_numbers_too():
    reader = frames.FrameReader()
    bad = bytearray(frames.encode(frames.WHEELS, 1, frames.wheels_payload(1, 1)))
    bad[7] ^= 0xFF
    reader.feed(frames.encode(frames.HEARTBEAT, 0) + bytes(bad) + frames.encode(frames.HEARTBEAT, 5))
    stats = reader.stats()
    assert stats["frames"] == 2 and stats["bad_frames"] >= 1 and stats["lost_frames"] == 4


def test_envelopes_signed_forged_oversized_rejected_and_mismatched():
    packet = header(3) + b"\x90"
    key = b"swarm secret"
    signed = Envelopes("s", key=key, accepted={1, 3})
    assert signed.open(seal("s", 3, packet, key)) == (3, packet)
    assert signed.open(seal("s", 3, packet, b"wrong key")) is None              # forged
    assert signed.open(seal("s", 3, packet, None)) is None                      # unsigned
    assert signed.open(seal("other swarm", 3, packet, key)) is None            # signed for another swarm
    assert signed.open(seal("s", 2, header(2), key)) is None                    # not an accepted id
    assert signed.open(seal("s", 1, packet, key)) is None                       # claims another sender
    assert signed.open(b"\x42") is None and signed.open(b"garbage!" * 3) is None
    assert signed.open(seal("s", 3, packet + b"x" * 600, key)) is None          # over budget + margin
    assert {k: v for k, v in signed.stats.items() if k != "received"} == {
        "accepted": 1, "forged": 2, "unsigned": 1, "rejected": 1, "malformed": 3, "oversized": 1}
    open_swarm = Envelopes("s")
    assert open_swarm.open(seal("s", 3, packet, None)) == (3, packet)
    assert open_swarm.open(seal("s", 3, packet, key)) == (3, packet)            # readable without the key


def test_a_robot_config_refuses_what_it_does_not_know(tmp_path):
    import pytest
    from buzzpy.hal.config import ConfigError, RobotConfig
    path = tmp_path / "r.toml"
    path.write_text('id = 2\nkind = "guide"\n[zenoh]\nlisten = ["tcp/127.0.0.1:0"]\n[security]\nkey = "k"\n'
                    'accepted_ids = [1, 2]\n')
    config = RobotConfig.load(str(path), swarm="lab")
    assert (config.id, config.kind, config.swarm, config.key(), config.accepted_ids()) == (2, "guide", "lab", b"k", {1, 2})
    path.write_text('[zenoh]\nlisten_on = ["x"]\n')
    with pytest.raises(ConfigError, match=r"unknown \[zenoh\] settings: listen_on"):
        RobotConfig.load(str(path))
    path.write_text('kind = "drone"\nrate = 3\n')
    with pytest.raises(ConfigError, match="unknown settings: rate"):
        RobotConfig.load(str(path))
    with pytest.raises(ConfigError, match="kind must be worker or guide"):
        RobotConfig.load(None, kind="drone")


def test_detections_from_a_tag_detector_give_range_and_bearing():
    import msgpack
    import pytest
    zenoh = pytest.importorskip("zenoh")
    from buzzpy.hal.neighbours import Detections
    session = zenoh.open(zenoh.Config.from_json5(
        '{mode: "peer", listen: {endpoints: []}, connect: {endpoints: []}, scouting: {multicast: {enabled: false}}}'))
    try:
        source = Detections(session, "tags", 4, range_m=3.0)
        session.put("buzz/tags/detections/4", msgpack.packb({1: [1.5, 0.25], 2: [5.0, 1.0]}))
        session.put("buzz/tags/detections/4", b"\xc1")
        import time
        time.sleep(0.2)
        source.update()
        assert source.geometry(4, 1) == (150.0, 0.25)
        assert source.geometry(4, 2) is None          # farther than the range limit
        assert source.geometry(4, 3) is None          # never seen
        assert source.malformed == 1
        source.close()
    finally:
        session.close()
