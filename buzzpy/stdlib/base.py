"""Base built-ins: type, int, float, clone, size, foreach, map, reduce, filter, is*, log."""
from __future__ import annotations

import math
from typing import Any

from buzzpy.vm.native import expect_argc, expect_closure, expect_table, mismatch
from buzzpy.vm.values import Closure, NativeClosure, Table, UserData, is_true, to_text, type_name


def base_type(vm, args):
    expect_argc(args, 1)
    return vm.new_string(type_name(args[1]))


def base_int(vm, args):
    expect_argc(args, 1)
    v = args[1]
    if type(v) is not float:
        raise mismatch("float", v)
    if v != v or math.isinf(v) or not -2147483648 <= v < 2147483648:
        return -2147483648  # what x86's float->int conversion gives
    return int(v)


def base_float(vm, args):
    expect_argc(args, 1)
    v = args[1]
    if type(v) is not int:
        raise mismatch("integer", v)
    from buzzpy.numeric import f32
    return f32(v)


def clone_value(v: Any) -> Any:
    if type(v) is Table:
        return Table({clone_value(k): clone_value(x) for k, x in v.d.items()})
    return v


def base_clone(vm, args):
    expect_argc(args, 1)
    v = args[1]
    if type(v) is Table:
        # keys and values in iteration order, so the copy iterates the same way
        return Table({clone_value(k): clone_value(x) for k, x in vm.table_items(v)})
    return v


def base_size(vm, args):
    expect_argc(args, 1)
    return len(expect_table(args[1]).d)


def _table_and_closure(args):
    return expect_table(args[1]), expect_closure(args[2])


def base_foreach(vm, args):
    expect_argc(args, 2)
    t, f = _table_and_closure(args)
    call = vm.caller(f)
    for k, v in vm.table_items(t):
        call([k, v])
    return None


def base_map(vm, args):
    expect_argc(args, 2)
    t, f = _table_and_closure(args)
    out = Table()
    call = vm.caller(f)
    for k, v in vm.table_items(t):
        r = call([k, v])
        if r is not None:
            out.d[k] = r
    return out


def base_reduce(vm, args):
    expect_argc(args, 3)
    t, f = _table_and_closure(args)
    acc = args[3]
    call = vm.caller(f)
    for k, v in vm.table_items(t):
        acc = call([k, v, acc])
    return acc


def base_filter(vm, args):
    expect_argc(args, 2)
    t, f = _table_and_closure(args)
    out = Table()
    call = vm.caller(f)
    for k, v in vm.table_items(t):
        if is_true(call([k, v])):
            out.d[k] = v
    return out


def _predicate(test):
    def native(vm, args):
        expect_argc(args, 1)
        return 1 if test(args[1]) else 0
    return native


base_isnil = _predicate(lambda v: v is None)
base_isint = _predicate(lambda v: type(v) is int)
base_isfloat = _predicate(lambda v: type(v) is float)
base_isstring = _predicate(lambda v: type(v) is str)
base_istable = _predicate(lambda v: type(v) is Table)
base_isclosure = _predicate(lambda v: type(v) in (Closure, NativeClosure))
base_isuserdata = _predicate(lambda v: type(v) is UserData)

FUNCTIONS = [
    ("type", base_type), ("int", base_int), ("float", base_float), ("clone", base_clone),
    ("size", base_size), ("foreach", base_foreach), ("map", base_map), ("reduce", base_reduce),
    ("filter", base_filter), ("isnil", base_isnil), ("isint", base_isint), ("isfloat", base_isfloat),
    ("isstring", base_isstring), ("istable", base_istable), ("isclosure", base_isclosure),
    ("isuserdata", base_isuserdata),
]


def install(vm) -> None:
    for name, fn in FUNCTIONS:
        vm.strings.register(name)
        vm.globals[name] = vm.native(fn)


def base_log(vm, args):
    """``log(a, b, ...)``: the arguments' texts with no separator, as one line."""
    vm.output("".join(to_text(a) for a in args[1:]))
    return None


def install_log(vm) -> None:
    vm.strings.register("log")
    vm.globals["log"] = vm.native(base_log)


def install_id(vm) -> None:
    vm.strings.register("id")
    vm.globals["id"] = vm.robot_id
