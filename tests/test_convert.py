"""quatkit.convert against SciPy's Rotation, closed forms, and the GLM traps."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import quatkit as qk
import reference as ref
from conftest import (
    IDENTITY,
    assert_close,
    assert_same_quat_up_to_sign,
    dtype_strategy,
    near_half_turns,
    quaternion_strategy,
    quats,
    sign_aligned,
    unit_quats,
    unit_vectors,
    vector_strategy,
    vectors,
)


def assert_rotation_matrix(m, dtype=np.float64):
    """Orthonormal with determinant +1 (batched over leading axes)."""
    m = np.asarray(m, dtype=np.float64)
    eye = np.broadcast_to(np.eye(3), m.shape)
    assert_close(np.swapaxes(m, -1, -2) @ m, eye, dtype, scale=4)
    assert_close(np.linalg.det(m), np.ones(m.shape[:-2]), dtype, scale=4)


def assert_constructor_result(q, dtype=np.float64):
    """A constructor's quaternion: unit, w >= 0 (CONVENTIONS.md)."""
    q = np.asarray(q)
    assert q.dtype == dtype
    assert np.all(q[..., 3] >= 0), q[q[..., 3] < 0]
    assert_close(np.linalg.norm(q.astype(np.float64), axis=-1), 1.0, dtype, scale=2)


# --------------------------------------------------------------- to_matrix


def test_to_matrix_matches_scipy(rng, dtype):
    q = quats(rng, 100)
    got = qk.to_matrix(q.astype(dtype))
    assert got.dtype == dtype and got.shape == (100, 3, 3)
    assert_close(got, Rotation.from_quat(q).as_matrix(), dtype, scale=4)


def test_to_matrix_matches_reference_text(rng, dtype):
    q = quats(rng, (3, 7)).astype(dtype)
    assert_close(qk.to_matrix(q), ref.to_matrix(q), dtype, scale=4)


def test_to_matrix_acts_on_column_vectors(rng):
    q, v = unit_quats(rng, 30), vectors(rng, 30)
    m = qk.to_matrix(q)
    assert_close(np.einsum("nij,nj->ni", m, v), Rotation.from_quat(q).apply(v), scale=5)


def test_to_matrix_quarter_turn_about_z(dtype):
    s = np.sin(np.pi / 4)
    m = qk.to_matrix(np.array([0.0, 0.0, s, s], dtype=dtype))
    assert_close(m, [[0.0, -1, 0], [1, 0, 0], [0, 0, 1]], dtype)


def test_to_matrix_of_non_unit_is_still_a_rotation(rng, dtype):
    # GLM trap: glm::mat3_cast assumes |q| = 1 and would return a scaled, skewed matrix.
    q = unit_quats(rng, 50)
    for scale in (3.0, 0.2, 1e3):
        m = qk.to_matrix((scale * q).astype(dtype))
        assert_rotation_matrix(m, dtype)
        assert_close(m, Rotation.from_quat(q).as_matrix(), dtype, scale=4)


def test_to_matrix_of_3q_single_example():
    q = np.array([0.0, 0.0, np.sin(0.3), np.cos(0.3)])
    m = qk.to_matrix(3 * q)
    assert_rotation_matrix(m)
    np.testing.assert_allclose(m, qk.to_matrix(q), atol=1e-15)


def test_to_matrix_of_zero_is_identity_without_warning(dtype):
    m = qk.to_matrix(np.zeros((2, 4), dtype=dtype))  # any warning fails (filterwarnings = error)
    np.testing.assert_array_equal(m, np.broadcast_to(np.eye(3), (2, 3, 3)))
    with np.errstate(all="raise"):
        np.testing.assert_array_equal(qk.to_matrix(np.zeros(4)), np.eye(3))


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1e200, 1e-200, 1e155])
def test_to_matrix_huge_and_tiny(scale):
    # [1, 1, 0, 0]/√2 is a half turn about (1, 1, 0)/√2: R = 2uuᵀ − I.
    m = qk.to_matrix(np.array([scale, scale, 0.0, 0.0]))  # no overflow warning allowed
    assert np.isfinite(m).all()
    np.testing.assert_allclose(m, [[0.0, 1, 0], [1, 0, 0], [0, 0, -1]], atol=1e-15)


