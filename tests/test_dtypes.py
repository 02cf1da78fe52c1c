"""The dtypes contract of every public function: which loop numpy's casting rules
select for each input dtype, promotion, the ``dtype=`` and ``casting=`` keywords, and
the TypeError naming the function, the argument and the dtype for inputs that have no
real float loop (complex, object, strings, bytes, voids, records, datetimes,
longdouble), and ``out=`` of another dtype."""

from __future__ import annotations

import re
from decimal import Decimal

import numpy as np
import pytest

import quatkit as qk
from quatkit import _core
import reference as ref
from conftest import (
    INDICES,
    REGISTRY,
    as_tuple,
    assert_close,
    defaults_to_none,
    cast_args,
    index_dtype_message,
    is_index,
    one_or_tuple,
    quats,
    unit_quats,
    valid_args,
    vectors,
    with_arg,
)


def integer_args(row, dtype):
    """Small non-negative values representable in every integer dtype and bool: by
    argument name where the value has the argument's core shape, else by core shape (a
    sequence of two; increasing key times; a homogeneous matrix, a dual quaternion, exponential coordinates)."""
    values = {
        "m": np.eye(3)[[1, 2, 0]],
        "v": [1, 0, 1],
        "translation": [0, 1, 1],
        "axis": [0, 1, 1],
        "r": [1, 0, 0],
        "t": 1,
        "angle": 1,
        "times": [0, 1],
        "axes": np.eye(3)[[2, 1, 0]],
    }
    by_core = {
        (4,): [1, 0, 1, 1],
        (3,): [1, 0, 1],
        (2,): [1, 0],
        (): 1,
        ("n", 4): [[1, 0, 1, 1], [0, 1, 1, 1]],
        ("n", 3): [[1, 0, 1], [0, 1, 1]],
        ("n",): [1, 1],
        (4, 4): [[0, 1, 0, 0], [0, 0, 1, 1], [1, 0, 0, 1], [0, 0, 0, 1]],
        (8,): [1, 0, 1, 1, 0, 1, 1, 0],
        (6,): [1, 0, 1, 0, 1, 1],
    }

    def fits(value, core):
        shape = np.shape(value)
        return len(shape) == len(core) and all(isinstance(d, str) or d == s for d, s in zip(core, shape))

    if row.name in INDICES:  # valid indices need the function's sampler: its other values rounded
        sampled = valid_args(np.random.default_rng(0), row, (2,))
        return [a if is_index(row, i) else np.abs(np.round(a)).astype(dtype) for i, a in enumerate(sampled)]
    args = []
    for arg, c in row.arguments.items():
        sequence = tuple("n" if isinstance(d, str) else d for d in c)  # any named length: a sequence of two
        args.append(np.array(values[arg] if arg in values and fits(values[arg], c) else by_core[sequence]).astype(dtype))
    return args


@pytest.mark.parametrize(
    "in_dtype, loop_dtype",
    [
        (np.float32, np.float32),
        (np.float64, np.float64),
        (np.float16, np.float32),
        (np.bool_, np.float32),
        (np.int8, np.float32),
        (np.uint8, np.float32),
        (np.int16, np.float32),
        (np.uint16, np.float32),
        (np.int32, np.float64),
        (np.uint32, np.float64),
        (np.int64, np.float64),
        (np.uint64, np.float64),
    ],
    ids=lambda d: np.dtype(d).name,
)
@pytest.mark.parametrize("key", list(REGISTRY))
def test_loop_selection_follows_numpy_casting(key, in_dtype, loop_dtype):
    row = REGISTRY[key]
    args = integer_args(row, in_dtype)
    got = as_tuple(row(*args))
    expected = as_tuple(row(*cast_args(row, args, loop_dtype)))
    for g, e in zip(got, expected):
        assert g.dtype == loop_dtype
        np.testing.assert_array_equal(g, e)


def test_mixed_dtypes_promote(rng):
    q32 = unit_quats(rng, 3).astype(np.float32)
    assert qk.multiply(q32, q32.astype(np.float64)).dtype == np.float64
    assert qk.rotate(q32, np.ones((3, 3), np.int16)).dtype == np.float32
    assert qk.rotate(q32, np.ones((3, 3), np.int32)).dtype == np.float64
    # Python scalars are weak (NEP 50): they do not promote a float32 array.
    assert qk.power(q32, 0.5).dtype == np.float32
    assert qk.from_axis_angle(np.ones(3, np.float32), 1.0).dtype == np.float32


def test_lists_compute_in_float64():
    got = qk.multiply([1, 0, 0, 0], [0, 1, 0, 0])
    assert got.dtype == np.float64
    np.testing.assert_array_equal(got, [0, 0, 1, 0])


def test_dtype_keyword_selects_the_loop(rng):
    q, v = quats(rng, 5), vectors(rng, 5)
    got = qk.rotate(q, v, dtype=np.float32)
    assert got.dtype == np.float32
    assert_close(got, qk.rotate(q, v), np.float32, scale=5)
    assert qk.normalize(q.astype(np.float32), dtype=np.float64).dtype == np.float64
    assert qk.to_axis_angle(q, dtype=np.float32)[1].dtype == np.float32


