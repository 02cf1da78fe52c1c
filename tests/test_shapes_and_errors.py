"""The shapes-and-errors contract of every public function: the ValueError naming the
function, the argument, the expected and the given shape for wrong core shapes and for
loop shapes that do not broadcast, the refused out= and axes=, and the messages of
the shape-taking constructors. The raw ufuncs keep numpy's own messages. (Dtype
errors: test_dtypes.py.)"""

from __future__ import annotations

import re

import numpy as np
import pytest

import quatkit as qk
from conftest import REGISTRY, SEQUENCE_LENGTH, UNBATCHED, batched, valid_args


def expected_core(core):
    return "(" + ", ".join(["..."] + [str(d) for d in core]) + ")"


def _bad_shapes(core):
    if core == (4,):
        return [(5, 3), (5, 5), (2, 7, 3), (), (5,), (3,), (4, 1), (4, 3)]
    if core == (3,):
        return [(5, 4), (2, 2), (), (4,), (2,), (3, 1), (3, 4)]
    if core == (3, 3):
        return [(5, 3, 4), (5, 4, 3), (3,), (9,), (), (3, 1), (2, 2, 2)]
    if core == (2,):
        return [(5, 3), (), (3,), (2, 1), (2, 3)]
    # Scalar cores: every shape is a batch of scalars. Cores with a sequence length
    # (a string) are refused with a message naming the argument that fixed the
    # length: test_a_sequence_length_that_differs_names_both_arguments.
    return []


SHAPE_CASES = [
    (key, arg, shape)
    for key, row in REGISTRY.items()
    for arg, core in row.arguments.items()
    for shape in _bad_shapes(core)
]


@pytest.mark.parametrize("key, arg, shape", SHAPE_CASES, ids=lambda x: str(x).replace(" ", ""))
def test_wrong_core_shape_names_function_and_argument(key, arg, shape, rng):
    row = REGISTRY[key]
    args = valid_args(rng, row, ())  # valid single-element arguments
    index = list(row.arguments).index(arg)
    args[index] = np.ones(shape)
    message = f"{row.name}: `{arg}` must have shape {expected_core(row.arguments[arg])}, got {shape}"
    with pytest.raises(ValueError, match=re.escape(message) + "$"):
        row(*args)


#: (row, the argument that fixes the sequence length, an argument that must match it):
#: every later argument with a sequence core against the first. The keyframe track
#: (``interpolate``) is one track, not a batch: its messages name the length K, in
#: test_interpolate.py.
SEQUENCE_CASES = [
    (key, sequence[0], arg)
    for key, row in REGISTRY.items()
    if row.name not in UNBATCHED
    for sequence in [[a for a, core in row.arguments.items() if any(isinstance(d, str) for d in core)]]
    for arg in sequence[1:]
]


@pytest.mark.parametrize("key, first, arg", SEQUENCE_CASES)
def test_a_sequence_length_that_differs_names_both_arguments(key, first, arg, rng):
    row = REGISTRY[key]
    args = valid_args(rng, row, ())
    index = list(row.arguments).index(arg)
    args[index] = args[index][:-1]  # one element short of the length `first` gives
    message = (
        f"{row.name}: `{arg}` must have shape {expected_core(row.arguments[arg])} with n = {SEQUENCE_LENGTH} as in `{first}`,"
        f" got {args[index].shape}"
    )
    with pytest.raises(ValueError, match="^" + re.escape(message) + "$"):
        row(*args)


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


#: Rows with two or more batched arguments: the first two are given loop shapes that
#: do not broadcast, the others one element.
MULTI_ARGUMENT = [key for key, row in REGISTRY.items() if len(batched(row)) >= 2]


@pytest.mark.parametrize("key", MULTI_ARGUMENT)
@pytest.mark.parametrize("loops", [((2,), (3,)), ((4, 2), (3,)), ((2, 1, 5), (2, 4))])
def test_loop_dimensions_that_do_not_broadcast(key, loops, rng):
    row = REGISTRY[key]
    i, j = batched(row)[:2]
    a_name, b_name = list(row.arguments)[i], list(row.arguments)[j]
    args = valid_args(rng, row, ())
    a = args[i] = valid_args(rng, row, loops[0])[i]
    b = args[j] = valid_args(rng, row, loops[1])[j]
    message = f"{row.name}: cannot broadcast `{a_name}` with shape {a.shape} against `{b_name}` with shape {b.shape}"
    with pytest.raises(ValueError, match=re.escape(message) + "$"):
        row(*args)


def test_broadcast_failure_names_both_arguments_and_shapes():
    message = "multiply: cannot broadcast `p` with shape (2, 4) against `q` with shape (3, 4)"
    with pytest.raises(ValueError, match=re.escape(message)):
        qk.multiply(np.ones((2, 4)), np.ones((3, 4)))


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


def test_out_of_range_axes_are_not_blamed_on_the_shape():
    # q has shape (4, 5) and axes=[(7,), ...] names an axis it does not have: the shape
    # is fine, the axis is not; the message must not claim `q` has the wrong shape.
    with pytest.raises(ValueError) as info:
        qk.normalize(np.ones((4, 5)), axes=[(7,), (0,)])
    assert "must have shape" not in str(info.value), str(info.value)
    assert str(info.value).startswith("normalize: ")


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


def test_shapes_and_dtypes_that_are_fine():
    assert qk.identity(np.int8(2), np.float32).shape == (2, 4)
    assert qk.random([np.int64(2), 3], rng=1, dtype="float32").shape == (2, 3, 4)
    assert qk.random(0).shape == (0, 4)
