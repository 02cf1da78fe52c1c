"""align_vectors's sensitivity matrix and its infinite weight, against SciPy 1.17's
``Rotation.align_vectors`` (an SVD of the attitude profile matrix and SciPy's own
align-constrain solution), on random problems in both dtypes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatkit as qk
from conftest import DTYPES, assert_same_quat_up_to_sign, unit_quats, vectors


def noisy_problem(rng, n, noise=0.05):
    """b, and a = R b plus noise: a well-posed problem with a non-zero residual."""
    b = vectors(rng, n)
    a = Rotation.from_quat(unit_quats(rng, 1)[0]).apply(b) + noise * vectors(rng, n)
    return a, b


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("n", [2, 3, 10])
def test_sensitivity_matches_scipy(n, dtype, rng):
    for _ in range(10):
        a, b = noisy_problem(rng, n)
        w = rng.uniform(0.1, 3.0, n)
        rot, _, expected = Rotation.align_vectors(a, b, w, return_sensitivity=True)
        q, sensitivity = qk.align_vectors(a.astype(dtype), b.astype(dtype), w.astype(dtype), return_sensitivity=True)
        assert q.dtype == sensitivity.dtype == dtype and sensitivity.shape == (3, 3)
        assert_same_quat_up_to_sign(q, rot.as_quat(), dtype, scale=10)
        scale = np.max(np.abs(expected))
        rtol = 1e-9 if dtype == np.float64 else 2e-3  # H⁻¹: the conditioning of a random problem
        np.testing.assert_allclose(sensitivity, expected, rtol=rtol, atol=rtol * scale)


def test_sensitivity_of_scipys_documented_example():
    a = [[0, 1, 0], [0, 1, 1], [0, 1, 1]]
    b = [[1, 0, 0], [1, 1.1, 0], [1, 0.9, 0]]
    _, sensitivity = qk.align_vectors(np.array(a, float), np.array(b), return_sensitivity=True)
    np.testing.assert_allclose(sensitivity, [[0.2, 0, 0], [0, 1.5, 1], [0, 1, 1]], atol=1e-6)


def test_sensitivity_is_batched_and_scales_as_scipy(rng):
    a, b = noisy_problem(rng, (4, 6))
    w = rng.uniform(0.1, 3.0, (4, 6))
    q, sensitivity = qk.align_vectors(a, b, w, return_sensitivity=True)
    assert q.shape == (4, 4) and sensitivity.shape == (4, 3, 3)
    for i in range(4):
        _, _, expected = Rotation.align_vectors(a[i], b[i], w[i], return_sensitivity=True)
        np.testing.assert_allclose(sensitivity[i], expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())
    # Weights: invariant to their scale; vectors: inversely as |a| |b|.
    _, scaled = qk.align_vectors(a, b, 8.0 * w, return_sensitivity=True)
    np.testing.assert_allclose(scaled, sensitivity, rtol=1e-12)
    _, longer = qk.align_vectors(2.0 * a, 4.0 * b, w, return_sensitivity=True)
    np.testing.assert_allclose(longer, sensitivity / 8.0, rtol=1e-12)
    # the first output is align_vectors' own result, bit for bit
    np.testing.assert_array_equal(q, qk.align_vectors(a, b, w))


def test_sensitivity_with_out_and_empty(rng):
    a, b = noisy_problem(rng, (2, 5))
    outs = (np.empty((2, 4)), np.empty((2, 3, 3)))
    got = qk.align_vectors(a, b, return_sensitivity=True, out=outs)
    assert got[0] is outs[0] and got[1] is outs[1]
    q, s = qk.align_vectors(np.zeros((3, 0, 3)), np.zeros((3, 0, 3)), return_sensitivity=True)
    assert q.shape == (3, 4) and s.shape == (3, 3, 3) and np.isnan(q).all() and np.isnan(s).all()


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("n", [2, 3, 8])
def test_one_infinite_weight_matches_scipy(n, dtype, rng):
    for trial in range(20):
        a, b = noisy_problem(rng, n, noise=0.3)
        w = rng.uniform(0.1, 3.0, n)
        w[trial % n] = np.inf
        expected, _ = Rotation.align_vectors(a, b, w)
        q = qk.align_vectors(a.astype(dtype), b.astype(dtype), w.astype(dtype))
        assert_same_quat_up_to_sign(q, expected.as_quat(), dtype, scale=10)
        # the primary pair is aligned exactly (in direction)
        p = trial % n
        turned = qk.rotate(q.astype(np.float64), b[p])
        direction = turned / np.linalg.norm(turned)
        np.testing.assert_allclose(direction, a[p] / np.linalg.norm(a[p]), atol=50 * np.finfo(dtype).eps)


def test_infinite_weight_in_a_batch_and_the_align_constrain_example(rng):
    a = np.array([[0.0, 1, 0], [0, 1, 1]])
    b = np.array([[1.0, 0, 0], [1, 1, 0]])
    expected, _ = Rotation.align_vectors(a, b, [np.inf, 1])
    q = qk.align_vectors(np.stack([a, a[::-1]]), np.stack([b, b[::-1]]), [[np.inf, 1], [1, np.inf]])
    assert_same_quat_up_to_sign(q, np.stack([expected.as_quat()] * 2))
    # The antiparallel primary pair: a half turn, then the best turn about it.
    a2, b2 = np.array([[1.0, 0, 0], [0, 1, 0]]), np.array([[-1.0, 0, 0], [0, 0, 1]])
    expected2, _ = Rotation.align_vectors(a2, b2, [np.inf, 1])
    got2 = qk.align_vectors(a2, b2, [np.inf, 1])
    np.testing.assert_allclose(Rotation.from_quat(got2).apply(b2), expected2.apply(b2), atol=1e-12)


def test_refusals_as_scipy(rng):
    a, b = noisy_problem(rng, 3)
    with pytest.raises(ValueError, match=r"^align_vectors: `weights` must have at most one infinite weight"):
        qk.align_vectors(a, b, [np.inf, 1.0, np.inf])
    with pytest.raises(ValueError, match=r"^align_vectors: `return_sensitivity` must be False with an infinite weight"):
        qk.align_vectors(a, b, [np.inf, 1.0, 1.0], return_sensitivity=True)
    with pytest.raises(ValueError, match=r"^align_vectors: `return_sensitivity` needs at least 2 pairs"):
        qk.align_vectors(a[:1], b[:1], return_sensitivity=True)
    zero = a.copy()
    zero[1] = 0
    with pytest.raises(ValueError, match=r"^align_vectors: `a` must be non-zero in the pair with the infinite weight"):
        qk.align_vectors(zero, b, [1.0, np.inf, 1.0])
    # the raw ufuncs: NaN instead of the refusals
    assert np.isnan(qk.ufuncs.align_vectors(a, b, [np.inf, 1.0, np.inf])).all()
    assert np.isnan(qk.ufuncs.align_vectors(zero, b, [1.0, np.inf, 1.0])).all()
    assert np.isnan(qk.ufuncs.align_vectors_sensitivity(a, b, [np.inf, 1.0, 1.0])[1]).all()
