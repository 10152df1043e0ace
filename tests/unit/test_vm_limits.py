"""Limits a host relies on: one instruction budget per host call in both tiers, interrupts
from another thread, dead strings collected, a memory limit, and host bugs reported as
the host's errors."""
from __future__ import annotations

import threading

import pytest

from buzzpy.compiler.driver import compile_source
from buzzpy.errors import BuzzRuntimeError
from buzzpy.robot import Robot
from buzzpy.vm.api import VM

NESTED = ("function inner() { var i = 0\n while (i < 100000) { i = i + 1 } }\n"
          "function outer(n) { var k = 0\n while (k < n) { inner()\n k = k + 1 } return k }\n"
          "function forever() { while(1) { inner() } }\n"
          "function tree(n) { if (n > 0) { tree(n - 1) tree(n - 1) } }\n"
          "function each(t) { foreach(t, function(k, v) { inner() }) }\n")


@pytest.fixture(params=[True, False], ids=["translated", "interpreted"])
def vm(request):
    vm = VM(output=lambda s: None, max_instructions=1_000_000, translate=request.param)
    vm.load_source(NESTED, "b.bzz")
    vm.run_script()
    return vm


@pytest.mark.parametrize("call", [("outer", 100), ("forever",), ("tree", 40), ("each", {i: i for i in range(50)})])
def test_the_budget_holds_across_calls_and_has_a_position(vm, call):
    start = vm.instructions
    with pytest.raises(BuzzRuntimeError, match="instruction budget exceeded") as caught:
        vm.call(*call)
    assert caught.value.span is not None and caught.value.span.file == "b.bzz"
    assert vm.instructions - start <= 1_100_000     # the budget, give or take one loop turn
    assert vm.call("tree", 4) is None               # the next call has a budget of its own


def test_an_interrupt_from_another_thread_stops_an_endless_loop(vm):
    timer = threading.Timer(0.2, vm.interrupt, ("stop now",))
    vm.max_instructions = 10 ** 12
    timer.start()
    try:
        with pytest.raises(BuzzRuntimeError, match="interrupted: stop now"):
            vm.call("forever")
    finally:
        timer.cancel()
    with pytest.raises(BuzzRuntimeError, match="interrupted"):
        vm.call("outer", 1)                          # until the host resumes the VM
    vm.resume()
    assert vm.call("outer", 1) == 1


def test_a_sweep_wall_limit_stops_a_run_inside_one_long_step():
    from buzzpy.sim.arenas import ArenaSpec
    from buzzpy.sim.runner import run_world
    from buzzpy.sim.scenario import Scenario
    from buzzpy.sim.world import World
    world = World(Scenario(script="x.bzz", arena=ArenaSpec("empty", 15), workers=1, time_limit_s=60),
                  compile_source("function step() { while (1) { } }\n", "x.bzz"))
    world.robots[0].robot.vm.max_instructions = 10 ** 12
    outcome, wall = run_world(world, wall_limit_s=0.5)
    assert outcome.reason == "wall time limit (0.5 s)" and wall < 10


@pytest.mark.parametrize("translate", [True, False])
def test_a_host_bug_in_a_native_is_the_hosts_error_with_the_buzz_position(translate):
    def broken(vm, args):
        return [][1]
    vm = VM(output=lambda s: None, translate=translate)
    vm.load_source("function f() {\n  return broken()\n}\nx = f()\n", "h.bzz")
    vm.register("broken", broken, raw=True)
    with pytest.raises(BuzzRuntimeError) as caught:
        vm.run_script()
    err = caught.value
    assert err.message == "host error: IndexError in native 'broken': list index out of range"
    assert (err.span.file, err.span.line) == ("h.bzz", 2)
    assert isinstance(err.__cause__, IndexError)
    vm.register("twice", lambda x: 2 * x)
    assert vm.call("twice", 4) == 8                  # still usable
    vm.register("bad", lambda: 1 / 0)
    with pytest.raises(BuzzRuntimeError, match="host error: ZeroDivisionError in native '<lambda>'"):
        vm.call("bad")


def test_a_real_empty_stack_is_still_the_vms_error():
    from buzzpy.vm.codes import POP
    vm = VM(output=lambda s: None, translate=False)
    vm.load_source("x = 1\n", "e.bzz")
    vm.decoded.code[vm._prelude_end] = (POP, None)     # bytecode that pops an empty stack
    with pytest.raises(BuzzRuntimeError, match="stack error: empty stack"):
        vm.run_script()


def test_dead_strings_are_collected_between_steps():
    robot = Robot(1, compile_source(
        "k = 0\nkeep = {}\n"
        "function step() {\n  var i = 0\n"
        "  while (i < 100) { var s = string.concat('x', string.tostring(k), '-', string.tostring(i)) i = i + 1 }\n"
        "  keep[k % 3] = string.concat('kept', string.tostring(k))\n  k = k + 1\n}\n", "s.bzz"))
    robot.start()
    for _ in range(200):          # 20,000 distinct strings
        robot.control_step([])
    assert robot.error is None
    assert robot.vm.strings.unprotected() < 5000
    assert sorted(robot.vm.to_python(robot.vm.get_global("keep")).values()) == ["kept197", "kept198", "kept199"]
    ids = robot.vm.strings.ids
    assert all(s in ids for s in ("kept197", "kept198", "kept199"))      # reachable ones keep their ids


def test_a_memory_limit_is_a_buzz_error_not_a_python_one():
    robot = Robot(1, compile_source(
        "t = {}\nk = 0\nfunction step() {\n  var i = 0\n"
        "  while (i < 1000) { t[k] = string.concat('value number ', string.tostring(k)) k = k + 1 i = i + 1 }\n}\n",
        "m.bzz"), max_memory=2_000_000)
    robot.start()
    for _ in range(100):
        robot.control_step([])
        if robot.error is not None:
            break
    assert robot.error is not None and robot.error.kind == "out of memory"
    assert robot.control_step([]) is None      # the robot has stopped, the host goes on
