"""Extreme floating-point values: what every public array function gives for inputs
at the ends of the float range, exactly or within a few eps. Power-of-two scaling is
exact (``f(2^k x) = 2^(d k) f(x)``, down into the subnormals and up to the maximum);
huge and subnormal quaternions, axes and directions give the rotation of their
direction; an infinite component leaves no direction (NaN); and the contract's
identities hold over inputs whose components span the whole float range.

HOMOGENEOUS, IDENTITIES and DIRECTION_ARGUMENTS are mathematical facts of each
function (its degree of homogeneity, its identities, the arguments only whose
direction counts), rows of REGISTRY's. NaN, infinities and subnormals as hostile
input to every function (no crash, no hang, NaN in its own row): test_nan_and_empty.
"""

from __future__ import annotations

import functools
import itertools
import warnings
from typing import Callable, NamedTuple

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import quatkit as qk
from conftest import DTYPES, REGISTRY, as_tuple, spoiled, valid_args, with_arg

pytestmark = pytest.mark.usefixtures("watchdog")


#: Exact power-of-two homogeneity, argument by argument: f(2^k x) = 2^(d k) f(x) for
#: every output, where nothing overflows or underflows. d = 0 (a rotation is blind to
#: the scale of q, a direction to that of its axis) holds for every finite k, even for
#: inputs made subnormal or pushed to the float maximum: the kernels rescale by powers
#: of two before forming sums of squares. Rows: (REGISTRY row, argument, d).
HOMOGENEOUS = [
    ("multiply", "p", 1),
    ("multiply", "q", 1),
    ("conjugate", "q", 1),
    ("inverse", "q", -1),
    ("norm", "q", 2),
    ("magnitude", "q", 1),
    ("normalize", "q", 0),
    ("dot", "p", 1),
    ("dot", "q", 1),
    ("similarity", "p", 0),
    ("similarity", "q", 0),
    ("angular_distance", "p", 0),
    ("angular_distance", "q", 0),
    ("canonical", "q", 1),
    ("rotate", "q", 0),
    ("rotate", "v", 1),
    ("transform", "q", 0),
    ("to_matrix", "q", 0),
    ("from_axis_angle", "axis", 0),
    ("to_axis_angle", "q", 0),
    ("to_rotvec", "q", 0),
    ("to_mrp", "q", 0),
    *[(key, "q", 0) for key, row in REGISTRY.items() if row.name == "to_davenport"],
    *[(key, "q", 0) for key, row in REGISTRY.items() if row.name == "to_euler"],
    ("invert_pose", "q", 0),
    ("inverse_transform", "q", 0),
    ("to_dual_quaternion", "q", 0),
    ("from_dual_quaternion", "dq", 0),
    ("normalize_dual_quaternion", "dq", 0),
    # the interpolations act on q / |q|, whatever the inputs' scale
    ("slerp", "p", 0),
    ("slerp", "q", 0),
    ("slerp-spins", "q", 0),
    ("nlerp", "p", 0),
    ("nlerp", "q", 0),
    ("squad", "q1", 0),
    ("squad", "b2", 0),
    ("squad_control", "prev", 0),
    ("squad_control", "cur", 0),
]


def top_binade_exponents(x, dtype):
    """Per element, the k that puts its largest component in the top binade [max/2, max]."""
    biggest = np.max(np.abs(x.reshape(x.shape[0], -1)), axis=-1)
    _, e = np.frexp(biggest)
    k = np.finfo(dtype).maxexp - e
    return k.reshape((-1,) + (1,) * (x.ndim - 1))


