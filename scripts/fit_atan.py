"""Coefficients of the polynomial for atan(√x)/√x on 0 <= x <= 1 in cpp/quatkit/elementary.hpp.

Interpolation at Chebyshev nodes (close to the minimax polynomial), solved in 60-digit
arithmetic with mpmath, then rounded once to the target type; prints the C++ arrays
and the largest relative error of their evaluation as the kernels do it (polynomial),
in that type, over a grid.

    python scripts/fit_atan.py
"""

import mpmath as mp
import numpy as np

mp.mp.dps = 60


def atan_over_root(x):
    x = mp.mpf(x)
    return mp.mpf(1) if x == 0 else mp.atan(mp.sqrt(x)) / mp.sqrt(x)


def fit(terms):
    nodes = [(1 + mp.cos(mp.pi * (k + mp.mpf(1) / 2) / terms)) / 2 for k in range(terms)]
    vandermonde = mp.matrix([[x**j for j in range(terms)] for x in nodes])
    return list(mp.lu_solve(vandermonde, mp.matrix([atan_over_root(x) for x in nodes])))


def multiply_add(a, b, c):
    """a b + c rounded once to the type of a, as common.hpp's multiply_add (std::fma)."""
    dtype = type(a)
    with mp.workprec(np.finfo(dtype).nmant + 1):
        return dtype(mp.fadd(mp.fmul(a, b, exact=True), c))


def horner(coefficients, x):
    total = coefficients[-1]
    for c in reversed(coefficients[:-1]):
        total = multiply_add(x, total, c)
    return total


def estrin(coefficients, x):
    if len(coefficients) == 1:
        return coefficients[0]
    half, power = 1, x
    while 2 * half < len(coefficients):
        half, power = 2 * half, power * power
    return multiply_add(power, estrin(coefficients[half:], x), estrin(coefficients[:half], x))


def polynomial(coefficients, x, head=3):
    """As elementary.hpp's polynomial(): Horner's rule for the head, Estrin's scheme for the rest."""
    return horner(coefficients[:head] + [estrin(coefficients[head:], x)], x)


if __name__ == "__main__":
    for dtype, terms in [(np.float64, 21), (np.float32, 10)]:
        rounded = [dtype(float(c)) for c in fit(terms)]
        grid = np.linspace(0, 1, 20001, dtype=dtype)
        worst = max(abs(mp.mpf(float(polynomial(rounded, x))) / atan_over_root(float(x)) - 1) for x in grid)
        print(f"// {dtype.__name__}: {terms} terms, worst relative error {float(worst / np.finfo(dtype).eps):.2f} eps")
        print(", ".join(f"{float(c)!r}" for c in rounded))
