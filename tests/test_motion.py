"""integrate, angular_velocity, integrate_path, from_two_vectors, arcball, swing_twist,
mean, align_vectors and random (quatkit.motion).

References: SciPy's Rotation (rotation vectors, mean, align_vectors), mpmath at 50
digits for Wahba's problem where SciPy itself loses digits, closed forms written in
NumPy (motion_reference), and the functions' inverse pairs.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatkit as qk
from motion_reference import (
    exp_pure,
    multiply,
    normalize,
    random_signs,
    rotate,
    rotation_angle_between,
    same_up_to_sign,
    unit_quats,
    unit_vectors,
)

DTYPES = (np.float32, np.float64)
ATOL = {np.float32: 2e-6, np.float64: 2e-15}
FRAMES = ("world", "body")


@pytest.fixture
def rng():
    return np.random.default_rng(20240605)


@pytest.fixture(params=DTYPES, ids=lambda d: np.dtype(d).name)
def dtype(request):
    return request.param


# ------------------------------------------------------------ integrate


def test_integrate_is_the_exponential_step_in_either_frame(rng, dtype):
    q = unit_quats(rng, 100) * 1.5  # |q| is kept, not renormalized
    omega, dt = rng.normal(size=(100, 3)), rng.uniform(-2, 2, 100)
    step = exp_pure(omega * dt[:, None] / 2)
    args = q.astype(dtype), omega.astype(dtype), dt.astype(dtype)
    world, body = qk.integrate(*args), qk.integrate(*args, frame="body")
    assert world.dtype == body.dtype == dtype
    np.testing.assert_allclose(world, multiply(step, q), atol=20 * ATOL[dtype])
    np.testing.assert_allclose(body, multiply(q, step), atol=20 * ATOL[dtype])


def test_integrate_matches_scipys_rotation_composition(rng):
    q, omega, dt = unit_quats(rng, 50), rng.normal(size=(50, 3)), rng.uniform(0, 1, 50)
    turn = Rotation.from_rotvec(omega * dt[:, None])
    expected = (turn * Rotation.from_quat(q)).as_quat()
    np.testing.assert_allclose(same_up_to_sign(qk.integrate(q, omega, dt), expected), expected, atol=1e-15)


def test_body_frame_is_world_frame_with_omega_rotated_by_q(rng):
    q, omega, dt = unit_quats(rng, 50), rng.normal(size=(50, 3)), rng.uniform(0, 1, 50)
    np.testing.assert_allclose(
        qk.integrate(q, omega, dt, frame="body"), qk.integrate(q, rotate(q, omega), dt), atol=1e-14
    )


@pytest.mark.parametrize("frame", FRAMES)
def test_integrate_and_angular_velocity_are_inverses(rng, dtype, frame):
    p = unit_quats(rng, 200)
    dt = rng.uniform(0.1, 2.0, 200)
    omega = unit_vectors(rng, 200) * rng.uniform(0, 0.99 * np.pi, (200, 1)) / dt[:, None]  # |ω dt| < π
    q = qk.integrate(p, omega, dt, frame=frame)
    back = qk.angular_velocity(p.astype(dtype), q.astype(dtype), dt.astype(dtype), frame=frame)
    assert back.dtype == dtype
    scale = 1e-13 if dtype == np.float64 else 3e-5
    np.testing.assert_allclose(back * dt[:, None], omega * dt[:, None], atol=scale)
    # and the other way round: integrating the recovered ω lands on ±q
    again = qk.integrate(p, qk.angular_velocity(p, -q, dt, frame=frame), dt, frame=frame)
    np.testing.assert_allclose(same_up_to_sign(again, q), q, atol=1e-14)


def test_angular_velocity_takes_the_shorter_arc_and_accepts_any_norm():
    p = qk.identity()
    q = qk.from_axis_angle([0.0, 0.0, 1.0], 1.5 * np.pi)  # 270° one way is 90° the other
    np.testing.assert_allclose(qk.angular_velocity(3 * p, -0.5 * q, 2.0), [0, 0, -np.pi / 4], atol=1e-15)


@pytest.mark.parametrize("frame", FRAMES)
def test_integrate_path_is_exact_for_constant_omega_over_many_steps(rng, frame):
    q0 = unit_quats(rng, 3)
    omega = rng.normal(size=(3, 3))
    n, dt = 1000, 0.01
    path = qk.integrate_path(q0, np.repeat(omega[:, None, :], n, axis=1), dt, frame=frame)
    assert path.shape == (3, n, 4)
    turns = Rotation.from_rotvec((omega[:, None, :] * dt * np.arange(1, n + 1)[:, None]).reshape(-1, 3))
    q0_each = Rotation.from_quat(np.repeat(q0, n, axis=0))
    expected = (turns * q0_each if frame == "world" else q0_each * turns).as_quat().reshape(3, n, 4)
    np.testing.assert_allclose(same_up_to_sign(path, expected), expected, atol=1e-12)
    # signs continuous along the path (never canonicalized)
    assert np.all(np.sum(path[:, 1:] * path[:, :-1], -1) > 0)


@pytest.mark.parametrize("frame", FRAMES)
def test_integrate_path_is_the_recurrence_of_integrate(rng, dtype, frame):
    q0 = unit_quats(rng, (2, 1)).astype(dtype)
    omega = rng.normal(size=(2, 5, 7, 3)).astype(dtype)
    dt = rng.uniform(0, 0.5, (5, 7)).astype(dtype)
    path = qk.integrate_path(q0, omega, dt, frame=frame)
    assert path.shape == (2, 5, 7, 4) and path.dtype == dtype
    state = np.broadcast_to(q0, (2, 5, 4))
    # The step kernel is vectorised (libmvec's cos, within 4 ulp) while a path is a
    # scalar recurrence, so the two agree to a few ulps per step, not bit for bit.
    eps = np.finfo(dtype).eps
    for i in range(7):
        state = qk.integrate(state, omega[:, :, i], dt[:, i], frame=frame)
        np.testing.assert_allclose(path[:, :, i], state, rtol=0, atol=8 * (i + 1) * eps)


def test_integrate_path_scalar_dt_keeps_the_dtype(rng):
    q0 = qk.identity(dtype=np.float32)
    omega = rng.normal(size=(6, 3)).astype(np.float32)
    a = qk.integrate_path(q0, omega, 0.1)
    assert a.dtype == np.float32
    np.testing.assert_array_equal(a, qk.integrate_path(q0, omega, np.full(6, 0.1, np.float32)))
    out = np.empty((6, 4), np.float32)
    assert qk.integrate_path(q0, omega, 0.1, out=out) is out


def sequential_path(q0, omega, dt, frame):
    """The recurrence state_i = exp(ω_i dt_i / 2) ⊗ state_{i−1} (or ⊗ on the right) in
    float64 NumPy, one step at a time: the reference for integrate_path."""
    q0, omega = np.asarray(q0, float), np.asarray(omega, float)
    dt = np.broadcast_to(np.asarray(dt, float), omega.shape[:-1])
    q = np.broadcast_to(q0, np.broadcast_shapes(q0.shape[:-1], omega.shape[:-2]) + (4,))
    states = np.empty(q.shape[:-1] + omega.shape[-2:-1] + (4,))
    for i in range(omega.shape[-2]):
        step = exp_pure(omega[..., i, :] * dt[..., i, None] / 2)
        q = multiply(step, q) if frame == "world" else multiply(q, step)
        states[..., i, :] = q
    return states


def random_path_inputs(rng, paths, n, dtype, long_steps=False):
    """q0 of norm 0.5 .. 2 (|q| is kept), ω and dt at random; long_steps: turns of up to
    3 rad per step (past the series' reach, |ω dt| / 2 > π/4), else up to about 0.5."""
    q0 = unit_quats(rng, paths) * rng.uniform(0.5, 2.0, (paths, 1))
    scale = 30.0 if long_steps else 2.0
    omega = rng.normal(size=(paths, n, 3)) * scale
    dt = rng.uniform(0.0, 0.1, (paths, n))
    return q0.astype(dtype), omega.astype(dtype), dt.astype(dtype)


@pytest.mark.parametrize("frame", FRAMES)
@pytest.mark.parametrize("long_steps", [False, True], ids=["short-steps", "long-steps"])
def test_integrate_path_follows_the_float64_recurrence_within_rounding_per_step(rng, dtype, frame, long_steps):
    q0, omega, dt = random_path_inputs(rng, 37, 200, dtype, long_steps)
    path = qk.integrate_path(q0, omega, dt, frame=frame)
    assert path.dtype == dtype and path.shape == (37, 200, 4)
    expected = sequential_path(q0, omega, dt, frame)
    # each step's factor and product round: the error grows at most linearly with k
    k = np.arange(1, 201)[None, :, None]
    bound = 8 * k * np.finfo(dtype).eps * np.linalg.norm(q0, axis=-1)[:, None, None]
    assert np.all(np.abs(path - expected) <= bound)


@pytest.mark.parametrize("frame", FRAMES)
def test_integrate_path_at_constant_rates_is_the_closed_form_turn(dtype, frame):
    # ω constant along each path: state k is exp(k ω dt / 2) ⊗ q0 (world) or q0 ⊗ it.
    rng = np.random.default_rng(5)
    q0, n = unit_quats(rng, 9), 500
    omega = unit_vectors(rng, 9) * np.array([0.0, 1e-9, 1e-3, 0.1, 1, 3, 10, 60, 150])[:, None]
    dt = 0.02
    path = qk.integrate_path(q0.astype(dtype), np.repeat(omega[:, None], n, 1).astype(dtype), dtype(dt), frame=frame)
    omega32 = omega.astype(dtype).astype(float)  # the rates as the kernel sees them
    turns = exp_pure(omega32[:, None] * (float(dtype(dt)) * np.arange(1, n + 1))[None, :, None] / 2)
    start = q0.astype(dtype).astype(float)[:, None]
    expected = multiply(turns, start) if frame == "world" else multiply(start, turns)
    # within 2 eps per step in units of max(1, |ω dt| / 2) (docs/accuracy.md)
    units = np.maximum(1, np.linalg.norm(omega32, axis=-1) * float(dtype(dt)) / 2)[:, None, None]
    k = np.arange(1, n + 1)[None, :, None]
    assert np.all(np.abs(path - expected) <= 2 * k * units * np.finfo(dtype).eps)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 15, 16, 17, 31, 32, 33, 47, 100])
