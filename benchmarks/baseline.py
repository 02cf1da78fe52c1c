"""Straightforward pure-NumPy quaternion operations: the benchmark's baseline and its
correctness reference.

Written for clarity, the way a careful NumPy user would write them, not for speed.
Quaternions are the last axis, length 4, stored [x, y, z, w] (vector part first);
points are the last axis of length 3; matrices the last two axes (3, 3), acting on
column vectors. Every function broadcasts over leading axes. Formulas follow
docs/conventions.md and the reference text it names (the Quaternion article of the
comp.graphics.algorithms FAQ).
"""

from __future__ import annotations

import numpy as np

# --------------------------------------------------------------------------- helpers


def vector_part(q):
    return q[..., :3]


def scalar_part(q):
    """w, keeping a trailing axis of length 1 so it broadcasts against the vector part."""
    return q[..., 3:]


def from_parts(v, w):
    """[v, w] from a (..., 3) vector part and a (..., 1) scalar part, broadcast together."""
    lead = np.broadcast_shapes(np.shape(v)[:-1], np.shape(w)[:-1])
    return np.concatenate([np.broadcast_to(v, lead + (3,)), np.broadcast_to(w, lead + (1,))], axis=-1)


def vdot(a, b):
    """Dot product over the last axis, keeping it (length 1) for broadcasting."""
    return np.sum(a * b, axis=-1, keepdims=True)


def sin_over(x):
    """sin(x) / x, equal to 1 at x = 0 (np.sinc is sin(πx) / (πx))."""
    return np.sinc(x / np.pi)


def with_nonnegative_w(q):
    """The representative of ±q with w >= 0, what constructors return (docs/conventions.md)."""
    return np.where(scalar_part(q) < 0, -q, q)


# --------------------------------------------------------------------------- algebra


def multiply(p, q):
    """Hamilton product p ⊗ q = [p_w q_v + q_w p_v + p_v × q_v, p_w q_w − p_v·q_v]."""
    pv, pw = vector_part(p), scalar_part(p)
    qv, qw = vector_part(q), scalar_part(q)
    return from_parts(pw * qv + qw * pv + np.cross(pv, qv), pw * qw - vdot(pv, qv))


def conjugate(q):
    return from_parts(-vector_part(q), scalar_part(q))


def norm(q):
    """Sum of squares x² + y² + z² + w², the reference text's norm."""
    return np.sum(q * q, axis=-1)


def magnitude(q):
    return np.sqrt(norm(q))


def inverse(q):
    return conjugate(q) / norm(q)[..., None]


def normalize(q):
    return q / magnitude(q)[..., None]


def dot(p, q):
    return np.sum(p * q, axis=-1)


def similarity(p, q):
    return np.abs(dot(p, q)) / (magnitude(p) * magnitude(q))


def angular_distance(p, q):
    """Angle of the rotation r = p* ⊗ q taking p to q: 2 atan2(|r_v|, |r_w|), sign-blind."""
    r = multiply(conjugate(normalize(p)), normalize(q))
    return 2 * np.arctan2(np.linalg.norm(vector_part(r), axis=-1), np.abs(r[..., 3]))


def canonical(q):
    """±q with the first non-zero of (w, x, y, z) positive."""
    x, y, z, w = np.moveaxis(q, -1, 0)
    lead = np.where(w != 0, w, np.where(x != 0, x, np.where(y != 0, y, z)))
    return np.where((lead < 0)[..., None], -q, q)


def exp(q):
    """exp([v, w]) = e^w [v sin|v| / |v|, cos|v|]."""
    v, w = vector_part(q), scalar_part(q)
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.exp(w) * from_parts(v * sin_over(angle), np.cos(angle))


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


def power(q, t):
    """q^t = exp(t log q)."""
    return exp(log(q) * np.asarray(t)[..., None])


# --------------------------------------------------------------------------- rotation