def test_to_matrix_huge_float32():
    m = qk.to_matrix(np.array([1e30, 1e30, 0, 0], dtype=np.float32))
    np.testing.assert_allclose(m, [[0.0, 1, 0], [1, 0, 0], [0, 0, -1]], atol=1e-6)


@given(q=quaternion_strategy(bound=10.0, min_norm=1e-2), dtype=dtype_strategy)
def test_to_matrix_is_orthonormal_with_det_one(q, dtype):
    assert_rotation_matrix(qk.to_matrix(q.astype(dtype)), dtype)


# ------------------------------------------------------------- from_matrix


def test_from_matrix_matches_scipy(rng, dtype):
    r = Rotation.from_quat(unit_quats(rng, 200))
    got = qk.from_matrix(r.as_matrix().astype(dtype))
    assert got.shape == (200, 4)
    assert_constructor_result(got, dtype)
    assert_same_quat_up_to_sign(got, r.as_quat(), dtype, scale=4)


def test_from_matrix_returns_nonnegative_w_near_half_turns(rng, dtype):
    # GLM trap: glm::quat_cast may return w < 0, most often near half turns where the
    # largest component is x, y or z.
    q = near_half_turns(rng, 400)
    m = Rotation.from_quat(q).as_matrix()
    got = qk.from_matrix(m.astype(dtype))
    assert_constructor_result(got, dtype)
    assert_same_quat_up_to_sign(got, q, dtype, scale=4)


def test_from_matrix_returns_nonnegative_w_everywhere(rng):
    q = unit_quats(rng, 2000)
    got = qk.from_matrix(Rotation.from_quat(q).as_matrix())
    assert_constructor_result(got)
    assert_close(got, np.where(q[:, 3:] < 0, -q, q), scale=4)


@pytest.mark.parametrize(
    "m, expected",
    [
        (np.eye(3), [0.0, 0, 0, 1]),
        (np.diag([1.0, -1, -1]), [1.0, 0, 0, 0]),  # half turns: each branch of Shoemake's method
        (np.diag([-1.0, 1, -1]), [0.0, 1, 0, 0]),
        (np.diag([-1.0, -1, 1]), [0.0, 0, 1, 0]),
        ([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]], [0.0, 0, np.sqrt(0.5), np.sqrt(0.5)]),
        ([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]], [np.sqrt(0.5), np.sqrt(0.5), 0, 0]),
    ],
)
def test_from_matrix_closed_forms(m, expected, dtype):
    got = qk.from_matrix(np.array(m, dtype=dtype))
    assert got[3] >= 0
    assert_same_quat_up_to_sign(got, expected, dtype)


def test_from_matrix_of_exact_half_turns_whatever_the_signs_of_their_zeros(dtype):
    # The identity and the half turns about x, y and z, with each of their six zero
    # entries +0 or -0: always the same quaternion, its zeros +0 (a -0 in w would have
    # the w >= 0 rule negate the whole quaternion).
    cases = [(np.eye(3), [0, 0, 0, 1]), (np.diag([1.0, -1, -1]), [1, 0, 0, 0]),
             (np.diag([-1.0, 1, -1]), [0, 1, 0, 0]), (np.diag([-1.0, -1, 1]), [0, 0, 1, 0])]
    off_diagonal = [(r, c) for r in range(3) for c in range(3) if r != c]
    for m, expected in cases:
        batch = np.repeat(m[None].astype(dtype), 64, axis=0)
        for k in range(64):
            for bit, (r, c) in enumerate(off_diagonal):
                if k >> bit & 1:
                    batch[k, r, c] = -0.0
        got = qk.from_matrix(batch)
        np.testing.assert_array_equal(got, np.broadcast_to(np.asarray(expected, dtype), got.shape))
        assert not np.signbit(got).any()


@given(q=quaternion_strategy(bound=5.0, min_norm=0.05), dtype=dtype_strategy)
def test_from_matrix_inverts_to_matrix(q, dtype):
    q = q.astype(dtype)
    got = qk.from_matrix(qk.to_matrix(q))
    assert_constructor_result(got, dtype)
    assert_same_quat_up_to_sign(got, ref.normalize(q), dtype, scale=10)


def test_to_matrix_inverts_from_matrix(rng, dtype):
    m = Rotation.from_quat(unit_quats(rng, 100)).as_matrix().astype(dtype)
    assert_close(qk.to_matrix(qk.from_matrix(m)), m, dtype, scale=4)


