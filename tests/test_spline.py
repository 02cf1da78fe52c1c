"""interpolate's cubic rotation spline and the derivatives of every track method.

References: SciPy's RotationSpline (rotations, rates, accelerations), closed forms
(keys at a constant rate), one-sided limits at the keys, and finite differences of
the interpolated rotations through a NumPy quaternion product.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation, RotationSpline

import quatkit as qk

DTYPES = (np.float32, np.float64)
METHODS = ("slerp", "nlerp", "squad", "cubic")


@pytest.fixture
def rng():
    return np.random.default_rng(20261224)


def walk(rng, k, step, spacing=(0.5, 1.5), start=0.0):
    """times (k,) of random unequal spacing and keys (k, 4) of a random walk whose
    consecutive keys are ``step`` rad apart, with random signs."""
    times = start + np.cumsum(rng.uniform(*spacing, k))
    steps = rng.normal(size=(k - 1, 3))
    steps *= step / np.linalg.norm(steps, axis=1)[:, None]
    rotations = [Rotation.identity()]
    for v in steps:
        rotations.append(rotations[-1] * Rotation.from_rotvec(v))
    keys = Rotation.concatenate(rotations).as_quat()
    return times, keys * rng.choice([-1.0, 1.0], size=(k, 1))


def assert_same_rotation(q, expected, atol):
    q, expected = np.asarray(q, np.float64), np.asarray(expected, np.float64)
    distance = np.minimum(np.abs(q - expected).max(-1), np.abs(q + expected).max(-1))
    assert distance.max() <= atol, distance.max()


def multiply_np(a, b):
    av, aw, bv, bw = a[..., :3], a[..., 3:], b[..., :3], b[..., 3:]
    return np.concatenate([aw * bv + bw * av + np.cross(av, bv), aw * bw - np.sum(av * bv, -1, keepdims=True)], -1)


def body_rate_by_differences(q_minus, q, q_plus, h):
    """ω = 2 vec(q⁻¹ ⊗ dq/dt), dq/dt by a central difference of unit quaternions."""
    conjugate = q * np.array([-1.0, -1.0, -1.0, 1.0])
    return 2.0 * multiply_np(conjugate, (q_plus - q_minus) / (2.0 * h))[..., :3]


# ------------------------------------------------------------------ against SciPy


@pytest.mark.parametrize("dtype", DTYPES)
def test_cubic_matches_scipys_rotation_spline_with_extrapolation(rng, dtype):
    times, keys = walk(rng, 25, 0.3)
    t = np.concatenate([rng.uniform(times[0] - 2.0, times[-1] + 2.0, 500), times])
    spline = RotationSpline(times, Rotation.from_quat(keys))
    cast = [np.asarray(a, dtype) for a in (times, keys, t)]
    # Relative to the quantity's scale: float64 at 1e-10 (SciPy has converged for keys
    # this close), float32 to its rounding of the inputs.
    tolerance = 1e-10 if dtype == np.float64 else 2e-5
    got = qk.interpolate(*cast, method="cubic")
    assert got.dtype == dtype and got.shape == t.shape + (4,)
    assert_same_rotation(got, spline(np.asarray(cast[2], np.float64)).as_quat(), tolerance)
    for order in (1, 2):
        got = qk.interpolate(*cast, method="cubic", derivative=order)
        expected = spline(np.asarray(cast[2], np.float64), order)
        assert got.dtype == dtype and got.shape == t.shape + (3,)
        assert np.abs(got - expected).max() <= tolerance * np.abs(expected).max()


def test_cubic_matches_scipy_on_two_and_three_keys(rng):
    for k in (2, 3):
        times, keys = walk(rng, k, 0.7)
        t = np.linspace(times[0] - 1.0, times[-1] + 1.0, 41)
        spline = RotationSpline(times, Rotation.from_quat(keys))
        # SciPy stops its sweeps at a relative change of 1e-9: agreement to 1e-10.
        assert_same_rotation(qk.interpolate(times, keys, t, method="cubic"), spline(t).as_quat(), 1e-10)
        for order in (1, 2):
            expected = spline(t, order)
            got = qk.interpolate(times, keys, t, method="cubic", derivative=order)
            np.testing.assert_allclose(got, expected, rtol=0, atol=1e-10 * max(1.0, np.abs(expected).max()))


def test_cubic_passes_through_every_key(rng):
    times, keys = walk(rng, 30, 1.2)
    assert_same_rotation(qk.interpolate(times, keys, times, method="cubic"), keys, 1e-13)


# ------------------------------------------------------------------ closed forms


@pytest.mark.parametrize("dtype", DTYPES)
def test_cubic_through_keys_at_a_constant_rate_turns_at_that_rate(rng, dtype):
    omega = np.array([0.3, -0.7, 0.4])
    times = np.cumsum(rng.uniform(0.2, 1.0, 12))
    keys = Rotation.from_rotvec(np.multiply.outer(times - times[0], omega)).as_quat()
    t = rng.uniform(times[0] - 1.0, times[-1] + 1.0, 200)
    eps = float(np.finfo(dtype).eps)
    cast = [np.asarray(a, dtype) for a in (times, keys, t)]
    rate = qk.interpolate(*cast, method="cubic", derivative=1)
    acceleration = qk.interpolate(*cast, method="cubic", derivative=2)
    np.testing.assert_allclose(rate, np.broadcast_to(omega, rate.shape), rtol=0, atol=300 * eps)
    np.testing.assert_allclose(acceleration, 0.0, rtol=0, atol=3000 * eps)
    expected = Rotation.from_rotvec(np.multiply.outer(np.asarray(cast[2], np.float64) - cast[0][0], omega)).as_quat()
    assert_same_rotation(qk.interpolate(*cast, method="cubic"), expected, 300 * eps)


# ------------------------------------------------------------------ continuity


@pytest.mark.parametrize("step", [0.3, 2.5, 3.0])
def test_cubic_rate_and_acceleration_are_continuous_at_the_keys(rng, step):
    # Keys 2.5 or 3 rad apart: the continuity equations are far from linear (SciPy's
    # ten sweeps leave jumps of 1e-4 and more in its acceleration here).
    times, keys = walk(rng, 40, step)
    inner = times[1:-1]
    before = np.nextafter(inner, -np.inf)
    for order, scale in ((0, 1.0), (1, None), (2, None)):
        left = qk.interpolate(times, keys, before, method="cubic", derivative=order)
        right = qk.interpolate(times, keys, inner, method="cubic", derivative=order)
        if order == 0:
            assert_same_rotation(left, right, 1e-13)
            continue
        size = np.abs(right).max()
        assert np.abs(left - right).max() <= 1e-12 * size, (order, np.abs(left - right).max(), size)


def test_cubic_continuity_at_the_keys_by_one_sided_limits(rng):
    # One-sided limits from a step h on either side (the rate's difference shrinks
    # as h, the acceleration's as h too: both are Lipschitz across a key).
    times, keys = walk(rng, 12, 2.5)
    inner = times[1:-1]
    for order in (1, 2):
        jumps = []
        for h in (1e-3, 1e-4):
            left = qk.interpolate(times, keys, inner - h, method="cubic", derivative=order)
            right = qk.interpolate(times, keys, inner + h, method="cubic", derivative=order)
            jumps.append(np.abs(left - right).max())
        assert jumps[1] <= 0.2 * jumps[0]


# ------------------------------------------------------------------ other methods


@pytest.mark.parametrize("method", METHODS)
def test_rates_match_differences_of_the_rotations(rng, method):
    times, keys = walk(rng, 9, 0.9)
    t = rng.uniform(times[0], times[-1], 300)
    # Away from the keys, where Slerp and Squad rates jump.
    t = t[np.min(np.abs(t[:, None] - times[None, :]), axis=1) > 1e-3]
    h = 1e-6
    q = [qk.interpolate(times, keys, s, method=method) for s in (t - h, t, t + h)]
    expected = body_rate_by_differences(*q, h)
    got = qk.interpolate(times, keys, t, method=method, derivative=1)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-7 * max(1.0, np.abs(expected).max()))


@pytest.mark.parametrize("method", ["slerp", "nlerp", "cubic"])
def test_accelerations_match_differences_of_the_rates(rng, method):
    times, keys = walk(rng, 9, 0.9)
    t = rng.uniform(times[0], times[-1], 300)
    t = t[np.min(np.abs(t[:, None] - times[None, :]), axis=1) > 1e-3]
    h = 1e-6
    before, after = (qk.interpolate(times, keys, s, method=method, derivative=1) for s in (t - h, t + h))
    expected = (after - before) / (2.0 * h)
    got = qk.interpolate(times, keys, t, method=method, derivative=2)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6 * max(1.0, np.abs(expected).max()))
    if method == "slerp":
        assert not got.any()


def test_slerp_rate_is_the_segments_rotation_vector_over_its_duration(rng):
    times, keys = walk(rng, 6, 1.0)
    relative = Rotation.from_quat(keys[:-1]).inv() * Rotation.from_quat(keys[1:])
    per_segment = relative.as_rotvec() / np.diff(times)[:, None]
    # A query at a key time takes the segment starting there; the last key time holds.
    t = np.concatenate([times[:-1], (times[:-1] + times[1:]) / 2])
    expected = np.concatenate([per_segment, per_segment])
    np.testing.assert_allclose(qk.interpolate(times, keys, t, derivative=1), expected, rtol=1e-13, atol=1e-15)


@pytest.mark.parametrize("method", ["slerp", "nlerp", "squad"])
def test_held_ends_have_no_motion(rng, method):
    times, keys = walk(rng, 5, 1.0)
    t = np.array([times[0] - 3.0, times[-1], times[-1] + 2.0, -np.inf, np.inf])
    for order in (1, 2) if method != "squad" else (1,):
        assert not qk.interpolate(times, keys, t, method=method, derivative=order).any()


def test_cubic_continues_its_end_cubics_and_gives_nan_at_infinity(rng):
    times, keys = walk(rng, 5, 0.5)
    spline = RotationSpline(times, Rotation.from_quat(keys))
    t = np.array([times[0] - 2.0, times[-1] + 2.0])
    assert_same_rotation(qk.interpolate(times, keys, t, method="cubic"), spline(t).as_quat(), 1e-10)
    assert np.isnan(qk.interpolate(times, keys, [np.inf, -np.inf, np.nan], method="cubic")).all()
    assert np.isnan(qk.interpolate(times, keys, np.nan, method="cubic", derivative=2)).all()


@pytest.mark.parametrize("method", METHODS)
def test_derivatives_of_one_key_are_zero_and_of_no_keys_nan(method):
    for order in (1, 2) if method != "squad" else (1,):
        assert not qk.interpolate([1.0], [[0.0, 0.0, 0.6, 0.8]], [0.0, 1.0, 2.0], method=method, derivative=order).any()
        assert np.isnan(qk.interpolate(np.zeros(0), np.zeros((0, 4)), [0.0, 1.0], method=method, derivative=order)).all()
    np.testing.assert_allclose(qk.interpolate([1.0], [[0.0, 0.0, 0.6, 0.8]], 3.0, method=method), [0, 0, 0.6, 0.8])


# ------------------------------------------------------------------ errors, dask, out


@pytest.mark.parametrize("bad", [3, -1, 1.0, True, "1", None])
def test_derivative_must_be_0_1_or_2(bad):
    kind = ValueError if isinstance(bad, int) and not isinstance(bad, bool) else TypeError
    with pytest.raises(kind, match=r"^interpolate: `derivative` must be"):
        qk.interpolate([0.0, 1.0], [[0, 0, 0, 1.0], [0, 0, 1.0, 0]], 0.5, derivative=bad)


def test_squad_has_no_acceleration():
    with pytest.raises(ValueError, match=r"^interpolate: `derivative` must be 0 or 1 with method='squad', got 2$"):
        qk.interpolate([0.0, 1.0], [[0, 0, 0, 1.0], [0, 0, 1.0, 0]], 0.5, method="squad", derivative=2)


def test_derivatives_take_numpy_integers_and_out(rng):
    times, keys = walk(rng, 6, 0.5)
    t = rng.uniform(times[0], times[-1], (3, 5))
    out = np.empty((3, 5, 3))
    result = qk.interpolate(times, keys, t, method="cubic", derivative=np.int64(1), out=out)
    assert result is out
    np.testing.assert_array_equal(out, qk.interpolate(times, keys, t, method="cubic", derivative=1))
    with pytest.raises(ValueError, match=r"^interpolate: "):
        qk.interpolate(times, keys, t, method="cubic", derivative=1, out=np.empty((3, 5, 4)))


def test_cubic_times_are_checked(rng):
    times, keys = walk(rng, 4, 0.5)
    with pytest.raises(ValueError, match=r"^interpolate: `times` must be strictly increasing"):
        qk.interpolate(times[::-1], keys, 0.5, method="cubic", derivative=2)


def test_cubic_spline_is_built_in_the_loops_dtype(rng):
    times, keys = walk(rng, 10, 0.4)
    t = rng.uniform(times[0], times[-1], 50)
    as32 = qk.interpolate(times, keys, t, method="cubic", derivative=1, dtype=np.float32)
    assert as32.dtype == np.float32
    np.testing.assert_array_equal(
        as32, qk.interpolate(*(np.asarray(a, np.float32) for a in (times, keys, t)), method="cubic", derivative=1)
    )


@pytest.mark.parametrize("method,order", [("cubic", 0), ("cubic", 1), ("cubic", 2), ("slerp", 1), ("squad", 1)])
def test_dask_tracks_and_queries_give_the_numpy_result(rng, method, order):
    da = pytest.importorskip("dask.array")
    times, keys = walk(rng, 20, 0.6)
    t = rng.uniform(times[0] - 1.0, times[-1] + 1.0, 100)
    expected = qk.interpolate(times, keys, t, method=method, derivative=order)
    lazy_t = qk.interpolate(times, keys, da.from_array(t, chunks=30), method=method, derivative=order)
    lazy_track = qk.interpolate(da.from_array(times), da.from_array(keys), t, method=method, derivative=order)
    for lazy in (lazy_t, lazy_track):
        assert isinstance(lazy, da.Array)
        np.testing.assert_array_equal(lazy.compute(), expected)


def test_cubic_spline_that_does_not_converge_is_refused():
    # Random keys (up to half a turn apart) at time steps from 0.01 to 1.5: Newton's
    # method on the continuity equations does not settle.
    rng = np.random.default_rng(3)
    keys, times = rng.normal(size=(300, 4)), np.cumsum(rng.uniform(0.01, 1.5, 300))
    with pytest.raises(ValueError, match=r"^interpolate: `keys` must give a cubic spline whose continuity equations"):
        qk.interpolate(times, keys, 1.0, method="cubic")


def test_spline_coefficients_that_do_not_converge_are_nan_not_left_unwritten():
    # The raw ufunc reports −1 steps; its coefficient rows are then NaN, whatever the
    # output memory held before (here: filled with a finite pattern first).
    from quatkit import ufuncs

    rng = np.random.default_rng(3)
    keys, times = rng.normal(size=(300, 4)), np.cumsum(rng.uniform(0.01, 1.5, 300))
    outs = tuple(np.full((300, 3), 7.0) for _ in range(3))
    *coefficients, steps = ufuncs.spline_coefficients(times, keys, out=outs + (np.empty(()),))
    assert steps == -1
    for c in coefficients:
        assert np.isnan(c).all()
