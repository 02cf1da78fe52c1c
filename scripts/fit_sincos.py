"""Coefficients of the polynomials for sin(h)/h and cos(h) in y = h², 0 <= y <= (π/2)², in
cpp/quatkit/elementary.hpp (sinc_cos_of_square).

Interpolation at Chebyshev nodes (close to the minimax polynomial), solved in 60-digit
arithmetic with mpmath, then rounded once to the target type. Prints the C++ arrays, the
largest errors of their evaluation as the kernels do it (polynomial(): Horner's rule for
three terms, Estrin's scheme for the rest) over a grid of y, sin(h)/h relative and
cos(h) absolute, and those of sinc_cos_of_square itself (its one or two double-angle
steps) against sin θ / θ and cos θ over a grid of θ in [0, √39], both absolute.

    python scripts/fit_sincos.py
"""

import mpmath as mp
import numpy as np

from fit_atan import multiply_add, polynomial

mp.mp.dps = 60
TOP = (mp.pi / 2) ** 2
TERMS = {np.float64: (9, 9), np.float32: (5, 6)}  # sin(h)/h, cos(h)


def sinc_of_square(y):
    h = mp.sqrt(mp.mpf(y))
    return mp.mpf(1) if h == 0 else mp.sin(h) / h


def cos_of_square(y):
    return mp.cos(mp.sqrt(mp.mpf(y)))


def fit(f, terms):
    nodes = [TOP * (1 + mp.cos(mp.pi * (k + mp.mpf(1) / 2) / terms)) / 2 for k in range(terms)]
    vandermonde = mp.matrix([[x**j for j in range(terms)] for x in nodes])
    return list(mp.lu_solve(vandermonde, mp.matrix([f(x) for x in nodes])))


def zero_below_rounding(x, dtype):
    return dtype(0) if x < dtype(2.0 ** -(np.finfo(dtype).nmant + 1)) else x


def sinc_cos_as_kernel(x, sinc_c, cos_c, dtype):
    """As elementary.hpp's sinc_cos_of_square, in dtype."""
    x = zero_below_rounding(x, dtype)
    quarter = x >= dtype(9.86)
    y = x * (dtype(0.0625) if quarter else dtype(0.25))
    s, c = polynomial(sinc_c, y), polynomial(cos_c, y)
    sinc_2h, cos_2h = s * c, multiply_add(-(y * s), s, c * c)
    if not quarter:
        return sinc_2h, cos_2h
    return sinc_2h * cos_2h, multiply_add(-(dtype(4) * y * sinc_2h), sinc_2h, cos_2h * cos_2h)


if __name__ == "__main__":
    for dtype, (sinc_terms, cos_terms) in TERMS.items():
        eps = np.finfo(dtype).eps
        sinc_c = [dtype(float(c)) for c in fit(sinc_of_square, sinc_terms)]
        cos_c = [dtype(float(c)) for c in fit(cos_of_square, cos_terms)]
        print(f"// {dtype.__name__}: sin(h)/h {sinc_terms} terms, cos(h) {cos_terms} terms")
        print(", ".join(repr(float(c)) for c in sinc_c))
        print(", ".join(repr(float(c)) for c in cos_c))
        grid = np.linspace(0, float(TOP), 20001).astype(dtype)
        grid = grid[grid <= dtype(float(TOP))]
        s_err = max(abs(mp.mpf(float(polynomial(sinc_c, y))) / sinc_of_square(float(y)) - 1) for y in grid)
        c_err = max(abs(mp.mpf(float(polynomial(cos_c, y))) - cos_of_square(float(y))) for y in grid)
        print(f"//   y in [0, (π/2)²]: sin(h)/h within {float(s_err / eps):.2f} eps (relative), cos(h) {float(c_err / eps):.2f} eps")
        worst_s = worst_c = 0
        for theta in np.linspace(0, np.sqrt(39.0), 20001):
            x = dtype(theta) * dtype(theta)
            t = mp.sqrt(mp.mpf(float(x)))
            s, c = sinc_cos_as_kernel(x, sinc_c, cos_c, dtype)
            worst_s = max(worst_s, abs(mp.mpf(float(s)) - (mp.sin(t) / t if t else 1)) * t)
            worst_c = max(worst_c, abs(mp.mpf(float(c)) - mp.cos(t)))
        print(f"//   θ in [0, √39]: θ (sin θ / θ) within {float(worst_s / eps):.2f} eps, cos θ {float(worst_c / eps):.2f} eps")
