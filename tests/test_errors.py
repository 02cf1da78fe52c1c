"""Every error message of the façade: wrong core shapes, loop shapes that do not
broadcast, and non-real dtypes. The raw ufuncs keep numpy's own messages."""

from __future__ import annotations

import re

import numpy as np
import pytest

import quatkit as qk
from conftest import FUNCTIONS, SIGNATURES, sample_args


def expected_core(core):
    return "(" + ", ".join(["..."] + [str(d) for d in core]) + ")"


def _bad_shapes(core):
    if core == (4,):
        return [(5, 3), (5, 5), (2, 7, 3), (), (5,), (3,), (4, 1), (4, 3)]
    if core == (3,):
        return [(5, 4), (2, 2), (), (4,), (2,), (3, 1), (3, 4)]
    if core == (3, 3):
        return [(5, 3, 4), (5, 4, 3), (3,), (9,), (), (3, 1), (2, 2, 2)]
    return []


SHAPE_CASES = [
    (name, arg, shape)
    for name in FUNCTIONS
    for arg, core in SIGNATURES[name].items()
    for shape in _bad_shapes(core)
]


@pytest.mark.parametrize("name, arg, shape", SHAPE_CASES, ids=lambda x: str(x).replace(" ", ""))
def test_wrong_core_shape_names_function_and_argument(name, arg, shape, rng):
    args = sample_args(rng, name, ())  # valid single-element arguments
    index = list(SIGNATURES[name]).index(arg)
    args[index] = np.ones(shape)
    message = f"{name}: `{arg}` must have shape {expected_core(SIGNATURES[name][arg])}, got {shape}"
    with pytest.raises(ValueError, match=re.escape(message) + "$"):
        getattr(qk, name)(*args)


def test_wrong_core_shape_names_function_argument_and_shapes():
    with pytest.raises(ValueError, match=re.escape("rotate: `v` must have shape (..., 3), got (5, 4)")):
        qk.rotate(np.ones((5, 4)), np.ones((5, 4)))


def test_wrong_shape_message_for_lists_and_scalars():
    with pytest.raises(ValueError, match=re.escape("rotate: `v` must have shape (..., 3), got (4,)")):
        qk.rotate([0.0, 0, 0, 1], [1.0, 0, 0, 0])
    with pytest.raises(ValueError, match=re.escape("normalize: `q` must have shape (..., 4), got ()")):
        qk.normalize(1.0)
    with pytest.raises(ValueError, match=re.escape("to_matrix: `q` must have shape (..., 4), got (5,)")):
        qk.to_matrix([1.0, 2, 3, 4, 5])
    with pytest.raises(ValueError, match=re.escape("from_matrix: `m` must have shape (..., 3, 3), got (5, 3, 4)")):
        qk.from_matrix(np.zeros((5, 3, 4)))


def test_wrong_shape_is_reported_for_keyword_arguments():
    with pytest.raises(ValueError, match=re.escape("rotate: `v` must have shape (..., 3), got (2,)")):
        qk.rotate(q=[0.0, 0, 0, 1], v=[1.0, 0])


# ------------------------------------------------------------- broadcasting


TWO_ARGUMENTS = [name for name in FUNCTIONS if len(SIGNATURES[name]) == 2]


@pytest.mark.parametrize("name", TWO_ARGUMENTS)
@pytest.mark.parametrize("loops", [((2,), (3,)), ((4, 2), (3,)), ((2, 1, 5), (2, 4))])
def test_loop_dimensions_that_do_not_broadcast(name, loops, rng):
    a_name, b_name = SIGNATURES[name]
    a = sample_args(rng, name, loops[0])[0]
    b = sample_args(rng, name, loops[1])[1]
    message = f"{name}: cannot broadcast `{a_name}` with shape {a.shape} against `{b_name}` with shape {b.shape}"
    with pytest.raises(ValueError, match=re.escape(message) + "$"):
        getattr(qk, name)(a, b)


def test_broadcast_failure_names_both_arguments_and_shapes():
    message = "multiply: cannot broadcast `p` with shape (2, 4) against `q` with shape (3, 4)"
    with pytest.raises(ValueError, match=re.escape(message)):
        qk.multiply(np.ones((2, 4)), np.ones((3, 4)))


# ------------------------------------------------------------------- dtypes


def _bad(dtype, shape):
    if np.dtype(dtype).kind == "U":
        return np.full(shape, "abc")
    return np.zeros(shape, dtype=dtype)


BAD_DTYPES = [
    (np.complex128, "complex128"),
    (np.complex64, "complex64"),
    (object, "object"),
    ("<U3", "<U3"),
    ("datetime64[s]", "datetime64[s]"),
    ("timedelta64[ms]", "timedelta64[ms]"),
]

DTYPE_CASES = [(name, arg) for name in FUNCTIONS for arg in SIGNATURES[name]]


@pytest.mark.parametrize("bad_dtype, shown", BAD_DTYPES, ids=[s for _, s in BAD_DTYPES])
@pytest.mark.parametrize("name, arg", DTYPE_CASES)
def test_non_real_dtype_names_function_argument_and_dtype(name, arg, bad_dtype, shown, rng):
    args = sample_args(rng, name, (2,))
    index = list(SIGNATURES[name]).index(arg)
    args[index] = _bad(bad_dtype, args[index].shape)
    message = f"{name}: `{arg}` must be a real number array (computed in float32 or float64), got {shown}"
    with pytest.raises(TypeError, match=re.escape(message) + "$"):
        getattr(qk, name)(*args)


