"""The NaN and empty-input contract of every public function: empty batches give empty
results of the right shapes and dtype (into empty ``out=`` arrays too), empty
sequences give empty paths and NaN for what reduces over them, NaN in gives NaN out in
its own row only and quietly, and NaN, infinities, zeros, subnormals and huge numbers
neither crash nor hang a call, nor change the bits of the rows beside them. What each
sweep expects is read from the REGISTRY row."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from conftest import (
    DEFINED_WHEN_EMPTY,
    DTYPES,
    NON_NEGATIVE,
    ONE_INFINITE,
    REGISTRY,
    SCALAR_ALONG_N,
    UNBATCHED,
    as_tuple,
    assert_same_results,
    batched,
    concrete,
    defaults_to_none,
    emptied,
    is_index,
    keep_checked,
    one_or_tuple,
    out_shapes,
    spoilable,
    spoiled,
    valid_args,
    varying,
    with_arg,
)

pytestmark = pytest.mark.usefixtures("watchdog")


@pytest.mark.parametrize("key", list(REGISTRY))
@pytest.mark.parametrize("lead", [(0,), (2, 0), (0, 3), (3, 0)])
def test_empty_batches(key, lead, rng, dtype):
    row = REGISTRY[key]
    args = valid_args(rng, row, lead, dtype)
    got = as_tuple(row(*args))
    assert [g.shape for g in got] == out_shapes(row, lead)
    assert all(g.dtype == dtype for g in got)
    # into empty out= arrays, which come back as given
    outs = tuple(np.empty(s, dtype) for s in out_shapes(row, lead))
    assert all(r is o for r, o in zip(as_tuple(row(*args, out=one_or_tuple(outs))), outs))


@pytest.mark.parametrize("key", list(REGISTRY))
def test_an_empty_batch_broadcasts_against_single_elements_only(key, rng, dtype):
    row = REGISTRY[key]
    indices = batched(row)
    for i in indices:  # one argument an empty batch, the others single elements
        args = with_arg(valid_args(rng, row, (), dtype), i, valid_args(rng, row, (0,), dtype)[i])
        assert [g.shape for g in as_tuple(row(*args))] == out_shapes(row, (0,))
        for j in indices:  # ... but not against a batch of two
            if j != i:
                args_j = with_arg(args, j, valid_args(rng, row, (2,), dtype)[j])
                with pytest.raises(ValueError, match=f"^{row.name}: cannot broadcast"):
                    row(*args_j)


#: Rows with a sequence length (a string dimension) in an argument's core.
SEQUENCE_ROWS = [
    key for key, row in REGISTRY.items() if any(isinstance(d, str) for core in row.arguments.values() for d in core)
]


@pytest.mark.parametrize("key", SEQUENCE_ROWS)
@pytest.mark.parametrize("lead", [(), (3,), (0,)])
def test_empty_sequences_give_empty_paths_and_nan_reductions(key, lead, rng, dtype):
    # n = 0 in every argument along it: an output along n (a path) is empty; one that
    # reduces over n (a mean, an alignment, a track's value) has nothing to reduce, NaN.
    # The same with a scalar for every item, or an optional argument left to its default.
    row = REGISTRY[key]
    args = emptied(row, valid_args(rng, row, lead, dtype))
    names = list(row.arguments)
    calls = [args]
    calls += [with_arg(args, i, dtype(0.1)) for i, a in enumerate(names) if a in SCALAR_ALONG_N]
    calls += [with_arg(args, i, None) for i, a in enumerate(names) if defaults_to_none(row, a)]
    for call_args in calls:
        got = as_tuple(row(*call_args))
        assert [g.shape for g in got] == [lead + concrete(c, 0) for c in row.outputs]
        for g, c in zip(got, row.outputs):
            assert g.dtype == dtype
            if not any(isinstance(d, str) for d in c) and row.name not in DEFINED_WHEN_EMPTY:
                assert np.isnan(g).all(), (key, g)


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
    for index in spoilable(row):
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
    # filterwarnings), so the kernels' comparisons and rescaling must not raise it for
    # quiet NaN input, in a whole element or in a single component of each.
    row = REGISTRY[key]
    for index in spoilable(row):
        args, _ = _with_nan_row(row, rng, dtype, index)
        row(*args)
        row(*spoiled(row, valid_args(rng, row, (3,), dtype), index, np.nan, "one"))


def special_values(dtype):
    fi = np.finfo(dtype)
    return {
        "nan": np.nan,
        "inf": np.inf,
        "-inf": -np.inf,
        "zero": 0.0,
        "-zero": -0.0,
        "subnormal": float(fi.smallest_subnormal) * 3,
        "tiny": float(fi.tiny),
        "very small": 1e-300 if dtype == np.float64 else 1e-38,
        "very large": 1e300 if dtype == np.float64 else 1e38,
        "max": float(fi.max),
    }


@pytest.mark.parametrize("key", list(REGISTRY))
def test_special_values_neither_crash_nor_hang(key, dtype, rng):
    # NaN, ±inf, ±0, subnormals and huge numbers in each argument, in all components
    # or in one: a result of the right shape and dtype, NaN in every output of a row
    # with a NaN input. A negative value of a NON_NEGATIVE argument is refused, and so
    # is an infinity in every item of a ONE_INFINITE one; a
    # track (UNBATCHED) is one value for every row, checked as a whole: it may be
    # refused, naming the argument. (The values' correctness: test_extreme_values and
    # test_accuracy.)
    row = REGISTRY[key]
    args = valid_args(rng, row, (3,), dtype)
    for (index, arg), (label, value), mode in itertools.product(
        enumerate(row.arguments), special_values(dtype).items(), ("all", "one")
    ):
        if is_index(row, arg):
            continue  # integers: test_dtypes.py refuses floats there
        bad = spoiled(row, args, index, value, mode)
        if arg in NON_NEGATIVE and value < 0:
            with pytest.raises(ValueError, match=f"^{row.name}: `{arg}` must be non-negative"):
                row(*bad)
            continue
        if arg in ONE_INFINITE.get(row.name, ()) and value == np.inf and mode == "all":
            with pytest.raises(ValueError, match=f"^{row.name}: `{arg}` must have at most one infinite"):
                row(*bad)
            continue
        try:
            with np.errstate(all="ignore"):
                got = as_tuple(row(*bad))
        except ValueError as error:
            if arg not in UNBATCHED.get(row.name, ()) or not str(error).startswith(f"{row.name}: `{arg}`"):
                raise
            continue
        assert [g.shape for g in got] == out_shapes(row, (3,)) and all(g.dtype == dtype for g in got)
        if label == "nan" and arg not in UNBATCHED.get(row.name, ()):
            for g in got:
                assert np.isnan(g.reshape(3, -1)).any(axis=-1).all(), (label, mode, index, g)


def spoilt_large_batch(row, dtype, rng, n=20_000):
    """A batch split over blocks and threads, and a copy with NaN, inf and extreme values
    scattered through its batched arguments (in absolute value for NON_NEGATIVE ones):
    (clean args, spoilt args, spoilt rows)."""
    args = valid_args(rng, row, (n,), dtype)
    rows = np.sort(rng.choice(n, 60, replace=False))
    values = list(special_values(dtype).values())
    spoilt = [a.copy() for a in args]
    names, indices = list(row.arguments), spoilable(row)
    for j, element in enumerate(rows):
        index = indices[j % len(indices)]
        a = spoilt[index].reshape(n, -1)
        value = values[j % len(values)]
        a[element, j % a.shape[1]] = abs(value) if names[index] in NON_NEGATIVE else value
    return args, [keep_checked(row, i, s, a) for i, (s, a) in enumerate(zip(spoilt, args))], rows


def assert_within_ulps(got, expected, dtype, ulps):
    """NaN and inf where expected has them; elsewhere within ``ulps`` units of eps of
    each row's largest component (or of 1)."""
    got, expected = np.asarray(got, np.float64), np.asarray(expected, np.float64)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(expected))
    np.testing.assert_array_equal(got[np.isinf(expected)], expected[np.isinf(expected)])
    finite = np.isfinite(expected)
    rows = expected.reshape(len(expected), -1)
    scale = np.maximum(np.max(np.abs(np.where(np.isfinite(rows), rows, 0)), axis=-1), 1.0)
    scale = np.broadcast_to(scale.reshape((-1,) + (1,) * (expected.ndim - 1)), expected.shape)
    error = np.abs(got[finite] - expected[finite]) / scale[finite]
    assert error.size == 0 or np.max(error) <= ulps * np.finfo(dtype).eps, np.max(error) / np.finfo(dtype).eps


