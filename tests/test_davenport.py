"""Davenport angles about arbitrary axes: from_davenport and to_davenport against SciPy's
Rotation.from_davenport / as_davenport, against from_euler / to_euler for the coordinate
axes, and round trips, ranges, gimbal lock, errors, broadcasting and dask."""

from __future__ import annotations

import warnings
from itertools import product

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import quatkit as qk
from quatkit import _core
from conftest import (
    assert_close,
    assert_same_quat_up_to_sign,
    davenport_axes,
    eps,
    quats,
    to_matrix_np,
    unit_quats,
)

ORDERS = ("extrinsic", "intrinsic")
BASIS = {"x": [1.0, 0, 0], "y": [0, 1.0, 0], "z": [0, 0, 1.0]}
SEQUENCES = ["".join(s) for s in product("xyz", repeat=3) if s[0] != s[1] and s[1] != s[2]]


def axis_sets(rng):
    """Valid sets: orthonormal ones (rows of rotation matrices), a first and last axis
    at a random angle (conftest.davenport_axes), those turned by a random rotation, and
    the last equal or opposite to the first."""
    sets = [to_matrix_np(unit_quats(rng, 1))[0] for _ in range(3)]
    for _ in range(4):
        a = davenport_axes(rng)
        sets += [a, a @ to_matrix_np(unit_quats(rng, 1))[0].T]
    a = davenport_axes(rng)
    sets += [np.stack([a[0], a[1], 3 * a[0]]), np.stack([a[0], a[1], -a[0]])]
    return sets


def middle_range(axes, order):
    """SciPy's range of the middle angle: [φ, φ + π] for φ <= 0 and [φ − π, φ] for
    φ > 0, φ the angle about the middle axis from the first axis to the last (from the
    last to the first for an intrinsic order); parallel first and last axes (to within
    rounding) have φ = 0 or π."""
    n = axes / np.linalg.norm(axes, axis=-1, keepdims=True)
    first, last = (n[0], n[2]) if order == "extrinsic" else (n[2], n[0])
    sine = np.cross(first, last) @ n[1]
    phi = np.arctan2(0.0 if abs(sine) < 1e-12 else sine, first @ last)
    return (phi, phi + np.pi) if phi <= 0 else (phi - np.pi, phi)


def parallel(axes):
    n = axes / np.linalg.norm(axes, axis=-1, keepdims=True)
    return np.linalg.norm(np.cross(n[0], n[2])) < 1e-12


# ----------------------------------------------------------------- SciPy


@pytest.mark.parametrize("order", ORDERS)
def test_from_davenport_matches_scipy(rng, dtype, order):
    angles = rng.uniform(-4, 4, size=(50, 3))
    for axes in axis_sets(rng):
        got = qk.from_davenport(angles.astype(dtype), axes.astype(dtype), order)
        assert got.dtype == dtype and (got[:, 3] >= 0).all()
        expected = Rotation.from_davenport(axes, order, angles).as_quat()
        assert_same_quat_up_to_sign(got, expected, dtype, scale=8)


@pytest.mark.parametrize("order", ORDERS)
def test_to_davenport_matches_scipy(rng, dtype, order):
    q = quats(rng, 100)
    for axes in axis_sets(rng):
        if parallel(axes):
            continue  # SciPy's range for them hangs on the sign of a rounding error: test_parallel_axes
        got = qk.to_davenport(q.astype(dtype), axes.astype(dtype), order)
        assert got.dtype == dtype
        expected = Rotation.from_quat(q).as_davenport(axes, order)
        assert_close(got, expected, dtype, scale=100 if dtype == np.float32 else 16)


@pytest.mark.parametrize("order", ORDERS)
def test_to_davenport_ranges_are_scipys(rng, order):
    q = unit_quats(rng, 2000)
    for axes in axis_sets(rng):
        a = qk.to_davenport(q, axes, order)
        low, high = middle_range(axes, order)
        assert (a[:, 1] >= low - 1e-12).all() and (a[:, 1] <= high + 1e-12).all()
        assert (np.abs(a[:, [0, 2]]) <= np.pi).all()


@pytest.mark.parametrize("order", ORDERS)
def test_parallel_first_and_last_axes_are_proper_euler_angles(rng, order):
    # n3 = ±n1 up to rounding: the middle angle in [0, π] whichever the sign of the
    # rounding in n1 × n3, as for proper Euler angles
    q = unit_quats(rng, 500)
    n1, n2 = davenport_axes(rng)[:2]
    for last in (n1, 3 * n1, -n1, -0.3 * n1):
        axes = np.stack([n1, n2, last])
        a = qk.to_davenport(q, axes, order)
        assert (a[:, 1] >= 0).all() and (a[:, 1] <= np.pi).all()
        assert_same_quat_up_to_sign(qk.from_davenport(a, axes, order), q, scale=16)
    # (SciPy's side for a non-coordinate n1 follows the sign of the rounding of n1 · (n1 × n2))


