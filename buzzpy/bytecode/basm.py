"""The textual assembly (.basm) of the reference's bzzparse/bzzasm (REFERENCE §4.1).

Reading follows bzzasm line by line: ``!N`` string count, ``'text`` strings,
``@label``, and ``mnemonic [arg]``, each optionally followed by a tab and
``|line,col,file``. buzzpy adds one form the reference cannot express: a
string containing a newline is written as ``"`` followed by the string with
``\\n``, ``\\r`` and ``\\\\`` escaped.
"""
from __future__ import annotations

from buzzpy.errors import FormatError, Span
from buzzpy.bytecode.assembly import Assembly, Instr, Label
from buzzpy.bytecode.opcodes import NAME_OF, NUMBER_OF, has_arg
from buzzpy.numeric import shortest_float32_text


def _parse_debug(text: str) -> Span | None:
    parts = text.split(",", 2)
    if len(parts) != 3:
        return None
    try:
        return Span(parts[2], int(parts[0]), int(parts[1]))
    except ValueError:
        return None


def _escape(s: str) -> str:
    return s.replace("\\", "\\\\").replace("\n", "\\n").replace("\r", "\\r")


def _unescape(s: str) -> str:
    out, i = [], 0
    while i < len(s):
        c = s[i]
        if c == "\\" and i + 1 < len(s):
            out.append({"n": "\n", "r": "\r", "\\": "\\"}.get(s[i + 1], s[i + 1]))
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


def read_basm(text: str, name: str = "<basm>") -> Assembly:
    """Parse .basm text into an Assembly (strings, labels, instructions)."""
    asm = Assembly(name=name)
    declared_count: int | None = None
    for lineno, raw in enumerate(text.split("\n"), start=1):
        line = raw.lstrip(" \t\r\f\v")
        if line.endswith("\r"):
            line = line[:-1]
        if not line or line.startswith("#"):
            continue
        if line[0] == "!":
            try:
                declared_count = int(line[1:].strip())
            except ValueError:
                raise FormatError(f"ERROR: {name}:{lineno} bad string count \"{line}\"") from None
            continue
        if line[0] == "'":
            asm.strings.append(line[1:])
            continue
        if line[0] == '"':
            asm.strings.append(_unescape(line[1:]))
            continue
        body, _, debug = line.partition("|")
        span = _parse_debug(debug) if debug else None
        body = body.rstrip(" \t")
        if body.startswith("@"):
            asm.items.append(Label(body[1:], span))
            continue
        mnemonic, _, arg = body.partition(" ")
        mnemonic = mnemonic.strip()
        if mnemonic not in NUMBER_OF:
            raise FormatError(f"ERROR: {name}:{lineno} unknown instruction \"{line}\"")
        op = NUMBER_OF[mnemonic]
        arg = arg.strip()
        if has_arg(op):
            if not arg:
                raise FormatError(f"ERROR: {name}:{lineno} instruction \"{mnemonic}\" needs an argument")
            if arg.startswith("@"):
                arg = arg[1:]
            asm.items.append(Instr(op, arg, span, lineno))
        else:
            asm.items.append(Instr(op, None, span, lineno))
    if declared_count is not None and declared_count != len(asm.strings):
        raise FormatError(f"ERROR: {name}: {len(asm.strings)} strings given, {declared_count} declared")
    return asm


def _format_arg(instr: Instr) -> str:
    arg = instr.arg
    if isinstance(arg, float):
        return shortest_float32_text(arg)
    if isinstance(arg, str):
        from buzzpy.bytecode.opcodes import ADDRESS_OPS
        if instr.op in ADDRESS_OPS or (not arg[:1].isdigit() and arg[:1] not in "+-"):
            return "@" + arg
        return arg
    return str(arg)


def _format_span(span: Span | None) -> str:
    return f"\t|{span.line},{span.col},{span.file}" if span else ""


def write_basm(asm: Assembly, with_debug: bool = True) -> str:
    """Render an Assembly in the layout bzzparse writes."""
    lines = [f"!{len(asm.strings)}"]
    for s in asm.strings:
        lines.append(('"' + _escape(s)) if ("\n" in s or "\r" in s) else "'" + s)
    lines.append("")
    for item in asm.items:
        span = _format_span(item.span) if with_debug else ""
        if isinstance(item, Label):
            if item.starts_chunk:
                lines.append("")
            lines.append(f"@{item.name}{span}")
        else:
            text = NAME_OF[item.op]
            if has_arg(item.op):
                text += " " + _format_arg(item)
            lines.append(f"\t{text}{span}")
    return "\n".join(lines) + "\n"
