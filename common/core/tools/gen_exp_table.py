#!/usr/bin/env python3
"""Prints the table of fjm/core/fastmath.hpp: 2^(j/64) for j = 0..63 as a double pair (hi, lo),
hi the correctly rounded double and lo the correctly rounded rest, and the split of ln2/64.
Python's decimal module (60 digits) is the reference; run it to check the header's numbers:
  python3 common/core/tools/gen_exp_table.py
"""
from decimal import Decimal, getcontext

getcontext().prec = 60
N = 64
LN2 = Decimal(2).ln()


def hexd(x: float) -> str:
    return float.hex(x)


print("// 2^(j/64) = kExpHi[j] + kExpLo[j]")
for j in range(N):
    v = (LN2 * j / N).exp()
    hi = float(v)
    lo = float(v - Decimal(hi))
    print(f"    {{{hexd(hi)}, {hexd(lo)}}},")

# ln2/64 split: hi with its low 22 bits zero, so that k * hi is exact for |k| < 2^21.
step = LN2 / N
h = float(step)
bits = int.from_bytes(__import__("struct").pack(">d", h), "big")
bits &= ~((1 << 22) - 1)
hi = __import__("struct").unpack(">d", bits.to_bytes(8, "big"))[0]
lo = float(step - Decimal(hi))
print(f"ln2/64 hi {hexd(hi)} lo {hexd(lo)}; 64/ln2 {hexd(float(N / LN2))}")

PI = Decimal("3.14159265358979323846264338327950288419716939937510582097494459230781640628620899")
half_pi = PI / 2


def split(x: Decimal, zero_bits: int):
    f = float(x)
    b = int.from_bytes(__import__("struct").pack(">d", f), "big") & ~((1 << zero_bits) - 1)
    f = __import__("struct").unpack(">d", b.to_bytes(8, "big"))[0]
    return f, x - Decimal(f)


p1, rest = split(half_pi, 20)
p2, rest = split(rest, 20)
p3 = float(rest)
print(f"pi/2 = {hexd(p1)} + {hexd(p2)} + {hexd(p3)}; 2/pi {hexd(float(2 / PI))}")
