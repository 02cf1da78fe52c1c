"""The small pieces the benchmark's pure-NumPy baselines are written with.

Each baseline sits beside its case in its family's file, ``benchmarks/bench_<family>.py``.
They share one layout: quaternions are the last axis, length 4, stored [x, y, z, w]
(vector part first); points are the last axis of length 3; matrices the last two axes
(3, 3), acting on column vectors. Every function broadcasts over leading axes. Formulas
follow docs/conventions.md and the reference text it names (the Quaternion article of the
comp.graphics.algorithms FAQ).
"""

from __future__ import annotations

import numpy as np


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


def log_unit(q):
    """The vector part of log q for a unit q: axis × half-angle."""
    v, w = q[..., :3], q[..., 3:]
    s = np.linalg.norm(v, axis=-1, keepdims=True)
    return v * np.where(s > 0, np.arctan2(s, w) / np.where(s > 0, s, 1), 1)


def exp_pure(h):
    """exp([h, 0]) = [h sin|h| / |h|, cos|h|]."""
    a = np.linalg.norm(h, axis=-1, keepdims=True)
    return np.concatenate([h * np.sinc(a / np.pi), np.cos(a)], axis=-1)
