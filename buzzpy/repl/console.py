"""The REPL's core: Buzz entries and ``:commands`` in, lines of text out.

An entry is compiled on its own and added to the VM it is typed into (``VM.extend``), so
globals, functions and closures persist from one entry to the next. An expression's value
is printed as ``log`` prints it; a call's value only when it is not nil (``log("hi")``
prints ``hi`` only). A compile or runtime error is shown with its position and a caret, and
the session goes on. The same console serves a single VM and a running swarm: the swarm
commands (``:step``, ``:robot``, ``:break``, ...) come from ``buzzpy.repl.swarm``.
"""
from __future__ import annotations

from typing import Callable

from buzzpy.compiler import ast
from buzzpy.compiler.driver import compile_source, scan_brackets
from buzzpy.compiler.parse import parse
from buzzpy.errors import BuzzRuntimeError, CompileError, Span
from buzzpy.vm.values import Closure, NativeClosure, Table, describe, to_text

RESULT = "__repl__"
HELP = """\
Buzz statements and expressions are run as they are typed; an open brace or parenthesis
continues the entry on the next line.
  :help                 this text
  :load FILE            compile a .bzz file and run its top-level code here
  :dis NAME             disassemble the function NAME
  :globals              the script's globals (not the built-ins)
  :stig [ID]            virtual stigmergy contents (every one, or stigmergy ID)
  :neighbors            the neighbours heard at the last step
  :swarms               the swarms this robot is in, and its neighbours'
  :reset                start again with a fresh VM
  :quit                 leave (also Ctrl-D)"""


def needs_more(text: str) -> bool:
    """Whether an entry is unfinished: an open brace, bracket or parenthesis, or string."""
    depth, quote = scan_brackets(text)
    return depth > 0 or quote is not None


