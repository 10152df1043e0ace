"""Assembly: the model between the code generator, the .basm text and the bytecode.

An ``Assembly`` is a string table plus a list of labels and instructions; each
instruction may carry the source span it came from. ``assemble`` lays it out
as the reference's ``bzzasm`` does and returns a ``Program``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from buzzpy.errors import FormatError, Span
from buzzpy.bytecode.opcodes import NUMBER_OF, ADDRESS_OPS, has_arg, size_of, Op
from buzzpy.bytecode.program import Program
from buzzpy.numeric import strtof, strtoul32, float32_bits


@dataclass(slots=True)
class Label:
    name: str
    span: Span | None = None
    starts_chunk: bool = False  # written after a blank line in .basm


@dataclass(slots=True)
class Instr:
    """One instruction. ``arg`` is the argument as written: a label name or
    numeric text (the assembler converts text with strtoul/strtof), an int,
    or a float."""

    op: int
    arg: str | int | float | None = None
    span: Span | None = None
    line: int = 0  # line in the .basm text, for assembler errors


@dataclass
class Assembly:
    strings: list[str] = field(default_factory=list)
    items: list[Label | Instr] = field(default_factory=list)
    name: str = "<assembly>"
    local_names: dict[str, list[str]] = field(default_factory=dict)   # function label -> slot names

    def emit(self, mnemonic: str, arg: str | int | float | None = None, span: Span | None = None) -> Instr:
        instr = Instr(NUMBER_OF[mnemonic], arg, span)
        self.items.append(instr)
        return instr

    def label(self, name: str, span: Span | None = None, starts_chunk: bool = False) -> None:
        self.items.append(Label(name, span, starts_chunk))


def _encode_arg(instr: Instr, labels: dict[str, int], name: str) -> int:
    """The 32-bit argument word of an instruction."""
    arg = instr.arg
    where = f"{name}:{instr.line}" if instr.line else name
    if arg is None:
        raise FormatError(f"ERROR: {where} missing argument")
    if instr.op == Op.PUSHF:
        if isinstance(arg, str):
            value, _ = strtof(arg)
        else:
            value = float(arg)
        return float32_bits(value)
    if isinstance(arg, str):
        value, parsed = strtoul32(arg)
        if value == 0 and not parsed:
            if arg not in labels:
                raise FormatError(f"ERROR: {name}: unknown label \"{arg}\"")
            return labels[arg]
        return value
    if instr.op in ADDRESS_OPS and not isinstance(arg, int):
        raise FormatError(f"ERROR: {where} bad address {arg!r}")
    return int(arg) & 0xFFFFFFFF


def assemble(asm: Assembly) -> Program:
    """Lay out the instructions after the string table and resolve labels."""
    header = Program.header_size(asm.strings)
    labels: dict[str, int] = {}
    offset = header
    for item in asm.items:
        if isinstance(item, Label):
            labels[item.name] = offset
        else:
            offset += size_of(item.op)
    code_end = offset
    for label_name, target in labels.items():
        if target >= code_end and target != header:
            raise FormatError(f"ERROR: {asm.name}: label \"{label_name}\" is beyond the end of the code")
    code = bytearray()
    debug: dict[int, Span] = {}
    offset = header
    for item in asm.items:
        if isinstance(item, Label):
            if item.span is not None:
                debug[offset] = item.span
            continue
        if item.span is not None:
            debug[offset] = item.span
        code.append(item.op)
        if has_arg(item.op):
            code += _encode_arg(item, labels, asm.name).to_bytes(4, "little")
        offset += size_of(item.op)
    names = {labels[label]: slots for label, slots in asm.local_names.items() if label in labels}
    return Program(list(asm.strings), bytes(code), debug, names)
