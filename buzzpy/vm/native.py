"""Helpers for writing natives: argument checks with the reference's wording (§9.1).

A native is ``fn(vm, args) -> value`` where ``args[0]`` is ``self`` and
``args[1:]`` are the call's arguments.
"""
from __future__ import annotations

from typing import Any

from buzzpy.errors import BuzzRuntimeError
from buzzpy.vm.values import Closure, NativeClosure, Table, type_name


def expect_argc(args: list, n: int) -> None:
    if len(args) - 1 != n:
        raise BuzzRuntimeError("wrong number of local variables",
                               f"expected {n} parameters, got {len(args) - 1}")


def expect_argc_at_least(args: list, n: int) -> None:
    if len(args) - 1 < n:
        raise BuzzRuntimeError("wrong number of local variables",
                               f"expected at least {n} parameters, got {len(args) - 1}")


def mismatch(expected: str, got: Any) -> BuzzRuntimeError:
    return BuzzRuntimeError("type mismatch", f"expected {expected}, got {type_name(got)}")


def expect_table(v: Any) -> Table:
    if type(v) is not Table:
        raise mismatch("table", v)
    return v


def expect_closure(v: Any) -> Closure | NativeClosure:
    if type(v) is not Closure and type(v) is not NativeClosure:
        raise mismatch("closure", v)
    return v


def expect_int(v: Any) -> int:
    if type(v) is not int:
        raise mismatch("integer", v)
    return v


def expect_string(v: Any) -> str:
    if type(v) is not str:
        raise mismatch("string", v)
    return v


def expect_number(v: Any, argument: int | None = None) -> float:
    t = type(v)
    if t is int or t is float:
        return v
    where = f" for argument {argument}" if argument else ""
    raise BuzzRuntimeError("type mismatch", f"expected float or integer{where}, got {type_name(v)}")