class Console:
    """Evaluates entries in ``target.vm()`` and runs commands; returns text lines."""

    def __init__(self, target, extra_commands: dict[str, Callable[[str], list[str]]] | None = None,
                 extra_help: str = ""):
        self.target = target
        self.count = 0
        self.texts: dict[str, list[str]] = {}     # entry name -> its lines, for carets
        self.commands: dict[str, Callable[[str], list[str]]] = {
            "help": lambda arg: [HELP + extra_help], "load": self.load, "dis": self.disassemble,
            "globals": self.list_globals, "stig": self.stigmergy, "neighbors": self.neighbours,
            "neighbours": self.neighbours, "swarms": self.swarms, "reset": self.reset,
            **(extra_commands or {})}
        self.finished = False

    # ------------------------------------------------------------ entries
    def handle(self, text: str) -> list[str]:
        """One complete entry (or command); the lines to show."""
        stripped = text.strip()
        if not stripped:
            return []
        if stripped.startswith(":"):
            name, _, arg = stripped[1:].partition(" ")
            if name in ("quit", "q", "exit"):
                self.finished = True
                return []
            command = self.commands.get(name)
            if command is None:
                return [f"unknown command ':{name}' (:help lists them)"]
            try:
                return command(arg.strip())
            except (ValueError, KeyError, OSError) as err:
                return [f":{name}: {err}"]
        return self.evaluate(text)

    def evaluate(self, text: str) -> list[str]:
        self.count += 1
        name = f"<repl {self.count}>"
        self.texts[name] = text.splitlines()
        frame = self.target.paused_frame()
        if frame is not None:
            shown = self._evaluate_in_frame(text, name, *frame)
            if shown is not None:
                return shown
        try:
            program, show = self._compile(text, name)
        except CompileError as err:
            return err.render().splitlines()
        vm = self.target.vm()
        if vm is None:
            return ["this robot has no VM (it is not running)"]
        vm.globals.pop(RESULT, None)
        try:
            vm.extend(program)
            vm.maintain()
        except BuzzRuntimeError as err:
            return self.runtime_error(err)
        finally:
            self.target.after_entry()
        value = vm.globals.pop(RESULT, None)
        if show == "value" or (show == "call" and value is not None):
            return (to_text(value)).splitlines() or [""]
        return []

    def _evaluate_in_frame(self, text: str, name: str, names: list[str], values: list) -> list[str] | None:
        """An expression at a breakpoint, with the stopped frame's locals by name (read-only
        copies); None when the entry is not an expression (it then runs as usual)."""
        params = [n if n.isidentifier() and n != "self" else f"_{k}" for k, n in enumerate(names)][1:]
        try:
            program = compile_source(f"function {RESULT}({', '.join(params)}) {{ return (\n{text}\n) }}\n", name)
        except CompileError:
            return None
        program.debug = {off: _up(s, name) for off, s in program.debug.items()}
        vm = self.target.vm()
        try:
            vm.extend(program)
            value = vm.call(RESULT, *values[1:len(params) + 1])
        except BuzzRuntimeError as err:
            return self.runtime_error(err)
        finally:
            vm.globals.pop(RESULT, None)
            self.target.after_entry()
        return to_text(value).splitlines() or [""]

    def _compile(self, text: str, name: str):
        """(program, what to show): statements as they are; an expression (or a lone call) as
        ``__repl__ = (...)``, its lines numbered as typed."""
        statement_error = None
        try:
            script = parse(text, name)
        except CompileError as err:
            script, statement_error = None, err
        lone = script is not None and len(script.body) == 1 and isinstance(script.body[0], ast.CallStat)
        if script is not None and not lone:
            return compile_source(text, name), "nothing"
        try:
            program = compile_source(f"{RESULT} = (\n{text}\n)\n", name)
        except CompileError as err:
            if statement_error is None:
                return compile_source(text, name), "nothing"
            expression_error = _shifted(err, name, text.splitlines() or [""])
            raise _further(statement_error, expression_error) from None
        program.debug = {off: _up(s, name) for off, s in program.debug.items()}
        is_call = lone and script.body[0].call.ends_in_call
        return program, "call" if is_call else "value"

    def runtime_error(self, err: BuzzRuntimeError) -> list[str]:
        lines = [f"  {line}" for line in err.called_from()]
        span = err.span
        lines.append(f"{span}: {err.message}" if span else err.message)
        source = self._source_line(span)
        if source is not None:
            lines += ["  " + source.expandtabs(1), "  " + " " * max(span.col - 1, 0) + "^"]
        return lines

    def _source_line(self, span: Span | None) -> str | None:
        if span is None:
            return None
        lines = self.texts.get(span.file)
        if lines is None:
            try:
                with open(span.file, encoding="latin-1") as f:
                    lines = self.texts[span.file] = f.read().splitlines()
            except OSError:
                return None
        return lines[span.line - 1] if 0 < span.line <= len(lines) else None

    # ------------------------------------------------------------ commands
    def load(self, path: str) -> list[str]:
        if not path:
            return [":load FILE"]
        from buzzpy.compiler.driver import compile_file
        try:
            program = compile_file(path)
        except CompileError as err:
            return err.render().splitlines()
        try:
            self.target.vm().extend(program)
        except BuzzRuntimeError as err:
            return self.runtime_error(err)
        return [f"loaded {path}"]

    def disassemble(self, name: str) -> list[str]:
        from buzzpy.bytecode.opcodes import Op
        vm = self.target.vm()
        fn = vm.globals.get(name)
        if isinstance(fn, NativeClosure):
            return [f"{name} is a built-in (native function {fn.fid})"]
        if not isinstance(fn, Closure):
            return [f"{name} is not a function"]
        from buzzpy.vm.translate import _blocks
        dec = vm.decoded
        entry = dec.index_of[fn.addr]
        reach = [i for start, end in _blocks(dec.raw, entry) for i in range(start, end)]
        lines = []
        for i in range(entry, max(reach) + 1):
            op, arg = dec.raw[i]
            mnemonic = Op(op).name.lower() if op < 100 else "pushs"
            if op in (Op.JUMP, Op.JUMPZ, Op.JUMPNZ):
                arg = dec.offsets[arg] if arg < len(dec.offsets) else arg
            span = vm.location(dec.offsets[i])
            text = f"{dec.offsets[i]:6d}  {mnemonic:8} {'' if arg is None else repr(arg) if isinstance(arg, str) else arg}"
            lines.append(f"{text:40} {span}" if span else text)
        return lines

    def list_globals(self, arg: str) -> list[str]:
        vm = self.target.vm()
        builtin = self.target.builtin_names()
        names = sorted(n for n in vm.globals if n not in builtin and n != RESULT)
        return [f"{n} = {describe(vm.globals[n])}" for n in names] or ["(no globals)"]

    def stigmergy(self, arg: str) -> list[str]:
        from buzzpy.swarm.state import swarm_state
        state = swarm_state(self.target.vm())
        wanted = int(arg) if arg else None
        lines = []
        for sid, stig in sorted(state.stigmergies.items()):
            if wanted is not None and sid != wanted:
                continue
            lines.append(f"stigmergy {sid}: {len(stig.entries)} entries")
            for key, entry in stig.entries.items():
                lines.append(f"  {describe(key)} = {describe(entry.data)}  (timestamp {entry.timestamp}, robot {entry.robot})")
        return lines or ["(no stigmergy)" if wanted is None else f"(no stigmergy {wanted})"]

    def neighbours(self, arg: str) -> list[str]:
        vm = self.target.vm()
        nb = vm.globals.get("neighbors")
        poses = nb.d.get("poses") if isinstance(nb, Table) else None
        if not isinstance(poses, Table) or not poses.d:
            return ["(no neighbours)"]
        lines = []
        for rid, entry in sorted(poses.d.items()):
            if isinstance(entry, Table):
                d = entry.d
                lines.append(f"robot {rid}: distance {to_text(d.get('distance'))} cm, "
                             f"azimuth {to_text(d.get('azimuth'))} rad")
        return lines

    def swarms(self, arg: str) -> list[str]:
        from buzzpy.swarm.state import swarm_state
        state = swarm_state(self.target.vm())
        lines = [f"member of: {', '.join(str(s) for s, m in sorted(state.swarms.items()) if m) or 'none'}"]
        for rid, membership in sorted(state.members.items()):
            lines.append(f"robot {rid}: swarms {', '.join(str(s) for s in sorted(membership.swarm_ids)) or 'none'}")
        return lines

    def reset(self, arg: str) -> list[str]:
        self.target.reset()
        return ["fresh VM"]


def _up(span: Span | None, name: str) -> Span | None:
    """A span of the ``__repl__ = (`` wrapper, numbered as the entry was typed."""
    return Span(span.file, span.line - 1, span.col) if span is not None and span.file == name else span


def _shifted(err: CompileError, name: str, lines: list[str]) -> CompileError:
    """The wrapper's error, in the entry's own lines (its closing parenthesis is past the end)."""
    span = _up(err.span, name)
    if span is None or span.line < 1:
        return CompileError(err.message, None, None, err.expected)
    if span.line > len(lines):
        end = Span(name, len(lines), len(lines[-1]) + 1)
        return CompileError("Syntax error: the entry ends too soon", end, lines[-1], err.expected)
    return CompileError(err.message, span, lines[span.line - 1], err.expected)


def _further(a: CompileError, b: CompileError) -> CompileError:
    """Of two readings of an entry, the error found further into it (the better guess)."""
    key = lambda e: (e.span.line, e.span.col) if e.span else (0, 0)  # noqa: E731
    return b if key(b) > key(a) else a


