"""Compile errors: file, line, column, the source line and a caret; never a traceback."""
from __future__ import annotations

import pytest

from buzzpy.compiler.driver import compile_source
from buzzpy.errors import CompileError


@pytest.mark.parametrize("source, line, col, words", [
    ("x = 1\n5 = x\n", 2, 1, "expected a statement"),
    ("log((1 + 2)\nlog(3)\n", 2, 1, "expected , or )"),
    ("t = {a = 1}\n", 1, 6, "expected . or }"),
    ("x = \"abc\n", 1, 5, "string closing quote not found"),
    ("function f() {\n  var a = 1\n  var a = 2\n}\n", 3, 7, "Duplicated symbol 'a'"),
    ("function f() { return 1 }\nf() = 3\n", 2, 2, "can't have a function call as lvalue"),
    ("y = x == 1\n", 1, 7, "Syntax error"),
    ("if (x) {\n", 1, 9, "end of file"),
])
def test_error_location_and_caret(source, line, col, words):
    with pytest.raises(CompileError) as info:
        compile_source(source, "bad.bzz")
    err = info.value
    assert (err.span.file, err.span.line, err.span.col) == ("bad.bzz", line, col)
    assert words in err.message
    rendered = err.render().splitlines()
    assert rendered[0].startswith(f"bad.bzz:{line}:{col}: ")
    if err.source_line is not None:
        assert rendered[2].index("^") - 2 == col - 1


def test_included_file_errors_name_the_included_file(tmp_path):
    (tmp_path / "lib.bzz").write_text("x = 1\ny = = 2\n")
    main = tmp_path / "main.bzz"
    main.write_text('include "lib.bzz"\n')
    with pytest.raises(CompileError) as info:
        compile_source(main.read_text(), str(main))
    assert info.value.span.file.endswith("lib.bzz") and info.value.span.line == 2


def test_include_is_found_beside_the_including_file_and_cycles_are_skipped(tmp_path):
    (tmp_path / "a.bzz").write_text('include "b.bzz"\nA = 1\n')
    (tmp_path / "b.bzz").write_text('include "a.bzz"\nB = 2\n')
    program = compile_source('include "a.bzz"\n', str(tmp_path / "main.bzz"))
    assert {"A", "B"} <= set(program.strings)


def test_include_path_environment_variable(tmp_path, monkeypatch):
    libdir = tmp_path / "lib"
    libdir.mkdir()
    (libdir / "mylib.bzz").write_text("MYLIB = 1\n")
    monkeypatch.setenv("BUZZ_INCLUDE_PATH", str(libdir))
    monkeypatch.chdir(tmp_path)
    assert "MYLIB" in compile_source('include "mylib.bzz"\n', "main.bzz").strings
