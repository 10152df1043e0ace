"""The ``io`` table: fopen, fclose, fsize, fforeach, fwrite, on files the host allows.

A VM made with ``allow_io=False`` (the default for robots) refuses every
``fopen`` with ``EACCES``; ``buzzpy exec`` allows files, as the reference's bzzrun does.
"""
from __future__ import annotations

import errno as errno_codes
import os

from buzzpy.vm.native import expect_argc, expect_argc_at_least, expect_closure, expect_string, expect_table, mismatch
from buzzpy.vm.values import Table, UserData, to_text


def _set_errno(vm, code: int) -> None:
    io = vm.globals.get("io")
    if type(io) is Table:
        io.d["errno"] = code
        io.d["error_message"] = vm.new_string(os.strerror(code) if code else "No error")


def _handle(vm, f):
    table = expect_table(f)
    handle = table.d.get("handle")
    if type(handle) is not UserData:
        raise mismatch("userdata", handle)
    return handle.value


def io_fopen(vm, args):
    expect_argc(args, 2)
    path, mode = expect_string(args[1]), expect_string(args[2])
    if not vm.allow_io:
        _set_errno(vm, errno_codes.EACCES)
        return None
    try:
        f = open(path, mode.replace("b", "") + "b")
    except (OSError, ValueError) as err:
        _set_errno(vm, getattr(err, "errno", None) or errno_codes.EINVAL)
        return None
    _set_errno(vm, 0)
    t = Table()
    vm.strings.register("handle")
    vm.strings.register("name")
    t.d["handle"] = UserData(f)
    t.d["name"] = path
    return t


def io_fclose(vm, args):
    expect_argc(args, 1)
    _handle(vm, args[1]).close()
    _set_errno(vm, 0)
    return None


def io_fsize(vm, args):
    expect_argc(args, 1)
    f = _handle(vm, args[1])
    try:
        size = os.fstat(f.fileno()).st_size
    except (OSError, ValueError) as err:
        _set_errno(vm, getattr(err, "errno", None) or errno_codes.EBADF)
        return None
    _set_errno(vm, 0)
    return size


def io_fforeach(vm, args):
    expect_argc(args, 2)
    f = _handle(vm, args[1])
    fn = expect_closure(args[2])
    f.seek(0)
    lines = f.read().split(b"\n")
    if lines and lines[-1] == b"":
        lines.pop()  # the text after the last newline, if any, is a line too
    for raw in lines:
        vm.callback(fn, [vm.new_string(raw.decode("latin-1"))])
    _set_errno(vm, 0)
    return None


def io_fwrite(vm, args):
    expect_argc_at_least(args, 2)
    f = _handle(vm, args[1])
    f.write(("".join(to_text(a) for a in args[2:]) + "\n").encode("latin-1", "replace"))
    _set_errno(vm, 0)
    return None


FUNCTIONS = [("fopen", io_fopen), ("fclose", io_fclose), ("fsize", io_fsize),
             ("fforeach", io_fforeach), ("fwrite", io_fwrite)]


def install(vm) -> None:
    vm.strings.register("io")
    table = vm.table_of_natives(FUNCTIONS)
    vm.strings.register("errno")
    vm.strings.register("error_message")
    vm.strings.register("No error", protect=False)
    table.d["errno"] = 0
    table.d["error_message"] = "No error"
    vm.globals["io"] = table
