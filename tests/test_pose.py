"""Poses (rigid transforms) against SciPy's RigidTransform, the pure-NumPy reference
(tests/reference.py) and closed forms: composition and inversion, points through
poses and back, homogeneous matrices and dual quaternions both ways, the round trips
between them (hypothesis), and the family's conventions: sign rules, zero rotations,
NaN, and the last row of a homogeneous matrix."""

from __future__ import annotations

import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import RigidTransform, Rotation

import quatkit as qk
import reference as ref
from conftest import (
    IDENTITY,
    assert_close,
    dtype_strategy,
    eps,
    homogeneous_matrices,
    quaternion_strategy,
    quats,
    sign_aligned,
    to_matrix_np,
    unit_quats,
    vector_strategy,
    vectors,
)


#: Round trips, in eps of the rotation (unit) and of |t| (of |t| + |v| for points):
#: every pair of conversions, and composing with the inverse, which rounds twice as
#: often (docs/accuracy.md states the figures measured).
ROUND_TRIP_ULPS = 8
COMPOSE_ULPS = 16


def rigid(q, t):
    """SciPy's rigid transform of the poses (q, t): rotation first, then translation."""
    return RigidTransform.from_components(np.asarray(t, np.float64), Rotation.from_quat(np.asarray(q, np.float64)))


def poses(rng, n, dtype=np.float64):
    """Non-unit rotations (both signs of w) and Gaussian translations of size ~3."""
    return quats(rng, n).astype(dtype), (3 * vectors(rng, n)).astype(dtype)


def unit(q):
    q = np.asarray(q, np.float64)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def assert_same_rotation(actual, expected, dtype, scale=4.0):
    """actual / |actual| = ±expected / |expected| to ``scale`` eps."""
    expected = unit(expected)
    np.testing.assert_allclose(sign_aligned(unit(actual), expected), expected, rtol=0, atol=scale * eps(dtype))


def assert_within(actual, expected, size, dtype, ulps):
    """|actual − expected| <= ulps eps size, component by component (size per element)."""
    size = np.asarray(size, np.float64)[..., None]
    error = np.abs(np.asarray(actual, np.float64) - np.asarray(expected, np.float64))
    assert np.all(error <= ulps * eps(dtype) * size), np.max(error / size) / eps(dtype)


def length(v):
    return np.linalg.norm(np.asarray(v, np.float64), axis=-1)


# ------------------------------------------------------- compose and invert


def test_compose_poses_matches_scipy(rng, dtype):
    q1, t1 = poses(rng, 60, dtype)
    q2, t2 = poses(rng, 60, dtype)
    expected = rigid(q1, t1) * rigid(q2, t2)
    q, t = qk.compose_poses(q1, t1, q2, t2)
    assert q.dtype == t.dtype == dtype and q.shape == (60, 4) and t.shape == (60, 3)
    assert_same_rotation(q, expected.rotation.as_quat(), dtype)
    assert_close(t, expected.translation, dtype, scale=20)


def test_compose_poses_is_multiply_and_transform(rng, dtype):
    # The rotation is multiply's product (same order, same bits, no normalization or sign
    # rule); the translation is transform(q1, t1, t2), pose 2's origin moved by pose 1.
    q1, t1 = poses(rng, 40, dtype)
    q2, t2 = poses(rng, 40, dtype)
    q2[::2] *= -1
    q, t = qk.compose_poses(q1, t1, q2, t2)
    np.testing.assert_array_equal(q, qk.multiply(q1, q2))
    np.testing.assert_array_equal(t, qk.transform(q1, t1, t2))
    eq, et = ref.compose_poses(q1, t1, q2, t2)
    assert_close(q, eq, dtype, scale=20)
    assert_close(t, et, dtype, scale=20)


def test_compose_poses_applies_pose_2_first(rng, dtype):
    q1, t1 = poses(rng, 30, dtype)
    q2, t2 = poses(rng, 30, dtype)
    x = vectors(rng, 30).astype(dtype)
    q, t = qk.compose_poses(q1, t1, q2, t2)
    assert_close(qk.transform(q, t, x), ref.rotate(q1, ref.rotate(q2, x) + t2) + t1, dtype, scale=40)


