"""Instruction numbers as plain ints, for the interpreter and the translation.

The numbers are the reference's (``bytecode/opcodes.py``); plain ints because comparing an
``IntEnum`` member costs more in the dispatch loop. Above them, buzzpy's own internal
instructions, made when a program is decoded.
"""
from buzzpy.bytecode.opcodes import Op

(NOP, DONE, PUSHNIL, DUP, POP, RET0, RET1, ADD, SUB, MUL, DIV, MOD, POW, UNM, LAND, LOR, LNOT,
 BAND, BOR, BNOT, LSHIFT, RSHIFT, EQ, NEQ, GT, GTE, LT, LTE, GLOAD, GSTORE, PUSHT, TPUT, TGET,
 CALLC, CALLS, PUSHF, PUSHI, PUSHS, PUSHCN, PUSHCC, PUSHL, LLOAD, LSTORE, LREMOVE, JUMP, JUMPZ,
 JUMPNZ) = range(47)
assert JUMPNZ == Op.JUMPNZ and PUSHF == Op.PUSHF and len(Op) == 47

# ``pushs`` of a string id that is not in the bytecode's own table:
PUSHS_RUNTIME = 100
# ``pushs NAME`` fused with the ``gload`` or ``tget`` after it (the commonest pairs by far:
# every global read and every ``t.field``). The second instruction stays in place, so a
# jump to it still works, and the fused one steps over it.
GLOAD_NAMED = 101
TGET_NAMED = 102
# A debugger's breakpoint in front of the instruction it holds (``vm/debug.py``).
BREAK = 103
