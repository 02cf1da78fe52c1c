"""Every element lands where it belongs: the fast loop transposes each chunk of rows
into columns and back (whole-vector shuffles of 4 or 8 rows on AVX2,
cpp/loops/transpose.hpp), so batches are sized across the step, chunk (64) and block
(256) edges, and each element carries its own index in its values."""

import numpy as np
import pytest

import quatkit.ufuncs as U

from reference import to_matrix as reference_to_matrix

SIZES = [1, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 33, 63, 64, 65, 127, 129, 255, 256, 257, 511, 1000]
DTYPES = [np.float32, np.float64]


def indexed(n, width, dtype):
    """Row k holds k * width + 1, ..., k * width + width: every scalar distinct and exact."""
    return (np.arange(n * width, dtype=np.float64).reshape(n, width) + 1).astype(dtype)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("n", SIZES)
def test_quaternion_rows_round_trip_exactly(n, dtype):
    q = indexed(n, 4, dtype)
    expected = q * np.array([-1, -1, -1, 1], dtype=dtype)
    np.testing.assert_array_equal(U.conjugate(q), expected)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("n", SIZES)
def test_vector_rows_round_trip_exactly(n, dtype):
    # The identity rotation and a zero translation leave every point exactly as it was.
    v = indexed(n, 3, dtype)
    identity = np.array([0, 0, 0, 1], dtype=dtype)
    np.testing.assert_array_equal(U.rotate(identity, v), v)
    np.testing.assert_array_equal(U.rotate(np.tile(identity, (n, 1)), v), v)
    np.testing.assert_array_equal(U.transform(identity, np.zeros(3, dtype), v), v)


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("n", SIZES)
def test_matrix_rows_land_in_place(n, dtype):
    rng = np.random.default_rng(n)
    q = rng.standard_normal((n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    q = q.astype(dtype)
    tol = 1e-5 if dtype == np.float32 else 1e-13
    m = U.to_matrix(q)
    np.testing.assert_allclose(m, reference_to_matrix(q), rtol=0, atol=tol)
    # Back from the (3, 3) rows: q or -q, compared through the matrix it makes.
    np.testing.assert_allclose(reference_to_matrix(U.from_matrix(m)), reference_to_matrix(q), rtol=0, atol=10 * tol)
