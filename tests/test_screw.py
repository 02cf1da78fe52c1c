"""Screw motions against SciPy's RigidTransform (from_exp_coords, as_exp_coords, ``**``),
the pure-NumPy reference (tests/reference.py: V as a matrix and a linear solve) and
closed forms: the SE(3) exponential and logarithm, their round trips (hypothesis),
near zero rotation and near a half turn, the exact powers, and screw interpolation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import RigidTransform, Rotation, Slerp

import quatkit as qk
import reference as ref
from conftest import eps, quats, sign_aligned, unit_quats, unit_vectors, vectors


def rigid(q, t):
    return RigidTransform.from_components(np.asarray(t, np.float64), Rotation.from_quat(np.asarray(q, np.float64)))


def components(tf):
    """(q with w >= 0, t) of SciPy's transforms."""
    t, r = tf.as_components()
    q = r.as_quat()
    return np.where(q[..., 3:] < 0, -q, q), t


def twists(rng, n, max_angle=np.pi, dtype=np.float64):
    """Exponential coordinates with rotation angles uniform in [0, max_angle)."""
    w = unit_vectors(rng, n) * rng.uniform(0, max_angle, (n, 1))
    return np.concatenate([w, 3 * vectors(rng, n)], axis=-1).astype(dtype)


def poses(rng, n, dtype=np.float64):
    return quats(rng, n).astype(dtype), (3 * vectors(rng, n)).astype(dtype)


def unit(q):
    q = np.asarray(q, np.float64)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def close(actual, expected, dtype, scale, ulps):
    """|actual − expected| <= ulps eps scale componentwise (scale per element)."""
    error = np.abs(np.asarray(actual, np.float64) - np.asarray(expected, np.float64))
    bound = ulps * eps(dtype) * np.asarray(scale, np.float64)[..., None]
    assert np.all(error <= bound), np.max(error / np.asarray(scale, np.float64)[..., None]) / eps(dtype)


def size(v):
    return np.maximum(np.linalg.norm(np.asarray(v, np.float64), axis=-1), 1.0)


# ------------------------------------------------------------- exp and log


def test_pose_exp_matches_scipy(rng, dtype):
    xi = twists(rng, 80, 3 * np.pi, dtype)
    q, t = qk.pose_exp(xi)
    assert q.dtype == t.dtype == dtype
    expected_q, expected_t = components(RigidTransform.from_exp_coords(xi.astype(np.float64)))
    close(q, expected_q, dtype, np.ones(80), 8)
    close(t, expected_t, dtype, size(xi[:, 3:]) * np.maximum(1, np.linalg.norm(xi[:, :3], axis=-1)), 16)


def test_pose_exp_matches_the_numpy_reference_and_has_nonnegative_w(rng, dtype):
    xi = twists(rng, 80, 2 * np.pi, dtype)
    q, t = qk.pose_exp(xi)
    expected_q, expected_t = ref.pose_exp(xi)
    assert np.all(q[:, 3] >= 0)
    close(q, expected_q, dtype, np.ones(80), 8)
    close(t, expected_t, dtype, size(xi[:, 3:]) * np.maximum(1, np.linalg.norm(xi[:, :3], axis=-1)), 16)


def test_pose_log_matches_scipy(rng, dtype):
    q, t = poses(rng, 80, dtype)
    got = qk.pose_log(q, t)
    assert got.dtype == dtype
    expected = rigid(q, t).as_exp_coords()
    close(got[:, :3], expected[:, :3], dtype, np.ones(80), 8)
    close(got[:, 3:], expected[:, 3:], dtype, size(t), 16)


def test_pose_log_matches_the_numpy_reference(rng, dtype):
    q, t = poses(rng, 80, dtype)
    got = qk.pose_log(q, t)
    expected = ref.pose_log(q, t)
    close(got, expected, dtype, size(t), 16)


def test_pose_log_is_sign_blind_and_its_rotation_is_to_rotvec():
    rng = np.random.default_rng(5)
    q, t = poses(rng, 50)
    assert np.array_equal(qk.pose_log(q, t), qk.pose_log(-q, t))
    assert np.array_equal(qk.pose_log(q, t)[:, :3], qk.to_rotvec(q))