def test_compose_poses_broadcasts_one_pose_over_many(rng, dtype):
    q1, t1 = poses(rng, 1, dtype)
    q2, t2 = poses(rng, (4, 3), dtype)
    q, t = qk.compose_poses(q1[0], t1[0], q2, t2)
    assert q.shape == (4, 3, 4) and t.shape == (4, 3, 3)
    eq, et = ref.compose_poses(q1[0], t1[0], q2, t2)
    assert_close(q, eq, dtype, scale=20)
    assert_close(t, et, dtype, scale=20)


def test_invert_pose_matches_scipy(rng, dtype):
    q, t = poses(rng, 60, dtype)
    expected = rigid(q, t).inv()
    qi, ti = qk.invert_pose(q, t)
    assert qi.dtype == ti.dtype == dtype
    assert_same_rotation(qi, expected.rotation.as_quat(), dtype)
    assert_close(ti, expected.translation, dtype, scale=20)
    eq, et = ref.invert_pose(q, t)
    assert_close(qi, eq, dtype, scale=4)
    assert_close(ti, et, dtype, scale=20)


def test_invert_pose_gives_a_unit_conjugate_with_the_sign_of_w(rng, dtype):
    # Not a constructor: q⁻¹ = conjugate(q / |q|), w of q's sign (as conjugate, inverse).
    q, t = poses(rng, 80, dtype)
    qi, _ = qk.invert_pose(q, t)
    np.testing.assert_allclose(length(qi), 1.0, rtol=0, atol=2 * eps(dtype))
    assert np.array_equal(np.sign(qi[:, 3]), np.sign(q[:, 3]))
    unit = q / np.linalg.norm(q.astype(np.float64), axis=-1, keepdims=True)
    np.testing.assert_allclose(qi, unit * [-1, -1, -1, 1], rtol=0, atol=2 * eps(dtype))


def test_the_inverse_pose_takes_points_back(rng, dtype):
    q, t = poses(rng, 50, dtype)
    x = vectors(rng, 50).astype(dtype)
    qi, ti = qk.invert_pose(q, t)
    back = qk.transform(qi, ti, qk.transform(q, t, x))
    assert_within(back, x, length(x) + length(t), dtype, 2 * COMPOSE_ULPS)


# ------------------------------------------------------- inverse_transform


def test_inverse_transform_matches_scipy(rng, dtype):
    q, t = poses(rng, 60, dtype)
    v = vectors(rng, 60).astype(dtype)
    got = qk.inverse_transform(q, t, v)
    assert got.dtype == dtype and got.shape == (60, 3)
    assert_close(got, rigid(q, t).apply(v.astype(np.float64), inverse=True), dtype, scale=20)
    assert_close(got, ref.inverse_transform(q, t, v), dtype, scale=20)


def test_inverse_transform_undoes_transform(rng, dtype):
    q, t = poses(rng, 60, dtype)
    v = vectors(rng, 60).astype(dtype)
    size = length(v) + length(t)
    assert_within(qk.inverse_transform(q, t, qk.transform(q, t, v)), v, size, dtype, COMPOSE_ULPS)
    assert_within(qk.transform(q, t, qk.inverse_transform(q, t, v)), v, size, dtype, COMPOSE_ULPS)


def test_inverse_transform_of_one_pose_over_a_point_cloud(rng, dtype):
    # One pose broadcast over the points (its matrix prepared once): the bits of the
    # same pose given per point.
    q, t = poses(rng, 1, dtype)
    v = vectors(rng, 1000).astype(dtype)
    got = qk.inverse_transform(q[0], t[0], v)
    np.testing.assert_array_equal(got, qk.inverse_transform(np.repeat(q, 1000, 0), np.repeat(t, 1000, 0), v))
    assert_close(got, ref.inverse_transform(q[0], t[0], v), dtype, scale=20)


def test_inverse_transform_keeps_relative_accuracy_near_the_origin(rng):
    # v − t comes first: points a hair from the pose's origin come back to within
    # rounding of that hair, not of |t|.
    q, t = poses(rng, 40)
    t *= 1e6
    offset = vectors(rng, 40) * 1e-3
    v = t + offset
    exact = ref.rotate(ref.conjugate(q), v - t)  # v − t is exact here (Sterbenz)
    assert_within(qk.inverse_transform(q, t, v), exact, length(exact), np.float64, 8)


# -------------------------------------------------------- homogeneous matrices


