"""A pure-NumPy reference for every quatkit function, written for clarity, not speed.

Each function follows the formulas of docs/conventions.md directly (the
reference text's Hamilton product with its sign fixed, its robust matrix
conversion, ...), works on float64, and is vectorised over leading axes. It shares
no code with the C++ kernels, so agreeing with it means something.

Quaternions are ``[x, y, z, w]``: ``q[..., :3]`` is the vector part ``v``,
``q[..., 3]`` the scalar ``w``.
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_convert import to_matrix as baseline_to_matrix

__all__ = [
    "multiply",
    "conjugate",
    "inverse",
    "norm",
    "magnitude",
    "normalize",
    "dot",
    "similarity",
    "angular_distance",
    "canonical",
    "exp",
    "log",
    "power",
    "rotate",
    "to_matrix",
    "from_axis_angle",
    "to_axis_angle",
    "from_rotvec",
    "to_rotvec",
    "compose_poses",
    "invert_pose",
    "inverse_transform",
    "pose_to_matrix",
    "to_dual_quaternion",
    "from_dual_quaternion",
    "normalize_dual_quaternion",
    "pose_exp",
    "pose_log",
    "pose_power",
    "sclerp",
    "interpolate_poses",
]


def _f64(a):
    return np.asarray(a, dtype=np.float64)


def _split(q):
    q = _f64(q)
    return q[..., :3], q[..., 3]


def _join(v, w):
    v, w = np.broadcast_arrays(_f64(v), _f64(w)[..., None])
    return np.concatenate([v, w[..., :1]], axis=-1)


# --------------------------------------------------------------------- algebra


def multiply(p, q):
    """Hamilton product ``[v2, w2][v1, w1] = [v2×v1 + w2 v1 + w1 v2, w2 w1 − v2·v1]``."""
    v2, w2 = _split(p)
    v1, w1 = _split(q)
    v = np.cross(v2, v1) + w2[..., None] * v1 + w1[..., None] * v2
    w = w2 * w1 - np.sum(v2 * v1, axis=-1)
    return _join(v, w)


def conjugate(q):
    v, w = _split(q)
    return _join(-v, w)


def norm(q):
    """The reference text's norm: the sum of the four squares (no square root)."""
    return np.sum(_f64(q) ** 2, axis=-1)


def _scale(q):
    """max |component| (so that sums of squares of ``q / scale`` cannot overflow)."""
    return np.max(np.abs(_f64(q)), axis=-1)


def magnitude(q):
    q = _f64(q)
    s = _scale(q)
    s = np.where(s > 0, s, 1.0)
    return s * np.sqrt(norm(q / s[..., None]))


def inverse(q):
    """``conjugate(q) / norm(q)``, evaluated as ``conjugate(q / s) / norm(q / s) / s``."""
    q = _f64(q)
    s = _scale(q)[..., None]
    u = q / s
    return conjugate(u) / norm(u)[..., None] / s


def normalize(q):
    q = _f64(q)
    return q / magnitude(q)[..., None]


def dot(p, q):
    return np.sum(_f64(p) * _f64(q), axis=-1)


def similarity(p, q):
    return np.abs(dot(p, q)) / (magnitude(p) * magnitude(q))


def angular_distance(p, q):
    """Rotation angle between ``p`` and ``q``, from the 4-D angle between them.

    The unit quaternions ``p̂, q̂`` subtend a 4-D angle ``α = 2 atan2(|p̂ − q̂|, |p̂ + q̂|)``
    (accurate for tiny angles); the rotation taking one to the other turns by ``2α``,
    or by ``2(π − α)`` on the other sheet of the double cover: the smaller one.
    """
    pn, qn = normalize(p), normalize(q)
    alpha = 2 * np.arctan2(np.linalg.norm(pn - qn, axis=-1), np.linalg.norm(pn + qn, axis=-1))
    return 2 * np.minimum(alpha, np.pi - alpha)


