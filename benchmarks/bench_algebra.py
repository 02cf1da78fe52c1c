"""Benchmark cases of the algebra family: products, norms, distances, exp, log and power.

Each case sits beside its pure-NumPy baseline, written for clarity, the way a careful
NumPy user would write it from docs/conventions.md's formulas, not for speed (layout and
shared pieces: benchmarks/numpy_helpers.py). The other families' baselines build on these.
"""

from __future__ import annotations

import numpy as np

from benchmarks.numpy_helpers import from_parts, scalar_part, sin_over, vdot, vector_part
from benchmarks.suite import Case, Rotation, npq_peer, scipy_peer


def multiply(p, q):
    """Hamilton product p ⊗ q = [p_w q_v + q_w p_v + p_v × q_v, p_w q_w − p_v·q_v]."""
    pv, pw = vector_part(p), scalar_part(p)
    qv, qw = vector_part(q), scalar_part(q)
    return from_parts(pw * qv + qw * pv + np.cross(pv, qv), pw * qw - vdot(pv, qv))


class Multiply(Case):
    name = kernel = "multiply"
    target = "memory"
    baseline = staticmethod(multiply)
    peers = (scipy_peer(lambda p, q: (Rotation.from_quat(p) * Rotation.from_quat(q)).as_quat())
             + npq_peer(lambda p, q: p * q, quaternion_args=(0, 1)))

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1)


def conjugate(q):
    return from_parts(-vector_part(q), scalar_part(q))


class Conjugate(Case):
    name = kernel = "conjugate"
    target = "memory"
    baseline = staticmethod(conjugate)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).inv().as_quat()) + npq_peer(np.conjugate)

    def inputs(self, s):
        return (s.quaternions(),)


def inverse(q):
    return conjugate(q) / norm(q)[..., None]


class Inverse(Case):
    name = kernel = "inverse"
    baseline = staticmethod(inverse)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).inv().as_quat()) + npq_peer(np.reciprocal)

    def inputs(self, s):
        return (s.quaternions(),)


def normalize(q):
    return q / magnitude(q)[..., None]


class Normalize(Case):
    name = kernel = "normalize"
    target = "memory"
    baseline = staticmethod(normalize)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).as_quat()) + npq_peer(lambda q: q / np.abs(q))

    def inputs(self, s):
        return (s.general_quaternions(),)


def canonical(q):
    """±q with the first non-zero of (w, x, y, z) positive."""
    x, y, z, w = np.moveaxis(q, -1, 0)
    lead = np.where(w != 0, w, np.where(x != 0, x, np.where(y != 0, y, z)))
    return np.where((lead < 0)[..., None], -q, q)


class Canonical(Case):
    name = kernel = "canonical"
    baseline = staticmethod(canonical)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).as_quat(canonical=True))

    def inputs(self, s):
        return (s.quaternions(),)


def norm(q):
    """Sum of squares x² + y² + z² + w², the reference text's norm."""
    return np.sum(q * q, axis=-1)


class Norm(Case):
    name = kernel = "norm"
    baseline = staticmethod(norm)
    peers = npq_peer(lambda q: np.norm(q), quaternion_result=False)  # numpy-quaternion's ufunc

    def inputs(self, s):
        return (s.general_quaternions(),)


def magnitude(q):
    return np.sqrt(norm(q))


class Magnitude(Case):
    name = kernel = "magnitude"
    baseline = staticmethod(magnitude)
    peers = npq_peer(np.abs, quaternion_result=False)

    def inputs(self, s):
        return (s.general_quaternions(),)


def dot(p, q):
    return np.sum(p * q, axis=-1)


class Dot(Case):
    name = kernel = "dot"
    baseline = staticmethod(dot)

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1)


def similarity(p, q):
    return np.abs(dot(p, q)) / (magnitude(p) * magnitude(q))


class Similarity(Case):
    name = kernel = "similarity"
    baseline = staticmethod(similarity)

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1)


def angular_distance(p, q):
    """Angle of the rotation r = p* ⊗ q taking p to q: 2 atan2(|r_v|, |r_w|), sign-blind."""
    r = multiply(conjugate(normalize(p)), normalize(q))
    return 2 * np.arctan2(np.linalg.norm(vector_part(r), axis=-1), np.abs(r[..., 3]))


class AngularDistance(Case):
    name = kernel = "angular_distance"
    baseline = staticmethod(angular_distance)
    peers = scipy_peer(lambda p, q: (Rotation.from_quat(p).inv() * Rotation.from_quat(q)).magnitude())

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1)


def exp(q):
    """exp([v, w]) = e^w [v sin|v| / |v|, cos|v|]."""
    v, w = vector_part(q), scalar_part(q)
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.exp(w) * from_parts(v * sin_over(angle), np.cos(angle))


def exp_lean(q):
    """e^w [v sin|v| / |v|, cos|v|], with no guard for v = 0."""
    v, w = q[..., :3], q[..., 3:]
    angle = np.sqrt(np.sum(v * v, axis=-1, keepdims=True))
    ew = np.exp(w)
    return np.concatenate([v * (ew * np.sin(angle) / angle), ew * np.cos(angle)], axis=-1)


class Exp(Case):
    name = kernel = "exp"
    target = "transcendental"
    baseline = staticmethod(exp)
    unit_baseline = staticmethod(exp_lean)
    peers = npq_peer(np.exp)

    def inputs(self, s):
        return (s.general_quaternions(),)


def log(q):
    """log(q) = [v / |v| · atan2(|v|, w), ln|q|], the principal branch.

    (A negative real quaternion has no preferred axis; random samples never hit it.)
    """
    v, w = vector_part(q), scalar_part(q)
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = np.arctan2(length, w)
    # angle / length; where |v| = 0 the vector part is zero anyway, so any factor works.
    scale = np.divide(angle, length, out=np.zeros_like(angle), where=length > 0)
    return from_parts(v * scale, np.log(magnitude(q))[..., None])


def log_lean(q):
    """[v atan2(|v|, w) / |v|, ln N(q) / 2], with no guard for v = 0 or for scale."""
    v, w = q[..., :3], q[..., 3:]
    n2 = np.sum(v * v, axis=-1, keepdims=True)
    length = np.sqrt(n2)
    return np.concatenate([v * (np.arctan2(length, w) / length), 0.5 * np.log(n2 + w * w)], axis=-1)


class Log(Case):
    name = kernel = "log"
    target = "transcendental"
    baseline = staticmethod(log)
    unit_baseline = staticmethod(log_lean)
    peers = npq_peer(np.log)

    def inputs(self, s):
        return (s.general_quaternions(),)


def power(q, t):
    """q^t = exp(t log q)."""
    return exp(log(q) * np.asarray(t)[..., None])


def power_lean(q, t):
    """For unit q = [sin θ u, cos θ]: q^t = [sin(tθ) u, cos(tθ)] = [v sin(tθ) / sin θ, cos(tθ)],
    θ = arccos w, sin θ = |v|."""
    v, w = q[..., :3], q[..., 3]
    theta = np.arccos(w)
    turn = np.asarray(t) * theta
    return np.concatenate([v * (np.sin(turn) / np.sin(theta))[..., None], np.cos(turn)[..., None]], axis=-1)


class Power(Case):
    # SciPy has no per-element power (`r ** n` takes one exponent for all rotations).
    name = kernel = "power"
    target = "transcendental"
    baseline = staticmethod(power)
    unit_baseline = staticmethod(power_lean)
    peers = npq_peer(lambda q, t: np.power(q, t))

    def inputs(self, s):
        return s.quaternions(), s.uniform(0, 1)
