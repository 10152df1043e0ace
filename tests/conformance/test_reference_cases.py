"""Differential conformance against the C reference's recorded output, bytecode and assembly.

The cases live in ``../shared/conformance``; the comparison rules are those of its
``check.py`` (exact output, relaxed for error cases), which these tests import.
"""
from __future__ import annotations

import importlib.util
import io
import os
import shutil
import subprocess
import sys

import pytest

from tests.conftest import CONFORMANCE, NO_SHARED

pytestmark = pytest.mark.skipif(CONFORMANCE is None, reason=NO_SHARED)


def _cases(suffix: str = ".bzz") -> list[str]:
    if CONFORMANCE is None:
        return ["<none>"]
    return sorted(f[: -len(suffix)] for f in os.listdir(CONFORMANCE) if f.endswith(suffix))


def _checker():
    spec = importlib.util.spec_from_file_location("conformance_check", CONFORMANCE / "check.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _expected(name: str) -> str:
    own = CONFORMANCE / f"{name}.buzzpy"
    path = own if own.exists() else CONFORMANCE / f"{name}.expected"
    return path.read_text(encoding="latin-1")


@pytest.mark.parametrize("name", _cases())
def test_exec_matches_reference_output(name, tmp_path, monkeypatch):
    from buzzpy.cli.exec_cmd import execute_file
    shutil.copy(CONFORMANCE / f"{name}.bzz", tmp_path / f"{name}.bzz")
    monkeypatch.chdir(tmp_path)
    out, err = io.BytesIO(), io.StringIO()
    rc = execute_file(f"{name}.bzz", out, err)
    good, why = _checker().compare(name, _expected(name), out.getvalue().decode("latin-1"), err.getvalue(), rc)
    assert good, f"{why}\n--- stdout\n{out.getvalue().decode('latin-1')}--- stderr\n{err.getvalue()}"


@pytest.mark.parametrize("name", _cases(".bo"))
def test_compiled_bytecode_is_byte_identical(name):
    from buzzpy.compiler.driver import compile_file
    os.chdir(CONFORMANCE)
    mine = compile_file(f"{name}.bzz").to_bo()
    assert mine == (CONFORMANCE / f"{name}.bo").read_bytes()


def _strip_debug(text: str) -> list[str]:
    return [line.split("\t|")[0].split("|")[0] if line.lstrip().startswith(("@", "\t")) or not line.startswith("'")
            else line for line in text.splitlines()]


@pytest.mark.parametrize("name", _cases(".basm"))
def test_assembly_round_trips(name):
    from buzzpy.bytecode.assembly import assemble
    from buzzpy.bytecode.basm import read_basm, write_basm
    from buzzpy.bytecode.disasm import disassemble
    from buzzpy.bytecode.program import Program
    from buzzpy.compiler.driver import compile_to_assembly, read_source
    reference_text = (CONFORMANCE / f"{name}.basm").read_text(encoding="latin-1")
    reference_bo = (CONFORMANCE / f"{name}.bo").read_bytes()
    # the reference's assembly assembles to the reference's bytecode
    assert assemble(read_basm(reference_text, f"{name}.basm")).to_bo() == reference_bo
    # our disassembly of that bytecode assembles back to the same bytes
    assert assemble(read_basm(write_basm(disassemble(Program.from_bo(reference_bo))))).to_bo() == reference_bo
    # and our compiler writes the reference's assembly, line for line, debug annotations aside
    os.chdir(CONFORMANCE)
    ours = write_basm(compile_to_assembly(read_source(f"{name}.bzz"), f"{name}.bzz"))
    assert _strip_debug(ours) == _strip_debug(reference_text)


def test_check_script_passes_on_the_buzzpy_command(tmp_path):
    """The conformance folder's own checker, run against a ``buzzpy`` executable."""
    wrapper = tmp_path / "buzzpy"
    wrapper.write_text(f"#!/bin/sh\nexec {sys.executable} -m buzzpy \"$@\"\n")
    wrapper.chmod(0o755)
    p = subprocess.run([sys.executable, str(CONFORMANCE / "check.py"), str(wrapper), str(CONFORMANCE)],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr


@pytest.mark.parametrize("name", [n for n in _cases(".bo") if not n.startswith("err_")])
def test_reference_bytecode_runs_with_the_same_output(name, tmp_path, monkeypatch):
    """The VM runs .bo files made by the reference toolchain, not only its own."""
    from buzzpy.cli.exec_cmd import execute_file
    shutil.copy(CONFORMANCE / f"{name}.bo", tmp_path / f"{name}.bo")
    monkeypatch.chdir(tmp_path)
    out, err = io.BytesIO(), io.StringIO()
    rc = execute_file(f"{name}.bo", out, err)
    assert (out.getvalue().decode("latin-1") + err.getvalue() + f"# exit {rc}\n") == _expected(name)