def canonical(q):
    """``±q`` with the first non-zero of ``(w, x, y, z)`` positive (zero stays zero)."""
    q = _f64(q)
    order = q[..., [3, 0, 1, 2]]
    nonzero = order != 0
    first = np.argmax(nonzero, axis=-1)
    lead = np.take_along_axis(order, first[..., None], axis=-1)[..., 0]
    return np.where((lead < 0)[..., None], -q, q)


def _sin_over(theta):
    """sin(θ)/θ, with its limit 1 at θ = 0 (np.sinc is sin(πx)/(πx))."""
    return np.sinc(theta / np.pi)


def exp(q):
    """``exp([v, w]) = e^w [v sin|v| / |v|, cos|v|]``."""
    v, w = _split(q)
    theta = np.linalg.norm(v, axis=-1)
    ew = np.exp(w)
    return _join(v * (ew * _sin_over(theta))[..., None], ew * np.cos(theta))


def log(q):
    """``log(q) = [v/|v| · atan2(|v|, w), ln|q|]``; a negative real gives ``[π, 0, 0, ln a]``."""
    v, w = _split(q)
    s = np.linalg.norm(v, axis=-1)
    angle = np.arctan2(s, w)
    safe_s = np.where(s > 0, s, 1.0)
    vec = v * (angle / safe_s)[..., None]
    # A real quaternion has no axis: positive reals get 0, negative reals [π, 0, 0].
    negative_real = (s == 0) & (w < 0)
    vec = np.where(negative_real[..., None], [np.pi, 0.0, 0.0], vec)
    return _join(vec, np.log(magnitude(q)))


def power(q, t):
    return exp(_f64(t)[..., None] * log(q))


# -------------------------------------------------------------------- rotation


def rotate(q, v):
    """``q [v, 0] q⁻¹`` as two Hamilton products; the zero quaternion leaves v unchanged."""
    q, v = _f64(q), _f64(v)
    lead = np.broadcast_shapes(q.shape[:-1], v.shape[:-1])
    q = np.broadcast_to(q, lead + (4,))
    v = np.broadcast_to(v, lead + (3,))
    zero = np.all(q == 0, axis=-1)
    qs = np.where(zero[..., None], [0.0, 0.0, 0.0, 1.0], q)
    p = _join(v, np.zeros(lead))
    return multiply(multiply(qs, p), inverse(qs))[..., :3]


# ------------------------------------------------------------------ conversion


def to_matrix(q):
    """The reference text's conversion, ``s = 2 / N(q)`` (0 for the zero quaternion): the
    benchmark's baseline, on ``q`` first divided by its largest component (the result
    depends only on the direction of ``q``; this keeps ``N(q)`` finite for huge ``q``)."""
    q = _f64(q)
    m = _scale(q)[..., None]
    return baseline_to_matrix(np.where(m > 0, q / np.where(m > 0, m, 1.0), 0.0))


def _nonnegative_w(q):
    return np.where((q[..., 3] < 0)[..., None], -q, q)


def from_axis_angle(axis, angle):
    """``[u sin(θ/2), cos(θ/2)]`` for the unit ``u`` along ``axis``, w >= 0; zero axis: identity."""
    axis, angle = _f64(axis), _f64(angle)
    length = np.linalg.norm(axis, axis=-1)
    u = axis / np.where(length > 0, length, 1.0)[..., None]
    q = _join(u * np.sin(angle / 2)[..., None], np.cos(angle / 2))
    q = np.where((length > 0)[..., None], q, [0.0, 0.0, 0.0, 1.0])
    return _nonnegative_w(q)


def to_axis_angle(q):
    """Unit axis and angle in [0, π] of ``q / |q|``; no rotation reports ``(0, 0, 1), 0``."""
    q = _nonnegative_w(normalize(q))
    v, w = _split(q)
    s = np.linalg.norm(v, axis=-1)
    axis = np.where((s > 0)[..., None], v / np.where(s > 0, s, 1.0)[..., None], [0.0, 0.0, 1.0])
    return axis, 2 * np.arctan2(s, w)