def test_complex_input_names_argument_and_dtype():
    message = "multiply: `q` must be a real number array (computed in float32 or float64), got complex128"
    with pytest.raises(TypeError, match=re.escape(message)):
        qk.multiply([0.0, 0, 0, 1], np.array([0, 0, 0, 1j]))


def test_complex_python_scalar_and_list():
    with pytest.raises(TypeError, match=re.escape("power: `t` must be a real number array")):
        qk.power([0.0, 0, 0, 1], 1j)
    with pytest.raises(TypeError, match=re.escape("got complex128")):
        qk.normalize([1j, 0, 0, 0])


# --------------------------------------------------------------- raw ufuncs


def test_raw_ufuncs_keep_numpys_messages():
    with pytest.raises(ValueError) as info:
        qk.ufuncs.rotate(np.ones((5, 4)), np.ones((5, 4)))
    assert "`v`" not in str(info.value)
    assert "core dimension" in str(info.value)
    with pytest.raises(TypeError) as info:
        qk.ufuncs.multiply(np.ones(4), np.ones(4, complex))
    assert "real number array" not in str(info.value)


# ---------------------------------------------------- other refused calls


def test_out_of_the_wrong_shape_is_refused_naming_the_function():
    with pytest.raises(ValueError, match="^normalize: ") as info:
        qk.normalize(np.ones((5, 4)), out=np.empty((3, 4)))
    assert "`out`" in str(info.value)


def test_fallback_messages_name_the_function_once():
    # numpy's own gufunc messages already start with "<name>: "; a façade that prefixes
    # them again says "normalize: normalize: ...".
    with pytest.raises(ValueError, match="^normalize: ") as info:
        qk.normalize(np.ones((4, 5)), axes=[(0,), (0,)], out=np.empty((5, 4)))
    assert not str(info.value).startswith("normalize: normalize:"), str(info.value)


def test_casting_error_names_the_function():
    with pytest.raises(TypeError, match="^normalize: "):
        qk.normalize(np.ones(4, dtype=np.int64), casting="no")


def test_output_casting_error_names_the_function():
    # numpy's casting errors are TypeError subclasses whose constructors take extra
    # arguments; re-raising them must still give a readable message.
    with pytest.raises(TypeError, match="^normalize: .*int64"):
        qk.normalize(np.ones(4), out=np.empty(4, np.int64))
    with pytest.raises(TypeError, match="^rotate: .*float32"):
        qk.rotate(np.ones(4), np.ones(3), out=np.empty(3, np.float32), casting="safe")


def test_out_of_range_axes_are_not_blamed_on_the_shape():
    # q has shape (4, 5) and axes=[(7,), ...] names an axis it does not have: the shape
    # is fine, the axis is not; the message must not claim `q` has the wrong shape.
    with pytest.raises(ValueError) as info:
        qk.normalize(np.ones((4, 5)), axes=[(7,), (0,)])
    assert "must have shape" not in str(info.value), str(info.value)
    assert str(info.value).startswith("normalize: ")


# ---------------------------------------------- real dtypes with no float loop

from conftest import REGISTRY, valid_args  # noqa: E402


@pytest.mark.skipif(np.dtype(np.longdouble) == np.dtype(np.float64), reason="longdouble is float64 here")
@pytest.mark.parametrize("key, arg", [(key, arg) for key, row in REGISTRY.items() for arg in row.arguments])
def test_longdouble_names_function_argument_and_dtype(key, arg, rng):
    row = REGISTRY[key]
    given = dict(zip(row.arguments, valid_args(rng, row, (2,))))
    row(*given.values())  # the float64 arguments are fine
    given[arg] = np.asarray(given[arg], np.longdouble)
    message = (
        f"{row.name}: `{arg}` must be float32 or float64 (or a type that casts safely to them), got longdouble"
    )
    with pytest.raises(TypeError, match="^" + re.escape(message) + "$"):
        row(*given.values())


# ------------------------------------------------------- shapes and dtypes given


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: qk.random(2.0), "random: `size` must be an int or a tuple of ints, got 2.0"),
        (lambda: qk.random((2, 1.5)), "random: `size` must be an int or a tuple of ints, got (2, 1.5)"),
        (
            lambda: qk.identity(np.float32),
            "identity: `shape` must be an int or a tuple of ints, got <class 'numpy.float32'>",
        ),
        (lambda: qk.identity("3"), "identity: `shape` must be an int or a tuple of ints, got '3'"),
    ],
)
def test_a_shape_that_is_not_ints_names_the_argument(call, message):
    with pytest.raises(TypeError, match="^" + re.escape(message) + "$"):
        call()


@pytest.mark.parametrize("function, arg", [(qk.random, "size"), (qk.identity, "shape")])
def test_a_negative_length_names_the_argument(function, arg):
    message = f"{function.__name__}: `{arg}` must have non-negative lengths, got (2, -1)"
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        function((2, -1))


@pytest.mark.parametrize("function", [qk.random, qk.identity])
@pytest.mark.parametrize(
    "dtype, shown", [(np.int64, "int64"), (np.float16, "float16"), ("complex64", "complex64"), ("foo", "'foo'")]
)
def test_a_bad_dtype_is_a_type_error_in_random_and_identity_alike(function, dtype, shown):
    message = f"{function.__name__}: `dtype` must be float32 or float64, got {shown}"
    with pytest.raises(TypeError, match="^" + re.escape(message) + "$"):
        function(3, dtype=dtype)


def test_shapes_and_dtypes_that_are_fine():
    assert qk.identity(np.int8(2), np.float32).shape == (2, 4)
    assert qk.random([np.int64(2), 3], rng=1, dtype="float32").shape == (2, 3, 4)
    assert qk.random(0).shape == (0, 4)
