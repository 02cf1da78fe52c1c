"""quatkit as a typed program uses it: checked by ``mypy --strict`` (tests/test_typing.py).

Every ``assert_type`` states what mypy must infer; the ``assert``s beside them check
at run time that the arrays really have those dtypes (test_typing.py runs this file
too). Not collected by pytest on its own: its name does not start with ``test_``.
"""

from __future__ import annotations

import sys
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

import quatkit as qk
from quatkit import ufuncs

if sys.version_info >= (3, 11):
    from typing import assert_type
else:
    from typing_extensions import assert_type

Float = NDArray[np.floating[Any]]

q64 = qk.from_rotvec(np.array([[0.1, 0.2, 0.3], [0.0, 0.0, 1.0]], dtype=np.float64))
q32 = q64.astype(np.float32)
v64 = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], dtype=np.float64)
v32 = v64.astype(np.float32)

# float64 in, float64 out; float32 in, float32 out.
assert_type(q64, NDArray[np.float64])
assert_type(qk.rotate(q64, v64), NDArray[np.float64])
r32 = qk.rotate(q32, v32)
assert_type(r32, NDArray[np.float32])
assert r32.dtype == np.float32
assert_type(qk.multiply(q32, q32), NDArray[np.float32])
assert_type(qk.norm(q32), NDArray[np.float32])
assert_type(qk.to_matrix(q64), NDArray[np.float64])
assert_type(qk.from_matrix(qk.to_matrix(q32)), NDArray[np.float32])
assert_type(qk.transform(q32, v32, v32), NDArray[np.float32])

# Scalar cores take a Python float and keep the array's dtype, as numpy does.
p32 = qk.power(q32, 0.5)
assert_type(p32, NDArray[np.float32])
assert p32.dtype == np.float32
assert_type(qk.from_axis_angle(v32, 1.0), NDArray[np.float32])

# Two outputs: a pair.
axis, angle = qk.to_axis_angle(q32)
assert_type(axis, NDArray[np.float32])
assert_type(angle, NDArray[np.float32])
assert angle.dtype == np.float32

# Keyword-only options are typed; so are the ufunc keywords that keep the dtype.
angles = qk.to_euler(q32, "ZYX", degrees=True)
assert_type(angles, NDArray[np.float32])
assert_type(qk.from_euler(angles, "ZYX", degrees=True), NDArray[np.float32])
assert_type(qk.normalize(q64, casting="same_kind", order="C"), NDArray[np.float64])
assert_type(qk.rotate(q64.T, v64.T, axes=[0, 0, 0]), NDArray[np.float64])
assert_type(qk.norm(q32, axis=-1, keepdims=True), NDArray[np.float32])

# Lists, mixed dtypes and the dtype-changing keywords give "a float array".
assert_type(qk.rotate([0.0, 0.0, 0.0, 1.0], v32), Float)
assert_type(qk.rotate(q32, v64), Float)
assert_type(qk.multiply(q32, q32, dtype=np.float64), Float)
out = np.empty((2, 3), dtype=np.float64)
assert_type(qk.rotate(q64, v64, out=out), Float)
assert_type(qk.to_axis_angle([0.0, 0.0, 1.0, 1.0]), tuple[Float, Float])

# Interpolation and motion keep the dtype as well.
t32 = np.linspace(0.0, 1.0, 2, dtype=np.float32)
s32 = qk.slerp(q32, q32[::-1], t32)
assert_type(s32, NDArray[np.float32])
assert s32.dtype == np.float32
assert_type(qk.slerp(q64, q64[::-1], 0.5, spins=None), NDArray[np.float64])
assert_type(qk.squad(q32, q32, q32, q32, 0.25), NDArray[np.float32])
track = qk.interpolate(t32, q32, t32[::-1], method="squad")
assert_type(track, NDArray[np.float32])
assert track.dtype == np.float32
w32 = qk.integrate(q32, v32, 0.01, frame="body")
assert_type(w32, NDArray[np.float32])
assert w32.dtype == np.float32
assert_type(qk.angular_velocity(q64, q64, 0.1), NDArray[np.float64])
m32 = qk.mean(q32[None])
assert_type(m32, NDArray[np.float32])
assert m32.dtype == np.float32
swing, twist = qk.swing_twist(q32, v32)
assert_type(twist, NDArray[np.float32])
assert_type(qk.random(3, rng=1), NDArray[np.float64])
r32 = qk.random(3, rng=1, dtype=np.float32)
assert_type(r32, NDArray[np.float32])
assert r32.dtype == np.float32

# Poses: pairs (q, t) keep the dtype too; matrices and dual quaternions are arrays.
pose_q, pose_t = qk.compose_poses(q32, v32, q32, v32)
assert_type(pose_q, NDArray[np.float32])
assert_type(pose_t, NDArray[np.float32])
assert pose_t.dtype == np.float32
assert_type(qk.invert_pose(q64, v64), tuple[NDArray[np.float64], NDArray[np.float64]])
assert_type(qk.inverse_transform(q32, v32, v32), NDArray[np.float32])
h32 = qk.pose_to_matrix(q32, v32)
assert_type(h32, NDArray[np.float32])
assert_type(qk.pose_from_matrix(h32), tuple[NDArray[np.float32], NDArray[np.float32]])
dq32 = qk.to_dual_quaternion(q32, v32)
assert_type(dq32, NDArray[np.float32])
assert_type(qk.from_dual_quaternion(dq32), tuple[NDArray[np.float32], NDArray[np.float32]])
assert_type(qk.normalize_dual_quaternion(dq32), NDArray[np.float32])
assert_type(qk.pose_from_matrix(np.eye(4).tolist()), tuple[Float, Float])
assert_type(ufuncs.pose_to_matrix.signature, Literal["(4),(3)->(4,4)"])

# A return_ flag: one result when False (the default), a pair when True.
assert_type(qk.align_vectors(v32, v32), NDArray[np.float32])
rotation, sensitivity = qk.align_vectors(v64, v64, return_sensitivity=True)
assert_type(sensitivity, NDArray[np.float64])
assert sensitivity.shape == (3, 3)
assert_type(qk.make_continuous(q32, axis=0), NDArray[np.float32])
times64 = np.array([0.0, 1.0], dtype=np.float64)
assert_type(qk.angular_velocity_of_track(times64, q64, frame="body"), NDArray[np.float64])

# identity: float64 by default, the dtype given otherwise.
assert_type(qk.identity(), NDArray[np.float64])
assert_type(qk.identity(3, np.float32), NDArray[np.float32])
assert_type(qk.identity(dtype=np.float32), NDArray[np.float32])
assert_type(qk.identity((2, 2), dtype="float64"), Float)

# The raw ufuncs: arity, name and signature are literals; calls typed as above.
assert_type(ufuncs.rotate(q32, v32), NDArray[np.float32])
assert_type(ufuncs.to_axis_angle(q64), tuple[NDArray[np.float64], NDArray[np.float64]])
assert_type(ufuncs.rotate.signature, Literal["(4),(3)->(3)"])
assert_type(ufuncs.transform.nin, Literal[3])
assert_type(ufuncs.to_axis_angle.nout, Literal[2])
assert_type(ufuncs.from_euler_zyx_intrinsic.__name__, Literal["from_euler_zyx_intrinsic"])
assert ufuncs.rotate.signature == "(4),(3)->(3)"

threads: int = qk.get_num_threads()
qk.set_num_threads(threads)
version: str = qk.__version__
