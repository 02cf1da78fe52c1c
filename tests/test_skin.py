"""Skinning and the mean of poses against SciPy's RigidTransform and separately written
pure-NumPy blends: linear blend skinning and dual-quaternion linear blending, their
closed forms (one bone, equal bones, zero and unnormalized weights, the hemisphere
flip, the candy wrapper), results independent of the thread count, and the errors;
mean_pose against RigidTransform.mean over every axis rule."""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.spatial.transform import RigidTransform, Rotation

import quatkit as qk
from conftest import assert_close, quats, vectors

METHODS = ["dual_quaternion", "linear"]


# ------------------------------------------------------ pure-NumPy references


def linear_blend(q, t, bones, weights, points):
    """Σ w_k (R_k p + t_k) / Σ w_k, R_k SciPy's matrix of q_k; p where Σ w_k = 0."""
    r = Rotation.from_quat(q).as_matrix()
    moved = np.einsum("nkij,nj->nki", r[bones], points) + t[bones]
    total = weights.sum(axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        blended = np.einsum("nk,nki->ni", weights, moved) / total
    return np.where(total == 0, points, blended)


def dual_quaternion_blend(q, t, bones, weights, points):
    """Kavan et al.'s DLB: SciPy's unit dual quaternions of the bones, each negated
    where its real part's dot product with the vertex's first bone's is negative,
    summed with the weights, and applied as SciPy's RigidTransform.from_dual_quat
    (which normalizes); p where Σ w_k = 0."""
    d = RigidTransform.from_components(t, Rotation.from_quat(q)).as_dual_quat()
    g = d[bones]  # (N, K, 8)
    sign = np.where(np.einsum("nki,ni->nk", g[..., :4], g[:, 0, :4]) < 0, -1.0, 1.0)
    blended = np.einsum("nk,nki->ni", weights * sign, g)
    total = weights.sum(axis=-1)
    safe = np.where(total[:, None] == 0, d[0], blended)
    moved = np.stack([RigidTransform.from_dual_quat(b).apply(p) for b, p in zip(safe, points)])
    return np.where(total[:, None] == 0, points, moved)


REFERENCES = {"linear": linear_blend, "dual_quaternion": dual_quaternion_blend}


def mesh(rng, n=200, b=6, k=4):
    """A bone table of b poses and n vertices with k influences each, weights in [0, 1)."""
    q, t = quats(rng, b), vectors(rng, b, 2.0)
    bones = rng.integers(0, b, size=(n, k))
    weights = rng.uniform(0.0, 1.0, size=(n, k))
    return q, t, bones, weights, vectors(rng, n)


# ------------------------------------------------------------------ skinning


@pytest.mark.parametrize("method", METHODS)
def test_skin_matches_the_numpy_reference(method, rng, dtype):
    q, t, bones, weights, points = mesh(rng)
    expected = REFERENCES[method](q, t, bones, weights, points)
    got = qk.skin(q.astype(dtype), t.astype(dtype), bones, weights.astype(dtype), points.astype(dtype), method=method)
    assert got.dtype == dtype and got.shape == points.shape
    assert_close(got, expected, dtype, scale=30)


@pytest.mark.parametrize("method", METHODS)
def test_one_bone_of_weight_one_is_transform(method, rng):
    q, t, _, _, points = mesh(rng, 50)
    bones = rng.integers(0, len(q), size=(50, 1))
    got = qk.skin(q, t, bones, np.ones((50, 1)), points, method=method)
    expected = RigidTransform.from_components(t[bones[:, 0]], Rotation.from_quat(q[bones[:, 0]])).apply(points)
    assert_close(got, expected, scale=10)


@pytest.mark.parametrize("method", METHODS)
def test_equal_bones_blend_to_that_bone(method, rng):
    # Two copies of one pose, one of them negated (the same rotation): any weights.
    q, t = quats(rng, 1), vectors(rng, 1)
    table_q, table_t = np.concatenate([q, -2.0 * q]), np.concatenate([t, t])
    points = vectors(rng, 40)
    weights = rng.uniform(0.1, 1.0, size=(40, 2))
    got = qk.skin(table_q, table_t, np.tile([0, 1], (40, 1)), weights, points, method=method)
    expected = RigidTransform.from_components(t[0], Rotation.from_quat(q[0])).apply(points)
    assert_close(got, expected, scale=10)


@pytest.mark.parametrize("method", METHODS)
def test_weights_need_not_sum_to_one(method, rng):
    q, t, bones, weights, points = mesh(rng, 60)
    scaled = qk.skin(q, t, bones, 7.5 * weights, points, method=method)
    assert_close(scaled, qk.skin(q, t, bones, weights / weights.sum(-1, keepdims=True), points, method=method), scale=10)


@pytest.mark.parametrize("method", METHODS)
def test_zero_total_weight_leaves_the_vertex_where_it_is(method, rng):
    q, t, bones, weights, points = mesh(rng, 30)
    weights[::3] = 0.0
    got = qk.skin(q, t, bones, weights, points, method=method)
    np.testing.assert_array_equal(got[::3], points[::3])
    # no influences at all (K = 0): every vertex stays
    np.testing.assert_array_equal(qk.skin(q, t, np.zeros((30, 0), int), np.zeros((30, 0)), points, method=method), points)


def test_dual_quaternion_blend_flips_bones_to_the_first_bones_hemisphere():
    # q and -q are one rotation: without the flip their sum would cancel.
    q = np.array([[0.0, 0.0, np.sin(0.4), np.cos(0.4)]])
    table = np.concatenate([q, -q])
    t = np.array([[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]])
    points = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 2.0]])
    got = qk.skin(table, t, [[0, 1], [1, 0]], [[0.5, 0.5], [0.5, 0.5]], points)
    assert_close(got, RigidTransform.from_components(t[0], Rotation.from_quat(q[0])).apply(points), scale=4)


