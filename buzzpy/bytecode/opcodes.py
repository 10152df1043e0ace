"""The one table of Buzz instructions (REFERENCE §3).

Everything else (assembler, disassembler, VM decoder) derives from ``OPS``; an
opcode takes a 4-byte argument iff its number is at least ``PUSHF``.
"""
from __future__ import annotations

from enum import IntEnum

# number, mnemonic, argument kind, one-line effect
OPS: list[tuple[int, str, str | None, str]] = [
    (0, "nop", None, "nothing; the first nop ends the registration prelude"),
    (1, "done", None, "stop: the script has finished"),
    (2, "pushnil", None, "push nil"),
    (3, "dup", None, "push the top of the stack again"),
    (4, "pop", None, "drop the top of the stack"),
    (5, "ret0", None, "return nil"),
    (6, "ret1", None, "return the top of the stack"),
    (7, "add", None, "#2 + #1"),
    (8, "sub", None, "#2 - #1"),
    (9, "mul", None, "#2 * #1"),
    (10, "div", None, "#2 / #1"),
    (11, "mod", None, "#2 % #1"),
    (12, "pow", None, "#2 ^ #1 (always float)"),
    (13, "unm", None, "-#1"),
    (14, "land", None, "#2 and #1 -> 0/1"),
    (15, "lor", None, "#2 or #1 -> 0/1"),
    (16, "lnot", None, "not #1 -> 0/1"),
    (17, "band", None, "#2 & #1 (ints)"),
    (18, "bor", None, "#2 | #1 (ints)"),
    (19, "bnot", None, "~#1 (int)"),
    (20, "lshift", None, "#2 << #1"),
    (21, "rshift", None, "#2 >> #1 (arithmetic)"),
    (22, "eq", None, "#2 == #1"),
    (23, "neq", None, "#2 != #1"),
    (24, "gt", None, "#2 > #1"),
    (25, "gte", None, "#2 >= #1"),
    (26, "lt", None, "#2 < #1"),
    (27, "lte", None, "#2 <= #1"),
    (28, "gload", None, "push the global named by the string #1"),
    (29, "gstore", None, "global named #2 := #1"),
    (30, "pusht", None, "push a new empty table"),
    (31, "tput", None, "#3[#2] := #1; pops all three"),
    (32, "tget", None, "push #2[#1]; pops both"),
    (33, "callc", None, "call a closure"),
    (34, "calls", None, "call a closure as a swarm closure"),
    (35, "pushf", "float", "push a float32"),
    (36, "pushi", "int", "push an int32"),
    (37, "pushs", "int", "push the string with this id"),
    (38, "pushcn", "addr", "push a Buzz closure for this bytecode offset"),
    (39, "pushcc", "int", "push a native closure for this function id"),
    (40, "pushl", "addr", "push a lambda capturing the current locals"),
    (41, "lload", "int", "push local slot N"),
    (42, "lstore", "int", "pop into local slot N"),
    (43, "lremove", "int", "drop the last N local slots"),
    (44, "jump", "addr", "jump"),
    (45, "jumpz", "addr", "pop; jump if nil or 0"),
    (46, "jumpnz", "addr", "pop; jump unless nil or 0"),
]

Op = IntEnum("Op", {name.upper(): num for num, name, _, _ in OPS})

NAME_OF: dict[int, str] = {num: name for num, name, _, _ in OPS}
NUMBER_OF: dict[str, int] = {name: num for num, name, _, _ in OPS}
ARG_KIND: dict[int, str | None] = {num: kind for num, _, kind, _ in OPS}
FIRST_WITH_ARG = Op.PUSHF
# Instructions whose argument is a code offset (written as a label in .basm).
ADDRESS_OPS = frozenset(num for num, _, kind, _ in OPS if kind == "addr")


def has_arg(opcode: int) -> bool:
    return opcode >= FIRST_WITH_ARG


def size_of(opcode: int) -> int:
    return 5 if opcode >= FIRST_WITH_ARG else 1
