"""The second execution tier: a Buzz function translated into one Python function.

The dispatch loop (``interp``) pays for every instruction: fetching it, finding
its branch, pushing and popping a list. A Buzz function's stack depth at each
instruction is fixed by its code, so every stack slot can be a Python local
(``s0``, ``s1``, ...), and a function becomes straight Python code that CPython
runs without any dispatch at all. Constants are not even stored: ``pushs "x"``
followed by ``gload`` becomes ``G.get('x')``.

Translation happens the first time a function is called and is shared by every
VM running the same program (``Decoded.translated``). A function that does
something the translation does not model (a ``done``, a stack depth that depends
on the path, a call whose argument count is computed, a jump out of the code)
is left to the interpreter, which has the last word on semantics.

What stays exactly as in the interpreter: results, error messages, the failing
instruction's offset and the traceback of call sites, and ``vm.instructions``
after a successful call (each block adds its length as it starts). Where the two
tiers differ: the instruction budget is checked on backward jumps only and per
function call rather than per host call (so an endless loop is still stopped,
at the jump that closes it), and an error's instruction count includes the
whole block. Control flow: blocks are emitted in instruction order, each
guarded by ``if nxt <= START:`` (and groups of them by one such test for the group);
falling through costs nothing, a forward jump sets ``nxt``, a backward jump sets it
and restarts the enclosing loop.
"""
from __future__ import annotations

from typing import Any, Callable

from buzzpy.errors import BuzzRuntimeError
from buzzpy.numeric import f32, i32
from buzzpy.vm import ops
from buzzpy.vm.codes import *  # noqa: F401,F403 (the instruction numbers)
from buzzpy.vm.values import Closure, NativeClosure, Table, type_name


# Python frames per Buzz call are bounded: deeper calls are interpreted (the interpreter keeps its
# frames in a list, so Buzz recursion is as deep as memory allows in both tiers).
MAX_TRANSLATED_DEPTH = 120


_PUSHES = {PUSHNIL, PUSHF, PUSHI, PUSHS, PUSHCN, PUSHCC, PUSHL, LLOAD, PUSHT, PUSHS_RUNTIME}
_BINARY = {ADD, SUB, MUL, DIV, MOD, POW, LAND, LOR, BAND, BOR, LSHIFT, RSHIFT, EQ, NEQ, GT, GTE, LT, LTE}
_OTHER_OPS = {DUP, POP, UNM, LNOT, BNOT, GLOAD, GSTORE, TPUT, TGET, CALLC, CALLS, LSTORE, LREMOVE}
_JUMPS = {JUMP, JUMPZ, JUMPNZ}
_ENDS = {JUMP, JUMPZ, JUMPNZ, RET0, RET1, DONE}
_ARITH = {ADD: ("add", "+"), SUB: ("sub", "-"), MUL: ("mul", "*"), DIV: ("div", None),
          MOD: ("mod", None), POW: ("pow", None)}
_BITWISE = {BAND: "band", BOR: "bor", LSHIFT: "lshift", RSHIFT: "rshift"}
# Comparisons inlined for same-type ints, floats and strings, written with < and > only so that
# NaN compares as the reference's does (the interpreter's expressions, one per operator).
_COMPARE = {EQ: "0 if {a} < {b} or {a} > {b} else 1", NEQ: "1 if {a} < {b} or {a} > {b} else 0",
            GT: "1 if {a} > {b} else 0", LT: "1 if {a} < {b} else 0",
            GTE: "0 if {a} < {b} else 1", LTE: "0 if {a} > {b} else 1"}


class _Kind:
    """What translation knows of a value that is not a constant (the stack's ``value`` field
    holds either the constant itself or one of these)."""

    def __init__(self, name: str):
        self.name = name

    def __repr__(self) -> str:
        return f"<{self.name}>"


_NO_VALUE = _Kind("anything")
_TABLE = _Kind("a table")          # made by pushT in this block: no type test needed
_BOOL = _Kind("the integer 0 or 1")  # a comparison's or logical operator's result


def _is_constant(value: Any) -> bool:
    """Whether a stack entry's ``value`` is the constant itself (not a ``_Kind``)."""
    return not isinstance(value, _Kind)
