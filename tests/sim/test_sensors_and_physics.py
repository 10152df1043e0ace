"""Sensors against analytic geometry; collisions; communication range and budget; determinism."""
from __future__ import annotations

import math

import numpy as np
import pytest

from buzzpy.compiler.driver import compile_source
from buzzpy.sim import sensors
from buzzpy.sim.arena import finish
from buzzpy.sim.arenas import ArenaSpec
from buzzpy.sim.physics import Physics, merge_rectangles
from buzzpy.sim.robots import RADIUS_M
from buzzpy.sim.scenario import Scenario, ScenarioError
from buzzpy.sim.world import World


def box_arena(size_cells=200, cell=0.05):
    return finish(np.zeros((size_cells, size_cells), dtype=bool), cell, "box")


def no_pairs():
    return (np.zeros(0, int), np.zeros(0, int))


def test_ultrasound_sees_a_wall_at_a_known_distance_and_angle():
    arena = box_arena()  # 10 m box, the wall's inner face at x = 9.95
    pose = np.array([[8.95, 5.0, 0.0]])  # facing the east wall, 1 m from its face
    d = sensors.rangers(arena, pose, sensors.ULTRASOUND, RADIUS_M, no_pairs())[0]
    assert d[0] == pytest.approx(1.0 - RADIUS_M, abs=0.03)                       # straight ahead
    assert d[1] == pytest.approx(1.0 / math.cos(math.radians(45)) - RADIUS_M, abs=0.04)   # 45 degrees left
    assert math.isinf(d[2])                                                      # 90 degrees: 5 m, out of range


def test_proximity_window_and_other_robots():
    arena = box_arena()
    poses = np.array([[5.0, 5.0, 0.0], [5.0 + 2 * RADIUS_M + 0.1, 5.0, math.pi]])
    i, j, _ = sensors.close_pairs(poses, 3.0)
    d = sensors.rangers(arena, poses, sensors.IR, RADIUS_M, (i, j))
    assert d[0, 0] == pytest.approx(0.1, abs=0.01)   # the other robot's body, 10 cm ahead
    assert d[1, 0] == pytest.approx(0.1, abs=0.01)   # and it sees us
    assert math.isinf(d[0, 4])                        # nothing behind within 0.25 m


def test_lidar_ray_zero_points_ahead_and_rays_go_counter_clockwise():
    arena = box_arena()
    pose = np.array([[5.0, 8.0, math.pi / 2]])  # facing north, 1.95 m from the north wall's face
    scan = sensors.lidar(arena, pose, 4, 4.0, RADIUS_M, no_pairs())[0]
    assert scan[0] == pytest.approx(1.95 - RADIUS_M, abs=0.03)
    assert math.isinf(scan[1]) and math.isinf(scan[3])  # west and east walls are 4.95 m away
    assert math.isinf(scan[2])


def test_radiation_and_beacon_models():
    pos = np.array([[0.0, 0.0], [4.0, 3.0], [10.0, 0.0]])
    detected, intensity = sensors.radiation(pos, [(0.0, 0.0)], 5.0)
    assert detected.tolist() == [True, True, False]
    assert intensity[1] == pytest.approx(1 / 26)
    rssi = sensors.beacon(pos, (0.0, 0.0), None, p0_db=40, exponent=2)
    assert rssi[1] == pytest.approx(40 + 20 * math.log10(5))
    assert rssi[0] < rssi[1] < rssi[2]


def test_merged_rectangles_cover_exactly_the_obstacle_cells():
    rng = np.random.default_rng(3)
    grid = rng.random((40, 50)) < 0.3
    covered = np.zeros_like(grid)
    for x0, y0, x1, y1 in merge_rectangles(grid):
        assert not covered[y0:y1, x0:x1].any()
        covered[y0:y1, x0:x1] = True
    assert np.array_equal(covered, grid)


def test_a_robot_driving_into_a_wall_stops_at_it_and_robots_do_not_overlap():
    arena = box_arena()
    physics = Physics(arena, RADIUS_M)
    for k in range(3):
        physics.add_robot(9.0, 4.0 + 0.15 * k, 0.0)
    for _ in range(50):
        poses = physics.poses()
        physics.drive(np.full(3, 0.5), np.zeros(3), poses[:, 2])
        physics.advance(0.1)
    poses = physics.poses()
    assert (poses[:, 0] <= 9.95 - RADIUS_M + 0.01).all()
    d = np.hypot(*(poses[:, None, :2] - poses[None, :, :2]).transpose(2, 0, 1))
    assert (d[np.triu_indices(3, 1)] >= 2 * RADIUS_M - 0.01).all()


COUNTER = """
heard = {}
neighbors.listen("hi", function(topic, value, rid) { heard[rid] = 1 })
function step() {
  neighbors.broadcast("hi", id)
  n = size(heard)
  ahead = proximity[0].value
}
"""


def make_world(src, tmp_path, **kw):
    path = tmp_path / "s.bzz"
    path.write_text(src)
    scenario = Scenario(script=str(path), **kw)
    return World(scenario, compile_source(src, str(path)))


def test_robots_hear_each_other_only_within_the_communication_range(tmp_path):
    world = make_world(COUNTER, tmp_path, arena=ArenaSpec("empty", 30), workers=4, comm_range_m=10.0,
                       placement="random", seed=2)
    for _ in range(5):
        world.step()
    pos = world.poses[:, :2]
    for r in world.robots:
        d = np.hypot(*(pos - pos[r.index]).T)
        expected = int(((d < 10.0) & (d > 0)).sum())
        assert r.robot.vm.get_global("n") == expected


