"""quatkit.algebra against the pure-NumPy reference, closed forms and properties."""

from __future__ import annotations

import mpmath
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
    dtype_strategy,
    quaternion_strategy,
    quats,
    sign_aligned,
    unit_quats,
    unit_vectors,
)

I, J, K, ONE = np.eye(4)  # [1,0,0,0] = i, [0,1,0,0] = j, [0,0,1,0] = k, [0,0,0,1] = 1

UNARY = ["conjugate", "inverse", "norm", "magnitude", "normalize", "canonical", "exp", "log"]
BINARY = ["multiply", "dot", "similarity", "angular_distance"]


# ------------------------------------------------- against the reference


@pytest.mark.parametrize("name", UNARY)
def test_unary_matches_reference(name, rng, dtype):
    q = quats(rng, (7, 5)).astype(dtype)
    got = getattr(qk, name)(q)
    assert got.dtype == dtype
    assert got.shape == ((7, 5) if name in ("norm", "magnitude") else (7, 5, 4))
    # Magnitudes reach 3, norms 9, exp's e^w about 20: scale atol accordingly.
    assert_close(got, getattr(ref, name)(q), dtype, scale=20.0)


@pytest.mark.parametrize("name", BINARY)
def test_binary_matches_reference(name, rng, dtype):
    p = quats(rng, 50).astype(dtype)
    q = quats(rng, 50).astype(dtype)
    got = getattr(qk, name)(p, q)
    assert got.dtype == dtype
    assert_close(got, getattr(ref, name)(p, q), dtype, scale=10.0)


def test_power_matches_reference(rng, dtype):
    q = quats(rng, 40).astype(dtype)
    t = rng.uniform(-3, 3, size=40).astype(dtype)
    got = qk.power(q, t)
    assert got.dtype == dtype and got.shape == (40, 4)
    assert_close(got, ref.power(q, t), dtype, scale=30.0)


# -------------------------------------------------------------- multiply


@pytest.mark.parametrize(
    "a, b, product",
    [
        (I, J, K),
        (J, K, I),
        (K, I, J),
        (J, I, -K),
        (K, J, -I),
        (I, K, -J),
        (I, I, -ONE),
        (J, J, -ONE),
        (K, K, -ONE),
        (ONE, I, I),
        (K, ONE, K),
    ],
)
def test_multiply_unit_table(a, b, product, dtype):
    # Pins [x, y, z, w] order (GLM's constructor takes w first) and the Hamilton sign.
    got = qk.multiply(a.astype(dtype), b.astype(dtype))
    np.testing.assert_array_equal(got, product)


def test_multiply_ijk_is_minus_one(dtype):
    i, j, k = (u.astype(dtype) for u in (I, J, K))
    np.testing.assert_array_equal(qk.multiply(qk.multiply(i, j), k), -ONE)


def test_multiply_composes_rotations_q_first(rng):
    # multiply(p, q) is "q first, then p": SciPy's (Rp * Rq) also applies Rq first.
    p, q = unit_quats(rng, 30), unit_quats(rng, 30)
    expected = (Rotation.from_quat(p) * Rotation.from_quat(q)).as_quat()
    assert_close(sign_aligned(qk.multiply(p, q), expected), expected)


def test_multiply_identity_is_neutral(rng, dtype):
    q = quats(rng, 10).astype(dtype)
    np.testing.assert_array_equal(qk.multiply(IDENTITY.astype(dtype), q), q)
    np.testing.assert_array_equal(qk.multiply(q, IDENTITY.astype(dtype)), q)


def test_multiply_is_associative_not_commutative(rng):
    a, b, c = quats(rng, 20), quats(rng, 20), quats(rng, 20)
    assert_close(qk.multiply(qk.multiply(a, b), c), qk.multiply(a, qk.multiply(b, c)), scale=30)
    assert not np.allclose(qk.multiply(a, b), qk.multiply(b, a))


# --------------------------------------------------- conjugate, inverse, norm


def test_conjugate_negates_vector_part(dtype):
    q = np.array([1.0, -2.0, 3.0, -4.0], dtype=dtype)
    np.testing.assert_array_equal(qk.conjugate(q), [-1.0, 2.0, -3.0, -4.0])