def polar_rotation(m):
    """The rotation nearest m in the Frobenius norm (det m > 0), the orthogonal factor of
    m's polar decomposition, in long double: Newton's iteration X ← (X + X⁻ᵀ) / 2 with
    X⁻ᵀ = cofactors / det (quadratic convergence). LAPACK's SVD (numpy's, and SciPy's
    from_matrix through it) is off by up to 27 ulp on noisy matrices."""
    x = np.asarray(m, dtype=np.longdouble)
    for _ in range(60):
        c0, c1, c2 = x[..., :, 0], x[..., :, 1], x[..., :, 2]
        cofactors = np.stack([np.cross(c1, c2), np.cross(c2, c0), np.cross(c0, c1)], axis=-1)
        det = np.sum(c0 * np.cross(c1, c2), axis=-1)
        x, before = 0.5 * (x + cofactors / det[..., None, None]), x
        if np.array_equal(x, before):
            break
    return x


def nearest_rotation_error(got, m):
    """Angle (radians) from the rotation of each quaternion to the rotation nearest m,
    in long double: |e| for Rᵀ P = I + [e]× + O(e²)."""
    q = np.asarray(got, dtype=np.longdouble)
    x, y, z, w = np.moveaxis(q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True)), -1, 0)
    r = np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                  np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                  np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)
    d = np.swapaxes(r, -1, -2) @ polar_rotation(m)
    e = np.stack([d[..., 2, 1] - d[..., 1, 2], d[..., 0, 2] - d[..., 2, 0], d[..., 1, 0] - d[..., 0, 1]], -1) / 2
    return np.sqrt(np.sum(e * e, axis=-1)).astype(np.float64)


def perturbed_matrices(rng, n):
    """Matrices with det > 0 and their kinds: rotations scaled (1e-3 to 1e3), with
    noise of 1e-3, sheared by up to 0.1, scaled unevenly along axes, and near half
    turns (where Shoemake's method changes branch) with noise of 1e-4."""
    r = Rotation.from_quat(unit_quats(rng, n)).as_matrix()
    k = n // 5
    m = r.copy()
    m[:k] *= 10.0 ** rng.uniform(-3, 3, (k, 1, 1))
    m[k : 2 * k] += 1e-3 * rng.normal(size=(k, 3, 3))
    shear = np.eye(3) + np.triu(rng.uniform(-0.1, 0.1, (k, 3, 3)), 1)
    m[2 * k : 3 * k] = r[2 * k : 3 * k] @ shear
    m[3 * k : 4 * k] = r[3 * k : 4 * k] * rng.uniform(0.5, 2, (k, 1, 3))
    half = Rotation.from_quat(near_half_turns(rng, n - 4 * k)).as_matrix()
    m[4 * k :] = half + 1e-4 * rng.normal(size=half.shape)
    return m


def test_from_matrix_is_the_rotation_nearest_any_matrix_with_positive_determinant(rng, dtype):
    m = perturbed_matrices(rng, 2000)
    assert (np.linalg.det(m) > 0).all()
    got = qk.from_matrix(m.astype(dtype))
    assert_constructor_result(got, dtype)
    m_seen = m.astype(dtype).astype(np.float64)
    eps = np.finfo(dtype).eps
    err = nearest_rotation_error(got, m_seen)
    assert err.max() <= (6 if dtype == np.float64 else 3) * eps, err.max() / eps
    # SciPy's from_matrix also returns the nearest rotation, to its SVD's rounding
    scipy = Rotation.from_matrix(m_seen).as_quat(canonical=True)
    np.testing.assert_allclose(sign_aligned(got, scipy), scipy, rtol=0, atol=1e-13 if dtype == np.float64 else 1e-6)


@pytest.mark.parametrize("exponent", [-1000, -300, -40, -1, 1, 40, 300, 1000])
def test_from_matrix_of_a_scaled_rotation_is_the_rotation(rng, dtype, exponent):
    # c R for any c > 0: the rotation R, down to tiny and up to huge entries, with no
    # warning; scaling by a power of two (entries staying normal) gives the same bits.
    fi = np.finfo(dtype)
    exponent = int(np.clip(exponent, fi.minexp + 60 if dtype == np.float64 else fi.minexp + 40, fi.maxexp - 2))
    q = unit_quats(rng, 64)
    r = Rotation.from_quat(q).as_matrix()
    got = qk.from_matrix((r * 2.0**exponent).astype(dtype))
    np.testing.assert_array_equal(got, qk.from_matrix((r * 2.0).astype(dtype)))
    assert_same_quat_up_to_sign(got, q, dtype, scale=4)
    got = qk.from_matrix((r * 3.0**exponent if abs(exponent) < 40 else r * 10.0**-30).astype(dtype))
    assert_same_quat_up_to_sign(got, q, dtype, scale=4)