def rotate(q, v):
    """p' = q v q⁻¹ by the cross-product form: with q = [u, w] and s = 2 / N(q),
    t = s (u × v), v' = v + w t + u × t. The 1 / N(q) makes it the rotation of q / |q|;
    zero q (s = 0, as in the reference text's matrix conversion) leaves v unchanged."""
    u, w = vector_part(q), scalar_part(q)
    n = norm(q)[..., None]
    s = np.divide(2, n, out=np.zeros_like(n), where=n > 0)
    t = s * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def transform(q, translation, v):
    """The rigid transform: rotate, then translate."""
    return rotate(q, v) + translation


# --------------------------------------------------------------------------- conversions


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


def from_axis_angle(axis, angle):
    """[u sin(θ/2), cos(θ/2)] with u = axis / |axis|; a zero axis gives the identity."""
    axis = np.asarray(axis)
    half = np.asarray(angle)[..., None] / 2
    length = np.linalg.norm(axis, axis=-1, keepdims=True)
    unit = np.divide(axis, length, out=np.zeros_like(axis), where=length > 0)
    # A zero axis has u = 0 and must still give w = 1 whatever the angle.
    w = np.where(length > 0, np.cos(half), 1)
    return with_nonnegative_w(from_parts(unit * np.sin(half), w))


def to_axis_angle(q):
    """(unit axis, angle in [0, π]) of the rotation q / |q|; the identity reports (0, 0, 1)."""
    q = with_nonnegative_w(normalize(q))
    v, w = vector_part(q), q[..., 3]
    length = np.linalg.norm(v, axis=-1)
    angle = 2 * np.arctan2(length, w)
    axis = np.divide(v, length[..., None], out=np.zeros_like(v), where=length[..., None] > 0)
    axis[length == 0] = [0, 0, 1]
    return axis, angle


def from_rotvec(r):
    """r = θ u → [u sin(θ/2), cos(θ/2)], θ = |r|; sin(θ/2) / θ stays finite at θ = 0."""
    theta = np.linalg.norm(r, axis=-1, keepdims=True)
    return with_nonnegative_w(from_parts(r * (0.5 * sin_over(theta / 2)), np.cos(theta / 2)))


def to_rotvec(q):
    """θ u with θ = 2 atan2(|v|, w) in [0, π] (on the w >= 0 sign of q / |q|)."""
    q = with_nonnegative_w(normalize(q))
    v, w = vector_part(q), scalar_part(q)
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2 * np.arctan2(length, w)
    return v * np.divide(angle, length, out=np.zeros_like(angle), where=length > 0)


# --------------------------------------------------------------------------- interpolation


def slerp_no_flip(p, q, t):
    """Shoemake's Slerp(p, q; t) = p sin((1−t)Ω)/sin Ω + q sin(tΩ)/sin Ω, cos Ω = p·q, on
    the arc as given (no hemisphere flip); normalized lerp where sin Ω is too small."""
    t = np.asarray(t)[..., None]
    cos_omega = np.clip(vdot(p, q), -1, 1)
    omega = np.arccos(cos_omega)
    sin_omega = np.sin(omega)
    tiny = sin_omega < 1e-6
    safe = np.where(tiny, 1, sin_omega)
    arc = (np.sin((1 - t) * omega) * p + np.sin(t * omega) * q) / safe
    return np.where(tiny, normalize((1 - t) * p + t * q), arc)


def slerp(p, q, t):
    """Slerp on the shorter arc: inputs normalized, q negated where p·q < 0."""
    p, q = normalize(p), normalize(q)
    q = np.where(vdot(p, q) < 0, -q, q)
    return slerp_no_flip(p, q, t)


def squad(q1, a1, b2, q2, t):
    """Squad(q1, a1, b2, q2; t) = Slerp*(Slerp*(q1, q2; t), Slerp*(a1, b2; t); 2t(1−t)),
    Slerp* never flipping hemispheres (Shoemake's definition)."""
    q1, a1, b2, q2 = (normalize(x) for x in (q1, a1, b2, q2))
    t = np.asarray(t)
    return slerp_no_flip(slerp_no_flip(q1, q2, t), slerp_no_flip(a1, b2, t), 2 * t * (1 - t))
