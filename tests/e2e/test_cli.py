"""The ``buzzpy`` command, run as a user runs it."""
from __future__ import annotations

import subprocess
import sys

import pytest

HELLO = 'function sq(x) { return x * x }\nlog("hello ", sq(7))\n'


def buzzpy(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "buzzpy", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=120, stdin=subprocess.DEVNULL)


def test_version_and_help():
    assert buzzpy("--version").stdout.startswith("buzzpy ")
    for command in ("compile", "asm", "disasm", "exec", "run"):
        p = buzzpy(command, "--help")
        assert p.returncode == 0 and "usage:" in p.stdout


def test_exec_source_prints_log_lines_and_the_bzzrun_success_line(tmp_path):
    (tmp_path / "hello.bzz").write_text(HELLO)
    p = buzzpy("exec", "hello.bzz", cwd=tmp_path)
    assert (p.returncode, p.stdout, p.stderr) == (0, "hello 49\nhello.bo: execution terminated correctly\n\n", "")


def test_compile_then_exec_bytecode_and_disasm_round_trip(tmp_path):
    (tmp_path / "hello.bzz").write_text(HELLO)
    assert buzzpy("compile", "hello.bzz", "-a", "hello.basm", cwd=tmp_path).returncode == 0
    assert (tmp_path / "hello.bo").exists() and (tmp_path / "hello.bdb").exists()
    p = buzzpy("exec", "hello.bo", cwd=tmp_path)
    assert p.stdout.startswith("hello 49\n")
    dis = buzzpy("disasm", "hello.bo", "-o", "again.basm", cwd=tmp_path)
    assert dis.returncode == 0
    assert buzzpy("asm", "again.basm", "-o", "again.bo", cwd=tmp_path).returncode == 0
    assert (tmp_path / "again.bo").read_bytes() == (tmp_path / "hello.bo").read_bytes()
    assert buzzpy("asm", "hello.basm", "-o", "third.bo", cwd=tmp_path).returncode == 0
    assert (tmp_path / "third.bo").read_bytes() == (tmp_path / "hello.bo").read_bytes()


def test_runtime_error_line_names_source_line_and_column(tmp_path):
    (tmp_path / "bad.bzz").write_text('log("a")\nx = {}\ny = x.a.b\n')
    p = buzzpy("exec", "bad.bzz", cwd=tmp_path)
    assert p.returncode == 1 and p.stdout == "a\n"
    assert p.stderr.startswith("bad.bo: execution terminated abnormally at bad.bzz:3:")
    assert "expected table, got nil" in p.stderr and "Traceback" not in p.stderr


def test_compile_error_has_caret_and_no_traceback(tmp_path):
    (tmp_path / "bad.bzz").write_text("x = (1 +\n")
    for command in ("exec", "compile"):
        p = buzzpy(command, "bad.bzz", cwd=tmp_path)
        assert p.returncode == 1
        assert p.stderr.startswith("bad.bzz:1:") and "^" in p.stderr and "Traceback" not in p.stderr


@pytest.mark.parametrize("content", [b"", b"\x01\x00abc", b"\xff" * 40])
def test_malformed_bytecode_is_a_clean_error(tmp_path, content):
    (tmp_path / "junk.bo").write_bytes(content)
    for command in ("exec", "disasm"):
        p = buzzpy(command, "junk.bo", cwd=tmp_path)
        assert "Traceback" not in p.stderr
        assert p.returncode in (0, 1)


def test_missing_file(tmp_path):
    p = buzzpy("exec", "nope.bzz", cwd=tmp_path)
    assert p.returncode == 1 and "nope.bzz" in p.stderr