def test_casting_keyword(rng):
    q = np.array([[1, 2, 3, 4]], dtype=np.int64)
    with pytest.raises(TypeError):
        qk.normalize(q, casting="no")
    with pytest.raises(TypeError):
        qk.normalize(q.astype(np.float64), out=np.empty((1, 4), np.float32), casting="safe")
    out = np.empty((1, 4), np.float32)
    qk.normalize(q.astype(np.float64), out=out, casting="same_kind")
    assert_close(out, ref.normalize(q), np.float32)



#: Arrays of every kind numpy would never cast to a float loop: (how the message shows
#: the dtype, a maker of such an array of a shape).
BAD_DTYPES = [
    ("complex128", lambda shape: np.zeros(shape, np.complex128)),
    ("complex64", lambda shape: np.zeros(shape, np.complex64)),
    ("object", lambda shape: np.zeros(shape, object)),
    ("<U3", lambda shape: np.full(shape, "abc")),
    ("|S3", lambda shape: np.full(shape, b"abc")),
    ("|V8", lambda shape: np.zeros(shape, "V8")),
    ("[('a', '<f8')]", lambda shape: np.zeros(shape, [("a", "<f8")])),
    ("datetime64[s]", lambda shape: np.zeros(shape, "datetime64[s]")),
    ("timedelta64[ms]", lambda shape: np.zeros(shape, "timedelta64[ms]")),
]


DTYPE_CASES = [(key, arg) for key, row in REGISTRY.items() for arg in row.arguments]


@pytest.mark.parametrize("shown, bad", BAD_DTYPES, ids=[s for s, _ in BAD_DTYPES])
@pytest.mark.parametrize("key, arg", DTYPE_CASES)
def test_non_real_dtype_names_function_argument_and_dtype(key, arg, shown, bad, rng):
    row = REGISTRY[key]
    args = valid_args(rng, row, (2,))
    index = list(row.arguments).index(arg)
    message = f"{row.name}: `{arg}` must be a real number array (computed in float32 or float64), got {shown}"
    if is_index(row, arg):
        message = index_dtype_message(row, arg, shown)
    with pytest.raises(TypeError, match=re.escape(message) + "$"):
        row(*with_arg(args, index, bad(args[index].shape)))


@pytest.mark.parametrize("key, arg", DTYPE_CASES)
def test_python_objects_that_are_no_numbers_raise_type_error_naming_the_argument(key, arg, rng):
    # They become object arrays: the same TypeError. (None is valid where it stands for
    # an optional argument's default.)
    row = REGISTRY[key]
    args = valid_args(rng, row, (2,))
    index = list(row.arguments).index(arg)
    values = [Decimal("1.5"), np.full(args[index].shape, Decimal("1.5"), object).tolist()]
    if not defaults_to_none(row, arg):
        values.append(None)
    expected = index_dtype_message(row, arg, "object") if is_index(row, arg) else f"{row.name}: `{arg}` must be a real number array"
    for value in values:
        if is_index(row, arg) and value is None:
            continue  # None is no array of indices: np.asarray makes it an object array too
        with pytest.raises(TypeError, match=re.escape(expected)):
            row(*with_arg(args, index, value))


def test_complex_input_names_argument_and_dtype():
    message = "multiply: `q` must be a real number array (computed in float32 or float64), got complex128"
    with pytest.raises(TypeError, match=re.escape(message)):
        qk.multiply([0.0, 0, 0, 1], np.array([0, 0, 0, 1j]))


def test_complex_python_scalar_and_list():
    with pytest.raises(TypeError, match=re.escape("power: `t` must be a real number array")):
        qk.power([0.0, 0, 0, 1], 1j)
    with pytest.raises(TypeError, match=re.escape("got complex128")):
        qk.normalize([1j, 0, 0, 0])


@pytest.mark.skipif(np.dtype(np.longdouble) == np.dtype(np.float64), reason="longdouble is float64 here")
@pytest.mark.parametrize("key, arg", DTYPE_CASES)
def test_longdouble_names_function_argument_and_dtype(key, arg, rng):
    row = REGISTRY[key]
    given = dict(zip(row.arguments, valid_args(rng, row, (2,))))
    row(*given.values())  # the float64 arguments are fine
    given[arg] = np.asarray(given[arg], np.longdouble)
    message = (
        index_dtype_message(row, arg, str(np.dtype(np.longdouble)))
        if is_index(row, arg)
        else f"{row.name}: `{arg}` must be float32 or float64 (or a type that casts safely to them), got longdouble"
    )
    with pytest.raises(TypeError, match="^" + re.escape(message) + "$"):
        row(*given.values())


