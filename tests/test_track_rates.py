"""Sampled attitude histories: make_continuous and angular_velocity_of_track.

References: a plain NumPy loop over the signs, numpy-quaternion's ``unflip_rotors``
(where installed), closed-form rates of exp(α(t) u / 2) ⊗ exp(β(t) v / 2), and a NumPy
version of the finite-difference scheme written from its formulas.
"""

from __future__ import annotations

import numpy as np
import pytest

import quatkit as qk
from conftest import DTYPES, quats, unit_quats, unit_vectors

# ----------------------------------------------------------- NumPy references


def qmul(p, q):
    """Hamilton products of [x, y, z, w] quaternions."""
    pv, pw = p[..., :3], p[..., 3:]
    qv, qw = q[..., :3], q[..., 3:]
    v = pw * qv + qw * pv + np.cross(pv, qv)
    w = pw * qw - np.sum(pv * qv, axis=-1, keepdims=True)
    return np.concatenate([v, w], axis=-1)


def conj(q):
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def qexp_half(r):
    """exp([r / 2, 0]): the rotation by |r| about r."""
    angle = np.linalg.norm(r, axis=-1, keepdims=True)
    half = angle / 2
    with np.errstate(invalid="ignore", divide="ignore"):
        axis = np.where(angle > 0, r / np.where(angle > 0, angle, 1), 0.0)
    return np.concatenate([axis * np.sin(half), np.cos(half)], axis=-1)


def rotvec_np(q):
    """The rotation vector of the shorter arc of q (any norm)."""
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q = np.where(q[..., 3:] < 0, -q, q)
    s = np.linalg.norm(q[..., :3], axis=-1, keepdims=True)
    angle = 2 * np.arctan2(s, q[..., 3:])
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(s > 1e-300, angle / np.where(s > 0, s, 1), 2.0)
    return q[..., :3] * scale


def rotate_np(q, v):
    return qmul(qmul(q, np.concatenate([v, np.zeros(v.shape[:-1] + (1,))], axis=-1)), conj(q))[..., :3]


def continuous_loop(q, axis):
    """Signs along ``axis`` by an explicit loop: the running sign changes where the
    given neighbours have a negative dot product."""
    q = np.moveaxis(np.array(q, dtype=np.float64), axis, 0)
    out = q.copy()
    sign = np.ones(q.shape[1:-1])
    for i in range(1, len(q)):
        sign = np.where(np.sum(q[i - 1] * q[i], axis=-1) < 0, -sign, sign)
        out[i] = q[i] * sign[..., None]
    return np.moveaxis(out, 0, axis)


def track_rates_np(times, q, frame="world"):
    """The scheme from its formulas: interval rates rₖ of the shorter arc, combined
    with the unequal-spacing weights inside, extrapolated linearly at the ends."""
    h = np.diff(times)
    step = qmul(q[1:], conj(q[:-1])) if frame == "world" else qmul(conj(q[:-1]), q[1:])
    r = rotvec_np(step) / h[:, None]
    n = len(times)
    if n == 2:
        return np.stack([r[0], r[0]])
    w = np.empty((n, 3))
    span = h[:-1] + h[1:]
    w[1:-1] = (h[1:, None] * r[:-1] + h[:-1, None] * r[1:]) / span[:, None]
    w[0] = r[0] - (r[1] - r[0]) * (h[0] / span[0])
    w[-1] = r[-1] + (r[-1] - r[-2]) * (h[-1] / span[-1])
    return w


# ------------------------------------------------------------ make_continuous