def test_pure_translations_and_pure_rotations_in_closed_form():
    t = np.array([[1.0, -2.0, 3.0], [0.0, 0.0, 0.0]])
    q, got_t = qk.pose_exp(np.concatenate([np.zeros((2, 3)), t], axis=-1))
    assert np.array_equal(q, np.tile([0.0, 0, 0, 1], (2, 1))) and np.array_equal(got_t, t)
    assert np.array_equal(qk.pose_log([0.0, 0, 0, 1], t), np.concatenate([np.zeros((2, 3)), t], axis=-1))
    w = np.array([0.3, -0.4, 1.2])
    q, got_t = qk.pose_exp(np.concatenate([w, np.zeros(3)]))
    np.testing.assert_allclose(q, qk.from_rotvec(w), rtol=0, atol=2e-16)
    assert np.array_equal(got_t, np.zeros(3))


def test_a_screw_along_its_axis_in_closed_form():
    # ω = [0, 0, θ], ρ = [1, 0, h]: the perpendicular part turns into an arc of the
    # circle (sin θ, 1 − cos θ) / θ, the part along ω moves unchanged.
    theta, h = 1.3, 0.7
    q, t = qk.pose_exp([0.0, 0.0, theta, 1.0, 0.0, h])
    expected = [np.sin(theta) / theta, (1 - np.cos(theta)) / theta, h]
    np.testing.assert_allclose(t, expected, rtol=0, atol=4e-16)
    np.testing.assert_allclose(q, [0, 0, np.sin(theta / 2), np.cos(theta / 2)], rtol=0, atol=2e-16)


@pytest.mark.parametrize("angle", [0.0, 1e-300, 1e-20, 1e-9, 1e-5, 1e-3, 0.1, 0.999, 1.0, 1.001, 2.0])
def test_exp_and_log_near_zero_rotation_match_the_series(angle):
    rng = np.random.default_rng(11)
    w = unit_vectors(rng, 20) * angle
    rho = 3 * vectors(rng, 20)
    q, t = qk.pose_exp(np.concatenate([w, rho], axis=-1))
    assert np.all(np.isfinite(t))
    # (SciPy's own switch to its series loses digits around 1e-3: the NumPy reference's
    # series starts below 0.01)
    expected_q, expected_t = ref.pose_exp(np.concatenate([w, rho], axis=-1))
    close(q, expected_q, np.float64, np.ones(20), 4)
    close(t, expected_t, np.float64, size(rho), 8)
    back = qk.pose_log(q, t)
    close(back, np.concatenate([w, rho], axis=-1), np.float64, size(rho), 16)


def test_exp_and_log_near_and_at_a_half_turn():
    rng = np.random.default_rng(12)
    for gap in [0.0, 1e-12, 1e-8, 1e-4]:
        w = unit_vectors(rng, 30) * (np.pi - gap)
        rho = 3 * vectors(rng, 30)
        xi = np.concatenate([w, rho], axis=-1)
        q, t = qk.pose_exp(xi)
        expected_q, expected_t = components(RigidTransform.from_exp_coords(xi))
        close(t, expected_t, np.float64, size(rho), 16)
        close(sign_aligned(q, expected_q), expected_q, np.float64, np.ones(30), 4)
        back = qk.pose_log(q, t)
        assert np.all(np.isfinite(back))
        if gap > 0:
            close(back, xi, np.float64, size(rho), 64)
        # at exactly π either axis sign is the rotation: the pose comes back either way
        again_q, again_t = qk.pose_exp(back)
        close(again_t, t, np.float64, size(rho), 64)


@given(
    st.floats(0.0, np.pi * (1 - 2**-20)),
    st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda a: np.linalg.norm(a) > 0.1),
    st.tuples(*[st.floats(-100.0, 100.0)] * 3),
)
def test_log_of_exp_is_the_coordinates_for_angles_below_a_half_turn(angle, axis, rho):
    w = np.array(axis) / np.linalg.norm(axis) * angle
    xi = np.concatenate([w, rho])
    back = qk.pose_log(*qk.pose_exp(xi))
    close(back[:3], w, np.float64, np.array(1.0), 8)
    scale = max(np.linalg.norm(rho), 1.0) / max(np.pi - angle, 1e-3)
    close(back[3:], np.array(rho), np.float64, np.array(scale), 32)