@pytest.mark.parametrize("n", [1, 3, 100, 257, 600_000])
def test_conjugate_flips_the_vector_signs_bit_for_bit_in_every_layout(n, dtype, rng):
    # Packed calls up to 16 MiB of output run by rows, larger ones, strided and broadcast
    # operands by columns: each is the sign-bit flip of x, y and z (NaN payloads,
    # signalling NaNs, zeros and infinities included), with no flag raised.
    bits = np.dtype(f"u{np.dtype(dtype).itemsize}")
    q = rng.normal(size=(n, 4)).astype(dtype)
    special = np.array([np.nan, -np.inf, -0.0, 0.0, np.finfo(dtype).smallest_subnormal], dtype)
    q.reshape(-1)[: min(q.size, 40)] = np.resize(special, min(q.size, 40))
    signalling = np.array(0x7FF0000000000123 if dtype == np.float64 else 0x7F800123, bits).view(dtype)
    q[0, 1] = q[-1, 3] = signalling
    sign = np.array([1, 1, 1, 0], bits) << (8 * bits.itemsize - 1)
    expected = (q.view(bits) ^ sign).view(dtype)

    def same(result, reference):
        assert result.dtype == dtype
        np.testing.assert_array_equal(result.view(bits), reference.view(bits))

    with np.errstate(all="raise"):
        same(qk.conjugate(q), expected)
        same(qk.conjugate(np.asfortranarray(q)), expected)  # strided cores
        same(qk.conjugate(np.repeat(q, 2, axis=0)[::2]), expected)  # strided elements
        out = np.empty_like(q)
        same(qk.conjugate(q[-1:], out=out), np.broadcast_to(expected[-1:], q.shape))  # a broadcast input
        in_place = q.copy()
        assert qk.conjugate(in_place, out=in_place) is in_place
        same(in_place, expected)


def test_norm_is_sum_of_squares_and_magnitude_its_root(dtype):
    q = np.array([1.0, 2.0, 2.0, 4.0], dtype=dtype)
    assert qk.norm(q) == 25.0  # not 5: the reference text's norm
    assert qk.magnitude(q) == 5.0
    assert qk.norm(q).dtype == dtype and qk.magnitude(q).dtype == dtype


def test_inverse_closed_form(dtype):
    q = np.array([0.0, 0.0, 2.0, 0.0], dtype=dtype)
    np.testing.assert_array_equal(qk.inverse(q), [0.0, 0.0, -0.5, 0.0])


def test_inverse_of_unit_is_conjugate(rng, dtype):
    q = unit_quats(rng, 20).astype(dtype)
    assert_close(qk.inverse(q), ref.conjugate(q), dtype)


@given(q=quaternion_strategy(), dtype=dtype_strategy)
def test_q_times_inverse_is_one(q, dtype):
    q = q.astype(dtype)
    qinv = qk.inverse(q)
    assert qinv.dtype == dtype
    assert_close(qk.multiply(q, qinv), IDENTITY, dtype, scale=4)
    assert_close(qk.multiply(qinv, q), IDENTITY, dtype, scale=4)


@given(q=quaternion_strategy(bound=50.0, min_norm=1e-3), dtype=dtype_strategy)
def test_normalize_gives_unit_same_direction(q, dtype):
    q = q.astype(dtype)
    n = qk.normalize(q)
    assert n.dtype == dtype
    assert_close(ref.magnitude(n), 1.0, dtype)
    assert_close(n, ref.normalize(q), dtype)


def test_normalize_aliasing_input(rng, dtype):
    q = quats(rng, 25).astype(dtype)
    expected = ref.normalize(q)
    result = qk.normalize(q, out=q)
    assert result is q
    assert_close(q, expected, dtype)


# ---------------------------------------------------------- zero quaternion


ZERO = np.zeros(4)


@pytest.mark.parametrize("name", ["normalize", "inverse"])
def test_zero_gives_nan_and_a_warning(name, dtype):
    # 0/0: the IEEE NaN, and numpy's RuntimeWarning for the flag it raises.
    q = np.array([[0.0, 0, 0, 0], [0, 0, 0, 2]], dtype=dtype)
    with pytest.warns(RuntimeWarning, match="invalid value|divide by zero"):
        got = getattr(qk, name)(q)
    assert np.isnan(got[0]).all()
    expected_second = [0, 0, 0, 1.0] if name == "normalize" else [0, 0, 0, 0.5]
    np.testing.assert_array_equal(got[1], expected_second)


def test_log_of_zero_is_minus_inf_with_divide_warning(dtype):
    with pytest.warns(RuntimeWarning, match="divide by zero"):
        got = qk.log(ZERO.astype(dtype))
    assert got[3] == -np.inf


@pytest.mark.parametrize("name", ["normalize", "inverse", "log"])
def test_zero_warning_follows_errstate(name):
    with np.errstate(all="ignore"):  # no warning at all (filterwarnings = error)
        getattr(qk, name)(ZERO)
    with np.errstate(all="raise"), pytest.raises(FloatingPointError):
        getattr(qk, name)(ZERO)


# -------------------------------------------------------------- huge, tiny


@pytest.mark.parametrize("scale", [1e300, 1e-300, 1e154, 1e-160])
def test_normalize_and_magnitude_huge_and_tiny(scale):
    q = np.array([scale, scale, 0.0, 0.0])
    n = qk.normalize(q)  # no warning allowed: filterwarnings = error
    np.testing.assert_allclose(n, [np.sqrt(0.5), np.sqrt(0.5), 0, 0], rtol=1e-15, atol=1e-16)
    m = qk.magnitude(q)
    assert np.isfinite(m)
    np.testing.assert_allclose(m, np.sqrt(2.0) * scale, rtol=1e-15)