_FANOUT = 8  # blocks (or groups) per level of guards
# Instructions that push a value made at run time, and the Python expression that makes it.
_NEW_VALUE = {PUSHT: "Table()", PUSHCN: "Closure({arg}, [None])", PUSHL: "Closure({arg}, L[:])",
              PUSHCC: "vm.native_closure({arg})", PUSHS_RUNTIME: "vm.strings.string_of({arg})",
              LLOAD: "L[{arg}]"}


class Untranslatable(Exception):
    """This function stays with the interpreter (the message says why)."""


# ---------------------------------------------------------------- run-time helpers
def _not_table(v: Any) -> BuzzRuntimeError:
    return BuzzRuntimeError("type mismatch", f"expected table, got {type_name(v)}")


def _not_string(v: Any) -> BuzzRuntimeError:
    return BuzzRuntimeError("type mismatch", f"expected string, got {type_name(v)}")


def _not_closure(v: Any) -> BuzzRuntimeError:
    return BuzzRuntimeError("type mismatch", f"expected closure, got {type_name(v)}")


def budget_error(vm) -> BuzzRuntimeError:
    """The error that ends a host call out of budget, or one the host interrupted."""
    if vm.interrupted is not None:
        return BuzzRuntimeError("interrupted", vm.interrupted)
    return BuzzRuntimeError("instruction budget exceeded",
                            f"more than {vm.max_instructions} instructions in one call (an endless loop?)")


def _too_few_locals() -> BuzzRuntimeError:
    return BuzzRuntimeError("wrong number of local variables", "not enough local symbols in stack")


def call_buzz(vm, closure: Closure, args: list, site: int) -> Any:
    """A Buzz closure called from translated code: translated if it can be, else interpreted.
    (``run_callee`` inlined: this runs at every call between Buzz functions.)"""
    if vm.instructions > vm.budget_end:     # the caller has added its count, the call's own included
        raise budget_error(vm)
    found = vm.decoded.callees.get(closure.addr)
    if found is None:
        try:
            found = vm.decoded.callee(closure.addr)
        except KeyError:
            raise BuzzRuntimeError("pc out of range") from None
    target, fn = found          # (only translated code calls this: the VM translates)
    if vm.call_depth >= MAX_TRANSLATED_DEPTH:
        fn = None
    vm.call_depth += 1
    try:
        if fn is not None:
            return fn(vm, closure.actrec + args)
        from buzzpy.vm.interp import execute  # here: interp imports this module
        return execute(vm, target, closure.actrec + args)
    except BuzzRuntimeError as error:
        error.traceback.append(site)
        raise
    finally:
        vm.call_depth -= 1


def run_callee(vm, fn: Callable | None, target: int, lsyms: list, site: int) -> Any:
    """Run a called function (``fn``, or the interpreter from ``target`` if None) as a frame.

    An error passing through records ``site`` (the call's offset) in its traceback, as the
    interpreter does for each frame it unwinds."""
    vm.call_depth += 1
    try:
        if fn is not None:
            result = fn(vm, lsyms)
        else:
            from buzzpy.vm.interp import execute  # here: interp imports this module
            result = execute(vm, target, lsyms)
    except BuzzRuntimeError as error:
        error.traceback.append(site)
        raise
    finally:
        vm.call_depth -= 1
    return result


class LineMap:
    """What a translated function's error handler needs: for each line of its source, the
    instruction the line belongs to and how many instructions of its block follow it."""

    __slots__ = ("where", "kinds", "offsets")

    def __init__(self, where: list, kinds: list[int], offsets: list[int]):
        self.where = where
        self.kinds = kinds
        self.offsets = offsets


