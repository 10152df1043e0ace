"""The reference's Mersenne Twister, with its non-standard seeding.

The state is ``int32_t[624]`` and the seeding recurrence uses an arithmetic
(signed) shift, so seeded sequences differ from MT19937; generation and
tempering are the standard ones. A VM is seeded from the clock unless the
script calls ``math.rng.setseed``.
"""
from __future__ import annotations

N, M = 624, 397
MATRIX_A, UPPER, LOWER = 0x9908B0DF, 0x80000000, 0x7FFFFFFF


class MersenneTwister:
    """Seeded at its first number: most scripts never draw one, and seeding 624 words in
    Python costs a third of a millisecond per robot."""

    __slots__ = ("state", "index", "pending")

    def __init__(self, seed: int):
        self.state: list[int] | None = None
        self.index = N
        self.pending = seed

    def seed(self, seed: int) -> None:
        s = self.state = [0] * N
        s[0] = seed & 0xFFFFFFFF
        for i in range(1, N):
            prev = s[i - 1]
            signed = prev - (1 << 32) if prev & 0x80000000 else prev
            s[i] = (1812433253 * ((prev ^ (signed >> 30)) & 0xFFFFFFFF) + i) & 0xFFFFFFFF
        self.index = N

    def next_u32(self) -> int:
        s = self.state
        if s is None:
            self.seed(self.pending)
            s = self.state
        if self.index >= N:
            for k in range(N):
                y = (s[k] & UPPER) | (s[(k + 1) % N] & LOWER)
                s[k] = s[(k + M) % N] ^ (y >> 1) ^ (MATRIX_A if y & 1 else 0)
            self.index = 0
        y = s[self.index]
        self.index += 1
        y ^= y >> 11
        y ^= (y << 7) & 0x9D2C5680
        y ^= (y << 15) & 0xEFC60000
        y ^= y >> 18
        return y & 0xFFFFFFFF
