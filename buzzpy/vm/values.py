"""Buzz values as Python objects.

nil is ``None``, an int is a Python ``int`` kept in int32 range, a float is a
Python ``float`` holding a float32 value, a string is a ``str`` whose characters
are the string's bytes (latin-1). Tables, closures and userdata are the classes
below; they compare by identity.
"""
from __future__ import annotations

import math
from typing import Any, Callable

from buzzpy.numeric import format_float

TYPE_NAMES = {type(None): "nil", int: "integer", float: "float", str: "string"}


class Table:
    """A Buzz table: a dict plus the reference's iteration order.

    The reference hashes keys into 10 buckets and iterates bucket by bucket, in
    insertion order inside a bucket; re-assigning a key moves it to the end of
    its bucket. The dict keeps insertion order (re-assignment deletes first),
    and iteration sorts stably by bucket. int 1 and float 1.0 are one key, as
    they are for Python dicts.
    """

    __slots__ = ("d",)

    def __init__(self, d: dict | None = None):
        self.d: dict = {} if d is None else d

    def __len__(self) -> int:
        return len(self.d)

    def keys_in_order(self, string_id: Callable[[str], int]) -> list:
        d = self.d
        kinds = set(map(type, d))        # the common tables, all-int or all-string keys, sort in C
        if kinds == {int} and min(d) >= 0:
            return sorted(d, key=(10).__rmod__)
        if kinds == {str}:
            return sorted(d, key=lambda key: string_id(key) % 10)

        def bucket(key) -> int:
            t = type(key)
            if t is int:
                r = int(math.fmod(key, 10))  # C's % truncates toward zero
                return (r & 0xFFFFFFFF) % 10
            if t is float:
                if key != key or math.isinf(key):
                    return 0
                return (int(key) & 0xFFFFFFFF) % 10
            return string_id(key) % 10

        return sorted(self.d, key=bucket)

    def items_in_order(self, string_id: Callable[[str], int]) -> list[tuple]:
        d = self.d
        return [(k, d[k]) for k in self.keys_in_order(string_id)]

    def __repr__(self) -> str:
        return f"Table({self.d!r})"


class Closure:
    """A Buzz function: bytecode offset ``addr`` plus its activation record.

    ``actrec[0]`` is ``self``; for lambdas the rest is the snapshot of the
    enclosing locals taken when the lambda was created (capture by value).
    """

    __slots__ = ("addr", "actrec")

    def __init__(self, addr: int, actrec: list):
        self.addr = addr
        self.actrec = actrec

    def with_self(self, obj: Any) -> "Closure":
        return Closure(self.addr, [obj] + self.actrec[1:])


class NativeClosure:
    """A Python function callable from Buzz. ``fid`` is its index in the VM's
    native registry (what ``log`` prints); ``fn(vm, args)`` gets ``args[0]`` =
    self and ``args[1:]`` = the call's arguments, and returns a Buzz value."""

    __slots__ = ("fid", "fn", "actrec")

    def __init__(self, fid: int, fn: Callable, actrec: list | None = None):
        self.fid = fid
        self.fn = fn
        self.actrec = actrec if actrec is not None else [None]

    def with_self(self, obj: Any) -> "NativeClosure":
        return NativeClosure(self.fid, self.fn, [obj] + self.actrec[1:])


class UserData:
    """An opaque host object (io file handles, host devices)."""

    __slots__ = ("value",)

    def __init__(self, value: Any):
        self.value = value


def type_name(v: Any) -> str:
    """The name ``type()`` returns."""
    name = TYPE_NAMES.get(type(v))
    if name is not None:
        return name
    if isinstance(v, Table):
        return "table"
    if isinstance(v, (Closure, NativeClosure)):
        return "closure"
    return "userdata"


SHORT_NAMES = {"integer": "int"}


def short_type_name(v: Any) -> str:
    """Type names for buzzpy's own error messages ("cannot add nil and int")."""
    name = type_name(v)
    return SHORT_NAMES.get(name, name)


def is_true(v: Any) -> bool:
    """Only nil and the integer 0 are false."""
    return not (v is None or (v == 0 and type(v) is int))


def to_text(v: Any) -> str:
    """The text ``log`` prints for a value."""
    t = type(v)
    if t is str:
        return v
    if t is int:
        return str(v)
    if t is float:
        return format_float(v)
    if v is None:
        return "[nil]"
    if t is Table:
        return f"[table with {len(v.d)} elems]"
    if t is Closure:
        return f"[n-closure @{v.addr}]"
    if t is NativeClosure:
        return f"[c-closure @{v.fid}]"
    return f"[userdata @{id(v):#x}]"


def describe(value: Any) -> str:
    """A value for people reading state (the REPL, recordings): a table with its entries,
    one level deep, a string quoted, anything else as ``log`` prints it."""
    if isinstance(value, Table):
        items = list(value.d.items())
        inner = ", ".join(f"{to_text(k)}: {to_text(v)}" for k, v in items[:8])
        return "{" + inner + (", ..." if len(items) > 8 else "") + "}"
    if isinstance(value, str):
        return repr(value)
    return to_text(value)