def test_normalize_and_magnitude_huge_float32():
    q = np.array([1e30, 1e30, 0.0, 0.0], dtype=np.float32)
    np.testing.assert_allclose(qk.normalize(q), [np.sqrt(0.5), np.sqrt(0.5), 0, 0], rtol=1e-6)
    np.testing.assert_allclose(qk.magnitude(q), np.sqrt(2.0) * 1e30, rtol=1e-6)


def test_norm_is_the_plain_sum_of_squares_even_when_it_overflows():
    # The issue: norm is the sum of squares (it overflows like one); magnitude does not.
    with np.errstate(over="ignore"):
        assert qk.norm([1e300, 0.0, 0.0, 0.0]) == np.inf
    assert qk.magnitude([1e300, 0.0, 0.0, 0.0]) == 1e300


# ---------------------------------------------------- dot and similarity


def test_dot_is_four_dimensional(dtype):
    p = np.array([1.0, 2.0, 3.0, 4.0], dtype=dtype)
    q = np.array([-1.0, 0.5, 2.0, -0.25], dtype=dtype)
    assert qk.dot(p, q) == -1 + 1 + 6 - 1


def test_similarity_formula_non_unit_and_sign_blind(rng, dtype):
    p = quats(rng, 30).astype(dtype)
    q = quats(rng, 30).astype(dtype)
    expected = np.abs(np.sum(p * q.astype(float), axis=-1)) / (
        np.linalg.norm(p.astype(float), axis=-1) * np.linalg.norm(q.astype(float), axis=-1)
    )
    assert_close(qk.similarity(p, q), expected, dtype)
    assert_close(qk.similarity(p, -q), expected, dtype)
    assert_close(qk.similarity(p, 3 * p), 1.0, dtype)
    assert np.all((qk.similarity(p, q) >= 0) & (qk.similarity(p, q) <= 1 + 1e-6))


def test_similarity_half_turn_apart_is_zero():
    assert qk.similarity(IDENTITY, I) == 0.0
    assert qk.similarity([0.0, 0, 0, 2], [0.0, 0, 0, -1]) == 1.0


# ------------------------------------------------------ angular_distance


def test_angular_distance_matches_scipy(rng, dtype):
    p, q = quats(rng, 60), quats(rng, 60)
    expected = (Rotation.from_quat(p).inv() * Rotation.from_quat(q)).magnitude()
    got = qk.angular_distance(p.astype(dtype), q.astype(dtype))
    assert got.dtype == dtype
    assert_close(got, expected, dtype, scale=10)


def test_angular_distance_is_sign_blind_and_in_range(rng):
    p, q = unit_quats(rng, 200), unit_quats(rng, 200)
    d = qk.angular_distance(p, q)
    assert np.all((d >= 0) & (d <= np.pi))
    np.testing.assert_array_equal(qk.angular_distance(p, -q), d)
    np.testing.assert_array_equal(qk.angular_distance(-p, q), d)
    assert_close(qk.angular_distance(q, p), d)
    assert_close(qk.angular_distance(q, q), 0.0)
    assert_close(qk.angular_distance(q, -q), 0.0)


@pytest.mark.parametrize(
    "q, angle",
    [
        (I, np.pi),
        ([0.0, 0, 0, -1], 0.0),
        ([0.0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)], np.pi / 2),
        ([0.0, 0, -np.sin(np.pi / 4), -np.cos(np.pi / 4)], np.pi / 2),
        ([0.0, 5.0, 0, 5.0], np.pi / 2),  # non-unit
    ],
)
def test_angular_distance_closed_forms(q, angle):
    np.testing.assert_allclose(qk.angular_distance(IDENTITY, q), angle, rtol=1e-15, atol=1e-15)


@pytest.mark.parametrize("theta", [1e-9, 1e-12, 3e-7])
def test_angular_distance_tiny_angles(theta, rng):
    # With p = identity, q = [u sin(θ/2), cos(θ/2)] is exactly the rotation by θ up to the
    # last bit of sin; acos(|p·q|) would give 0 or ~1e-8 here.
    u = unit_vectors(rng, 10)
    q = np.concatenate([u * np.sin(theta / 2), np.full((10, 1), np.cos(theta / 2))], axis=-1)
    d = qk.angular_distance(IDENTITY, q)
    np.testing.assert_allclose(d, theta, rtol=1e-6)
    np.testing.assert_allclose(qk.angular_distance(-q, IDENTITY), theta, rtol=1e-6)


# --------------------------------------------------------------- canonical


@pytest.mark.parametrize(
    "q, expected",
    [
        ([0.0, 0, 0, -1], [0.0, 0, 0, 1]),
        ([1.0, 0, 0, -0.5], [-1.0, 0, 0, 0.5]),  # w leads even when x is larger
        ([-1.0, 2.0, 0, 0], [1.0, -2.0, 0, 0]),  # w == 0: x leads
        ([0.0, -1.0, 3.0, 0], [0.0, 1.0, -3.0, 0]),  # then y
        ([0.0, 0.0, -2.0, 0], [0.0, 0.0, 2.0, 0]),  # then z
        ([0.0, 0.0, 2.0, 0], [0.0, 0.0, 2.0, 0]),
        ([-1.0, 0, 0, -0.0], [1.0, 0, 0, 0.0]),  # -0.0 is zero, not negative
        ([0.0, 0, 0, 0], [0.0, 0, 0, 0]),
    ],
)
def test_canonical_cases(q, expected, dtype):
    got = qk.canonical(np.array(q, dtype=dtype))
    np.testing.assert_array_equal(got, expected)