def test_pose_to_matrix_matches_scipy(rng, dtype):
    q, t = poses(rng, 40, dtype)
    m = qk.pose_to_matrix(q, t)
    assert m.dtype == dtype and m.shape == (40, 4, 4)
    assert_close(m, rigid(q, t).as_matrix(), dtype, scale=5)
    assert_close(m, ref.pose_to_matrix(q, t), dtype, scale=5)
    np.testing.assert_array_equal(m[:, :3, 3], t)  # the translation, copied
    np.testing.assert_array_equal(m[:, :3, :3], qk.to_matrix(q))


def test_pose_to_matrix_last_row_is_exact_for_any_pose(dtype):
    q = np.array([[0.0, 0, 0, 1], [0, 0, 0, 0], [np.nan, 0, 0, 1], [0, 0, 0, 1], [np.inf, 0, 0, 0]], dtype)
    t = np.array([[1.0, 2, 3], [1, 2, 3], [1, 2, 3], [np.nan, 0, 0], [0, 0, 0]], dtype)
    with np.errstate(invalid="ignore"):
        m = qk.pose_to_matrix(q, t)
    np.testing.assert_array_equal(m[..., 3, :], np.broadcast_to([0, 0, 0, 1], (5, 4)))
    np.testing.assert_array_equal(m[1, :3], np.array([[1.0, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3]]))  # zero q: identity
    assert np.isnan(m[2:4, :3]).all()  # a NaN anywhere in the pose: the whole [R t] block


def test_pose_from_matrix_matches_scipy(rng, dtype):
    m = homogeneous_matrices(rng, (50,)).astype(dtype)
    q, t = qk.pose_from_matrix(m)
    assert q.dtype == t.dtype == dtype and q.shape == (50, 4) and t.shape == (50, 3)
    expected = RigidTransform.from_matrix(m.astype(np.float64))
    assert_same_rotation(q, expected.rotation.as_quat(), dtype)
    np.testing.assert_array_equal(t, m[:, :3, 3])
    assert (q[:, 3] >= 0).all()  # a constructor


def test_pose_from_matrix_orthogonalizes_the_block_as_scipy(rng, dtype):
    # A block off rotation (scaled, noisy, sheared) gives from_matrix's nearest rotation,
    # as SciPy's RigidTransform.from_matrix orthogonalizes it.
    m = homogeneous_matrices(rng, (60,))
    m[:20, :3, :3] *= rng.uniform(0.5, 2.0, (20, 1, 1))
    m[20:40, :3, :3] += rng.uniform(-1e-3, 1e-3, (20, 3, 3))
    m[40:, :3, :3] = m[40:, :3, :3] @ (np.eye(3) + np.triu(rng.uniform(-0.1, 0.1, (20, 3, 3)), 1))
    m = m.astype(dtype)
    q, t = qk.pose_from_matrix(m)
    np.testing.assert_array_equal(q, qk.from_matrix(m[:, :3, :3]))
    assert_same_rotation(q, RigidTransform.from_matrix(m.astype(np.float64)).rotation.as_quat(), dtype, 64)
    np.testing.assert_array_equal(t, m[:, :3, 3])


def test_pose_from_matrix_of_a_reflection_is_nan_with_a_warning():
    m = np.diag([1.0, 1.0, -1.0, 1.0])
    m[:3, 3] = [1.0, 2.0, 3.0]
    with pytest.warns(RuntimeWarning, match="invalid value encountered in pose_from_matrix"):
        q, t = qk.pose_from_matrix(m)
    assert np.isnan(q).all() and np.isnan(t).all()


# ------------------------------------------------------ the last row, checked


def bad_rows(dtype=np.float64):
    """Identity matrices (2, 3, 4, 4), two of them with a last row off [0, 0, 0, 1]."""
    m = np.tile(np.eye(4, dtype=dtype), (2, 3, 1, 1))
    m[1, 2, 3, 2] = 0.5
    m[1, 0, 3, 3] = 2.0
    return m


def last_row_message(found, index):
    return f"pose_from_matrix: the last row of `m` must be exactly [0, 0, 0, 1], got {found} " + (
        f"in the matrix at index {index}"
    )


def test_a_bad_last_row_names_the_first_matrix_and_the_row(dtype):
    with pytest.raises(ValueError, match="^" + re.escape(last_row_message("[0.0, 0.0, 0.0, 2.0]", (1, 0))) + "$"):
        qk.pose_from_matrix(bad_rows(dtype))
    with pytest.raises(ValueError):
        RigidTransform.from_matrix(bad_rows().reshape(-1, 4, 4))  # as SciPy refuses it