def scalings(dtype, degree):
    """Exponents k to try: fixed ones, and per element ('top') the top binade."""
    if dtype == np.float64:
        return {0: [-1070, -1040, -1000, -500, 500, 1000, "top"], 1: [-500, 500, 1000], -1: [-500, 500], 2: [-250, 250]}[degree]
    return {0: [-145, -135, -120, -60, 60, 120, "top"], 1: [-60, 60, 100], -1: [-60, 60], 2: [-30, 30]}[degree]


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("key, arg, degree", HOMOGENEOUS, ids=[f"{k}-{a}" for k, a, _ in HOMOGENEOUS])
def test_power_of_two_scaling_is_exact(key, arg, degree, dtype, rng):
    row = REGISTRY[key]
    index = list(row.arguments).index(arg)
    args = valid_args(rng, row, (64,), dtype)
    x = args[index]
    for k in scalings(dtype, degree):
        k = top_binade_exponents(x, dtype) if k == "top" else k
        scaled = np.ldexp(x, k).astype(dtype)  # subnormal for the most negative k: bits drop out...
        unscaled = np.ldexp(scaled, -k).astype(dtype)  # ...so compare with what is left of x, exactly
        got = as_tuple(row(*with_arg(args, index, scaled)))
        base = as_tuple(row(*with_arg(args, index, unscaled)))
        for g, b in zip(got, base):
            assert np.isfinite(g).all(), (k, g)
            expected = b if degree == 0 else np.ldexp(b, degree * k).astype(dtype)
            np.testing.assert_array_equal(g, expected, err_msg=f"k={k}")


