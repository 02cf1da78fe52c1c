"""Samplers and pure-NumPy references for the interpolation and motion tests.

Written from the formulas (docs/conventions.md, the reference text, Shoemake, Markley),
in float64, vectorised over leading axes, and sharing no code with the C++ kernels,
so agreeing with them means something. Quaternions are ``[x, y, z, w]``.
"""

from __future__ import annotations

import numpy as np

# ------------------------------------------------------------------ samplers


def unit_quats(rng: np.random.Generator, shape) -> np.ndarray:
    """Uniform unit quaternions (normalized 4-D Gaussians), both signs of w."""
    shape = (shape,) if isinstance(shape, int) else tuple(shape)
    q = rng.standard_normal(shape + (4,))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def random_signs(rng: np.random.Generator, q: np.ndarray) -> np.ndarray:
    """Each quaternion of q negated or not at random (the same rotations)."""
    return q * rng.choice([-1.0, 1.0], size=q.shape[:-1] + (1,))


def unit_vectors(rng: np.random.Generator, shape) -> np.ndarray:
    shape = (shape,) if isinstance(shape, int) else tuple(shape)
    v = rng.standard_normal(shape + (3,))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


# ------------------------------------------------------------------- algebra


def multiply(p, q):
    """Hamilton product [p_w q_v + q_w p_v + p_v × q_v, p_w q_w − p_v·q_v]."""
    p, q = np.broadcast_arrays(np.asarray(p, float), np.asarray(q, float))
    pv, pw, qv, qw = p[..., :3], p[..., 3:], q[..., :3], q[..., 3:]
    return np.concatenate([pw * qv + qw * pv + np.cross(pv, qv), pw * qw - np.sum(pv * qv, -1, keepdims=True)], -1)


def conjugate(q):
    q = np.asarray(q, float)
    return np.concatenate([-q[..., :3], q[..., 3:]], -1)


def normalize(q):
    q = np.asarray(q, float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def log_unit(q):
    """Vector part of log q for unit q: axis · atan2(|v|, w)."""
    v, w = q[..., :3], q[..., 3]
    s = np.linalg.norm(v, axis=-1)
    scale = np.where(s > 0, np.arctan2(s, w) / np.where(s > 0, s, 1), 1.0)
    return v * scale[..., None]


def exp_pure(h):
    """exp([h, 0]) = [ĥ sin|h|, cos|h|]."""
    h = np.asarray(h, float)
    a = np.linalg.norm(h, axis=-1, keepdims=True)
    return np.concatenate([h * np.sinc(a / np.pi), np.cos(a)], -1)


def rotate(q, v):
    """q v q* for unit q, through the product of pure quaternions."""
    q = np.asarray(q, float)
    pure = np.concatenate([np.asarray(v, float), np.zeros(np.shape(v)[:-1] + (1,))], -1)
    return multiply(multiply(q, pure), conjugate(q))[..., :3]


def same_up_to_sign(actual, expected):
    """±actual, whichever is nearer to expected, element-wise."""
    actual = np.asarray(actual, float)
    flip = np.sum(actual * expected, axis=-1, keepdims=True) < 0
    return np.where(flip, -actual, actual)


def rotation_angle_between(p, q):
    """Angle in [0, π] of the rotation taking p to q, double-cover aware (float64)."""
    r = multiply(conjugate(normalize(p)), normalize(q))
    return 2 * np.arctan2(np.linalg.norm(r[..., :3], axis=-1), np.abs(r[..., 3]))


# ------------------------------------------------------------- interpolation


def slerp_textbook(p, q, t, flip=True):
    """The reference text's Slerp, p sin((1−t)Ω)/sin Ω + q sin(tΩ)/sin Ω, cos Ω = p·q,
    on normalized inputs (flipping q to the shorter arc when asked). Only for
    well-separated p and q (it divides by sin Ω)."""
    p, q = normalize(p), normalize(q)
    t = np.asarray(t, float)[..., None]
    d = np.sum(p * q, axis=-1, keepdims=True)
    if flip:
        q = np.where(d < 0, -q, q)
        d = np.abs(d)
    omega = np.arccos(np.clip(d, -1, 1))
    return (p * np.sin((1 - t) * omega) + q * np.sin(t * omega)) / np.sin(omega)


def squad_textbook(q1, a1, b2, q2, t):
    """squad = slerp*(slerp*(q1, q2; t), slerp*(a1, b2; t); 2t(1 − t)), no flips."""
    t = np.asarray(t, float)
    return slerp_textbook(
        slerp_textbook(q1, q2, t, flip=False), slerp_textbook(a1, b2, t, flip=False), 2 * t * (1 - t), flip=False
    )


def squad_control_formula(prev, cur, nxt):
    """a = cur ⊗ exp(−(log(cur⁻¹ next) + log(cur⁻¹ prev)) / 4) on unit quaternions."""
    prev, cur, nxt = normalize(prev), normalize(cur), normalize(nxt)
    inv = conjugate(cur)
    total = log_unit(multiply(inv, nxt)) + log_unit(multiply(inv, prev))
    return multiply(cur, exp_pure(-total / 4))