@pytest.mark.parametrize(
    "row, shown",
    [
        ([0.0, 0.0, 0.0, np.nan], "[0.0, 0.0, 0.0, nan]"),
        ([1e-300, 0.0, 0.0, 1.0], "[1e-300, 0.0, 0.0, 1.0]"),
        ([0.0, 0.0, 0.0, -1.0], "[0.0, 0.0, 0.0, -1.0]"),
        ([0.0, 0.0, 0.0, 0.0], "[0.0, 0.0, 0.0, 0.0]"),
    ],
)
def test_a_single_matrix_with_a_bad_last_row(row, shown):
    m = np.eye(4)
    m[3] = row
    with pytest.raises(ValueError, match="^" + re.escape(last_row_message(shown, ())) + "$"):
        qk.pose_from_matrix(m)


def test_last_rows_are_checked_as_given(rng):
    # Lists, integers and float32 (the value shown in its own precision); -0 is 0.
    m = np.eye(4)
    m[3, 0] = -0.0
    q, t = qk.pose_from_matrix(m.tolist())
    np.testing.assert_array_equal(q, IDENTITY)
    np.testing.assert_array_equal(qk.pose_from_matrix(np.eye(4, dtype=np.int64))[0], IDENTITY)
    m32 = np.eye(4, dtype=np.float32)
    m32[3, 1] = 0.1
    with pytest.raises(ValueError, match=re.escape(last_row_message("[0.0, 0.1, 0.0, 1.0]", ()))):
        qk.pose_from_matrix(m32)
    with pytest.raises(ValueError, match=re.escape("got [0, 0, 1, 1]")):
        qk.pose_from_matrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]])


def test_a_bad_last_row_leaves_out_untouched():
    outs = (np.full((2, 3, 4), 7.0), np.full((2, 3, 3), 7.0))
    with pytest.raises(ValueError, match="^pose_from_matrix: the last row"):
        qk.pose_from_matrix(bad_rows(), out=outs)
    assert all((o == 7.0).all() for o in outs)


def test_last_rows_are_found_where_axes_put_the_matrices(rng):
    # axes= puts the (4, 4) core first: the index is still the matrix's among the matrices.
    m = np.ascontiguousarray(np.moveaxis(bad_rows(), (-2, -1), (0, 1)))  # (4, 4, 2, 3)
    with pytest.raises(ValueError, match=re.escape(last_row_message("[0.0, 0.0, 0.0, 2.0]", (1, 0)))):
        qk.pose_from_matrix(m, axes=[(0, 1), (0,), (0,)])
    good = homogeneous_matrices(rng, (5,))
    q, t = qk.pose_from_matrix(np.ascontiguousarray(np.moveaxis(good, 0, -1)), axes=[(0, 1), (0,), (0,)])
    eq, et = qk.pose_from_matrix(good)
    np.testing.assert_array_equal(q, eq.T)
    np.testing.assert_array_equal(t, et.T)


def test_wrong_shapes_are_named_before_any_last_row(rng):
    with pytest.raises(ValueError, match=re.escape("pose_from_matrix: `m` must have shape (..., 4, 4), got (2, 3, 3)")):
        qk.pose_from_matrix(np.zeros((2, 3, 3)))
    with pytest.raises(TypeError, match=re.escape("pose_from_matrix: `m` must be a real number array")):
        qk.pose_from_matrix(np.zeros((4, 4), complex))


def test_dask_matrices_are_checked_when_computed():
    # Chunk by chunk, as they are computed: the index is the whole array's, not the chunk's.
    da = pytest.importorskip("dask.array")
    m = bad_rows()
    m[1, 0, 3] = [0.0, 0.0, 0.0, 1.0]  # one bad matrix left, in the last chunk
    q, t = qk.pose_from_matrix(da.from_array(m, chunks=(1, 2, 2, 2)))
    assert isinstance(q, da.Array) and isinstance(t, da.Array)
    with pytest.raises(ValueError, match=re.escape(last_row_message("[0.0, 0.0, 0.5, 1.0]", (1, 2)))):
        q.compute()
    good = da.from_array(np.tile(np.eye(4), (2, 3, 1, 1)), chunks=(1, 2, 2, 2))
    np.testing.assert_array_equal(qk.pose_from_matrix(good)[0].compute(), np.tile(IDENTITY, (2, 3, 1)))


