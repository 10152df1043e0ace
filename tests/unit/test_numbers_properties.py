"""Property tests: int32 wrap-around, division and modulo, float32 rounding, table order."""
from __future__ import annotations

import math
import struct

from hypothesis import given, settings, strategies as st

from buzzpy.numeric import f32, i32, strtof
from buzzpy.vm import ops
from buzzpy.vm.api import VM
from buzzpy.vm.values import Table

int32s = st.integers(min_value=-2**31, max_value=2**31 - 1)
floats32 = st.floats(width=32, allow_nan=False)


def c_div(a: int, b: int) -> int:
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


@given(int32s, int32s)
def test_int_add_sub_mul_wrap_like_c(a, b):
    assert ops.arith("add", a, b) == i32(a + b)
    assert ops.arith("sub", a, b) == i32(a - b)
    assert ops.arith("mul", a, b) == i32(a * b)
    assert -2**31 <= ops.arith("mul", a, b) < 2**31


@given(int32s, int32s.filter(lambda b: b != 0))
def test_int_division_truncates_and_modulo_adds_divisor_once(a, b):
    q = ops.arith("div", a, b)
    assert q == i32(c_div(a, b))
    r = ops.arith("mod", a, b)
    c_rem = a - b * c_div(a, b)
    assert r == i32(c_rem + b if c_rem < 0 else c_rem)  # the addition wraps like C int32


@given(floats32, floats32)
def test_float_ops_round_to_float32(a, b):
    for op, exact in (("add", a + b), ("sub", a - b), ("mul", a * b)):
        result = ops.arith(op, a, b)
        packed = struct.unpack("<f", struct.pack("<f", result))[0] if math.isfinite(result) else result
        assert result == packed or math.isnan(result)
        if math.isfinite(exact) and abs(exact) < 3e38:
            assert result == f32(exact)


@given(st.integers(min_value=-2**31, max_value=2**31 - 1))
def test_mixed_int_float_converts_the_int_to_float32_first(n):
    assert ops.arith("add", n, 0.0) == f32(float(n))


@given(st.floats(width=32, allow_nan=False, allow_infinity=False))
def test_shortest_text_of_a_float32_reads_back_exactly(x):
    from buzzpy.numeric import shortest_float32_text
    assert strtof(shortest_float32_text(x))[0] == x


def reference_bucket(key, vm: VM) -> int:
    if isinstance(key, str):
        return vm.strings.id_of(key) % 10
    if isinstance(key, float):
        return int(key) % 2**32 % 10
    r = int(math.fmod(key, 10))
    return (r % 2**32) % 10


keys = st.one_of(st.integers(-1000, 1000), st.floats(-1000, 1000, allow_nan=False),
                 st.sampled_from(["a", "b", "c", "dd", "x", "id", "size"]))


# mixed keys, and the all-int and all-string tables that take the sort's fast paths
key_kinds = st.sampled_from([keys, st.integers(-1000, 1000), st.integers(0, 10**6),
                             st.sampled_from(["a", "b", "c", "dd", "x", "id", "size", "poses", "z1", "z2"])])


@settings(max_examples=300)
@given(key_kinds.flatmap(lambda k: st.lists(st.tuples(k, st.integers(0, 5)), max_size=30)))
def test_table_iteration_is_bucket_then_insertion_order(writes):
    """A model of the reference's 10-bucket table: re-assignment moves a key to its bucket's end."""
    vm = VM()
    vm.load_source("", "empty.bzz")
    t = Table()
    model: list = []  # (bucket, key) in per-bucket insertion order
    for key, value in writes:
        key_norm = next((k for _, k in model if k == key), None)
        if key_norm is not None:
            model = [(b, k) for b, k in model if k != key]
        model.append((reference_bucket(key, vm), key))
        t.d.pop(key, None)
        t.d[key] = value
    expected = [k for _, k in sorted(model, key=lambda bk: bk[0])]
    assert t.keys_in_order(vm.strings.id_of) == expected
