"""Kernels with a fast path for the common part of their domain (loops/adapters.hpp).

from_rotvec and from_axis_angle (angles short of a half turn: sin and cos as series)
and to_rotvec and to_axis_angle (quaternions of moderate size: no rescaling), slerp
(t in [0, 1] and quaternions of moderate size: no vector math call), squad (the same,
with keys and controls on one hemisphere), nlerp (t in [0, 1] and moderate size: one
normalization), power (rotations and |t| <= 1: no vector math call), exp and log
(moderate sizes: no vector math call), from_euler (angles within a half turn: series) and
sclerp (s in [0, 1], rotations of moderate size, translations below 2^500: no vector math call)
decide for 16 elements at once (a short float64 call for 8): all of them on the fast
path, or the full kernel for the group, which gives the fast formula's bits wherever
that holds. An element's result must
therefore not depend on its neighbours, nor on which side of a path's bound it falls
by more than the rounding: checked here against elements computed alone, against a
separate float64 NumPy formula (tests/reference.py), and across the bounds.
"""

from __future__ import annotations

import numpy as np
import pytest

import quatkit as qk
import reference as ref
from conftest import quats, sign_aligned, unit_quats, unit_vectors

# The rare elements include infinities, NaN and zeros on purpose: numpy's warnings for them are expected.
pytestmark = pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")

DTYPES = [np.float64, np.float32]
GROUP = 16  # elements decided together (gufunc::lanes)
LIMIT = np.pi - 2.0**-10  # the from_rotvec / from_axis_angle fast paths' bound on the angle


def each_alone(f, *args):
    """f on each element separately: a one-element call pads its block with copies of it."""
    rows = [f(*(a[i : i + 1] for a in args)) for i in range(len(args[0]))]
    if isinstance(rows[0], tuple):
        return tuple(np.concatenate([r[k] for r in rows]) for k in range(len(rows[0])))
    return np.concatenate(rows)


def assert_same_bits(got, expected):
    got = got if isinstance(got, tuple) else (got,)
    expected = expected if isinstance(expected, tuple) else (expected,)
    for g, e in zip(got, expected):
        assert g.dtype == e.dtype
        np.testing.assert_array_equal(g.view(np.uint8), e.view(np.uint8))


def interleave(common, rare, rng):
    """A batch of `common` with `rare` elements dropped into some groups at random places."""
    out = common.copy()
    groups = len(out) // GROUP
    places = rng.choice(groups, size=min(len(rare), groups), replace=False) * GROUP + rng.integers(0, GROUP, groups)[: len(rare)]
    out[places] = rare[: len(places)]
    return out


def tiny_and_huge(dtype):
    return (1e-200, 1e200) if dtype == np.float64 else (1e-25, 1e25)