# ---------------------------------------------------------- dual quaternions


def test_to_dual_quaternion_matches_scipy(rng, dtype):
    q, t = poses(rng, 60, dtype)
    dq = qk.to_dual_quaternion(q, t)
    assert dq.dtype == dtype and dq.shape == (60, 8)
    expected = rigid(q, t).as_dual_quat()
    flip = np.sum(dq * expected, axis=-1, keepdims=True) < 0  # SciPy's sign is its matrix conversion's
    assert_close(np.where(flip, -dq, dq), expected, dtype, scale=10)
    assert_close(dq, ref.to_dual_quaternion(q, t), dtype, scale=10)


def test_to_dual_quaternion_keeps_the_sign_and_ignores_the_norm(rng, dtype):
    # The real part is normalize(q), sign and bits; -q is -dq, the same pose; a scaled q
    # is the same rotation, with t the translation whatever |q|.
    q, t = poses(rng, 40, dtype)
    dq = qk.to_dual_quaternion(q, t)
    np.testing.assert_array_equal(dq[:, :4], qk.normalize(q))
    np.testing.assert_array_equal(qk.to_dual_quaternion(-q, t), -dq)
    np.testing.assert_array_equal(qk.to_dual_quaternion(q * dtype(8), t), dq)


def test_to_dual_quaternion_is_unit_and_orthogonal(rng, dtype):
    q, t = poses(rng, 60, dtype)
    dq = qk.to_dual_quaternion(q, t).astype(np.float64)
    np.testing.assert_allclose(length(dq[:, :4]), 1.0, rtol=0, atol=2 * eps(dtype))
    assert_within(np.sum(dq[:, :4] * dq[:, 4:], axis=-1)[:, None], 0.0, length(t), dtype, 4)
    np.testing.assert_allclose(length(dq[:, 4:]), length(t) / 2, rtol=4 * eps(dtype))


def test_from_dual_quaternion_matches_scipy(rng, dtype):
    # Any dual quaternion with a non-zero real part: SciPy normalizes it first.
    dq = np.concatenate([quats(rng, 60), 2 * rng.standard_normal((60, 4))], axis=-1).astype(dtype)
    q, t = qk.from_dual_quaternion(dq)
    assert q.dtype == t.dtype == dtype and q.shape == (60, 4) and t.shape == (60, 3)
    expected = RigidTransform.from_dual_quat(dq.astype(np.float64))
    assert_same_rotation(q, expected.rotation.as_quat(), dtype)
    assert_close(t, expected.translation, dtype, scale=40)
    eq, et = ref.from_dual_quaternion(dq)
    assert_close(q, eq, dtype, scale=4)
    assert_close(t, et, dtype, scale=40)
    assert (q[:, 3] >= 0).all()  # a constructor


def test_from_dual_quaternion_of_a_zero_real_part_is_a_translation(dtype):
    dq = np.array([[0.0, 0, 0, 0, 1, 2, 3, 4], [-0.0, 0, -0.0, 0, 0.5, 0, 0, 0]], dtype)
    q, t = qk.from_dual_quaternion(dq)
    np.testing.assert_array_equal(q, np.tile(IDENTITY, (2, 1)))
    np.testing.assert_array_equal(t, [[2.0, 4, 6], [1, 0, 0]])
    np.testing.assert_allclose(t, RigidTransform.from_dual_quat(dq.astype(np.float64)).translation, rtol=0, atol=0)


def scipy_normalized(dq):
    """SciPy's own normalization, where this SciPy exposes it (a module function)."""
    module = pytest.importorskip("scipy.spatial.transform._rigid_transform")
    function = getattr(module, "normalize_dual_quaternion", None)
    if function is None:
        pytest.skip("this SciPy has no normalize_dual_quaternion")
    return function(np.asarray(dq, np.float64))


def test_normalize_dual_quaternion_matches_scipy(rng, dtype):
    dq = np.concatenate([quats(rng, 60), 2 * rng.standard_normal((60, 4))], axis=-1).astype(dtype)
    dq[:5, :4] = 0.0  # zero real parts: the identity, the dual part's w removed
    got = qk.normalize_dual_quaternion(dq)
    assert got.dtype == dtype and got.shape == (60, 8)
    expected = scipy_normalized(dq)
    size = np.maximum(1.0, length(dq[:, 4:]) / np.maximum(length(dq[:, :4]), 1e-300))
    assert_within(got, expected, size, dtype, 4)
    assert_within(got, ref.normalize_dual_quaternion(dq), size, dtype, 4)


