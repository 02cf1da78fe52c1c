"""Benchmark cases of the conversions: matrices, axis-angle pairs, rotation vectors and
modified Rodrigues parameters.

Each case sits beside its pure-NumPy baseline, written for clarity, the way a careful
NumPy user would write it from docs/conventions.md's formulas, not for speed (layout and
shared pieces: benchmarks/numpy_helpers.py).
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import normalize
from benchmarks.numpy_helpers import from_parts, scalar_part, sin_over, vdot, vector_part, with_nonnegative_w
from benchmarks.suite import Case, Rotation, npq, npq_peer, scipy_peer


def _axis_angle_of_rotvec(rotvec):
    angle = np.linalg.norm(rotvec, axis=-1)
    return rotvec / angle[..., None], angle


def _shorter_rotvec(r):
    """The same rotation with angle <= π: numpy-quaternion's 2 log q keeps q's sign and
    reaches 2π. Applied to its output for the comparison only (untimed)."""
    angle = np.linalg.norm(r, axis=-1, keepdims=True)
    return np.where(angle > np.pi, r * (1 - 2 * np.pi / np.where(angle > 0, angle, 1)), r)


def to_matrix(q):
    """The reference text's conversion, with s = 2 / N(q) (0 when N(q) = 0): the rotation
    matrix of q / |q| for any non-zero q, the identity for zero."""
    x, y, z, w = np.moveaxis(q, -1, 0)
    n = x * x + y * y + z * z + w * w
    s = np.divide(2, n, out=np.zeros_like(n), where=n > 0)
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz = w * xs, w * ys, w * zs
    xx, xy, xz = x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    rows = [
        [1 - (yy + zz), xy - wz, xz + wy],
        [xy + wz, 1 - (xx + zz), yz - wx],
        [xz - wy, yz + wx, 1 - (xx + yy)],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)


class ToMatrix(Case):
    name = kernel = "to_matrix"
    target = "memory"
    baseline = staticmethod(to_matrix)
    peers = (scipy_peer(lambda q: Rotation.from_quat(q).as_matrix())
             + npq_peer(lambda q: npq.as_rotation_matrix(q), quaternion_result=False))

    def inputs(self, s):
        return (s.quaternions(),)


def from_matrix(m):
    """Shoemake's method: take the square root of the largest of 1 + trace and
    1 + 2 m_ii − trace (never below 1/4 for a rotation, so the divisions that recover
    the other three components stay accurate). Vectorised by computing each of the
    four branches on the elements that select it. Returns the unit quaternion, w >= 0."""
    m = np.asarray(m)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    trace = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    # 0 when 1 + trace is the largest (w dominant), else 1 + i for the largest m_ii;
    # argmax takes the first maximum, so ties go to the trace branch as in Shoemake.
    branch = np.argmax(np.stack([trace, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=-1), axis=-1)
    q = np.empty((m.shape[0], 4), dtype=m.dtype)

    sel = branch == 0
    a = m[sel]
    s = 2 * np.sqrt(1 + trace[sel])  # 4|w|
    q[sel, 0] = (a[:, 2, 1] - a[:, 1, 2]) / s
    q[sel, 1] = (a[:, 0, 2] - a[:, 2, 0]) / s
    q[sel, 2] = (a[:, 1, 0] - a[:, 0, 1]) / s
    q[sel, 3] = s / 4

    for i in range(3):
        j, k = (i + 1) % 3, (i + 2) % 3  # (i, j, k) a cyclic permutation of (0, 1, 2)
        sel = branch == i + 1
        a = m[sel]
        s = 2 * np.sqrt(1 + a[:, i, i] - a[:, j, j] - a[:, k, k])  # 4|q_i|
        q[sel, i] = s / 4
        q[sel, j] = (a[:, j, i] + a[:, i, j]) / s
        q[sel, k] = (a[:, k, i] + a[:, i, k]) / s
        q[sel, 3] = (a[:, k, j] - a[:, j, k]) / s

    return with_nonnegative_w(normalize(q)).reshape(shape + (4,))


def _rotation_matrices(s):
    """Rotation matrices of unit quaternions (via the baseline, so quatkit is not
    feeding itself)."""
    return s.array("matrices", 0, lambda rng, n: to_matrix(normalize(rng.standard_normal((n, 4)))))


class FromMatrix(Case):
    name = kernel = "from_matrix"
    target, rotation_valued = "memory", True
    baseline = staticmethod(from_matrix)
    peers = (scipy_peer(lambda m: Rotation.from_matrix(m).as_quat())
             # nonorthogonal=False: numpy-quaternion's fast path, valid for these exact rotations
             + npq_peer(lambda m: npq.from_rotation_matrix(m, nonorthogonal=False), quaternion_args=()))

    def inputs(self, s):
        return (_rotation_matrices(s),)


def from_axis_angle(axis, angle):
    """[u sin(θ/2), cos(θ/2)] with u = axis / |axis|; a zero axis gives the identity."""
    axis = np.asarray(axis)
    half = np.asarray(angle)[..., None] / 2
    length = np.linalg.norm(axis, axis=-1, keepdims=True)
    unit = np.divide(axis, length, out=np.zeros_like(axis), where=length > 0)
    # A zero axis has u = 0 and must still give w = 1 whatever the angle.
    w = np.where(length > 0, np.cos(half), 1)
    return with_nonnegative_w(from_parts(unit * np.sin(half), w))


class FromAxisAngle(Case):
    name = kernel = "from_axis_angle"
    target, rotation_valued = "memory", True
    baseline = staticmethod(from_axis_angle)
    peers = (scipy_peer(lambda axis, angle: Rotation.from_rotvec(axis * angle[..., None]).as_quat())
             + npq_peer(lambda axis, angle: npq.from_rotation_vector(axis * angle[..., None]), quaternion_args=()))

    def inputs(self, s):
        return s.unit_vectors(), s.uniform(-np.pi, np.pi)


def to_axis_angle(q):
    """(unit axis, angle in [0, π]) of the rotation q / |q|; the identity reports (0, 0, 1)."""
    q = with_nonnegative_w(normalize(q))
    v, w = vector_part(q), q[..., 3]
    length = np.linalg.norm(v, axis=-1)
    angle = 2 * np.arctan2(length, w)
    axis = np.divide(v, length[..., None], out=np.zeros_like(v), where=length[..., None] > 0)
    axis[length == 0] = [0, 0, 1]
    return axis, angle


class ToAxisAngle(Case):
    name = kernel = "to_axis_angle"
    target = "memory"
    baseline = staticmethod(to_axis_angle)
    peers = (scipy_peer(lambda q: _axis_angle_of_rotvec(Rotation.from_quat(q).as_rotvec()))
             + npq_peer(lambda q: _axis_angle_of_rotvec(npq.as_rotation_vector(q)), quaternion_result=False,
                        result=lambda out: _axis_angle_of_rotvec(_shorter_rotvec(out[0] * out[1][..., None]))))

    def inputs(self, s):
        return (s.quaternions(),)


def from_rotvec(r):
    """r = θ u → [u sin(θ/2), cos(θ/2)], θ = |r|; sin(θ/2) / θ stays finite at θ = 0."""
    theta = np.linalg.norm(r, axis=-1, keepdims=True)
    return with_nonnegative_w(from_parts(r * (0.5 * sin_over(theta / 2)), np.cos(theta / 2)))


class FromRotvec(Case):
    name = kernel = "from_rotvec"
    target, rotation_valued = "memory", True
    baseline = staticmethod(from_rotvec)
    peers = (scipy_peer(lambda r: Rotation.from_rotvec(r).as_quat())
             + npq_peer(lambda r: npq.from_rotation_vector(r), quaternion_args=()))

    def inputs(self, s):
        return (s.rotation_vectors(),)


def to_rotvec(q):
    """θ u with θ = 2 atan2(|v|, w) in [0, π] (on the w >= 0 sign of q / |q|)."""
    q = with_nonnegative_w(normalize(q))
    v, w = vector_part(q), scalar_part(q)
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2 * np.arctan2(length, w)
    return v * np.divide(angle, length, out=np.zeros_like(angle), where=length > 0)


class ToRotvec(Case):
    name = kernel = "to_rotvec"
    target = "memory"
    baseline = staticmethod(to_rotvec)
    peers = (scipy_peer(lambda q: Rotation.from_quat(q).as_rotvec())
             + npq_peer(lambda q: npq.as_rotation_vector(q), quaternion_result=False, result=_shorter_rotvec))

    def inputs(self, s):
        return (s.quaternions(),)


def from_mrp(p):
    """[2p, 1 − |p|²] / (1 + |p|²): the quaternion of modified Rodrigues parameters
    (w < 0 where |p| > 1, as SciPy)."""
    t2 = vdot(p, p)
    return from_parts(2 * p, 1 - t2) / (1 + t2)


class FromMrp(Case):
    name = kernel = "from_mrp"
    target = "scipy"
    baseline = staticmethod(from_mrp)
    peers = scipy_peer(lambda p: Rotation.from_mrp(p).as_quat())

    def inputs(self, s):
        return (s.rotation_vectors(),)


def to_mrp(q):
    """v / (1 + w) of q / |q| on the sign with w >= 0: the parameters with |p| <= 1."""
    q = with_nonnegative_w(normalize(q))
    return vector_part(q) / (1 + scalar_part(q))


class ToMrp(Case):
    name = kernel = "to_mrp"
    target = "scipy"
    baseline = staticmethod(to_mrp)
    peers = scipy_peer(lambda q: Rotation.from_quat(q).as_mrp())

    def inputs(self, s):
        return (s.quaternions(),)