def test_integrate_path_of_any_length_gives_each_path_what_it_gives_alone(rng, dtype, n):
    # paths in groups of any size and steps in chunks of any length: a path's states are
    # the same bits whatever else is computed with it
    paths = 37
    q0, omega, dt = random_path_inputs(rng, paths, n, dtype)
    omega[5, n // 2] *= 40  # a long step in one path only
    for frame in FRAMES:
        together = qk.integrate_path(q0, omega, dt, frame=frame)
        for p in (0, 3, 4, 5, 6, 31, 32, 36):
            np.testing.assert_array_equal(qk.integrate_path(q0[p], omega[p], dt[p], frame=frame), together[p])
        np.testing.assert_allclose(together, sequential_path(q0, omega, dt, frame), rtol=0, atol=8 * n * 2 * np.finfo(dtype).eps)


def test_integrate_path_bits_do_not_depend_on_layout_or_on_a_shared_dt(rng, dtype):
    q0, omega, dt = random_path_inputs(rng, 70, 40, dtype)
    expected = qk.integrate_path(q0, omega, np.broadcast_to(dt[0], dt.shape).copy())
    # one dt for every path, as a shared (n,) array or repeated per path
    np.testing.assert_array_equal(qk.integrate_path(q0, omega, dt[0]), expected)
    # ω in Fortran order, every other path of a larger array, and a strided output
    np.testing.assert_array_equal(qk.integrate_path(q0, np.asfortranarray(omega), dt[0]), expected)
    wide = np.zeros((140, 40, 3), dtype)
    wide[::2] = omega
    np.testing.assert_array_equal(qk.integrate_path(q0, wide[::2], dt[0]), expected)
    out = np.zeros((70, 40, 8), dtype)[..., ::2]
    qk.integrate_path(q0, omega, dt[0], out=out)
    np.testing.assert_array_equal(out, expected)
    # a scalar step is the same step along n
    np.testing.assert_array_equal(qk.integrate_path(q0, omega, dtype(0.05)), qk.integrate_path(q0, omega, np.full(40, 0.05, dtype)))


@pytest.mark.parametrize("threads", [1, 2])
def test_integrate_path_bits_do_not_depend_on_the_thread_count(dtype, threads):
    rng = np.random.default_rng(11)
    q0, omega, dt = random_path_inputs(rng, 1500, 70, dtype)
    before = qk.get_num_threads()
    try:
        qk.set_num_threads(1)
        serial = qk.integrate_path(q0, omega, dt, frame="body")
        qk.set_num_threads(threads)
        split = qk.integrate_path(q0, omega, dt, frame="body")
    finally:
        qk.set_num_threads(before)
    np.testing.assert_array_equal(split, serial)


def test_integrate_path_with_an_infinite_rate_warns_and_spares_the_other_paths(rng):
    q0, omega, dt = random_path_inputs(rng, 20, 33, np.float64)
    alone = [qk.integrate_path(q0[p], omega[p], dt[p]) for p in range(20)]
    omega[7, 20] = [np.inf, 0, 0]
    with pytest.warns(RuntimeWarning, match="invalid value encountered in integrate_path"):
        path = qk.integrate_path(q0, omega, dt)
    assert np.all(np.isnan(path[7, 20:])) and not np.any(np.isnan(path[7, :20]))
    np.testing.assert_array_equal(path[7, :20], alone[7][:20])
    for p in set(range(20)) - {7}:
        np.testing.assert_array_equal(path[p], alone[p])


def test_frame_must_be_world_or_body():
    for function, args in [
        (qk.integrate, (qk.identity(), [0.0, 0, 1], 1.0)),
        (qk.angular_velocity, (qk.identity(), qk.identity(), 1.0)),
        (qk.integrate_path, (qk.identity(), np.zeros((2, 3)), 1.0)),
    ]:
        with pytest.raises(ValueError, match=rf"^{function.__name__}: `frame` must be 'world' or 'body', got 'space'"):
            function(*args, frame="space")


# ----------------------------------------------------- from two vectors


def test_from_two_vectors_turns_u_onto_v_by_the_shortest_arc(rng, dtype):
    u, v = rng.normal(size=(300, 3)) * 3, rng.normal(size=(300, 3)) * 0.2  # any lengths
    q = qk.from_two_vectors(u.astype(dtype), v.astype(dtype))
    assert q.dtype == dtype and np.all(q[:, 3] >= 0)
    tol = 1e-14 if dtype == np.float64 else 3e-6
    np.testing.assert_allclose(rotate(q, normalize(u)), normalize(v), atol=tol)
    # the shortest arc: angle between u and v, axis along u × v
    angle = np.arctan2(np.linalg.norm(np.cross(u, v), axis=-1), np.sum(u * v, -1))
    np.testing.assert_allclose(rotation_angle_between([0, 0, 0, 1.0], q), angle, atol=10 * tol)
    expected = np.stack([Rotation.align_vectors(v[i : i + 1], u[i : i + 1])[0].as_quat(canonical=False) for i in range(20)])
    np.testing.assert_allclose(same_up_to_sign(q[:20], expected), expected, atol=10 * tol)


def test_from_two_vectors_parallel_antiparallel_and_zero(rng):
    u = rng.normal(size=(50, 3))
    np.testing.assert_array_equal(qk.from_two_vectors(u, 2.5 * u)[:, :3] ** 2 < 1e-30, True)
    np.testing.assert_allclose(qk.from_two_vectors(u, 2.5 * u)[:, 3], 1.0, atol=1e-15)
    half = qk.from_two_vectors(u, -0.5 * u)
    np.testing.assert_allclose(half[:, 3], 0.0, atol=1e-15)  # a half turn ...
    np.testing.assert_allclose(np.sum(half[:, :3] * u, -1), 0.0, atol=1e-14)  # ... about an axis ⟂ u
    np.testing.assert_allclose(rotate(half, normalize(u)), -normalize(u), atol=1e-15)
    for axis in np.eye(3):  # exactly antiparallel coordinate axes too
        np.testing.assert_allclose(qk.rotate(qk.from_two_vectors(axis, -axis), axis), -axis, atol=1e-15)
    np.testing.assert_array_equal(qk.from_two_vectors([0.0, 0, 0], [1.0, 2, 3]), [0, 0, 0, 1])
    np.testing.assert_array_equal(qk.from_two_vectors([1.0, 2, 3], [0.0, 0, 0]), [0, 0, 0, 1])


@pytest.mark.parametrize("gap", [1e-3, 1e-8, 1e-12, 1e-15])
def test_from_two_vectors_nearly_antiparallel_still_lands_on_v(rng, gap):
    u = unit_vectors(rng, 100)
    v = -u + gap * unit_vectors(rng, 100)
    q = qk.from_two_vectors(u, v)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-15)
    np.testing.assert_allclose(rotate(q, u), normalize(v), atol=4e-16)