def test_normalize_dual_quaternion_keeps_the_sign_and_the_pose(rng, dtype):
    dq = np.concatenate([quats(rng, 60), 2 * rng.standard_normal((60, 4))], axis=-1).astype(dtype)
    got = qk.normalize_dual_quaternion(dq)
    np.testing.assert_array_equal(got[:, :4], qk.normalize(dq[:, :4]))
    assert_within(np.sum(got[:, :4] * got[:, 4:], axis=-1)[:, None], 0.0, length(got[:, 4:]), dtype, 8)
    q, t = qk.from_dual_quaternion(dq)
    nq, nt = qk.from_dual_quaternion(got)
    assert_within(nq, q, np.ones(60), dtype, 4)
    assert_within(nt, t, length(t) + 1, dtype, 16)


# --------------------------------------------------------------- round trips


def pose_strategy():
    return st.tuples(quaternion_strategy(), vector_strategy(100.0), dtype_strategy)



@given(pose=pose_strategy())
def test_dual_quaternions_round_trip(pose):
    q, t, dtype = pose
    q, t = q.astype(dtype), t.astype(dtype)
    size = length(t) + eps(dtype)  # t = 0 must come back as exactly that, to rounding
    back_q, back_t = qk.from_dual_quaternion(qk.to_dual_quaternion(q, t))
    assert_same_rotation(back_q, q, dtype, ROUND_TRIP_ULPS)
    assert back_q[3] >= 0
    assert_within(back_t, t, size, dtype, ROUND_TRIP_ULPS)
    dq = qk.to_dual_quaternion(q, t)
    again = qk.to_dual_quaternion(back_q, back_t)
    assert_within(sign_aligned(again, dq), dq, np.maximum(1.0, size / 2), dtype, ROUND_TRIP_ULPS)


@given(pose=pose_strategy())
def test_homogeneous_matrices_round_trip(pose):
    q, t, dtype = pose
    q, t = q.astype(dtype), t.astype(dtype)
    back_q, back_t = qk.pose_from_matrix(qk.pose_to_matrix(q, t))
    assert_same_rotation(back_q, q, dtype, ROUND_TRIP_ULPS)
    np.testing.assert_array_equal(back_t, t)
    m = qk.pose_to_matrix(q, t)
    assert_within(qk.pose_to_matrix(back_q, back_t), m, np.ones(4), dtype, ROUND_TRIP_ULPS)


@given(pose=pose_strategy())
def test_a_pose_and_its_inverse_compose_to_the_identity(pose):
    q, t, dtype = pose
    q, t = q.astype(dtype), t.astype(dtype)
    size = length(t) + eps(dtype)
    qi, ti = qk.invert_pose(q, t)
    for p, s in (qk.compose_poses(q, t, qi, ti), qk.compose_poses(qi, ti, q, t)):
        assert_same_rotation(p, IDENTITY, dtype, ROUND_TRIP_ULPS)
        assert p[3] > 0  # q ⊗ q̂* = |q| [0, 0, 0, 1]
        assert_within(s, np.zeros(3), size, dtype, COMPOSE_ULPS)
    q2, t2 = qk.invert_pose(qi, ti)
    assert_within(q2, q / length(q), np.ones(4), dtype, ROUND_TRIP_ULPS)
    assert_within(t2, t, size, dtype, COMPOSE_ULPS)


@given(pose=pose_strategy(), v=vector_strategy(100.0))
def test_points_round_trip_through_a_pose(pose, v):
    q, t, dtype = pose
    q, t, v = q.astype(dtype), t.astype(dtype), v.astype(dtype)
    size = length(t) + length(v) + eps(dtype)
    assert_within(qk.inverse_transform(q, t, qk.transform(q, t, v)), v, size, dtype, COMPOSE_ULPS)
    qi, ti = qk.invert_pose(q, t)
    assert_within(qk.transform(qi, ti, v), qk.inverse_transform(q, t, v), size, dtype, COMPOSE_ULPS)