def _failed(vm, exc: BaseException, executed: int, lines: LineMap, line: int) -> BuzzRuntimeError:
    """The error a translated function raises for ``exc`` caught at ``line`` of its code."""
    where = lines.where
    index, excess = where[line] if line < len(where) and where[line] is not None else (None, 0)
    vm.instructions += executed - excess
    if isinstance(exc, BuzzRuntimeError):
        error = exc
    elif isinstance(exc, RecursionError):
        error = BuzzRuntimeError("stack error", "call depth exceeded")
    elif not (isinstance(exc, IndexError) and ops.raised_here(exc)):
        error = ops.python_error(exc)     # raised by a native: the host's error, not Buzz's
    elif index is not None and lines.kinds[index] == LLOAD:
        error = BuzzRuntimeError("wrong number of local variables", ops.MISSING_ARGS)
    else:
        error = BuzzRuntimeError("stack error", "empty stack")
    if error.offset is None:
        error.offset = lines.offsets[index] if index is not None else None
        error.traceback.append(error.offset)
    return error


_HELPERS = {"Table": Table, "Closure": Closure, "NativeClosure": NativeClosure, "i32": i32, "f32": f32,
            "arith": ops.arith, "unm": ops.unm, "bitwise": ops.bitwise, "expect_int": ops.expect_int,
            "check_key": ops.check_key, "not_table": _not_table, "not_string": _not_string,
            "not_closure": _not_closure, "budget_error": budget_error,
            "too_few_locals": _too_few_locals, "call_buzz": call_buzz, "failed": _failed,
            "BuzzRuntimeError": BuzzRuntimeError}


# ---------------------------------------------------------------- control flow
def _leaders(code: list, entry: int) -> set[int]:
    """The instructions that start a block, in the code reachable from ``entry``."""
    end = len(code)
    seen: set[int] = set()
    leaders = {entry}
    work = [entry]
    while work:
        i = work.pop()
        while i not in seen:
            if i >= end:
                raise Untranslatable("runs past the end of the code")
            seen.add(i)
            op, arg = code[i]
            if op in _JUMPS:
                if not 0 <= arg < end:
                    raise Untranslatable("jumps out of the code")
                leaders.add(arg)
                work.append(arg)
                if op == JUMP:
                    break
                leaders.add(i + 1)
            elif op == RET0 or op == RET1 or op == DONE:
                break
            elif not (op in _PUSHES or op in _BINARY or op in _OTHER_OPS):  # nop, unknown
                raise Untranslatable(f"instruction {op} at {i}")
            i += 1
    return leaders


def _blocks(code: list, entry: int) -> list[tuple[int, int]]:
    """The blocks reachable from ``entry`` as (start, end) index ranges, in code order."""
    leaders = _leaders(code, entry)
    blocks = []
    for start in sorted(leaders):
        i = start
        while code[i][0] not in _ENDS and i + 1 not in leaders:
            i += 1
        blocks.append((start, i + 1))
    return blocks


def _argc(code: list, i: int, start: int) -> int:
    """A call's argument count, which must be a ``pushi`` just before it in its block."""
    if i == start or code[i - 1][0] != PUSHI:
        raise Untranslatable(f"call at {i} with a computed argument count")
    return code[i - 1][1]


def stack_effect(op: int) -> tuple[int, int]:
    """(values the instruction needs on the stack, change of the depth), for every instruction
    but the calls (whose effect depends on their argument count)."""
    if op in _PUSHES:
        return 0, 1
    if op == DUP:
        return 1, 1
    if op in _BINARY or op == TGET:
        return 2, -1
    if op in (UNM, LNOT, BNOT, GLOAD, RET1):
        return 1, 0
    if op in (POP, LSTORE, JUMPZ, JUMPNZ):
        return 1, -1
    if op == GSTORE:
        return 2, -2
    if op == TPUT:
        return 3, -3
    return 0, 0     # JUMP, RET0, DONE, LREMOVE, NOP


def _effect(code: list, i: int, start: int, depth: int) -> int:
    """The stack depth after instruction ``i``, or Untranslatable where it would underflow."""
    op, arg = code[i]
    if op in (CALLC, CALLS):
        argc = _argc(code, i, start)
        below = depth - 1  # after popping the count
        if argc < 0 or argc + 1 > below:
            raise Untranslatable(f"call at {i} without its arguments")
        removed = argc + 1 + (1 if below >= argc + 2 else 0)  # args, closure, the self slot
        return below - removed + 1
    need, delta = stack_effect(op)
    if depth < need:
        raise Untranslatable(f"stack underflow at {i}")
    return depth + delta