def landed_in_extended_precision(q, x):
    """R(q̂) x̂ = x̂ + 2w (q⃗ × x̂) + 2 q⃗ × (q⃗ × x̂) for q̂ = q / |q|, x̂ = x / |x|, in x87
    extended precision (64-bit significands): exact enough to judge float64 to an eps."""
    q, x = np.asarray(q, np.longdouble), np.asarray(x, np.longdouble)
    q = q / np.sqrt(np.sum(q * q, -1, keepdims=True))
    x = x / np.sqrt(np.sum(x * x, -1, keepdims=True))
    t = 2 * np.cross(q[..., :3], x)
    return x + q[..., 3:] * t + np.cross(q[..., :3], t)


@pytest.mark.parametrize("gap", [0.0, 0.01, 0.3, 1.0, 3.0, 30.0, 300.0, 1000.0])
def test_from_two_vectors_lands_on_v_within_rounding_of_opposite(rng, dtype, gap):
    # v is −u (times a length) turned by gap eps, then rounded to the dtype: û + v̂ is
    # then mostly rounding, yet R(q) û must still land on v̂ to a few eps.
    eps = np.finfo(dtype).eps
    u = rng.normal(size=(200, 3)) * 10.0 ** rng.uniform(-2, 2, (200, 1))
    side = np.cross(u, rng.normal(size=(200, 3)))
    side *= gap * eps * np.linalg.norm(u, axis=-1, keepdims=True) / np.linalg.norm(side, axis=-1, keepdims=True)
    v = (side - u) * rng.uniform(0.3, 3, (200, 1))
    u, v = u.astype(dtype), v.astype(dtype)
    q = qk.from_two_vectors(u, v)
    assert q.dtype == dtype and np.all(q[:, 3] >= 0)
    target = v.astype(np.longdouble) / np.sqrt(np.sum(v.astype(np.longdouble) ** 2, -1, keepdims=True))
    miss = np.max(np.abs(landed_in_extended_precision(q, u) - target)) / eps
    assert miss <= 3, miss
    np.testing.assert_allclose(np.linalg.norm(q.astype(np.float64), axis=-1), 1.0, atol=2 * eps)