def from_rotvec(r):
    r = _f64(r)
    return from_axis_angle(r, np.linalg.norm(r, axis=-1))


def to_rotvec(q):
    axis, angle = to_axis_angle(q)
    return axis * angle[..., None]


# ----------------------------------------------------------------------- poses
# A pose (q, t) acts as rotate(q, x) + t; a dual quaternion is [real | dual], the
# dual part ½ [t, 0] ⊗ q̂ (docs/conventions.md, "Poses").


def _real_or_identity(q):
    q = _f64(q)
    return np.where(np.all(q == 0, axis=-1)[..., None], [0.0, 0.0, 0.0, 1.0], q)


def compose_poses(q1, t1, q2, t2):
    """Pose 2, then pose 1: ``(q1 q2, rotate(q1, t2) + t1)``."""
    return multiply(q1, q2), rotate(q1, t2) + _f64(t1)


def invert_pose(q, t):
    """``(q̂*, −rotate(q̂*, t))``; the zero quaternion is the identity."""
    inverse_q = conjugate(normalize(_real_or_identity(q)))
    return inverse_q, -rotate(inverse_q, t)


def inverse_transform(q, t, v):
    """``rotate(q*, v − t)``."""
    return rotate(conjugate(q), _f64(v) - _f64(t))


def pose_to_matrix(q, t):
    """``[R t; 0 1]``."""
    r, t = to_matrix(q), _f64(t)
    lead = np.broadcast_shapes(r.shape[:-2], t.shape[:-1])
    m = np.zeros(lead + (4, 4))
    m[..., :3, :3], m[..., :3, 3], m[..., 3, 3] = r, t, 1.0
    return m


def to_dual_quaternion(q, t):
    """``[q̂ | ½ [t, 0] q̂]``; the zero quaternion is the identity."""
    r = normalize(_real_or_identity(q))
    t = _f64(t)
    return np.concatenate(np.broadcast_arrays(r, multiply(_join(t, np.zeros(t.shape[:-1])), r) / 2), axis=-1)


def normalize_dual_quaternion(dq):
    """SciPy's normalization: ``r = a / |a|``, ``d = b / |a| − (r · b / |a|) r``; a zero
    real part becomes the identity."""
    dq = _f64(dq)
    a, b = _real_or_identity(dq[..., :4]), dq[..., 4:]
    length = magnitude(a)[..., None]
    r, d = a / length, b / length
    return np.concatenate([r, d - dot(r, d)[..., None] * r], axis=-1)


def from_dual_quaternion(dq):
    """``(±r, 2 vec(d r*))`` of the normalized ``[r | d]``, ``w >= 0``."""
    n = normalize_dual_quaternion(dq)
    r, d = n[..., :4], n[..., 4:]
    return _nonnegative_w(r), 2 * multiply(d, conjugate(r))[..., :3]


# ------------------------------------------------------------ screw motions
# Exponential coordinates [ω, ρ]: exp is (exp ω, V ρ) with the 3 x 3 matrix
# V = I + a W + b W², W = [ω]×, and log its inverse (docs/conventions.md).


def _skew(w):
    w = _f64(w)
    zero = np.zeros(w.shape[:-1])
    x, y, z = w[..., 0], w[..., 1], w[..., 2]
    return np.stack([np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)], -2)


def _v_matrix(w):
    """V(ω) as a matrix: a = (1 − cos θ)/θ², b = (θ − sin θ)/θ³, their Taylor series
    (three terms) below θ = 0.01."""
    theta = np.linalg.norm(_f64(w), axis=-1)
    small = theta < 0.01
    th = np.where(small, 1.0, theta)
    t2 = theta * theta
    a = np.where(small, 1 / 2 - t2 / 24 + t2 * t2 / 720, (1 - np.cos(th)) / th**2)
    b = np.where(small, 1 / 6 - t2 / 120 + t2 * t2 / 5040, (th - np.sin(th)) / th**3)
    skew = _skew(w)
    return np.eye(3) + a[..., None, None] * skew + b[..., None, None] * (skew @ skew)


