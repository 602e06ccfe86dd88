#!/usr/bin/python3
"""Prints the 256-layer ziggurat tables of the standard normal for sim/src/rng.cpp.

Marsaglia and Tsang (2000), "The Ziggurat Method for Generating Random
Variables": 256 layers of equal area V under f(x) = exp(-x^2/2), x >= 0; the
base layer is the strip [0, R] x [0, f(R)] plus the tail beyond R. R is solved
here (50 digits, mpmath) so that the recursion
    x[i+1] = f^-1(f(x[i]) + V / x[i])
closes exactly at the top (x[256] = 0, f = 1), then every x[i] and f(x[i]) is
rounded once to double. Output: C++ initialisers with hex floats (exact).
"""
import mpmath as mp

mp.mp.dps = 50
N = 256


def f(x):
    return mp.e ** (-x * x / 2)


def layers(r):
    v = r * f(r) + mp.sqrt(mp.pi / 2) * mp.erfc(r / mp.sqrt(2))
    x = [v / f(r), r]
    for _ in range(2, N):
        y = f(x[-1]) + v / x[-1]
        if y >= 1:
            return v, x, None  # closed too early: R too small
        x.append(mp.sqrt(-2 * mp.log(y)))
    # Top layer's area minus V: zero at the right R.
    return v, x, x[-1] * (1 - f(x[-1])) - v


lo, hi = mp.mpf("3.6"), mp.mpf("3.7")
for _ in range(200):
    mid = (lo + hi) / 2
    _, _, miss = layers(mid)
    if miss is None or miss < 0:  # R too small: V too large, the layers reach the top early
        lo = mid
    else:
        hi = mid
r = (lo + hi) / 2
v, x, miss = layers(r)
x.append(mp.mpf(0))
assert len(x) == N + 1 and abs(miss) < mp.mpf("1e-40"), miss


def hexes(values):
    out = []
    for i in range(0, len(values), 3):
        out.append("    " + ", ".join(float(t).hex() for t in values[i:i + 3]) + ",")
    return "\n".join(out)


print(f"// R = {mp.nstr(r, 20)}, V = {mp.nstr(v, 20)}")
print(f"constexpr double kZigR = {float(r).hex()};")
print("constexpr double kZigX[257] = {")
print(hexes(x))
print("};")
print("constexpr double kZigF[257] = {")
print(hexes([f(t) for t in x]))
print("};")
