"""Benchmark cases of skinning: N vertices, K = 4 influences each, over a table of 64 bones.

Each case sits beside its pure-NumPy baseline, the best NumPy version we could write
(docs/conventions.md): the bone table prepared once (rotation matrices, or unit dual
quaternions), then one vectorised gather of the table by the (N, K) indices and einsum
blends over K, as a careful NumPy user skins a mesh. No peer has the function.
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import multiply
from benchmarks.bench_convert import to_matrix
from benchmarks.bench_rotation import rotate
from benchmarks.numpy_helpers import from_parts, scalar_part, vdot, vector_part
from benchmarks.suite import Case

BONES, INFLUENCES = 64, 4


def skin_linear(q, t, bones, weights, points):
    """Σ w_k (R_k p + t_k) / Σ w_k: the blended matrices Σ w_k R_k (N, 3, 3) and
    translations applied once; p where Σ w_k = 0."""
    total = weights.sum(axis=-1, keepdims=True)
    m = np.einsum("nk,nkij->nij", weights, to_matrix(q)[bones])
    u = np.einsum("nk,nki->ni", weights, t[bones])
    blended = (np.einsum("nij,nj->ni", m, points) + u) / np.where(total == 0, 1, total)
    return np.where(total == 0, points, blended)


def skin_dual_quaternion(q, t, bones, weights, points):
    """Dual-quaternion linear blending: the bones' unit dual quaternions [r | ½ [t, 0] ⊗ r],
    each weight negated where its bone's r is in the other hemisphere from the first
    bone's, summed over K; then the rotation of the normalized real part and the
    translation 2 vec(d ⊗ r*) / N(r) applied to p; p where Σ w_k = 0."""
    r = q / np.linalg.norm(q, axis=-1, keepdims=True)
    table = np.concatenate([r, 0.5 * multiply(from_parts(t, np.zeros((len(t), 1), t.dtype)), r)], axis=-1)
    g = table[bones]  # (N, K, 8)
    signed = np.where(vdot(g[..., :4], g[:, :1, :4])[..., 0] < 0, -weights, weights)
    blended = np.einsum("nk,nki->ni", signed, g)
    real, dual = blended[:, :4], blended[:, 4:]
    conj = from_parts(-vector_part(real), scalar_part(real))
    n = vdot(real, real)
    translation = 2 * vector_part(multiply(dual, conj)) / np.where(n == 0, 1, n)
    total = weights.sum(axis=-1, keepdims=True)
    return np.where(total == 0, points, rotate(real, points) + translation)


class _SkinInputs:
    """The inputs of both cases (a mixin: no case of its own)."""

    target = "skinning"

    def inputs(self, s):
        """A table of 64 bone poses; per vertex 4 bone indices, weights in [0, 1), a point."""
        table = np.resize(s.quaternions(), (BONES, 4)), np.resize(s.points(1), (BONES, 3))
        bones = s.array64("bone indices", 0, lambda rng, n: rng.integers(0, BONES, (n, INFLUENCES)).astype(float))
        weights = s.array("bone weights", 0, lambda rng, n: rng.uniform(0.0, 1.0, (n, INFLUENCES)))
        return table[0], table[1], bones.astype(np.intp), weights, s.points()


class SkinDualQuaternion(_SkinInputs, Case):
    name, kernel = "skin (dual quaternion, K = 4)", "skin"
    baseline = staticmethod(skin_dual_quaternion)


class SkinLinear(_SkinInputs, Case):
    name, kernel = "skin (linear, K = 4)", "skin_linear"
    baseline = staticmethod(skin_linear)