def pose_exp(xi):
    """``(from_rotvec(ω), V(ω) ρ)``."""
    xi = _f64(xi)
    w, rho = xi[..., :3], xi[..., 3:]
    return from_rotvec(w), (_v_matrix(w) @ rho[..., None])[..., 0]


def pose_log(q, t):
    """``[ω, V(ω)⁻¹ t]``, ω = to_rotvec(q), by a linear solve with V's matrix."""
    w = to_rotvec(_real_or_identity(q))
    t = np.broadcast_to(_f64(t), w.shape)
    return np.concatenate([w, np.linalg.solve(_v_matrix(w), t[..., None])[..., 0]], axis=-1)


def pose_power(q, t, n):
    """``pose_exp(n pose_log(q, t))``."""
    return pose_exp(_f64(n)[..., None] * pose_log(q, t))


def sclerp(q1, t1, q2, t2, s):
    """``pose1 ∘ pose_power(pose1⁻¹ ∘ pose2, s)``, ``q2`` flipped to ``q1``'s hemisphere."""
    p, r = normalize(_real_or_identity(q1)), normalize(_real_or_identity(q2))
    r = np.where((dot(p, r) < 0)[..., None], -r, r)
    qi, ti = invert_pose(p, t1)
    qm, tm = compose_poses(qi, ti, r, t2)
    qs, ts = pose_power(qm, tm, s)
    return compose_poses(p, t1, qs, ts)


def interpolate_poses(times, q_keys, t_keys, t, method="sclerp"):
    """A pose track by a search of its own: the keys' hemispheres made consistent, the
    segment i with times[i] <= t < times[i + 1] (np.searchsorted), then sclerp, or slerp
    with a linear translation, at u = (t − times[i]) / (times[i + 1] − times[i]); the
    end keys (unit rotation) outside, NaN for a NaN query."""
    times, q_keys, t_keys, t = _f64(times), normalize(q_keys), _f64(t_keys), _f64(t)
    for k in range(1, len(q_keys)):
        if dot(q_keys[k - 1], q_keys[k]) < 0:
            q_keys[k] = -q_keys[k]
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    u = (t - times[i]) / (times[i + 1] - times[i])
    q1, q2, t1, t2 = q_keys[i], q_keys[i + 1], t_keys[i], t_keys[i + 1]
    if method == "sclerp":
        q, tr = sclerp(q1, t1, q2, t2, u)
    else:
        q, tr = _slerp(q1, q2, u), t1 * (1 - u)[..., None] + t2 * u[..., None]
    first, last = t <= times[0], t >= times[-1]
    q = np.where(first[..., None], q_keys[0], np.where(last[..., None], q_keys[-1], q))
    tr = np.where(first[..., None], t_keys[0], np.where(last[..., None], t_keys[-1], tr))
    nan = np.isnan(t)[..., None]
    return np.where(nan, np.nan, q), np.where(nan, np.nan, tr)


def _slerp(p, q, u):
    """Slerp of unit p and q with p·q >= 0: sin((1 − u)Ω)/sin Ω p + sin(uΩ)/sin Ω q."""
    omega = np.arccos(np.clip(dot(p, q), -1.0, 1.0))
    s = np.sin(omega)
    safe = np.where(s > 1e-12, s, 1.0)
    a = np.where(s > 1e-12, np.sin((1 - u) * omega) / safe, 1 - u)
    b = np.where(s > 1e-12, np.sin(u * omega) / safe, u)
    return normalize(a[..., None] * p + b[..., None] * q)
