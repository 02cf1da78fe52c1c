"""Benchmark cases of the pose family: composing, inverting and converting rigid
transforms, screw linear interpolation and keyframe tracks of poses (N queries into
K = N/10 keys, through the raw track ufunc).

A pose is (q, t), acting on points as rotate(q, x) + t (docs/conventions.md). Each
kernel's cases sit beside its pure-NumPy baseline, written for clarity, the way a
careful NumPy user would write it from those formulas ("Exponential coordinates" for
the screw), not for speed (layout and shared pieces: benchmarks/numpy_helpers.py and the
other families' baselines). SciPy's peer is ``RigidTransform`` (SciPy >= 1.16), built
from the components on every call, as a user holding arrays must.
"""

from __future__ import annotations

import numpy as np

from benchmarks.bench_algebra import conjugate, multiply, normalize
from benchmarks.bench_convert import from_matrix, from_rotvec, to_matrix, to_rotvec
from benchmarks.bench_interpolate import _segments, _track
from benchmarks.bench_rotation import rotate, transform
from benchmarks.numpy_helpers import from_parts, vdot, vector_part, with_nonnegative_w
from benchmarks.suite import Case, Peer, Rotation, scipy_peer

try:
    from scipy.spatial.transform import RigidTransform  # SciPy >= 1.16
except ImportError:  # SciPy is optional (and RigidTransform recent): its peers are dropped
    RigidTransform = None


def rigid_peer(run, result=lambda out: out) -> list[Peer]:
    """SciPy's RigidTransform, from [x, y, z, w] quaternions and translations."""
    return [Peer("scipy", run, result=result)] if RigidTransform is not None else []


def _scipy_pose(q, t):
    return RigidTransform.from_components(t, Rotation.from_quat(q))


def _scipy_components(transform):
    """(q, t) of a RigidTransform, q as SciPy stores it (compared up to sign)."""
    return transform.rotation.as_quat(), transform.translation


def _poses(s, slot=0):
    return s.quaternions(slot), s.points(slot)


def compose_poses(q1, t1, q2, t2):
    """Pose 2 first, then pose 1: (q1 ⊗ q2, rotate(q1, t2) + t1)."""
    return multiply(q1, q2), transform(q1, t1, t2)


class ComposePoses(Case):
    name = kernel = "compose_poses"
    target, rotation_valued = "memory", True
    baseline = staticmethod(compose_poses)
    peers = rigid_peer(lambda q1, t1, q2, t2: _scipy_components(_scipy_pose(q1, t1) * _scipy_pose(q2, t2)))

    def inputs(self, s):
        return (*_poses(s, 0), *_poses(s, 1))


def invert_pose(q, t):
    """(q̂*, −rotate(q̂*, t)) with q̂ = q / |q|."""
    inverse = conjugate(normalize(q))
    return inverse, -rotate(inverse, t)


class InvertPose(Case):
    name = kernel = "invert_pose"
    target, rotation_valued = "memory", True
    baseline = staticmethod(invert_pose)
    peers = rigid_peer(lambda q, t: _scipy_components(_scipy_pose(q, t).inv()))

    def inputs(self, s):
        return _poses(s)


def inverse_transform(q, t, v):
    """rotate(q⁻¹, v − t): points back through their poses."""
    return rotate(conjugate(q), v - t)


class InverseTransformNPoses(Case):
    name, kernel, target = "inverse_transform (N poses)", "inverse_transform", "memory"
    baseline = staticmethod(inverse_transform)
    peers = rigid_peer(lambda q, t, v: _scipy_pose(q, t).apply(v, inverse=True))

    def inputs(self, s):
        return (*_poses(s), s.points(1))


class InverseTransformOnePose(Case):
    name, kernel, target = "inverse_transform (one pose)", "inverse_transform", "memory"
    baseline = staticmethod(inverse_transform)
    peers = rigid_peer(lambda q, t, v: _scipy_pose(q, t).apply(v, inverse=True))

    def inputs(self, s):
        return s.one_quaternion(), s.one_point(), s.points(1)


def pose_to_matrix(q, t):
    """[R t; 0 1] with R = to_matrix(q)."""
    m = np.zeros(np.broadcast_shapes(np.shape(q)[:-1], np.shape(t)[:-1]) + (4, 4), dtype=np.result_type(q, t))
    m[..., :3, :3] = to_matrix(q)
    m[..., :3, 3] = t
    m[..., 3, 3] = 1
    return m


class PoseToMatrix(Case):
    name = kernel = "pose_to_matrix"
    target = "memory"
    baseline = staticmethod(pose_to_matrix)
    peers = rigid_peer(lambda q, t: _scipy_pose(q, t).as_matrix())

    def inputs(self, s):
        return _poses(s)


def pose_from_matrix(m):
    """(from_matrix of the rotation block, the last column), w >= 0."""
    return from_matrix(m[..., :3, :3]), m[..., :3, 3]


def _homogeneous_matrices(s):
    return s.array("homogeneous matrices", 0, lambda rng, n: pose_to_matrix(
        normalize(rng.standard_normal((n, 4))), rng.standard_normal((n, 3))))


