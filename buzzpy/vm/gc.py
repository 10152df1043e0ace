"""Collecting the strings a VM no longer reaches, and measuring what it holds.

Python frees tables and closures by itself; what it cannot free is the string
registry (``vm.strings``), which must hold every string that has an id, since ids
decide table order (REFERENCE §6.6, §6.7). As in the reference, unprotected strings
(made at run time) that nothing reachable holds are removed, and one made again later
gets a new id. The reference collects at the start of every instruction step; buzzpy
collects between host calls (``VM.maintain``), when no Buzz code is running, so that
the only roots are the VM's globals, its top-level locals and the per-robot state of
its libraries (swarms, stigmergy, listeners, the out-queue).

The same walk measures the heap, roughly (string bytes plus a fixed cost per table
entry and object), for ``VM(max_memory=...)``.
"""
from __future__ import annotations

from collections import deque
from typing import Any

from buzzpy.vm.values import Closure, NativeClosure, Table, UserData

ENTRY_BYTES = 64      # a table entry or a list slot, roughly, in CPython
OBJECT_BYTES = 100    # a table, closure or library object
_SKIP = (int, float, bool, type(None), bytes, bytearray)


def trace(vm) -> tuple[set[str], int]:
    """(the strings reachable from the VM's roots, an estimate of the bytes they and every
    reachable value take)."""
    strings: set[str] = set()
    seen: set[int] = set()
    size = 0
    todo: deque = deque([vm.globals, vm.top_locals, vm.frames, vm.extensions])
    while todo:
        obj = todo.pop()
        t = type(obj)
        if t is str:
            if obj not in strings:
                strings.add(obj)
                size += len(obj) + 49
            continue
        if t in _SKIP or id(obj) in seen:
            continue
        seen.add(id(obj))
        size += OBJECT_BYTES
        if t is Table:
            size += ENTRY_BYTES * len(obj.d)
            todo.extend(obj.d.keys())
            todo.extend(obj.d.values())
        elif t is Closure or t is NativeClosure:
            todo.extend(obj.actrec)
        elif t is UserData:
            continue        # the host's own object: not Buzz's to walk
        elif t is dict:
            size += ENTRY_BYTES * len(obj)
            todo.extend(obj.keys())
            todo.extend(obj.values())
        elif t in (list, tuple, set, frozenset, deque):
            size += ENTRY_BYTES * len(obj)
            todo.extend(obj)
        elif t.__module__.startswith("buzzpy."):
            todo.extend(_fields(obj))      # library state: swarm, stigmergy entries, out-queue
    return strings, size


def _fields(obj: Any) -> list:
    values = list(getattr(obj, "__dict__", {}).values())
    for cls in type(obj).__mro__:
        for name in getattr(cls, "__slots__", ()):
            if hasattr(obj, name):
                values.append(getattr(obj, name))
    return values