@pytest.mark.parametrize("order", ORDERS)
def test_to_davenport_of_angles_in_range_gives_them_back(rng, order):
    # SciPy's test_as_davenport construction: the last axis the first turned about the
    # middle by λ, the middle angle drawn from [-λ, π - λ]
    for lam in rng.uniform(0, np.pi, 10):
        e1, e2 = np.array([1.0, 0, 0]), np.array([0.0, 1, 0])
        e3 = Rotation.from_rotvec(lam * e2).apply(e1)
        axes = np.stack([e1, e2, e3]) if order == "intrinsic" else np.stack([e3, e2, e1])
        angles = np.stack(
            [rng.uniform(-np.pi, np.pi, 100), rng.uniform(0, np.pi, 100) - lam, rng.uniform(-np.pi, np.pi, 100)], axis=-1
        )
        got = qk.to_davenport(qk.from_davenport(angles, axes, order), axes, order)
        np.testing.assert_allclose(got, angles, rtol=0, atol=1e-12)


# ------------------------------------------------------- the coordinate axes


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("seq", SEQUENCES)
def test_coordinate_axes_are_euler_angles(rng, dtype, seq, order):
    axes = np.array([BASIS[c] for c in seq], dtype)
    euler = seq if order == "extrinsic" else seq.upper()
    angles = rng.uniform(-np.pi, np.pi, size=(200, 3)).astype(dtype)
    e = float(eps(dtype))
    np.testing.assert_allclose(qk.from_davenport(angles, axes, order), qk.from_euler(angles, euler), rtol=0, atol=2 * e)
    q = quats(rng, 200).astype(dtype)
    got, expected = qk.to_davenport(q, axes, order), qk.to_euler(q, euler)
    np.testing.assert_allclose(got, expected, rtol=0, atol=8 * np.pi * e)


@pytest.mark.parametrize("order", ORDERS)
@pytest.mark.parametrize("seq", ["xyz", "zyx", "xzy"])
def test_tait_bryan_middle_angle_keeps_relative_accuracy(seq, order):
    # tiny middle angles: to_euler's sine formula, not a difference from π/2
    axes = np.array([BASIS[c] for c in seq])
    euler = seq if order == "extrinsic" else seq.upper()
    middle = np.geomspace(1e-300, 1e-3, 50)
    q = np.zeros((50, 4))
    q[:, "xyz".index(seq[1])], q[:, 3] = np.sin(middle / 2), np.cos(middle / 2)  # the middle rotation alone
    got = qk.to_davenport(q, axes, order)
    np.testing.assert_allclose(got[:, 1], qk.to_euler(q, euler)[:, 1], rtol=8 * eps(np.float64), atol=0)
    np.testing.assert_allclose(got[:, 1], middle, rtol=4 * eps(np.float64))


# ---------------------------------------------------------------- gimbal lock


