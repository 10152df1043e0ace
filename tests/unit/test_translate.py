"""The second execution tier gives the interpreter's results, errors and instruction counts."""
from __future__ import annotations

import math
import struct
from pathlib import Path

import pytest
from hypothesis import assume, given, settings, strategies as st

from buzzpy.bytecode.assembly import assemble
from buzzpy.bytecode.basm import read_basm
from buzzpy.bytecode.program import Program
from buzzpy.compiler.driver import compile_file, compile_source
from buzzpy.errors import BuzzError, BuzzRuntimeError, CompileError
from buzzpy.vm.api import VM
from buzzpy.vm.interp import PUSHCN, PUSHF, PUSHL, RET1, Decoded
from buzzpy.vm.translate import MAX_TRANSLATED_DEPTH, Untranslatable, translate
from tests.conftest import CONFORMANCE, REPO

LANG = sorted((REPO / "tests" / "lang").rglob("*.bzz"))
SHARED_CASES = sorted(CONFORMANCE.glob("*.bzz")) if CONFORMANCE else []


def outcome(load, translate_functions: bool, calls: tuple = (), compiles: bool = True) -> tuple:
    """What a user sees of a run: log lines, the error with its location and call sites, and
    the instruction count."""
    lines: list[str] = []
    vm = VM(output=lines.append, translate=translate_functions, rng_seed=7, max_instructions=200_000)
    try:
        load(vm)
        vm.run_script()
        for name, args in calls:
            lines.append(repr(vm.to_python(vm.call(name, *args))))
    except BuzzRuntimeError as err:
        return lines, err.message, err.span, vm.traceback(err), None
    except CompileError:
        if compiles:  # a generated program that does not compile tests nothing
            raise
        return lines, "does not compile", None, None, None
    except BuzzError as err:
        return lines, str(err), None, None, None
    return lines, None, None, None, vm.instructions


def same_in_both_tiers(load, calls: tuple = (), compiles: bool = True) -> tuple:
    interpreted = outcome(load, False, calls, compiles)
    translated = outcome(load, True, calls, compiles)
    if "instruction budget exceeded" in (translated[1] or ""):
        # each tier checks the budget where it can (the translation: where a loop closes); both
        # name a position and the same call sites
        assert interpreted[1] == translated[1] and (translated[2] is None) == (interpreted[2] is None)
        assert translated[3][1:] == interpreted[3][1:]
        return translated
    assert translated == interpreted
    return translated


@pytest.mark.parametrize("path", LANG, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_language_cases_run_the_same_translated(path: Path):
    same_in_both_tiers(lambda vm: vm.load_file(str(path)), compiles=False)  # some are compile errors


@pytest.mark.skipif(not SHARED_CASES, reason="the shared conformance material (../shared) is not present")
@pytest.mark.parametrize("path", SHARED_CASES, ids=lambda p: p.stem)
def test_conformance_programs_run_the_same_translated(path: Path):
    same_in_both_tiers(lambda vm: vm.load_file(str(path)), compiles=False)


VALUES = st.sampled_from(["nil", "0", "1", "-3", "2147483647", "0.5", "-0.0", "1.0 / 0.0", "0.0 / 0.0",
                          "'a'", "'b'", "{}", "{.x = 1}", "math.pi"])
BINARY = st.sampled_from(["+", "-", "*", "/", "%", "^", "==", "!=", "<", "<=", ">", ">=", "and", "or",
                          "&", "|", "<<", ">>"])


@settings(max_examples=300, deadline=None)
@given(VALUES, BINARY, VALUES, st.booleans())
def test_operators_on_every_kind_of_value_agree(a, op, b, via_locals):
    """Each operator on constants (folded by the translation) and on variables (not folded)."""
    assume(not (a.startswith("{") and b.startswith("{") and op in ("<", "<=", ">", ">=")))  # by address
    literal_operands = not via_locals and "{" not in a + b  # a table literal is not an operand
    body = f"return {a} {op} {b}" if literal_operands else f"var x = {a}  var y = {b}  return x {op} y"
    source = f"function f() {{ {body} }}\nlog(f())"
    same_in_both_tiers(lambda vm: vm.load_source(source, "ops.bzz"))


@settings(max_examples=100, deadline=None)
@given(VALUES, VALUES, st.sampled_from(["and", "or"]), st.sampled_from(["<", "==", "!=", ">="]))
def test_comparison_results_combined_and_branched_on_agree(a, b, join, op):
    """Comparison results are known to be 0 or 1 and are combined and tested without checks."""
    assume(not (a.startswith("{") and b.startswith("{") and op in ("<", ">=")))  # by address
    source = (f"function f(x, y) {{ var r = 0\nif ((x {op} y) {join} (y {op} x)) {{ r = 1 }}\n"
              f"if (not (y {op} x)) {{ r = r + 10 }}\n"
              f"var t = {{}}\nt.v = (x {op} y)\nreturn r + t.v }}\nlog(f({a}, {b}))")
    same_in_both_tiers(lambda vm: vm.load_source(source, "logic.bzz"))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from(["t.k = i", "t[i] = nil", "t[i % 3] = f", "i = i + 1", "if (i > 2) i = i * 2",
                                 "s = string.concat(s, 'x')", "t.k = nil", "foreach(t, function(k, v) { n = n + 1 })",
                                 "while (i < 5) { i = i + 1 }"]), min_size=1, max_size=8))