def test_canonical_is_same_rotation_with_positive_lead(rng):
    q = quats(rng, 100)
    q[:20, 3] = 0.0  # exercise the x, y, z leads
    q[:10, 0] = 0.0
    c = qk.canonical(q)
    np.testing.assert_array_equal(np.abs(c), np.abs(q))
    assert np.all(np.all(c == q, axis=-1) | np.all(c == -q, axis=-1))
    order = c[:, [3, 0, 1, 2]]
    lead = order[np.arange(len(c)), np.argmax(order != 0, axis=-1)]
    assert np.all(lead > 0)
    np.testing.assert_array_equal(qk.canonical(-q), c)


# ----------------------------------------------------------------- exp, log


@pytest.mark.parametrize(
    "q, expected",
    [
        ([0.0, 0, 0, 0], [0.0, 0, 0, 1]),
        ([0.0, 0, 0, 1], [0.0, 0, 0, np.e]),
        ([np.pi / 2, 0, 0, 0], [1.0, 0, 0, 0]),
        ([0.0, 0, np.pi, 0], [0.0, 0, 0, -1]),
        ([0.0, np.pi / 4, 0, np.log(2.0)], [0.0, np.sqrt(2.0), 0, np.sqrt(2.0)]),
        ([1e-300, 0, 0, 0], [1e-300, 0, 0, 1]),  # sin|v|/|v| with no 0/0
    ],
)
def test_exp_closed_forms(q, expected):
    np.testing.assert_allclose(qk.exp(q), expected, rtol=1e-15, atol=1e-15)


@pytest.mark.parametrize("a", [1.0, 2.0, 0.5, 1e-3])
def test_log_of_negative_real(a, dtype):
    got = qk.log(np.array([0.0, 0.0, 0.0, -a], dtype=dtype))
    assert_close(got, [np.pi, 0.0, 0.0, np.log(a)], dtype)


@pytest.mark.parametrize(
    "q, expected",
    [
        ([0.0, 0, 0, 1], [0.0, 0, 0, 0]),
        ([0.0, 0, 0, 3], [0.0, 0, 0, np.log(3.0)]),
        ([1.0, 0, 0, 0], [np.pi / 2, 0, 0, 0]),
        ([0.0, -2.0, 0, 0], [0.0, -np.pi / 2, 0, np.log(2.0)]),
        ([0.0, 0, 1.0, -1.0], [0.0, 0, 3 * np.pi / 4, np.log(2.0) / 2]),
    ],
)
def test_log_closed_forms(q, expected):
    np.testing.assert_allclose(qk.log(q), expected, rtol=1e-15, atol=1e-15)


def test_log_vector_part_at_most_pi(rng):
    q = quats(rng, 500)
    assert np.all(np.linalg.norm(qk.log(q)[:, :3], axis=-1) <= np.pi)


@st.composite
def _exp_domain(draw):
    """Quaternions [v, w] with |v| < π (log's principal branch), w moderate."""
    axis = draw(quaternion_strategy(bound=1.0, min_norm=0.1))[:3]
    length = draw(st.floats(0.0, 3.0))
    w = draw(st.floats(-2.0, 2.0))
    n = np.linalg.norm(axis)
    v = axis / n * length if n > 0 else np.zeros(3)
    return np.append(v, w)


@given(q=_exp_domain(), dtype=dtype_strategy)
def test_log_of_exp_is_identity(q, dtype):
    q = q.astype(dtype)
    got = qk.log(qk.exp(q))
    assert got.dtype == dtype
    assert_close(got, q, dtype, scale=10)


@given(q=quaternion_strategy(bound=3.0, min_norm=0.2), dtype=dtype_strategy)
def test_exp_of_log_is_identity(q, dtype):
    q = q.astype(dtype)
    assert_close(qk.exp(qk.log(q)), q, dtype, scale=10)