def test_the_byte_budget_applies_inside_the_simulator(tmp_path):
    src = "function step() { var i = 0 while(i < 40) { neighbors.broadcast('x', i) i = i + 1 } }"
    world = make_world(src, tmp_path, arena=ArenaSpec("empty", 15), workers=2, budget_bytes=100)
    world.step()
    assert all(len(p) <= 100 for p in world.packets.values())
    c = world.robots[0].robot.counters
    assert 0 < c.sent[0] < 40 and c.deferred[0] > 0


def test_workers_get_no_position_and_guides_do(tmp_path):
    src = ("function step() { has_position = (pose.position != nil)  yaw = pose.orientation.yaw\n"
           "  has_lidar = istable(lidar)  has_sonar = istable(ultrasound) }")
    world = make_world(src, tmp_path, arena=ArenaSpec("empty", 15), guides=1, workers=1)
    world.step()
    guide, worker = (r.robot.vm for r in world.robots)
    assert [guide.get_global(k) for k in ("has_position", "has_lidar", "has_sonar")] == [1, 1, 1]
    assert [worker.get_global(k) for k in ("has_position", "has_lidar", "has_sonar")] == [0, 0, 1]
    assert isinstance(worker.get_global("yaw"), float)  # a worker knows its heading


def test_each_kind_detects_the_source_within_its_own_sensing_range(tmp_path):
    """The paper doubles the workers' sensing range (Fig. A4): a scenario sets it per kind."""
    src = "function step() { seen = radiation.detected }"
    world = make_world(src, tmp_path, arena=ArenaSpec("empty", 30, target_angles_deg=(45.0,)), guides=3,
                       workers=3, placement="random", seed=4, worker_sensing_m=10.0)
    world.step()
    for who in (0, 3):            # the source 7 m from a guide, then 7 m from a worker
        world.arena.targets[:] = [tuple(world.poses[who, :2] + np.array([0.0, 7.0]))]
        world.step()
        target = np.asarray(world.arena.targets[0])
        for r in world.robots:
            d = float(np.hypot(*(world.poses[r.index, :2] - target)))
            reach = 5.0 if r.kind.name == "guide" else 10.0
            assert r.robot.vm.get_global("seen") == (1 if d <= reach else 0)
        assert world.robots[who].robot.vm.get_global("seen") == (0 if who == 0 else 1)
    for d_m in (4.0, 7.0, 12.0):    # the scenario's ranges, at chosen distances
        spot = np.array([[target[0] - d_m, target[1], 0.0]] * 2)
        detected, _ = sensors.radiation(spot, world.arena.targets, np.array([5.0, 10.0]))
        assert detected.tolist() == [d_m <= 5.0, d_m <= 10.0]
    with pytest.raises(ScenarioError, match="sensing"):
        Scenario(script="x.bzz", worker_sensing_m=0.0).validated()


def test_the_same_seed_gives_the_same_trajectory(tmp_path):
    src = "function step() { set_wheels(math.rng.uniform(10.0, 40.0), math.rng.uniform(10.0, 40.0)) }"

    def final(seed):
        world = make_world(src, tmp_path, arena=ArenaSpec("urban", 15, seed=1), workers=5, seed=seed)
        for _ in range(60):
            world.step()
        return world.poses.copy()

    assert np.array_equal(final(3), final(3))
    assert not np.array_equal(final(3), final(4))


def test_set_wheels_and_gotoc_drive_the_body(tmp_path):
    src = "function step() { if(id == 0) set_wheels(50.0, 50.0) else gotoc(0.0, 30.0) }"
    world = make_world(src, tmp_path, arena=ArenaSpec("empty", 30), workers=2, placement="random", seed=5)
    start = world.poses.copy()
    for _ in range(10):
        world.step()
    moved = world.poses[0, :2] - start[0, :2]
    heading = np.array([math.cos(start[0, 2]), math.sin(start[0, 2])])
    assert np.dot(moved, heading) == pytest.approx(0.45, abs=0.06)  # 9 steps of 0.5 m/s (the first is a reaction step)
    assert abs(math.remainder(world.poses[1, 2] - start[1, 2], 2 * math.pi)) > 0.5  # gotoc sideways: it turned


def test_the_translated_tier_drives_the_robots_exactly_as_the_interpreter(tmp_path, monkeypatch):
    """Scripts run translated by default; a mission must not move differently because of it."""
    src = ("t = 0\nfunction step() { t = t + 1\n"
           "  if (proximity[0].value > 0.2 or proximity[1].value > 0.2 or proximity[7].value > 0.2)\n"
           "    set_wheels(-15.0, 15.0)\n  else set_wheels(30.0 - neighbors.count(), 24.0)\n"
           "  neighbors.broadcast('state', {.id = id, .t = t}) }")

    def final(interpret: bool):
        monkeypatch.setenv("BUZZPY_INTERPRET", "1" if interpret else "0")
        world = make_world(src, tmp_path, arena=ArenaSpec("urban", 30, seed=1), guides=2, workers=10, seed=1,
                           placement="random")
        for _ in range(150):
            world.step()
        return world.poses.copy(), world.traffic().bytes_sent, world.robots[0].robot.vm.instructions

    interpreted, translated = final(True), final(False)
    assert np.array_equal(interpreted[0], translated[0])
    assert interpreted[1:] == translated[1:]  # bytes sent, instructions executed