def test_statement_sequences_agree(statements):
    body = "\n".join(statements)
    source = ("n = 0\nfunction f(x) { return x }\n"
              f"function g() {{ var i = 0  var s = ''  var t = {{}}\n{body}\n"
              "foreach(t, function(k, v) { log(k, '=', v) })\nlog(s, ' ', t.k)\nreturn i }\n"
              "log(g(), ' ', n)")
    same_in_both_tiers(lambda vm: vm.load_source(source, "statements.bzz"))


def test_host_calls_with_missing_arguments_fail_alike():
    source = "function f(a, b) { return a + b }"
    result = same_in_both_tiers(lambda vm: vm.load_source(source, "args.bzz"), calls=(("f", (1,)),))
    assert result[1].startswith("wrong number of local variables")


def test_errors_in_nested_calls_list_every_call_site():
    source = "function a(t) { return t.x.y }\nfunction b(t) { return a(t) + 1 }\nfunction c() { return b({}) }"
    result = same_in_both_tiers(lambda vm: vm.load_source(source, "nest.bzz"), calls=(("c", ()),))
    assert [s.line for s in result[3]] == [1, 2, 3]


def test_recursion_deeper_than_the_translated_depth_is_interpreted():
    depth = 20 * MAX_TRANSLATED_DEPTH
    source = "function down(n) { if (n == 0) return 0  return 1 + down(n - 1) }"
    result = same_in_both_tiers(lambda vm: vm.load_source(source, "deep.bzz"), calls=(("down", (depth,)),))
    assert result[0] == [repr(depth)]


def test_an_endless_loop_in_a_translated_function_is_stopped():
    vm = VM(output=lambda s: None, max_instructions=10_000, translate=True)
    vm.load_source("function step() { var i = 0  while (1) { i = i + 1 } }", "loop.bzz")
    vm.run_script()
    with pytest.raises(BuzzRuntimeError, match="instruction budget exceeded") as err:
        vm.call("step")
    assert err.value.span.line == 1
    assert vm.decoded.translated(vm.decoded.index_of[vm.globals["step"].addr]) is not None


def test_swarm_exec_frames_are_left_on_errors_too():
    source = ("s = swarm.create(1)\ns.join()\nfunction bad() { return nil + 1 }\n"
              "function ok() { return swarm.id() }\n"
              "function run_ok() { return s.exec(ok) }\nfunction run_bad() { s.exec(bad) }")
    for tier in (False, True):
        vm = VM(output=lambda s: None, translate=tier)
        vm.load_source(source, "swarm.bzz")
        vm.run_script()
        assert vm.call("run_ok") == 1  # swarm.id() inside s.exec is the swarm's id
        assert vm.swarmstack == []
        with pytest.raises(BuzzRuntimeError):
            vm.call("run_bad")
        assert vm.swarmstack == []


def calling_f(body: list[str], call: list[str] | None = None) -> str:
    """Assembly whose top level defines ``f`` as ``body`` and runs ``call`` (by default
    ``log(f())``)."""
    call = call if call is not None else ["\tpushs 1", "\tgload", "\tpushnil", "\tpushs 0", "\tgload", "\tpushi 0",
                                          "\tcallc", "\tpushi 1", "\tcallc"]
    return "\n".join(["!2", "'f", "'log", "", "\tpushs 0", "\tpushcn @f", "\tgstore", "\tnop"] + call
                     + ["\tdone", "", "@f"] + body) + "\n"


