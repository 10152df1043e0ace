"""The ``math`` table (float32 libm semantics) and ``math.rng``."""
from __future__ import annotations

import math
import time

from buzzpy.errors import BuzzRuntimeError
from buzzpy.numeric import f32, i32
from buzzpy.stdlib.rng import MersenneTwister
from buzzpy.vm import ops
from buzzpy.vm.native import expect_argc, expect_int, expect_number
from buzzpy.vm.values import type_name

NEG_NAN = ops.NEG_NAN
U32_MAX = 0xFFFFFFFF


def _to_int32(x: float) -> int:
    """C's float-to-int conversion on x86: out of range and NaN give INT_MIN."""
    if x != x or math.isinf(x) or not -2147483648 <= x < 2147483648:
        return -2147483648
    return int(x)


def _unary_float(fn):
    def native(vm, args):
        expect_argc(args, 1)
        x = f32(expect_number(args[1]))
        try:
            return f32(fn(x))
        except (ValueError, ZeroDivisionError):
            return NEG_NAN
        except OverflowError:
            return math.inf
    return native


def _log(x):
    if x == 0:
        return -math.inf
    return math.log(x)


def _rounding(fn):
    def native(vm, args):
        expect_argc(args, 1)
        x = expect_number(args[1])
        if type(x) is int:
            return x
        if x != x or math.isinf(x):
            return -2147483648
        return _to_int32(float(fn(x)))
    return native


def _c_round(x: float) -> float:
    """C ``round``: halves go away from zero."""
    return math.copysign(math.floor(abs(x) + 0.5), x) if abs(x) < 2 ** 52 else x


def math_abs(vm, args):
    expect_argc(args, 1)
    x = expect_number(args[1])
    return i32(abs(x)) if type(x) is int else abs(x)


def math_atan(vm, args):
    expect_argc(args, 2)
    y = f32(expect_number(args[1], 1))
    x = f32(expect_number(args[2], 2))
    return f32(math.atan2(y, x))


def math_min(vm, args):
    """The smaller of two values (numbers or strings); nil gives way to the other value,
    which is what lets ``reduce(t, math.min, nil)`` find a minimum."""
    expect_argc(args, 2)
    a, b = args[1], args[2]
    if a is None or b is None:
        return b if a is None else a
    return a if ops.compare(a, b) <= 0 else b


def math_max(vm, args):
    expect_argc(args, 2)
    a, b = args[1], args[2]
    if a is None or b is None:
        return b if a is None else a
    return a if ops.compare(a, b) >= 0 else b


FUNCTIONS = [
    ("abs", math_abs), ("floor", _rounding(math.floor)), ("ceil", _rounding(math.ceil)),
    ("round", _rounding(_c_round)), ("log", _unary_float(_log)),
    ("log2", _unary_float(lambda x: -math.inf if x == 0 else math.log2(x))),
    ("log10", _unary_float(lambda x: -math.inf if x == 0 else math.log10(x))),
    ("exp", _unary_float(math.exp)), ("sqrt", _unary_float(math.sqrt)),
    ("sin", _unary_float(math.sin)), ("cos", _unary_float(math.cos)), ("tan", _unary_float(math.tan)),
    ("asin", _unary_float(math.asin)), ("acos", _unary_float(math.acos)), ("atan", math_atan),
    ("min", math_min), ("max", math_max),
]


# ----------------------------------------------------------------- math.rng
def _rng(vm) -> MersenneTwister:
    return vm.extensions["rng"]


def rng_setseed(vm, args):
    expect_argc(args, 1)
    _rng(vm).seed(expect_int(args[1]))
    return None


def rng_uniform(vm, args):
    n = len(args) - 1
    mt = _rng(vm)
    if n == 0:
        return i32(mt.next_u32())
    if n == 1:
        top = args[1]
        if type(top) is int:
            return i32(((mt.next_u32() * (top & 0xFFFFFFFFFFFFFFFF)) & 0xFFFFFFFFFFFFFFFF) // U32_MAX)
        if type(top) is float:
            return f32(f32(f32(mt.next_u32()) * top) / 4294967296.0)
        raise BuzzRuntimeError("type mismatch", f"expected float or integer, got {type_name(top)}")
    if n == 2:
        lo, hi = args[1], args[2]
        if type(lo) is int and type(hi) is int:
            span = (hi - lo) & 0xFFFFFFFFFFFFFFFF
            return i32(((((mt.next_u32() * span) & 0xFFFFFFFFFFFFFFFF) // U32_MAX) + (lo & 0xFFFFFFFFFFFFFFFF)) & 0xFFFFFFFFFFFFFFFF)
        if type(lo) in (int, float) and type(hi) in (int, float):
            span = f32(f32(hi) - f32(lo))
            return f32(f32(f32(f32(float(mt.next_u32())) * span) / 4294967296.0) + f32(lo))
        raise BuzzRuntimeError("type mismatch", f"expected float or integer for arguments, got "
                               f"{type_name(lo)} for argument 1 and {type_name(hi)} for argument 2")
    raise BuzzRuntimeError("wrong number of local variables", f"expected 0, 1, or 2 parameters, got {n}")


def rng_gaussian(vm, args):
    """``gaussian()`` N(0,1), ``gaussian(s)`` N(0,s), ``gaussian(m, s)`` N(m,s) (DECISIONS §2)."""
    n = len(args) - 1
    mean, stddev = 0.0, 1.0
    if n == 1:
        stddev = f32(expect_number(args[1], 1))
    elif n == 2:
        mean = f32(expect_number(args[1], 1))
        stddev = f32(expect_number(args[2], 2))
    elif n != 0:
        raise BuzzRuntimeError("wrong number of local variables", f"expected 0, 1, or 2 parameters, got {n}")
    mt = _rng(vm)
    while True:  # the polar method, in float32 as the reference computes it
        n1 = f32(f32(f32(float(mt.next_u32())) * 2.0) / 4294967296.0 - 1.0)
        n2 = f32(f32(f32(float(mt.next_u32())) * 2.0) / 4294967296.0 - 1.0)
        sq = f32(f32(n1 * n1) + f32(n2 * n2))
        if sq < 1.0 and sq != 0.0:
            break
    factor = math.sqrt(f32(f32(-2.0 * f32(math.log(sq))) / sq))
    return f32(mean + f32(stddev * n1) * factor)


def rng_exponential(vm, args):
    expect_argc(args, 1)
    mean = f32(expect_number(args[1]))
    u = f32(f32(float(_rng(vm).next_u32())) / 4294967296.0)
    if u == 0.0:
        return math.inf
    return f32(-f32(math.log(u)) * mean)


RNG_FUNCTIONS = [("setseed", rng_setseed), ("uniform", rng_uniform), ("gaussian", rng_gaussian),
                 ("exponential", rng_exponential)]


def install(vm) -> None:
    vm.strings.register("math")
    table = vm.table_of_natives(FUNCTIONS)
    vm.strings.register("pi")
    table.d["pi"] = f32(math.pi)
    vm.strings.register("rng")
    table.d["rng"] = vm.table_of_natives(RNG_FUNCTIONS)
    vm.globals["math"] = table
    vm.extensions["rng"] = MersenneTwister(int(time.time()) if vm.rng_seed is None else vm.rng_seed)
