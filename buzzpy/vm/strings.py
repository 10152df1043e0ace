"""The string registry: every string the VM knows has an id (REFERENCE §6.7).

Ids decide the iteration order of tables with string keys (bucket = id % 10),
so they are handed out exactly as the reference does: the bytecode's strings
first (0..N-1), then the runtime's own names in registration order, then
strings made at run time, each on first appearance. Ids are never reused.
"""
from __future__ import annotations

from buzzpy.errors import BuzzRuntimeError


class StringTable:
    __slots__ = ("ids", "by_id", "next_id", "protected")

    def __init__(self) -> None:
        self.ids: dict[str, int] = {}
        self.by_id: dict[int, str] = {}
        self.next_id = 0
        self.protected: set[int] = set()

    def register(self, s: str, protect: bool = True) -> int:
        sid = self.ids.get(s)
        if sid is None:
            sid = self.next_id
            self.next_id += 1
            self.ids[s] = sid
            self.by_id[sid] = s
        if protect:
            self.protected.add(sid)
        return sid

    def id_of(self, s: str) -> int:
        """The id of a string, registering it (unprotected) if it is new."""
        sid = self.ids.get(s)
        return sid if sid is not None else self.register(s, protect=False)

    def string_of(self, sid: int) -> str:
        try:
            return self.by_id[sid]
        except KeyError:
            raise BuzzRuntimeError("unknown string id", f"id read = {sid}") from None

    def __len__(self) -> int:
        return len(self.ids)
