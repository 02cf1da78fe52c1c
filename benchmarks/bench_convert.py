"""Benchmark cases of the conversions: matrices, axis-angle pairs and rotation vectors."""

from __future__ import annotations

import numpy as np

from benchmarks import baseline as B
from benchmarks.suite import Case, Rotation, npq, npq_peer, scipy_peer


def _axis_angle_of_rotvec(rotvec):
    angle = np.linalg.norm(rotvec, axis=-1)
    return rotvec / angle[..., None], angle


def _shorter_rotvec(r):
    """The same rotation with angle <= π: numpy-quaternion's 2 log q keeps q's sign and
    reaches 2π. Applied to its output for the comparison only (untimed)."""
    angle = np.linalg.norm(r, axis=-1, keepdims=True)
    return np.where(angle > np.pi, r * (1 - 2 * np.pi / np.where(angle > 0, angle, 1)), r)


class ToMatrix(Case):
    name = kernel = "to_matrix"
    target = "memory"
    baseline = staticmethod(B.to_matrix)
    peers = (scipy_peer(lambda q: Rotation.from_quat(q).as_matrix())
             + npq_peer(lambda q: npq.as_rotation_matrix(q), quaternion_result=False))

    def inputs(self, s):
        return (s.quaternions(),)


class FromMatrix(Case):
    name = kernel = "from_matrix"
    target, rotation_valued = "memory", True
    baseline = staticmethod(B.from_matrix)
    peers = (scipy_peer(lambda m: Rotation.from_matrix(m).as_quat())
             # nonorthogonal=False: numpy-quaternion's fast path, valid for these exact rotations
             + npq_peer(lambda m: npq.from_rotation_matrix(m, nonorthogonal=False), quaternion_args=()))

    def inputs(self, s):
        return (s.matrices(),)


class FromAxisAngle(Case):
    name = kernel = "from_axis_angle"
    target, rotation_valued = "memory", True
    baseline = staticmethod(B.from_axis_angle)
    peers = (scipy_peer(lambda axis, angle: Rotation.from_rotvec(axis * angle[..., None]).as_quat())
             + npq_peer(lambda axis, angle: npq.from_rotation_vector(axis * angle[..., None]), quaternion_args=()))

    def inputs(self, s):
        return s.unit_vectors(), s.uniform(-np.pi, np.pi)


class ToAxisAngle(Case):
    name = kernel = "to_axis_angle"
    target = "memory"
    baseline = staticmethod(B.to_axis_angle)
    peers = (scipy_peer(lambda q: _axis_angle_of_rotvec(Rotation.from_quat(q).as_rotvec()))
             + npq_peer(lambda q: _axis_angle_of_rotvec(npq.as_rotation_vector(q)), quaternion_result=False,
                        result=lambda out: _axis_angle_of_rotvec(_shorter_rotvec(out[0] * out[1][..., None]))))

    def inputs(self, s):
        return (s.quaternions(),)


class FromRotvec(Case):
    name = kernel = "from_rotvec"
    target, rotation_valued = "memory", True
    baseline = staticmethod(B.from_rotvec)
    peers = (scipy_peer(lambda r: Rotation.from_rotvec(r).as_quat())
             + npq_peer(lambda r: npq.from_rotation_vector(r), quaternion_args=()))

    def inputs(self, s):
        return (s.rotation_vectors(),)


class ToRotvec(Case):
    name = kernel = "to_rotvec"
    target = "memory"
    baseline = staticmethod(B.to_rotvec)
    peers = (scipy_peer(lambda q: Rotation.from_quat(q).as_rotvec())
             + npq_peer(lambda q: npq.as_rotation_vector(q), quaternion_result=False, result=_shorter_rotvec))

    def inputs(self, s):
        return (s.quaternions(),)