def rare_interpolation_inputs(dtype):
    """16 local times and 16 scales that take an interpolation off its fast path: t outside
    [+0, 1] or NaN, and operands tiny, huge, zero or infinite (the others 1)."""
    tiny, huge = tiny_and_huge(dtype)
    t = np.array([-0.5, 1.5, 1 + 1e-7, -0.0, np.nan, 0.3, 0.6, 0.9] * 2)
    scale = np.array([1, 1, 1, 1, 1, tiny, huge, 0, 1, 1, 1, 1, 1, np.inf, 1, tiny])
    return t, scale


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_from_rotvec_element_does_not_depend_on_its_group(dtype, rng):
    tiny, _ = tiny_and_huge(dtype)
    common = unit_vectors(rng, 512) * rng.uniform(0, 3, (512, 1))
    rare = unit_vectors(rng, 16) * np.array([3.2, 4.0, 7.0, 100.0, 1e5, np.inf, np.nan, 2 * np.pi] * 2)[:, None]
    # On the path, beside those: components whose squares underflow, alone or beside a normal one.
    small = np.array([[tiny, 0, 0], [tiny, tiny, -tiny], [1.5, tiny, 0], [0, -2.0, tiny]] * 4)
    r = interleave(interleave(common, rare, rng), small, rng).astype(dtype)
    assert_same_bits(qk.from_rotvec(r), each_alone(qk.from_rotvec, r))


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_from_axis_angle_element_does_not_depend_on_its_group(dtype, rng):
    tiny, huge = tiny_and_huge(dtype)
    axis = unit_vectors(rng, 512) * rng.uniform(0.5, 2, (512, 1))
    angle = rng.uniform(-3, 3, 512)
    # out of the fast path by the angle, by the axis length, or not a rotation at all
    rare_axis = unit_vectors(rng, 16) * np.array([1, 1, 1, 1, tiny, huge, 0, np.nan] * 2)[:, None]
    rare_angle = np.array([4.0, -7.0, 1e4, np.pi, 1.0, -1.0, 2.0, 0.5] * 2)
    places = rng.choice(512 // GROUP, 16, replace=False) * GROUP + rng.integers(0, GROUP, 16)
    axis[places], angle[places] = rare_axis, rare_angle
    axis, angle = axis.astype(dtype), angle.astype(dtype)
    assert_same_bits(qk.from_axis_angle(axis, angle), each_alone(qk.from_axis_angle, axis, angle))


@pytest.mark.parametrize("name", ["to_rotvec", "to_axis_angle"])
@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_from_quaternion_element_does_not_depend_on_its_group(name, dtype, rng):
    tiny, huge = tiny_and_huge(dtype)
    f = getattr(qk, name)
    common = quats(rng, 512)
    rare = np.concatenate(
        [quats(rng, 6) * np.array([tiny, huge, tiny, huge, 0, np.nan])[:, None],
         [[tiny, 0, 0, 1], [0, tiny, tiny, -1], [1, 0, 0, 0], [0, 0, 0, -0.0]]]
    )  # fmt: skip
    q = interleave(common, rare, rng).astype(dtype)
    assert_same_bits(f(q), each_alone(f, q))


def angles_across_the_bound():
    steps = np.array([0, 1e-15, 1e-12, 1e-9, 1e-6, 1e-3])
    return np.concatenate([LIMIT - steps, LIMIT + steps, -LIMIT + steps, -LIMIT - steps, [np.pi, -np.pi]])


def test_from_axis_angle_is_continuous_across_the_fast_path_bound(rng):
    angle = angles_across_the_bound()
    axis = unit_vectors(rng, len(angle)) * rng.uniform(0.5, 2, (len(angle), 1))
    got = qk.from_axis_angle(axis, angle)
    np.testing.assert_allclose(got, ref.from_axis_angle(axis, angle), rtol=0, atol=4 * np.finfo(np.float64).eps)
    # each alone too: a batch of one element decides for it alone
    np.testing.assert_allclose(each_alone(qk.from_axis_angle, axis, angle), got, rtol=0, atol=4e-16)


def test_from_rotvec_is_continuous_across_the_fast_path_bound(rng):
    length = np.abs(angles_across_the_bound())
    r = unit_vectors(rng, len(length)) * length[:, None]
    got = qk.from_rotvec(r)
    np.testing.assert_allclose(got, ref.from_rotvec(r), rtol=0, atol=4 * np.finfo(np.float64).eps)
    np.testing.assert_allclose(each_alone(qk.from_rotvec, r), got, rtol=0, atol=4e-16)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_rotvec_and_axis_angle_of_long_angles_wrap(dtype, rng):
    # Past the fast path the kernels reduce the angle as glibc's sin and cos do: a turn
    # of 2π more is the same rotation (w >= 0 picks the sign).
    axis = unit_vectors(rng, 64)
    angle = rng.uniform(-3, 3, 64)
    eps = np.finfo(dtype).eps
    for turns in [1, 3, -2]:
        longer = angle + 2 * np.pi * turns
        got = qk.from_axis_angle(axis.astype(dtype), longer.astype(dtype))
        expected = qk.from_axis_angle(axis, angle)
        # the rounding of the longer angle itself: |angle| ulps of it, at most ~22 eps
        np.testing.assert_allclose(got, expected, rtol=0, atol=32 * eps)
        got = qk.from_rotvec((axis * np.abs(longer)[:, None]).astype(dtype))
        expected = qk.from_rotvec(axis * np.abs(longer)[:, None])
        np.testing.assert_allclose(got, expected, rtol=0, atol=32 * eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_to_rotvec_and_to_axis_angle_near_the_identity_and_half_turns(dtype, rng):
    # The atan polynomial's ends: t = tan(angle / 4) near 0 and near 1.
    axis = unit_vectors(rng, 8)
    eps = np.finfo(dtype).eps
    for angle in [0.0, 1e-30, 1e-8, 1e-3, 1.0, np.pi / 2, np.pi - 1e-3, np.pi - 1e-8, np.pi]:
        q = np.concatenate([axis * np.sin(angle / 2), np.full((8, 1), np.cos(angle / 2))], axis=-1)
        r = qk.to_rotvec(q.astype(dtype))
        np.testing.assert_allclose(r, ref.to_rotvec(q), rtol=4 * eps, atol=4 * eps * angle)
        ax, an = qk.to_axis_angle(q.astype(dtype))
        np.testing.assert_allclose(an, np.full(8, angle), rtol=4 * eps, atol=0)
        if angle > 0 and (angle > 1e-30 or dtype == np.float64):
            np.testing.assert_allclose(ax, axis, rtol=0, atol=4 * eps)


# The angle's worst error from the exact angle of the rounded input: 2.3 ulp on these
# samples, 3.0 over millions (most of it |v|'s rounding, a square root of a sum of three
# squares); the accuracy table's bound.
ANGLE_ULPS = 4


def ulps_from_exact_angle(q: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """|angle − 2 atan2(|v|, |w|)| in ulps of the result's dtype, the reference in mpmath at 40 digits."""
    import mpmath

    out = []
    with mpmath.workdps(40):
        for row, a in zip(q.astype(np.float64), angle):
            s = mpmath.sqrt(sum(mpmath.mpf(float(c)) ** 2 for c in row[:3]))
            exact = 2 * mpmath.atan2(s, abs(mpmath.mpf(float(row[3]))))
            out.append(float(abs(mpmath.mpf(float(a)) - exact) / np.spacing(angle.dtype.type(float(exact)))))
    return np.array(out)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_to_axis_angle_across_a_quarter_turn(dtype, rng):
    # The angle is 2 atan(min / max) of |v| and w, taken from π/2 where |v| > w: the two
    # formulas meet at a quarter turn (|v| = w), and both must be accurate and agree there.
    eps = np.finfo(dtype).eps
    axis = unit_vectors(rng, 400)
    ratio = np.concatenate([1 + np.linspace(-1e-3, 1e-3, 201), 1 + np.arange(-99, 100) * eps])
    s = np.sqrt(ratio**2 / (1 + ratio**2))
    q = np.concatenate([axis[: len(ratio)] * s[:, None], np.sqrt(1 - s**2)[:, None]], axis=-1).astype(dtype)
    q[-1, :3] = q[-1, 3] * np.array([0.6, 0.8, 0.0], dtype)  # |v| = w up to rounding of |v|
    ax, an = qk.to_axis_angle(q)
    assert ulps_from_exact_angle(q, an).max() <= ANGLE_ULPS
    # and through the full kernel (a quaternion too large for the fast path): the same bits
    big = q * dtype(2.0 ** (600 if dtype == np.float64 else 100))
    assert_same_bits(qk.to_axis_angle(big), (ax, an))
    # nor does the angle step back as |v| / w grows through 1
    order = np.argsort(np.linalg.norm(q[:, :3].astype(np.float64), axis=-1) / q[:, 3].astype(np.float64))
    assert np.all(np.diff(an[order].astype(np.float64)) >= -2 * eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("batch", [1, 64])
def test_to_axis_angle_of_a_half_turn_with_w_below_the_normal_range_raises_no_flag(dtype, batch):
    # Past a quarter turn the angle is π − 2 atan(w / |v|). A review found w / |v|
    # underflowing where the angle is π (w subnormal, or normal but tiny beside |v|).
    tiny = np.finfo(dtype).tiny
    rows = [[1.5, 0, 0, 2 * tiny], [1.5, 0, 0, tiny / 8], [1.5, 0, 0, tiny * 2**-20],
            [3e5, 0, 0, tiny * 100]]
    if dtype == np.float32:
        rows += [[3e38, 0, 0, 3], [3e38, 3e38, 3e38, 1]]
    else:
        rows += [[0, 0, -1.7847491813691924e275, 2.6831897981712843e-33]]
    q = np.repeat(np.array(rows, dtype), batch, axis=0)
    with np.errstate(all="raise"):
        ax, an = qk.to_axis_angle(q)
    np.testing.assert_array_equal(an, np.full(len(q), np.pi, dtype))


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_to_axis_angle_is_accurate_over_the_whole_range(dtype, rng):
    angle = np.concatenate([np.geomspace(1e-6, np.pi, 300), np.pi - np.geomspace(1e-6, 1, 100)])
    axis = unit_vectors(rng, len(angle))
    q = np.concatenate([axis * np.sin(angle / 2)[:, None], np.cos(angle / 2)[:, None]], axis=-1)
    q = (q * rng.uniform(0.5, 2.0, (len(angle), 1))).astype(dtype)  # not unit: the angle is scale-free
    ax, an = qk.to_axis_angle(q)
    assert ulps_from_exact_angle(q, an).max() <= ANGLE_ULPS


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_tiny_and_huge_angles_raise_no_flag(dtype, rng):
    # A review found the polynomials' high powers of a tiny argument underflowing, and
    # from_axis_angle's series overflowing on huge angles it then discarded: numpy saw
    # flags that the formulas do not have. Here every flag is an error.
    axis = unit_vectors(rng, 64)
    eps = np.finfo(dtype).eps
    tiny = [1e-30, 1e-20, 1e-14, 1e-9, 1e-4] if dtype == np.float32 else [1e-300, 1e-200, 1e-100, 1e-30, 1e-9]
    for angle in tiny:
        v = (axis * (angle / 2)).astype(dtype)
        q = np.concatenate([v, np.ones((64, 1), dtype)], axis=-1)
        rotvec = (axis * angle).astype(dtype)
        with np.errstate(all="raise"):
            r = qk.to_rotvec(q)
            ax, an = qk.to_axis_angle(q)
            p = qk.from_axis_angle(axis.astype(dtype), np.full(64, angle, dtype))
            # (sin θ / θ's series once squared a tiny θ: from_rotvec and exp raised underflow)
            from_r = qk.from_rotvec(rotvec)
            e = qk.exp(np.concatenate([rotvec, np.zeros((64, 1), dtype)], axis=-1))
        np.testing.assert_allclose(r, 2 * v.astype(np.float64), rtol=4 * eps)
        np.testing.assert_allclose(an, np.full(64, angle), rtol=4 * eps)
        np.testing.assert_allclose(p[:, :3], v, rtol=4 * eps)
        np.testing.assert_allclose(from_r, np.concatenate([rotvec / 2, np.ones((64, 1))], axis=-1), rtol=4 * eps)
        np.testing.assert_allclose(e, np.concatenate([rotvec, np.ones((64, 1))], axis=-1), rtol=4 * eps)
    with np.errstate(all="raise"):
        for angle in [2e4, 1e5, 1e16, 1e30]:
            qk.from_axis_angle(axis.astype(dtype), np.full(64, angle, dtype))
        # half turns whose w is negligible beside v: w² would underflow
        w = 1e-30 if dtype == np.float32 else 1e-200
        q = np.concatenate([axis, np.full((64, 1), w)], axis=-1).astype(dtype)
        r = qk.to_rotvec(q)
        an = qk.to_axis_angle(q)[1]
    np.testing.assert_allclose(np.linalg.norm(r.astype(np.float64), axis=-1), np.pi, rtol=4 * eps)
    np.testing.assert_allclose(an, np.pi, rtol=4 * eps)


def test_from_axis_angle_keeps_each_component_accurate_near_the_bound(rng):
    # Past an eighth turn the half angle is reduced (cos h = sin(π/2 − h)), so w keeps
    # its relative accuracy up to the fast path's bound, where it is only ~5e-4.
    angle = np.concatenate([LIMIT - np.geomspace(1e-12, 1, 200), np.linspace(-LIMIT, LIMIT, 201)])
    axis = unit_vectors(rng, len(angle))
    q = qk.from_axis_angle(axis, angle)
    np.testing.assert_allclose(q[:, 3], np.cos(angle / 2), rtol=4 * np.finfo(np.float64).eps, atol=0)
    np.testing.assert_allclose(q[:, :3], axis * np.sin(angle / 2)[:, None], rtol=4 * np.finfo(np.float64).eps, atol=1e-300)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_slerp_element_does_not_depend_on_its_group(dtype, rng):
    p, q = quats(rng, 512), quats(rng, 512)
    t = rng.uniform(0, 1, 512)
    # out of the fast path by t (extrapolation, NaN) or by the scale of p or q
    rare_t, rare_scale = rare_interpolation_inputs(dtype)
    rare = interleave(np.arange(512), np.arange(16), rng)  # where the rare elements go
    places = np.flatnonzero(rare != np.arange(512))
    t[places] = rare_t[rare[places]]
    p[places] *= rare_scale[rare[places], None]
    p, q, t = p.astype(dtype), q.astype(dtype), t.astype(dtype)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore", under="ignore"):
        assert_same_bits(qk.slerp(p, q, t), each_alone(qk.slerp, p, q, t))


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_slerp_on_the_fast_path_matches_the_reference_text(dtype, rng):
    # p sin((1 − t)Ω) / sin Ω + q sin(tΩ) / sin Ω in float64 NumPy, q on p's side, against
    # slerp on unit and non-unit pairs down to 1e-6 rad apart (where NumPy's arccos still holds).
    p = unit_quats(rng, 2000)
    q = np.concatenate([unit_quats(rng, 1000), ref.normalize(p[1000:] + rng.normal(0, 1e-6, (1000, 4)))])
    t = rng.uniform(0, 1, 2000)
    q = np.where(np.sum(p * q, axis=-1, keepdims=True) < 0, -q, q)
    omega = np.arccos(np.clip(np.sum(p * q, axis=-1), -1, 1))[:, None]
    expected = (np.sin((1 - t[:, None]) * omega) * p + np.sin(t[:, None] * omega) * q) / np.sin(omega)
    scale = rng.uniform(0.5, 2, (2000, 1))
    got = qk.slerp((p * scale).astype(dtype), (q / scale).astype(dtype), t.astype(dtype))
    eps = np.finfo(dtype).eps
    # float64's reference carries arccos's error near Ω = 0: |δΩ| ~ eps / Ω
    tolerance = 8 * eps + (1e-9 if dtype == np.float64 else 0)
    np.testing.assert_allclose(got, expected, rtol=0, atol=tolerance)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_power_element_does_not_depend_on_its_group(dtype, rng):
    # the fast path: q within 2^-20 of unit norm and |t| <= 1; off it by the norm, by t,
    # or as a negative real (no axis)
    q = unit_quats(rng, 512)
    t = rng.uniform(-1, 1, 512)
    rare_q = np.tile([[0, 0, 0, -1.0], [0, 0, 0, 1.0], [0.5, 0.5, 0.5, 0.5]], (6, 1))[:16]
    rare_q[2] *= 1.01
    rare_t = np.array([0.5, 0.5, 0.5, 2.0, -3.0, np.nan, 0.7, 1.0] * 2)
    places = rng.choice(512, 16, replace=False)
    q[places], t[places] = rare_q, rare_t
    q, t = q.astype(dtype), t.astype(dtype)
    with np.errstate(invalid="ignore"):
        assert_same_bits(qk.power(q, t), each_alone(qk.power, q, t))


def slerp_by_power(p, q, t):
    """float64 NumPy slerp* of p and q as given (no flip), p ⊗ (p⁻¹ ⊗ q)^t: the arc
    Ω = 2 atan2(|v|, w) of p⁻¹ ⊗ q = (v, w) and p ⊗ (v̂ sin(tΩ/2), cos(tΩ/2)), which
    keeps its accuracy for tiny arcs and for nearly opposite p and q alike."""
    p, q = ref.normalize(p), ref.normalize(q)
    r = ref.multiply(ref.conjugate(p), q)
    v, w = r[..., :3], r[..., 3:]
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    half = np.arctan2(length, w) * np.asarray(t, np.float64)[..., None]
    axis = v / np.where(length == 0, 1, length)
    return ref.multiply(p, np.concatenate([axis * np.sin(half), np.cos(half)], axis=-1))


def squad_by_powers(q1, a1, b2, q2, t):
    t = np.asarray(t, np.float64)
    outer, inner = slerp_by_power(q1, q2, t), slerp_by_power(a1, b2, t)
    return slerp_by_power(outer, inner, 2 * t * (1 - t))


def turned_by(rng, q, angle):
    """q turned by `angle` (quaternion arc) towards a random direction perpendicular to it."""
    v = rng.standard_normal(q.shape)
    v -= q * np.sum(v * q, axis=-1, keepdims=True)
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    return np.cos(angle)[:, None] * q + np.sin(angle)[:, None] * v


def squad_on_one_side(rng, n, arc):
    """n sets (q1, a1, b2, q2) with every pairwise dot product >= 0: q2 and the controls up
    to `arc` (quaternion arc, rad, a sampler) from q1, rejected where a dot product is negative."""
    sets = []
    while sum(len(s[0]) for s in sets) < n:
        q1 = unit_quats(rng, 4 * n)
        q2, a1, b2 = (turned_by(rng, q1, arc(4 * n)) for _ in range(3))
        keys = (q1, a1, b2, q2)
        ok = np.all([np.sum(x * y, axis=-1) >= 0 for i, x in enumerate(keys) for y in keys[i + 1 :]], axis=0)
        sets.append([k[ok] for k in keys])
    return [np.concatenate([s[k] for s in sets])[:n] for k in range(4)]


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_squad_element_does_not_depend_on_its_group(dtype, rng):
    q1, a1, b2, q2 = squad_on_one_side(rng, 512, lambda n: rng.uniform(0, 0.7, n))
    t = rng.uniform(0, 1, 512)
    # off the fast path by t (extrapolation, NaN), by a scale, or by a control on the far side
    rare_t, rare_scale = rare_interpolation_inputs(dtype)
    flip = np.array([1.0] * 8 + [-1.0] * 8)
    places = rng.choice(512, 16, replace=False)
    t[places] = rare_t
    q1[places] *= rare_scale[:, None]
    a1[places] *= flip[:, None]
    args = [x.astype(dtype) for x in (q1, a1, b2, q2, t)]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore", under="ignore"):
        assert_same_bits(qk.squad(*args), each_alone(qk.squad, *args))


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_squad_on_the_fast_path_matches_the_reference_text(dtype, rng):
    # keys and controls on one side, from nearly perpendicular pairs (the fast path's bound,
    # a dot product of 0) to arcs of 1e-12 rad, t at and next to 0 and 1, any norms
    wide = squad_on_one_side(rng, 600, lambda n: rng.uniform(0, np.pi / 2, n))
    edge = squad_on_one_side(rng, 200, lambda n: np.pi / 2 - 10.0 ** rng.uniform(-9, -3, n))
    near = squad_on_one_side(rng, 200, lambda n: 10.0 ** rng.uniform(-12, -3, n))
    keys = [np.concatenate(k) for k in zip(wide, edge, near)]
    tiny_t = 1e-200 if dtype == np.float64 else 1e-20  # t S(t² Ω²) and its products stay normal
    t = np.concatenate([rng.uniform(0, 1, 700), np.resize([0.0, 1.0, 0.5, tiny_t, 1 - 1e-7, 1e-7], 300)])
    keys = [k.astype(dtype) for k in keys]
    t = t.astype(dtype)
    scaled = [k * rng.uniform(0.5, 2, (1000, 1)).astype(dtype) for k in keys]
    with np.errstate(all="raise"):  # no flag on the fast path, tiny t included
        got = qk.squad(*scaled, t)
    expected = squad_by_powers(*(k.astype(np.float64) for k in keys), t.astype(np.float64))
    np.testing.assert_allclose(got, expected, rtol=0, atol=8 * np.finfo(dtype).eps)
    # the endpoints are the keys
    ends = np.isin(t, [0.0, 1.0])
    np.testing.assert_allclose(got[ends], ref.normalize(np.where((t[ends] == 0)[:, None], keys[0][ends], keys[3][ends])),
                               rtol=0, atol=2 * np.finfo(dtype).eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_squad_on_and_off_the_fast_path_agree_at_its_bound(dtype, rng):
    # a control just across a dot product of 0 takes the full kernel: the two are within rounding
    q1, q2 = unit_quats(rng, 400), None
    q2 = turned_by(rng, q1, rng.uniform(0, 0.3, 400))
    a1 = turned_by(rng, q1, np.pi / 2 - np.resize([1e-7, -1e-7], 400))
    b2 = q2
    t = rng.uniform(0, 1, 400)
    args = [x.astype(dtype) for x in (q1, a1, b2, q2, t)]
    expected = squad_by_powers(q1, a1, b2, q2, t)
    np.testing.assert_allclose(qk.squad(*args), expected, rtol=0, atol=8 * np.finfo(dtype).eps)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_squad_with_control_points_far_apart_matches_the_reference_text(dtype, rng):
    # the control points' arc past a quarter turn, up to near a half turn (a fast-turning
    # track): on the fast path still, whose second and third arcs take any length. Near a
    # half turn the arc's own plane is ill-conditioned (|a1 + b2| is small, and the inputs'
    # rounding moves it): the error allowed grows as 1 / (π − Ω).
    n = 1000
    q1 = unit_quats(rng, n)
    q2 = turned_by(rng, q1, rng.uniform(0, 0.6, n))
    omega = np.concatenate([rng.uniform(np.pi / 2, np.pi - 0.05, n - 100), np.pi - 10.0 ** rng.uniform(-3, -1.3, 100)])
    a1 = turned_by(rng, q1, rng.uniform(0, 0.4, n))
    b2 = turned_by(rng, a1, omega)
    t = np.concatenate([rng.uniform(0, 1, n - 100), np.resize([0.0, 1.0, 0.5, 0.25], 100)])
    args = [x.astype(dtype) for x in (q1 * 1.5, a1, b2 * 0.75, q2, t)]
    with np.errstate(all="raise"):
        got = qk.squad(*args)
    expected = squad_by_powers(*(a.astype(np.float64) for a in args))
    tolerance = 8 * np.finfo(dtype).eps / (np.pi - omega)
    assert np.all(np.max(np.abs(got - expected), axis=-1) <= tolerance)


def test_squad_with_opposite_control_points_turns_about_the_z_axis_of_the_first():
    # a1 = −b2 exactly: no plane; slerp*(a1, −a1; t) is cos(tπ) a1 + sin(tπ) a1 ⊗ k, as
    # the full kernel takes it, on the fast path as well (q1·q2 >= 0, t in [0, 1])
    rng = np.random.default_rng(7)
    q1 = unit_quats(rng, 64)
    a1 = unit_quats(rng, 64)
    t = rng.uniform(0, 1, 64)
    k = np.array([0.0, 0.0, 1.0, 0.0])
    inner = np.cos(t * np.pi)[:, None] * a1 + np.sin(t * np.pi)[:, None] * ref.multiply(a1, k)
    expected = slerp_by_power(q1, inner, 2 * t * (1 - t))
    np.testing.assert_allclose(qk.squad(q1, a1, -a1, q1, t), expected, rtol=0, atol=8 * np.finfo(np.float64).eps)


def nlerp_reference(p, q, t):
    """float64 NumPy nlerp: normalize((1 − t) p̂ + t q̂), q̂ negated where p·q < 0."""
    p, q = ref.normalize(p), ref.normalize(q)
    q = np.where(np.sum(p * q, axis=-1, keepdims=True) < 0, -q, q)
    return ref.normalize((1 - t[:, None]) * p + t[:, None] * q)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_nlerp_element_does_not_depend_on_its_group(dtype, rng):
    p, q = quats(rng, 512), quats(rng, 512)
    t = rng.uniform(0, 1, 512)
    rare_t, rare_scale = rare_interpolation_inputs(dtype)
    places = rng.choice(512, 16, replace=False)
    t[places] = rare_t
    q[places] *= rare_scale[:, None]
    p, q, t = p.astype(dtype), q.astype(dtype), t.astype(dtype)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore", under="ignore"):
        assert_same_bits(qk.nlerp(p, q, t), each_alone(qk.nlerp, p, q, t))


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_nlerp_on_the_fast_path_matches_the_normalized_lerp(dtype, rng):
    # any norms within the fast path's moderate range, pairs from equal to opposite, t at the ends
    tiny, huge = (2.0**-240, 2.0**240) if dtype == np.float64 else (2.0**-25, 2.0**25)
    # nearly perpendicular pairs stay clear of the dtype's rounding of p·q (whose sign picks the arc)
    margin = -9 if dtype == np.float64 else -5
    p = unit_quats(rng, 1200)
    q = np.concatenate([unit_quats(rng, 400), turned_by(rng, p[400:800], np.pi / 2 - 10.0 ** rng.uniform(margin, -3, 400)),
                        -turned_by(rng, p[800:], 10.0 ** rng.uniform(-12, -3, 400))])
    t = np.concatenate([rng.uniform(0, 1, 900), np.resize([0.0, 1.0, 0.5, 1e-30], 300)])
    sp = np.exp(rng.uniform(np.log(tiny), np.log(huge), (1200, 1)))
    sq = np.exp(rng.uniform(np.log(tiny), np.log(huge), (1200, 1)))
    args = ((p * sp).astype(dtype), (q * sq).astype(dtype), t.astype(dtype))
    with np.errstate(all="raise"):
        got = qk.nlerp(*args)
    expected = nlerp_reference(*(a.astype(np.float64) for a in args))
    np.testing.assert_allclose(got, expected, rtol=0, atol=4 * np.finfo(dtype).eps)


def rare_translations(dtype):
    """16 scales that take a translation off sclerp's fast path (huge, infinite, NaN) or keep
    it there (zero, tiny, the largest on the path), the others 1."""
    tiny, _ = tiny_and_huge(dtype)
    past, last = (2.0**501, 2.0**499) if dtype == np.float64 else (2.0**61, 2.0**59)
    return np.array([past, np.inf, np.nan, 0, tiny, last, 1, 1] * 2)


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_sclerp_element_does_not_depend_on_its_group(dtype, rng):
    # off the fast path by s (outside [+0, 1], NaN), by the scale of a rotation (tiny, huge,
    # zero, infinite) or by a translation past 2^500 (float 2^60) or not finite
    q1, q2 = quats(rng, 512), quats(rng, 512)
    t1, t2 = 3 * rng.standard_normal((512, 3)), 3 * rng.standard_normal((512, 3))
    s = rng.uniform(0, 1, 512)
    rare_s, rare_scale = rare_interpolation_inputs(dtype)
    places = rng.choice(512, 48, replace=False)
    s[places[:16]] = rare_s
    q2[places[16:32]] *= rare_scale[:, None]
    t1[places[32:], rng.integers(0, 3, 16)] *= rare_translations(dtype)
    args = [a.astype(dtype) for a in (q1, t1, q2, t2, s)]
    with np.errstate(invalid="ignore", divide="ignore", over="ignore", under="ignore"):
        assert_same_bits(qk.sclerp(*args), each_alone(qk.sclerp, *args))


def screw_pairs(rng, n):
    """n pairs of poses whose relative rotations span equal to half a turn apart (quaternion
    arcs up to π/2, crowded at both ends), with norms off 1 and translations of size ~3,
    and s in [0, 1]: a third of them with s θ within 10⁻⁶ of 1 (θ = 2 × the arc), where
    the power's b switches from its series to its closed form."""
    k = n // 3
    arc = np.concatenate([rng.uniform(0, np.pi / 2, n - 2 * k), 10.0 ** rng.uniform(-9, -1, k // 2),
                          np.pi / 2 - 10.0 ** rng.uniform(-7, -1, k - k // 2), rng.uniform(0.6, 1.5, k)])
    q1 = unit_quats(rng, n)
    q2 = turned_by(rng, q1, arc) * np.where(rng.uniform(size=(n, 1)) < 0.5, -1, 1)
    s = np.concatenate([rng.uniform(0, 1, n - k), (1 + rng.uniform(-1e-6, 1e-6, k)) / (2 * arc[n - k :])])
    norms = rng.uniform(0.5, 2, (2, n, 1))
    return q1 * norms[0], 3 * rng.standard_normal((n, 3)), q2 * norms[1], 3 * rng.standard_normal((n, 3)), s


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_sclerp_on_the_fast_path_matches_the_reference(dtype, rng):
    args = [a.astype(dtype) for a in screw_pairs(rng, 1500)]
    with np.errstate(all="raise"):
        got_q, got_t = qk.sclerp(*args)
    expected_q, expected_t = ref.sclerp(*(a.astype(np.float64) for a in args))
    eps = np.finfo(dtype).eps
    # float64's reference carries the cancellation of its b = (θ − sin θ)/θ³ above θ = 0.01
    ulps = (16, 64) if dtype == np.float64 else (8, 16)
    sizes = np.linalg.norm(args[1], axis=-1) + np.linalg.norm(args[3], axis=-1)
    np.testing.assert_allclose(got_q, expected_q, rtol=0, atol=ulps[0] * eps)
    assert np.all(np.abs(got_t - expected_t) <= ulps[1] * eps * sizes[:, None])
    assert np.all(np.sum(got_q * args[0], axis=-1) > 0)  # q1's hemisphere


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
def test_sclerp_on_and_off_the_fast_path_agree_at_its_bounds(dtype, rng):
    # s = 1 and +0 (on the path) against the next s past 1 and −0 (off it), and
    # translations either side of 2^500 (float 2^60)
    q1, t1, q2, t2, _ = (a.astype(dtype) for a in screw_pairs(rng, 300))
    eps = np.finfo(dtype).eps
    sizes = (np.linalg.norm(t1, axis=-1) + np.linalg.norm(t2, axis=-1))[:, None]
    for on, off in [(1, np.nextafter(dtype(1), dtype(2))), (0.0, -0.0)]:
        on_q, on_t = qk.sclerp(q1, t1, q2, t2, dtype(on))
        off_q, off_t = qk.sclerp(q1, t1, q2, t2, dtype(off))
        # up to sign: at s = 1 next to a half turn, the sign of the power's w is rounding's
        np.testing.assert_allclose(sign_aligned(on_q, off_q), off_q, rtol=0, atol=8 * eps)
        assert np.all(np.abs(on_t - off_t) <= 32 * eps * sizes)
    s = rng.uniform(0, 1, 300).astype(dtype)
    bound = 2.0**500 if dtype == np.float64 else 2.0**60
    on_q, on_t = qk.sclerp(q1, t1, q2, t2 * dtype(bound / 64), s)  # components below 2^-2 bound
    off_q, off_t = qk.sclerp(q1, t1, q2, t2 * dtype(bound * 2), s)
    np.testing.assert_allclose(on_q, off_q, rtol=0, atol=8 * eps)
    scaled, off_t = on_t.astype(np.float64) * 128, off_t.astype(np.float64)
    assert np.all(np.abs(scaled - off_t) <= 32 * eps * np.linalg.norm(off_t, axis=-1, keepdims=True))
