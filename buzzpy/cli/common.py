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


def strip_ext(path: str, ext: str) -> str:
    return path[: -len(ext)] if path.endswith(ext) else path


__all__ = ["ByteWriter", "report", "strip_ext", "CompileError", "FormatError"]
