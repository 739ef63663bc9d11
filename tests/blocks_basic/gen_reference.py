#!/usr/bin/python3
"""Reference numbers for tests/blocks_basic (run offline with Debian's python3-scipy/numpy;
the tests hold the printed values, they do not need Python).

  /usr/bin/python3 tests/blocks_basic/gen_reference.py

1. SplitMix64 / xoshiro256** / Marsaglia polar, reimplemented from the published reference code
   (prng.di.unimi.it) in Python integers, independent of the C++ code.
2. scipy.signal.cont2discrete(method='zoh') of wn^2/(s^2 + 2 zeta wn s + wn^2).
3. scipy.signal.chirp(method='linear', phi=-90) = sin(2 pi (f0 t + (f1-f0) t^2/(2T))).
"""
import math

import numpy as np
from scipy import signal

M = (1 << 64) - 1


def splitmix64(x):
    x = (x + 0x9E3779B97F4A7C15) & M
    z = x
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M
    return x, z ^ (z >> 31)


def rotl(x, k):
    return ((x << k) | (x >> (64 - k))) & M


class Xoshiro:
    def __init__(self, seed):
        self.s = []
        x = seed
        for _ in range(4):
            x, z = splitmix64(x)
            self.s.append(z)

    def next(self):
        s = self.s
        result = (rotl((s[1] * 5) & M, 7) * 9) & M
        t = (s[1] << 17) & M
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = rotl(s[3], 45)
        return result

    def uniform(self):
        return (self.next() >> 11) * 2.0**-53


def polar(g, n):
    out = []
    while len(out) < n:
        while True:
            u = 2.0 * g.uniform() - 1.0
            v = 2.0 * g.uniform() - 1.0
            s = u * u + v * v
            if 0.0 < s < 1.0:
                break
        f = math.sqrt(-2.0 * math.log(s) / s)
        out += [u * f, v * f]
    return out[:n]


print("// splitmix64 from 42, first 3:")
x = 42
for _ in range(3):
    x, z = splitmix64(x)
    print(f"  {z}ULL,")
print("// xoshiro256** seeded 42, first 5:")
g = Xoshiro(42)
for _ in range(5):
    print(f"  {g.next()}ULL,")
print("// polar normals seed 42, first 8:")
for v in polar(Xoshiro(42), 8):
    print(f"  {v!r},")

for wn, zeta, dt in [(50.0, 0.3, 1e-3), (20.0, 1.0, 2e-3), (10.0, 2.5, 1e-3)]:
    A = np.array([[0.0, 1.0], [-wn * wn, -2 * zeta * wn]])
    B = np.array([[0.0], [wn * wn]])
    C = np.array([[1.0, 0.0]])
    D = np.array([[0.0]])
    Ad, Bd, *_ = signal.cont2discrete((A, B, C, D), dt, method="zoh")
    print(f"// zoh wn={wn} zeta={zeta} dt={dt}: phi row-major, gamma")
    print("  {" + ", ".join(repr(float(v)) for v in Ad.flatten()) + "}, {" +
          ", ".join(repr(float(v)) for v in Bd.flatten()) + "}")

f0, f1, T = 1.0, 20.0, 2.0
ts = [0.0, 0.123, 0.5, 1.0, 1.777, 2.0]
print("// chirp f0=1 f1=20 T=2 at", ts)
print("  " + ", ".join(repr(float(v)) for v in signal.chirp(np.array(ts), f0, T, f1, method="linear", phi=-90)))
