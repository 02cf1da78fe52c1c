"""Coefficients of the polynomial for 2 atanh(√z)/√z on 0 <= z <= ((√2 - 1)/(√2 + 1))² in
cpp/quatkit/elementary.hpp: ln m = 2 atanh(s) = s A(s²) for s = (m - 1)/(m + 1), m in
[√2/2, √2).

Interpolation at Chebyshev nodes (close to the minimax polynomial), solved in 60-digit
arithmetic with mpmath, then rounded once to the target type. Prints the C++ arrays and
the largest errors, against mpmath, of ln x evaluated as log_of_normal does it in that
type: x = 2^k m with m in [√2/2, √2) from the bits, f = m - 1 (exact), s = f / (2 + f),
ln x = k ln2_high + (k ln2_low + s A(s²)); relative over a grid of m, absolute over
one of x from 2^-20 to 2^20.

    python scripts/fit_log.py
"""

import mpmath as mp
import numpy as np

from fit_atan import polynomial
from fit_exp import LN2

mp.mp.dps = 60
S_MAX = (mp.sqrt(2) - 1) / (mp.sqrt(2) + 1)


def doubled_atanh_over_root(z):
    z = mp.mpf(z)
    return mp.mpf(2) if z == 0 else 2 * mp.atanh(mp.sqrt(z)) / mp.sqrt(z)


def fit(terms):
    top = S_MAX**2
    nodes = [top * (1 + mp.cos(mp.pi * (k + mp.mpf(1) / 2) / terms)) / 2 for k in range(terms)]
    vandermonde = mp.matrix([[x**j for j in range(terms)] for x in nodes])
    return list(mp.lu_solve(vandermonde, mp.matrix([doubled_atanh_over_root(x) for x in nodes])))


def log_as_kernel(x, coefficients, dtype):
    m, e = np.frexp(x)  # x = m 2^e, m in [1/2, 1)
    if m < np.sqrt(dtype(0.5)):  # to [√2/2, √2), as the bits give it
        m, e = m * 2, e - 1
    m, k = dtype(m), dtype(e)
    f = m - dtype(1)
    s = f / (dtype(2) + f)
    high, low = dtype(LN2[dtype][0]), dtype(LN2[dtype][1])
    return k * high + (k * low + s * polynomial(coefficients, s * s))


if __name__ == "__main__":
    for dtype, terms in [(np.float64, 8), (np.float32, 5)]:
        rounded = [dtype(float(c)) for c in fit(terms)]
        print(f"// {dtype.__name__}: {terms} terms")
        print(", ".join(repr(float(c)) for c in rounded))
        eps = np.finfo(dtype).eps
        grid = np.linspace(np.sqrt(0.5), np.sqrt(2), 20001).astype(dtype)
        worst = max(abs(mp.mpf(float(log_as_kernel(m, rounded, dtype))) / mp.log(mp.mpf(float(m))) - 1)
                    for m in grid if m != 1)
        print(f"//   m in [√2/2, √2): worst relative error {float(worst / eps):.2f} eps")
        grid = np.geomspace(2.0**-20, 2.0**20, 20001).astype(dtype)
        worst = max(abs(mp.mpf(float(log_as_kernel(x, rounded, dtype))) - mp.log(mp.mpf(float(x)))) for x in grid)
        print(f"//   x in [2^-20, 2^20]: worst absolute error {float(worst / eps):.2f} eps")
