"""Benchmark cases of the Euler angles: one of the 24 conventions, extrinsic xyz, stands
for all (one kernel template serves them); and of the Davenport angles, extrinsic, about
one set of axes for the whole batch.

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

from benchmarks.bench_algebra import conjugate, multiply, normalize
from benchmarks.bench_convert import from_matrix, to_matrix
from benchmarks.numpy_helpers import from_parts, with_nonnegative_w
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

    def facade(self, facade):
        return lambda angles: facade.from_euler(angles, "xyz")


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

    def facade(self, facade):
        return lambda q: facade.to_euler(q, "xyz")


def _davenport_axes(s):
    """One set of Davenport axes (rows): x, y and x turned by 1 rad about y, all three
    turned by a fixed rotation and scaled (so neither unit nor mutually perpendicular)."""
    def draw(rng, n):
        first, middle = np.array([1.0, 0, 0]), np.array([0.0, 1, 0])
        last = np.cos(1.0) * first - np.sin(1.0) * np.array([0.0, 0, 1])
        turn = to_matrix(_unit4(rng.standard_normal(4)))
        return np.stack([first, middle, last]) @ turn.T * np.array([[2.0], [0.5], [1.0]])
    return s.array("davenport axes", 0, draw, batch=False)


def _unit4(q):
    return q / np.linalg.norm(q)


def _unit_rows(axes):
    return axes / np.linalg.norm(axes, axis=-1, keepdims=True)


def _about(axis, angle):
    """Rotation by `angle` about the unit `axis`: [axis sin(θ/2), cos(θ/2)]."""
    half = np.asarray(angle)[..., None] / 2
    return from_parts(axis * np.sin(half), np.cos(half))


def from_davenport_extrinsic(angles, axes):
    """Unit quaternions (w >= 0) e3 e2 e1 of extrinsic Davenport angles about the rows of
    `axes` (normalized)."""
    angles = np.asarray(angles, dtype=np.float64)
    n = _unit_rows(np.asarray(axes, dtype=np.float64))
    e1, e2, e3 = (_about(n[..., i, :], angles[..., i]) for i in range(3))
    return with_nonnegative_w(multiply(e3, multiply(e2, e1)))


class FromDavenport(Case):
    name, kernel = "from_davenport (extrinsic)", "from_davenport_extrinsic"
    target, rotation_valued = "scipy", True
    baseline = staticmethod(from_davenport_extrinsic)
    peers = scipy_peer(lambda angles, axes: Rotation.from_davenport(axes, "extrinsic", angles).as_quat())

    def inputs(self, s):
        return s.euler_angles(), _davenport_axes(s)

    def facade(self, facade):
        return facade.from_davenport


def _wrap(angle):
    """The angle in (−π, π]."""
    return np.pi - np.mod(np.pi - angle, 2 * np.pi)


def to_davenport_extrinsic(q, axes):
    """Extrinsic Davenport angles about the rows of `axes` of the rotations q / |q|.

    The axes' frame: with φ the angle about n2 from n1 to n3, u = n1 where φ <= 0 and
    u = −n1 (angles about it negated, φ less π) otherwise; m takes x, y, z to u, n2,
    u × n2 and r turns u onto n3 about n2. Then m* r* q m is the proper x, y, x
    sequence (a3, a2 − φ, ±a1), read with the half-angle formulas; at gimbal lock
    (middle within 1e-7 of 0 or π) the third angle is 0.
    """
    q = normalize(np.asarray(q, dtype=np.float64))
    n1, n2, n3 = _unit_rows(np.asarray(axes, dtype=np.float64))
    phi = np.arctan2(np.cross(n1, n3) @ n2, n1 @ n3)
    sign = -1.0 if phi > 0 else 1.0
    phi = phi - np.pi if phi > 0 else phi
    u = sign * n1
    m = from_matrix(np.stack([u, n2, np.cross(u, n2)], axis=-1))
    r = _about(n2, phi)
    carried = multiply(conjugate(multiply(r, m)), multiply(q, m))
    x, y, z, w = np.moveaxis(carried, -1, 0)
    middle = 2 * np.arctan2(np.hypot(y, z), np.hypot(w, x))
    half_sum, half_difference = np.arctan2(x, w), np.arctan2(z, y)
    first, third = half_sum - half_difference, half_sum + half_difference
    at_zero, at_pi = middle < 1e-7, middle > np.pi - 1e-7
    first = np.where(at_zero, 2 * half_sum, np.where(at_pi, -2 * half_difference, first))
    third = np.where(at_zero | at_pi, 0.0, third)
    return np.stack([sign * _wrap(first), middle + phi, _wrap(third)], axis=-1)


class ToDavenport(Case):
    name, kernel = "to_davenport (extrinsic)", "to_davenport_extrinsic"
    target = "scipy"
    baseline = staticmethod(to_davenport_extrinsic)
    peers = scipy_peer(lambda q, axes: Rotation.from_quat(q).as_davenport(axes, "extrinsic"))

    def inputs(self, s):
        return s.quaternions(), _davenport_axes(s)