@given(st.integers(0, 2**32 - 1))
def test_exp_of_log_is_the_pose(seed):
    rng = np.random.default_rng(seed)
    q, t = poses(rng, 4)
    q2, t2 = qk.pose_exp(qk.pose_log(q, t))
    close(sign_aligned(q2, unit(q)), unit(q), np.float64, np.ones(4), 8)
    close(t2, t, np.float64, size(t), 16)


# -------------------------------------------------------------------- powers


def test_pose_power_matches_scipy(rng, dtype):
    q, t = poses(rng, 60, dtype)
    n = rng.uniform(-3, 3, 60).astype(dtype)
    got_q, got_t = qk.pose_power(q, t, n)
    assert got_q.dtype == got_t.dtype == dtype
    tf = rigid(q, t)
    # SciPy's definition in its exponential coordinates (its ** works on the matrix, to
    # about 1e-7: checked loosely)
    expected_q, expected_t = components(RigidTransform.from_exp_coords(n[:, None] * tf.as_exp_coords()))
    assert np.all(got_q[:, 3] >= 0)
    close(got_q, expected_q, dtype, np.ones(60), 16)
    close(got_t, expected_t, dtype, size(t) * np.maximum(1, np.abs(n)), 64)
    powered = [components(tf[k] ** float(n[k])) for k in range(60)]
    np.testing.assert_allclose(got_t, [p[1] for p in powered], rtol=0, atol=1e-5 * np.max(size(t)))
    expected_q = np.array([p[0] for p in powered])
    np.testing.assert_allclose(sign_aligned(got_q, expected_q), expected_q, rtol=0, atol=1e-5)


def test_pose_power_matches_the_numpy_reference_and_broadcasts_n(rng):
    q, t = poses(rng, 1)
    n = np.linspace(-2.4, 2.6, 11)  # none of the exact cases
    got_q, got_t = qk.pose_power(q, t, n)
    assert got_q.shape == (11, 4) and got_t.shape == (11, 3)
    expected_q, expected_t = ref.pose_power(q, t, n)
    close(got_q, expected_q, np.float64, np.ones(11), 16)
    close(got_t, expected_t, np.float64, size(t) * 3, 64)


def test_integer_powers_are_repeated_composition(rng):
    q, t = poses(rng, 20)
    q3, t3 = qk.pose_power(q, t, 3.0)
    p, s = qk.compose_poses(*qk.compose_poses(q, t, q, t), q, t)
    p = unit(p)
    close(sign_aligned(q3, p), p, np.float64, np.ones(20), 16)
    close(t3, s, np.float64, size(t), 64)


def test_the_exact_powers(rng, dtype):
    q, t = poses(rng, 40, dtype)
    got_q, got_t = qk.pose_power(q, t, np.zeros((), dtype))
    assert np.array_equal(got_q, np.tile(np.array([0, 0, 0, 1], dtype), (40, 1)))
    assert np.array_equal(got_t, np.zeros((40, 3), dtype))
    got_q, got_t = qk.pose_power(q, t, np.ones((), dtype))
    assert np.array_equal(got_q, q) and np.array_equal(got_t, t)  # q's norm and sign as given
    inverse_q, inverse_t = qk.invert_pose(q, t)
    got_q, got_t = qk.pose_power(q, t, -np.ones((), dtype))
    assert np.array_equal(got_q, inverse_q) and np.array_equal(got_t, inverse_t)


def test_pose_power_of_nan_is_nan_whatever_n():
    q, t = np.array([0.0, 0, 0, 1]), np.array([np.nan, 0, 0])
    for n in [0.0, 1.0, -1.0, 0.5]:
        assert all(np.isnan(a).all() for a in qk.pose_power(q, t, n))
    assert all(np.isnan(a).all() for a in qk.pose_power(q, [1.0, 2, 3], np.nan))