def _depths(code: list, blocks: list[tuple[int, int]], entry: int) -> dict[int, int]:
    """The stack depth on entry to each block; Untranslatable if a block is reached with two."""
    at = {entry: 0}
    ends = {start: end for start, end in blocks}
    work = [entry]
    while work:
        start = work.pop()
        depth = at[start]
        end = ends[start]
        for i in range(start, end):
            depth = _effect(code, i, start, depth)
        op, arg = code[end - 1]
        successors = []
        if op in _JUMPS:
            successors.append(arg)
        if op not in (JUMP, RET0, RET1, DONE):
            successors.append(end)
        for s in successors:
            if s not in at:
                at[s] = depth
                work.append(s)
            elif at[s] != depth:
                raise Untranslatable(f"block {s} reached with stack depths {at[s]} and {depth}")
    return at


# ---------------------------------------------------------------- code generation
class _Writer:
    """Lines of Python, each remembering the instruction it belongs to."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.owner: list[int | None] = []
        self.instr: int | None = None
        self.indent = 1

    def __call__(self, text: str, extra: int = 0) -> None:
        self.lines.append("    " * (self.indent + extra) + text)
        self.owner.append(self.instr)


class _Stack:
    """The operand stack at translation time: a Python expression per slot.

    An entry is a literal (a constant not stored anywhere yet) or the name of a slot variable.
    ``pop`` gives the expression and, for literals, the value (to drop type checks)."""

    def __init__(self, depth: int) -> None:
        self.items: list[tuple[str, Any]] = [(f"s{k}", _NO_VALUE) for k in range(depth)]

    def __len__(self) -> int:
        return len(self.items)

    def push_const(self, value: Any) -> None:
        self.items.append((repr(value), value))

    def push_slot(self, kind: _Kind = _NO_VALUE) -> str:
        """A new top whose value the caller assigns to the returned slot variable."""
        name = f"s{len(self.items)}"
        self.items.append((name, kind))
        return name

    def pop(self) -> tuple[str, Any]:
        return self.items.pop()

    def top(self) -> tuple[str, Any]:
        return self.items[-1]

    def store_all(self, write: _Writer) -> None:
        """Give every slot its variable (the state other blocks expect)."""
        for k, (expr, _) in enumerate(self.items):
            if expr != f"s{k}":
                write(f"s{k} = {expr}")
                self.items[k] = (f"s{k}", _NO_VALUE)


def _is_literal(value: Any) -> bool:
    """Values that ``repr`` writes as a Python literal of the same type and value."""
    if type(value) is float:
        return value == value and value not in (float("inf"), float("-inf"))
    return type(value) in (int, str)


def _falsy(expr: str, value: Any) -> str:
    """A Python condition: Buzz's false (nil or the integer 0)."""
    if _is_constant(value):
        return "True" if value is None or (type(value) is int and value == 0) else "False"
    if value is _BOOL:
        return f"not {expr}"
    return f"{expr} is None or ({expr} == 0 and type({expr}) is int)"


def _all_of(*tests: str) -> str:
    """The conjunction of type tests: "True", "False" or the tests still to make."""
    if "False" in tests:
        return "False"
    left = [t for t in tests if t != "True"]
    return " and ".join(left) if left else "True"


def _type_test(expr: str, value: Any, pytype: str) -> str:
    if _is_constant(value):
        return "True" if type(value).__name__ == pytype else "False"
    if value is _BOOL:
        return "True" if pytype == "int" else "False"
    return f"type({expr}) is {pytype}"