# --------------------------------------------------------------- arcball


def test_arcball_is_the_reference_texts_formula_twice_the_arc(rng, dtype):
    u1, u2 = rng.normal(size=(100, 3)), rng.normal(size=(100, 3)) * 4
    a, b = normalize(u1), normalize(u2)
    expected = np.concatenate([np.cross(a, b), np.sum(a * b, -1, keepdims=True)], -1)
    q = qk.arcball(u1.astype(dtype), u2.astype(dtype))
    np.testing.assert_allclose(q, expected, atol=10 * ATOL[dtype])
    half = qk.from_two_vectors(u1, u2)  # the arc itself; arcball turns twice as far
    np.testing.assert_allclose(same_up_to_sign(multiply(half, half), expected), expected, atol=1e-14)
    np.testing.assert_array_equal(qk.arcball([0.0, 0, 0], [1.0, 0, 0]), [0, 0, 0, 1])


def test_arcball_point_maps_the_disk_to_the_front_hemisphere(rng, dtype):
    inside = rng.uniform(-0.7, 0.7, (100, 2))
    p = qk.arcball_point(inside.astype(dtype))
    np.testing.assert_allclose(p[:, :2], inside, atol=ATOL[dtype])
    np.testing.assert_allclose(p[:, 2], np.sqrt(1 - np.sum(inside**2, -1)), atol=10 * ATOL[dtype])
    outside = rng.normal(size=(100, 2)) * 10 + np.sign(rng.normal(size=(100, 2))) * 2
    rim = qk.arcball_point(outside.astype(dtype))
    np.testing.assert_allclose(rim, np.concatenate([normalize(outside), np.zeros((100, 1))], -1), atol=ATOL[dtype])
    np.testing.assert_allclose(qk.arcball_point([3e200, 4e200]), [0.6, 0.8, 0.0], atol=1e-15)  # no overflow
    np.testing.assert_array_equal(qk.arcball_point([1.0, 0.0]), [1, 0, 0])


# ----------------------------------------------------------- swing-twist


def test_swing_twist_recomposes_with_the_twist_about_the_axis(rng, dtype):
    q = unit_quats(rng, 300) * rng.uniform(0.5, 2, (300, 1))
    axis = rng.normal(size=(300, 3))
    swing, twist = qk.swing_twist(q.astype(dtype), axis.astype(dtype))
    assert swing.dtype == twist.dtype == dtype
    tol = 10 * ATOL[dtype]
    np.testing.assert_allclose(multiply(swing, twist), normalize(q), atol=tol)
    n = normalize(axis)
    np.testing.assert_allclose(np.linalg.norm(np.cross(twist[:, :3], n), axis=-1), 0.0, atol=tol)  # twist ∥ axis
    np.testing.assert_allclose(np.sum(swing[:, :3] * n, -1), 0.0, atol=tol)  # swing ⟂ axis
    assert np.all(swing[:, 3] >= 0)
    np.testing.assert_allclose(np.sign(twist[:, 3]), np.sign(q[:, 3]))  # twist keeps q's sign


