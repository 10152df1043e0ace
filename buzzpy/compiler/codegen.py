"""AST -> Assembly, laid out exactly as the reference's bzzparse does (REFERENCE §5).

What must match for byte-identical bytecode: the string-id order (first
appearance in source order), the label numbering (one global counter; a chunk
takes one label, ``if`` and ``while`` two, ``for`` four, taken on entry), the
chunk order (creation order), the local slot numbering and the emission
patterns of §5.5. Three fixes of DECISIONS §2 deliberately change code: lambda
parameters shadow outer locals, locals and lambdas inside top-level blocks get
proper slots, and the bare-``return`` rule (handled by the grammar).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from buzzpy.errors import CompileError, Span
from buzzpy.bytecode.assembly import Assembly, Instr, Label
from buzzpy.compiler import ast
from buzzpy.numeric import strtof

BINARY_OPS = {
    "+": "add", "-": "sub", "*": "mul", "/": "div", "%": "mod", "^": "pow",
    "&": "band", "|": "bor", "<<": "lshift", ">>": "rshift",
    "==": "eq", "!=": "neq", "<": "lt", "<=": "lte", ">": "gt", ">=": "gte",
    "and": "land", "or": "lor",
}


@dataclass
class Scope:
    """Local symbols of a function, lambda or block: name -> slot.

    ``size`` is the next free slot. ``own`` are the names this scope declared
    (a clone inherits its parent's names but may shadow them).
    """

    slots: dict[str, int]
    size: int
    own: set[str] = field(default_factory=set)
    names: list = field(default_factory=list)   # the function's slot names (shared by its block scopes)

    def clone(self) -> "Scope":
        return Scope(dict(self.slots), self.size, names=self.names)

    def declare(self, name: str) -> int:
        slot = self.size
        self.slots[name] = slot
        self.own.add(name)
        self.size += 1
        while len(self.names) <= slot:
            self.names.append("")
        self.names[slot] = name if not self.names[slot] else f"{self.names[slot]}/{name}"
        return slot


@dataclass
class Chunk:
    label: int
    items: list = field(default_factory=list)


MAX_STRINGS = 0xFFFF    # the .bo header counts strings in 16 bits


class CodeGen:
    def __init__(self, source_lines: dict[str, list[str]] | None = None):
        self.strings: list[str] = []
        self.string_ids: dict[str, int] = {}
        self.globals: set[str] = set()
        self.label_count = 0
        self.chunks: list[Chunk] = []
        self.prelude: list[tuple[str, int, Span]] = []  # (name, label, span) of named functions
        self.scopes: list[Scope] = []  # empty = top level (the reference's global table only)
        self.chunk: Chunk | None = None
        self.source_lines = source_lines or {}
        self.local_names: dict[str, list[str]] = {}   # function label -> its slot names
        self.last_span: Span | None = None    # of the last instruction: where a limit is hit

    # ------------------------------------------------------------- helpers
    def error(self, message: str, span: Span) -> CompileError:
        lines = self.source_lines.get(span.file, [])
        line = lines[span.line - 1] if 0 < span.line <= len(lines) else None
        return CompileError(message, span, line)

    def string_id(self, s: str) -> int:
        sid = self.string_ids.get(s)
        if sid is None:
            if len(self.strings) >= MAX_STRINGS:
                raise self.error(f"too many strings: the bytecode holds at most {MAX_STRINGS:,} distinct "
                                 "strings and names", self.last_span or Span("<script>", 1, 1))
            sid = self.string_ids[s] = len(self.strings)
            self.strings.append(s)
        return sid

    def new_label(self) -> int:
        n = self.label_count
        self.label_count += 1
        return n

    def emit(self, mnemonic: str, arg=None, span: Span | None = None) -> None:
        from buzzpy.bytecode.opcodes import NUMBER_OF
        if span is not None:
            self.last_span = span
        self.chunk.items.append(Instr(NUMBER_OF[mnemonic], arg, span))

    def place(self, label: int | str, span: Span | None = None) -> None:
        name = label if isinstance(label, str) else f"__label_{label}"
        self.chunk.items.append(Label(name, span))

    @staticmethod
    def label_name(label: int) -> str:
        return f"__label_{label}"

    # ------------------------------------------------------------- symbols
    def lookup(self, name: str) -> int | None:
        """The local slot of a name, or None for a global (creating its string)."""
        if self.scopes:
            slot = self.scopes[-1].slots.get(name)
            if slot is not None:
                return slot
        if name not in self.globals:
            self.globals.add(name)
            self.string_id(name)
        return None

    # ------------------------------------------------------------- program
    def generate(self, script: ast.Script) -> Assembly:
        top = Chunk(self.new_label())
        self.chunks.append(top)
        self.chunk = top
        self.place(top.label)
        self.statements(script.body)
        self.place("__exitpoint")
        self.emit("done")
        return self.layout()

    def layout(self) -> Assembly:
        asm = Assembly(strings=list(self.strings), local_names=self.local_names)
        for name, label, span in self.prelude:
            asm.emit("pushs", self.string_ids[name])
            asm.emit("pushcn", self.label_name(label))
            asm.emit("gstore")
        asm.emit("nop")
        for chunk in sorted(self.chunks, key=lambda c: c.label):
            first = True
            for item in chunk.items:
                if isinstance(item, Label) and (first or item.name == "__exitpoint"):
                    item.starts_chunk = True
                first = False
                asm.items.append(item)
        return asm

    # ----------------------------------------------------------- statements
    def statements(self, body: list[ast.Stmt]) -> None:
        for stmt in body:
            self.statement(stmt)

    def statement(self, s: ast.Stmt) -> None:
        method = getattr(self, "stmt_" + type(s).__name__)
        method(s)

    def stmt_Include(self, s: ast.Include) -> None:
        self.statements(s.body)

    def stmt_Var(self, s: ast.Var) -> None:
        if not self.scopes:  # a top-level var is a global
            self.lookup(s.name)
            self.emit("pushs", self.string_id(s.name), s.span)
            if s.value is None:
                self.emit("pushnil", None, s.span)
            else:
                self.expr(s.value)
            self.emit("gstore", None, s.span)
            return
        scope = self.scopes[-1]
        if s.name in scope.own:
            raise self.error(f"Duplicated symbol '{s.name}'", s.span)
        slot = scope.declare(s.name)
        self.emit("pushnil", None, s.span)
        self.emit("lstore", slot, s.span)
        if s.value is not None:
            self.expr(s.value)
            self.emit("lstore", slot, s.span)

    def stmt_FunctionDef(self, s: ast.FunctionDef) -> None:
        if self.scopes:
            raise self.error(
                f"Syntax error: the definition of function {s.name}() is nested within another scope. "
                f"To define local functions, use the lambda syntax {s.name} = function() {{ ... }}.", s.span)
        label = self.new_label()
        self.lookup(s.name)
        self.prelude.append((s.name, label, s.name_span))
        scope = Scope({"self": 0}, 1)
        self.function_body(label, scope, s.params, s.body, s.span)

    def function_body(self, label: int, scope: Scope, params: list[str], body: ast.Block, span: Span) -> None:
        """Generate a function or lambda chunk: params, body, lremove of body locals, ret0."""
        for p in params:
            if p in scope.own:
                raise self.error(f"Duplicated symbol '{p}'", span)
            scope.declare(p)
        first_body_slot = scope.size
        saved_chunk, saved_scopes = self.chunk, self.scopes
        chunk = Chunk(label)
        self.chunks.append(chunk)
        self.chunk, self.scopes = chunk, saved_scopes + [scope]
        self.place(label)
        self.statements(body.body)
        end_span = body.span
        if scope.size > first_body_slot:
            self.emit("lremove", scope.size - first_body_slot, end_span)
        self.emit("ret0", None, end_span)
        self.chunk, self.scopes = saved_chunk, saved_scopes
        self.local_names[self.label_name(label)] = scope.names

    def block(self, b: ast.Block) -> None:
        """A braced body opens a scope; its locals are removed at its end."""
        if not b.braced:
            self.statement(b.body[0])
            return
        if self.scopes:
            scope = self.scopes[-1].clone()
        else:
            # Top level: slot 0 is the (nil) self slot of the top-level frame, so
            # block locals and lambdas get proper slots (the reference crashes here).
            scope = Scope({}, 1)
        start = scope.size
        self.scopes = self.scopes + [scope]
        self.statements(b.body)
        self.scopes = self.scopes[:-1]
        if scope.size > start:
            self.emit("lremove", scope.size - start, b.span)

    def stmt_If(self, s: ast.If) -> None:
        l_else, l_end = self.new_label(), self.new_label()
        self.expr(s.cond)
        self.emit("jumpz", self.label_name(l_else), s.span)
        self.block(s.then)
        if s.orelse is not None:
            self.emit("jump", self.label_name(l_end), s.span)
            self.place(l_else)
            self.block(s.orelse)
            self.place(l_end)
        else:
            self.place(l_else)

    def stmt_While(self, s: ast.While) -> None:
        l_start, l_end = self.new_label(), self.new_label()
        self.place(l_start)
        self.expr(s.cond)
        self.emit("jumpz", self.label_name(l_end), s.span)
        self.block(s.body)
        self.emit("jump", self.label_name(l_start), s.span)
        self.place(l_end)

    def stmt_For(self, s: ast.For) -> None:
        l_cond, l_update, l_body, l_end = (self.new_label() for _ in range(4))
        self.statement(s.init)
        self.place(l_cond)
        self.expr(s.cond)
        self.emit("jumpnz", self.label_name(l_body), s.span)
        self.emit("jump", self.label_name(l_end), s.span)
        self.place(l_update)
        self.statement(s.update)
        self.emit("jump", self.label_name(l_cond), s.span)
        self.place(l_body)
        self.block(s.body)
        self.emit("jump", self.label_name(l_update), s.span)
        self.place(l_end)

    def stmt_Return(self, s: ast.Return) -> None:
        if s.value is None:
            self.emit("ret0", None, s.span)
        else:
            self.expr(s.value)
            self.emit("ret1", None, s.span)

    def stmt_Assign(self, s: ast.Assign) -> None:
        target = s.target
        if target.ends_in_call:
            raise self.error("Syntax error: can't have a function call as lvalue", target.suffixes[-1].span)
        if not target.suffixes:
            slot = self.lookup(target.name)
            if slot is None:
                self.emit("pushs", self.string_id(target.name), target.span)
                self.expr(s.value)
                self.emit("gstore", None, target.span)
            else:
                self.expr(s.value)
                self.emit("lstore", slot, target.span)
            return
        self.idref(target, upto=len(target.suffixes) - 1)
        last = target.suffixes[-1]
        if isinstance(last, ast.Field):
            self.emit("pushs", self.string_id(last.name), last.span)
        else:
            self.expr(last.key)
        self.expr(s.value)
        self.emit("tput", None, last.span)

    def stmt_CallStat(self, s: ast.CallStat) -> None:
        if not s.call.ends_in_call:
            raise self.error("Syntax error: expected function call or assignment", s.call.span)
        self.idref(s.call)
        self.emit("pop", None, s.call.suffixes[-1].span)

    # ---------------------------------------------------------- expressions
    def expr(self, e: ast.Expr) -> None:
        getattr(self, "expr_" + type(e).__name__)(e)

    def expr_Nil(self, e: ast.Nil) -> None:
        self.emit("pushnil", None, e.span)

    def expr_Number(self, e: ast.Number) -> None:
        if e.is_float and math.isinf(strtof(e.text.lstrip("-"))[0]):
            raise self.error(f"Syntax error: the float {e.text} is too large for a float32 "
                             "(at most about 3.4e38)", e.span)
        self.emit("pushf" if e.is_float else "pushi", e.text, e.span)

    def expr_String(self, e: ast.String) -> None:
        if "\0" in e.value:
            raise self.error("Syntax error: a string cannot contain a NUL byte (the bytecode ends strings "
                             "with one)", e.span)
        self.emit("pushs", self.string_id(e.value), e.span)

    def expr_Paren(self, e: ast.Paren) -> None:
        self.expr(e.inner)

    def expr_Unary(self, e: ast.Unary) -> None:
        self.expr(e.operand)
        if e.op == "-":
            self.emit("unm", None, e.span)
        elif e.op == "!":
            self.emit("bnot", None, e.span)
        elif e.op == "not":
            self.emit("lnot", None, e.span)

    def expr_Binary(self, e: ast.Binary) -> None:
        self.expr(e.left)
        self.expr(e.right)
        self.emit(BINARY_OPS[e.op], None, e.span)

    def expr_Table(self, e: ast.Table) -> None:
        self.emit("pusht", None, e.span)
        for entry in e.entries:
            self.emit("dup", None, entry.span)
            if isinstance(entry.key, ast.Number):
                self.expr_Number(entry.key)
            else:
                self.emit("pushs", self.string_id(entry.key), entry.span)
            self.expr(entry.value)
            self.emit("tput", None, entry.span)

    def expr_Lambda(self, e: ast.Lambda) -> None:
        label = self.new_label()
        if self.scopes:
            scope = self.scopes[-1].clone()
            scope.slots["self"] = 0
            scope.names = list(scope.names)      # the lambda's own (its captured slots come first)
        else:
            scope = Scope({"self": 0}, 1)
        scope.own = set()
        self.emit("pushl", self.label_name(label), e.span)
        self.function_body(label, scope, e.params, e.body, e.span)

    def expr_IdRef(self, e: ast.IdRef) -> None:
        self.idref(e)

    def idref(self, e: ast.IdRef, upto: int | None = None) -> None:
        """Load a name and apply its suffixes (the first ``upto`` of them).

        Calls need a placeholder below the callee for the discarded self slot:
        ``pushnil`` before a plain name, ``dup`` of the table for a method, and
        for a call on a call's result a ``pushnil`` at the very start of the
        whole reference, as the reference does.
        """
        suffixes = e.suffixes if upto is None else e.suffixes[:upto]
        for i in range(1, len(suffixes)):
            if isinstance(suffixes[i], ast.Call) and isinstance(suffixes[i - 1], ast.Call):
                self.emit("pushnil", None, suffixes[i].span)
        slot = self.lookup(e.name)
        if suffixes and isinstance(suffixes[0], ast.Call):
            self.emit("pushnil", None, e.span)
        if slot is None:
            self.emit("pushs", self.string_id(e.name), e.span)
            self.emit("gload", None, e.span)
        else:
            self.emit("lload", slot, e.span)
        for i, suffix in enumerate(suffixes):
            before_call = i + 1 < len(suffixes) and isinstance(suffixes[i + 1], ast.Call)
            if isinstance(suffix, ast.Call):
                for arg in suffix.args:
                    self.expr(arg)
                self.emit("pushi", len(suffix.args), suffix.span)
                self.emit("callc", None, suffix.span)
                continue
            if before_call:
                self.emit("dup", None, suffix.span)
            if isinstance(suffix, ast.Field):
                self.emit("pushs", self.string_id(suffix.name), suffix.span)
            else:
                self.expr(suffix.key)
            self.emit("tget", None, suffix.span)
