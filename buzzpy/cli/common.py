"""Helpers shared by the commands: output of Buzz text, error reporting."""
from __future__ import annotations

import sys

from buzzpy.errors import BuzzError, CompileError, FormatError


class ByteWriter:
    """Write Buzz strings (bytes held as latin-1 characters) to a binary stream."""

    def __init__(self, stream):
        self.stream = getattr(stream, "buffer", stream)

    def line(self, text: str) -> None:
        self.stream.write(text.encode("latin-1", "replace") + b"\n")

    def write(self, text: str) -> None:
        self.stream.write(text.encode("latin-1", "replace"))

    def flush(self) -> None:
        self.stream.flush()


def report(err: BuzzError) -> int:
    """Print a compile or format error on stderr; return the exit status."""
    sys.stdout.flush()
    if isinstance(err, CompileError):
        print(err.render(), file=sys.stderr)
    else:
        print(str(err), file=sys.stderr)
    return 1


def write_program(program, bo_path: str, bdb_path: str | None = None) -> None:
    """Write a program's bytecode and, beside it unless told otherwise, its debug info."""
    with open(bo_path, "wb") as f:
        f.write(program.to_bo())
    with open(bdb_path or strip_ext(bo_path, ".bo") + ".bdb", "wb") as f:
        f.write(program.to_bdb())


def strip_ext(path: str, ext: str) -> str:
    return path[: -len(ext)] if path.endswith(ext) else path


__all__ = ["ByteWriter", "report", "strip_ext", "write_program", "CompileError", "FormatError"]