def test_from_matrix_without_a_positive_determinant_is_nan_with_a_warning(rng, dtype):
    # Reflections, singular matrices and the zero matrix have no nearest rotation in
    # the sense above; each gives NaN, and its neighbours in the batch are unaffected.
    bad = np.array([np.diag([1.0, 1, -1]), -np.eye(3), np.zeros((3, 3)), np.diag([1.0, 1, 0]),
                    [[1.0, 2, 3], [4, 5, 6], [7, 8, 9]], 2 * Rotation.from_rotvec([0.3, 0.2, 0.1]).as_matrix() @ np.diag([1.0, -1, 1])])
    m = Rotation.from_quat(unit_quats(rng, 64)).as_matrix()
    places = [3, 17, 18, 40, 41, 63]
    expected = qk.from_matrix(m.astype(dtype))
    m[places] = bad
    with pytest.warns(RuntimeWarning, match="invalid value encountered in from_matrix"):
        got = qk.from_matrix(m.astype(dtype))
    assert np.isnan(got[places]).all()
    rest = np.setdiff1d(np.arange(64), places)
    np.testing.assert_array_equal(got[rest], expected[rest])
    with pytest.warns(RuntimeWarning, match="invalid value"):
        assert np.isnan(qk.from_matrix(np.diag([1.0, 1, -1]).astype(dtype))).all()


def test_from_matrix_of_nan_and_infinite_entries_is_nan_without_a_warning(dtype):
    for value in (np.nan, np.inf, -np.inf):
        m = np.eye(3, dtype=dtype)
        m[1, 2] = value
        assert np.isnan(qk.from_matrix(m)).all()


def test_from_matrix_of_a_rotation_by_a_tiny_angle(dtype):
    # Entries whose products underflow (the fast path's orthonormality test squares
    # them, as Shoemake's normalization does) are still a rotation: by θ about z,
    # q = [0, 0, sin(θ/2), cos(θ/2)], with no warning but numpy's silent underflow.
    theta = dtype(1e-200 if dtype == np.float64 else 1e-30)
    m = np.eye(3, dtype=dtype)
    m[1, 0], m[0, 1] = theta, -theta
    batch = np.repeat(m[None], 40, axis=0)
    batch[7] = 2 * np.eye(3)  # off the fast path: the block is computed element by element
    with np.errstate(all="raise", under="ignore"):
        got = qk.from_matrix(batch)
    expected = np.broadcast_to(np.array([0, 0, theta / 2, 1], dtype), got.shape).copy()
    expected[7] = [0, 0, 0, 1]
    np.testing.assert_array_equal(got, expected)


def test_from_matrix_is_continuous_across_the_fast_path_bound(rng, dtype):
    # Rotation matrices perturbed by 0 to 40 ulp: those within 16 ulp of orthonormal
    # take Shoemake's method, the others the eigenvector; either is within a few ulp
    # of the nearest rotation, and each element's result does not depend on its
    # neighbours in the batch.
    eps = np.finfo(dtype).eps
    q = unit_quats(rng, 4096)
    r = Rotation.from_quat(q).as_matrix()
    size = np.repeat(np.linspace(0, 40, 64), 64)[:, None, None]
    m = (r * (1 + size * eps * rng.uniform(-1, 1, r.shape))).astype(dtype)
    got = qk.from_matrix(m)
    err = nearest_rotation_error(got, m.astype(np.float64))
    assert err.max() <= 24 * eps, err.max() / eps
    alone = np.concatenate([qk.from_matrix(m[i : i + 1]) for i in range(0, 4096, 37)])
    np.testing.assert_array_equal(alone, got[::37])


# ---------------------------------------------------------- from_axis_angle


def test_from_axis_angle_matches_scipy(rng, dtype):
    axis, angle = unit_vectors(rng, 100), rng.uniform(-2 * np.pi, 2 * np.pi, size=100)
    got = qk.from_axis_angle(axis.astype(dtype), angle.astype(dtype))
    assert_constructor_result(got, dtype)
    expected = Rotation.from_rotvec(axis * angle[:, None]).as_quat()
    assert_same_quat_up_to_sign(got, expected, dtype, scale=4)


