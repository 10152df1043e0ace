"""buzzpy's own Buzz cases: ``tests/lang/<area>/*.bzz`` with inline expectations.

``# expect: TEXT`` lines give the log output in order; ``# expect runtime error: MSG``
(or ``compile error``) says the script stops with an error containing MSG,
reported on that line.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from buzzpy.errors import BuzzRuntimeError, CompileError

HERE = Path(__file__).parent
CASES = sorted(HERE.glob("*/*.bzz"))
EXPECT = re.compile(r"#\s*expect:\s?(.*)$")
EXPECT_ERROR = re.compile(r"#\s*expect (runtime|compile) error:\s*(.*)$")


def expectations(path: Path):
    output, error = [], None
    for lineno, line in enumerate(path.read_text(encoding="latin-1").splitlines(), start=1):
        if m := EXPECT.search(line):
            output.append(m.group(1))
        elif m := EXPECT_ERROR.search(line):
            error = (m.group(1), m.group(2).strip(), lineno)
    return output, error


@pytest.mark.parametrize("path", CASES, ids=[f"{p.parent.name}/{p.stem}" for p in CASES])
def test_case(path, run_buzz, monkeypatch):
    monkeypatch.chdir(path.parent)
    expected_output, expected_error = expectations(path)
    lines, err = run_buzz(path.read_text(encoding="latin-1"), path.name)
    if expected_error is None:
        assert err is None, f"unexpected error: {err}"
    else:
        kind, message, lineno = expected_error
        wanted = BuzzRuntimeError if kind == "runtime" else CompileError
        assert isinstance(err, wanted), f"expected a {kind} error, got {err!r}"
        assert message in str(err.message if kind == "runtime" else err.render())
        assert err.span is not None and err.span.line == lineno, f"reported at {err.span}"
    assert lines == expected_output
