"""Benchmark cases of poses (q, t), x' = rotate(q, x) + t: screw linear interpolation and
keyframe tracks of poses (N queries into K = N/10 keys, through the raw track ufunc).

Each case sits beside its pure-NumPy baseline, written for clarity from the formulas
of docs/conventions.md ("Exponential coordinates"), not for speed (shared pieces:
benchmarks/numpy_helpers.py and the other families' baselines).
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import conjugate, multiply, normalize
from benchmarks.bench_convert import from_rotvec, to_rotvec
from benchmarks.bench_interpolate import _segments, _track
from benchmarks.bench_rotation import rotate
from benchmarks.numpy_helpers import vdot
from benchmarks.suite import Case, Rotation, scipy_peer

try:
    from scipy.spatial.transform import RigidTransform
except ImportError:  # SciPy is optional (and RigidTransform recent): its peer is dropped
    RigidTransform = None


def _scipy_sclerp(q1, t1, q2, t2, s):
    """SciPy's screw motion pose1 ∘ exp(s log(pose1⁻¹ ∘ pose2)), in its exponential
    coordinates (RigidTransform ** takes one exponent, not one per pose)."""
    tf1 = RigidTransform.from_components(t1, Rotation.from_quat(q1))
    tf2 = RigidTransform.from_components(t2, Rotation.from_quat(q2))
    step = RigidTransform.from_exp_coords(np.asarray(s)[..., None] * (tf1.inv() * tf2).as_exp_coords())
    t, r = (tf1 * step).as_components()
    return r.as_quat(), t


def _screw_weights(theta):
    """(a, b) = ((1 − cos θ)/θ², (θ − sin θ)/θ³), by their Taylor series below θ = 1e-2."""
    small = theta < 1e-2
    th = np.where(small, 1.0, theta)
    t2 = theta * theta
    a = np.where(small, 0.5 - t2 / 24, (1 - np.cos(th)) / th**2)
    b = np.where(small, 1 / 6 - t2 / 120, (th - np.sin(th)) / th**3)
    return a, b


def pose_exp(xi):
    """(from_rotvec(ω), V ρ), V ρ = ρ + a ω × ρ + b ω × (ω × ρ)."""
    w, rho = xi[..., :3], xi[..., 3:]
    a, b = _screw_weights(np.linalg.norm(w, axis=-1, keepdims=True))
    cross = np.cross(w, rho)
    return from_rotvec(w), rho + a * cross + b * np.cross(w, cross)


def pose_log(q, t):
    """[ω, V⁻¹ t], V⁻¹ t = t − ½ ω × t + c ω × (ω × t), c = (1 − (θ/2) cot(θ/2))/θ²
    (1/12 + θ²/720 below θ = 1e-2)."""
    w = to_rotvec(q)
    theta = np.linalg.norm(w, axis=-1, keepdims=True)
    small = theta < 1e-2
    th = np.where(small, 1.0, theta)
    c = np.where(small, 1 / 12 + theta * theta / 720, (1 - th / 2 / np.tan(th / 2)) / th**2)
    cross = np.cross(w, t)
    return np.concatenate([w, t - cross / 2 + c * np.cross(w, cross)], axis=-1)


def sclerp(q1, t1, q2, t2, s):
    """pose1 ∘ (pose1⁻¹ ∘ pose2)^s, q2 flipped to q1's hemisphere: the relative pose
    (p* ⊗ r, rotate(p*, t2 − t1)), its log scaled by s, exp, composed with pose 1."""
    p, r = normalize(q1), normalize(q2)
    r = np.where(vdot(p, r) < 0, -r, r)
    inverse = conjugate(p)
    xi = pose_log(multiply(inverse, r), rotate(inverse, t2 - t1))
    q, t = pose_exp(np.asarray(s)[..., None] * xi)
    return multiply(p, q), rotate(p, t) + t1


class Sclerp(Case):
    name = kernel = "sclerp"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(sclerp)
    peers = scipy_peer(_scipy_sclerp) if RigidTransform is not None else []

    def inputs(self, s):
        return s.quaternions(0), 3 * s.points(0), s.quaternions(1), 3 * s.points(1), s.uniform(0, 1)


def sclerp_along(times, q_keys, t_keys, t):
    """Sclerp between the bracketing keys of a pose track (consistent keys); ends held.
    The arguments of quatkit.ufuncs.track_sclerp."""
    i, u = _segments(np.asarray(times), np.asarray(t))
    return sclerp(q_keys[i], t_keys[i], q_keys[i + 1], t_keys[i + 1], u)


class PoseTrack(Case):
    name, kernel = "interpolate_poses (K = N/10)", "track_sclerp"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(sclerp_along)

    def inputs(self, s):
        times, q_keys, t = _track(s)
        t_keys = (3 * np.resize(s.points(2), (len(times), 3))).astype(s.dtype)
        return times, q_keys, t_keys, t
