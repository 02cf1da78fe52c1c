"""Benchmark cases of the Euler angles: one of the 24 conventions, extrinsic xyz, stands
for all (one kernel template serves them).

Each case sits beside its pure-NumPy baseline for that convention: extrinsic ``xyz``
(SciPy's "xyz", roll-pitch-yaw about the fixed axes), ``R = Rz(yaw) Ry(pitch) Rx(roll)``.
The baselines are written for clarity, the way a careful NumPy user would write them from
docs/conventions.md's formulas, not for speed: the quaternion as a product of the three
elemental rotations, and the angles read off the rotation matrix (the textbook route,
which loses accuracy next to gimbal lock where the direct quaternion method does not).
Same arguments as the raw ufuncs ``quatkit.ufuncs.from_euler_xyz_extrinsic`` /
``to_euler_xyz_extrinsic``; both compute in float64 whatever they are given (layout and
shared pieces: benchmarks/numpy_helpers.py).
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import multiply
from benchmarks.bench_convert import to_matrix
from benchmarks.suite import Case, Rotation, scipy_peer


def _elemental(angle, axis):
    """Rotation by `angle` about coordinate axis `axis` (0, 1, 2): [sin(θ/2) e_axis, cos(θ/2)]."""
    q = np.zeros(np.shape(angle) + (4,))
    q[..., axis] = np.sin(angle / 2)
    q[..., 3] = np.cos(angle / 2)
    return q


def from_euler_xyz(angles):
    """Unit quaternions (w >= 0) of extrinsic xyz angles (roll, pitch, yaw), radians."""
    angles = np.asarray(angles, dtype=np.float64)
    roll, pitch, yaw = angles[..., 0], angles[..., 1], angles[..., 2]
    # Extrinsic: roll about the fixed x first, so it is the rightmost factor.
    q = multiply(_elemental(yaw, 2), multiply(_elemental(pitch, 1), _elemental(roll, 0)))
    return np.where(q[..., 3:] < 0, -q, q)


class FromEuler(Case):
    name, kernel = "from_euler (xyz)", "from_euler_xyz_extrinsic"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(from_euler_xyz)
    peers = scipy_peer(lambda angles: Rotation.from_euler("xyz", angles).as_quat())

    def inputs(self, s):
        return (s.euler_angles(),)


def to_euler_xyz(q):
    """Extrinsic xyz angles (roll, pitch, yaw) of the rotations q / |q|, via the matrix.

    From ``R = Rz(yaw) Ry(pitch) Rx(roll)``: ``R[2, 0] = -sin(pitch)``,
    ``R[2, 1:] ∝ (sin roll, cos roll)`` and ``R[:2, 0] ∝ (cos yaw, sin yaw)``, both
    scaled by ``cos(pitch)``. At gimbal lock (``cos(pitch)`` below 1e-7 here) only
    roll ∓ yaw is defined: yaw is set to 0 and roll read off ``R[0, 1]``, ``R[1, 1]``.
    """
    m = to_matrix(np.asarray(q, dtype=np.float64))
    pitch = np.arcsin(np.clip(-m[..., 2, 0], -1.0, 1.0))
    roll = np.arctan2(m[..., 2, 1], m[..., 2, 2])
    yaw = np.arctan2(m[..., 1, 0], m[..., 0, 0])
    locked = np.hypot(m[..., 2, 1], m[..., 2, 2]) < 1e-7
    # At pitch = ±π/2, R = Ry(±π/2) Rx(roll ∓ yaw): R[0, 1] = ±sin, R[1, 1] = cos.
    locked_roll = np.arctan2(-np.sign(m[..., 2, 0]) * m[..., 0, 1], m[..., 1, 1])
    roll = np.where(locked, locked_roll, roll)
    yaw = np.where(locked, 0.0, yaw)
    return np.stack([roll, pitch, yaw], axis=-1)


class ToEuler(Case):
    name, kernel = "to_euler (xyz)", "to_euler_xyz_extrinsic"
    target = "transcendental"
    baseline = staticmethod(to_euler_xyz)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).as_euler("xyz"))

    def inputs(self, s):
        return (s.quaternions(),)
