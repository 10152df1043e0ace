"""The coverage reporter: the first time each 0.5 m block was visited, for few and many robots."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from buzzpy.sim.arena import Arena
from buzzpy.sim.metrics import CoverageReporter


@pytest.mark.parametrize("robots", [5, 200])  # a Python loop below 33 robots, numpy above
def test_first_visits_are_the_earliest_time_each_block_held_a_robot(robots):
    rng = np.random.default_rng(robots)
    world = SimpleNamespace(arena=Arena(np.zeros((100, 100), bool), 0.1), poses=None, time_s=0.0)
    reporter = CoverageReporter(world)  # 0.5 m blocks: 20 x 20
    expected = np.full((20, 20), np.inf)
    for step in range(1, 40):
        world.time_s = step * 0.1
        xy = rng.uniform(-1.0, 11.0, (robots, 2))  # some outside the arena: counted at its edge
        world.poses = np.column_stack([xy, np.zeros(robots)])
        reporter.record(world)
        for x, y in xy:
            ix, iy = min(max(int(x / 0.5), 0), 19), min(max(int(y / 0.5), 0), 19)
            expected[iy, ix] = min(expected[iy, ix], world.time_s)
    assert np.array_equal(reporter.first_visit_s, expected)


@pytest.mark.parametrize("robots", [3, 60])
def test_the_papers_explored_area_counts_1m_cells_whose_centre_came_within_1m_of_a_robot(robots):
    rng = np.random.default_rng(robots)
    world = SimpleNamespace(arena=Arena(np.zeros((100, 100), bool), 0.1), poses=None, time_s=0.0)
    reporter = CoverageReporter.paper(world)   # 1 m cells: 10 x 10
    expected = np.full((10, 10), np.inf)
    centres = np.stack(np.meshgrid(np.arange(10) + 0.5, np.arange(10) + 0.5), axis=-1)   # [iy, ix, (x, y)]
    for step in range(1, 30):
        world.time_s = step * 0.1
        xy = rng.uniform(-0.5, 10.5, (robots, 2))
        world.poses = np.column_stack([xy, np.zeros(robots)])
        reporter.record(world)
        for x, y in xy:
            near = np.hypot(centres[..., 0] - x, centres[..., 1] - y) <= 1.0
            expected[near] = np.minimum(expected[near], world.time_s)
    assert np.array_equal(reporter.first_visit_s, expected)
    # a robot standing still covers nothing new, and costs nothing
    before = reporter.first_visit_s.copy()
    world.time_s = 99.0
    reporter.record(world)
    assert np.array_equal(reporter.first_visit_s, before)


def test_the_papers_footprint_loop_and_numpy_paths_agree_exactly():
    """Few robots take a Python loop, many take numpy: the same walk must give the same times,
    including moves below the re-placing threshold and robots leaving the arena."""
    rng = np.random.default_rng(7)
    arena = Arena(np.zeros((150, 150), bool), 0.1)
    walks = np.cumsum(rng.normal(0.0, 0.2, (200, 6, 2)), axis=0) + 7.5
    walks[50:60, 2] = walks[50, 2] + rng.normal(0.0, 0.002, (10, 2))   # creeping: under 1 cm a step
    walks[:, 5] *= 2.2                                                   # wanders out of the arena
    times = []
    for few_robots in (32, 0):
        world = SimpleNamespace(arena=arena, poses=None, time_s=0.0)
        reporter = CoverageReporter.paper(world)
        reporter.few_robots = few_robots
        for step, xy in enumerate(walks, 1):
            world.time_s = step * 0.1
            world.poses = np.column_stack([xy, np.zeros(len(xy))])
            reporter.record(world)
        times.append(reporter.first_visit_s)
    assert 40 < np.isfinite(times[0]).sum() < 225
    assert np.array_equal(times[0], times[1])