def test_from_axis_angle_closed_forms():
    np.testing.assert_allclose(qk.from_axis_angle([0.0, 0, 1], np.pi / 2), [0, 0, np.sqrt(0.5), np.sqrt(0.5)])
    # 270° about z is −90° about z: w >= 0 picks [0, 0, −sin(π/4), cos(π/4)].
    np.testing.assert_allclose(
        qk.from_axis_angle([0.0, 0, 1], 3 * np.pi / 2), [0, 0, -np.sqrt(0.5), np.sqrt(0.5)], atol=1e-15
    )
    np.testing.assert_allclose(qk.from_axis_angle([1.0, 0, 0], 2 * np.pi), IDENTITY, atol=1e-15)


def test_from_axis_angle_non_unit_axis(rng, dtype):
    axis, angle = unit_vectors(rng, 50), rng.uniform(0, np.pi, size=50)
    expected = qk.from_axis_angle(axis.astype(dtype), angle.astype(dtype))
    for scale in (7.0, 1e-3, 1e5):
        got = qk.from_axis_angle((scale * axis).astype(dtype), angle.astype(dtype))
        assert_constructor_result(got, dtype)
        assert_close(got, expected, dtype)


def test_from_axis_angle_zero_axis_is_identity(dtype):
    got = qk.from_axis_angle(np.zeros((3, 3), dtype=dtype), np.array([0.0, 1.0, 4.0], dtype=dtype))
    np.testing.assert_array_equal(got, np.broadcast_to(IDENTITY, (3, 4)))


def test_from_axis_angle_broadcasts_angle(rng):
    axis = unit_vectors(rng, 1)[0]
    angle = np.linspace(0, np.pi, 7)
    got = qk.from_axis_angle(axis, angle)
    assert got.shape == (7, 4)
    assert_close(got, Rotation.from_rotvec(axis * angle[:, None]).as_quat())


# ------------------------------------------------------------ to_axis_angle


def test_to_axis_angle_matches_scipy(rng, dtype):
    q = quats(rng, 100)
    axis, angle = qk.to_axis_angle(q.astype(dtype))
    assert axis.dtype == dtype and angle.dtype == dtype
    assert axis.shape == (100, 3) and angle.shape == (100,)
    assert np.all((angle >= 0) & (angle <= np.pi))
    assert_close(np.linalg.norm(axis.astype(np.float64), axis=-1), 1.0, dtype)
    rotvec = Rotation.from_quat(q).as_rotvec()
    assert_close(angle, np.linalg.norm(rotvec, axis=-1), dtype, scale=4)
    assert_close(axis * angle[:, None], rotvec, dtype, scale=4)


def test_to_axis_angle_returns_a_tuple():
    result = qk.to_axis_angle(IDENTITY)
    assert isinstance(result, tuple) and len(result) == 2


@pytest.mark.parametrize("q", [[0.0, 0, 0, 1], [0.0, 0, 0, -1], [0.0, 0, 0, 5]])
def test_to_axis_angle_of_identity(q, dtype):
    axis, angle = qk.to_axis_angle(np.array(q, dtype=dtype))
    np.testing.assert_array_equal(axis, [0.0, 0, 1])
    assert angle == 0.0


def test_to_axis_angle_half_turn(dtype):
    axis, angle = qk.to_axis_angle(np.array([0.0, 2.0, 0, 0], dtype=dtype))
    assert_close(angle, np.pi, dtype)
    assert_close(np.abs(axis), [0.0, 1, 0], dtype)


def test_to_axis_angle_is_sign_blind(rng, dtype):
    q = quats(rng, 50).astype(dtype)
    a1, t1 = qk.to_axis_angle(q)
    a2, t2 = qk.to_axis_angle(-q)
    assert_close(a1, a2, dtype)
    assert_close(t1, t2, dtype)


def test_axis_angle_round_trip(rng, dtype):
    q = unit_quats(rng, 100).astype(dtype)
    axis, angle = qk.to_axis_angle(q)
    assert_same_quat_up_to_sign(qk.from_axis_angle(axis, angle), q, dtype, scale=4)


# ------------------------------------------------------- rotation vectors