# -------------------------------------------------------------------- sclerp


def test_sclerp_is_the_power_of_the_relative_motion(rng, dtype):
    q1, t1 = unit_quats(rng, 60).astype(dtype), (3 * vectors(rng, 60)).astype(dtype)
    q2, t2 = unit_quats(rng, 60).astype(dtype), (3 * vectors(rng, 60)).astype(dtype)
    s = rng.uniform(-0.5, 1.5, 60).astype(dtype)
    got_q, got_t = qk.sclerp(q1, t1, q2, t2, s)
    assert got_q.dtype == got_t.dtype == dtype
    # pose1 ∘ (pose1⁻¹ ∘ pose2)^s in SciPy, q2 flipped to q1's hemisphere
    flip = np.where(np.sum(q1 * q2, axis=-1, keepdims=True) < 0, -1.0, 1.0)
    tf1, tf2 = rigid(q1, t1), rigid(q2 * flip, t2)
    relative = RigidTransform.from_exp_coords(s[:, None] * (tf1.inv() * tf2).as_exp_coords())
    expected_q, expected_t = components(tf1 * relative)
    close(sign_aligned(got_q, expected_q), expected_q, dtype, np.ones(60), 16)
    close(got_t, expected_t, dtype, size(t1) + size(t2), 64)
    # and quatkit's own composition
    qi, ti = qk.invert_pose(q1, t1)
    qm, tm = qk.compose_poses(qi, ti, q2 * flip.astype(dtype), t2)
    expected_q, expected_t = qk.compose_poses(q1, t1, *qk.pose_power(qm, tm, s))
    close(got_q, expected_q, dtype, np.ones(60), 16)
    close(got_t, expected_t, dtype, size(t1) + size(t2), 64)


def test_sclerp_matches_the_numpy_reference(rng):
    q1, t1 = poses(rng, 50)
    q2, t2 = poses(rng, 50)
    s = rng.uniform(0, 1, 50)
    got_q, got_t = qk.sclerp(q1, t1, q2, t2, s)
    expected_q, expected_t = ref.sclerp(q1, t1, q2, t2, s)
    close(got_q, expected_q, np.float64, np.ones(50), 16)
    close(got_t, expected_t, np.float64, size(t1) + size(t2), 64)


def test_sclerp_ends_rotation_path_and_hemisphere(rng):
    q1, t1 = poses(rng, 40)
    q2, t2 = poses(rng, 40)
    start_q, start_t = qk.sclerp(q1, t1, q2, t2, 0.0)
    assert np.array_equal(start_q, qk.normalize(q1)) and np.array_equal(start_t, t1)
    end_q, end_t = qk.sclerp(q1, t1, q2, t2, 1.0)
    close(sign_aligned(end_q, unit(q2)), unit(q2), np.float64, np.ones(40), 16)
    close(end_t, t2, np.float64, size(t1) + size(t2), 64)
    s = rng.uniform(0, 1, 40)
    got_q, _ = qk.sclerp(q1, t1, q2, t2, s)
    slerped = qk.slerp(q1, q2, s)
    close(sign_aligned(got_q, slerped), slerped, np.float64, np.ones(40), 16)
    assert np.all(np.sum(got_q * q1, axis=-1) > 0)  # q1's hemisphere on [0, 1]
    # either sign of q2 is the same pose and gives the same path
    flipped_q, flipped_t = qk.sclerp(q1, t1, -q2, t2, s)
    close(flipped_q, got_q, np.float64, np.ones(40), 4)


def test_sclerp_moves_at_constant_speed_along_a_helix():
    # a quarter turn about z through the point [1, 0, 0], rising 2: every point of the
    # path is a rotation about that axis and a rise proportional to s
    axis_point = np.array([1.0, 0, 0])
    q2 = qk.from_rotvec([0.0, 0, np.pi / 2])
    t2 = axis_point - qk.rotate(q2, axis_point) + [0.0, 0, 2]
    s = np.linspace(0, 1, 9)
    q, t = qk.sclerp([0.0, 0, 0, 1], [0.0, 0, 0], q2, t2, s)
    for k, sk in enumerate(s):
        r = qk.from_rotvec([0.0, 0, sk * np.pi / 2])
        np.testing.assert_allclose(q[k], r, rtol=0, atol=4e-16)
        np.testing.assert_allclose(t[k], axis_point - qk.rotate(r, axis_point) + [0, 0, 2 * sk], rtol=0, atol=1e-15)