# a function whose stack depth at @join depends on the path taken: the interpreter runs it
PATH_DEPENDENT = calling_f(["\tpushi 1", "\tpushi 0", "\tjumpz @join", "\tpushi 5", "@join", "\tret1"])


def test_code_the_translation_does_not_model_falls_back_to_the_interpreter():
    program = assemble(read_basm(PATH_DEPENDENT, "path.basm"))
    lines: list[str] = []
    vm = VM(output=lines.append, translate=True)
    vm.load(program)
    vm.run_script()
    assert lines == ["1"]
    assert any("stack depths" in why for why in vm.decoded.untranslated.values())
    decoded = Decoded(program)
    entry = decoded.index_of[vm.globals["f"].addr]
    with pytest.raises(Untranslatable, match="stack depths"):
        translate(decoded.raw, decoded.offsets, entry)


def test_every_function_of_the_mission_script_is_translated():
    program = compile_file(str(REPO / "scripts" / "mission.bzz"))
    decoded = Decoded(program)
    entries = sorted({decoded.index_of[arg] for op, arg in decoded.raw if op in (PUSHCN, PUSHL)})
    assert len(entries) > 10
    for entry in entries:
        assert callable(translate(decoded.raw, decoded.offsets, entry))


def test_nan_and_infinite_constants_keep_their_bits():
    negative_nan = -math.copysign(math.nan, 1.0)
    for constant in (negative_nan, math.inf, -math.inf, -0.0):
        code = [(PUSHF, constant), (RET1, None)]
        value = translate(code, [0, 5], 0)(VM(), [None])
        assert struct.pack("<d", value) == struct.pack("<d", constant)


def test_a_program_that_has_run_can_still_be_pickled_for_workers():
    import pickle
    source = "function f() { return 1 }\nx = f()"
    program = compile_source(source, "p.bzz")
    vm = VM()
    vm.load(program)
    vm.run_script()
    copy = pickle.loads(pickle.dumps(program))
    assert copy == program
    again = VM()
    again.load(copy)
    again.run_script()
    assert again.globals["x"] == 1


def test_long_functions_with_loops_anywhere_agree():
    """Blocks are guarded in nested groups: jumps forward and back across groups, and out of
    loops in the middle of a long function."""
    ifs = "\n".join(f"  if (x == {k}) {{ y = y + {k} }} else {{ y = y - 1 }}" for k in range(60))
    loop = "  i = 0\n  while (i < x) { if (i % 7 == 3) { y = y * 2 } i = i + 1 }"
    source = (f"function f(x) {{\n  var y = 0\n  var i\n{loop}\n{ifs}\n{loop}\n{ifs}\n{loop}\n  return y\n}}\n"
              "log(f(0), ' ', f(5), ' ', f(17), ' ', f(59), ' ', f(200))")
    result = same_in_both_tiers(lambda vm: vm.load_source(source, "long.bzz"))
    assert result[1] is None and len(result[0]) == 1


# log(f()) with f called by calls, then f() + nil
RAW_CALLS = calling_f(["\tpushi 7", "\tret1"],
                      ["\tpushs 1", "\tgload", "\tpushnil", "\tpushs 0", "\tgload", "\tpushi 0", "\tcalls", "\tpushi 1",
                       "\tcallc", "\tpushnil", "\tpushs 0", "\tgload", "\tpushi 0", "\tcalls", "\tpushnil", "\tadd"])


@pytest.mark.parametrize("tier", [False, True])
def test_a_raw_calls_instruction_is_a_plain_call(tier):
    """``calls`` is what swarm.exec uses in the reference; in bytecode of its own it calls
    like ``callc`` (buzzpy's swarm.exec keeps the swarm stack itself), also when it fails."""
    lines: list[str] = []
    vm = VM(output=lines.append, translate=tier)
    vm.load(assemble(read_basm(RAW_CALLS, "calls.basm")))
    with pytest.raises(BuzzRuntimeError, match="type error"):
        vm.run_script()  # 7 + nil
    assert lines == ["7"] and vm.swarmstack == []


