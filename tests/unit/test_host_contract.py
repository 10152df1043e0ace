"""The host contract: devices, the Buzz interface made from them, per-robot mission agents
bound to their own devices only, and the one Medium protocol every host implements."""
from __future__ import annotations

import math
import subprocess
import sys

import pytest

from buzzpy import publish
from buzzpy.behaviours.agent import MissionAgent, MissionConfig
from buzzpy.compiler.driver import compile_source
from buzzpy.devices import Devices, DriveCommand, LidarBase, RangeRingBase
from buzzpy.robot import Robot
from buzzpy.sim.arenas import ArenaSpec
from buzzpy.sim.mission import MissionHost
from buzzpy.sim.scenario import Scenario
from buzzpy.sim.world import World


class Clock:
    dt_s = 0.1

    def __init__(self):
        self.t = 0.0

    def now(self) -> float:
        return self.t


class Ring(RangeRingBase):
    def __init__(self, angles, max_m, with_values, readings):
        super().__init__(angles, max_m, with_values)
        self.readings = readings

    def distances(self):
        return list(self.readings)


class Fixed:
    """A device whose readings a test sets."""

    def __init__(self, **values):
        self.__dict__.update(values)

    def read(self):
        return self.radiation

    def strength(self):
        return self.beacon

    def heading(self):
        return self.yaw

    def motion(self):
        return self.moved


def worker_devices() -> Devices:
    inf = math.inf
    return Devices(
        wheels=DriveCommand(0.75), clock=Clock(),
        proximity=Ring([k * math.pi / 4 for k in range(8)], 0.25, True, [0.1] + [inf] * 7),
        ultrasound=Ring([0, 0.78, 1.57, -1.57, -0.78], 2.0, False, [1.5, inf, inf, inf, inf]),
        radiation=Fixed(radiation=(False, 0.0)), beacon=Fixed(beacon=50.0), compass=Fixed(yaw=0.5),
        odometry=Fixed(moved=(0.01, 0.0, 0.0)))


def test_the_buzz_interface_comes_from_devices_alone():
    devices = worker_devices()
    vm_lines: list[str] = []
    robot = Robot(4, compile_source(
        "function step() {\n"
        "  log(proximity[0].value, ' ', proximity[1].distance, ' ', ultrasound[0].distance, ' ', beacon)\n"
        "  log(pose.orientation.yaw, ' ', pose.position)\n"
        "  set_wheels(10.0, 200.0)\n"
        "}\n", "iface.bzz"), output=vm_lines.append)
    publish.install(robot.vm, "worker", devices.wheels, {"gain": 2}, vm_lines.append)
    robot.start()
    names = publish.used_globals(robot.vm.program.strings)
    assert names == {"proximity", "ultrasound", "beacon", "pose"}
    robot.control_step([], before_step=lambda r: publish.publish(r.vm, devices, names))
    assert vm_lines[0] == "0.600000 [nil] 1.500000 50.000000"   # 1 - 0.1 / 0.25; nothing at 45 degrees
    assert vm_lines[1] == "0.500000 [nil]"                    # a worker has a heading, no position
    assert (devices.wheels.left_cms, devices.wheels.right_cms) == (10.0, 75.0)   # clamped to 0.75 m/s
    assert robot.vm.get_global("gain") == 2 and robot.vm.get_global("robot_type") == "worker"


def test_a_worker_agent_runs_on_its_own_devices_without_a_position():
    devices = worker_devices()
    assert devices.positioning is None
    agent = MissionAgent(MissionConfig(role="worker", rid=3, n_guides=1, n_workers=4), devices)
    robot = Robot(3, compile_source("function step() { state = sgba_explore() }\n", "w.bzz"))
    agent.install(robot.vm)
    robot.start()
    for _ in range(5):
        agent.sense()
        robot.control_step([])
    assert robot.error is None
    assert isinstance(robot.vm.get_global("state"), str)
    assert devices.wheels.left_cms != 0.0 or devices.wheels.right_cms != 0.0
    assert robot.vm.get_global("n_workers") == 4
    assert "sgba_explore" in agent.natives() and "explore" not in agent.natives()   # guides' natives only for guides


def test_an_agent_refuses_a_robot_without_the_devices_its_role_needs():
    with pytest.raises(ValueError, match="no positioning, lidar"):
        MissionAgent(MissionConfig(role="guide", rid=0, n_guides=1, n_workers=1), worker_devices())
    bare = Devices(wheels=DriveCommand(0.5), clock=Clock())
    with pytest.raises(ValueError, match="no proximity"):
        MissionAgent(MissionConfig(role="worker", rid=1, n_guides=0, n_workers=1), bare)


def test_simulated_workers_are_given_no_positioning_and_guides_are():
    program = compile_source("function step() { hold() }\n", "m.bzz")
    host = MissionHost()
    world = World(Scenario(script="m.bzz", arena=ArenaSpec("empty", 15), guides=1, workers=2), program,
                  natives=host.natives)
    host.attach(world)
    kinds = {r.rid: (r.kind.name, r.devices.positioning is not None, r.devices.lidar is not None) for r in world.robots}
    assert kinds == {0: ("guide", True, True), 1: ("worker", False, False), 2: ("worker", False, False)}
    assert host.agents[1].devices is world.robots[1].devices
    world.step()
    world.step()
    assert world.robots[1].devices.odometry.motion() is not None


def test_lidar_and_ranger_helpers_round_to_float32_for_buzz():
    class Scan(LidarBase):
        def scan(self):
            return [0.1, 5.0, math.inf]
    lidar = Scan(3, 4.0)
    assert lidar.buzz_scan() == [pytest.approx(0.1, abs=1e-7), 4.0, 4.0]
    assert lidar.mapping_scan() == lidar.scan()
    ring = Ring([0.3], 0.25, True, [math.inf])
    assert ring.buzz_rows() == ([math.inf], [0.0])


def test_every_host_medium_has_the_same_shape():
    """The harness's GraphMedium and the simulator's RangeMedium: transmit at one step,
    receive (by robot id) at the next, with the sender's range in cm and bearing."""
    import numpy as np
    from buzzpy.media import GraphMedium, make_topology
    from buzzpy.sim.arena import finish
    from buzzpy.sim.comms import RangeMedium

    graph = GraphMedium(make_topology("line", 3, spacing_m=2.0))
    poses = np.array([[1.0, 1.0, 0.0], [3.0, 1.0, 0.0], [5.0, 1.0, 0.0]])
    arena = finish(np.zeros((120, 120), dtype=bool), 0.05, "box")
    ranged = RangeMedium(arena, range_m=2.5, where=lambda: (poses, [0, 1, 2]))
    for medium in (graph, ranged):
        medium.transmit(1, {0: b"a", 2: b"c"})
        heard = medium.receive(2)
        seen = sorted((p, round(d, 6), round(math.cos(az), 6), el) for p, d, az, el in heard.get(1, []))
        assert seen == [(b"a", 200.0, -1.0, 0.0), (b"c", 200.0, 1.0, 0.0)]   # a behind, c ahead
        assert not heard.get(0) and not heard.get(2)     # out of range of each other
        assert not any(medium.receive(3).values())       # heard once


def test_the_contract_and_the_agent_import_neither_numpy_nor_the_simulator():
    code = ("import sys; import buzzpy.devices, buzzpy.publish, buzzpy.behaviours.agent, buzzpy.robot, buzzpy.media; "
            "bad = [m for m in ('numpy', 'pymunk', 'lark', 'buzzpy.sim') if m in sys.modules]; print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "[]", out.stderr