def test_exp_of_pure_quaternion_is_rotation(rng):
    # exp([θ u, 0]) rotates by 2θ about u (the reference text's [u sin θ, cos θ]).
    u = unit_vectors(rng, 20)
    theta = rng.uniform(0, 1.5, size=20)
    q = qk.exp(np.concatenate([u * theta[:, None], np.zeros((20, 1))], axis=-1))
    expected = Rotation.from_rotvec(u * 2 * theta[:, None]).as_quat()
    assert_close(sign_aligned(q, expected), expected)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_exp_and_from_rotvec_of_huge_angles_are_finite(dtype):
    # sinc's series (used below 1e-3) was evaluated at every angle and blended with
    # weight 0, and θ⁴/120 overflows from θ ≈ 1.4e10 in float32 (3.8e77 in float64):
    # inf times 0 made the result NaN. sin and cos of such an angle keep none of its
    # digits once |u θ| is rounded, so the checks are unit length, the axis, and
    # from_rotvec(2 v) = ±exp(v) (the same half angle, to the bit).
    theta = np.array([1.5e10, 1e15, 3e30] if dtype == np.float32 else [4e77, 1e100, 1e300], dtype)
    u = np.array([0.6, 0.0, 0.8], dtype)
    v = np.concatenate([u * theta[:, None], np.zeros((len(theta), 1), dtype)], axis=-1)
    tol = 1e-6 if dtype == np.float32 else 1e-12
    for batch in (1, 64):
        got = qk.exp(np.repeat(v, batch, axis=0))[::batch]
        assert np.all(np.isfinite(got))
        np.testing.assert_allclose(np.linalg.norm(got.astype(np.float64), axis=-1), 1, rtol=tol)
        np.testing.assert_allclose(got[:, 0] * 0.8, got[:, 2] * 0.6, atol=tol)
        r = qk.from_rotvec(np.repeat(v[:, :3] * 2, batch, axis=0))[::batch]
        np.testing.assert_array_equal(r, got * np.where(got[:, 3:] < 0, -1, 1).astype(dtype))


def exp_error(q, got):
    """Largest component error of exp(q) against mpmath, over e^w (the result's size), in float64."""
    mpmath.mp.dps = 40
    worst = np.zeros(len(q))
    for i, (row, out) in enumerate(zip(q.astype(np.float64), got.astype(np.float64))):
        v = [mpmath.mpf(float(c)) for c in row[:3]]
        theta = mpmath.sqrt(sum(c * c for c in v))
        ew = mpmath.exp(mpmath.mpf(float(row[3])))
        k = ew * (mpmath.sin(theta) / theta if theta else mpmath.mpf(1))
        exact = [c * k for c in v] + [ew * mpmath.cos(theta)]
        worst[i] = float(max(abs(mpmath.mpf(float(o)) - e) for o, e in zip(out, exact)) / ew)
    return worst


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_exp_is_accurate_across_the_bounds_of_its_series(rng, dtype):
    # |v| swept over (0, 2π + 0.1): the half-angle series below |v|² = 9.86, the quarter
    # angle's up to 39 (|v| < 2π), libmvec beyond; w at 0, ±1 and next to the end of
    # the polynomial e^w's reach (512, float32 32) on both sides.
    eps = np.finfo(dtype).eps
    reach = 32.0 if dtype == np.float32 else 512.0
    bounds = np.sqrt([9.86, 39.0])
    theta = np.concatenate([np.linspace(0, 2 * np.pi + 0.1, 300), bounds, np.nextafter(bounds, 0), np.nextafter(bounds, 9)])
    theta = np.concatenate([theta, [np.pi, 2 * np.pi, np.pi / 2, 1e-9, 1e-20]])
    w = rng.choice([0.0, 1.0, -1.0, reach, -reach, np.nextafter(reach, 0), reach + 0.5, -reach - 0.5], len(theta))
    q = np.concatenate([unit_vectors(rng, len(theta)) * theta[:, None], w[:, None]], axis=-1).astype(dtype)
    for batch in (1, 16):  # alone (padded with copies of itself) and beside others
        got = np.concatenate([qk.exp(np.repeat(row[None], batch, axis=0))[:1] for row in q]) if batch == 1 else qk.exp(q)
        err = exp_error(q, got) / eps
        assert err.max() <= 6, (err.max(), q[np.argmax(err)])


