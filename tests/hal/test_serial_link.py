"""The host and an emulated base over a real pseudo-terminal (pyserial on the slave side)."""
from __future__ import annotations

import math
import time

import pytest

pytest.importorskip("serial", reason="pyserial (the [hal] extra) is not installed")

from buzzpy.hal.fake_base import FakeBase, Kinematic  # noqa: E402
from buzzpy.hal.serial_base import BaseOdometry, BaseRangers, SerialBase  # noqa: E402

pytestmark = pytest.mark.timeout(30)


class Walls(Kinematic):
    def ranges(self):
        return [0.1] + [math.inf] * 7, [1.5, math.inf, math.inf, math.inf, math.inf]


@pytest.fixture
def link():
    made = []

    def make(**options):
        base = FakeBase(**options)
        host = SerialBase(base.port, timeout_s=0.3)
        made.append((base, host))
        return base, host
    yield make
    for base, host in made:
        host.close()
        base.close()


def exchange(base, host, steps: int, wheels=(20.0, 20.0), send=True, dt=0.02):
    for _ in range(steps):
        if send:
            host.send_wheels(*wheels)
        time.sleep(dt)
        base.service()
        time.sleep(dt)
        host.poll()


def test_wheels_reach_the_base_and_its_sensors_and_odometry_reach_the_host(link):
    base, host = link(model=Walls())
    exchange(base, host, 10)
    assert base.wheels == (20.0, 20.0)
    assert not host.lost and host.latest is not None
    proximity, ultrasound = BaseRangers(host, False), BaseRangers(host, True)
    assert proximity.distances()[0] == 0.1 and ultrasound.distances()[0] == 1.5
    assert proximity.buzz_rows()[1][0] == pytest.approx(0.6)      # the ARGoS value, 1 - 0.1/0.25
    odometry = BaseOdometry(host)
    odometry.advance()
    forward, _, turn = odometry.motion()
    assert forward == pytest.approx(base.model.x, rel=0.05) and forward > 0 and turn == 0.0


def test_garbage_and_dropped_frames_are_counted_not_fatal(link):
    base, host = link(garbage=0.5, drop=0.2, seed=3)
    exchange(base, host, 40)
    stats = host.stats()
    assert stats["frames"] > 10 and stats["skipped_bytes"] > 0 and stats["lost_frames"] > 0
    assert not host.lost


def test_the_base_stops_its_wheels_when_the_host_goes_silent(link):
    base, host = link(timeout_s=0.3)
    exchange(base, host, 5)
    assert base.wheels == (20.0, 20.0)
    exchange(base, host, 12, send=False)          # about 0.5 s without a frame from the host
    assert base.wheels == (0.0, 0.0) and base.watchdog_stops == 1
    exchange(base, host, 3)
    assert base.wheels == (20.0, 20.0)               # it drives again once the host speaks


def test_the_host_marks_a_silent_base_lost_and_its_rangers_report_nothing(link):
    base, host = link(model=Walls(), silent_after_s=0.3)
    exchange(base, host, 5)
    assert not host.lost
    exchange(base, host, 15)
    assert host.lost
    assert all(math.isinf(d) for d in BaseRangers(host, False).distances())
