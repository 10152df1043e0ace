"""Arithmetic and comparison with the reference's semantics (REFERENCE §7).

The interpreter inlines the int/int fast paths and calls these for the rest:
floats (float32 after every operation), mixed operands and type errors.
"""
from __future__ import annotations

import math
from typing import Any

from buzzpy.errors import BuzzRuntimeError
from buzzpy.numeric import f32, i32, format_float
from buzzpy.vm.codes import EQ, GT, LT, LTE, NEQ
from buzzpy.vm.values import Closure, NativeClosure, Table, UserData, short_type_name, type_name

# lload past the end of the locals: the reference's own wording
MISSING_ARGS = ("not enough local symbols in stack (maybe you called a function with an "
                "insufficient number of parameters?)")
NEG_NAN = math.copysign(math.nan, -1.0)  # what x86 produces for 0/0, inf-inf, sqrt(-1)

VERBS = {"add": "add", "sub": "subtract", "mul": "multiply", "div": "divide",
         "mod": "take the modulo of", "pow": "raise to a power"}


def python_error(exc: BaseException) -> BuzzRuntimeError:
    """A Python exception that escaped a native (a host bug, or a host out of memory) as a
    Buzz error: it then has the Buzz position of the call, and the robot stops cleanly.
    The original stays attached as ``__cause__`` for the host's own debugging."""
    if isinstance(exc, MemoryError):
        error = BuzzRuntimeError("out of memory", "the host ran out of memory")
    else:
        error = BuzzRuntimeError("host error", f"{type(exc).__name__} in native '{_native_name(exc)}': {exc}")
    error.__cause__ = exc
    return error


def _native_name(exc: BaseException) -> str:
    """The host function the VM called when ``exc`` was raised (the frame after the VM's)."""
    tb = exc.__traceback__
    tb = tb.tb_next if tb is not None else None
    while tb is not None and tb.tb_frame.f_code.co_name == "native" and tb.tb_next is not None:
        tb = tb.tb_next      # past the wrapper that vm.register puts around plain functions
    return tb.tb_frame.f_code.co_name.lstrip("_") if tb is not None else "?"


def raised_here(exc: BaseException) -> bool:
    """Whether ``exc`` was raised by the frame that caught it (the VM's own code), not by
    a function that frame called."""
    return exc.__traceback__ is None or exc.__traceback__.tb_next is None


def _number(v: Any) -> bool:
    t = type(v)
    return t is int or t is float


def type_error(op: str, a: Any, b: Any) -> BuzzRuntimeError:
    return BuzzRuntimeError("type error", f"cannot {VERBS[op]} {short_type_name(a)} and {short_type_name(b)}")


def _float_div(a: float, b: float) -> float:
    try:
        return a / b
    except ZeroDivisionError:
        if a == 0 or a != a:
            return NEG_NAN
        return math.copysign(math.inf, a) * math.copysign(1.0, b)


def arith(op: str, a: Any, b: Any) -> Any:
    """``a op b`` for add, sub, mul, div, mod, pow."""
    if not (_number(a) and _number(b)):
        raise type_error(op, a, b)
    if op == "pow":
        return _pow(float(a), float(b))
    if type(a) is int and type(b) is int:
        return int_arith(op, a, b)
    x, y = f32(a), f32(b)
    if op == "add":
        return f32(x + y)
    if op == "sub":
        return f32(x - y)
    if op == "mul":
        return f32(x * y)
    if op == "div":
        return f32(_float_div(x, y))
    # mod: fmod, then add the divisor once if the result is negative (DECISIONS §2)
    if y == 0 or math.isinf(x) or x != x or y != y:
        return NEG_NAN
    r = f32(math.fmod(x, y))
    if r < 0:
        r = f32(r + y)
    return r


