"""Faults injected into simulated runs and into the harness, and the radio's loss and latency."""
from __future__ import annotations

import numpy as np
import pytest

from buzzpy.compiler.driver import compile_source
from buzzpy.harness import graph_harness
from buzzpy.sim.arenas import ArenaSpec
from buzzpy.sim.faults import Fault
from buzzpy.sim.runner import run_world
from buzzpy.sim.scenario import Scenario, ScenarioError
from buzzpy.sim.world import World

DRIVE = ("heard = 0\nfunction step() {\n  set_wheels(20.0, 20.0)\n  heard = size(neighbors.poses)\n"
         "  neighbors.broadcast('hi', id)\n}\n")


def world(faults=(), src=DRIVE, **changes):
    scenario = Scenario(script="f.bzz", arena=ArenaSpec("empty", 15), workers=4, seed=2, faults=tuple(faults),
                        placement="home", **changes)
    return World(scenario, compile_source(src, "f.bzz"))


def run(w, steps: int) -> None:
    for _ in range(steps):
        w.step()


@pytest.mark.parametrize("kind", ["kill", "mute", "deaf", "stuck", "vm_error"])
def test_each_fault_does_what_it_says_from_its_time(kind):
    w = world([Fault(1, 1.0, kind)])
    run(w, 9)                                   # before the fault (1.0 s = step 10): robot 1 drives and talks
    before = w.poses[1].copy()
    assert w.robots[1].robot.vm.get_global("heard") == 3
    run(w, 21)
    r = w.robots[1]
    moved = float(np.hypot(*(w.poses[1, :2] - before[:2])))
    others_hear = [w.robots[k].robot.vm.get_global("heard") for k in (0, 2, 3)]
    assert w.faults.applied == [{"robot": 1, "kind": kind, "at_s": 1.0, "applied_s": pytest.approx(1.0)}]
    if kind == "kill":
        assert r.robot.steps == 9 and moved < 0.05 and others_hear == [2, 2, 2]   # off from step 10 (1.0 s)
    elif kind == "mute":
        assert moved > 0.3 and others_hear == [2, 2, 2] and r.robot.vm.get_global("heard") == 3
    elif kind == "deaf":
        assert r.robot.vm.get_global("heard") == 0 and others_hear == [3, 3, 3]
    elif kind == "stuck":
        assert moved < 0.05 and r.robot.steps == 30 and others_hear == [3, 3, 3]
    else:
        assert r.robot.error is not None and moved < 0.05 and others_hear == [2, 2, 2]


def test_a_robot_whose_script_fails_stops_its_wheels():
    w = world(src="k = 0\nfunction step() {\n  set_wheels(20.0, 20.0)\n  k = k + 1\n  if (k == 5) { x = nil + 1 }\n}\n")
    run(w, 5)
    at_error = w.poses.copy()
    run(w, 20)
    assert all(not r.robot.alive for r in w.robots)
    assert float(np.abs(w.poses[:, :2] - at_error[:, :2]).max()) < 0.02


def test_latency_delays_what_is_heard_and_loss_drops_some_of_it():
    w = world(latency_steps=3)
    heard_at = []
    for step in range(1, 7):
        w.step()
        heard_at.append(w.robots[0].robot.vm.get_global("heard"))
    assert heard_at[:3] == [0, 0, 0] and heard_at[3] == 3          # sent at step 1, heard at step 4
    lossy = world(comm_loss=0.5)
    run(lossy, 50)
    heard = lossy.traffic().packets_received
    assert 0.3 * 50 * 12 < heard < 0.7 * 50 * 12


def test_the_run_record_lists_the_faults_and_bad_faults_are_refused():
    w = world([Fault(3, 0.5, "kill")], time_limit_s=2)
    outcome, _ = run_world(w)
    from buzzpy.sim.runner import record
    rec = record(w, outcome, 1.0)
    assert rec["faults"] == [{"robot": 3, "kind": "kill", "at_s": 0.5, "applied_s": 0.5}]
    assert rec["scenario"]["faults"] == [{"robot": 3, "at_s": 0.5, "kind": "kill"}]
    with pytest.raises(ScenarioError, match="fault on robot 9"):
        Scenario(workers=4, faults=({"robot": 9, "at_s": 1, "kind": "kill"},)).validated()
    with pytest.raises(ScenarioError, match="unknown fault kind"):
        Scenario.from_dict({"faults": [{"robot": 0, "at_s": 1, "kind": "melt"}]})
    with pytest.raises(ValueError, match="ID:KIND@SECONDS"):
        Fault.parse("3-kill")


def test_harness_faults_kill_mute_and_deafen_robots():
    program = compile_source(DRIVE.replace("set_wheels(20.0, 20.0)\n", ""), "h.bzz")
    swarm = graph_harness(program, 4, "full", faults=[Fault(0, 0.5, "kill"), Fault(1, 0.5, "mute"),
                                                       Fault(2, 0.5, "deaf")])
    swarm.run(20)
    heard = {rid: r.vm.get_global("heard") for rid, r in swarm.robots.items()}
    assert swarm.robots[0].steps == 4                     # killed at step 5
    assert heard[2] == 0 and heard[3] == 1                # robot 3 hears only robot 2 (0 dead, 1 mute)
    assert [f["kind"] for f in swarm.faults_applied] == ["kill", "mute", "deaf"]
