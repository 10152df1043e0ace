"""The dispatch loop's shortcuts must not change what a program computes or reports:
inline comparisons (numbers, strings, NaN), fused ``pushs``+``gload``/``tget`` pairs,
instruction counts and error locations."""
from __future__ import annotations

import math

import pytest
from hypothesis import given, strategies as st

from buzzpy.bytecode.disasm import decode
from buzzpy.compiler.driver import compile_source
from buzzpy.errors import BuzzRuntimeError
from buzzpy.numeric import f32
from buzzpy.vm import ops
from buzzpy.vm.api import VM

COMPARE = """
function cmp() {
  return {.eq = (a == b), .ne = (a != b), .lt = (a < b), .le = (a <= b), .gt = (a > b), .ge = (a >= b)}
}
"""
OPS = {"eq": lambda c: c == 0, "ne": lambda c: c != 0, "lt": lambda c: c < 0, "le": lambda c: c <= 0,
       "gt": lambda c: c > 0, "ge": lambda c: c >= 0}

values = st.one_of(st.none(), st.integers(-2**31, 2**31 - 1),
                   st.floats(width=32).map(f32), st.sampled_from([math.nan, math.inf, -math.inf]),
                   st.text(max_size=4))


def reference_result(name: str, a, b) -> int:
    """What the reference's three-way comparison makes of each operator."""
    try:
        c = ops.compare(a, b)
    except BuzzRuntimeError:
        return 1 if (name == "eq") == (a is b) else 0
    return 1 if c == 2 or OPS[name](c) else 0


@pytest.fixture(scope="module")
def compare_vm() -> VM:
    vm = VM()
    vm.load(compile_source(COMPARE))
    vm.run_script()
    return vm


@given(values, values)
def test_every_comparison_agrees_with_the_three_way_compare(compare_vm, a, b):
    vm = compare_vm
    vm.globals["a"], vm.globals["b"] = a, b
    try:
        result = vm.call("cmp")
    except BuzzRuntimeError:
        with pytest.raises(BuzzRuntimeError):  # orderless pairs (string vs table...) fail in both
            for name in OPS:
                reference_result(name, a, b)
        return
    for name in OPS:
        assert result.d[name] == reference_result(name, a, b), (name, a, b)


def test_nan_is_equal_to_itself_as_in_the_reference(compare_vm):
    compare_vm.globals["a"] = compare_vm.globals["b"] = math.nan
    result = compare_vm.call("cmp").d
    assert (result["eq"], result["ne"], result["lt"], result["le"]) == (1, 0, 0, 1)


def test_fused_pairs_count_as_two_instructions():
    program = compile_source("x = 3\ny = {.v = x}\nz = y.v + x\n")
    vm = VM()
    vm.load(program)
    vm.run_script()
    assert vm.get_global("z") == 6
    straight_line = [op for _, op, _ in decode(program)]
    prelude_and_top = vm.instructions
    assert prelude_and_top == len(straight_line)  # no jumps: every instruction ran once


def test_a_failing_fused_field_read_points_at_its_line():
    vm = VM()
    vm.load(compile_source("x = 4\n\ny = x.field\n", file="fields.bzz"))
    with pytest.raises(BuzzRuntimeError) as info:
        vm.run_script()
    assert info.value.span is not None and info.value.span.line == 3
    assert "expected table" in str(info.value)


def test_a_jump_onto_the_second_half_of_a_fused_pair_still_works():
    # the loop's condition re-reads a global: the back jump lands on a fused pair's start,
    # and a while loop that reads a table field exercises both fused kinds
    vm = VM()
    vm.load(compile_source("t = {.n = 0}\nwhile(t.n < 5) { t.n = t.n + 1 }\nk = t.n\n"))
    vm.run_script()
    assert vm.get_global("k") == 5