def int_arith(op: str, a: int, b: int) -> int:
    if op == "add":
        return i32(a + b)
    if op == "sub":
        return i32(a - b)
    if op == "mul":
        return i32(a * b)
    if b == 0:
        raise BuzzRuntimeError("division by zero", None)
    q = abs(a) // abs(b)
    if (a < 0) != (b < 0):
        q = -q  # C division truncates toward zero
    if op == "div":
        return i32(q)
    r = a - b * q  # C's %, then the divisor is added once to a negative result
    if r < 0:
        r += b
    return i32(r)


def _pow(x: float, y: float) -> float:
    x, y = f32(x), f32(y)
    try:
        return f32(math.pow(x, y))
    except ValueError:
        return NEG_NAN
    except OverflowError:
        if x < 0 and float(y).is_integer() and int(y) % 2 == 1:
            return -math.inf
        return math.inf


def unm(a: Any) -> Any:
    t = type(a)
    if t is int:
        return i32(-a)
    if t is float:
        return -a
    raise BuzzRuntimeError("type error", f"cannot negate {short_type_name(a)}")


def expect_int(v: Any) -> int:
    if type(v) is not int:
        raise BuzzRuntimeError("type mismatch", f"expected integer, got {type_name(v)}")
    return v


def bitwise(op: str, a: Any, b: Any) -> int:
    a, b = expect_int(a), expect_int(b)
    if op == "band":
        return a & b
    if op == "bor":
        return a | b
    if op == "lshift":
        return i32(a << (b & 31))
    return a >> (b & 31)


def compare(a: Any, b: Any) -> int:
    """The reference's three-way comparison: -1, 0, 1, or 2 when exactly one side is nil
    (and then every comparison operator is true)."""
    if a is None:
        return 0 if b is None else 2
    if b is None:
        return 2
    ta, tb = type(a), type(b)
    if (ta is int or ta is float) and (tb is int or tb is float):
        if ta is not tb:
            a, b = f32(a), f32(b)
        return -1 if a < b else (1 if a > b else 0)
    if ta is str or tb is str:
        if ta is str and tb is str:
            return -1 if a < b else (1 if a > b else 0)
        if ta is str and (tb is int or tb is float):
            other = str(b) if tb is int else format_float(b)
            return -1 if a < other else (1 if a > other else 0)
        if tb is str and (ta is int or ta is float):
            other = str(a) if ta is int else format_float(a)
            return -1 if other < b else (1 if other > b else 0)
    if ta is Table or tb is Table:
        if ta is Table and tb is Table:
            return 0 if a is b else (-1 if id(a) < id(b) else 1)
        return 1 if ta is Table else -1
    if ta is tb and ta in (Closure, NativeClosure, UserData):
        return 0 if a is b else (-1 if id(a) < id(b) else 1)
    raise BuzzRuntimeError("type mismatch", f"cannot compare {type_name(a)} and {type_name(b)}")


def equal(a: Any, b: Any) -> bool:
    """``==`` for every pair of values; unorderable pairs are simply different."""
    try:
        c = compare(a, b)
    except BuzzRuntimeError:
        return False
    return c == 0 or c == 2


def check_key(key: Any) -> None:
    t = type(key)
    if t is int or t is float or t is str:
        return
    if key is None:
        raise BuzzRuntimeError("type mismatch", "a nil value can't be used as table key")
    raise BuzzRuntimeError("type mismatch", f"a {type_name(key)} value cannot be used as a table key")


def compare_op(op: int, a: Any, b: Any) -> int:
    """The result (1 or 0) of comparison instruction ``op`` (eq ... lte) on any two values."""
    if op == EQ or op == NEQ:
        try:
            c = compare(a, b)
        except BuzzRuntimeError:
            return 1 if (op == EQ) == (a is b) else 0
    else:
        c = compare(a, b)
    if c == 2:
        return 1
    if op == EQ:
        return 1 if c == 0 else 0
    if op == NEQ:
        return 1 if c != 0 else 0
    if op == LT:
        return 1 if c < 0 else 0
    if op == LTE:
        return 1 if c <= 0 else 0
    if op == GT:
        return 1 if c > 0 else 0
    return 1 if c >= 0 else 0