# ---------------------------------------------------------- pose tracks


def pose_track(rng, k=7):
    times = np.cumsum(rng.uniform(0.2, 1.5, k))
    return times, quats(rng, k), 3 * vectors(rng, k)


@pytest.mark.parametrize("method", ["sclerp", "slerp"])
def test_interpolate_poses_matches_the_numpy_reference(rng, dtype, method):
    times, q_keys, t_keys = pose_track(rng)
    t = np.concatenate([rng.uniform(times[0] - 1, times[-1] + 1, 200), times, [-np.inf, np.inf]])
    times = times.astype(dtype)
    got_q, got_t = qk.interpolate_poses(times, q_keys.astype(dtype), t_keys.astype(dtype), t.astype(dtype), method=method)
    assert got_q.dtype == got_t.dtype == dtype and got_q.shape == (len(t), 4) and got_t.shape == (len(t), 3)
    with np.errstate(invalid="ignore"):  # the reference's sclerp at the infinite queries, replaced by the end keys
        expected_q, expected_t = ref.interpolate_poses(times, q_keys.astype(dtype), t_keys.astype(dtype), t.astype(dtype), method)
    close(got_q, expected_q, dtype, np.ones(len(t)), 16)
    close(got_t, expected_t, dtype, np.full(len(t), np.max(size(t_keys))), 64)


def test_interpolate_poses_slerp_matches_scipy(rng):
    times, q_keys, t_keys = pose_track(rng)
    t = rng.uniform(times[0], times[-1], 300)
    q, tr = qk.interpolate_poses(times, q_keys, t_keys, t, method="slerp")
    np.testing.assert_array_equal(q, qk.interpolate(times, q_keys, t))  # the rotation track's bits
    expected = Slerp(times, Rotation.from_quat(q_keys))(t).as_quat()
    close(sign_aligned(q, expected), expected, np.float64, np.ones(300), 16)
    linear = np.stack([np.interp(t, times, t_keys[:, j]) for j in range(3)], axis=-1)
    close(tr, linear, np.float64, np.full(300, np.max(size(t_keys))), 16)


def test_interpolate_poses_sclerp_is_sclerp_between_the_keys(rng):
    times, q_keys, t_keys = pose_track(rng)
    t = rng.uniform(times[0], times[-1], 300)
    q, tr = qk.interpolate_poses(times, q_keys, t_keys, t)
    i = np.searchsorted(times, t, side="right") - 1
    u = (t - times[i]) / (times[i + 1] - times[i])
    consistent = q_keys.copy()
    for k in range(1, len(consistent)):
        consistent[k] *= np.sign(np.dot(consistent[k - 1], consistent[k])) or 1.0
    expected_q, expected_t = qk.sclerp(consistent[i], t_keys[i], consistent[i + 1], t_keys[i + 1], u)
    np.testing.assert_array_equal(q, expected_q)  # the segment ufunc's own results
    np.testing.assert_array_equal(tr, expected_t)
    # and SciPy's screw motion between the keys
    tf1, tf2 = rigid(consistent[i], t_keys[i]), rigid(consistent[i + 1], t_keys[i + 1])
    scipy_q, scipy_t = components(tf1 * RigidTransform.from_exp_coords(u[:, None] * (tf1.inv() * tf2).as_exp_coords()))
    close(sign_aligned(q, scipy_q), scipy_q, np.float64, np.ones(300), 16)
    close(tr, scipy_t, np.float64, np.full(300, np.max(size(t_keys))), 64)


