"""Source text -> AST, with Lark's LALR parser; Lark's errors become CompileErrors."""
from __future__ import annotations

from functools import lru_cache
from importlib import resources

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken, VisitError

from buzzpy.errors import CompileError, Span
from buzzpy.compiler import ast

# How the reference names tokens in "expected X, found Y" messages.
TOKEN_WORDS = {
    "NAME": "identifier", "NUMBER": "numeric constant", "SIGNED_NUMBER": "numeric constant",
    "STRING": "string", "NIL": "nil", "IF": "if", "ELSE": "else", "FUNCTION": "function",
    "RETURN": "return", "BARE_RETURN": "return", "FOR": "for", "WHILE": "while", "VAR": "var",
    "INCLUDE": "include", "LOGIC": "logic and/or", "NOT": "logic not", "ADDOP": "+ or -",
    "MULOP": "* or /", "MOD": "%", "POW": "^", "SHIFTOP": "bit shift", "BITOP": "bitwise and/or",
    "BNOT": "bitwise not", "LBRACE": "{", "RBRACE": "}", "LPAR": "(", "RPAR": ")", "LSQB": "[",
    "RSQB": "]", "COMMA": ",", "EQUAL": "=", "DOT": ".", "CMP": "== != < <= > >=", "$END": "end of file",
}


@lru_cache(maxsize=1)
def parser() -> Lark:
    grammar = resources.files("buzzpy.compiler").joinpath("buzz.lark").read_text()
    return Lark(grammar, parser="lalr", lexer="contextual", cache=True, maybe_placeholders=True)


def _span(file: str, tok: Token) -> Span:
    return Span(file, tok.line or 0, tok.column or 0)


def unescape(raw: str) -> str:
    """A string literal's value: ``\\n``, ``\\t`` and ``\\\\``; any other ``\\c`` is ``c``."""
    body, out, i = raw[1:-1], [], 0
    while i < len(body):
        c = body[i]
        if c == "\\" and i + 1 < len(body):
            nxt = body[i + 1]
            out.append({"n": "\n", "t": "\t"}.get(nxt, nxt))
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


class _Builder(Transformer):
    """Lark tree -> ast nodes."""

    def __init__(self, file: str):
        super().__init__()
        self.file = file

    def sp(self, tok: Token) -> Span:
        return _span(self.file, tok)

    # statements
    def start(self, items):
        return ast.Script(self.file, list(items))

    def include_stat(self, items):
        return ast.Include(unescape(items[1]), self.sp(items[0]))

    def var_stat(self, items):
        return ast.Var(str(items[1]), items[2], self.sp(items[1]))

    def idlist(self, items):
        return [str(t) for t in items]

    def function_def(self, items):
        kw, name, params, _docstring, body = items
        return ast.FunctionDef(str(name), params or [], body, self.sp(kw), self.sp(name))

    def if_stat(self, items):
        kw, cond, then = items[0], items[1], items[2]
        orelse = items[4] if len(items) > 4 and items[4] is not None else None
        return ast.If(cond, self._body(then), self._body(orelse) if orelse is not None else None, self.sp(kw))

    def for_stat(self, items):
        kw, init, cond, update, body = items
        return ast.For(init, cond, update, self._body(body), self.sp(kw))

    def while_stat(self, items):
        kw, cond, body = items
        return ast.While(cond, self._body(body), self.sp(kw))

    def block(self, items):
        return ast.Block(list(items[1:]), self.sp(items[0]))

    def _body(self, node):
        if isinstance(node, ast.Block):
            return node
        return ast.Block([node], node.span, braced=False)

    def return_value(self, items):
        return ast.Return(items[1], self.sp(items[0]))

    def return_nothing(self, items):
        return ast.Return(None, self.sp(items[0]))

    def assign(self, items):
        return ast.Assign(items[0], items[1], items[0].span)

    def call_stat(self, items):
        return ast.CallStat(items[0], items[0].span)

    # expressions
    def not_op(self, items):
        return ast.Unary("not", items[1], self.sp(items[0]))

    def logic_op(self, items):
        return ast.Binary(str(items[1]), items[0], items[2], self.sp(items[1]))

    compare = binop = logic_op

    def bnot(self, items):
        return ast.Unary("!", items[1], self.sp(items[0]))

    def unary(self, items):
        return ast.Unary(str(items[0]), items[1], self.sp(items[0]))

    def nil(self, items):
        return ast.Nil(self.sp(items[0]))

    def number(self, items):
        text = "".join(str(items[0]).split())  # a folded sign keeps its '+' or '-', as in the reference
        return ast.Number(text, self.sp(items[0]))

    def string(self, items):
        return ast.String(unescape(str(items[0])), self.sp(items[0]))

    def paren(self, items):
        return ast.Paren(items[1], self.sp(items[0]))

    def lambda_(self, items):
        kw, params, body = items
        return ast.Lambda(params or [], body, self.sp(kw))

    def table(self, items):
        entries = [e for e in items[1:] if e is not None]
        return ast.Table(entries, self.sp(items[0]))

    def entry(self, items):
        key_tok, value = items
        key = ast.Number(str(key_tok), self.sp(key_tok)) if key_tok.type == "NUMBER" else str(key_tok)
        return ast.TableEntry(key, value, self.sp(key_tok))

    def idref(self, items):
        return ast.IdRef(str(items[0]), list(items[1:]), self.sp(items[0]))

    def field(self, items):
        return ast.Field(str(items[0]), self.sp(items[0]))

    def index(self, items):
        key = items[0]
        return ast.Index(key, key.span)

    def call(self, items):
        lpar, args = items
        return ast.Call(args or [], self.sp(lpar))

    def args(self, items):
        return list(items)


