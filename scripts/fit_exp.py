"""Coefficients of the polynomial for e^r on |r| <= ln(2)/2 in cpp/quatkit/elementary.hpp.

Interpolation at Chebyshev nodes (close to the minimax polynomial), solved in 60-digit
arithmetic with mpmath, then rounded once to the target type. Prints the C++ arrays and
the largest relative error, against mpmath, of e^w evaluated as exp_of_moderate does it
in that type: k = w / ln 2 rounded to the nearest integer, r = (w - k ln2_high) - k ln2_low,
the polynomial at r (polynomial(): Horner's rule for three terms, Estrin's scheme for the
rest) times 2^k; over a grid of the reduced range and one of the kernels' domain of w.

    python scripts/fit_exp.py
"""

import mpmath as mp
import numpy as np

from fit_atan import polynomial

mp.mp.dps = 60
HALF_LN2 = mp.log(2) / 2
# log_magnitude's two parts of ln 2 (cpp/quatkit/algebra.hpp): k ln2_high is exact for the k here.
LN2 = {np.float64: (6.93147180369123816490e-01, 1.90821492927058770002e-10),
       np.float32: (0.693145751953125, 1.428606765330187e-06)}
DOMAIN = {np.float64: 512.0, np.float32: 32.0}  # |w| of the fast path (algebra.hpp)


def fit(terms):
    nodes = [HALF_LN2 * mp.cos(mp.pi * (k + mp.mpf(1) / 2) / terms) for k in range(terms)]
    vandermonde = mp.matrix([[x**j for j in range(terms)] for x in nodes])
    return list(mp.lu_solve(vandermonde, mp.matrix([mp.exp(x) for x in nodes])))


def exp_as_kernel(w, coefficients, dtype):
    high, low = dtype(LN2[dtype][0]), dtype(LN2[dtype][1])
    k = dtype(np.rint(w * dtype(1 / np.log(2))))
    r = (w - k * high) - k * low
    return mp.ldexp(mp.mpf(float(polynomial(coefficients, r))), int(k)), r


if __name__ == "__main__":
    for dtype, terms in [(np.float64, 12), (np.float32, 7)]:
        rounded = [dtype(float(c)) for c in fit(terms)]
        print(f"// {dtype.__name__}: {terms} terms")
        print(", ".join(repr(float(c)) for c in rounded))
        eps = np.finfo(dtype).eps
        limit = DOMAIN[dtype]
        grids = {"|r| <= ln2/2": np.linspace(-0.35, 0.35, 20001, dtype=dtype),
                 f"|w| <= {limit:g}": np.linspace(-limit, limit, 20001, dtype=dtype)}
        for name, grid in grids.items():
            worst, widest = 0, 0
            for w in grid:
                value, r = exp_as_kernel(w, rounded, dtype)
                worst = max(worst, abs(value / mp.exp(mp.mpf(float(w))) - 1))
                widest = max(widest, abs(float(r)))
            print(f"//   {name}: worst relative error {float(worst / eps):.2f} eps (|r| up to {widest:.4f})")
