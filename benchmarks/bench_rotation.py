"""Benchmark cases of the rotation family: rotate and transform, by one or by N rotations.

Each kernel's cases sit beside its pure-NumPy baseline, written for clarity, the way a
careful NumPy user would write it from docs/conventions.md's formulas, not for speed
(layout and shared pieces: benchmarks/numpy_helpers.py).
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import norm
from benchmarks.numpy_helpers import scalar_part, vector_part
from benchmarks.suite import Case, Rotation, npq, npq_peer, scipy_peer

try:
    from scipy.spatial.transform import RigidTransform  # SciPy >= 1.16
except ImportError:
    RigidTransform = None


def _scipy_rotate_translate(q, t, v):
    if RigidTransform is not None:
        return RigidTransform.from_components(t, Rotation.from_quat(q)).apply(v)
    return Rotation.from_quat(q).apply(v) + t


def _npq_rotate_each(q, v):
    # q v q* with each point as a pure quaternion: numpy-quaternion's way for N rotations
    # (rotate_vectors would rotate every point by every rotation).
    return npq.as_vector_part(q * npq.from_vector_part(v) * np.conjugate(q))


def rotate(q, v):
    """p' = q v q⁻¹ by the cross-product form: with q = [u, w] and s = 2 / N(q),
    t = s (u × v), v' = v + w t + u × t. The 1 / N(q) makes it the rotation of q / |q|;
    zero q (s = 0, as in the reference text's matrix conversion) leaves v unchanged."""
    u, w = vector_part(q), scalar_part(q)
    n = norm(q)[..., None]
    s = np.divide(2, n, out=np.zeros_like(n), where=n > 0)
    t = s * np.cross(u, v)
    return v + w * t + np.cross(u, t)


class RotateOneQ(Case):
    name, kernel, target = "rotate (one q)", "rotate", "memory"
    baseline = staticmethod(rotate)
    peers = (scipy_peer(lambda q, v: Rotation.from_quat(q).apply(v))
             + npq_peer(lambda q, v: npq.rotate_vectors(q, v), quaternion_result=False))

    def inputs(self, s):
        return s.one_quaternion(), s.points()


class RotateNQ(Case):
    name, kernel, target = "rotate (N q)", "rotate", "memory"
    baseline = staticmethod(rotate)
    peers = (scipy_peer(lambda q, v: Rotation.from_quat(q).apply(v))
             + npq_peer(_npq_rotate_each, quaternion_result=False))

    def inputs(self, s):
        return s.quaternions(), s.points()


def transform(q, translation, v):
    """The rigid transform: rotate, then translate."""
    return rotate(q, v) + translation


class TransformOnePose(Case):
    name, kernel, target = "transform (one pose)", "transform", "memory"
    baseline = staticmethod(transform)
    peers = (scipy_peer(_scipy_rotate_translate)
             + npq_peer(lambda q, t, v: npq.rotate_vectors(q, v) + t, quaternion_result=False))

    def inputs(self, s):
        return s.one_quaternion(), s.one_point(1), s.points()


class TransformNPoses(Case):
    name, kernel, target = "transform (N poses)", "transform", "memory"
    baseline = staticmethod(transform)
    peers = (scipy_peer(_scipy_rotate_translate)
             + npq_peer(lambda q, t, v: _npq_rotate_each(q, v) + t, quaternion_result=False))

    def inputs(self, s):
        return s.quaternions(), s.points(1), s.points()