def random_flips(rng, q):
    return q * rng.choice([-1.0, 1.0], size=q.shape[:-1] + (1,))


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("shape, axis", [((50,), 0), ((40, 3), 0), ((3, 40), 1), ((3, 40), -2), ((4, 30, 2), 1)])
def test_make_continuous_matches_a_numpy_loop(shape, axis, dtype, rng):
    # A slowly turning track (neighbours well within a quarter turn), signs scrambled.
    steps = qk.from_rotvec(0.3 * unit_vectors(rng, shape))
    track = np.moveaxis(qk.integrate_path(qk.identity(), np.moveaxis(qk.to_rotvec(steps), axis, -2), 1.0), -2, axis)
    q = random_flips(rng, track * rng.uniform(0.5, 2.0, shape + (1,))).astype(dtype)
    got = qk.make_continuous(q, axis=axis)
    assert got.dtype == dtype and got.shape == q.shape
    np.testing.assert_array_equal(got, continuous_loop(q, axis).astype(dtype))
    # Only signs change, the first along the axis keeps its own, and neighbours agree.
    assert np.array_equal(np.abs(got), np.abs(q))
    np.testing.assert_array_equal(np.take(got, 0, axis=axis), np.take(q, 0, axis=axis))
    moved = np.moveaxis(got, axis, 0).astype(np.float64)
    assert (np.sum(moved[1:] * moved[:-1], axis=-1) >= 0).all()


@pytest.mark.parametrize("axis", [0, 1])
def test_make_continuous_matches_numpy_quaternion_unflip_rotors(axis, rng):
    quaternion = pytest.importorskip("quaternion")
    q = unit_quats(rng, (60, 7))
    expected = quaternion.as_float_array(
        quaternion.unflip_rotors(quaternion.as_quat_array(q[..., [3, 0, 1, 2]]), axis=axis)
    )[..., [1, 2, 3, 0]]
    np.testing.assert_array_equal(qk.make_continuous(q, axis=axis), expected)


def test_make_continuous_zero_and_nan_dot_products_keep_the_running_sign():
    x, y = np.array([1.0, 0, 0, 0]), np.array([0, 1.0, 0, 0])
    # The running sign: − after x·(−x) < 0; kept by (−x)·y = 0; + after y·(−y) < 0; kept
    # by (−y)·x = 0.
    q = np.stack([x, -x, y, -y, x])
    np.testing.assert_array_equal(qk.make_continuous(q), [x, x, -y, -y, x])
    nan = np.full(4, np.nan)
    q = np.stack([x, -x, nan, x, -x])
    got = qk.make_continuous(q)
    np.testing.assert_array_equal(got[[0, 1, 3, 4]], [x, x, -x, -x])  # the sign before the NaN goes on
    assert np.isnan(got[2]).all()
    q[2] = -np.nan  # a NaN's sign bit does not count either
    np.testing.assert_array_equal(qk.make_continuous(q)[[0, 1, 3, 4]], [x, x, -x, -x])


def test_make_continuous_in_place_and_out(rng):
    q = random_flips(rng, qk.from_rotvec(0.1 * np.arange(30)[:, None] * unit_vectors(rng, 1)))
    q = np.ascontiguousarray(np.stack([q, q[::-1]], axis=1))  # (30, 2, 4), along axis 0
    expected = continuous_loop(q, 0)
    buffer = q.copy()
    assert qk.make_continuous(buffer, out=buffer) is buffer
    np.testing.assert_array_equal(buffer, expected)
    view = q.copy()[:, ::-1]  # a strided view, in place
    qk.make_continuous(view, out=view)
    np.testing.assert_array_equal(view, continuous_loop(q[:, ::-1], 0))
    out = np.empty((2, 30, 4), np.float32)[:, :, :].transpose(1, 0, 2)
    qk.make_continuous(q, out=out)
    np.testing.assert_array_equal(out, expected.astype(np.float32))


def test_make_continuous_refuses_the_component_axis_and_bad_axes():
    q = np.ones((5, 3, 4))
    for axis in (-1, 2, 3, -4):
        with pytest.raises(ValueError, match=r"^make_continuous: `axis` must name an axis of `q` before its last"):
            qk.make_continuous(q, axis=axis)
    with pytest.raises(ValueError, match=r"^make_continuous: `q` must have shape \(\.\.\., n, 4\), got \(4,\)"):
        qk.make_continuous(np.ones(4))
    with pytest.raises(TypeError, match=r"^make_continuous: `axis` must be an integer"):
        qk.make_continuous(q, axis=1.0)
    with pytest.raises(TypeError, match=r"^make_continuous: `axes` cannot be given"):
        qk.make_continuous(q, axes=[(0, -1), (0, -1)])
    np.testing.assert_array_equal(qk.make_continuous(q, axis=-3), q)
    assert qk.make_continuous(np.ones((0, 4))).shape == (0, 4)