def test_swing_twist_special_cases():
    pure_twist = qk.from_rotvec([0.0, 0.0, 0.7])
    swing, twist = qk.swing_twist(pure_twist, [0.0, 0.0, 5.0])
    np.testing.assert_allclose(swing, [0, 0, 0, 1], atol=1e-16)
    np.testing.assert_allclose(twist, pure_twist, atol=1e-16)
    half_turn_across = np.array([1.0, 0, 0, 0])  # no twist about z at all
    swing, twist = qk.swing_twist(half_turn_across, [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(twist, [0, 0, 0, 1])
    np.testing.assert_array_equal(swing, half_turn_across)
    swing, twist = qk.swing_twist(pure_twist, [0.0, 0.0, 0.0])  # no axis: no twist
    np.testing.assert_array_equal(twist, [0, 0, 0, 1])


@pytest.mark.parametrize("w_sign", [1.0, -1.0])
def test_swing_twist_with_a_zero_axis_has_swing_w_nonnegative(dtype, w_sign):
    # Closed form for n = 0: twist = [0, 0, 0, sign(w)], swing = sign(w) q / |q|, so
    # swing has w >= 0 as for every other axis and swing ⊗ twist = q / |q| exactly.
    q = np.array([[0.1, 0.2, 0.3, 0.927 * w_sign], [0.0, 0.6, 0.0, 0.8 * w_sign], [0.5, -0.5, 0.5, 0.5 * w_sign]])
    q = np.concatenate([q, 3.0 * q])  # any norm
    unit = q / np.linalg.norm(q, axis=-1, keepdims=True)
    swing, twist = qk.swing_twist(q.astype(dtype), np.zeros(3, dtype))
    tol = 2 * np.finfo(dtype).eps
    np.testing.assert_array_equal(twist, np.broadcast_to(np.array([0, 0, 0, w_sign], dtype), twist.shape))
    np.testing.assert_allclose(swing, w_sign * unit, rtol=0, atol=tol)
    assert np.all(swing[:, 3] > 0)
    np.testing.assert_allclose(multiply(swing.astype(float), twist.astype(float)), unit, rtol=0, atol=tol)
    # w = 0 with no axis: nothing to twist; the identity, swing = q
    swing, twist = qk.swing_twist(np.array([0.0, 0.6, 0.8, 0.0], dtype), np.zeros(3, dtype))
    np.testing.assert_array_equal(twist, [0, 0, 0, 1])
    np.testing.assert_allclose(swing, [0.0, 0.6, 0.8, 0.0], rtol=0, atol=tol)



def test_special_rows_inside_a_vectorised_batch(rng, dtype):
    # The kernels compute every case for every row and select (no branches, so the loop
    # vectorises): special rows among ordinary ones must still come out as their own
    # case, quietly (this suite turns warnings into errors), and leave the others alone.
    n = 64
    u = rng.normal(size=(n, 3)).astype(dtype)
    v = rng.normal(size=(n, 3)).astype(dtype)
    u[3] = 0
    v[5] = 0
    u[7, 1] = np.nan
    v[9] = -2 * u[9]  # antiparallel: half a turn
    v[11] = 3 * u[11]  # parallel: the identity
    q = qk.from_two_vectors(u, v)
    identity = np.array([0, 0, 0, 1], dtype)
    np.testing.assert_array_equal(q[[3, 5]], [identity, identity])
    assert np.all(np.isnan(q[7]))
    tol = 50 * np.finfo(dtype).eps
    np.testing.assert_allclose(q[9, 3], 0, atol=tol)
    np.testing.assert_allclose(q[11], identity, atol=tol)
    ordinary = np.setdiff1d(np.arange(n), [3, 5, 7])
    turned = qk.rotate(q[ordinary], u[ordinary])
    unit = lambda x: x / np.linalg.norm(x, axis=-1, keepdims=True)  # noqa: E731
    np.testing.assert_allclose(unit(turned), unit(v[ordinary]), atol=tol)

    ball = qk.arcball(u, v)
    np.testing.assert_array_equal(ball[[3, 5]], [identity, identity])
    assert np.all(np.isnan(ball[7]))
    np.testing.assert_allclose(np.linalg.norm(ball[ordinary], axis=-1), 1, atol=tol)

    xy = rng.uniform(-0.5, 0.5, (n, 2)).astype(dtype)
    xy[1] = [np.nan, 0.5]  # NaN inside the disk: NaN height
    xy[2] = [np.nan, 5.0]  # far outside on y: on the rim, radius NaN
    xy[3] = [3e30, 4e30]  # outside, squares beyond float32: the rim, no overflow
    xy[4] = [0.6, 0.0]
    xy[5] = [0.0, -1.0]  # on the rim from inside
    points = qk.arcball_point(xy)
    np.testing.assert_array_equal(np.isnan(points[1]), [True, False, True])
    assert points[1, 1] == 0.5
    np.testing.assert_array_equal(np.isnan(points[2]), [True, True, False])
    np.testing.assert_allclose(points[3], [0.6, 0.8, 0], atol=tol)
    np.testing.assert_allclose(points[4], [0.6, 0, 0.8], atol=tol)
    np.testing.assert_array_equal(points[5], [0, -1, 0])
    inside = np.arange(6, n)
    np.testing.assert_allclose(points[inside, 2], np.sqrt(1 - np.sum(xy[inside] ** 2, axis=-1)), rtol=tol)

    quats = unit_quats(rng, (n,)).astype(dtype)
    axes = rng.normal(size=(n, 3)).astype(dtype)
    axes[2] = 0  # no axis: no twist
    quats[4] = [1, 0, 0, 0]
    axes[4] = [0, 0, 1]  # a half turn across the axis: no twist
    quats[6, 0] = np.nan
    swing, twist = qk.swing_twist(quats, axes)
    sign = np.sign(quats[2, 3])  # no axis: the twist is ±identity, with q's sign
    np.testing.assert_array_equal(twist[[2, 4]], [sign * identity, identity])
    np.testing.assert_array_equal(swing[4], quats[4])
    np.testing.assert_allclose(swing[2], sign * quats[2], atol=tol)
    assert np.all(np.isnan(swing[6])) and np.all(np.isnan(twist[6]))
    rest = np.setdiff1d(np.arange(n), [2, 4, 6])
    np.testing.assert_allclose(qk.multiply(swing[rest], twist[rest]), quats[rest], atol=tol)


# ------------------------------------------------------------------ mean


def clustered(rng, n, spread=0.4):
    centre = Rotation.random(random_state=rng)
    return (Rotation.from_rotvec(rng.normal(scale=spread, size=(n, 3))) * centre).as_quat()


@pytest.mark.parametrize("n", [1, 2, 5, 50])
def test_mean_matches_scipy_blind_to_signs(rng, dtype, n):
    q = clustered(rng, n)
    expected = Rotation.from_quat(q).mean().as_quat()
    ours = qk.mean(random_signs(rng, q).astype(dtype))
    assert ours.dtype == dtype and ours[3] >= 0
    tol = 1e-13 if dtype == np.float64 else 3e-6
    np.testing.assert_allclose(rotation_angle_between(ours, expected), 0.0, atol=tol)


@pytest.mark.parametrize("ratio", [1.0, 1e5, 1e10])
def test_weighted_mean_matches_scipy_with_weights_spanning_ten_orders(rng, ratio):
    q = clustered(rng, (12), spread=0.8)
    weights = np.logspace(0, np.log10(ratio), 12)
    rng.shuffle(weights)
    expected = Rotation.from_quat(q).mean(weights=weights).as_quat()
    ours = qk.mean(random_signs(rng, q) * rng.uniform(0.5, 2, (12, 1)), weights)  # any norms
    np.testing.assert_allclose(rotation_angle_between(ours, expected), 0.0, atol=1e-13)
    assert abs(np.linalg.norm(ours) - 1) < 1e-15


def test_mean_minimizes_the_chordal_distance(rng):
    q = clustered(rng, 20, spread=1.0)
    weights = rng.uniform(0, 1, 20)
    m = qk.mean(q, weights)

    def cost(x):
        return np.sum(weights * np.sum((qk.to_matrix(x) - qk.to_matrix(q)) ** 2, axis=(-1, -2)))

    nearby = qk.multiply(Rotation.from_rotvec(rng.normal(scale=1e-3, size=(200, 3))).as_quat(), m)
    assert cost(m) <= np.min([cost(x) for x in nearby])


def test_mean_is_vectorised_and_handles_zero_weights(rng):
    q = np.stack([clustered(rng, 6) for _ in range(4)])  # (4, 6, 4)
    ours = qk.mean(q)
    for i in range(4):
        np.testing.assert_allclose(same_up_to_sign(ours[i], Rotation.from_quat(q[i]).mean().as_quat()),
                                   Rotation.from_quat(q[i]).mean().as_quat(), atol=1e-13)
    assert np.all(np.isnan(qk.mean(q[0], np.zeros(6))))
    # a zero weight drops its item, even one that is not a rotation
    with_junk = np.concatenate([q[0], [[0.0, 0, 0, 0]]])
    np.testing.assert_allclose(qk.mean(with_junk, np.r_[np.ones(6), 0.0]), ours[0], atol=1e-15)
    with pytest.raises(ValueError, match=r"^mean: `weights` must be non-negative"):
        qk.mean(q[0], -np.ones(6))


def test_mean_depends_only_on_the_ratios_of_the_weights_over_the_whole_range(rng, dtype):
    # Weights near the float maximum (whose sum overflows), subnormal weights (whose
    # products with the quaternions' components underflow) and quaternions at the
    # ends of the range give the mean of the same rotations with the plain weights:
    # bit for bit where everything is scaled by a power of two.
    q = clustered(rng, 5).astype(dtype)
    w = np.array([1.0, 2.0, 3.0, 4.0, 5.0], dtype)
    expected = qk.mean(q, w)
    expected64 = Rotation.from_quat(q.astype(float)).mean(weights=w.astype(float)).as_quat()
    assert rotation_angle_between(expected.astype(float), expected64) < (1e-14 if dtype == np.float64 else 1e-6)
    fi = np.finfo(dtype)
    for wscale in (fi.smallest_subnormal, 2.0 ** (fi.minexp + 3), 2.0 ** (fi.maxexp - 4)):  # powers of two
        np.testing.assert_array_equal(qk.mean(q, w * dtype(wscale)), expected, err_msg=str(wscale))
    tol = 1e-14 if dtype == np.float64 else 1e-6
    for wscale in (fi.max / 6, fi.tiny / 3):
        got = qk.mean(q, w * dtype(wscale))
        assert rotation_angle_between(got.astype(float), expected64) < tol, (wscale, got)
    for qscale in ((1e-300, 1e-200, 1e-160, 1e160, 1e300) if dtype == np.float64 else (1e-30, 1e30, 3e37)):
        got = qk.mean(q * dtype(qscale), w)
        assert rotation_angle_between(got.astype(float), expected64) < tol, (qscale, got)


# -------------------------------------------------------- align_vectors


def wahba_exact(a, b, weights):
    """The optimal rotation by an SVD of B = Σ w a bᵀ in 50-digit arithmetic (mpmath):
    rounding relative to the largest weight is then far below double precision."""
    import mpmath

    with mpmath.workdps(50):
        B = mpmath.matrix(3, 3)
        for ai, bi, wi in zip(a, b, weights):
            for r in range(3):
                for c in range(3):
                    B[r, c] += mpmath.mpf(float(wi)) * mpmath.mpf(float(ai[r])) * mpmath.mpf(float(bi[c]))
        u, _, vt = mpmath.svd_r(B)
        d = mpmath.sign(mpmath.det(u * vt))
        R = u * mpmath.diag([1, 1, d]) * vt
        return np.array(R.tolist(), dtype=float)


def noisy_pairs(rng, n, noise):
    truth = Rotation.random(random_state=rng)
    b = rng.normal(size=(n, 3))
    return truth.apply(b) + noise * rng.normal(size=(n, 3)), b, truth


@pytest.mark.parametrize("n", [2, 3, 10])
@pytest.mark.parametrize("ratio", [1.0, 1e5, 1e10])
def test_align_vectors_is_accurate_with_weights_spanning_ten_orders(rng, n, ratio):
    for _ in range(6):
        a, b, _ = noisy_pairs(rng, n, noise=0.3)
        weights = np.logspace(0, np.log10(ratio), n)
        rng.shuffle(weights)
        expected = Rotation.from_matrix(wahba_exact(a, b, weights)).as_quat()
        ours = qk.align_vectors(a, b, weights)
        assert ours[3] >= 0
        assert rotation_angle_between(ours, expected) < 1e-12


@pytest.mark.parametrize("ratio", [1.0, 1e5, 1e10])
def test_align_vectors_matches_scipy(rng, ratio):
    # many pairs: SciPy's SVD is then accurate to ~1e-13 rad even at 1e10
    for _ in range(10):
        a, b, _ = noisy_pairs(rng, 20, noise=0.2)
        weights = np.logspace(0, np.log10(ratio), 20)
        rng.shuffle(weights)
        expected = Rotation.align_vectors(a, b, weights)[0].as_quat()
        ours = qk.align_vectors(a, b, weights)
        assert rotation_angle_between(ours, expected) < 1e-12


def test_align_vectors_recovers_an_exact_rotation_in_both_dtypes(rng, dtype):
    a, b, truth = noisy_pairs(rng, 8, noise=0.0)
    weights = np.logspace(0, 10, 8)
    ours = qk.align_vectors(a.astype(dtype), b.astype(dtype), weights.astype(dtype))
    assert ours.dtype == dtype
    tol = 1e-13 if dtype == np.float64 else 2e-6
    assert rotation_angle_between(ours, truth.as_quat()) < tol


def test_align_vectors_one_pair_is_from_two_vectors(rng):
    a, b = rng.normal(size=(10, 1, 3)), rng.normal(size=(10, 1, 3))
    np.testing.assert_array_equal(qk.align_vectors(a, b), qk.from_two_vectors(b[:, 0], a[:, 0]))


def test_align_vectors_vectorised_defaults_and_degenerate_cases(rng):
    batch = [noisy_pairs(rng, 5, noise=0.1)[:2] for _ in range(3)]
    a, b = np.stack([x for x, _ in batch]), np.stack([y for _, y in batch])
    ours = qk.align_vectors(a, b)
    assert ours.shape == (3, 4)
    for i in range(3):
        expected = Rotation.align_vectors(a[i], b[i])[0].as_quat()
        assert rotation_angle_between(ours[i], expected) < 1e-13
    assert np.all(np.isnan(qk.align_vectors(np.zeros((0, 3)), np.zeros((0, 3)))))
    # all pairs parallel: a whole family is optimal; any one of them, turning b onto a
    u = rng.normal(size=3)
    q = qk.align_vectors([u, 2 * u, -u], [[1.0, 0, 0], [2.0, 0, 0], [-1.0, 0, 0]])
    np.testing.assert_allclose(qk.rotate(q, [1.0, 0, 0]), normalize(u), atol=1e-12)
    with pytest.raises(ValueError, match=r"^align_vectors: `weights` must be non-negative"):
        qk.align_vectors(a[0], b[0], [1.0, 1, -1, 1, 1])


def test_align_vectors_depends_only_on_directions_and_ratios_over_the_whole_range(rng, dtype):
    # a, b and the weights each scaled anywhere in the float range (products of two
    # such vectors overflow or underflow) turn b onto a as the unscaled problem does:
    # bit for bit for powers of two, to rounding for other factors.
    a, b, _ = noisy_pairs(rng, 6, noise=0.2)
    w = rng.uniform(0.5, 2.0, 6)
    a, b, w = a.astype(dtype), b.astype(dtype), w.astype(dtype)
    expected = qk.align_vectors(a, b, w)
    reference = Rotation.align_vectors(a.astype(float), b.astype(float), w.astype(float))[0].as_quat()
    tol = 1e-14 if dtype == np.float64 else 1e-6
    assert rotation_angle_between(expected.astype(float), reference) < tol
    fi = np.finfo(dtype)
    powers = (2.0 ** (fi.minexp + 30), 2.0 ** -300 if dtype == np.float64 else 2.0**-60, 2.0 ** (fi.maxexp - 4))
    for sa, sb, sw in [(s, s, 1.0) for s in powers] + [(s, 1.0 / s, 1.0) for s in powers] + [(1.0, 1.0, s) for s in powers]:
        got = qk.align_vectors(a * dtype(sa), b * dtype(sb), w * dtype(sw))
        np.testing.assert_array_equal(got, expected, err_msg=str((sa, sb, sw)))
    scales = (1e-300, 1e-200, 1e-170, 1e-160, 1e160, 1e300) if dtype == np.float64 else (1e-30, 1e30, 3e37)
    for s in scales:
        for sa, sb, sw in [(s, s, 1.0), (s, 1.0, s), (1.0, s, 1.0)]:
            got = qk.align_vectors(a * dtype(sa), b * dtype(sb), w * dtype(sw))
            assert rotation_angle_between(got.astype(float), reference) < tol, (sa, sb, sw, got)


# ---------------------------------------------------------------- random


def test_random_is_reproducible_unit_and_shaped():
    a = qk.random(1000, rng=42)
    np.testing.assert_array_equal(a, qk.random(1000, rng=np.random.default_rng(42)))
    assert not np.array_equal(a, qk.random(1000, rng=43))
    np.testing.assert_allclose(np.linalg.norm(a, axis=-1), 1.0, atol=1e-15)
    assert qk.random().shape == (4,)
    assert qk.random((2, 3), rng=1).shape == (2, 3, 4)
    f = qk.random(10, rng=1, dtype=np.float32)
    assert f.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(f, axis=-1), 1.0, atol=1e-6)
    generator = np.random.default_rng(3)
    first, second = qk.random(5, rng=generator), qk.random(5, rng=generator)
    assert not np.array_equal(first, second)  # a Generator advances
    with pytest.raises(TypeError, match=r"^random: `dtype` must be float32 or float64, got int64"):
        qk.random(3, dtype=np.int64)


def test_random_is_uniform_over_rotations():
    q = qk.random(200_000, rng=7)
    # uniform on the 3-sphere: E[qᵢ qⱼ] = δᵢⱼ / 4 (σ of each estimate ≈ 0.25 / sqrt(N) = 6e-4)
    np.testing.assert_allclose(q.T @ q / len(q), np.eye(4) / 4, atol=4e-3)
    # the rotation angle θ has density (1 − cos θ) / π on [0, π]: its mean is π/2 + 2/π
    angle = 2 * np.arctan2(np.linalg.norm(q[:, :3], axis=-1), np.abs(q[:, 3]))
    assert abs(angle.mean() - (np.pi / 2 + 2 / np.pi)) < 5e-3


def test_errors_of_the_body_frame_name_the_function_called():
    with pytest.raises(ValueError, match=r"^integrate: `omega` must have shape \(\.\.\., 3\), got \(4,\)"):
        qk.integrate(qk.identity(), [0.0, 0, 1, 0], 1.0, frame="body")
    with pytest.raises(ValueError, match=r"^angular_velocity: cannot broadcast `p` with shape \(2, 4\) against `q` with shape \(3, 4\)"):
        qk.angular_velocity(np.ones((2, 4)), np.ones((3, 4)), 1.0, frame="body")
    with pytest.raises(ValueError, match=r"^integrate_path: `q0` must have shape \(\.\.\., 4\), got \(3,\)"):
        qk.integrate_path([0.0, 0, 1], np.zeros((2, 3)), 0.1, frame="body")


# ------------------------------------------------------ outputs over inputs
# Each output element of integrate_path, mean and align_vectors reads a whole
# sequence of inputs. An out= array over an input must give what the call gives
# without it: the reference is the same call on copies, without out=.


def _sequence_cases(rng):
    """(function, arguments, keywords) with every argument a float64 array."""
    weights = rng.uniform(0.1, 1.0, (3, 5))
    return {
        "integrate_path": (qk.integrate_path, [unit_quats(rng, 3), rng.normal(size=(3, 5, 3)), weights / 5], {}),
        "integrate_path-body": (
            qk.integrate_path,
            [unit_quats(rng, 3), rng.normal(size=(3, 5, 3)), weights / 5],
            {"frame": "body"},
        ),
        "mean": (qk.mean, [rng.normal(size=(3, 5, 4)), weights], {}),
        "align_vectors": (qk.align_vectors, [rng.normal(size=(3, 5, 3)), rng.normal(size=(3, 5, 3)), weights], {}),
    }


def _sharing(value, out_shape, offset):
    """``value`` copied into a fresh buffer, and an out array of ``out_shape`` over the
    same buffer starting ``offset`` elements into it."""
    buffer = np.zeros(max(value.size, offset + int(np.prod(out_shape))))
    into = buffer[: value.size].reshape(value.shape)
    into[...] = value
    return into, buffer[offset : offset + int(np.prod(out_shape))].reshape(out_shape)


@pytest.mark.parametrize("offset", [0, 3])
@pytest.mark.parametrize(
    "case, position",
    [("integrate_path", i) for i in range(3)]
    + [("integrate_path-body", i) for i in range(3)]
    + [("mean", i) for i in range(2)]
    + [("align_vectors", i) for i in range(3)],
)
def test_an_out_over_an_input_gives_the_result_without_it(case, position, offset, rng):
    function, args, kwargs = _sequence_cases(rng)[case]
    expected = function(*[a.copy() for a in args], **kwargs)
    shared = list(args)
    shared[position], out = _sharing(args[position], expected.shape, offset)
    assert function(*shared, out=out, **kwargs) is out
    np.testing.assert_array_equal(out, expected)


def test_mean_into_its_own_rotations_reads_them_all_first(rng):
    # weights of shape (4, 4) make 4 means of the same 4 rotations, out shape (4, 4):
    # out=q is then the very array numpy takes as safe for elementwise work
    q, weights = rng.normal(size=(4, 4)), rng.uniform(0.1, 1.0, (4, 4))
    expected = qk.mean(q.copy(), weights)
    assert qk.mean(q, weights, out=q) is q
    np.testing.assert_array_equal(q, expected)


def test_align_vectors_into_its_own_weights(rng):
    # n = 4 pairs and weights (6, 4): out (6, 4) can be the weights themselves
    a, b, weights = rng.normal(size=(4, 3)), rng.normal(size=(4, 3)), rng.uniform(0.1, 1.0, (6, 4))
    expected = qk.align_vectors(a, b, weights.copy())
    assert qk.align_vectors(a, b, weights, out=weights) is weights
    np.testing.assert_array_equal(weights, expected)