def log_error(q, got):
    """Largest component error of log(q) against mpmath, over max(1, |log q|), in float64."""
    mpmath.mp.dps = 40
    worst = np.zeros(len(q))
    for i, (row, out) in enumerate(zip(q.astype(np.float64), got.astype(np.float64))):
        v = [mpmath.mpf(float(c)) for c in row[:3]]
        w = mpmath.mpf(float(row[3]))
        length = mpmath.sqrt(sum(c * c for c in v))
        k = mpmath.atan2(length, w) / length
        exact = [c * k for c in v] + [mpmath.log(length * length + w * w) / 2]
        size = max(mpmath.mpf(1), mpmath.sqrt(sum(e * e for e in exact)))
        worst[i] = float(max(abs(mpmath.mpf(float(o)) - e) for o, e in zip(out, exact)) / size)
    return worst


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_log_is_accurate_across_the_cases_of_its_angle(rng, dtype):
    # atan2(|v|, w) for |v| below |w| (w of either sign) and above it, next to |v| = |w|,
    # for |v|² next to the bound of the series' domain (2^-200, float32 2^-100) and
    # components next to 2^100 (float32 2^20); |q| from 2^-8 to 2^8 and near 1.
    eps = np.finfo(dtype).eps
    small, large = (2.0**-50, 2.0**20) if dtype == np.float32 else (2.0**-100, 2.0**100)
    angle = np.concatenate([rng.uniform(0, np.pi, 200), [np.pi / 4, 3 * np.pi / 4, np.pi / 2, 1e-3, np.pi - 1e-3]])
    angle = np.concatenate([angle, np.nextafter(np.pi / 4, [0, 4]), np.nextafter(3 * np.pi / 4, [0, 4])])
    size = np.exp2(rng.uniform(-8, 8, len(angle)))
    size[::3] = 1 + rng.uniform(-1e-6, 1e-6, len(size[::3]))
    u = unit_vectors(rng, len(angle))
    q = np.concatenate([u * np.sin(angle)[:, None], np.cos(angle)[:, None]], axis=-1) * size[:, None]
    edges = np.array([[small, 0, 0, 1], [small * 1.5, 0, 0, -1], [small / 2, small / 2, 0, 1], [0, small * 0.7, 0, 2],
                      [large / 2, large / 4, 1, -large / 2], [large / 2, 0, 0, 0], [1, 2, 3, 0], [0, 0, 1, -0.0]])
    q = np.concatenate([q, edges]).astype(dtype)
    for batch in (1, 16):  # alone (padded with copies of itself) and beside others
        got = np.concatenate([qk.log(np.repeat(row[None], batch, axis=0))[:1] for row in q]) if batch == 1 else qk.log(q)
        err = log_error(q, got) / eps
        assert err.max() <= 4, (err.max(), q[np.argmax(err)])


@pytest.mark.parametrize("batch", [1, 64])
def test_exp_and_log_give_zero_components_the_sign_of_the_formula(dtype, batch):
    # exp keeps a zero component of v as it is (where sin|v| / |v| < 0 too); log's vector
    # part is v atan2(|v|, w) / |v| + 0, so a zero component comes out +0.
    q = np.repeat(np.array([[-0.0, 0.0, 4.0, 0.5], [0.0, -0.0, 1.0, -1.0]], dtype), batch, axis=0)
    e, lg = qk.exp(q), qk.log(q)
    np.testing.assert_array_equal(np.signbit(e[:, :2]), np.signbit(q[:, :2]))
    assert not np.signbit(lg[:, :2]).any() and np.all(lg[:, :2] == 0)