def test_make_continuous_on_dask_chunked_along_the_axis(rng):
    da = pytest.importorskip("dask.array")
    q = random_flips(rng, quats(rng, (40, 3)))
    lazy = qk.make_continuous(da.from_array(q, chunks=(7, 2, 4)), axis=0)
    assert isinstance(lazy, da.Array)
    np.testing.assert_array_equal(lazy.compute(), continuous_loop(q, 0))


# -------------------------------------------------- angular_velocity_of_track


def uneven_times(rng, n, h=0.01):
    return np.cumsum(rng.uniform(0.3, 1.7, n) * h) + rng.uniform(-1, 1)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("frame", ["world", "body"])
def test_constant_rates_are_exact_with_unequal_spacing(frame, dtype, rng):
    omega = np.array([0.7, -1.9, 2.6])
    times = uneven_times(rng, 40, 0.05)
    q0 = quats(rng, 1)[0]
    turn = qexp_half(np.outer(times - times[0], omega))
    q = qmul(turn, q0) if frame == "world" else qmul(q0, turn)
    got = qk.angular_velocity_of_track(times.astype(dtype), random_flips(rng, q).astype(dtype), frame=frame)
    assert got.dtype == dtype and got.shape == (40, 3)
    # Each interval rate is the rotation vector of a step of ~0.2 rad over its length:
    # rounding relative to the step, eps / h of the rate.
    tolerance = 300 * np.finfo(dtype).eps * np.linalg.norm(omega)
    np.testing.assert_allclose(got, np.broadcast_to(omega, got.shape), rtol=0, atol=tolerance)


def smooth_motion(t, frame, u, v):
    """q(t) = exp(α u / 2) ⊗ exp(β v / 2) with α = sin 2t, β = t² + t / 2, and its
    angular velocity in closed form: α' u + R(A) β' v (world), R(B)⁻¹ α' u + β' v (body)."""
    alpha, dalpha = np.sin(2 * t), 2 * np.cos(2 * t)
    beta, dbeta = t**2 + t / 2, 2 * t + 0.5
    a, b = qexp_half(alpha[:, None] * u), qexp_half(beta[:, None] * v)
    q = qmul(a, b)
    if frame == "world":
        omega = dalpha[:, None] * u + rotate_np(a, dbeta[:, None] * v)
    else:
        omega = rotate_np(conj(b), dalpha[:, None] * u) + dbeta[:, None] * v
    return q, omega


@pytest.mark.parametrize("frame", ["world", "body"])
def test_second_order_convergence_to_the_analytic_rate(frame, rng):
    u, v = unit_vectors(rng, 2)
    errors = []
    jitter = rng.uniform(0.6, 1.4, 50)
    for refine in (1, 2, 4):
        # The same uneven pattern of steps, each split into `refine` equal ones.
        h = np.repeat(jitter / refine, refine) * 0.04
        t = np.concatenate([[0.0], np.cumsum(h)])
        q, omega = smooth_motion(t, frame, u, v)
        got = qk.angular_velocity_of_track(t, random_flips(rng, q), frame=frame)
        errors.append(np.max(np.linalg.norm(got - omega, axis=-1)))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert (orders > 1.8).all(), (errors, orders)
    assert errors[-1] < 1e-3