def _describe(token_type: str) -> str:
    return TOKEN_WORDS.get(token_type, token_type.lower())


def _expected_words(expected) -> list[str]:
    words = []
    for name in sorted(expected):
        word = _describe(name)
        if word not in words:
            words.append(word)
    return words


def _error_from_lark(err: UnexpectedInput, file: str, text: str) -> CompileError:
    lines = text.splitlines()

    def line_text(n: int) -> str | None:
        return lines[n - 1] if 0 < n <= len(lines) else None

    if isinstance(err, UnexpectedCharacters):
        ch = text[err.pos_in_stream] if err.pos_in_stream < len(text) else ""
        if ch in "\"'":
            msg = "Syntax error: string closing quote not found"
        else:
            msg = f"Syntax error: unknown character '{ch}' (octal: {ord(ch):o}; hex: {ord(ch):x})"
        return CompileError(msg, Span(file, err.line, err.column), line_text(err.line))
    if isinstance(err, UnexpectedEOF) or (isinstance(err, UnexpectedToken) and err.token.type == "$END"):
        expected = _expected_words(getattr(err, "expected", []) or [])
        last = len(lines) or 1
        col = len(lines[-1]) + 1 if lines else 1
        msg = "Syntax error: unexpected end of file"
        return CompileError(msg, Span(file, last, col), line_text(last), expected)
    assert isinstance(err, UnexpectedToken)
    tok = err.token
    accepted = set(err.expected)
    if getattr(err, "interactive_parser", None) is not None:
        try:  # exact set: Lark's state table over-approximates after default reductions
            accepted = set(err.interactive_parser.accepts()) or accepted
        except Exception:  # noqa: BLE001 - best effort for a nicer message only
            pass
    err.expected = accepted
    expected = _expected_words(accepted)
    found = _describe(tok.type)
    if tok.type in ("NAME", "NUMBER", "STRING", "SIGNED_NUMBER"):
        found += f" '{tok}'"
    if "VAR" in err.expected or "IF" in err.expected:
        lead = "a statement (var, function, if, for, while, return, an assignment or a call)"
    elif len(expected) <= 3:
        lead = " or ".join(expected)
    else:
        closers = [w for w in expected if w in (")", "]", "}")]
        lead = " or ".join(closers) if len(closers) == 1 else None
    msg = f"Syntax error: expected {lead}, found {found}" if lead else f"Syntax error: unexpected {found}"
    return CompileError(msg, Span(file, tok.line, tok.column), line_text(tok.line), expected if not lead else [])


def parse(text: str, file: str) -> ast.Script:
    """Parse one file's text. Raises CompileError with file, line, column."""
    try:
        tree = parser().parse(text)
    except UnexpectedInput as err:
        raise _error_from_lark(err, file, text) from None
    try:
        return _Builder(file).transform(tree)
    except VisitError as err:  # a bug in the builder, not in the user's script
        raise err.orig_exc from None