def test_candy_wrapper_dual_quaternions_keep_volume_linear_collapses():
    # Bone 1 twists half a turn about x; vertices at the joint weigh both bones equally.
    # Linear blending averages the matrices to diag(1, 0, 0): the ring collapses onto
    # the axis. DLB blends to the quarter turn: the ring keeps its radius.
    q = np.array([[0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0]])
    t = np.zeros((2, 3))
    angle = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
    ring = np.stack([np.full(16, 0.3), np.cos(angle), np.sin(angle)], axis=-1)
    bones, weights = np.tile([0, 1], (16, 1)), np.full((16, 2), 0.5)
    linear = qk.skin(q, t, bones, weights, ring, method="linear")
    dlb = qk.skin(q, t, bones, weights, ring)
    np.testing.assert_allclose(np.linalg.norm(linear[:, 1:], axis=-1), 0.0, atol=1e-15)
    np.testing.assert_allclose(np.linalg.norm(dlb[:, 1:], axis=-1), 1.0, rtol=1e-15)
    quarter = Rotation.from_rotvec([np.pi / 2, 0.0, 0.0]).apply(ring)
    assert_close(dlb, quarter, scale=4)


@pytest.mark.parametrize("method", METHODS)
def test_skin_does_not_depend_on_the_thread_count(method, rng):
    q, t, bones, weights, points = mesh(rng, 200_000, b=20)
    before = qk.get_num_threads()
    try:
        qk.set_num_threads(1)
        one = qk.skin(q, t, bones, weights, points, method=method)
        qk.set_num_threads(3)
        three = qk.skin(q, t, bones, weights, points, method=method)
    finally:
        qk.set_num_threads(before)
    np.testing.assert_array_equal(one, three)


def test_skin_takes_any_integer_dtype_of_bones(rng):
    q, t, bones, weights, points = mesh(rng, 20)
    expected = qk.skin(q, t, bones, weights, points)
    for dtype in (np.int8, np.uint8, np.int32, np.uint32, np.uint64):
        np.testing.assert_array_equal(qk.skin(q, t, bones.astype(dtype), weights, points), expected)


def test_skin_of_a_dask_mesh_matches_numpy(rng):
    da = pytest.importorskip("dask.array")
    q, t, bones, weights, points = mesh(rng, 100)
    lazy = qk.skin(q, t, da.from_array(bones, chunks=(30, 4)), da.from_array(weights, chunks=(30, 4)), points)
    np.testing.assert_array_equal(lazy.compute(), qk.skin(q, t, bones, weights, points))
    bad = bones.copy()
    bad[70, 1] = 6
    lazy = qk.skin(q, t, da.from_array(bad, chunks=(30, 4)), weights, points)
    with pytest.raises(IndexError, match=re.escape("bones[70, 1] = 6")):
        lazy.compute()


def test_out_of_range_bones_raise_index_error_naming_the_vertex(rng):
    q, t, bones, weights, points = mesh(rng, 10, b=5, k=3)
    bones[7, 2] = 9
    message = "skin: `bones` must index the B = 5 bones, got bones[7, 2] = 9"
    for method in METHODS:
        with pytest.raises(IndexError, match=re.escape(message) + "$"):
            qk.skin(q, t, bones, weights, points, method=method)
    bones[7, 2] = 0
    bones[3, 0] = -1  # negative indices are out of range too (no counting from the end)
    with pytest.raises(IndexError, match=re.escape("got bones[3, 0] = -1")):
        qk.skin(q, t, bones, weights, points)