BODY_INSTRUCTIONS = [
    "\tpushi 1", "\tpushi 0", "\tpushi 3", "\tpushf 1.5", "\tpushf -0", "\tpushs 0", "\tpushs 1", "\tpushnil", "\tdup",
    "\tpop", "\tadd", "\tsub", "\tmul", "\tdiv", "\tmod", "\tpow", "\tunm", "\tland", "\tlor", "\tlnot", "\tband", "\tbor",
    "\tbnot", "\tlshift", "\trshift", "\teq", "\tneq", "\tgt", "\tgte", "\tlt", "\tlte", "\tgload", "\tgstore", "\tpusht",
    "\ttput", "\ttget", "\tcallc", "\tcalls", "\tpushcn @f", "\tpushl @f", "\tlload 0", "\tlload 1", "\tlload 2",
    "\tlstore 1", "\tlstore 3", "\tlremove 1", "\tjump @a", "\tjumpz @a", "\tjumpnz @b", "\tret0", "\tret1", "\tpushcc 0"]


@settings(max_examples=500, deadline=None)
@given(st.lists(st.sampled_from(BODY_INSTRUCTIONS), min_size=1, max_size=25), st.integers(0, 25), st.integers(0, 25),
       st.sampled_from(["\tret0", "\tret1"]))
def test_random_function_bodies_agree(body, at_a, at_b, last):
    """Hand-written bytecode: whatever a function does, translated or not, the outcome is the
    interpreter's (most random bodies are left to the interpreter; the rest are compared)."""
    body = list(body)
    body.insert(min(at_a, len(body)), "@a")
    body.insert(min(at_b, len(body)), "@b")
    text = calling_f(body + [last], ["\tpushnil", "\tpushs 0", "\tgload", "\tpushi 2", "\tpushf 2.5", "\tpushi 2",
                                     "\tcallc", "\tpop"])
    program = Program.from_bo(assemble(read_basm(text, "body.basm")).to_bo())
    try:
        same_in_both_tiers(lambda vm: vm.load(program))
    except AssertionError:
        # Ordering two closures or tables compares their identities (DECISIONS.md), so a body
        # that does so can take another branch in another VM: the translation must then do
        # what the interpreter does in one of its runs.
        translated = outcome(lambda vm: vm.load(program), True)
        runs = [outcome(lambda vm: vm.load(program), False) for _ in range(6)]
        assert len({repr(r) for r in runs}) > 1 and translated in runs


@pytest.mark.parametrize("translate", [True, False])
def test_an_error_in_a_foreach_closure_names_its_line_and_the_vm_stays_usable(translate):
    vm = VM(translate=translate)
    vm.load_source("t = {.a = 1, .b = 2}\n"
                   "function bad() { foreach(t, function(k, v) {\n  x = v + nil\n }) }\n"
                   "function deep(n) { if(n > 0) { foreach({.k = n}, function(k, v) { deep(v - 1) }) } return n }\n",
                   "cb.bzz")
    vm.run_script()
    with pytest.raises(BuzzRuntimeError) as err:
        vm.call("bad")
    assert err.value.span.line == 3 and vm.call_depth == 0
    assert vm.call("deep", 80) == 80            # callbacks nest past the translation's depth limit (120)
    assert vm.call_depth == 0


FLOAT_CASES = ["x + 0.1", "x - 2.5", "x * 3.0", "x / 4.0", "x / 0.1", "x * 65536.0 * 65536.0 * 65536.0", "x / 0.0001", "x + y", "x * y",
               "x / y", "x - y", "x + 1", "1 + x", "x * x * x"]


@settings(max_examples=150, deadline=None)
@given(st.sampled_from(FLOAT_CASES), st.floats(width=32, allow_nan=True), st.floats(width=32, allow_nan=True))
def test_inlined_float_arithmetic_matches_the_interpreter(expression, x, y):
    """Floats take an inlined path in the translation (one float32 rounding of the double
    result); the interpreter goes through ops.arith. Both must agree bit for bit."""
    source = f"function f(x, y) {{ return {expression} }}\n"
    results = []
    for translate in (True, False):
        vm = VM(translate=translate)
        vm.load_source(source, "f.bzz")
        vm.run_script()
        results.append(struct.pack("<d", vm.call("f", float(x), float(y))))
    assert results[0] == results[1]
