"""The shapes-and-errors contract of every public function: the ValueError naming the
function, the argument, the expected and the given shape for wrong core shapes and for
loop shapes that do not broadcast, the refused out= and axes=, and the messages of
the shape-taking constructors. The expected shapes and messages are read from each
REGISTRY row's core shapes. The raw ufuncs keep numpy's own messages. (Dtype errors:
test_dtypes.py.)"""

from __future__ import annotations

import re

import numpy as np
import pytest

import quatkit as qk
from conftest import (
    LEADING_AXES_TOO,
    REGISTRY,
    SCALAR_ALONG_N,
    SEQUENCE_LENGTH,
    UNBATCHED,
    as_tuple,
    assert_untouched,
    batched,
    concrete,
    emptied,
    filled,
    one_or_tuple,
    sentinel_outs,
    valid_args,
    with_arg,
)


def expected_core(core):
    return "(" + ", ".join(["..."] + [str(d) for d in core]) + ")"


def unbatched(row, arg):
    return arg in UNBATCHED.get(row.name, ())


def one_track(row, arg):
    """Whether ``arg`` is a track's (or a bone table's) sequence: one for the whole call,
    no leading axes. (An unbatched argument of fixed core, a set of Davenport axes,
    broadcasts like any other.)"""
    return unbatched(row, arg) and any(isinstance(d, str) for d in row.arguments[arg])


def shape_error(row, arg, shape):
    """The ValueError's message for ``arg`` of ``shape``, as a pattern: in full for a
    batched argument; its start for a track's, whose messages go on with the track's
    length K (test_interpolate.py)."""
    if one_track(row, arg):
        return "^" + re.escape(f"{row.name}: `{arg}` must have shape ")
    expected = expected_core(row.arguments[arg])
    return "^" + re.escape(f"{row.name}: `{arg}` must have shape {expected}, got {shape}") + "$"


def wrong_shapes(row, arg):
    """Shapes that are no ``(..., *core)`` of ``arg``, made from its core: a scalar, one
    item where a sequence is wanted, the last axis missing, each fixed length one off
    or 1 (alone and under leading axes), all of them one short, an axis too many, the
    core flattened, and for a track's argument a leading axis. A sequence length (a
    string dimension) is never changed: a length that differs between arguments is
    test_a_sequence_length_that_differs_names_both_arguments's case."""
    core = row.arguments[arg]
    c = concrete(core)
    if not c:
        return []  # a scalar core takes any shape (it broadcasts)
    fixed = [i for i, d in enumerate(core) if isinstance(d, int)]
    shapes = [(), tuple(c[i] for i in fixed), c[:-1]]
    for i in fixed:
        for length in (c[i] - 1, c[i] + 1, 1):
            bad = c[:i] + (length,) + c[i + 1 :]
            shapes += [bad, (5,) + bad, (2, 7) + bad]
    if fixed:
        shapes.append((2,) + tuple(d - 1 if i in fixed else d for i, d in enumerate(c)))
        shapes += [c + (1,), c + (c[-1] - 1,), c + (c[-1] + 1,)]
    if len(c) > 1:
        shapes.append((int(np.prod(c)),))
    leading_too = arg in LEADING_AXES_TOO.get(row.name, ())
    if one_track(row, arg) and not leading_too:
        shapes.append((2,) + c)

    def valid(s):
        if arg in SCALAR_ALONG_N and s == ():
            return True  # one value for every item
        if one_track(row, arg) and not leading_too:
            return s == c
        return s[len(s) - len(c) :] == c and len(s) >= len(c)

    return [s for s in dict.fromkeys(shapes) if not valid(s)]


SHAPE_CASES = [
    (key, arg, shape) for key, row in REGISTRY.items() for arg in row.arguments for shape in wrong_shapes(row, arg)
]


@pytest.mark.parametrize("key, arg, shape", SHAPE_CASES, ids=[f"{k}-{a}-{s}" for k, a, s in SHAPE_CASES])
def test_wrong_core_shape_names_function_and_argument(key, arg, shape, rng):
    row = REGISTRY[key]
    args = with_arg(valid_args(rng, row, ()), list(row.arguments).index(arg), filled(row, arg, shape))
    with pytest.raises(ValueError, match=shape_error(row, arg, shape)):
        row(*args)


