"""Euler angles (quatkit.euler) against SciPy's Rotation, in all 24 conventions.

SciPy is the independent reference: it shares no code with the C++ kernels, stores
quaternions scalar-last like quatkit, and spells sequences the same way. Its own
gimbal-lock threshold is 1e-7 rad (with a warning); quatkit decides the lock to
within rounding, so next to the lock the two are compared as rotations, not angles.
"""

from __future__ import annotations

import doctest
import itertools
import re
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatkit as qk
import quatkit.euler

AXES = ["".join(a) for a in itertools.product("xyz", repeat=3) if a[0] != a[1] and a[1] != a[2]]
SEQUENCES = AXES + [a.upper() for a in AXES]  # 12 extrinsic, then 12 intrinsic
DTYPES = [np.float32, np.float64]

# Round-trip and SciPy tolerances in units of |q| or radians. float32 kernels carry
# about 1.2e-7 relative rounding per operation.
QUAT_TOL = {np.float32: 1e-6, np.float64: 1e-14}


def is_proper(seq: str) -> bool:
    return seq[0].lower() == seq[2].lower()


def lock_values(seq: str) -> tuple[float, float]:
    """The middle angles at which the first and third axes line up."""
    return (0.0, np.pi) if is_proper(seq) else (-np.pi / 2, np.pi / 2)


def random_angles(rng: np.random.Generator, n: int, seq: str) -> np.ndarray:
    """Angles over each output range, middle angle kept away from its locks."""
    angles = rng.uniform(-np.pi, np.pi, (n, 3))
    lo, hi = lock_values(seq)
    angles[:, 1] = rng.uniform(lo + 0.01, hi - 0.01, n)
    return angles


def random_quats(rng: np.random.Generator, n: int) -> np.ndarray:
    """Quaternions uniform in direction, with norms from 1e-3 to 1e3 (any non-zero norm is a rotation)."""
    q = rng.normal(size=(n, 4))
    return q * 10.0 ** rng.uniform(-3, 3, (n, 1))


