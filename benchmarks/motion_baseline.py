"""Pure-NumPy keyframe tracks and path integration: the baselines of the track and
motion kernels.

Written for clarity, the way a careful NumPy user would write them from the formulas
(docs/conventions.md; the reference text's Slerp and Squad; 2 dq = ω q dt), not for
speed. Quaternions are the last axis, [x, y, z, w]. The algebra and the elementwise
slerp and squad are benchmarks/baseline.py's.
"""

from __future__ import annotations

import numpy as np

from benchmarks.baseline import conjugate, multiply, normalize, slerp_no_flip, squad

# --------------------------------------------------------------------- helpers


def log_unit(q):
    """The vector part of log q for a unit q: axis × half-angle."""
    v, w = q[..., :3], q[..., 3:]
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    return v * np.where(s > 0, np.arctan2(s, w) / np.where(s > 0, s, 1), 1)


def exp_pure(h):
    """exp([h, 0]) = [h sin|h| / |h|, cos|h|]."""
    a = np.linalg.norm(h, axis=-1, keepdims=True)
    return np.concatenate([h * np.sinc(a / np.pi), np.cos(a)], axis=-1)


# ---------------------------------------------------------------------- tracks


def squad_control(prev, cur, nxt):
    """a = cur exp(−(log(cur⁻¹ next) + log(cur⁻¹ prev)) / 4) on unit keys."""
    prev, cur, nxt = normalize(prev), normalize(cur), normalize(nxt)
    inv = conjugate(cur)
    return normalize(multiply(cur, exp_pure(-(log_unit(multiply(inv, nxt)) + log_unit(multiply(inv, prev))) / 4)))


def consistent_hemispheres(keys):
    """Each key negated where needed so that neighbours have non-negative dot products."""
    flips = np.sum(keys[1:] * keys[:-1], axis=-1) < 0
    return keys * np.concatenate([[1.0], np.where(np.logical_xor.accumulate(flips), -1.0, 1.0)])[:, None]


def squad_controls(keys):
    """Control points of a track with consistent keys; the end keys are their own."""
    controls = keys.copy()
    controls[1:-1] = squad_control(keys[:-2], keys[1:-1], keys[2:])
    return controls


def _segments(times, t):
    """Each query's segment i (times[i] <= t < times[i + 1], clamped to the ends) and
    its local time u in [0, 1], by np.searchsorted."""
    i = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    return i, np.clip((t - times[i]) / (times[i + 1] - times[i]), 0, 1)


def slerp_along(times, keys, t):
    """Slerp between the bracketing keys of a track (consistent keys); ends held.
    The arguments of quatkit.ufuncs.track_slerp."""
    i, u = _segments(np.asarray(times), np.asarray(t))
    return slerp_no_flip(keys[i], keys[i + 1], u)


def squad_along(times, keys, controls, t):
    """Squad on the segment: squad(keys[i], controls[i], controls[i + 1], keys[i + 1]; u).
    The arguments of quatkit.ufuncs.track_squad."""
    i, u = _segments(np.asarray(times), np.asarray(t))
    return squad(keys[i], controls[i], controls[i + 1], keys[i + 1], u)


# ----------------------------------------------------------------------- motion


def integrate_path(q0, omega, dt, frame="world"):
    """The n states of q ← exp(ω dt / 2) ⊗ q (world) or q ⊗ exp(ω dt / 2) (body):
    a loop over the n steps, each one vectorised over the leading dimensions."""
    omega = np.asarray(omega)
    dt = np.broadcast_to(np.asarray(dt, dtype=float), omega.shape[:-1])
    q = np.asarray(q0, dtype=float)
    states = np.empty(np.broadcast_shapes(q.shape[:-1], omega.shape[:-2]) + omega.shape[-2:-1] + (4,))
    for i in range(omega.shape[-2]):
        step = exp_pure(omega[..., i, :] * dt[..., i, None] / 2)
        q = multiply(step, q) if frame == "world" else multiply(q, step)
        states[..., i, :] = q
    return states
