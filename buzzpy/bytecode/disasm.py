"""From bytecode back to an Assembly: decoding shared by ``disasm``, the VM loader
and debugging tools."""
from __future__ import annotations

from buzzpy.errors import FormatError
from buzzpy.bytecode.assembly import Assembly, Instr, Label
from buzzpy.bytecode.opcodes import ADDRESS_OPS, NAME_OF, Op, has_arg
from buzzpy.bytecode.program import Program
from buzzpy.numeric import float32_from_bits


def decode(program: Program) -> list[tuple[int, int, int | float | None]]:
    """The instructions of a program as (file offset, opcode, argument)."""
    code, base = program.code, program.code_base
    out: list[tuple[int, int, int | float | None]] = []
    pos = 0
    while pos < len(code):
        op = code[pos]
        if op not in NAME_OF:
            raise FormatError(f"unknown instruction {op} at offset {base + pos}")
        if has_arg(op):
            if pos + 5 > len(code):
                raise FormatError(f"instruction {NAME_OF[op]} at offset {base + pos} is cut short")
            word = int.from_bytes(code[pos + 1:pos + 5], "little")
            if op == Op.PUSHF:
                arg: int | float | None = float32_from_bits(word)
            elif op in (Op.PUSHI,):
                arg = word - (1 << 32) if word >= 1 << 31 else word
            else:
                arg = word
            out.append((base + pos, op, arg))
            pos += 5
        else:
            out.append((base + pos, op, None))
            pos += 1
    return out


def disassemble(program: Program) -> Assembly:
    """An Assembly that assembles back to the same bytes; targets get labels ``L<offset>``."""
    instrs = decode(program)
    targets = {arg for _, op, arg in instrs if op in ADDRESS_OPS}
    asm = Assembly(strings=list(program.strings), name="<disasm>")
    for offset, op, arg in instrs:
        if offset in targets:
            asm.items.append(Label(f"L{offset}", None, starts_chunk=op != Op.NOP))
        span = program.debug.get(offset)
        if op in ADDRESS_OPS:
            asm.items.append(Instr(op, f"L{arg}", span))
        else:
            asm.items.append(Instr(op, arg, span))
    missing = targets - {offset for offset, _, _ in instrs}
    if missing:
        raise FormatError(f"jump or closure target {min(missing)} is not an instruction boundary")
    return asm
