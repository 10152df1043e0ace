"""Number semantics shared by the assembler, the VM and the standard library.

Buzz ints are C int32 and Buzz floats are IEEE float32; the C library's
``strtoul``/``strtol``/``strtof`` decide what number a text denotes.
"""
from __future__ import annotations

import math
import re
import struct
from array import array
from fractions import Fraction

_F32 = struct.Struct("<f")
_U32 = struct.Struct("<I")
FLOAT32_MAX = 3.4028234663852886e38


def f32(x: float) -> float:
    """Round a Python float to the nearest float32 (overflow gives +-inf)."""
    try:
        return _F32.unpack(_F32.pack(x))[0]
    except OverflowError:
        # struct refuses finite values beyond float32's range; C rounds them.
        if x != x:
            return x
        if abs(x) < 3.4028235677973366e38:  # below the rounding midpoint to inf
            return math.copysign(FLOAT32_MAX, x)
        return math.copysign(math.inf, x)


def f32_many(values) -> list[float]:
    """Round many floats to float32 at once (C's double-to-float conversion)."""
    return array("f", values).tolist()


def i32(x: int) -> int:
    """Wrap an integer to int32, as C arithmetic on x86 does."""
    return ((x + 0x80000000) & 0xFFFFFFFF) - 0x80000000


def float32_bits(x: float) -> int:
    return _U32.unpack(_F32.pack(f32(x)))[0]


def float32_from_bits(bits: int) -> float:
    return _F32.unpack(_U32.pack(bits & 0xFFFFFFFF))[0]


_INT_PREFIX = re.compile(r"[ \t\n\r\f\v]*([+-]?)([0-9]+)")
_FLOAT_PREFIX = re.compile(
    r"[ \t\n\r\f\v]*([+-]?)(inf(?:inity)?|nan|(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?)",
    re.IGNORECASE)


def strtoul32(text: str) -> tuple[int, bool]:
    """C ``strtoul(text, 10)`` truncated to 32 bits: (value, parsed anything)."""
    m = _INT_PREFIX.match(text)
    if not m:
        return 0, False
    value = int(m.group(2))
    if value > 0xFFFFFFFFFFFFFFFF:
        value = 0xFFFFFFFFFFFFFFFF
    elif m.group(1) == "-":
        value = (-value) & 0xFFFFFFFFFFFFFFFF
    return value & 0xFFFFFFFF, True


def strtol32(text: str) -> int | None:
    """C ``strtol(text, 10)`` cast to int32; None when no digits were read."""
    m = _INT_PREFIX.match(text)
    if not m:
        return None
    value = int(m.group(2))
    if m.group(1) == "-":
        value = -value
    value = max(-(1 << 63), min(value, (1 << 63) - 1))  # strtol saturates at long's range
    return i32(value)


def _nearest_float32(exact: Fraction) -> float:
    """The float32 nearest to an exact rational, ties to even (what strtof does)."""
    guess = f32(float(exact))
    if math.isinf(guess):
        return guess
    bits = float32_bits(guess)
    candidates = [guess]
    for delta in (-1, 1):
        neighbour = float32_from_bits(bits + delta) if guess != 0 or delta > 0 else -float32_from_bits(1)
        if not math.isinf(neighbour) and not math.isnan(neighbour):
            candidates.append(neighbour)

    def distance(c: float) -> tuple[Fraction, int]:
        return abs(Fraction(c) - exact), float32_bits(c) & 1

    return min(candidates, key=distance)


def strtof(text: str) -> tuple[float, bool]:
    """C ``strtof``: the longest numeric prefix, correctly rounded to float32."""
    m = _FLOAT_PREFIX.match(text)
    if not m:
        return 0.0, False
    sign, body = m.group(1), m.group(2).lower()
    if body.startswith("inf"):
        value = math.inf
    elif body == "nan":
        value = math.nan
    else:
        exact = Fraction(body) if "e" not in body else Fraction(body)
        value = _nearest_float32(exact)
    return (-value if sign == "-" else value), True


def format_float(x: float) -> str:
    """C's ``printf("%f")`` of a float promoted to double (``-nan`` on x86)."""
    if x != x:
        return "-nan" if math.copysign(1.0, x) < 0 else "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return "%f" % x


def shortest_float32_text(x: float) -> str:
    """The shortest decimal text that ``strtof`` reads back as exactly ``x``."""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x != x:
        return "nan"
    for digits in range(1, 18):
        text = "%.*g" % (digits, x)
        if strtof(text)[0] == x and (x != 0 or text.startswith("-") == (math.copysign(1, x) < 0)):
            return text
    return repr(x)