@pytest.mark.parametrize("name", ["exp", "log"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_exp_and_log_of_an_element_do_not_depend_on_its_neighbours(rng, dtype, name):
    # One vector of a batch holding an element off the fast path (|v| > 2π or e^w beyond
    # the polynomial's reach for exp, a tiny or huge vector part for log, zero, NaN, an
    # overflow that takes the block through the exact loop, a component whose product
    # underflows) computes the rest as alone.
    single = dtype == np.float32
    q = quats(rng, 4096, 0.3, 3.0).astype(dtype) * dtype(2)
    odd = {5: [7.0, 0.0, 0.0, 1.0], 40: [1.0, 0.0, 0.0, 40.0 if single else 600.0], 77: [np.nan] * 4,
           100: [1.0, 0.0, 0.0, 1000.0], 200: [1e-35 if single else 1e-300, 1.0, 0.0, -30.0 if single else -500.0],
           300: [1e-30 if single else 1e-160, 0.0, 0.0, 1.0], 301: [1e30 if single else 1e200, 1.0, 0.0, 1.0],
           302: [0.0, 0.0, 0.0, 0.0], 303: [0.0, 0.0, 0.0, -2.0], 304: [-0.0, 0.0, 1.0, -1.0]}
    for i, row in odd.items():
        q[i] = row
    f = getattr(qk, name)
    with np.errstate(all="ignore"):
        got = f(q)
        picked = list(range(0, 4096, 7)) + list(odd)
        alone = np.concatenate([f(q[i : i + 1]) for i in picked])
    np.testing.assert_array_equal(alone, got[picked])
    np.testing.assert_array_equal(np.signbit(alone), np.signbit(got[picked]))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_exp_where_it_overflows_matches_complex_exp(dtype):
    # [x, 0, 0, w] multiplies like the complex w + x i, so numpy's complex exp is a
    # reference, including where e^w overflows: a zero component stays zero there
    # (it was 0 times inf, NaN).
    w = np.array([1000.0, 1000.0, -1000.0, 5.0, np.inf, 200.0])
    x = np.array([0.0, 1.0, 0.0, 0.0, 0.0, -2.0])
    q = np.stack([x, np.zeros_like(x), np.zeros_like(x), w], axis=-1).astype(dtype)
    with np.errstate(over="ignore", invalid="ignore"):
        expected = np.exp((w + 1j * x).astype(np.complex64 if dtype == np.float32 else np.complex128))
        for batch in (1, 64):
            got = qk.exp(np.repeat(q, batch, axis=0))[::batch]
            np.testing.assert_allclose(got[:, 3], expected.real, rtol=1e-6)
            np.testing.assert_allclose(got[:, 0], expected.imag, rtol=1e-6)
            np.testing.assert_array_equal(got[:, 1:3], 0)


def test_inverse_keeps_subnormal_components_and_largest_subnormal_q_exact():
    # Review findings: scaling back after the product rounded a tiny component through
    # a subnormal intermediate (189 ulp off); a q whose largest component is subnormal
    # overflowed its scale's quotient where 1/q is finite.
    cases = [([3e-320, 0, 0, 1e-9], [-3e-320 / 1e-18, 0, 0, 1e9]), ([0, 0, 0, 6.675e-309], [0, 0, 0, 1 / 6.675e-309])]
    for q, expected in cases:
        for batch in (1, 64):
            got = qk.inverse(np.tile(q, (batch, 1)))
            np.testing.assert_allclose(got, np.tile(expected, (batch, 1)), rtol=4 * np.finfo(np.float64).eps)
    got = qk.inverse(np.tile(np.array([1.4e-45, 0, 0, 2.3e-4], np.float32), (64, 1)))
    np.testing.assert_allclose(got[:, 0], -np.float64(np.float32(1.4e-45)) / np.float64(np.float32(2.3e-4)) ** 2, rtol=1e-6)


def test_inverse_where_it_overflows_keeps_zero_components():
    # 1 / 1e-310 is beyond the largest double: the nonzero component overflows, the
    # others stay (signed) zero, not 0 times inf.
    for batch in (1, 64):
        with np.errstate(over="ignore"):
            got = qk.inverse(np.tile([1e-310, 0.0, 0.0, 0.0], (batch, 1)))
        np.testing.assert_array_equal(got, np.tile([-np.inf, 0.0, 0.0, 0.0], (batch, 1)))


@pytest.mark.parametrize("name", ["inverse", "magnitude"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_inverse_and_magnitude_have_the_same_bits_on_and_off_their_fast_path(rng, dtype, name):
    # The fast path (a norm within 2^-500..2^498, float 2^-48..2^58) leaves q unscaled. Each q in a group of 16 copies of itself (the
    # fast formula where q is on the path), beside a zero (the full kernel on the whole
    # group), beside a NaN (the exact loop) and alone: the same bits every way, and within
    # 2 ulp of the quotient or root in long double. Norms at and next to the bounds,
    # components spread over the exponent range next to a largest one, subnormals, and a
    # float32 q whose unscaled sum of squares breaks three ties after its first square
    # underflows (N about 2^-54, which the fast path must leave to the scaled kernel).
    single = dtype == np.float32
    lo, hi = (2.0**-48, 2.0**58) if single else (2.0**-500, 2.0**498)
    norms = np.array([lo, np.nextafter(lo, 0), np.nextafter(lo, 1), 4.0, np.nextafter(4.0, 0), 1.0, 0.25, 7.0, 2.0**40,
                      hi, np.nextafter(hi, 0), np.nextafter(hi, np.inf), 2.0**-700, 2.0**700])
    u = quats(rng, len(norms) * 4).reshape(len(norms), 4, 4)
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    q = (u * np.sqrt(norms)[:, None, None]).reshape(-1, 4)
    tiny = float(np.finfo(dtype).smallest_subnormal)
    spread = [[1.0, 2.0**-30, 2.0**-80, 2.0**-200], [0.75, tiny * 3, 0.0, -0.5], [1.5, 0.0, -2.0**-140, 0.0],
              [2.0**-240, 2.0**-600, tiny, 2.0**-250], [0.5, 0.5, -0.5, 0.5], [1.9, 0.1, 0.0, 0.0],
              [3.0, tiny * 5, 2.0**-1000, 1.0], [2.0**200, 2.0**-900, tiny, -2.0**180], [2.0, 0.0, 0.0, 0.0],
              [10273904 * 2.0**-87, (2**24 - 1) * 2.0**-76, 11863283 * 2.0**-63, 4095 * 2.0**-39]]
    with np.errstate(over="ignore"):  # float32: the float64 bounds' rows overflow, dropped below
        q = np.concatenate([q, spread]).astype(dtype)
    if single:
        q = q[np.all(np.isfinite(q), axis=-1) & (np.abs(q).max(axis=-1) > 0)]
    f = getattr(qk, name)
    with np.errstate(all="ignore"):
        runs = []
        for neighbour in (None, np.zeros(4), np.full(4, np.nan)):
            groups = np.repeat(q[:, None], 16, axis=1)
            if neighbour is not None:
                groups[:, 7] = neighbour
            runs.append(f(groups.reshape(-1, 4).astype(dtype)).reshape((len(q), 16) + np.shape(f(q[:1]))[1:])[:, 0])
        runs.append(np.concatenate([f(row[None]) for row in q]))
    for other in runs[1:]:
        np.testing.assert_array_equal(runs[0].view(f"u{q.itemsize}"), other.view(f"u{q.itemsize}"))
    wide = q.astype(np.longdouble)
    n = np.sum(wide * wide, axis=-1)
    exact = np.sqrt(n) if name == "magnitude" else wide * np.array([-1, -1, -1, 1]) / n[:, None]
    normal = (np.abs(exact) <= np.finfo(dtype).max) & (np.abs(exact) >= np.finfo(dtype).tiny)  # no overflow or subnormal
    np.testing.assert_allclose(runs[0].astype(np.longdouble)[normal], exact[normal], rtol=2 * np.finfo(dtype).eps, atol=0)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_log_real_part_at_every_scale(rng, dtype):
    # ln|q| is ln N(q) / 2, on q scaled by 2^-e where N could overflow or underflow,
    # with e ln 2 added back: checked across the exponent range, subnormals included,
    # against ln of the norm in long double from the scaled-down components.
    info = np.finfo(dtype)
    scales = np.geomspace(float(info.smallest_subnormal) * 8, float(info.max) / 8, 60)
    q = quats(rng, 60) / 3 * scales[:, None]  # components up to the scale
    q = q.astype(dtype)
    m = np.abs(q).max(axis=-1, keepdims=True).astype(np.longdouble)
    exact = np.log(m[:, 0]) + 0.5 * np.log(np.sum((q.astype(np.longdouble) / m) ** 2, axis=-1))
    got = qk.log(q)[:, 3].astype(np.longdouble)
    np.testing.assert_allclose(got, exact, rtol=4 * info.eps, atol=info.eps)
    np.testing.assert_array_equal(qk.log(np.array([[0.0, 0.0, 0.6, 0.8], [0.6, 0.0, 0.0, -0.8]], dtype))[:, 3], 0)
    # a component whose square underflows unscaled, beside a largest one below 1/2: no flag
    with np.errstate(all="raise"):
        qk.log(np.tile(np.array([1e-19 if dtype == np.float32 else 1e-154, 0, 0, 0.1], dtype), (64, 1)))


# ------------------------------------------------------------------- power


def test_power_special_exponents(rng, dtype):
    q = quats(rng, 20).astype(dtype)
    assert_close(qk.power(q, 0), np.broadcast_to(IDENTITY, (20, 4)), dtype)
    assert_close(qk.power(q, 1), q, dtype, scale=4)
    assert_close(qk.power(q, 2), ref.multiply(q, q), dtype, scale=10)
    assert_close(qk.power(q, -1), ref.inverse(q), dtype, scale=10)
    half = qk.power(q, 0.5)
    assert_close(ref.multiply(half, half), q, dtype, scale=10)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_power_of_large_and_small_norms_keeps_its_accuracy(rng, dtype):
    # |q|^t was exp(t ln|q|), whose error grows with |t ln|q||: q^1 of a quaternion of
    # norm 1e199 was 189 ulp off q. The error must now be the rounding's, whatever |q|.
    eps = np.finfo(dtype).eps
    for scale in ([1e100, 1e-100, 1e10] if dtype == np.float64 else [1e12, 1e-11, 1e5]):
        q = (quats(rng, 20) * scale).astype(dtype)
        q64 = q.astype(np.float64)
        for t, expected in [(1, q64), (2, ref.multiply(q64, q64)), (-1, ref.inverse(q64)), (3, None)]:
            if expected is None:
                expected = ref.multiply(ref.multiply(q64, q64), q64)
            got = qk.power(q, dtype(t)).astype(np.float64)
            size = np.abs(expected).max(axis=-1, keepdims=True)  # so that the norms do not overflow
            error = np.linalg.norm((got - expected) / size, axis=-1) / np.linalg.norm(expected / size, axis=-1)
            assert error.max() <= 16 * eps, (scale, t, error.max() / eps)


def test_power_zero_and_infinite_edge_cases():
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        # q^0 is the identity for every q without NaN, zero included (pow(0, 0) = 1)
        np.testing.assert_array_equal(qk.power(np.zeros((3, 4)), 0.0), np.tile([0, 0, 0, 1.0], (3, 1)))
        np.testing.assert_array_equal(qk.power(np.zeros(4), 2.0), np.zeros(4))
        # where |q|^t overflows, components that are zero in q's direction stay zero
        np.testing.assert_array_equal(qk.power(np.tile([0, 0, 0, 2.0], (64, 1)), 2000.0), np.tile([0, 0, 0, np.inf], (64, 1)))


def test_power_scales_rotation_angle(rng):
    q = unit_quats(rng, 30)
    t = rng.uniform(0, 1, size=30)
    rotvec = Rotation.from_quat(q).as_rotvec()
    # q^t about the same axis by t times the angle of q's principal log (w >= 0 sheet
    # is angle θ, w < 0 sheet is 2π − θ on the quaternion side); check via SciPy on w >= 0.
    q_pos = np.where(q[:, 3:] < 0, -q, q)
    expected = Rotation.from_rotvec(rotvec * t[:, None]).as_quat()
    assert_close(sign_aligned(qk.power(q_pos, t), expected), expected)


def test_power_broadcasts_t(rng):
    q = unit_quats(rng, 4)
    t = np.linspace(0, 1, 6)[:, None]
    got = qk.power(q, t)
    assert got.shape == (6, 4, 4)
    assert_close(got, ref.power(q[None], t))