def test_non_integer_bones_raise_type_error(rng):
    q, t, bones, weights, points = mesh(rng, 4)
    for bad in (bones.astype(np.float64), bones.astype(bool)):
        with pytest.raises(TypeError, match=r"^skin: `bones` must be an integer array \(bone indices\), got "):
            qk.skin(q, t, bad, weights, points)


def test_bone_table_shapes_are_checked(rng):
    q, t, bones, weights, points = mesh(rng, 4, b=5)
    with pytest.raises(ValueError, match=re.escape("skin: `t` must have shape (B, 3) with B = 5 as in `q`, got (4, 3)")):
        qk.skin(q, t[:4], bones, weights, points)
    with pytest.raises(ValueError, match=re.escape("skin: `q` must have shape (B, 4), got (2, 5, 4)")):
        qk.skin(np.stack([q, q]), t, bones, weights, points)
    with pytest.raises(ValueError, match=re.escape("skin: `method` must be 'dual_quaternion' or 'linear', got 'cubic'")):
        qk.skin(q, t, bones, weights, points, method="cubic")


# -------------------------------------------------------------- mean of poses


def scipy_mean(q, t, weights=None, axis=None):
    mean = RigidTransform.from_components(t, Rotation.from_quat(q)).mean(weights, axis)
    return mean.rotation.as_quat(), mean.translation


@pytest.mark.parametrize("axis", [None, 0, 1, -1, -2, (0, 2), (2, 0), (-1, 1), (0, 1, 2)])
@pytest.mark.parametrize("weighted", [False, True])
def test_mean_pose_matches_scipy(axis, weighted, rng, dtype):
    q, t = quats(rng, (3, 4, 5)), vectors(rng, (3, 4, 5))
    weights = rng.uniform(0.0, 2.0, size=(3, 4, 5)) if weighted else None
    expected_q, expected_t = scipy_mean(q, t, weights, axis)
    given_w = None if weights is None else weights.astype(dtype)
    got_q, got_t = qk.mean_pose(q.astype(dtype), t.astype(dtype), given_w, axis)
    assert got_q.dtype == dtype and got_t.dtype == dtype
    assert got_q.shape == np.shape(expected_q) and got_t.shape == np.shape(expected_t)
    assert_close(np.where(got_q[..., 3:] < 0, -1, 1) * got_q, np.where(expected_q[..., 3:] < 0, -1, 1) * expected_q, dtype, scale=20)
    assert_close(got_t, expected_t, dtype, scale=20)


def test_mean_pose_rotation_is_mean_and_translation_the_weighted_average(rng):
    q, t, w = quats(rng, 9), vectors(rng, 9), rng.uniform(0.0, 2.0, 9)
    got_q, got_t = qk.mean_pose(q, t, w)
    np.testing.assert_array_equal(got_q, qk.mean(q, w))
    assert_close(got_t, np.average(t, axis=0, weights=w), scale=4)


def test_mean_pose_weights_broadcast_to_the_batch_shape(rng):
    q, t = quats(rng, (2, 6)), vectors(rng, (2, 6))
    w = rng.uniform(0.0, 1.0, 6)
    got = qk.mean_pose(q, t, w, axis=1)
    expected = qk.mean_pose(q, t, np.broadcast_to(w, (2, 6)), axis=1)
    for g, e in zip(got, expected):
        np.testing.assert_array_equal(g, e)


def test_mean_pose_refuses_bad_axes_and_negative_weights(rng):
    q, t = quats(rng, (2, 3)), vectors(rng, (2, 3))
    with pytest.raises(ValueError, match=re.escape("mean_pose: `axis` must name axes of the batch shape (ndim 2), got 2")):
        qk.mean_pose(q, t, axis=2)
    with pytest.raises(ValueError, match=re.escape("mean_pose: `axis` must not repeat an axis, got (0, -2)")):
        qk.mean_pose(q, t, axis=(0, -2))
    with pytest.raises(ValueError, match=re.escape("mean_pose: `weights` must be non-negative")):
        qk.mean_pose(q, t, -np.ones((2, 3)))


def test_mean_pose_of_no_poses_or_no_weight_is_nan(rng):
    q, t = quats(rng, 4), vectors(rng, 4)
    for got in (qk.mean_pose(q[:0], t[:0]), qk.mean_pose(q, t, np.zeros(4))):
        assert np.isnan(got[0]).all() and np.isnan(got[1]).all()
