"""Where a guide places the source from the distances its radiation readings give."""
from __future__ import annotations

import math

import pytest

from buzzpy.behaviours.explorer import trilaterate

SOURCE = (3.0, 4.0)


def readings(points):
    return [(x, y, math.hypot(x - SOURCE[0], y - SOURCE[1])) for x, y in points]


def test_readings_around_the_source_fix_it():
    fix = trilaterate(readings([(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.5, 2.0)]))
    assert fix == pytest.approx(SOURCE)


def test_readings_down_a_corridor_at_the_source_fix_it_on_that_line():
    """A guide that drove straight at the source (or down a corridor ending there) has all
    its readings on one line; they still say how far along it the source lies."""
    fix = trilaterate(readings([(3.0, -1.0 + 0.4 * k) for k in range(8)]))   # x = 3, heading north
    assert fix == pytest.approx(SOURCE, abs=1e-6)


def test_readings_on_a_line_beside_the_source_give_its_foot_on_that_line():
    """Beside the line the side is unknown: the foot is as far off as the source is from the
    line, closer than the nearest reading."""
    points = [(-2.0 + 0.5 * k, 1.0) for k in range(6)]       # y = 1, up to x = 0.5
    fix = trilaterate(readings(points))
    assert fix == pytest.approx((3.0, 1.0), abs=1e-6)
    nearest = min(math.hypot(x - SOURCE[0], y - SOURCE[1]) for x, y in points)
    assert math.hypot(fix[0] - SOURCE[0], fix[1] - SOURCE[1]) < nearest


def test_readings_bunched_together_fix_nothing():
    assert trilaterate(readings([(0.0, 0.0), (0.1, 0.0), (0.2, 0.0), (0.3, 0.0)])) is None
    assert trilaterate(readings([(0.0, 0.0), (1.0, 0.0)])) is None
