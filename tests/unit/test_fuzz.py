"""Random inputs to the compiler, the assembler and the VM give buzzpy errors, never Python ones."""
from __future__ import annotations

from hypothesis import HealthCheck, given, settings, strategies as st

from buzzpy.bytecode.assembly import assemble
from buzzpy.bytecode.basm import read_basm
from buzzpy.bytecode.program import Program
from buzzpy.errors import BuzzError
from buzzpy.vm.api import VM

TOKENS = ["var", "x", "y", "f", "function", "(", ")", "{", "}", "[", "]", "=", "==", "+", "-", "*", "/",
          "%", "^", "<<", "!", "and", "or", "not", "if", "else", "while", "for", "return", ",", ".",
          "1", "2.5", "'s'", '"t"', "nil", "\n", ";", "log", "#c\n", "self", "@", "include", "$"]

token_soup = st.lists(st.sampled_from(TOKENS), max_size=40).map(" ".join)


def run_source(text: str, budget: int = 20_000) -> None:
    vm = VM(output=lambda s: None, max_instructions=budget)
    try:
        vm.load_source(text, "fuzz.bzz")
        vm.run_script()
    except BuzzError:
        pass


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(token_soup)
def test_token_soup_never_raises_a_python_exception(text):
    run_source(text)


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet=st.characters(min_codepoint=1, max_codepoint=255), max_size=80))
def test_random_text_never_raises_a_python_exception(text):
    run_source(text)


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=120))
def test_random_bytecode_never_raises_a_python_exception(data):
    vm = VM(output=lambda s: None, max_instructions=5_000)
    try:
        vm.load_bytecode(data)
        vm.run_script()
    except BuzzError:
        pass


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(["!2", "'a", "'b", "\tpushi 1", "\tpushs 7", "\tjump @x", "@x", "\tadd",
                                 "\tcallc", "\tfoo", "\tpushf 1.5", "\tlload 3", "\tdone", "\tnop", "!x",
                                 "\tpushcn @y", "\ttput", "\tret1"]), max_size=25).map("\n".join))
def test_random_assembly_never_raises_a_python_exception(text):
    try:
        program = assemble(read_basm(text, "fuzz.basm"))
        vm = VM(output=lambda s: None, max_instructions=5_000)
        vm.load(Program.from_bo(program.to_bo()))
        vm.run_script()
    except BuzzError:
        pass
