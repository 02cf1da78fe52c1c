"""Benchmark cases of reduction by symmetry groups: N rotations against the octahedral
group (24 elements) on the left, and on both sides (576 pairs per rotation).

The pure-NumPy baseline is the best NumPy version we could write (docs/conventions.md).
It uses Re(l ⊗ q ⊗ r) = Re(r ⊗ l ⊗ q) = conj(r ⊗ l) · q: each pair's score |w| is a 4-D
dot product with its candidate conj(r ⊗ l), and pairs of the same candidate up to sign
tie, so the candidates are made once per call and kept once each (the first pair, l
major, as np.argmax would pick among exact ties: 24 of the 576 for the octahedral group
on both sides). Then one matrix product scores a block of rotations against them,
np.argmax picks, and the chosen products are formed. The peer is SciPy's
Rotation.reduce, for the left group only: on both sides it holds arrays of L × N × R
doubles (4.6 GB at N = 10⁶), too much to time there.
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import multiply
from benchmarks.suite import Case, Rotation, scipy_peer

BLOCK = 65536


def candidates(left, right):
    """The distinct conj(r ⊗ l) up to sign (within 256 ε), each with its first pair (i, j)."""
    left = left / np.linalg.norm(left, axis=-1, keepdims=True)
    right = right / np.linalg.norm(right, axis=-1, keepdims=True)
    c = multiply(right[None, :], left[:, None]).reshape(-1, 4) * np.array([-1, -1, -1, 1], dtype=left.dtype)
    apart = np.minimum(np.abs(c[:, None] - c[None]).max(axis=-1), np.abs(c[:, None] + c[None]).max(axis=-1))
    earlier = np.tril(apart <= 256 * np.finfo(c.dtype).eps, k=-1).any(axis=-1)
    keep = np.flatnonzero(~earlier)
    i, j = np.divmod(keep, len(right))
    return c[keep], left[i], right[j]


def reduce(q, left, right):
    """Of l ⊗ q ⊗ r, l in left and r in right, the one of the largest |w|: the first pair
    in l-major order, as np.argmax picks it."""
    c, first_left, first_right = candidates(left, right)
    out = np.empty_like(q)
    for start in range(0, len(q), BLOCK):
        block = q[start : start + BLOCK]
        k = np.argmax(np.abs(block @ c.T), axis=-1)
        out[start : start + BLOCK] = multiply(multiply(first_left[k], block), first_right[k])
    return out


def _scipy_reduce(q, left, right):
    right = None if len(right) == 1 else Rotation.from_quat(right)
    return Rotation.from_quat(q).reduce(Rotation.from_quat(left), right).as_quat(canonical=False)


class _GroupInputs:
    """The inputs of both cases (a mixin: no case of its own)."""

    both_sides = False

    def inputs(self, s):
        """N unit quaternions; the octahedral group on the left, and on the right or the
        identity alone there."""
        from quatkit import rotation_group  # after Case.setup's check that quatkit has reduce

        group = rotation_group("O", dtype=s.dtype)
        right = group if self.both_sides else np.array([[0, 0, 0, 1]], dtype=s.dtype)
        return s.quaternions(), group, right


class ReduceLeft(_GroupInputs, Case):
    name, kernel = "reduce (octahedral, left)", "reduce"
    baseline = staticmethod(reduce)
    peers = scipy_peer(_scipy_reduce)


class ReduceBoth(_GroupInputs, Case):
    name, kernel = "reduce (octahedral, both sides)", "reduce"
    both_sides = True
    baseline = staticmethod(reduce)
