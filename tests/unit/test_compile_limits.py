"""The compiler on every program: deep nesting, limits of the bytecode, docstrings, speed."""
from __future__ import annotations

import pytest

from buzzpy.compiler.driver import MAX_NESTING, compile_source
from buzzpy.errors import CompileError
from buzzpy.vm.api import VM


def run(src: str, name: str = "n.bzz") -> list[str]:
    lines: list[str] = []
    vm = VM(output=lines.append)
    vm.load_source(src, name)
    vm.run_script()
    return lines


@pytest.mark.parametrize("depth", [1000, MAX_NESTING - 1])   # log( is one more
def test_deep_nesting_compiles_and_runs(depth):
    assert run("function f(x) { return x + 1 }\nlog(" + "f(" * depth + "0" + ")" * depth + ")\n") == [str(depth)]
    assert run("x = " + " + ".join(["1"] * depth) + "\nlog(x)\n") == [str(depth)]
    assert run("if (1) {\n" * depth + "log('deep')\n" + "}\n" * depth) == ["deep"]


def test_nesting_beyond_the_limit_is_a_compile_error_with_a_position():
    with pytest.raises(CompileError) as caught:
        compile_source("x = " + "(" * (MAX_NESTING + 1) + "1" + ")" * (MAX_NESTING + 1) + "\n", "deep.bzz")
    err = caught.value
    assert err.span.file == "deep.bzz" and err.span.line == 1 and err.span.col == 5 + MAX_NESTING
    assert "brackets inside one another" in err.message


@pytest.mark.parametrize("src, message, col", [
    ('x = 340282366920938463463374607431768211456.0\n', "too large for a float32", 5),
    ('x = "a\x00b"\n', "cannot contain a NUL byte", 5),
])
def test_values_the_bytecode_cannot_hold_are_compile_errors(src, message, col):
    with pytest.raises(CompileError) as caught:
        compile_source(src, "v.bzz")
    assert message in caught.value.message and caught.value.span.col == col
    assert "^" in caught.value.render()


def test_more_strings_than_the_bytecode_counts_is_a_compile_error():
    with pytest.raises(CompileError, match="too many strings") as caught:
        compile_source("\n".join(f"s{i} = 1" for i in range(70_000)) + "\n", "many.bzz")
    assert caught.value.span.file == "many.bzz" and caught.value.span.line > 60_000


def test_docstrings_are_skipped_even_across_lines():
    src = ('function f(x) """\n  Doubles x.\n  """ {\n  return 2 * x\n}\n'
           'function g() "one line" { return 1 }\nfunction h()\n"spans\nlines"\n{ return 3 }\n'
           'log(f(4), g(), h())\n')
    assert run(src) == ["813"]
    assert compile_source(src, "d.bzz").strings == compile_source(
        src.replace('"""\n  Doubles x.\n  """ ', "").replace(' "one line"', "").replace('\n"spans\nlines"', ""),
        "d.bzz").strings        # nothing of a docstring reaches the bytecode


def test_a_directory_given_as_a_script_is_a_clear_error(tmp_path):
    from buzzpy.compiler.driver import compile_file
    folder = tmp_path / "robot.bzz"
    folder.mkdir()
    with pytest.raises(CompileError, match="Is a directory"):
        compile_file(str(folder))
