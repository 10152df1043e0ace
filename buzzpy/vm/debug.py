"""Looking inside a VM: call stacks, what a failed call tried to call, breakpoints.

Everything here is off the hot path: it runs after an error, or when a debugger has set a
breakpoint (then the robots run in the interpreter, whose BREAK instruction calls back).
"""
from __future__ import annotations

from dataclasses import dataclass

from buzzpy.errors import BuzzRuntimeError, Span
from buzzpy.vm.codes import *  # noqa: F401,F403 (the instruction numbers)
from buzzpy.vm.translate import stack_effect

def producer(raw: list, index: int, depth: int) -> int | None:
    """The instruction that pushed the value ``depth`` places below the top of the stack
    just before instruction ``index`` (0 = the top), walking back through straight code."""
    j = index - 1
    while j >= 0:
        op, arg = raw[j]
        if op in (CALLC, CALLS):
            argc = raw[j - 1][1] if j and raw[j - 1][0] == PUSHI else None
            if argc is None:
                return None
            pops, pushes = argc + 3, 1     # the count, the arguments, the closure, the self slot
        elif op in (JUMP, RET0, RET1, DONE):
            return None          # control came from elsewhere: the walk cannot tell
        else:
            need, delta = stack_effect(op)
            pops, pushes = need, need + delta
        if depth < pushes:
            return j
        depth += pops - pushes
        j -= 1
    return None


def describe_failed_call(raw: list, index: int, got: str) -> BuzzRuntimeError | None:
    """A clearer error for a call of something that is not a function (of type ``got``):
    what was called, by name."""
    argc = raw[index - 1][1] if index and raw[index - 1][0] == PUSHI else None
    if argc is None:
        return None
    j = producer(raw, index, argc + 1)
    if j is None or j == 0 or raw[j - 1][0] != PUSHS:
        return None
    op, name = raw[j][0], raw[j - 1][1]
    if not isinstance(name, str):
        return None
    if op == GLOAD:
        if got == "nil":
            return BuzzRuntimeError("name error", f"'{name}' is not defined")
        return BuzzRuntimeError("type mismatch", f"'{name}' is {_a(got)}, not a function")
    if op == TGET:
        if got == "nil":
            return BuzzRuntimeError("name error", f"field '{name}' is not defined")
        return BuzzRuntimeError("type mismatch", f"field '{name}' is {_a(got)}, not a function")
    return None


def _a(noun: str) -> str:
    return ("an " if noun[0] in "aeiou" else "a ") + noun


# ---------------------------------------------------------------- breakpoints
@dataclass
class Frame:
    """One Buzz frame of a paused robot: where it is, and its locals (slot 0 is self)."""

    where: Span | None
    locals: list
    offset: int = -1     # the bytecode offset it is at


# What BREAK can stand in front of: the instructions a statement's line starts with.
BREAKABLE = {PUSHNIL, PUSHS, PUSHI, PUSHF, LLOAD, GLOAD_NAMED, PUSHT, PUSHCN, PUSHCC, PUSHL, JUMP}


def frames_of(vm, pc: int, lsyms: list) -> list[Frame]:
    """The paused VM's Buzz call stack, outermost first: each frame saved in ``vm.frames``
    is a caller paused at its call (the instruction before its return address) with its
    locals, and the current frame is at instruction ``pc``."""
    offsets = vm.decoded.offsets
    places = [(ret_pc - 1, caller_locals) for ret_pc, _, caller_locals in vm.frames] + [(pc, lsyms)]
    return [Frame(vm.location(offsets[at]), list(locals_), offsets[at]) if 0 <= at < len(offsets)
            else Frame(None, list(locals_)) for at, locals_ in places]