@given(
    real=quaternion_strategy(bound=4.0, min_norm=0.05),
    dual=quaternion_strategy(bound=20.0, min_norm=0.0),
    dtype=dtype_strategy,
)
def test_any_dual_quaternion_round_trips_through_its_pose(real, dual, dtype):
    dq = np.concatenate([real, dual]).astype(dtype)
    unit = qk.normalize_dual_quaternion(dq)
    q, t = qk.from_dual_quaternion(dq)
    size = 2 * length(dq[4:]) / length(dq[:4]) + eps(dtype)  # the bound on |t|
    assert_within(sign_aligned(qk.to_dual_quaternion(q, t), unit), unit, np.maximum(1.0, size), dtype, 16)
    again_q, again_t = qk.from_dual_quaternion(unit)
    assert_within(again_q, q, np.ones(4), dtype, ROUND_TRIP_ULPS)
    assert_within(again_t, t, size, dtype, ROUND_TRIP_ULPS)


# ------------------------------------------------------------------ conventions


def test_the_zero_quaternion_is_the_identity_rotation_of_a_pose(dtype):
    # As in rotate and to_matrix: a pose (0, t) is the translation by t.
    zero, t, v = np.zeros(4, dtype), np.array([1.0, 2, 3], dtype), np.array([0.5, -1, 4], dtype)
    qi, ti = qk.invert_pose(zero, t)
    np.testing.assert_array_equal(qi, IDENTITY)
    np.testing.assert_array_equal(ti, -t)
    np.testing.assert_array_equal(qk.inverse_transform(zero, t, v), v - t)
    np.testing.assert_array_equal(qk.to_dual_quaternion(zero, t), [0, 0, 0, 1, 0.5, 1, 1.5, 0])
    q, s = qk.compose_poses(zero, t, IDENTITY.astype(dtype), v)
    np.testing.assert_array_equal(q, zero)
    np.testing.assert_array_equal(s, v + t)


def test_constructors_give_w_nonnegative_and_operations_keep_the_sign(rng, dtype):
    q, t = poses(rng, 100, dtype)
    q[:, 3] = -np.abs(q[:, 3])
    m = qk.pose_to_matrix(q, t)
    dq = qk.to_dual_quaternion(q, t)
    assert (qk.pose_from_matrix(m)[0][:, 3] >= 0).all()
    assert (qk.from_dual_quaternion(dq)[0][:, 3] >= 0).all()
    assert (dq[:, 3] < 0).all()  # to_dual_quaternion keeps q's sign
    assert (qk.normalize_dual_quaternion(dq)[:, 3] < 0).all()
    assert (qk.invert_pose(q, t)[0][:, 3] < 0).all()
    identity = np.broadcast_to(IDENTITY.astype(dtype), q.shape)
    assert (qk.compose_poses(q, t, identity, t)[0][:, 3] < 0).all()


#: (function, its arguments from a pose, and where to put one NaN: (argument, index
#: into the second element) in the rotation and in the translation).
NAN_CASES = {
    "compose_poses": (lambda q, t: (q, t, q, t), [(0, (0,)), (3, (1,))]),
    "invert_pose": (lambda q, t: (q, t), [(0, (3,)), (1, (2,))]),
    "pose_from_matrix": (lambda q, t: (qk.pose_to_matrix(q, t),), [(0, (0, 0)), (0, (1, 3))]),
    "from_dual_quaternion": (lambda q, t: (qk.to_dual_quaternion(q, t),), [(0, (2,)), (0, (5,))]),
}


@pytest.mark.parametrize("name", list(NAN_CASES))
def test_a_nan_anywhere_in_a_pose_makes_the_whole_pose_nan(name, rng, dtype):
    # One NaN component, in the rotation or in the translation: both outputs NaN
    # throughout in that element, quietly; the other element is untouched.
    make, places = NAN_CASES[name]
    q, t = poses(rng, 2, dtype)
    for argument, index in places:
        args = [np.array(a) for a in make(q, t)]
        args[argument][(1,) + index] = np.nan
        for g in getattr(qk, name)(*args):
            assert np.isnan(g[1]).all() and not np.isnan(g[0]).any(), (name, argument, index, g)


def test_nan_in_a_translation_reaches_the_whole_dual_quaternion(dtype):
    dq = qk.to_dual_quaternion(np.array([0.0, 0, 0, 1], dtype), np.array([1.0, np.nan, 0], dtype))
    assert np.isnan(dq).all()
    bad = np.array([0.0, 0, 0, 1, 0, 0, np.nan, 0], dtype)
    assert np.isnan(qk.normalize_dual_quaternion(bad)).all()
