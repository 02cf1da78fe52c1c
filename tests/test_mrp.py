"""Modified Rodrigues parameters: from_mrp and to_mrp against SciPy's Rotation.from_mrp /
as_mrp and the closed forms p = u tan(θ/4), q = [2p, 1 − |p|²] / (1 + |p|²)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.spatial.transform import Rotation

import quatkit as qk
from conftest import assert_close, eps, near_half_turns, quats, unit_quats, unit_vectors


def mrps(rng, n, high=3.0):
    """Parameter sets of lengths spread over [0, high]: both sides of |p| = 1."""
    return unit_vectors(rng, n) * rng.uniform(0.0, high, size=(n, 1))


def test_from_mrp_matches_scipy_sign_included(rng, dtype):
    p = mrps(rng, 200)
    got = qk.from_mrp(p.astype(dtype))
    assert got.dtype == dtype
    # SciPy's quaternion as it is: w < 0 for |p| > 1
    assert_close(got, Rotation.from_mrp(p).as_quat(), dtype, scale=4)
    assert ((got[:, 3] < 0) == (np.linalg.norm(p, axis=-1) > 1)).all()


def test_from_mrp_is_the_rotation_by_four_arctangents():
    rng = np.random.default_rng(3)
    axis = unit_vectors(rng, 50)
    angle = rng.uniform(-2 * np.pi + 0.1, 2 * np.pi - 0.1, 50)
    got = qk.from_mrp(axis * np.tan(angle / 4)[:, None])
    expected = np.concatenate([axis * np.sin(angle / 2)[:, None], np.cos(angle / 2)[:, None]], axis=-1)
    assert_close(got, expected, scale=8)


def test_a_parameter_set_and_its_shadow_give_opposite_quaternions(rng):
    p = mrps(rng, 100)
    shadow = -p / np.sum(p * p, axis=-1, keepdims=True)
    np.testing.assert_allclose(qk.from_mrp(shadow), -qk.from_mrp(p), rtol=0, atol=8 * eps(np.float64))


def test_from_mrp_edges_are_exact():
    q = qk.from_mrp([[0.0, 0, 0], [0, 0, 1.0], [1.0, 0, 0], [0, -1.0, 0]])
    np.testing.assert_array_equal(q, [[0, 0, 0, 1], [0, 0, 1, 0], [1, 0, 0, 0], [0, -1, 0, 0]])


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_from_mrp_of_huge_and_tiny_parameters_is_finite_and_quiet(dtype):
    fi = np.finfo(dtype)
    for scale in (float(fi.max) / 4, 1e30 if dtype == np.float32 else 1e300, 1e20, 2.0**40):
        p = np.array([scale, -scale, 0.5 * scale], dtype)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            q = qk.from_mrp(p)
        # 2 p / |p|² and -1: the rotation by nearly a full turn
        unit = p.astype(np.float64) / scale
        expected = 2 * unit / np.sum(unit**2) / scale
        np.testing.assert_allclose(q[:3], expected, rtol=8 * eps(dtype), atol=0)
        assert q[3] == -1
    # (1e-20 and 4e-159: |p|² is subnormal, and its reciprocal would overflow)
    for tiny in (float(fi.smallest_subnormal) * 5, float(fi.tiny), 1e-30 if dtype == np.float32 else 1e-300,
                 1e-20 if dtype == np.float32 else 4e-159):
        p = np.array([tiny, 0.0, -tiny], dtype)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            q = qk.from_mrp(p)
        np.testing.assert_array_equal(q, np.array([2 * tiny, 0, -2 * tiny, 1], dtype))


def test_to_mrp_matches_scipy(rng, dtype):
    q = quats(rng, 200)  # non-unit, both signs of w
    got = qk.to_mrp(q.astype(dtype))
    assert got.dtype == dtype
    assert_close(got, Rotation.from_quat(q).as_mrp(), dtype, scale=4)
    assert (np.linalg.norm(got, axis=-1) <= 1 + 4 * eps(dtype)).all()


def test_to_mrp_is_u_tan_quarter_angle(rng):
    q = unit_quats(rng, 100)
    axis, angle = Rotation.from_quat(q).as_rotvec(), Rotation.from_quat(q).magnitude()
    expected = axis / angle[:, None] * np.tan(angle / 4)[:, None]
    assert_close(qk.to_mrp(q), expected, scale=4)


def test_to_mrp_is_exact_at_the_identity_and_finite_at_half_turns(rng):
    np.testing.assert_array_equal(qk.to_mrp([[0.0, 0, 0, 1], [0, 0, 0, -3.0], [0, 0, 0, 0]]), np.zeros((3, 3)))
    q = near_half_turns(rng, 100, eps=1e-9)
    p = qk.to_mrp(q)
    assert np.isfinite(p).all()
    np.testing.assert_allclose(np.linalg.norm(p, axis=-1), 1.0, atol=1e-9)
    assert_close(p, Rotation.from_quat(q).as_mrp(), scale=4)
    # an exact half turn: the unit axis, on SciPy's sign (w = -0 counts as positive)
    np.testing.assert_array_equal(qk.to_mrp([0.0, 0.0, 2.0, -0.0]), [0.0, 0.0, 1.0])
    np.testing.assert_array_equal(qk.to_mrp([0.0, 0.0, 2.0, 0.0]), Rotation.from_quat([0.0, 0.0, 2.0, -0.0]).as_mrp())


def test_to_mrp_is_sign_blind_but_at_half_turns(rng):
    q = quats(rng, 100)
    np.testing.assert_array_equal(qk.to_mrp(q), qk.to_mrp(-q))


@given(p=hnp.arrays(np.float64, (3,), elements=st.floats(-50, 50, allow_nan=False)))
def test_to_mrp_undoes_from_mrp_up_to_the_shadow(p):
    t2 = float(p @ p)
    expected = p if t2 <= 1 else -p / t2
    got = qk.to_mrp(qk.from_mrp(p))
    np.testing.assert_allclose(got, expected, rtol=0, atol=8 * eps(np.float64) * max(1.0, np.sqrt(t2)))


@given(q=hnp.arrays(np.float64, (4,), elements=st.floats(-2, 2, allow_nan=False)).filter(lambda q: q @ q > 1e-4))
def test_from_mrp_undoes_to_mrp_on_the_nonnegative_w_sign(q):
    unit = q / np.linalg.norm(q)
    expected = unit if unit[3] >= 0 else -unit
    np.testing.assert_allclose(qk.from_mrp(qk.to_mrp(q)), expected, rtol=0, atol=8 * eps(np.float64))


def test_mrp_float32_round_trip(rng):
    q = unit_quats(rng, 1000).astype(np.float32)
    back = qk.from_mrp(qk.to_mrp(q))
    assert back.dtype == np.float32
    np.testing.assert_allclose(np.abs(np.sum(back * q, axis=-1)), 1.0, atol=8 * eps(np.float32))


def test_mrp_shapes_are_checked():
    with pytest.raises(ValueError, match=r"^from_mrp: `p` must have shape \(\.\.\., 3\), got \(2,\)"):
        qk.from_mrp([1.0, 2.0])
    with pytest.raises(ValueError, match=r"^to_mrp: `q` must have shape \(\.\.\., 4\), got \(3,\)"):
        qk.to_mrp([1.0, 2.0, 3.0])


def test_mrp_on_dask_arrays_stays_lazy():
    da = pytest.importorskip("dask.array")
    rng = np.random.default_rng(1)
    q = quats(rng, 100)
    lazy = qk.to_mrp(da.from_array(q, chunks=(25, 4)))
    assert isinstance(lazy, da.Array)
    np.testing.assert_array_equal(lazy.compute(), qk.to_mrp(q))
    back = qk.from_mrp(lazy)
    assert isinstance(back, da.Array)
    np.testing.assert_array_equal(back.compute(), qk.from_mrp(qk.to_mrp(q)))
