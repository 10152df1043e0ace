"""The ``string`` table: length, sub, concat, tostring, toint, tofloat."""
from __future__ import annotations

from buzzpy.errors import BuzzRuntimeError
from buzzpy.numeric import strtof, strtol32
from buzzpy.vm.native import expect_argc, expect_argc_at_least, expect_int, expect_string
from buzzpy.vm.values import to_text


def string_length(vm, args):
    expect_argc(args, 1)
    return len(expect_string(args[1]))


def string_sub(vm, args):
    if len(args) - 1 not in (2, 3):
        raise BuzzRuntimeError("wrong number of local variables",
                               f"expected 2 or 3 parameters, got {len(args) - 1}")
    s = expect_string(args[1])
    start = max(expect_int(args[2]), 0)
    end = expect_int(args[3]) if len(args) == 4 else len(s)
    if start >= len(s) or end < start:
        return None
    return vm.new_string(s[start:min(end, len(s))])


def string_concat(vm, args):
    expect_argc_at_least(args, 2)
    return vm.new_string("".join(expect_string(a) for a in args[1:]))


def string_tostring(vm, args):
    expect_argc(args, 1)
    return vm.new_string(to_text(args[1]))


def string_toint(vm, args):
    expect_argc(args, 1)
    return strtol32(expect_string(args[1]))


def string_tofloat(vm, args):
    expect_argc(args, 1)
    value, parsed = strtof(expect_string(args[1]))
    return value if parsed else None


FUNCTIONS = [("length", string_length), ("sub", string_sub), ("concat", string_concat),
             ("tostring", string_tostring), ("toint", string_toint), ("tofloat", string_tofloat)]


def install(vm) -> None:
    vm.strings.register("string")
    vm.globals["string"] = vm.table_of_natives(FUNCTIONS)
