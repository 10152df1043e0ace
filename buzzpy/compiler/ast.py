"""AST nodes of Buzz. Every node has the span of the token that begins it."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Union

from buzzpy.errors import Span


# ----------------------------------------------------------------- expressions
@dataclass(slots=True)
class Nil:
    span: Span


@dataclass(slots=True)
class Number:
    text: str  # as written (sign folded in); the assembler's strtoul/strtof read it
    span: Span

    @property
    def is_float(self) -> bool:
        return "." in self.text


@dataclass(slots=True)
class String:
    value: str
    span: Span


@dataclass(slots=True)
class Lambda:
    params: list[str]
    body: "Block"
    span: Span


@dataclass(slots=True)
class Paren:
    inner: "Expr"
    span: Span


@dataclass(slots=True)
class Unary:
    op: str  # "-" or "+" (arithmetic), "!" (bitwise not), "not"
    operand: "Expr"
    span: Span


@dataclass(slots=True)
class Binary:
    op: str
    left: "Expr"
    right: "Expr"
    span: Span  # the operator


@dataclass(slots=True)
class TableEntry:
    key: str | Number  # .name or .number
    value: "Expr"
    span: Span


@dataclass(slots=True)
class Table:
    entries: list[TableEntry]
    span: Span


@dataclass(slots=True)
class Field:
    name: str
    span: Span


@dataclass(slots=True)
class Index:
    key: "Expr"
    span: Span


@dataclass(slots=True)
class Call:
    args: list["Expr"]
    span: Span


Suffix = Union[Field, Index, Call]


@dataclass(slots=True)
class IdRef:
    name: str
    suffixes: list[Suffix]
    span: Span

    @property
    def ends_in_call(self) -> bool:
        return bool(self.suffixes) and isinstance(self.suffixes[-1], Call)


Expr = Union[Nil, Number, String, Lambda, Paren, Unary, Binary, Table, IdRef]


# ------------------------------------------------------------------ statements
@dataclass(slots=True)
class Block:
    body: list["Stmt"]
    span: Span
    braced: bool = True  # False for a single statement used as a body (no new scope)


@dataclass(slots=True)
class Var:
    name: str
    value: Expr | None
    span: Span


@dataclass(slots=True)
class FunctionDef:
    name: str
    params: list[str]
    body: Block
    span: Span
    name_span: Span


@dataclass(slots=True)
class If:
    cond: Expr
    then: Block
    orelse: Block | None
    span: Span


@dataclass(slots=True)
class While:
    cond: Expr
    body: Block
    span: Span


@dataclass(slots=True)
class For:
    init: "Stmt"
    cond: Expr
    update: "Stmt"
    body: Block
    span: Span


@dataclass(slots=True)
class Return:
    value: Expr | None
    span: Span


@dataclass(slots=True)
class Assign:
    target: IdRef
    value: Expr
    span: Span  # the '=' sign


@dataclass(slots=True)
class CallStat:
    call: IdRef
    span: Span


@dataclass(slots=True)
class Include:
    path: str
    span: Span
    body: list["Stmt"] = field(default_factory=list)  # filled by the include resolver


Stmt = Union[Var, FunctionDef, If, While, For, Return, Assign, CallStat, Include]


@dataclass(slots=True)
class Script:
    file: str
    body: list[Stmt]
