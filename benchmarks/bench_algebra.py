"""Benchmark cases of the algebra family: products, norms, distances, exp, log and power."""

from __future__ import annotations

import numpy as np

from benchmarks import baseline as B
from benchmarks.suite import Case, Rotation, npq_peer, scipy_peer


class Multiply(Case):
    name = kernel = "multiply"
    target = "memory"
    baseline = staticmethod(B.multiply)
    peers = (scipy_peer(lambda p, q: (Rotation.from_quat(p) * Rotation.from_quat(q)).as_quat())
             + npq_peer(lambda p, q: p * q, quaternion_args=(0, 1)))

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1)


class Conjugate(Case):
    name = kernel = "conjugate"
    target = "memory"
    baseline = staticmethod(B.conjugate)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).inv().as_quat()) + npq_peer(np.conjugate)

    def inputs(self, s):
        return (s.quaternions(),)


class Inverse(Case):
    name = kernel = "inverse"
    baseline = staticmethod(B.inverse)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).inv().as_quat()) + npq_peer(np.reciprocal)

    def inputs(self, s):
        return (s.quaternions(),)


class Normalize(Case):
    name = kernel = "normalize"
    target = "memory"
    baseline = staticmethod(B.normalize)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).as_quat()) + npq_peer(lambda q: q / np.abs(q))

    def inputs(self, s):
        return (s.general_quaternions(),)


class Canonical(Case):
    name = kernel = "canonical"
    baseline = staticmethod(B.canonical)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).as_quat(canonical=True))

    def inputs(self, s):
        return (s.quaternions(),)


class Norm(Case):
    name = kernel = "norm"
    baseline = staticmethod(B.norm)
    peers = npq_peer(lambda q: np.norm(q), quaternion_result=False)  # numpy-quaternion's ufunc

    def inputs(self, s):
        return (s.general_quaternions(),)


class Magnitude(Case):
    name = kernel = "magnitude"
    baseline = staticmethod(B.magnitude)
    peers = npq_peer(np.abs, quaternion_result=False)

    def inputs(self, s):
        return (s.general_quaternions(),)


class Dot(Case):
    name = kernel = "dot"
    baseline = staticmethod(B.dot)

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1)


class Similarity(Case):
    name = kernel = "similarity"
    baseline = staticmethod(B.similarity)

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1)


class AngularDistance(Case):
    name = kernel = "angular_distance"
    baseline = staticmethod(B.angular_distance)
    peers = scipy_peer(lambda p, q: (Rotation.from_quat(p).inv() * Rotation.from_quat(q)).magnitude())

    def inputs(self, s):
        return s.quaternions(0), s.quaternions(1)


class Exp(Case):
    name = kernel = "exp"
    target = "transcendental"
    baseline = staticmethod(B.exp)
    peers = npq_peer(np.exp)

    def inputs(self, s):
        return (s.general_quaternions(),)


class Log(Case):
    name = kernel = "log"
    target = "transcendental"
    baseline = staticmethod(B.log)
    peers = npq_peer(np.log)

    def inputs(self, s):
        return (s.general_quaternions(),)


class Power(Case):
    # SciPy has no per-element power (`r ** n` takes one exponent for all rotations).
    name = kernel = "power"
    target = "transcendental"
    baseline = staticmethod(B.power)
    peers = npq_peer(lambda q, t: np.power(q, t))

    def inputs(self, s):
        return s.quaternions(), s.uniform(0, 1)