def at_lock(rng, axes, order, n, delta):
    """Rotations whose middle angle is within ``delta`` of an end of its range."""
    low, high = middle_range(axes, order)
    ends = np.where(rng.random(n) < 0.5, low, high)
    middle = ends + np.where(ends == low, 1, -1) * rng.uniform(0, delta, n)
    middle[: n // 4] = ends[: n // 4]
    angles = np.stack([rng.uniform(-3, 3, n), middle, rng.uniform(-3, 3, n)], axis=-1)
    return qk.from_davenport(angles, axes, order)


@pytest.mark.parametrize("order", ORDERS)
def test_near_lock_round_trip_to_rounding(rng, order):
    for axes in axis_sets(rng):
        q = at_lock(rng, axes, order, 200, 1e-8)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # no warning at the lock, as to_euler
            angles = qk.to_davenport(q, axes, order)
        assert_same_quat_up_to_sign(qk.from_davenport(angles, axes, order), q, scale=16)
        # the same rotation as SciPy's angles make (SciPy sets its third angle to 0 within 1e-7)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            theirs = Rotation.from_quat(q).as_davenport(axes, order)
        assert_same_quat_up_to_sign(
            qk.from_davenport(angles, axes, order), Rotation.from_davenport(axes, order, theirs).as_quat(), scale=1e4
        )


@pytest.mark.parametrize("order", ORDERS)
def test_at_lock_the_third_angle_is_zero(rng, order):
    for axes in axis_sets(rng):
        low, high = middle_range(axes, order)
        angles = np.array([[0.4, low, 1.1], [-2.0, high, 0.5]])
        q = qk.from_davenport(angles, axes, order)
        got = qk.to_davenport(q, axes, order)
        assert (got[:, 2] == 0).all(), got
        assert_same_quat_up_to_sign(qk.from_davenport(got, axes, order), q, scale=16)


@given(
    angles=st.lists(st.floats(-10, 10, allow_nan=False), min_size=3, max_size=3),
    seed=st.integers(0, 2**32 - 1),
    order=st.sampled_from(ORDERS),
)
def test_from_davenport_undoes_to_davenport(angles, seed, order):
    axes = davenport_axes(np.random.default_rng(seed))
    q = qk.from_davenport(angles, axes, order)
    back = qk.from_davenport(qk.to_davenport(q, axes, order), axes, order)
    assert_same_quat_up_to_sign(back, q, scale=16)


def test_float32_round_trip(rng):
    for axes in axis_sets(rng):
        q = unit_quats(rng, 500).astype(np.float32)
        a = axes.astype(np.float32)
        back = qk.from_davenport(qk.to_davenport(q, a), a)
        assert back.dtype == np.float32
        np.testing.assert_allclose(np.abs(np.sum(back * q, axis=-1)), 1.0, atol=32 * eps(np.float32))


# ---------------------------------------------------------------- arguments


def test_degrees_convert_as_from_euler(rng):
    axes = davenport_axes(rng)
    angles = rng.uniform(-180, 180, size=(20, 3))
    np.testing.assert_array_equal(
        qk.from_davenport(angles, axes, degrees=True), qk.from_davenport(np.deg2rad(angles), axes)
    )
    q = quats(rng, 20)
    np.testing.assert_array_equal(qk.to_davenport(q, axes, "i", degrees=True), np.rad2deg(qk.to_davenport(q, axes, "i")))


def test_orders_spelled_as_scipy(rng):
    axes, angles = davenport_axes(rng), rng.uniform(-3, 3, (5, 3))
    for short, long in (("e", "extrinsic"), ("i", "intrinsic")):
        np.testing.assert_array_equal(qk.from_davenport(angles, axes, short), qk.from_davenport(angles, axes, long))
    q = qk.from_davenport(angles, axes)
    np.testing.assert_array_equal(qk.to_davenport(q, axes, "e"), qk.to_davenport(q, axes))
    for bad in ("xyz", "E", "", None, 1):
        for function, first in (("from_davenport", angles), ("to_davenport", q)):
            with pytest.raises(ValueError, match=rf"^{function}: `order` must be 'extrinsic' \(or 'e'\)"):
                getattr(qk, function)(first, axes, bad)


@pytest.mark.parametrize("function", ["from_davenport", "to_davenport"])
def test_bad_axes_say_which_condition_failed(function):
    first = np.zeros(3) if function == "from_davenport" else np.array([0.0, 0, 0, 1])
    call = getattr(qk, function)
    ex, ey, ez = np.eye(3)
    with pytest.raises(ValueError, match=rf"^{function}: `axes` must have shape \(\.\.\., 3, 3\), got \(2, 3\)"):
        call(first, [ex, ey])
    with pytest.raises(ValueError, match=rf"^{function}: `axes` must be non-zero, got a zero middle axis"):
        call(first, [ex, [0, 0, 0], ez])
    with pytest.raises(ValueError, match=rf"^{function}: `axes` must be non-zero, got a zero last axis .* index \(1,\)"):
        call(first, [[ez, ey, ex], [ex, ey, [0, 0, 0]]])
    with pytest.raises(ValueError, match=rf"^{function}: `axes` must have its first and middle axes perpendicular .*0\.707"):
        call(first, [ez, [0, 1, 1], ex])
    with pytest.raises(ValueError, match=rf"^{function}: `axes` must have its middle and last axes perpendicular .*0\.6"):
        call(first, [ex, ey, [0, 3, 4]])
    # SciPy's tolerance: |cos| <= 1e-7 of the normalized axes
    call(first, [ex, [5e-8, 1, 0], ez])
    with pytest.raises(ValueError, match="first and middle axes perpendicular .*2e-07"):
        call(first, [ex, [2e-7, 1, 0], ez])
    # not a rotation's rows, but valid: scaled, and the last not perpendicular to the first
    call(first, [2 * ex, 0.5 * ey, ex + ez])


def test_batched_axes_broadcast(rng):
    axes = np.stack([davenport_axes(rng) for _ in range(4)])[:, None]  # (4, 1, 3, 3)
    angles = rng.uniform(-3, 3, size=(5, 3))
    got = qk.from_davenport(angles, axes, "i")
    assert got.shape == (4, 5, 4)
    for i in range(4):
        np.testing.assert_array_equal(got[i], qk.from_davenport(angles, axes[i, 0], "i"))
    back = qk.to_davenport(got, axes, "i")
    assert back.shape == (4, 5, 3)
    for i in range(4):
        np.testing.assert_array_equal(back[i], qk.to_davenport(got[i], axes[i, 0], "i"))


def test_dask_stays_lazy_and_checks_each_chunk(rng):
    da = pytest.importorskip("dask.array")
    axes = np.stack([davenport_axes(rng) for _ in range(6)])
    q = quats(rng, 6)
    lazy = qk.to_davenport(da.from_array(q, chunks=2), da.from_array(axes, chunks=(2, 3, 3)))
    assert isinstance(lazy, da.Array)
    np.testing.assert_array_equal(lazy.compute(), qk.to_davenport(q, axes))
    bad = axes.copy()
    bad[4, 1] = bad[4, 0]
    lazy = qk.from_davenport(da.zeros((6, 3), chunks=2), da.from_array(bad, chunks=(2, 3, 3)))
    with pytest.raises(ValueError, match=r"^from_davenport: `axes` must have its first and middle .* index \(4,\)"):
        lazy.compute()


def first_fault(axes, bound=1e-7):
    """The first failed condition of axis sets ``axes`` (..., 3, 3) in NumPy, as the
    façade names it: ("zero", set, axis) for the first set with a zero axis, else
    ("first and middle", set, |cos|), else ("middle and last", set, |cos|), of the axes
    each scaled by its largest magnitude, then normalized; None when all pass."""
    with np.errstate(all="ignore"):
        a = np.asarray(axes, dtype=np.float64)
        sets = a.reshape(-1, 3, 3)
        scale = np.max(np.abs(sets), axis=-1, keepdims=True)
        zero = scale[..., 0] == 0
        if zero.any():
            k, axis = divmod(int(np.argmax(zero)), 3)
            return "zero", k, axis
        n = sets / scale
        n = n / np.sqrt(np.sum(n * n, axis=-1, keepdims=True))
        for i, j, names in ((0, 1, "first and middle"), (1, 2, "middle and last")):
            cosine = np.abs(np.sum(n[:, i] * n[:, j], axis=-1))
            bad = cosine > bound
            if bad.any():
                k = int(np.argmax(bad))
                return names, k, float(cosine[k])
    return None


def test_the_axes_check_agrees_with_numpy(rng):
    # Valid sets, and sets spoilt one way each: a zero axis, a middle axis tilted by about
    # the bound either side of it, NaN and infinite components, extreme scales.
    for trial in range(300):
        count = int(rng.integers(1, 6))
        axes = np.stack([davenport_axes(rng) for _ in range(count)])
        k, row = int(rng.integers(count)), int(rng.integers(3))
        spoil = trial % 6
        if spoil == 0:
            axes[k, row] = 0
        elif spoil == 1:
            other = 0 if row != 0 else 2
            axes[k, 1] += axes[k, other] * rng.uniform(0.5e-7, 2e-7) * np.linalg.norm(axes[k, 1]) / np.linalg.norm(axes[k, other])
        elif spoil == 2:
            axes[k, row, int(rng.integers(3))] = rng.choice([np.nan, np.inf, -np.inf])
        elif spoil == 3:
            axes[k] *= 2.0 ** rng.integers(-1070, 1020, size=(3, 1))
        elif spoil == 4:
            axes[k, 1] = axes[k, 0] * rng.uniform(-2, 2) + axes[k, 1] * rng.uniform(0, 1e-3)
        expected = first_fault(axes)
        got = _core.davenport_axes_fault(axes, 1e-7)
        assert got == expected, (trial, axes)
        with np.errstate(over="ignore"):
            single = axes.astype(np.float32)
        assert _core.davenport_axes_fault(single, 1e-7) == first_fault(single)
    assert _core.davenport_axes_fault(np.zeros((0, 3, 3)), 1e-7) is None
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 3, 3\)"):
        _core.davenport_axes_fault(np.zeros((3, 4)), 1e-7)
