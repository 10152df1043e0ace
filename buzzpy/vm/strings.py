"""The string registry: every string the VM knows has an id (REFERENCE §6.7).

Ids decide the iteration order of tables with string keys (bucket = id % 10),
so they are handed out exactly as the reference does: the bytecode's strings
first (0..N-1), then the runtime's own names in registration order, then
strings made at run time, each on first appearance. Ids are never reused.
Unprotected strings that nothing reaches any more are removed by ``collect``
(``buzzpy.vm.gc``); one made again later gets a new id, as in the reference.
"""
from __future__ import annotations

from buzzpy.errors import BuzzRuntimeError


class StringTable:
    __slots__ = ("ids", "by_id", "next_id", "protected", "new_bytes")

    def __init__(self) -> None:
        self.ids: dict[str, int] = {}
        self.by_id: dict[int, str] = {}
        self.next_id = 0
        self.protected: set[int] = set()
        self.new_bytes = 0     # bytes of the strings registered since the last collection

    def register(self, s: str, protect: bool = True) -> int:
        sid = self.ids.get(s)
        if sid is None:
            sid = self.next_id
            self.next_id += 1
            self.ids[s] = sid
            self.by_id[sid] = s
            self.new_bytes += len(s)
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

    def unprotected(self) -> int:
        return len(self.ids) - len(self.protected)

    def collect(self, reachable: set[str]) -> int:
        """Remove the unprotected strings not in ``reachable``; returns how many went."""
        protected, by_id = self.protected, self.by_id
        dead = [(s, sid) for s, sid in self.ids.items() if sid not in protected and s not in reachable]
        for s, sid in dead:
            del self.ids[s]
            del by_id[sid]
        self.new_bytes = 0
        return len(dead)

    def __len__(self) -> int:
        return len(self.ids)