def zero_size_cases():
    """(row, argument, shape, sequence): each core dimension of each argument set to 0,
    alone and under a leading axis (none for a track's argument). A fixed core length
    of 0 is a wrong shape; a sequence length (a string dimension) of 0 is an empty
    sequence, valid when every argument along it is empty."""
    for key, row in REGISTRY.items():
        for arg, core in row.arguments.items():
            for i, d in enumerate(core):
                zeroed = list(concrete(core))
                zeroed[i] = 0
                for lead in [()] if unbatched(row, arg) else [(), (5,), (0,)]:
                    yield key, arg, lead + tuple(zeroed), isinstance(d, str)


ZERO_SIZE = list(zero_size_cases())


@pytest.mark.parametrize("key, arg, shape, sequence", ZERO_SIZE, ids=[f"{k}-{a}-{s}" for k, a, s, _ in ZERO_SIZE])
def test_zero_size_core_dimensions(key, arg, shape, sequence, rng):
    row = REGISTRY[key]
    index = list(row.arguments).index(arg)
    args = valid_args(rng, row, ())
    if sequence:  # an empty sequence in every argument along it: results of n = 0
        args = with_arg(emptied(row, args), index, filled(row, arg, shape))
        lead = shape[: len(shape) - len(row.arguments[arg])]
        assert [g.shape for g in as_tuple(row(*args))] == [lead + concrete(c, 0) for c in row.outputs]
        return
    with pytest.raises(ValueError, match=shape_error(row, arg, shape)):
        row(*with_arg(args, index, filled(row, arg, shape)))


ARGUMENTS = [(key, arg) for key, row in REGISTRY.items() for arg in row.arguments]

@pytest.mark.parametrize(
    "key, arg",
    ARGUMENTS,
    ids=[f"{k}-{a}" for k, a in ARGUMENTS],
)
def test_python_scalars_and_ragged_lists(key, arg, rng):
    row = REGISTRY[key]
    index = list(row.arguments).index(arg)
    core = concrete(row.arguments[arg])
    args = valid_args(rng, row, ())
    if core and arg not in SCALAR_ALONG_N:  # a Python number where an array of core shape is wanted
        with pytest.raises(ValueError, match=shape_error(row, arg, ())):
            row(*with_arg(args, index, filled(row, arg, (), 1.5)[()]))
    else:  # a Python number is a valid scalar argument (or the value of every item), computed as an array of it
        got, expected = row(*with_arg(args, index, 0.5)), row(*with_arg(args, index, np.full(core, 0.5)))
        for g, e in zip(as_tuple(got), as_tuple(expected)):
            assert g.dtype == e.dtype
            np.testing.assert_array_equal(g, e)
    last = core[-1] if core else 1
    with pytest.raises(ValueError, match=f"^{row.name}: `{arg}` must be an array of numbers: .*inhomogeneous"):
        row(*with_arg(args, index, [[1.0] * last, [1.0] * (last + 1)]))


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


@pytest.mark.parametrize("key", list(REGISTRY))
def test_out_of_the_wrong_shape_is_refused_naming_out(key, rng):
    row = REGISTRY[key]
    args = valid_args(rng, row, (5,))
    good = sentinel_outs(row, (5,), np.float64)
    for k, core in enumerate(row.outputs):
        core = concrete(core)
        for shape in [(4,) + core, (5,) + core[:-1] + (core[-1] + 1,) if core else (5, 2), (5,) + core + (1,), core]:
            if shape == (5,) + core:
                continue
            outs = list(good)
            outs[k] = np.full(shape, 7.0)
            label = "out" if len(outs) == 1 else f"out[{k}]"
            message = f"{row.name}: `{label}` must have shape {(5,) + core}, got {shape}"
            with pytest.raises(ValueError, match=re.escape(message) + "$"):
                row(*args, out=one_or_tuple(tuple(outs)))
            assert_untouched(outs)
    if len(row.outputs) > 1:  # an out= tuple of the wrong length
        with pytest.raises(ValueError, match=f"^{row.name}: "):
            row(*args, out=good[:1])
        assert_untouched(good)
    with pytest.raises(TypeError, match=f"^{row.name}: "):  # not an array at all
        row(*args, out=[0.0] * 4 if len(row.outputs) == 1 else ([0.0] * 4, [0.0]))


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
