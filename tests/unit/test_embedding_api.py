"""The embedding API a robot host uses: natives, globals, init/step/destroy, errors."""
from __future__ import annotations

import pytest

from buzzpy.errors import BuzzRuntimeError
from buzzpy.vm.api import VM
from buzzpy.vm.values import Table

SCRIPT = """
count = 0
function init() { log("init ", id) }
function step() {
  count = count + 1
  set_wheels(speed, -speed)
  return count
}
function destroy() { log("bye") }
"""


def make_vm(**kw):
    lines = []
    vm = VM(robot_id=7, output=lines.append, **kw)
    vm.load_source(SCRIPT, "robot.bzz")
    return vm, lines


def test_host_loop_calls_natives_with_python_values():
    vm, lines = make_vm()
    wheels = []
    vm.register("set_wheels", lambda left, right: wheels.append((left, right)))
    vm.run_script()
    vm.call("init")
    for step in range(3):
        vm.set_global("speed", 1.5 * step)
        assert vm.call("step") == step + 1
    vm.call("destroy")
    assert lines == ["init 7", "bye"]
    assert wheels == [(0.0, -0.0), (1.5, -1.5), (3.0, -3.0)]


def test_raw_native_sees_buzz_values_and_self():
    vm = VM(output=lambda s: None)
    vm.load_source("t = {.name = 'x'}\nt.f = probe\nr = t.f(1, 'two')", "raw.bzz")
    seen = []

    def probe(vm, args):
        seen.append(args)
        return 99

    vm.register("probe", probe, raw=True)
    vm.run_script()
    self_table, one, two = seen[0]
    assert isinstance(self_table, Table) and self_table.d["name"] == "x"
    assert (one, two) == (1, "two")
    assert vm.get_global("r") == 99


def test_python_values_convert_both_ways():
    vm = VM(output=lambda s: None)
    vm.load_source("function f(t) { return t.list[1] + t.n }", "conv.bzz")
    vm.run_script()
    assert vm.call("f", {"list": [10, 20], "n": 0.5}) == 20.5
    vm.set_global("data", {"a": [1, 2]})
    assert vm.to_python(vm.get_global("data")) == {"a": {0: 1, 1: 2}}


def test_runtime_error_names_the_buzz_location_and_vm_stays_usable():
    vm = VM(output=lambda s: None)
    vm.load_source("function bad() {\n  return nil + 1\n}\nfunction good() { return 2 }\n", "err.bzz")
    vm.run_script()
    with pytest.raises(BuzzRuntimeError) as info:
        vm.call("bad")
    assert (info.value.span.file, info.value.span.line) == ("err.bzz", 2)
    assert "cannot add nil and int" in info.value.message
    assert vm.call("good") == 2  # the failed call left no frames behind
    assert vm.frames == []


def test_calling_a_missing_function_is_a_clear_error():
    vm = VM(output=lambda s: None)
    vm.load_source("x = 1", "m.bzz")
    vm.run_script()
    with pytest.raises(BuzzRuntimeError, match="cannot find function 'step\\(\\)'"):
        vm.call("step")


def test_instruction_budget_stops_an_endless_step():
    vm = VM(output=lambda s: None, max_instructions=10_000)
    vm.load_source("function step() { while(1) { } }", "loop.bzz")
    vm.run_script()
    with pytest.raises(BuzzRuntimeError, match="instruction budget exceeded"):
        vm.call("step")


def test_natives_can_call_back_into_buzz():
    vm = VM(output=lambda s: None)
    vm.load_source("r = apply(function(x) { return x * 2 }, 21)", "cb.bzz")
    vm.register("apply", lambda vm_, args: vm_.call_closure(args[1], [args[2]]), raw=True)
    vm.run_script()
    assert vm.get_global("r") == 42


def test_user_function_named_like_a_builtin_is_overwritten_as_in_the_reference():
    lines = []
    vm = VM(output=lines.append)
    vm.load_source("function size(t) { return 99 }\nlog(size({}))", "o.bzz")
    vm.run_script()
    assert lines == ["0"]


def test_io_is_refused_unless_the_host_allows_it(tmp_path):
    path = tmp_path / "out.txt"
    src = f"f = io.fopen('{path}', 'w')\nok = (f != nil)\nif(ok) {{ io.fwrite(f, 'x', 1) io.fclose(f) }}"
    vm = VM(output=lambda s: None)
    vm.load_source(src, "io.bzz")
    vm.run_script()
    assert vm.get_global("ok") == 0 and not path.exists()
    vm = VM(output=lambda s: None, allow_io=True)
    vm.load_source(src, "io.bzz")
    vm.run_script()
    assert path.read_text() == "x1\n"


def test_vm_package_does_not_import_the_compiler_or_heavy_libraries():
    import subprocess
    import sys
    code = ("import sys, buzzpy.vm.api, buzzpy.stdlib.registry\n"
            "bad = [m for m in ('lark', 'numpy', 'pymunk', 'zenoh') if m in sys.modules]\n"
            "print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