class _Translator:
    def __init__(self, code: list, offsets: list, entry: int):
        self.code = code
        self.offsets = offsets
        self.entry = entry
        self.blocks = _blocks(code, entry)
        self.block_of = {i: (start, end) for start, end in self.blocks for i in range(start, end)}
        self.depths = _depths(code, self.blocks, entry)
        self.backward = any(code[e - 1][0] in _JUMPS and code[e - 1][1] <= s for s, e in self.blocks)
        self.write = _Writer()
        self.constants: list = []

    def source(self) -> str:
        w = self.write
        w("G = vm.globals")
        w("n = 0")
        w(f"nxt = {self.entry}")
        w("try:")
        w.indent += 1
        if self.backward:
            w("while True:")
            w.indent += 1
        self._blocks_in(self.blocks)
        w.indent = 1
        w.instr = None
        w("except Exception as exc:")
        w("error = failed(vm, exc, n, LINES, exc.__traceback__.tb_lineno)", 1)
        w("raise error from error.__cause__", 1)   # a native's own exception stays attached
        return "def translated(vm, L):\n" + "\n".join(self.write.lines) + "\n"

    def _blocks_in(self, blocks: list[tuple[int, int]]) -> None:
        """Emit blocks in groups of at most ``_FANOUT``, each group guarded as one
        (``if nxt <= its last start``): reaching a block costs a few comparisons per level
        instead of one per block before it (a loop late in a long function restarts the chain
        from the top at every turn)."""
        if len(blocks) <= _FANOUT:
            for start, end in blocks:
                self._block(start, end)
            return
        size = -(-len(blocks) // _FANOUT)
        for k in range(0, len(blocks), size):
            group = blocks[k:k + size]
            self.write.instr = group[0][0]
            self.write(f"if nxt <= {group[-1][0]}:")
            self.write.indent += 1
            self._blocks_in(group)
            self.write.indent -= 1

    def _block(self, start: int, end: int) -> None:
        w = self.write
        w.instr = start
        guarded = self.backward or start != self.blocks[0][0] or self.entry != start
        if guarded:
            w(f"if nxt <= {start}:")
            w.indent += 1
        w(f"n += {end - start}")
        stack = _Stack(self.depths[start])
        for i in range(start, end):
            w.instr = i
            self._instruction(i, stack)
        if self.code[end - 1][0] not in (JUMP, RET0, RET1, DONE):  # falls through to the next block
            stack.store_all(w)
        if guarded:
            w.indent -= 1

    # ------------------------------------------------------------ one instruction
    def _instruction(self, i: int, st: _Stack) -> None:
        op, arg = self.code[i]
        w = self.write
        if op in (PUSHI, PUSHF, PUSHS):
            if _is_literal(arg):
                st.push_const(arg)
            else:  # inf and NaN (whose sign a literal would lose)
                self.constants.append(arg)
                w(f"{st.push_slot()} = CONST[{len(self.constants) - 1}]")
        elif op == PUSHNIL:
            st.push_const(None)
        elif op == DUP:
            st.items.append(st.top())
        elif op == POP:
            st.pop()
        elif op in _NEW_VALUE:
            w(f"{st.push_slot(_TABLE if op == PUSHT else _NO_VALUE)} = {_NEW_VALUE[op].format(arg=arg)}")
        elif op == LSTORE:
            v, _ = st.pop()
            w(f"if len(L) > {arg}:")
            w(f"L[{arg}] = {v}", 1)
            w("else:")
            w(f"L.append({v})", 1)
        elif op == LREMOVE:
            if arg:
                w(f"if {arg} > len(L): raise too_few_locals()")
                w(f"del L[-{arg}:]")
        elif op == GLOAD:
            name = self._global_name(st)
            w(f"{st.push_slot()} = G.get({name})")
        elif op == GSTORE:
            v, _ = st.pop()
            name = self._global_name(st)
            w(f"G[{name}] = {v}")
        elif op == TGET:
            key, kval = st.pop()
            t, tval = st.pop()
            out = st.push_slot()
            if not self._table_check(t, tval):
                return
            self._key_check(key, kval)
            w(f"{out} = {t}.d.get({key})")
        elif op == TPUT:
            self._tput(st)
        elif op in _ARITH:
            self._arith(op, st)
        elif EQ <= op <= LTE:
            self._compare(op, st)
        elif op == LAND or op == LOR:
            b, bv = st.pop()
            a, av = st.pop()
            out = st.push_slot(_BOOL)
            if av is _BOOL and bv is _BOOL:
                w(f"{out} = {a} {'&' if op == LAND else '|'} {b}")
            else:
                join = "and" if op == LAND else "or"
                w(f"{out} = 1 if (not ({_falsy(a, av)})) {join} (not ({_falsy(b, bv)})) else 0")
        elif op == LNOT:
            a, av = st.pop()
            w(f"{st.push_slot(_BOOL)} = 1 if {_falsy(a, av)} else 0")
        elif op == UNM:
            a, _ = st.pop()
            w(f"{st.push_slot()} = unm({a})")
        elif op == BNOT:
            a, _ = st.pop()
            w(f"{st.push_slot()} = ~expect_int({a})")
        elif op in _BITWISE:
            b, _ = st.pop()
            a, _ = st.pop()
            w(f"{st.push_slot()} = bitwise({_BITWISE[op]!r}, {a}, {b})")
        elif op in (CALLC, CALLS):
            self._call(i, st)
        elif op in _JUMPS:
            self._jump(op, arg, i, st)
        elif op == RET0:
            w("vm.instructions += n")
            w("return None")
        elif op == DONE:     # the end of the top-level code (run_script translates it too)
            w("vm.done = True")
            w("vm.instructions += n")
            w("return None")
        elif op == RET1:
            v, _ = st.pop()
            w("vm.instructions += n")
            w(f"return {v}")
        else:  # _leaders admits nothing else
            raise Untranslatable(f"instruction {op} at {i}")

    def _global_name(self, st: _Stack) -> str:
        """Pop a global's name, testing that it is a string unless it is a constant one."""
        name, value = st.pop()
        if type(value) is not str:
            self.write(f"if type({name}) is not str: raise not_string({name})")
        return name

    def _table_check(self, t: str, value: Any) -> bool:
        """Test that ``t`` is a table where that is not known; False if it never is."""
        if value is _TABLE:
            return True
        if value is _NO_VALUE:
            self.write(f"if type({t}) is not Table: raise not_table({t})")
            return True
        self.write(f"raise not_table({t})")  # a constant or a 0/1 result
        return False

    def _key_check(self, key: str, value: Any) -> None:
        if not _is_constant(value):
            self.write(f"if type({key}) is not str and type({key}) is not int and type({key}) is not float: "
                       f"check_key({key})")
        elif type(value) not in (str, int, float):
            self.write(f"check_key({key})")

    def _tput(self, st: _Stack) -> None:
        w = self.write
        v, vval = st.pop()
        key, kval = st.pop()
        t, tval = st.pop()
        if not self._table_check(t, tval):
            return
        self._key_check(key, kval)
        w(f"d = {t}.d")
        w(f"d.pop({key}, None)")  # a re-assigned key moves to the end of its bucket
        if vval is None:
            return
        if vval is _NO_VALUE or vval is _TABLE:
            w(f"v = {v}")
            w("if v is not None:")
            w(f"if type(v) is Closure or type(v) is NativeClosure: v = v.with_self({t})", 1)
            w(f"d[{key}] = v", 1)
        else:
            w(f"d[{key}] = {v}")

    def _arith(self, op: int, st: _Stack) -> None:
        """Inline int arithmetic (wrapped to int32) and float arithmetic (rounded to float32:
        both operands are float32 already, and a double result rounded once is the float32
        result); anything else, and division but by a non-zero constant, goes to ``arith``."""
        w = self.write
        b, bv = st.pop()
        a, av = st.pop()
        name, symbol = _ARITH[op]
        out = st.push_slot()
        cases = []                     # (test, lines) tried in order, then arith
        if symbol is not None:
            both_int = _all_of(_type_test(a, av, "int"), _type_test(b, bv, "int"))
            if both_int != "False":
                cases.append((both_int, [f"r = {a} {symbol} {b}",
                                         f"{out} = r if -2147483648 <= r <= 2147483647 else i32(r)"]))
        float_symbol = symbol or ("/" if op == DIV and type(bv) is float and bv != 0 else None)
        if float_symbol is not None:
            both_float = _all_of(_type_test(a, av, "float"), _type_test(b, bv, "float"))
            if both_float != "False":
                cases.append((both_float, [f"{out} = f32({a} {float_symbol} {b})"]))
        if len(cases) == 1 and cases[0][0] == "True":   # both types known: no test, no fallback
            for line in cases[0][1]:
                w(line)
            return
        for k, (test, lines) in enumerate(cases):        # a known type rules the other case out
            w(f"{'elif' if k else 'if'} {test}:")
            for line in lines:
                w(line, 1)
        if cases:
            w("else:")
            w(f"{out} = arith({name!r}, {a}, {b})", 1)
        else:
            w(f"{out} = arith({name!r}, {a}, {b})")

    def _compare(self, op: int, st: _Stack) -> None:
        w = self.write
        b, bv = st.pop()
        a, av = st.pop()
        out = st.push_slot(_BOOL)
        fast = _COMPARE[op].format(a=a, b=b)
        known = av if _is_constant(av) else bv
        if _is_constant(av) and _is_constant(bv) or known is None:
            w(f"{out} = compare_op({op}, {a}, {b})")
            return
        if _is_constant(known):
            other = b if _is_constant(av) else a
            kind = type(known).__name__
            w(f"if type({other}) is {kind}:")
        else:
            w(f"ta = type({a})")
            w(f"if (ta is int or ta is float or ta is str) and type({b}) is ta:")
        w(f"{out} = {fast}", 1)
        w("else:")
        w(f"{out} = compare_op({op}, {a}, {b})", 1)

    def _call(self, i: int, st: _Stack) -> None:
        w = self.write
        st.pop()  # the argument count, a literal (checked by _argc)
        argc = self.code[i - 1][1]
        args = [st.pop()[0] for _ in range(argc)][::-1]
        closure, _ = st.pop()
        if len(st) >= 1:  # the self slot under the closure goes too
            st.pop()
        out = st.push_slot()
        arglist = "[" + ", ".join(args) + "]"
        w(f"c = {closure}")
        w("if type(c) is NativeClosure:")
        w(f"{out} = c.fn(vm, c.actrec + {arglist})", 1)
        w("elif type(c) is Closure:")
        # counted before the call, so that the callee's budget sees it: what ran up to the call
        # and the call itself, as the interpreter counts while the callee runs; the block's
        # instructions after the call are counted later
        after = self.block_of[i][1] - i - 1
        w(f"vm.instructions += n - {after}", 1)
        w(f"n = {after}", 1)
        w(f"{out} = call_buzz(vm, c, {arglist}, {self.offsets[i]})", 1)
        w("else:")
        w("raise not_closure(c)", 1)

    def _jump(self, op: int, target: int, i: int, st: _Stack) -> None:
        w = self.write
        back = target <= i
        if op == JUMP:
            st.store_all(w)
            self._goto(target, back)
            return
        cond, value = st.pop()
        st.store_all(w)
        test = _falsy(cond, value)
        if op == JUMPNZ:
            test = "False" if test == "True" else "True" if test == "False" else f"not ({test})"
        if test == "False":
            return
        if test == "True":
            self._goto(target, back)
            return
        w(f"if {test}:")
        w.indent += 1
        self._goto(target, back)
        w.indent -= 1

    def _goto(self, target: int, back: bool) -> None:
        w = self.write
        w(f"nxt = {target}")
        if back:
            w("if vm.instructions + n > vm.budget_end: raise budget_error(vm)")
            w("continue")


def translate(code: list, offsets: list, entry: int) -> Callable[[Any, list], Any]:
    """The Python function for the Buzz function starting at instruction ``entry``.

    Raises ``Untranslatable`` when the interpreter must run it."""
    translator = _Translator(code, offsets, entry)
    source = translator.source()
    where: list = [None] * (len(translator.write.lines) + 2)
    for k, index in enumerate(translator.write.owner):
        if index is not None:
            where[k + 2] = (index, translator.block_of[index][1] - index)  # line 1 is the def
    lines = LineMap(where, [op for op, _ in code], offsets)
    namespace = dict(_HELPERS, LINES=lines, CONST=translator.constants, compare_op=ops.compare_op)
    exec(compile(source, f"<buzz function at {offsets[entry]}>", "exec"), namespace)
    fn = namespace["translated"]
    fn.source = source
    return fn
