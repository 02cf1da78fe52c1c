"""The NaN and empty-input contract of every public function: empty batches give empty
results of the right shapes and dtype, NaN in gives NaN out in its own row only, and
quiet NaN input raises no floating-point warning."""

from __future__ import annotations

import numpy as np
import pytest

import quatkit as qk
from conftest import (
    REGISTRY,
    as_tuple,
    assert_same_results,
    batched,
    call,
    concrete,
    keep_checked,
    quats,
    sample_args,
    valid_args,
    varying,
)


@pytest.mark.parametrize("key", list(REGISTRY))
@pytest.mark.parametrize("lead", [(0,), (2, 0), (0, 3)])
def test_empty_batches(key, lead, rng, dtype):
    row = REGISTRY[key]
    args = valid_args(rng, row, lead, dtype)
    got = as_tuple(row(*args))
    assert len(got) == len(row.outputs)
    for g, c in zip(got, row.outputs):
        assert g.shape == lead + concrete(c) and g.dtype == dtype


def test_empty_broadcasts_against_one(rng):
    assert qk.multiply(np.empty((0, 4)), quats(rng, 1)).shape == (0, 4)
    assert qk.rotate(quats(rng, (1,)), np.empty((0, 3))).shape == (0, 3)


def _with_nan_row(row, rng, dtype, index):
    args = valid_args(rng, row, (3,), dtype)
    clean = as_tuple(row(*args))
    valid = args[index].copy()
    args[index][1] = np.nan
    keep_checked(row, index, args[index], valid)
    return args, clean


@pytest.mark.parametrize("key", list(REGISTRY))
def test_nan_in_nan_out(key, rng, dtype):
    # An all-NaN argument poisons every output component of its row (but an output's
    # constant parts, conftest.CONSTANT; an argument's checked parts stay valid,
    # conftest.CHECKED); the other rows of the batch are unaffected. (Values only: the
    # warning is the next test's business.)
    row = REGISTRY[key]
    for index in batched(row):
        args, clean = _with_nan_row(row, rng, dtype, index)
        with np.errstate(all="ignore"):
            got = as_tuple(row(*args))
        for k, (g, c) in enumerate(zip(got, clean)):
            assert np.isnan(varying(row, k, g[1])).all(), (key, index, g[1])
            assert_same_results(g[[0, 2]], c[[0, 2]], dtype)


@pytest.mark.parametrize("key", list(REGISTRY))
def test_nan_input_raises_no_warning(key, rng, dtype):
    # NaN in -> NaN out quietly, as for np.sin(np.nan): numpy's default errstate turns a
    # floating-point "invalid" flag into a RuntimeWarning (an error under this suite's
    # filterwarnings), so the kernels must not raise it for quiet NaN input.
    row = REGISTRY[key]
    for index in batched(row):
        args, _ = _with_nan_row(row, rng, dtype, index)
        row(*args)


@pytest.mark.parametrize("name", ["multiply", "rotate", "to_matrix", "normalize", "to_rotvec", "from_matrix"])
def test_single_nan_component_propagates(name, rng):
    args = sample_args(rng, name, 4)
    args[0].reshape(4, -1)[:, 0] = np.nan  # first component of the first argument only
    with np.errstate(all="ignore"):
        got = as_tuple(call(name, *args))
    for g in got:
        assert np.isnan(g.reshape(4, -1)).any(axis=-1).all()

