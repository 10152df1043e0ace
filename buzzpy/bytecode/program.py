"""Program: a string table, the code bytes and the debug map; the .bo and .bdb formats.

``.bo`` (REFERENCE §4.2): u16 LE string count, NUL-terminated strings, then the
code to the end of the file. Offsets in the code (jumps, closures) count from
the start of the file. ``.bdb`` (§4.3): records of u32 offset, u64 line,
u64 column, u16 name length and the file name, little-endian.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass, field

from buzzpy.errors import FormatError, Span

_BDB_RECORD = struct.Struct("<IQQH")


def _encode_string(s: str) -> bytes:
    return s.encode("latin-1")


@dataclass
class Program:
    strings: list[str]
    code: bytes
    debug: dict[int, Span] = field(default_factory=dict)
    # Names of each function's local slots, by the function's entry offset: known when the
    # program was compiled here (not kept in .bo or .bdb files); debuggers show them.
    local_names: dict[int, list[str]] = field(default_factory=dict, compare=False, repr=False)

    def __getstate__(self) -> dict:
        # VMs attach their decoded form (with translated functions) to the program they run;
        # it is rebuilt where the program lands, and functions made by exec cannot be pickled.
        return {k: v for k, v in self.__dict__.items() if k != "_decoded"}

    @staticmethod
    def header_size(strings: list[str]) -> int:
        return 2 + sum(len(_encode_string(s)) + 1 for s in strings)

    @property
    def code_base(self) -> int:
        """The file offset of the first code byte."""
        return self.header_size(self.strings)

    # ------------------------------------------------------------------ .bo
    def to_bo(self) -> bytes:
        out = bytearray(len(self.strings).to_bytes(2, "little"))
        for s in self.strings:
            raw = _encode_string(s)
            if b"\0" in raw:
                raise FormatError(f"a string cannot contain a NUL byte: {s!r}")
            out += raw + b"\0"
        return bytes(out + self.code)

    @classmethod
    def from_bo(cls, data: bytes, debug: dict[int, Span] | None = None) -> "Program":
        if len(data) < 2:
            raise FormatError("bytecode too short: no string count")
        count = int.from_bytes(data[:2], "little")
        pos = 2
        strings = []
        for index in range(count):
            end = data.find(b"\0", pos)
            if end < 0:
                raise FormatError(f"bytecode truncated in string {index} of {count}")
            strings.append(data[pos:end].decode("latin-1"))
            pos = end + 1
        return cls(strings, bytes(data[pos:]), debug or {})

    # ----------------------------------------------------------------- .bdb
    def to_bdb(self) -> bytes:
        out = bytearray()
        for offset in sorted(self.debug):
            span = self.debug[offset]
            name = span.file.encode("utf-8")
            out += _BDB_RECORD.pack(offset, span.line, span.col, len(name)) + name
        return bytes(out)

    @staticmethod
    def read_bdb(data: bytes) -> dict[int, Span]:
        debug: dict[int, Span] = {}
        pos = 0
        while pos < len(data):
            if pos + _BDB_RECORD.size > len(data):
                raise FormatError("debug info truncated")
            offset, line, col, name_len = _BDB_RECORD.unpack_from(data, pos)
            pos += _BDB_RECORD.size
            if pos + name_len > len(data):
                raise FormatError("debug info truncated in a file name")
            name = data[pos:pos + name_len].decode("utf-8", "replace")
            pos += name_len
            debug[offset] = Span(name, line, col)
        return debug