def test_from_euler_degrees_of_float16_and_small_integers_keep_float32_precision():
    # Degrees are converted to radians in the loop's precision (float32 for these
    # dtypes), not in the input's float16.
    for dtype in (np.float16, np.int8, np.int16, np.uint8):
        angles = np.array([90, 45, 30], dtype=dtype)
        got = qk.from_euler(angles, "xyz", degrees=True)
        assert got.dtype == np.float32
        expected = qk.from_euler(np.deg2rad(angles.astype(np.float64)), "xyz")
        np.testing.assert_allclose(got, expected, rtol=0, atol=4e-7)


def test_casting_error_names_the_function_and_the_operand():
    with pytest.raises(TypeError, match="^normalize: Cannot cast `q` from dtype"):
        qk.normalize(np.ones(4, dtype=np.int64), casting="no")
    with pytest.raises(TypeError, match="^multiply: Cannot cast `p` from dtype\\('float64'\\) to dtype\\('float32'\\)"):
        qk.multiply(np.ones(4), np.ones(4), casting="no", dtype=np.float32)
    with pytest.raises(TypeError, match="^slerp: Cannot cast `t` from"):
        qk.slerp(np.ones(4, np.float32), np.ones(4, np.float32), np.float64(0.5), casting="no", dtype=np.float32)


def test_output_casting_error_names_the_function():
    # numpy's casting errors are TypeError subclasses whose constructors take extra
    # arguments; re-raising them must still give a readable message.
    with pytest.raises(TypeError, match="^normalize: Cannot cast `out` from .*int64"):
        qk.normalize(np.ones(4), out=np.empty(4, np.int64))
    with pytest.raises(TypeError, match="^rotate: .*float32"):
        qk.rotate(np.ones(4), np.ones(3), out=np.empty(3, np.float32), casting="safe")


@pytest.mark.parametrize("function", [qk.random, qk.identity])
@pytest.mark.parametrize(
    "dtype, shown", [(np.int64, "int64"), (np.float16, "float16"), ("complex64", "complex64"), ("foo", "'foo'")]
)
def test_a_bad_dtype_is_a_type_error_in_random_and_identity_alike(function, dtype, shown):
    message = f"{function.__name__}: `dtype` must be float32 or float64, got {shown}"
    with pytest.raises(TypeError, match="^" + re.escape(message) + "$"):
        function(3, dtype=dtype)


@pytest.mark.parametrize("key", list(REGISTRY))
def test_out_of_another_dtype(key, dtype, rng):
    # numpy's output casting (same_kind): a float, complex or object out= holds the
    # result cast to it; an integer, bool or datetime one is refused, left as it was.
    row = REGISTRY[key]
    args = valid_args(rng, row, (4,), dtype)
    expected = as_tuple(row(*args))
    degrees = row.options.get("degrees", False) and row.name in ("to_euler", "to_davenport")
    for out_dtype in (np.float16, np.float32, np.float64, np.complex128, object):
        outs = tuple(np.zeros(e.shape, out_dtype) for e in expected)
        result = as_tuple(row(*args, out=one_or_tuple(outs)))
        for r, o, e in zip(result, outs, expected):
            assert r is o
            if degrees and np.dtype(out_dtype) != np.dtype(dtype):
                # radians cast into out, then converted to degrees there, in out's precision
                precision = {np.dtype(np.float16): np.float16, np.dtype(np.float32): np.float32}
                eps = max(np.finfo(precision.get(np.dtype(out_dtype), np.float64)).eps, np.finfo(dtype).eps)
                np.testing.assert_allclose(np.asarray(o, np.complex128).real, e, rtol=4 * eps)
            else:  # computed in the loop's precision, then cast into out once
                np.testing.assert_array_equal(o, e.astype(out_dtype))
    for out_dtype in (np.int64, np.int32, np.bool_, "datetime64[s]"):
        outs = tuple(np.full(e.shape, 7, out_dtype) for e in expected)
        snapshot = [o.copy() for o in outs]
        with pytest.raises(TypeError, match=f"^{row.name}: "):
            row(*args, out=one_or_tuple(outs))
        for o, s in zip(outs, snapshot):
            np.testing.assert_array_equal(o, s)


@pytest.mark.parametrize("dtype", [np.int8, np.int16, np.bool_, np.float32, np.int64, np.float64])
@pytest.mark.parametrize("dt", [0.1, 1, 300])
def test_a_python_step_promotes_as_numpy_promotes_a_scalar(dtype, dt):
    # numpy's own resolution of the same weak scalar beside the same operands, in the
    # one-step ufunc: a Python float beside integers or bools alone makes float64.
    q0 = np.array([0, 0, 0, 1]).astype(dtype)
    omega = np.array([[0, 0, 1], [1, 0, 0]]).astype(dtype)
    expected = _core.integrate(q0, omega[0], dt).dtype
    assert qk.integrate_path(q0, omega, dt).dtype == expected
    assert qk.integrate_path(q0.tolist(), omega, dt).dtype == _core.integrate(q0.tolist(), omega[0], dt).dtype