def test_interpolate_poses_passes_through_the_keys_and_holds_the_ends(rng):
    times, q_keys, t_keys = pose_track(rng)
    for method in ["sclerp", "slerp"]:
        q, tr = qk.interpolate_poses(times, q_keys, t_keys, times, method=method)
        close(sign_aligned(q, unit(q_keys)), unit(q_keys), np.float64, np.ones(len(times)), 8)
        close(tr, t_keys, np.float64, np.full(len(times), np.max(size(t_keys))), 32)
        q, tr = qk.interpolate_poses(times, q_keys, t_keys, [times[0] - 5, times[-1] + 5, np.nan], method=method)
        np.testing.assert_array_equal(tr[:2], t_keys[[0, -1]])
        assert np.isnan(q[2]).all() and np.isnan(tr[2]).all()
        held = qk.normalize(q_keys[[0, -1]])
        np.testing.assert_array_equal(sign_aligned(q[:2], held), held)  # the end keys' unit rotations


def test_interpolate_poses_batches_queries_and_checks_times(rng):
    times, q_keys, t_keys = pose_track(rng)
    t = rng.uniform(times[0], times[-1], (3, 5))
    q, tr = qk.interpolate_poses(times, q_keys, t_keys, t)
    assert q.shape == (3, 5, 4) and tr.shape == (3, 5, 3)
    flat_q, flat_t = qk.interpolate_poses(times, q_keys, t_keys, t.ravel())
    np.testing.assert_array_equal(q.reshape(-1, 4), flat_q)
    np.testing.assert_array_equal(tr.reshape(-1, 3), flat_t)
    with pytest.raises(ValueError, match=r"interpolate_poses: `times` must be strictly increasing"):
        qk.interpolate_poses(times[::-1], q_keys, t_keys, 0.5)
    with pytest.raises(ValueError, match=r"interpolate_poses: `t_keys` must have shape \(K, 3\)"):
        qk.interpolate_poses(times, q_keys, t_keys[:, :2], 0.5)
    with pytest.raises(ValueError, match=r"interpolate_poses: `method`"):
        qk.interpolate_poses(times, q_keys, t_keys, 0.5, method="squad")


def test_interpolate_poses_out_may_overlap_the_keys(rng):
    times, q_keys, t_keys = pose_track(rng)
    t = rng.uniform(times[0], times[-1], len(times))
    expected = qk.interpolate_poses(times, q_keys, t_keys, t)
    q_out, t_out = q_keys.copy(), t_keys.copy()
    returned = qk.interpolate_poses(times, q_out, t_out, t, out=(q_out, t_out))
    assert returned[0] is q_out and returned[1] is t_out
    np.testing.assert_array_equal(q_out, expected[0])
    np.testing.assert_array_equal(t_out, expected[1])


def test_interpolate_poses_is_lazy_on_dask(rng):
    da = pytest.importorskip("dask.array")
    times, q_keys, t_keys = pose_track(rng)
    t = rng.uniform(times[0], times[-1], 40)
    expected = qk.interpolate_poses(times, q_keys, t_keys, t)
    for args in [(times, q_keys, t_keys, da.from_array(t, chunks=10)), (da.from_array(times), q_keys, da.from_array(t_keys), t)]:
        lazy = qk.interpolate_poses(*args)
        assert all(isinstance(x, da.Array) for x in lazy)
        for got, e in zip(lazy, expected):
            np.testing.assert_array_equal(got.compute(), e)


def test_interpolate_poses_on_a_long_track_matches_the_numpy_reference(rng):
    # enough keys and queries for the track's bucket table (loops/track.hpp)
    times, q_keys, t_keys = pose_track(rng, 300)
    t = np.sort(rng.uniform(times[0] - 1, times[-1] + 1, 2000))
    for method in ["sclerp", "slerp"]:
        got_q, got_t = qk.interpolate_poses(times, q_keys, t_keys, t, method=method)
        with np.errstate(invalid="ignore"):
            expected_q, expected_t = ref.interpolate_poses(times, q_keys, t_keys, t, method)
        close(got_q, expected_q, np.float64, np.ones(len(t)), 16)
        close(got_t, expected_t, np.float64, np.full(len(t), np.max(size(t_keys))), 64)