def test_huge_quaternions_are_finite_and_right():
    swap = np.array([[0.0, 1, 0], [1, 0, 0], [0, 0, -1]])
    for dtype, big in ((np.float64, 1e300), (np.float32, 1e38), (np.float64, 1e-300), (np.float32, 1e-38)):
        q = np.array([big, big, 0, 0], dtype)
        m, n = qk.to_matrix(q), qk.normalize(q)
        eps = np.finfo(dtype).eps
        np.testing.assert_allclose(m, swap, rtol=0, atol=2 * eps)
        np.testing.assert_allclose(n, [np.sqrt(0.5), np.sqrt(0.5), 0, 0], rtol=2 * eps, atol=0)
        np.testing.assert_allclose(qk.rotate(q, [1.0, 2.0, 3.0]), [2.0, 1.0, -3.0], rtol=4 * eps)
        np.testing.assert_allclose(qk.magnitude(q), np.sqrt(2) * np.float64(np.asarray(big, dtype)), rtol=2 * eps)
        np.testing.assert_allclose(qk.to_rotvec(q), [np.pi / np.sqrt(2), np.pi / np.sqrt(2), 0], rtol=4 * eps)
        np.testing.assert_allclose(qk.from_matrix(m), [np.sqrt(0.5), np.sqrt(0.5), 0, 0], rtol=4 * eps, atol=eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_from_axis_angle_of_subnormal_and_huge_axes(dtype):
    # sin(θ/2) / |axis| must neither overflow for a subnormal axis ([inf, inf, inf, w])
    # nor underflow for |axis| near the float maximum ([0, 0, 0, w]).
    fi = np.finfo(dtype)
    expected = qk.from_axis_angle(np.ones(3, dtype), dtype(0.7))
    for value in (fi.smallest_subnormal, fi.smallest_subnormal * 5, fi.tiny, fi.max, fi.max / 2):
        got = qk.from_axis_angle(np.full(3, value, dtype), dtype(0.7))
        np.testing.assert_allclose(got, expected, rtol=0, atol=2 * fi.eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_to_axis_angle_of_a_subnormal_vector_part(dtype):
    # A subnormal |v| has lost the bits a unit axis needs: v / |v| would be 5e-7 off
    # unit length in float32, so v is scaled up by a power of two first.
    x, z = (1.469368e-39, 1.203701e-40) if dtype == np.float32 else (3.1e-310, 2.3e-311)
    q = np.array([x, 0.0, z, -1.0], dtype)
    axis, angle = qk.to_axis_angle(q)
    v = -q[:3].astype(np.float64)  # the w >= 0 sign
    expected = v / np.linalg.norm(v * 2.0**600)
    np.testing.assert_allclose(axis, expected * 2.0**600, rtol=0, atol=2 * np.finfo(dtype).eps)
    assert 0 < angle < 1e-30


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_no_direction_no_rotation(dtype, rng):
    # An infinite component leaves a quaternion, axis or matrix with no direction: NaN in
    # every component of every output. (Whether numpy's "invalid value" warning comes
    # with it differs from kernel to kernel, so warnings are not asserted here.)
    for key, arg, degree in HOMOGENEOUS + [("from_matrix", "m", None)]:
        if degree not in (0, None):
            continue
        row = REGISTRY[key]
        index = list(row.arguments).index(arg)
        args = valid_args(rng, row, (2,), dtype)
        for value, mode in itertools.product((np.inf, -np.inf), ("all", "one")):
            with np.errstate(invalid="ignore", over="ignore"):
                got = as_tuple(row(*spoiled(row, args, index, value, mode)))
            for g in got:
                assert np.isnan(g).all(), (key, value, mode, g)


# ============================================== identities over wide float ranges


@functools.lru_cache(maxsize=None)
def _strategy(kind, dtype, *bounds):
    """Strategies built once (building and validating one per draw is what makes
    hypothesis slow), by kind: mantissas, leading mantissas, exponent offsets, tops."""
    width = 32 if dtype == np.float32 else 64
    fi = np.finfo(dtype)
    if kind == "mantissa":  # zeros, tiny and round numbers included: hypothesis's choice
        return st.floats(-1.0, 1.0, width=width)
    if kind == "leading":
        return st.floats(0.5, 1.0, width=width)
    if kind == "offset":  # from the top exponent down past the subnormals
        return st.integers(-(fi.maxexp - fi.minexp + fi.nmant + 2), 0)
    if kind == "sign":
        return st.sampled_from([-1.0, 1.0])
    return st.integers(*bounds)


def exponent_range(dtype):
    fi = np.finfo(dtype)
    return fi.minexp - fi.nmant, fi.maxexp  # down into the subnormals, up to the maximum


@st.composite
def wide_array(draw, dtype, size, top=None):
    """Non-zero vectors whose components have independent magnitudes over the whole
    float range (subnormal to huge, zeros included), the largest with its exponent in
    ``top`` (default: anywhere it cannot overflow)."""
    lo, hi = exponent_range(dtype)
    top = draw(_strategy("top", dtype, *(top or (lo + 2, hi - 2))))
    mantissa, offset = _strategy("mantissa", dtype), _strategy("offset", dtype)
    m = [draw(mantissa) for _ in range(size)]
    e = [top + draw(offset) for _ in range(size)]
    big = draw(_strategy("index", dtype, 0, size - 1))
    m[big], e[big] = draw(_strategy("leading", dtype)) * draw(_strategy("sign", dtype)), top
    return np.ldexp(np.array(m), np.array(e)).astype(dtype)  # exact, or rounded once to a subnormal


def wide_quaternion(dtype, top=None):
    lo, hi = exponent_range(dtype)
    return wide_array(dtype, 4, top or (lo + 60, hi - 4))  # q and 1/|q| both representable


def wide_vector(dtype, top=None):
    return wide_array(dtype, 3, top)


@st.composite
def exp_domain(draw, dtype):
    """[v, w] with |v| < π (v's components of any magnitude) and e^w far from over/underflow."""
    v = draw(wide_vector(dtype, (-40, 1))).astype(np.float64)
    length = scaled_norm(v)
    if length >= 3.0:
        v = v * (3.0 / length)
    bound = 300.0 if dtype == np.float64 else 40.0
    w = draw(st.floats(-bound, bound))
    return np.append(v, w).astype(dtype)


@st.composite
def rotvec_domain(draw, dtype):
    r = draw(wide_vector(dtype, (-200 if dtype == np.float64 else -60, 1))).astype(np.float64)
    length = scaled_norm(r)
    if length >= 3.1:
        r = r * (3.1 / length)
    return r.astype(dtype)


def scaled_norm(x, axis=None):
    """Euclidean norm without overflow or underflow (np.linalg.norm squares as it goes)."""
    x = np.asarray(x, np.float64)
    s = np.max(np.abs(x), axis=axis, keepdims=axis is not None)
    s = np.where(s > 0, s, 1.0)
    r = s * np.sqrt(np.sum((x / s) ** 2, axis=axis, keepdims=axis is not None))
    return r if axis is None else r[..., 0]


def unit64(q):
    q = np.asarray(q, np.float64)
    return q / scaled_norm(q)


def close_up_to_sign(a, b, atol):
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    assert min(np.max(np.abs(a - b)), np.max(np.abs(a + b))) <= atol, (a, b)


def scaled_matmul(m, v):
    """m @ v for a unit-scale matrix and a vector of any magnitude, in float64."""
    s = np.max(np.abs(v)) or 1.0
    return s * (np.asarray(m, np.float64) @ (np.asarray(v, np.float64) / s))


SEQUENCES = ["".join(a) for a in itertools.product("xyz", repeat=3) if a[0] != a[1] and a[1] != a[2]]
SEQUENCES += [s.upper() for s in SEQUENCES]


class Identity(NamedTuple):
    """An identity of the contract: ``check(dtype, eps, *drawn)`` asserts it, with
    arguments drawn from the strategies ``args(dtype)``."""

    args: Callable
    check: Callable


def _inverse(dtype, eps, q):
    for product in (qk.multiply(q, qk.inverse(q)), qk.multiply(qk.inverse(q), q)):
        np.testing.assert_allclose(product, [0, 0, 0, 1], rtol=0, atol=8 * eps)


def _matrix(dtype, eps, q):
    m = qk.to_matrix(q).astype(np.float64)
    np.testing.assert_allclose(m @ m.T, np.eye(3), rtol=0, atol=8 * eps)
    assert abs(np.linalg.det(m) - 1) <= 8 * eps


def _matrix_round_trip(dtype, eps, q):
    back = qk.from_matrix(qk.to_matrix(q))
    assert back[3] >= 0
    close_up_to_sign(back, unit64(q), 8 * eps)


def _log_exp(dtype, eps, q):
    got = qk.log(qk.exp(q)).astype(np.float64)
    q = q.astype(np.float64)
    assert scaled_norm(got[:3] - q[:3]) <= 16 * eps * max(scaled_norm(q[:3]), np.finfo(dtype).tiny / eps)
    assert abs(got[3] - q[3]) <= 8 * eps * max(1.0, abs(q[3]))


def _rotate_length(dtype, eps, q, v):
    got = qk.rotate(q, v)
    assert np.isfinite(got).all()
    n = scaled_norm(v)
    assert abs(scaled_norm(got) - n) <= 8 * eps * n + np.finfo(dtype).smallest_subnormal * 8


def _rotate_matrix(dtype, eps, q, v):
    expected = scaled_matmul(qk.to_matrix(q), v)
    scale = max(scaled_norm(v), np.finfo(dtype).smallest_subnormal / eps)
    assert scaled_norm(qk.rotate(q, v).astype(np.float64) - expected) <= 8 * eps * scale


def _rotate_composition(dtype, eps, p, q, v):
    got = qk.rotate(qk.multiply(p, q), v).astype(np.float64)
    expected = qk.rotate(p, qk.rotate(q, v)).astype(np.float64)
    scale = max(scaled_norm(v), np.finfo(dtype).smallest_subnormal / eps)
    assert scaled_norm(got - expected) <= 16 * eps * scale


def _normalize(dtype, eps, q):
    n = qk.normalize(q).astype(np.float64)
    np.testing.assert_allclose(n, unit64(q), rtol=0, atol=4 * eps)
    assert abs(scaled_norm(n) - 1) <= 4 * eps


def _magnitude(dtype, eps, q):
    got, expected = float(qk.magnitude(q)), scaled_norm(q)
    assert abs(got - expected) <= 4 * eps * expected + float(np.finfo(dtype).smallest_subnormal)


def _rotvec(dtype, eps, r):
    back = qk.to_rotvec(qk.from_rotvec(r)).astype(np.float64)
    r = r.astype(np.float64)
    scale = max(scaled_norm(r), np.finfo(dtype).tiny / eps)
    assert scaled_norm(back - r) <= 16 * eps * scale


def _axis_angle(dtype, eps, q):
    axis, angle = qk.to_axis_angle(q)
    close_up_to_sign(qk.from_axis_angle(axis, angle), unit64(q), 8 * eps)
    assert 0 <= angle <= np.pi and abs(scaled_norm(axis) - 1) <= 4 * eps


def _euler(dtype, eps, q, seq):
    close_up_to_sign(qk.from_euler(qk.to_euler(q, seq), seq), unit64(q), 16 * eps)


def _distance(dtype, eps, p, q):
    d = qk.angular_distance(p, q)
    assert 0 <= d <= np.pi
    assert abs(d - qk.angular_distance(q, -p)) <= 8 * eps
    assert qk.angular_distance(p, np.ldexp(-p, 3).astype(dtype)) == 0
    s = qk.similarity(p, q)
    assert 0 <= s <= 1 + 2 * eps and abs(s - qk.similarity(-q, p)) <= 2 * eps
    # the same angle from the unit quaternions' dot product, where acos is well conditioned
    c = abs(np.dot(unit64(p), unit64(q)))
    if c < 0.9:
        assert abs(d - 2 * np.arccos(min(c, 1.0))) <= 32 * eps


def _canonical(dtype, eps, q):
    c = qk.canonical(q)
    np.testing.assert_array_equal(qk.canonical(c), c)
    np.testing.assert_array_equal(qk.canonical(-q), c)
    assert np.array_equal(c, q) or np.array_equal(c, -q)
    lead = c[[3, 0, 1, 2]][c[[3, 0, 1, 2]] != 0][0]
    assert lead > 0


def _multiply_identity(dtype, eps, q):
    one = np.array([0, 0, 0, 1], dtype)
    np.testing.assert_array_equal(qk.multiply(q, one), q)
    np.testing.assert_array_equal(qk.multiply(one, q), q)
    np.testing.assert_array_equal(qk.conjugate(qk.conjugate(q)), q)


def _multiply_magnitude(dtype, eps, p, q):
    got = float(qk.magnitude(qk.multiply(p, q)))
    expected = float(qk.magnitude(p)) * float(qk.magnitude(q))
    assert abs(got - expected) <= 8 * eps * expected


def _power(dtype, eps, q):
    u = qk.normalize(q)
    np.testing.assert_allclose(qk.power(u, dtype(1)), u, rtol=0, atol=16 * eps)
    np.testing.assert_allclose(qk.power(u, dtype(0)), [0, 0, 0, 1], rtol=0, atol=4 * eps)
    close_up_to_sign(qk.power(u, dtype(2)), qk.multiply(u, u), 32 * eps)


def _slerp_ends(dtype, eps, p, q):
    close_up_to_sign(qk.slerp(p, q, dtype(0)), qk.normalize(p), 16 * eps)
    close_up_to_sign(qk.slerp(p, q, dtype(1)), qk.normalize(q), 16 * eps)


def _squad_of_equal_controls(dtype, eps, p, q, t):
    # squad(q1, q1, q2, q2, t) = slerp(q1, q2, t) for keys in one hemisphere (squad's
    # inner slerps do not flip; slerp takes the shorter arc).
    p, q = qk.normalize(p), qk.normalize(q)
    q = q * np.copysign(1, qk.dot(p, q))  # slerp's own rule: p·q = -0 flips too
    close_up_to_sign(qk.squad(p, p, q, q, dtype(t)), qk.slerp(p, q, dtype(t)), 64 * eps)


def _integrate_angular_velocity(dtype, eps, p, q):
    for frame in ("world", "body"):
        omega = qk.angular_velocity(p, q, dtype(0.5), frame=frame)
        close_up_to_sign(qk.integrate(qk.normalize(p), omega, dtype(0.5), frame=frame), qk.normalize(q), 256 * eps)


def _swing_twist(dtype, eps, q, axis):
    swing, twist = qk.swing_twist(q, axis)
    close_up_to_sign(qk.multiply(swing, twist), qk.normalize(q), 64 * eps)


def _pose_through_dual_quaternion(dtype, eps, q, t):
    back_q, back_t = qk.from_dual_quaternion(qk.to_dual_quaternion(q, t))
    assert back_q[3] >= 0
    close_up_to_sign(back_q, unit64(q), 8 * eps)
    scale = max(scaled_norm(t), np.finfo(dtype).smallest_subnormal / eps)
    assert scaled_norm(back_t.astype(np.float64) - t) <= 16 * eps * scale


def _pose_and_inverse(dtype, eps, q, t):
    inverse_q, inverse_t = qk.invert_pose(q, t)
    scale = max(scaled_norm(t), np.finfo(dtype).smallest_subnormal / eps)
    for p, s in (qk.compose_poses(q, t, inverse_q, inverse_t), qk.compose_poses(inverse_q, inverse_t, q, t)):
        close_up_to_sign(unit64(p), [0, 0, 0, 1], 8 * eps)
        assert scaled_norm(s) <= 16 * eps * scale


def _q(dtype):
    return wide_quaternion(dtype)


def _q_products(dtype):  # kept away from the ends of the range: their products must not overflow
    return wide_quaternion(dtype, (-400, 400) if dtype == np.float64 else (-50, 50))


def _v(dtype):
    return wide_vector(dtype, None)


#: The foundation's identities (and those implied by the conventions), each over
#: quaternions and vectors whose components span the whole float range. The motion
#: functions' identities are rows here too.
def _t(dtype):
    lo, hi = exponent_range(dtype)
    return wide_vector(dtype, (lo + 2, hi - 4))


IDENTITIES = {
    "q times its inverse is one": Identity(lambda d: [_q(d)], _inverse),
    "to_matrix is orthonormal with det 1": Identity(lambda d: [_q(d)], _matrix),
    "from_matrix of to_matrix is the same rotation": Identity(lambda d: [_q(d)], _matrix_round_trip),
    "log of exp is the identity for |v| < pi": Identity(lambda d: [exp_domain(d)], _log_exp),
    "rotate preserves length": Identity(lambda d: [_q(d), _v(d)], _rotate_length),
    "rotate is to_matrix times v": Identity(lambda d: [_q(d), _v(d)], _rotate_matrix),
    "rotate by a product is rotate twice": Identity(
        lambda d: [_q_products(d), _q_products(d), _v(d)], _rotate_composition
    ),
    "normalize gives the unit quaternion of the same direction": Identity(lambda d: [_q(d)], _normalize),
    "magnitude is the scaled square root of the norm": Identity(lambda d: [_q(d)], _magnitude),
    "to_rotvec of from_rotvec is the identity for |r| < pi": Identity(lambda d: [rotvec_domain(d)], _rotvec),
    "from_axis_angle of to_axis_angle is the same rotation": Identity(lambda d: [_q(d)], _axis_angle),
    "from_euler of to_euler is the same rotation": Identity(lambda d: [_q(d), st.sampled_from(SEQUENCES)], _euler),
    "angular_distance and similarity are symmetric and sign-blind": Identity(lambda d: [_q(d), _q(d)], _distance),
    "canonical picks one of q and -q, for both": Identity(lambda d: [_q(d)], _canonical),
    "one is neutral, conjugate an involution": Identity(lambda d: [_q(d)], _multiply_identity),
    "the magnitude of a product is the product of magnitudes": Identity(
        lambda d: [_q_products(d), _q_products(d)], _multiply_magnitude
    ),
    "power 0, 1 and 2 of a unit quaternion": Identity(lambda d: [_q(d)], _power),
    # interpolation and motion
    "slerp starts at p and ends at q": Identity(lambda d: [_q(d), _q(d)], _slerp_ends),
    "squad with equal controls is slerp": Identity(
        lambda d: [_q(d), _q(d), st.floats(0, 1, allow_nan=False)], _squad_of_equal_controls
    ),
    "integrate undoes angular_velocity, both frames": Identity(lambda d: [_q(d), _q(d)], _integrate_angular_velocity),
    "swing times twist recomposes q": Identity(lambda d: [_q(d), wide_vector(d, (-20, 20))], _swing_twist),
    # poses: translations of any magnitude short of the top binades (their sums must not overflow)
    "a pose comes back from its dual quaternion": Identity(lambda d: [_q(d), _t(d)], _pose_through_dual_quaternion),
    "a pose and its inverse compose to the identity": Identity(lambda d: [_q(d), _t(d)], _pose_and_inverse),
}


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("name", list(IDENTITIES))
@given(data=st.data())
def test_identities_over_wide_float_ranges(name, dtype, data):
    identity = IDENTITIES[name]
    drawn = [data.draw(s) for s in identity.args(dtype)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow, underflow-to-warning or invalid on the way
        identity.check(dtype, float(np.finfo(dtype).eps), *drawn)


# ----------------------------------------------- directions of deeply subnormal vectors
# A unit direction is v / |v| where |v| is normal; a subnormal |v| has lost the bits a
# unit vector needs, and there v is first scaled up by a power of two (exactly).


def subnormal_exponents(dtype):
    """k that put a largest component in [1, 2) at 1e-310 … 4.9e-324 (float32 1e-40 …
    1.4e-45), the last ones leaving a few bits or one."""
    if dtype == np.float64:
        return [-1030, -1045, -1060, -1068, -1072, -1074]
    return [-133, -138, -142, -145, -147, -149]


def unit_top(x):
    """x scaled by powers of two, row by row, to a largest component in [1, 2)."""
    _, e = np.frexp(np.max(np.abs(x), axis=-1, keepdims=True))
    return np.ldexp(x, 1 - e)


#: (REGISTRY row, argument) whose direction alone counts, so that scaling it to a
#: subnormal and back (exactly) must leave the result within a few eps.
DIRECTION_ARGUMENTS = [
    ("from_two_vectors", "u"),
    ("from_two_vectors", "v"),
    ("arcball", "u1"),
    ("arcball", "u2"),
    ("normalize", "q"),
    ("rotate", "q"),
    ("to_matrix", "q"),
    ("from_axis_angle", "axis"),
    ("to_axis_angle", "q"),
    ("swing_twist", "axis"),
    ("invert_pose", "q"),
    ("inverse_transform", "q"),
    ("to_dual_quaternion", "q"),
]


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("key, arg", DIRECTION_ARGUMENTS, ids=lambda a: a if isinstance(a, str) else None)
def test_directions_of_subnormal_arguments_are_those_scaled_up(key, arg, dtype, rng):
    row = REGISTRY[key]
    index = list(row.arguments).index(arg)
    args = valid_args(rng, row, (256,), dtype)
    x = unit_top(args[index].astype(np.float64))
    eps = float(np.finfo(dtype).eps)
    for k in subnormal_exponents(dtype):
        scaled = np.ldexp(x, k).astype(dtype)  # rounded to the few bits a subnormal holds
        assert np.all(np.abs(scaled) < np.finfo(dtype).tiny)
        unscaled = np.ldexp(scaled, -k).astype(dtype)  # exactly what is left of x
        got = as_tuple(row(*with_arg(args, index, scaled)))
        expected = as_tuple(row(*with_arg(args, index, unscaled)))
        for g, e in zip(got, expected):
            np.testing.assert_allclose(g, e, rtol=0, atol=4 * eps, err_msg=f"k={k}")


def two_vector_references(u, v):
    """from_two_vectors and arcball of u and v, in NumPy float64 on unit-size copies:
    [a × h, a · h] with h the unit bisector, and [a × b, a · b]."""
    a, b = unit_top(u.astype(np.float64)), unit_top(v.astype(np.float64))
    a, b = a / np.linalg.norm(a, axis=-1, keepdims=True), b / np.linalg.norm(b, axis=-1, keepdims=True)
    h = (a + b) / np.linalg.norm(a + b, axis=-1, keepdims=True)
    shortest = np.concatenate([np.cross(a, h), np.sum(a * h, axis=-1, keepdims=True)], axis=-1)
    ball = np.concatenate([np.cross(a, b), np.sum(a * b, axis=-1, keepdims=True)], axis=-1)
    return shortest, ball


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_from_two_vectors_and_arcball_of_subnormal_vectors_match_the_closed_form(dtype, rng):
    # Integer vectors times the smallest subnormal and up: exact inputs, so the closed
    # form of the unit-size integers is the answer (for pairs at most ~150° apart, where
    # the reference's bisector is well conditioned).
    fi = np.finfo(dtype)
    eps = float(fi.eps)
    u = rng.integers(-40, 41, (500, 3)).astype(np.float64)
    v = rng.integers(-40, 41, (500, 3)).astype(np.float64)
    nonzero = (np.abs(u).max(1) > 0) & (np.abs(v).max(1) > 0)
    u, v = u[nonzero], v[nonzero]
    au, av = (x / np.linalg.norm(x, axis=1, keepdims=True) for x in (u, v))
    u, v = u[np.linalg.norm(au + av, axis=1) > 0.5], v[np.linalg.norm(au + av, axis=1) > 0.5]
    shortest, ball = two_vector_references(u, v)
    for s in (fi.smallest_subnormal, fi.smallest_subnormal * 2**9, fi.tiny / 2**6):
        for su, sv in ((s, s), (s, dtype(1)), (dtype(1), s)):
            uu, vv = (u * su).astype(dtype), (v * sv).astype(dtype)
            np.testing.assert_allclose(qk.from_two_vectors(uu, vv), shortest, rtol=0, atol=4 * eps)
            np.testing.assert_allclose(qk.arcball(uu, vv), ball, rtol=0, atol=4 * eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_normalize_and_rotate_by_a_subnormal_quaternion(dtype):
    # q = (1, -2, 3, 4) times the smallest subnormal: normalize gives q / sqrt(30), and
    # rotate turns by that rotation (matrix from the closed form of the unit quaternion).
    fi = np.finfo(dtype)
    eps = float(fi.eps)
    c = np.array([1.0, -2.0, 3.0, 4.0])
    unit = c / np.sqrt(30.0)
    x, y, z, w = unit
    m = np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )
    v = np.array([0.25, -1.5, 2.0])
    for s in (fi.smallest_subnormal, fi.smallest_subnormal * 3, fi.tiny / 2**10):
        q = (c * s).astype(dtype)
        np.testing.assert_allclose(qk.normalize(q), unit, rtol=0, atol=2 * eps)
        np.testing.assert_allclose(qk.rotate(q, v.astype(dtype)), m @ v, rtol=0, atol=8 * eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_unit_directions_round_subnormal_quotients_once(dtype, rng):
    # v = (x, y, z) with z so dominant that |v| = |z| exactly, and y normal but y / z
    # subnormal: arcball(e_x, v) = [e_x × b, e_x · b] = (0, -b_z, b_y, b_x) for the unit
    # direction b, whose components must be the quotients v / |z|, each rounded once
    # (rescaling v first would round y to a subnormal, and the quotient again).
    fi = np.finfo(dtype)
    n = 200
    ez = rng.integers(fi.maxexp - 20, fi.maxexp - 2, n)
    gap = rng.integers(-fi.minexp + 1, -fi.minexp + fi.nmant - 2, n)  # y / z from 2^-gap: subnormal
    z = np.ldexp(rng.uniform(1, 2, n) * rng.choice([-1, 1], n), ez)
    y = np.ldexp(rng.uniform(1, 2, n) * rng.choice([-1, 1], n), ez - gap)
    x = -y * rng.uniform(0.5, 2, n)
    v = np.stack([x, y, z], axis=-1).astype(dtype)
    q = qk.arcball(np.array([1, 0, 0], dtype), v)
    with np.errstate(under="ignore"):
        b = v / np.abs(v[:, 2:])
    assert np.any((b[:, 1] != 0) & (np.abs(b[:, 1]) < fi.tiny))
    np.testing.assert_array_equal(q, np.stack([np.zeros(n, dtype), -b[:, 2], b[:, 1], b[:, 0]], axis=-1))


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_arcball_of_an_infinite_vector_is_nan_throughout(dtype):
    # An infinite component leaves no direction (as in test_no_direction_no_rotation).
    finite = np.array([0.0, 1.0, 0.0], dtype)
    for bad in ([np.inf, 0, 0], [1, -np.inf, 2], [np.inf, np.inf, 0]):
        bad = np.array(bad, dtype)
        with np.errstate(invalid="ignore"):
            for u1, u2 in ((bad, finite), (finite, bad)):
                assert np.isnan(qk.arcball(u1, u2)).all()
                assert np.isnan(qk.from_two_vectors(u1, u2)).all()


@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=lambda d: np.dtype(d).name)
def test_align_vectors_of_subnormal_vectors_is_that_of_the_vectors_scaled_up(dtype, rng):
    # Scaling every a (or every b) by one power of two scales Σ w |a − R b|² and leaves
    # its minimizer; subnormal pairs must not underflow to no weight at all.
    a = unit_top(rng.standard_normal((20, 3)))
    b = unit_top(rng.standard_normal((20, 3)))
    k = subnormal_exponents(dtype)[2]
    eps = float(np.finfo(dtype).eps)
    for scale_a, scale_b in ((k, 0), (0, k), (k, k)):
        sa, sb = np.ldexp(a, scale_a).astype(dtype), np.ldexp(b, scale_b).astype(dtype)
        expected = qk.align_vectors(np.ldexp(sa, -scale_a).astype(dtype), np.ldexp(sb, -scale_b).astype(dtype))
        np.testing.assert_allclose(qk.align_vectors(sa, sb), expected, rtol=0, atol=16 * eps)