class PoseFromMatrix(Case):
    name = kernel = "pose_from_matrix"
    target, rotation_valued = "memory", True
    baseline = staticmethod(pose_from_matrix)
    peers = rigid_peer(lambda m: _scipy_components(RigidTransform.from_matrix(m)))

    def inputs(self, s):
        return (_homogeneous_matrices(s),)


def dual_part(q, t):
    """½ [t, 0] ⊗ q."""
    return 0.5 * multiply(from_parts(t, np.zeros(np.shape(t)[:-1] + (1,))), q)


def to_dual_quaternion(q, t):
    """[q̂ | ½ [t, 0] ⊗ q̂], q̂ = q / |q|, q's sign kept."""
    r = normalize(q)
    return np.concatenate(np.broadcast_arrays(r, dual_part(r, t)), axis=-1)


def _real_w_nonnegative(dq):
    """A dual quaternion with the sign that makes its real part's w >= 0."""
    return dq * np.where(dq[..., 3:4] < 0, -1.0, 1.0)


class ToDualQuaternion(Case):
    # SciPy's sign of the result is its own: inputs and its result are taken with w >= 0.
    name = kernel = "to_dual_quaternion"
    target = "memory"
    baseline = staticmethod(to_dual_quaternion)
    peers = rigid_peer(lambda q, t: _scipy_pose(q, t).as_dual_quat(), result=_real_w_nonnegative)

    def inputs(self, s):
        return _nonnegative_w_quaternions(s), s.points()


def _nonnegative_w_quaternions(s):
    return s.array("unit quaternions w >= 0", 0, lambda rng, n: with_nonnegative_w(normalize(
        rng.standard_normal((n, 4)))))


def _dual_quaternions(s):
    """Non-unit dual quaternions: a Gaussian real part, a Gaussian dual part (not
    orthogonal to it), as from_dual_quaternion and the normalization accept."""
    return s.array("dual quaternions", 0, lambda rng, n: rng.standard_normal((n, 8)))


def normalize_dual_quaternion(dq):
    """r = a / |a|, d = b / |a| − (r · b / |a|) r."""
    a, b = dq[..., :4], dq[..., 4:]
    length = np.linalg.norm(a, axis=-1, keepdims=True)
    r, d = a / length, b / length
    return np.concatenate([r, d - r * np.sum(r * d, axis=-1, keepdims=True)], axis=-1)


def from_dual_quaternion(dq):
    """(r with w >= 0, 2 vec(d ⊗ r*)) of the normalized [r | d]."""
    unit = normalize_dual_quaternion(dq)
    r, d = unit[..., :4], unit[..., 4:]
    return with_nonnegative_w(r), 2 * vector_part(multiply(d, conjugate(r)))


class FromDualQuaternion(Case):
    name = kernel = "from_dual_quaternion"
    target, rotation_valued = "memory", True
    baseline = staticmethod(from_dual_quaternion)
    peers = rigid_peer(lambda dq: _scipy_components(RigidTransform.from_dual_quat(dq)))

    def inputs(self, s):
        return (_dual_quaternions(s),)


class NormalizeDualQuaternion(Case):
    name = kernel = "normalize_dual_quaternion"
    target = "memory"
    baseline = staticmethod(normalize_dual_quaternion)
    peers = rigid_peer(lambda dq: RigidTransform.from_dual_quat(dq).as_dual_quat(),
                       result=_real_w_nonnegative)

    def inputs(self, s):
        return (_nonnegative_w_dual_quaternions(s),)


def _nonnegative_w_dual_quaternions(s):
    return s.array("dual quaternions w >= 0", 0, lambda rng, n: _real_w_nonnegative(rng.standard_normal((n, 8))))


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


class PoseExp(Case):
    name = kernel = "pose_exp"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(pose_exp)
    peers = rigid_peer(lambda xi: _scipy_components(RigidTransform.from_exp_coords(xi)))

    def inputs(self, s):
        return (np.concatenate([s.rotation_vectors(), 3 * s.points()], axis=-1),)


class PoseLog(Case):
    name = kernel = "pose_log"
    target = "transcendental"
    baseline = staticmethod(pose_log)
    peers = rigid_peer(lambda q, t: _scipy_pose(q, t).as_exp_coords())

    def inputs(self, s):
        return _nonnegative_w_quaternions(s), 3 * s.points()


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


def _scipy_sclerp_along(times, q_keys, t_keys, t):
    """SciPy has no track of poses: its screw motion between the bracketing keys."""
    i, u = _segments(np.asarray(times), np.asarray(t))
    return _scipy_sclerp(q_keys[i], t_keys[i], q_keys[i + 1], t_keys[i + 1], u)


class PoseTrack(Case):
    name, kernel = "interpolate_poses (K = N/10)", "track_sclerp"
    target, rotation_valued = "transcendental", True
    baseline = staticmethod(sclerp_along)
    peers = scipy_peer(_scipy_sclerp_along) if RigidTransform is not None else []

    def inputs(self, s):
        times, q_keys, t = _track(s)
        t_keys = (3 * np.resize(s.points(2), (len(times), 3))).astype(s.dtype)
        return times, q_keys, t_keys, t