@pytest.mark.parametrize("frame", ["world", "body"])
@pytest.mark.parametrize("n", [2, 3, 4, 25])
def test_matches_the_scheme_in_numpy_and_ignores_signs(frame, n, rng):
    times = uneven_times(rng, n, 0.1)
    q = qk.integrate_path(quats(rng, 1)[0], 2.0 * unit_vectors(rng, n), np.diff(times, prepend=0))
    expected = track_rates_np(times, q, frame)
    got = qk.angular_velocity_of_track(times, q, frame=frame)
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12)
    flipped = qk.angular_velocity_of_track(times, random_flips(rng, q), frame=frame)
    np.testing.assert_allclose(flipped, got, rtol=1e-14, atol=1e-14)
    continuous = qk.angular_velocity_of_track(times, qk.make_continuous(q), frame=frame)
    np.testing.assert_allclose(continuous, got, rtol=1e-14, atol=1e-14)


def test_batches_of_tracks_with_their_own_times(rng):
    times = np.stack([uneven_times(rng, 9), uneven_times(rng, 9)])
    q = quats(rng, (3, 2, 9))
    got = qk.angular_velocity_of_track(times, q, frame="body")
    assert got.shape == (3, 2, 9, 3)
    for i in range(3):
        for j in range(2):
            np.testing.assert_allclose(got[i, j], track_rates_np(times[j], q[i, j], "body"), rtol=1e-12, atol=1e-12)


def test_empty_and_two_sample_tracks(rng):
    assert qk.angular_velocity_of_track(np.zeros(0), np.zeros((3, 0, 4))).shape == (3, 0, 3)
    q = quats(rng, 2)
    got = qk.angular_velocity_of_track([0.0, 0.5], q)
    np.testing.assert_allclose(got, [qk.angular_velocity(q[0], q[1], 0.5)] * 2, rtol=1e-15, atol=0)


def test_times_must_be_finite_increasing_and_more_than_one(rng):
    q = quats(rng, 4)
    increasing = r"^angular_velocity_of_track: `times` must be strictly increasing"
    with pytest.raises(ValueError, match=increasing + r", got times\[1\]"):
        qk.angular_velocity_of_track([0.0, 1.0, 1.0, 2.0], q)
    with pytest.raises(ValueError, match=r"^angular_velocity_of_track: `times` must be finite, got times\[3\] = inf"):
        qk.angular_velocity_of_track([0.0, 1.0, 2.0, np.inf], q)
    with pytest.raises(ValueError, match=r"^angular_velocity_of_track: `times` must be strictly increasing"):
        qk.angular_velocity_of_track([0.0, np.nan, 2.0, 3.0], q)
    with pytest.raises(ValueError, match=r"times\[1, 2\] = 2.0, times\[1, 3\] = 1.5"):
        qk.angular_velocity_of_track([[0.0, 1.0, 2.0, 3.0], [0.0, 1.0, 2.0, 1.5]], q)
    with pytest.raises(ValueError, match=r"^angular_velocity_of_track: `times` must be strictly increasing in float32"):
        qk.angular_velocity_of_track([0.0, 1.0, 1.0 + 1e-12, 2.0], q, dtype=np.float32)
    with pytest.raises(ValueError, match=r"^angular_velocity_of_track: `times` must have n != 1 samples"):
        qk.angular_velocity_of_track([0.0], q[:1])
    with pytest.raises(ValueError, match=r"^angular_velocity_of_track: `frame` must be"):
        qk.angular_velocity_of_track([0.0, 1.0, 2.0, 3.0], q, frame="space")


def test_dask_times_are_checked_when_computed(rng):
    da = pytest.importorskip("dask.array")
    times = uneven_times(rng, 12)
    q = quats(rng, (2, 12))
    lazy = qk.angular_velocity_of_track(da.from_array(times, chunks=5), da.from_array(q, chunks=(1, 5, 4)))
    assert isinstance(lazy, da.Array)
    np.testing.assert_allclose(lazy.compute(), qk.angular_velocity_of_track(times, q), rtol=1e-15, atol=1e-15)
    bad = qk.angular_velocity_of_track(da.from_array(times[::-1].copy(), chunks=5), q)
    with pytest.raises(ValueError, match=r"^angular_velocity_of_track: `times` must be strictly increasing"):
        bad.compute()