@pytest.mark.parametrize("key", list(REGISTRY))
def test_special_values_in_a_large_batch_stay_in_their_rows(key, dtype, rng):
    # Each special row equals the same row computed alone; the other rows keep their
    # values (and test_rows_keep_their_bits_beside_special_values checks the clean
    # rows bit for bit: only the elements that raise a flag are recomputed).
    row = REGISTRY[key]
    args, spoilt, rows = spoilt_large_batch(row, dtype, rng)
    indices = batched(row)
    with np.errstate(all="ignore"):
        clean, got = as_tuple(row(*args)), as_tuple(row(*spoilt))
        alone = as_tuple(row(*(a[rows] if i in indices else a for i, a in enumerate(spoilt))))
    keep = np.ones(len(got[0]), bool)
    keep[rows] = False
    for g, c, s in zip(got, clean, alone):
        assert_within_ulps(g[rows], s, dtype, 8)
        assert_within_ulps(g[keep], c[keep], dtype, 8)


def test_rows_keep_their_bits_beside_special_values():
    rng = np.random.default_rng(5)
    differing = []
    for key, row in REGISTRY.items():
        for dtype in DTYPES:
            args, spoilt, rows = spoilt_large_batch(row, dtype, rng)
            with np.errstate(all="ignore"):
                clean, got = as_tuple(row(*args)), as_tuple(row(*spoilt))
            keep = np.ones(len(got[0]), bool)
            keep[rows] = False
            if any(not np.array_equal(g[keep], c[keep]) for g, c in zip(got, clean)):
                differing.append(f"{key}-{np.dtype(dtype).name}")
    assert not differing, differing