def unit(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def assert_same_rotation(p: np.ndarray, q: np.ndarray, atol: float) -> None:
    """p == ±q for unit quaternions, sign chosen per element."""
    p, q = unit(p), unit(q)
    sign = np.where(np.sum(p * q, axis=-1, keepdims=True) < 0, -1.0, 1.0)
    np.testing.assert_allclose(p, sign * q, rtol=0, atol=atol)


def scipy_angles(q: np.ndarray, seq: str) -> np.ndarray:
    with warnings.catch_warnings():  # SciPy warns at (its own idea of) gimbal lock
        warnings.simplefilter("ignore", UserWarning)
        return Rotation.from_quat(np.asarray(q, dtype=np.float64)).as_euler(seq)


def wrapped(a: np.ndarray) -> np.ndarray:
    """Angles mod 2π, in (-π, π]: to compare angles that may sit on either side of ±π."""
    return np.angle(np.exp(1j * np.asarray(a, dtype=np.float64)))


# --------------------------------------------------------------------------- from_euler


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_from_euler_matches_scipy(seq, dtype):
    rng = np.random.default_rng(1)
    angles = rng.uniform(-2 * np.pi, 2 * np.pi, (300, 3)).astype(dtype)  # any angles, not just the ranges
    q = qk.from_euler(angles, seq)
    assert q.dtype == dtype and q.shape == (300, 4)
    expected = Rotation.from_euler(seq, angles.astype(np.float64)).as_quat()
    assert_same_rotation(q, expected, QUAT_TOL[dtype])
    assert np.all(q[:, 3] >= 0)
    np.testing.assert_allclose(np.linalg.norm(q.astype(np.float64), axis=-1), 1.0, atol=QUAT_TOL[dtype])


@pytest.mark.parametrize("seq", ["xyz", "ZXZ"])
def test_from_euler_large_and_special_angles(seq):
    # The kernel's own sin/cos: its range reduction up to |θ/2| = 2^29, the quadrant
    # boundaries (multiples of π/2, where sin or cos changes branch) and libm beyond.
    rng = np.random.default_rng(12)
    quadrants = np.arange(-16, 17)[:, None] * (np.pi / 2) + np.array([0.0, 1e-12, -1e-9])
    special = np.concatenate([quadrants.ravel(), [1e3, -7e6, 1.2e8, 1e9, -1.07e9, 3e12, -1e17, 1e300]])
    angles = np.stack([rng.permutation(special) for _ in range(3)], axis=-1)
    expected = Rotation.from_euler(seq, angles).as_quat()
    assert_same_rotation(qk.from_euler(angles, seq), expected, 1e-14)
    angles32 = np.where(np.abs(angles) < 1e30, angles, 1e30).astype(np.float32)
    expected32 = Rotation.from_euler(seq, angles32.astype(np.float64)).as_quat()
    assert_same_rotation(qk.from_euler(angles32, seq), expected32, 1e-6)


@pytest.mark.parametrize("seq", SEQUENCES)
def test_from_euler_single_axis_is_elemental_rotation(seq):
    # Only the middle angle non-zero: the rotation about the second axis.
    q = qk.from_euler([0.0, 0.5, 0.0], seq)
    expected = np.zeros(4)
    expected["xyz".index(seq[1].lower())] = np.sin(0.25)
    expected[3] = np.cos(0.25)
    np.testing.assert_allclose(q, expected, rtol=0, atol=4e-16)  # vector sin/cos: within 4 ulp


def test_intrinsic_is_extrinsic_reversed():
    angles = np.random.default_rng(2).uniform(-np.pi, np.pi, (50, 3))
    for seq in AXES:
        np.testing.assert_array_equal(
            qk.from_euler(angles, seq.upper()), qk.from_euler(angles[:, ::-1], seq[::-1])
        )


# ----------------------------------------------------------------------------- to_euler


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_to_euler_matches_scipy_angles(seq, dtype):
    # Away from gimbal lock the angles are well defined, so they must be SciPy's,
    # in the same ranges, element by element.
    rng = np.random.default_rng(3)
    q = qk.from_euler(random_angles(rng, 300, seq), seq) * rng.uniform(0.1, 10, (300, 1))
    q = q.astype(dtype)
    angles = qk.to_euler(q, seq)
    assert angles.dtype == dtype and angles.shape == (300, 3)
    # The first and third angles lose accuracy as 1 / sin(distance to the lock), at
    # most 100x here (random_angles keeps 0.01 rad away).
    atol = {np.float32: 2e-6, np.float64: 1e-13}[dtype]
    np.testing.assert_allclose(angles, scipy_angles(q, seq), rtol=0, atol=atol)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_to_euler_of_random_quaternions(seq, dtype):
    # Random quaternions of any norm: the angles are in range and describe q / |q|
    # (rebuilt by SciPy, so the check does not depend on quatkit's from_euler).
    q = random_quats(np.random.default_rng(4), 500).astype(dtype)
    angles = qk.to_euler(q, seq)
    assert angles.dtype == dtype
    lo, hi = (0.0, np.pi) if is_proper(seq) else (-np.pi / 2, np.pi / 2)
    assert np.all(np.abs(angles[:, [0, 2]]) <= np.pi)
    assert np.all((angles[:, 1] >= lo) & (angles[:, 1] <= hi))
    rebuilt = Rotation.from_euler(seq, angles.astype(np.float64)).as_quat()
    assert_same_rotation(rebuilt, q, QUAT_TOL[dtype])


@pytest.mark.parametrize("seq", SEQUENCES)
def test_to_euler_is_sign_and_scale_blind(seq):
    q = random_quats(np.random.default_rng(5), 100)
    angles = qk.to_euler(q, seq)
    np.testing.assert_allclose(qk.to_euler(-q, seq), angles, rtol=0, atol=1e-12)
    np.testing.assert_allclose(qk.to_euler(unit(q), seq), angles, rtol=0, atol=1e-12)
    # Huge and tiny norms, whose squares overflow or underflow, give the same angles.
    np.testing.assert_allclose(qk.to_euler(unit(q) * 1e300, seq), angles, rtol=0, atol=1e-12)
    np.testing.assert_allclose(qk.to_euler(unit(q) * 1e-300, seq), angles, rtol=0, atol=1e-12)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_round_trip_random(seq, dtype):
    q = random_quats(np.random.default_rng(6), 500).astype(dtype)
    assert_same_rotation(qk.from_euler(qk.to_euler(q, seq), seq), q, QUAT_TOL[dtype])


def alone_and_in_batch(f, x):
    """f on the whole batch, and on each element alone (a one-element call fills its
    block with copies of it): the fast paths decide per 16 elements, and an element's
    bits must not depend on its neighbours."""
    return f(x), np.concatenate([f(x[i : i + 1]) for i in range(len(x))])


def half_turn_edges(dtype) -> np.ndarray:
    """Angles at and next to the fast path's bound |angle| <= π (π as rounded in
    dtype), at the quadrant boundaries of the half angle, and tiny."""
    pi = dtype(np.pi)
    inside, outside = np.nextafter(pi, dtype(0)), np.nextafter(pi, dtype(4))
    quarter = dtype(np.pi / 2)
    edges = [pi, inside, outside, quarter, np.nextafter(quarter, dtype(0)), np.nextafter(quarter, dtype(2)),
             dtype(np.pi / 4), dtype(3 * np.pi / 4), dtype(1e-30), dtype(0), pi + dtype(1e-3), dtype(7.0)]
    return np.array(edges + [-e for e in edges], dtype=dtype)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("seq", ["xyz", "ZYX", "zxz", "YXY"])
def test_from_euler_at_and_beyond_a_half_turn_matches_scipy(seq, dtype):
    # The fast path (every |angle| <= π, sin and cos of the half angles as series)
    # and the full kernel beyond it, mixed in batches: SciPy's rotation, to the last
    # few ulps, and the same bits for an element alone.
    rng = np.random.default_rng(21)
    edges = half_turn_edges(dtype)
    angles = np.stack([rng.choice(edges, 640) for _ in range(3)], axis=-1).astype(dtype)
    angles[::7] = rng.uniform(-np.pi, np.pi, (len(angles[::7]), 3))
    batch, alone = alone_and_in_batch(lambda a: qk.from_euler(a, seq), angles)
    np.testing.assert_array_equal(batch.view(np.uint8), alone.view(np.uint8))
    expected = Rotation.from_euler(seq, angles.astype(np.float64)).as_quat()
    tol = {np.float32: 4 * 2.0**-23, np.float64: 4 * 2.0**-52}[dtype]
    assert_same_rotation(batch, expected, tol)
    assert np.all(batch[:, 3] >= 0)


@pytest.mark.parametrize("dtype", DTYPES)
def test_from_euler_at_a_lock_is_the_closed_form(dtype):
    # A middle angle of π (as rounded) puts cos(π/2) ≈ 6e-17 (float32: -4.4e-8, and
    # then q is negated for w >= 0) into q, beside sin(π/2) ≈ 1: both within an ulp of 1.
    half = np.float64(dtype(np.pi)) / 2
    q = qk.from_euler(np.array([[0.0, dtype(np.pi), 0.0]], dtype=dtype), "xyx")[0]
    expected = np.array([0.0, np.sin(half), 0.0, np.cos(half)]) * np.sign(np.cos(half))
    np.testing.assert_allclose(q, expected, rtol=0, atol=np.finfo(dtype).eps)


# ---------------------------------------------------------------------------- gimbal lock


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_gimbal_lock_sets_third_angle_to_zero(seq, dtype):
    # Exactly at the lock (as exactly as the angle can be written) the third angle is
    # 0 and the first carries the rest; SciPy makes the same choice there.
    rng = np.random.default_rng(7)
    for lock in lock_values(seq):
        angles = rng.uniform(-np.pi, np.pi, (200, 3))
        angles[:, 1] = lock
        for q in (qk.from_euler(angles.astype(dtype), seq), Rotation.from_euler(seq, angles).as_quat().astype(dtype)):
            got = qk.to_euler(q, seq)
            assert np.all(got[:, 2] == 0)
            np.testing.assert_allclose(got[:, 1], lock, rtol=0, atol=QUAT_TOL[dtype])
            # SciPy's angles where it sees the lock too: its threshold is 1e-7 rad, and a
            # float32 q built at the lock sits a few ulps (about that much) from it.
            reference = scipy_angles(q, seq)
            seen = reference[:, 2] == 0
            assert dtype == np.float32 or np.all(seen)
            np.testing.assert_allclose(wrapped(got[seen, 0] - reference[seen, 0]), 0, atol=10 * QUAT_TOL[dtype])
            assert_same_rotation(qk.from_euler(got, seq), q, QUAT_TOL[dtype])


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_round_trip_at_and_near_gimbal_lock(seq, dtype):
    # from_euler(to_euler(q)) == ±q to 1e-12 at the lock and within 1e-8 rad of it,
    # where a wide lock threshold would zero the third angle too early. (In float32
    # the offsets below 1e-7 round away; its larger ones probe its own threshold, which
    # may drop up to 4 ulps of q, 4.8e-7.)
    rng = np.random.default_rng(8)
    offsets = np.array([0.0, 1e-8, -1e-8, 3e-9, 1e-10, -1e-12, 1e-14, 1e-16, 3e-7, -1e-6, 1e-5])
    tol = {np.float32: 2e-6, np.float64: 1e-12}[dtype]
    for lock in lock_values(seq):
        angles = rng.uniform(-np.pi, np.pi, (len(offsets), 40, 3))
        angles[..., 1] = lock + offsets[:, None]
        angles = angles.reshape(-1, 3)
        for q in (qk.from_euler(angles, seq), Rotation.from_euler(seq, angles).as_quat()):
            q = q.astype(dtype)
            back = qk.from_euler(qk.to_euler(q, seq), seq)
            assert back.dtype == dtype
            assert_same_rotation(back, q, tol)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_tiny_rotations_and_exact_locks_raise_no_flag(seq, dtype):
    # The lock test once formed tau² times the smaller of |(a, b)|² and |(c, d)|²,
    # which underflowed (raising the flag numpy reports) for a rotation of 1e-13 rad
    # about the middle axis in float32, though nothing in the angles is that tiny.
    # Proper sequences: that tiny rotation, next to the lock at 0. Tait-Bryan ones: at
    # the lock exactly, with a tiny component about the third axis.
    axis = {"x": 0, "y": 1, "z": 2}
    middle, third = axis[seq[1].lower()], axis[seq[2].lower()]
    for tiny in {np.float32: [1e-13, 1e-16, 1e-18], np.float64: [1e-100, 1e-140, 1e-150]}[dtype]:
        q = np.zeros((64, 4))
        q[:, 3] = 1
        if is_proper(seq):
            q[:, middle] = tiny
        else:
            q[:, middle], q[:, third] = -1, tiny
        q = q.astype(dtype)
        with np.errstate(all="raise"):
            got = qk.to_euler(q, seq)
        assert_same_rotation(qk.from_euler(got, seq), q / np.linalg.norm(q, axis=-1, keepdims=True), QUAT_TOL[dtype])


@pytest.mark.parametrize("seq", SEQUENCES)
def test_rotations_of_the_cube(seq):
    # The 24 rotations of the cube: quarter and half turns whose angles are multiples
    # of π/2, many of them at gimbal lock, with exact zeros among the components.
    cube = Rotation.create_group("O").as_quat()
    angles = qk.to_euler(cube, seq)
    np.testing.assert_allclose(wrapped(angles - scipy_angles(cube, seq)), 0, atol=1e-14)
    assert_same_rotation(qk.from_euler(angles, seq), cube, 1e-15)


def test_identity_and_zero_quaternion_give_zero_angles():
    # The zero quaternion has no rotation of its own; like to_axis_angle it reads as the identity.
    for seq in SEQUENCES:
        np.testing.assert_array_equal(qk.to_euler([0.0, 0.0, 0.0, 1.0], seq), [0.0, 0.0, 0.0])
        np.testing.assert_array_equal(qk.to_euler([0.0, 0.0, 0.0, 0.0], seq), [0.0, 0.0, 0.0])


def test_nan_in_nan_out_quietly():
    # A NaN component gives NaN angles without numpy's "invalid value" warning, as for
    # np.sin(np.nan) (this suite turns warnings into errors).
    for seq in ("xyz", "ZXZ"):
        assert np.all(np.isnan(qk.to_euler([np.nan, 0.0, 0.0, 1.0], seq)))
        assert np.all(np.isnan(qk.from_euler([np.nan, 0.0, 0.0], seq)))
        assert np.all(np.isnan(qk.from_euler([0.0, np.nan, 0.0], seq)))
        with np.errstate(invalid="ignore"):  # values only: the shared rescaling decides the flag here
            assert np.all(np.isnan(qk.to_euler([np.nan] * 4, seq)))
            assert np.all(np.isnan(qk.to_euler([np.inf, 0.0, 0.0, 1.0], seq)))


# --------------------------------------------------------------- degrees, shapes, keywords


@pytest.mark.parametrize("seq", ["xyz", "ZYX", "zxz", "YXY"])
def test_degrees(seq):
    rng = np.random.default_rng(9)
    radians = random_angles(rng, 50, seq)
    degrees = np.rad2deg(radians)
    q = qk.from_euler(degrees, seq, degrees=True)
    np.testing.assert_array_equal(q, qk.from_euler(np.deg2rad(degrees), seq))
    assert_same_rotation(q, Rotation.from_euler(seq, degrees, degrees=True).as_quat(), 1e-14)
    np.testing.assert_allclose(qk.to_euler(q, seq, degrees=True), degrees, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(qk.to_euler(q, seq, degrees=True), np.rad2deg(qk.to_euler(q, seq)))


def test_degrees_with_out_converts_in_place():
    q = qk.from_euler([[10.0, 20.0, 30.0], [-40.0, 50.0, 60.0]], "xyz", degrees=True)
    out = np.empty((2, 3))
    result = qk.to_euler(q, "xyz", degrees=True, out=out)
    assert result is out
    np.testing.assert_allclose(out, [[10.0, 20.0, 30.0], [-40.0, 50.0, 60.0]], atol=1e-12)
    out32 = np.empty((2, 3), dtype=np.float32)
    qk.to_euler(q.astype(np.float32), "xyz", degrees=True, out=(out32,))
    np.testing.assert_allclose(out32, out, atol=1e-4)


def test_degrees_integer_angles():
    np.testing.assert_allclose(qk.from_euler([0, 0, 180], "xyz", degrees=True), [0, 0, 1, 0], atol=1e-15)


def test_broadcasting_and_out():
    rng = np.random.default_rng(10)
    angles = rng.uniform(-1, 1, (2, 1, 5, 3))
    q = qk.from_euler(angles, "zyx")
    assert q.shape == (2, 1, 5, 4)
    np.testing.assert_array_equal(q[1, 0, 3], qk.from_euler(angles[1, 0, 3], "zyx"))
    out = np.empty((2, 1, 5, 3))
    assert qk.to_euler(q, "zyx", out=out) is out
    np.testing.assert_allclose(out, angles, atol=1e-14)
    qout = np.empty_like(q)
    assert qk.from_euler(angles, "zyx", out=qout) is qout
    np.testing.assert_array_equal(qout, q)


def test_strided_and_axes():
    rng = np.random.default_rng(11)
    q = random_quats(rng, 40)
    expected = qk.to_euler(q, "XZX")
    # Non-contiguous operands (every other row, reversed components) give the same result.
    wide = np.zeros((80, 8))
    wide[::2, 6::-2] = q  # q's components at columns 6, 4, 2, 0
    np.testing.assert_allclose(qk.to_euler(wide[::2, 6::-2], "XZX"), expected, atol=1e-15)
    # Core axes elsewhere than at the end.
    angles = qk.to_euler(q.T, "XZX", axes=[(0,), (0,)])
    np.testing.assert_allclose(angles, expected.T, atol=1e-15)
    np.testing.assert_allclose(qk.from_euler(angles, "XZX", axes=[(0,), (0,)]).T, qk.from_euler(expected, "XZX"))


def test_dtype_promotion():
    assert qk.from_euler(np.zeros(3, dtype=np.int16), "xyz").dtype == np.float32
    assert qk.from_euler(np.zeros(3, dtype=np.float16), "xyz").dtype == np.float32
    assert qk.from_euler([0, 0, 1], "xyz").dtype == np.float64
    assert qk.to_euler(np.array([0, 0, 0, 1], dtype=np.int64), "xyz").dtype == np.float64
    assert qk.to_euler(np.zeros(4), "xyz", dtype=np.float32).dtype == np.float32


# -------------------------------------------------------------------------------- errors

BAD_SEQUENCES = ["xxy", "xyy", "xyY", "Xyz", "xy", "xyzx", "", "abc", "xyw", "x y", "zzz", 3, None, ["x", "y", "z"]]


@pytest.mark.parametrize("seq", BAD_SEQUENCES)
def test_bad_sequence(seq):
    for function, arg in ((qk.from_euler, np.zeros(3)), (qk.to_euler, [0.0, 0.0, 0.0, 1.0])):
        message = (
            f"{function.__name__}: `seq` must be 3 letters from x, y, z (all lowercase: extrinsic, or all uppercase: "
            f"intrinsic) with no letter twice in a row, got {seq!r}"
        )
        with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
            function(arg, seq)


def test_error_messages_name_the_function_and_argument():
    with pytest.raises(ValueError, match=re.escape("from_euler: `angles` must have shape (..., 3), got (5, 4)")):
        qk.from_euler(np.zeros((5, 4)), "xyz")
    with pytest.raises(ValueError, match=re.escape("to_euler: `q` must have shape (..., 4), got (5, 3)")):
        qk.to_euler(np.zeros((5, 3)), "ZYZ", degrees=True)
    with pytest.raises(TypeError, match="from_euler: `angles` must be a real number array"):
        qk.from_euler(np.zeros(3, dtype=complex), "xyz", degrees=True)
    with pytest.raises(TypeError, match="to_euler: `q` must be a real number array"):
        qk.to_euler(np.zeros(4, dtype=complex), "xyz")


# ---------------------------------------------------------------------------- raw ufuncs


def test_raw_ufuncs():
    names = [f"{d}_{a}_{f}" for d in ("from_euler", "to_euler") for a in AXES for f in ("extrinsic", "intrinsic")]
    for name in names:
        ufunc = getattr(qk.ufuncs, name)
        assert isinstance(ufunc, np.ufunc) and ufunc.__name__ == name and name in qk.ufuncs.__all__
        assert ufunc.signature == ("(3)->(4)" if name.startswith("from") else "(4)->(3)")
        assert ufunc.types == ["f->f", "d->d"]
    np.testing.assert_array_equal(qk.ufuncs.from_euler_zyx_intrinsic([0.1, 0.2, 0.3]),
                                  qk.from_euler([0.1, 0.2, 0.3], "ZYX"))


def test_docstring_examples():
    result = doctest.testmod(quatkit.euler, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0
