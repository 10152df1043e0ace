"""The exceptions buzzpy raises.

Every failure a user can cause (bad source, bad bytecode, a runtime error in a
script) is a ``BuzzError``. Anything else escaping buzzpy is a bug in buzzpy.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Span:
    """A position in a source file. ``line`` and ``col`` are both 1-based."""

    file: str
    line: int
    col: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


class BuzzError(Exception):
    """Base class of every error a Buzz user can cause."""


class CompileError(BuzzError):
    """A script that does not compile; rendered as ``FILE:LINE:COL: message``
    followed by the source line and a caret under the column."""

    def __init__(self, message: str, span: Span | None = None, source_line: str | None = None,
                 expected: list[str] | None = None):
        super().__init__(message)
        self.message = message
        self.span = span
        self.source_line = source_line
        self.expected = expected or []

    def render(self) -> str:
        head = f"{self.span}: {self.message}" if self.span else self.message
        lines = [head]
        if self.span and self.source_line is not None:
            text = self.source_line.rstrip("\r\n").expandtabs(1)
            lines.append("  " + text)
            lines.append("  " + " " * max(self.span.col - 1, 0) + "^")
        if self.expected:
            lines.append("  expected: " + ", ".join(self.expected))
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.render()


class FormatError(BuzzError):
    """Malformed bytecode, debug info or assembly text."""


class BuzzRuntimeError(BuzzError):
    """An error raised while a script runs.

    ``kind`` is the reference's error description ("type mismatch", ...), the
    message is the detail; ``span`` is filled in by the VM from the debug info
    of the failing instruction.
    """

    def __init__(self, kind: str, detail: str | None = None):
        super().__init__(f"{kind}: {detail}" if detail else kind)
        self.kind = kind
        self.detail = detail
        self.span: Span | None = None
        self.offset: int | None = None
        self.traceback: list[int | None] = []    # offsets: the failing one, then each call site out
        self.stack: list[Span | None] = []       # the same as positions, outermost first (innermost last)

    @property
    def message(self) -> str:
        return f"{self.kind}: {self.detail}" if self.detail else self.kind

    def one_line(self) -> str:
        """'FILE:LINE:COL: message (called from A > B)', for log lines."""
        head = f"{self.span}: {self.message}" if self.span else self.message
        calls = [str(span) if span else "?" for span in self.stack[:-1]]
        return head + (f" (called from {' > '.join(calls)})" if calls else "")

    def called_from(self) -> list[str]:
        """The call sites that led to the error, outermost first: 'called from FILE:LINE:COL'."""
        return [f"called from {span}" if span else "called from (no debug information)" for span in self.stack[:-1]]


class PacketError(BuzzError):
    """A malformed network packet or message; counted and dropped by hosts."""