def test_from_rotvec_matches_scipy(rng, dtype):
    r = vectors(rng, 100, scale=2.0)  # |r| up to ~7: beyond π too
    got = qk.from_rotvec(r.astype(dtype))
    assert_constructor_result(got, dtype)
    assert_same_quat_up_to_sign(got, Rotation.from_rotvec(r).as_quat(), dtype, scale=4)


@pytest.mark.parametrize("angle", [1e-10, 1e-7, 1e-4, 0.0])
def test_from_rotvec_near_zero(angle, rng):
    r = unit_vectors(rng, 20) * angle
    got = qk.from_rotvec(r)
    assert_constructor_result(got)
    expected = Rotation.from_rotvec(r).as_quat()
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=0)
    np.testing.assert_allclose(got[:, :3], r / 2, rtol=1e-8, atol=0)  # sin(θ/2)/θ → 1/2, no 0/0


@pytest.mark.parametrize("delta", [0.0, 1e-9, -1e-9, 1e-5, -1e-5])
def test_from_rotvec_near_pi(delta, rng):
    r = unit_vectors(rng, 20) * (np.pi + delta)
    got = qk.from_rotvec(r)
    assert_constructor_result(got)
    assert_same_quat_up_to_sign(got, Rotation.from_rotvec(r).as_quat())


def test_to_rotvec_matches_scipy(rng, dtype):
    q = quats(rng, 200)
    got = qk.to_rotvec(q.astype(dtype))
    assert got.dtype == dtype and got.shape == (200, 3)
    assert np.all(np.linalg.norm(got.astype(np.float64), axis=-1) <= np.pi * (1 + 1e-6))
    assert_close(got, Rotation.from_quat(q).as_rotvec(), dtype, scale=4)


@pytest.mark.parametrize("angle", [1e-10, 1e-7, 1e-4])
def test_to_rotvec_near_zero(angle, rng):
    q = Rotation.from_rotvec(unit_vectors(rng, 20) * angle).as_quat()
    expected = Rotation.from_quat(q).as_rotvec()
    np.testing.assert_allclose(qk.to_rotvec(q), expected, rtol=1e-9, atol=0)
    np.testing.assert_allclose(qk.to_rotvec(-q), expected, rtol=1e-9, atol=0)
    np.testing.assert_allclose(qk.to_rotvec(3 * q), expected, rtol=1e-9, atol=0)


def test_to_rotvec_of_identity_is_zero(dtype):
    np.testing.assert_array_equal(qk.to_rotvec(IDENTITY.astype(dtype)), [0.0, 0, 0])


def test_to_rotvec_near_pi(rng):
    q = near_half_turns(rng, 200, eps=1e-6)
    got = qk.to_rotvec(q)
    norms = np.linalg.norm(got, axis=-1)
    # |r| <= π up to the rounding of r's three components (an ulp of π, no more).
    assert np.all(norms <= np.pi * (1 + 2 * np.finfo(float).eps))
    np.testing.assert_allclose(norms, Rotation.from_quat(q).magnitude(), rtol=1e-12)
    # At exactly π the axis sign is free; elsewhere it must match SciPy.
    expected = Rotation.from_quat(q).as_rotvec()
    flip = np.sum(got * expected, axis=-1, keepdims=True) < 0
    assert np.all(flip[:, 0] <= (np.abs(q[:, 3]) < 1e-15))
    assert_close(np.where(flip, -got, got), expected, scale=4)


def test_to_rotvec_ignores_scale_and_sign(rng, dtype):
    q = unit_quats(rng, 50)
    expected = Rotation.from_quat(q).as_rotvec()
    for s in (-1.0, 4.0, -0.25):
        assert_close(qk.to_rotvec((s * q).astype(dtype)), expected, dtype, scale=4)


@given(r=vector_strategy(bound=3.0), dtype=dtype_strategy)
def test_rotvec_round_trip(r, dtype):
    r = r.astype(dtype)
    assert_constructor_result(qk.from_rotvec(r), dtype)
    if np.linalg.norm(r.astype(np.float64)) < np.pi - 1e-3:  # inside the principal ball
        assert_close(qk.to_rotvec(qk.from_rotvec(r)), r, dtype, scale=4)


@given(angle=st.floats(-10.0, 10.0), dtype=dtype_strategy)
def test_from_axis_angle_constructor_contract(angle, dtype):
    q = qk.from_axis_angle(np.array([1.0, -2.0, 0.5], dtype=dtype), np.asarray(angle, dtype=dtype))
    assert_constructor_result(q, dtype)
