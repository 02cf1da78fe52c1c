"""The direct path of a bare call (cpp/entry.hpp, ``direct::run``).

A bare call of an entry point on small exact ndarrays, lists or tuples runs the ufunc's
loop without numpy's dispatch. Its result must be the ufunc's in every respect: the
same bits, dtype, shape, strides and result type (a numpy scalar for a 0-d result), the
same warnings and errors under np.errstate; every call it does not take goes to numpy
unchanged (subclasses, __array_ufunc__ overrides, casts, odd layouts, large batches).
``_core.direct_call`` shows what the direct path alone makes of a call (None: not
taken), so both halves are checked against the raw ufunc, numpy's own dispatch.
"""

from __future__ import annotations

import gc
import sys
import tracemalloc
import warnings

import numpy as np
import pytest

import quatkit as qk
from conftest import sample_args
from quatkit import _core

#: Entry points over one ufunc of the same name (not the choosing ones: their own tests).
ENTRY_POINTS = sorted(
    name for name in qk.__all__ if type(getattr(qk, name)) is _core.entry_point and hasattr(_core, name)
)
#: Entry points whose ufunc has a loop over float operands alone (not an index operand),
#: and whose bare call is the ufunc's on any shape (make_continuous is only on one
#: sequence: its own test below).
FLOAT_LOOPS = [n for n in ENTRY_POINTS if {"f" * getattr(_core, n).nargs, "d" * getattr(_core, n).nargs}
               <= {t.replace("->", "") for t in getattr(_core, n).types} and n != "make_continuous"]


def same(direct, expected):
    """Same result type, dtype, shape, strides and bits (NaN payloads included)."""
    assert type(direct) is type(expected)
    if isinstance(expected, tuple):
        assert len(direct) == len(expected)
        for d, e in zip(direct, expected):
            same(d, e)
        return
    assert direct.dtype == expected.dtype and np.shape(direct) == np.shape(expected)
    if isinstance(expected, np.ndarray):
        assert direct.strides == expected.strides
        for flag in ("c_contiguous", "f_contiguous", "writeable", "owndata", "aligned"):
            assert getattr(direct.flags, flag) == getattr(expected.flags, flag), flag
    bits = np.dtype(f"u{expected.dtype.itemsize}")
    assert np.array_equal(np.asarray(direct).view(bits), np.asarray(expected).view(bits))
    assert np.array_equal(direct, expected, equal_nan=True)


def taken_and_agreeing(f, ufunc, args) -> bool:
    """Whether the direct path takes the bare call of entry point `f` on `args`, having
    checked that the bare call, and the direct path where it takes it, give the ufunc's
    result (numpy's dispatch)."""
    with np.errstate(all="ignore"):
        expected = ufunc(*args)
        direct = _core.direct_call(f, *args)
        bare = f(*args)
    same(bare, expected)
    if direct is not None:
        same(direct, expected)
    return direct is not None


def raises_flags(ufunc, args) -> bool:
    with np.errstate(all="raise"):
        try:
            ufunc(*args)
        except FloatingPointError:
            return True
    return False


def core_ndims(ufunc):
    return [len([d for d in core.split(",") if d]) for core in ufunc.signature.split("->")[0][1:-1].split("),(")]


def broadcast_args(rng, name, dtype):
    """Valid inputs of one random leading shape, some of them a single element instead
    (of any number of axes of length one)."""
    full = tuple(int(s) for s in rng.integers(1, 4, rng.integers(0, 4)))
    args = [a.astype(dtype) for a in sample_args(rng, name, full)]
    for i, core in enumerate(core_ndims(getattr(_core, name))):
        if rng.random() < 0.4:
            one = args[i][(0,) * len(full)]
            args[i] = np.ascontiguousarray(one.reshape((1,) * int(rng.integers(0, len(full) + 2)) + one.shape))
    return args


@pytest.mark.parametrize("name", FLOAT_LOOPS)
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_exact_arrays_give_the_ufuncs_result(name, dtype):
    rng = np.random.default_rng(sum(map(ord, name)))
    f, ufunc = getattr(qk, name), getattr(_core, name)
    for _ in range(12):
        args = broadcast_args(rng, name, dtype)
        if not taken_and_agreeing(f, ufunc, args):
            assert raises_flags(ufunc, args), (name, [a.shape for a in args])


def test_a_zero_dimensional_result_is_a_numpy_scalar():
    q = np.array([0.0, 0.0, 0.6, 0.8])
    for value in (_core.direct_call(qk.norm, q), qk.norm(q), _core.direct_call(qk.dot, q, [0.0, 0, 0, 1])):
        assert type(value) is np.float64
    assert type(_core.direct_call(qk.norm, q.astype(np.float32))) is np.float32
    assert type(_core.direct_call(qk.to_axis_angle, q)[1]) is np.float64


def as_tuples(value):
    """A nested list as nested tuples."""
    return tuple(map(as_tuples, value)) if isinstance(value, list) else value


@pytest.mark.parametrize("name", FLOAT_LOOPS)
def test_lists_and_tuples_give_the_ufuncs_result(name, rng):
    f, ufunc = getattr(qk, name), getattr(_core, name)
    for lead in [(), (1,), (3,), (2, 2)]:
        arrays = sample_args(rng, name, lead)
        lists = [a.tolist() for a in arrays]
        for args in (lists, [as_tuples(a) for a in lists], [lists[0]] + arrays[1:], arrays[:-1] + [lists[-1]]):
            if not taken_and_agreeing(f, ufunc, args) and not raises_flags(ufunc, args):
                pytest.fail(f"{name}: not taken for {[type(a).__name__ for a in args]}")


FLOAT32_ONES = [np.float32(0), np.float32(0), np.float32(0), np.float32(1)]


class Float(float):
    pass


@pytest.mark.parametrize(
    "q, p, taken",
    [
        ([0, 0, 0, 1], [0, 0, 1, 0], True),  # int64: the float64 loop
        ([True, False, False, True], [False, True, False, False], True),  # bool: the float32 loop
        ([0, 0, 0, 1], [0.0, 0.5, 0.5, 0.5], True),  # ints and floats
        ([[0, 0, 0, 1], [1, 0, 0, 0]], ([0, 0.6, 0, 0.8],), True),  # nested, broadcast, a tuple
        (np.array([0, 0, 0, 1], np.int16), [0, 0, 1, 0], False),  # an int16 array: numpy casts it
        ([0, 0, 0, 2**62 + 1], [1, 0, 0, 0], True),  # int64 beyond float64's integers
        ([0, 0, 0, 2**64 - 1], [1, 0, 0, 0], True),  # uint64
        ([0, 0, 0, 2**70], [1, 0, 0, 0], False),  # object: refused by numpy
        ([0, 0, 0, 1j], [1, 0, 0, 0], False),  # complex: refused
        ([[0, 0, 0, 1], [0, 0, 1]], [1, 0, 0, 0], False),  # ragged: refused
        (np.array([0, 0, 0, 1], np.float32), [0.0, 0, 0, 1], False),  # numpy casts the float32 array
        (np.array([0, 0, 0, 1], np.float32), [False, True, False, False], True),  # float32 and bool
        (np.array([0, 0, 0, 1], np.float16), [0.0, 0, 0, 1], False),
        (FLOAT32_ONES, [0, 0, 1, 0], True),  # float32 and int64 lists: float64
        ([0, 0, 0, 2**53], (0.5, 0.5, 0.5, -0.5), True),  # flat: the largest exact int, a tuple of floats
        ([0, 0, 0, 2**53 + 1], [-0.0, 0.0, float("nan"), 1], True),  # an int past it: numpy's int64
        ([0, 0, 0, Float(1)], [0, 0, 1, 0], True),  # a float subclass: numpy converts it
        ([0, 0, 0, True], [0, 0, 1, 0], True),  # a bool among ints: int64
        ([np.float64(0), 0, 0, 1], [0, 0, 1, 0], True),  # a numpy scalar among them
        (FLOAT32_ONES, np.array([0, 0, 1.0, 0]), True),
        (FLOAT32_ONES, np.array([0, 0, 1.0, 0], np.float32), True),
    ],
)
def test_converted_inputs_give_the_ufuncs_result_and_error(q, p, taken):
    for args in ((q, p), (p, q)):
        assert (_core.direct_call(qk.multiply, *args) is not None) == taken
        try:
            expected = _core.multiply(*args)
        except (TypeError, ValueError) as error:
            with pytest.raises(type(error)):
                qk.multiply(*args)
            continue
        same(qk.multiply(*args), expected)
        if taken:
            same(_core.direct_call(qk.multiply, *args), expected)


def test_python_floats_are_weak_as_in_numpy():
    q = np.array([0.0, 0.6, 0.0, 0.8])
    p = np.array([0.6, 0.0, 0.0, 0.8])
    for args in ((q, p, 0.25), (q.tolist(), p, 0.25), (q.astype(np.float32), p.astype(np.float32), 0.25),
                 (q.astype(np.float32), p.astype(np.float32), 1e300), ([0, 0, 0, 1], [0, 0, 1, 0], 0.5)):
        with np.errstate(all="ignore"):
            expected = _core.slerp(*args)
            same(qk.slerp(*args), expected)
            direct = _core.direct_call(qk.slerp, *args)
            if direct is not None:
                same(direct, expected)
    assert _core.direct_call(qk.slerp, q, p, 0.25) is not None
    assert _core.direct_call(qk.slerp, q.astype(np.float32), p.astype(np.float32), 0.25).dtype == np.float32


#: Scalars for an input without core dimensions, and whether the direct path takes each
#: beside float32 and beside float64 arrays: numpy's own float scalars as 0-d arrays of
#: their type (a float64 one makes float32 arrays cast: numpy's), Python floats and ints
#: cast to the arrays' type where the cast is exact or only rounds.
SCALARS = [
    (0.25, True, True),
    (-0.0, True, True),
    (float("nan"), True, True),
    (float("inf"), True, True),
    (0.1, True, True),  # rounded to float32 as numpy rounds it
    (3.4e38, True, True),
    (1e300, False, True),  # overflows float32: numpy's warning
    (1e-40, False, True),  # a float32 subnormal: numpy's underflow
    (1.1754943508222875e-38, True, True),  # float32's smallest normal
    (1, True, True),
    (-3, True, True),
    (65535, True, True),
    (65536, True, True),
    (-32769, True, True),
    (2**24, True, True),
    (2**24 + 1, False, True),  # not a float32
    (2**53, False, True),
    (2**53 + 1, False, False),  # not a float64
    (2**80, False, False),
    (True, False, False),
    (np.float64(0.25), False, True),
    (np.float32(0.25), True, True),
    (np.float32("nan"), True, True),
    (np.float16(0.25), False, False),
    (np.int64(2), False, False),
]


#: Python scalars that numpy 1's value-based casting gives the float64 loop beside float32
#: arrays (a value beyond float32's smallest type: an int outside [-2^15, 2^16), a float
#: of 3.4e38 or more), where NEP 50 casts them to float32: on numpy 1 numpy takes them.
FLOAT64_BY_VALUE = {3.4e38, 65536, -32769, 2**24}


@pytest.mark.parametrize("scalar, with_float32, with_float64", SCALARS, ids=[repr(s[0]) for s in SCALARS])
def test_scalars_give_the_ufuncs_result(scalar, with_float32, with_float64, rng):
    if np.lib.NumpyVersion(np.__version__) < "2.0.0" and type(scalar) in (int, float) and scalar in FLOAT64_BY_VALUE:
        with_float32 = False
    q, p = sample_args(rng, "multiply", (3,))
    for dtype, taken in ((np.float32, with_float32), (np.float64, with_float64)):
        for name, args in (("slerp", (q.astype(dtype), p.astype(dtype), scalar)),
                           ("power", (q.astype(dtype), scalar)),
                           ("nlerp", (q[0].astype(dtype), p[0].astype(dtype), scalar))):
            f, ufunc = getattr(qk, name), getattr(_core, name)
            if np.lib.NumpyVersion(np.__version__) < "2.0.0" and scalar == 2**80:  # numpy 1: an object, refused
                assert not taken and _core.direct_call(f, *args) is None
                pytest.raises(TypeError, ufunc, *args)
                pytest.raises(TypeError, f, *args)
                continue
            direct = taken_and_agreeing(f, ufunc, args)
            # Where it takes the scalar, the call still goes to numpy when flags come up.
            assert direct == taken or (taken and raises_flags(ufunc, args)), (name, dtype)
            expected, expected_warnings = warned(lambda: ufunc(*args))
            result, bare_warnings = warned(lambda: f(*args))
            same(result, expected)
            assert [w[:2] for w in bare_warnings] == [w[:2] for w in expected_warnings], (name, dtype)


def test_a_scalar_where_a_core_is_expected_or_of_no_loop_goes_to_numpy(rng):
    q = sample_args(rng, "multiply", (2,))[0]
    for scalar in (0.5, np.float64(0.5), 2):
        assert _core.direct_call(qk.multiply, q, scalar) is None
        assert _core.direct_call(qk.power, scalar, 0.5) is None
    assert _core.direct_call(qk.power, q, np.longdouble(0.5)) is None
    if np.lib.NumpyVersion(np.__version__) < "2.0.0":  # by value: the float64 loop
        same(qk.power(q, np.longdouble(0.5)), _core.power(q, np.longdouble(0.5)))
        return
    with pytest.raises(TypeError, match="power"):
        qk.power(q, np.longdouble(0.5))


def test_a_float64_scalar_beside_float32_operands_is_numpys(rng):
    # numpy 2 (NEP 50) makes a float64 call of a float32 list or array and a numpy
    # float64 scalar; numpy 1 (value-based casting) a float32 one unless the value
    # overflows float32. Either way the call has numpy's dtype and bits.
    q32 = sample_args(rng, "multiply", (2,))[0].astype(np.float32)
    for q in (FLOAT32_ONES, [FLOAT32_ONES, FLOAT32_ONES], q32, q32[0]):
        for t in (np.float64(0.5), np.float64(1e300), np.float64("nan"), np.array(0.5)):
            with np.errstate(all="ignore"):
                same(qk.power(q, t), _core.power(q, t))
                same(qk.slerp(q, q32, t), _core.slerp(q, q32, t))
                same(qk.slerp(q, FLOAT32_ONES, t), _core.slerp(q, FLOAT32_ONES, t))
    # A Python scalar beside a float32 0-d operand and bool or int lists: numpy 1 reads
    # the Python scalar by type (float64 for 0.5, int64 for 1).
    flags = [False, False, False, True]
    for t in (np.float32(0.5), np.array(0.5, np.float32)):
        for spins in (1, 0.5):
            same(qk.slerp(flags, flags, t, spins=spins), _core.slerp_spins(flags, flags, t, spins))
    if np.lib.NumpyVersion(np.__version__) < "2.0.0":
        assert _core.direct_call(qk.power, FLOAT32_ONES, np.float64(0.5)) is None
    else:
        assert _core.direct_call(qk.power, FLOAT32_ONES, np.float64(0.5)).dtype == np.float64


def test_weak_scalars_beside_integer_lists_alone_go_to_numpy():
    # numpy chooses by the scalar's kind there: a Python float makes float64 of bool or
    # int8 operands, which alone would select the float32 loop.
    for q in ([[True, False, False, False]], [[1, 0, 0, 0]], np.array([[1, 0, 0, 0]], np.int8).tolist(), [1, 0, 0, 0],
              (1, 0, 0, 0)):
        for t in (0.5, 2):
            same(qk.power(q, t), _core.power(q, t))
    assert _core.direct_call(qk.power, [[True, False, False, False]], 0.5) is None
    assert _core.direct_call(qk.power, [1, 0, 0, 0], 0.5) is None  # a flat list of ints: int64 to numpy
    for q in ([1.0, 0, 0, 0], (1, 0.0, 0, 0)):  # a float among them: a float64 array
        same(_core.direct_call(qk.power, q, 0.5), _core.power(q, 0.5))
    q32 = np.array([[0.0, 0.6, 0.0, 0.8]], np.float32)
    assert taken_and_agreeing(qk.slerp, _core.slerp, (q32, [[True, False, False, False]], 0.5))


def signalling_nan(dtype):
    bits = {np.float32: np.uint32(0x7F800001), np.float64: np.uint64(0x7FF0000000000001)}[dtype]
    return np.frombuffer(bits.tobytes(), dtype)[0]


@pytest.mark.parametrize("scalar_type", [np.float32, np.float64])
@pytest.mark.parametrize("array_type", [np.float32, np.float64])
def test_a_signalling_nan_scalar_warns_as_in_numpy(scalar_type, array_type, rng):
    q = sample_args(rng, "multiply", (2,))[0].astype(array_type)
    t = signalling_nan(scalar_type)
    expected, expected_warnings = warned(lambda: _core.power(q, t))
    result, bare_warnings = warned(lambda: qk.power(q, t))
    same(result, expected)
    assert expected_warnings  # numpy's: "invalid value" in the cast or in the loop
    assert [w[:2] for w in bare_warnings] == [w[:2] for w in expected_warnings]
    with np.errstate(invalid="raise"), pytest.raises(FloatingPointError):
        qk.power(q, t)


@pytest.mark.parametrize("threads", [1, 2])
def test_a_flag_early_in_a_shared_call_is_reported(threads):
    # 1100 float32 quaternions: direct (under its size limit), and split over the pool
    # when it has threads, the overflowing product in the first of the calling thread's runs.
    a = np.tile(np.array([1, 0, 0, 0], np.float32), (1100, 1))
    a[0, 0] = 1e30
    before = qk.get_num_threads()
    qk.set_num_threads(threads)
    try:
        expected, expected_warnings = warned(lambda: _core.multiply(a, a))
        result, bare_warnings = warned(lambda: qk.multiply(a, a))
        assert expected_warnings and _core.direct_call(qk.multiply, a, a) is None
        same(result, expected)
        assert [w[:2] for w in bare_warnings] == [w[:2] for w in expected_warnings]
        with np.errstate(over="raise"), pytest.raises(FloatingPointError):
            qk.multiply(a, a)
    finally:
        qk.set_num_threads(before)


class Tagged(np.ndarray):
    pass


class Override:
    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        return ("overridden", ufunc.__name__)


def layouts(rng):
    """(label, q, p): multiply's operands in layouts the direct path leaves to numpy."""
    q = sample_args(rng, "multiply", (6,))[0]
    buffer = np.zeros(6 * 4 * 8 + 1, np.uint8)[1:]
    misaligned = buffer.view(np.float64).reshape(6, 4)
    misaligned[...] = q
    assert not misaligned.flags.aligned
    yield "strided", q[::2], q[1::2]
    yield "fortran", np.asfortranarray(q[:4, :4].T.copy().T), q[:4]
    yield "transposed core", np.ascontiguousarray(q.T).T, q
    yield "misaligned", misaligned, q
    yield "byte-swapped", q.astype(">f8"), q
    yield "mixed float dtypes", q.astype(np.float32), q
    yield "float16", q.astype(np.float16), q.astype(np.float16)
    yield "int64 array", np.ones((6, 4), np.int64), q
    yield "subclass", q.view(Tagged), q
    yield "matrix", np.asmatrix(q), np.asmatrix(q)
    yield "masked", np.ma.masked_array(q, mask=q > 1), q
    yield "partial broadcast", q[:2].reshape(2, 1, 4), q[:3].reshape(1, 3, 4)
    yield "incompatible", q[:2], q[:3]
    yield "empty", q[:0], q[:0]
    yield "empty against one", q[:0], q[:1]
    yield "numpy scalar row", np.float64(1.0), q
    yield "large", np.tile(q, (1000, 1)), np.tile(q, (1000, 1))


@pytest.mark.filterwarnings("ignore:the matrix subclass:PendingDeprecationWarning")
def test_what_it_does_not_take_goes_to_numpy_unchanged(rng):
    for label, q, p in layouts(rng):
        assert _core.direct_call(qk.multiply, q, p) is None, label
        try:
            expected = _core.multiply(q, p)
        except (ValueError, TypeError) as error:
            with pytest.raises(type(error)):
                qk.multiply(q, p)
            continue
        result = qk.multiply(q, p)
        assert type(result) is type(expected), label
        if isinstance(expected, np.ma.MaskedArray):
            assert np.array_equal(result.mask, expected.mask)
        same(np.asarray(result), np.asarray(expected))
    q = sample_args(rng, "multiply", (3,))[0]
    assert qk.multiply(Override(), q) == ("overridden", "multiply")
    assert qk.multiply(q, Override()) == ("overridden", "multiply")
    assert _core.direct_call(qk.multiply, q, Override()) is None


@pytest.mark.parametrize("name", FLOAT_LOOPS)
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_lengths_around_the_vector_give_the_ufuncs_result(name, dtype, rng):
    """A batch is computed in groups of 16 elements, the last ending at the batch's end
    over elements already computed; fewer than a short vector (16 float32 or 8 float64
    elements) are padded to one: every length across those edges, with one input a
    single element or not."""
    f, ufunc = getattr(qk, name), getattr(_core, name)
    for n in (1, 2, 7, 8, 9, 15, 16, 17, 24, 31, 33, 65, 100):
        args = [a.astype(dtype) for a in sample_args(rng, name, n)]
        for single in (None, 0, len(args) - 1):
            given = [a[:1] if i == single else a for i, a in enumerate(args)]
            if not taken_and_agreeing(f, ufunc, given):
                assert raises_flags(ufunc, given), (name, n, single)


@pytest.mark.parametrize("name", FLOAT_LOOPS)
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("n", [12, 40, 66, 257, 270])
def test_an_element_alone_has_its_bits_in_a_batch(name, dtype, n, rng):
    """A one-element call is a short block: padded and computed in its own vector, or,
    for a kernel whose fast formula has the same bits at any vector width (`any_width`)
    and an element on its fast path, computed by itself in scalar code. In a batch the same element
    shares its group of 16, or of a short vector, or the group that ends the batch (over
    elements already computed), or a padded short block after whole blocks (270 = 256 +
    14), or is the one element after them (257). Its bits are the same every way."""
    ufunc = getattr(_core, name)
    args = [a.astype(dtype) for a in sample_args(rng, name, n)]
    with np.errstate(all="ignore"):
        batch = ufunc(*args)
        alone = [ufunc(*(a[i : i + 1] for a in args)) for i in range(n)]
    outputs = batch if isinstance(batch, tuple) else (batch,)
    for k, output in enumerate(outputs):
        joined = np.concatenate([r[k] if isinstance(r, tuple) else r for r in alone])
        same(joined, output)


@pytest.mark.parametrize("name", FLOAT_LOOPS)
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_an_element_has_its_bits_beside_neighbours_off_the_fast_path(name, dtype, rng):
    """A group of 16 with any element off a kernel's fast path (t outside [0, 1], angles
    past a half turn, quaternions off unit norm, huge or NaN operands) is computed by the
    full kernel, which must give the fast formula's bits wherever that holds: a batch of
    groups each mixed with such neighbours, every element against itself alone."""
    n = 96
    args = [a.astype(dtype) for a in sample_args(rng, name, n)]
    huge = 1e30 if dtype == np.float64 else 1e15
    for group in range(n // 16):
        for k, factor in zip(rng.choice(16, 3, replace=False), (3.0, huge, np.nan)):
            for a in args:
                a[group * 16 + k] *= factor
    with np.errstate(all="ignore"):
        batch = getattr(_core, name)(*args)
        alone = [getattr(_core, name)(*(a[i : i + 1] for a in args)) for i in range(n)]
    outputs = batch if isinstance(batch, tuple) else (batch,)
    for k, output in enumerate(outputs):
        same(np.concatenate([r[k] if isinstance(r, tuple) else r for r in alone]), output)


@pytest.mark.parametrize("name", FLOAT_LOOPS)
@pytest.mark.parametrize("n", [20, 100, 270])
def test_out_an_input_where_the_last_group_starts_back_gives_the_result(name, n, rng):
    """The group ending a batch that is not whole vectors reads inputs of elements
    already computed: with out= one of those inputs, it must still read the inputs."""
    ufunc = getattr(_core, name)
    args = sample_args(rng, name, n)
    with np.errstate(all="ignore"):
        expected = ufunc(*args)
    expected = expected if isinstance(expected, tuple) else (expected,)
    pairs = [(i, k) for i, a in enumerate(args) for k, e in enumerate(expected) if a.shape == e.shape]
    for i, k in pairs:
        given = [a.copy() for a in args]
        out = tuple(given[i] if j == k else None for j in range(len(expected)))
        with np.errstate(all="ignore"):
            got = ufunc(*given, out=out)
        got = got if isinstance(got, tuple) else (got,)
        assert got[k] is given[i]
        np.testing.assert_array_equal(got[k], expected[k], err_msg=f"{name}: out= input {i}")


def flipping_track(rng, lead):
    """Unit quaternions along the first axis of shape `lead` + (4,), with random signs."""
    q = rng.standard_normal(lead + (4,))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return q * rng.choice([-1.0, 1.0], lead + (1,))


SEQUENCES = [a + b + c for a in "xyz" for b in "xyz" for c in "xyz" if a != b and b != c]


def euler_edge_quaternions(rng):
    """Random quaternions among the cube's rotations, single-axis turns (gimbal lock of
    the proper sequences), signed zeros, the zero quaternion and NaN."""
    h = np.sqrt(0.5)
    edges = [
        [0, 0, 0, 1], [1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, -1], [-0.0, 0, 0, 1],
        [0, -0.0, -0.0, -1], [0, 0, 0, 0], [-0.0, -0.0, -0.0, -0.0], [h, 0, 0, h], [0, h, 0, -h],
        [0.5, 0.5, 0.5, 0.5], [-0.5, 0.5, -0.5, 0.5], [h, h, 0, 0], [0, 0, h, h], [np.nan, 0, 0, 1],
    ]
    q = rng.standard_normal((40, 4))
    q[rng.choice(40, len(edges), replace=False)] = edges
    return q


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("seq", SEQUENCES + [s.upper() for s in SEQUENCES])
@pytest.mark.parametrize("direction", ["from_euler", "to_euler"])
def test_euler_alone_has_its_bits_in_a_batch(direction, seq, dtype, rng):
    """from_euler's and to_euler's ufuncs (one per sequence, behind one façade function
    each, so not among the entry points above): an element alone, a short block or one
    computed by itself, has the bits it has in a batch, at the edges of to_euler's
    quadrants and locks too."""
    inputs = rng.uniform(-3, 3, (40, 3)) if direction == "from_euler" else euler_edge_quaternions(rng)
    inputs = inputs.astype(dtype)
    f = getattr(qk, direction)
    batch = f(inputs, seq)
    alone = np.array([f(inputs[i], seq) for i in range(len(inputs))])
    same(alone, batch)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_pose_from_matrix_alone_has_its_bits_in_a_batch(dtype, rng):
    """pose_from_matrix, on rotation blocks and others: a pose alone, a short block,
    has the bits it has in a batch."""
    q, t = rng.normal(size=(40, 4)), rng.normal(size=(40, 3))
    m = qk.pose_to_matrix(q, t).astype(dtype)
    m[::5, :3, :3] *= 3.0  # off the fast path: not rotations
    batch = qk.pose_from_matrix(m)
    alone = [qk.pose_from_matrix(m[i]) for i in range(len(m))]
    for k in range(2):
        same(np.array([a[k] for a in alone]), batch[k])


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_make_continuous_runs_directly_on_one_sequence_alone(dtype, rng):
    """make_continuous's sequence axis is the first, the ufunc's the last but one: the
    two agree on a single (n, 4) sequence, which the direct path takes; on more axes
    the call is the function's, never the ufunc's."""
    for n in (1, 2, 9, 40):
        q = flipping_track(rng, (n,)).astype(dtype)
        expected = _core.make_continuous(q)
        same(_core.direct_call(qk.make_continuous, q), expected)
        same(qk.make_continuous(q), expected)
        same(qk.make_continuous(q.tolist()), _core.make_continuous(q.tolist()))
    q = flipping_track(rng, (5, 3)).astype(dtype)  # sequences along axis 0
    assert _core.direct_call(qk.make_continuous, q) is None
    along_first = _core.make_continuous(q, axes=[(0, -1), (0, -1)])
    assert not np.array_equal(along_first, _core.make_continuous(q))
    same(qk.make_continuous(q), along_first)
    same(qk.make_continuous(q, 1), _core.make_continuous(q))
    with pytest.raises(ValueError, match="make_continuous"):
        qk.make_continuous(q[0, 0])  # no sequence axis
    with pytest.raises(ValueError, match="make_continuous"):
        qk.make_continuous(q[:, 0, :3])


def test_dask_and_xarray_operands_go_through_numpy(rng):
    da = pytest.importorskip("dask.array")
    xr = pytest.importorskip("xarray")
    q, p = sample_args(rng, "multiply", (6,))
    lazy = da.from_array(q, chunks=3)
    assert _core.direct_call(qk.multiply, lazy, p) is None
    result = qk.multiply(lazy, p)
    assert isinstance(result, da.Array)
    same(result.compute(), _core.multiply(q, p))
    labelled = xr.DataArray(q, dims=("n", "component"))
    assert _core.direct_call(qk.multiply, labelled, p) is None
    try:
        expected = _core.multiply(labelled, p)
    except Exception as error:
        with pytest.raises(type(error)):
            qk.multiply(labelled, p)
    else:
        got = qk.multiply(labelled, p)
        assert type(got) is type(expected)
        same(np.asarray(got), np.asarray(expected))


def test_only_small_calls_run_directly_and_the_rest_as_numpy_runs_them(rng):
    q = sample_args(rng, "multiply", (4000,))[0]
    assert _core.direct_call(qk.multiply, q[:100], q[:100]) is not None
    assert _core.direct_call(qk.multiply, q, q) is None  # numpy's call, GIL released and threads
    same(qk.multiply(q, q), _core.multiply(q, q))


def sequence_args(rng, ufunc, n, lead):
    """Inputs of a ufunc with a named core length: that length `n`, sorted times for a
    track, positive weights, unit quaternions."""
    args = []
    for core in ufunc.signature.split("->")[0][1:-1].split("),("):
        shape = lead + tuple(n if d == "n" else int(d) for d in core.split(",") if d)
        value = rng.uniform(0.1, 1.0, shape)
        if shape[-1:] == (4,):
            value /= np.linalg.norm(value, axis=-1, keepdims=True)
        args.append(np.cumsum(value, axis=-1) if core == "n" and ufunc.__name__.startswith("track") else value)
    return args


@pytest.mark.parametrize("name", ["align_vectors", "integrate_path", "mean", "mean_pose", "track_slerp", "track_squad"])
def test_named_core_lengths_are_read_and_checked_as_numpy_does(name, rng):
    ufunc = getattr(_core, name)
    f = _core.entry_point_for(lambda *args: ufunc(*args), ufunc)  # an entry point over a sequence ufunc
    for n, lead in [(5, ()), (1, (3,)), (4, (2, 1))]:
        args = sequence_args(rng, ufunc, n, lead)
        with np.errstate(all="ignore"):
            expected = ufunc(*args)
            direct = _core.direct_call(f, *args)
        if direct is None:
            assert raises_flags(ufunc, args)
        else:
            same(direct, expected)
    if name.startswith("track"):
        return  # a track's keys are one per call: only their length is shared
    args = sequence_args(rng, ufunc, 5, (2,))
    args[-1] = args[-1][..., :-1]  # a length that disagrees
    with pytest.raises(ValueError):
        ufunc(*args)
    assert _core.direct_call(f, *args) is None
    with pytest.raises(ValueError):
        f(*args)


# ------------------------------------------------------------ floating-point flags

OVERFLOWS = np.array([0.0, 0.0, 0.0, 1000.0])  # exp overflows and then gives inf - inf


def warned(call):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = call()
    return result, [(str(w.message), w.category, w.filename, w.lineno) for w in caught]


@pytest.mark.parametrize("mode", ["ignore", "warn", "raise"])
@pytest.mark.parametrize("convert", [np.asarray, list, lambda a: a.astype(np.float32)])
def test_floating_point_flags_are_numpys_to_report(mode, convert):
    q = convert(OVERFLOWS)
    assert _core.direct_call(qk.exp, q) is None
    with np.errstate(all=mode):
        if mode == "raise":
            with pytest.raises(FloatingPointError) as raw:
                _core.exp(q)
            with pytest.raises(FloatingPointError) as bare:
                qk.exp(q)
            assert str(bare.value) == str(raw.value)
            return
        expected, raw_warnings = warned(lambda: _core.exp(q))  # the same line as the one below
        result, bare_warnings = warned(lambda: qk.exp(q))
    same(result, expected)
    assert [w[:3] for w in bare_warnings] == [w[:3] for w in raw_warnings]
    assert len(raw_warnings) == (2 if mode == "warn" else 0)
    assert all(w[2] == __file__ for w in bare_warnings)


def test_flags_raised_before_the_call_do_not_send_it_to_numpy(rng):
    with np.errstate(all="ignore"):
        np.float64(1e308) * 10  # leaves the overflow flag up
    q = sample_args(rng, "multiply", (2,))[0]
    assert _core.direct_call(qk.multiply, q, q) is not None


def test_a_user_errcall_runs_once():
    calls = []
    with np.errstate(over="call", invalid="ignore", call=lambda kind, flag: calls.append(kind)):
        same(qk.exp(OVERFLOWS), _core.exp(OVERFLOWS))
    assert calls == ["overflow", "overflow"]  # one each: the raw call and the bare call's numpy run


# ----------------------------------------------------------- references and memory


def test_no_reference_leaks(rng):
    q, v = sample_args(rng, "rotate", (3,))
    listed = q.tolist()
    single = q[:1].astype(np.float32)
    t = 0.5

    def calls(n):
        for _ in range(n):
            qk.rotate(q, v)
            qk.rotate(listed, v)
            qk.slerp(q, q, t)
            qk.norm(q[0])
            qk.to_axis_angle(q)
            _core.direct_call(qk.rotate, q, v)
            qk.make_continuous(q)
            qk.make_continuous(single)
            qk.make_continuous(listed)
            with np.errstate(all="ignore"):
                qk.exp(OVERFLOWS)
        gc.collect()
        kept = (q, v, listed, t, single, OVERFLOWS, qk.rotate, _core.rotate, qk.make_continuous, np.dtype("f8"), np.dtype("f4"))
        return [sys.getrefcount(a) for a in kept]

    assert calls(2000) == calls(10)


def test_memory_stays_flat_over_many_calls(rng):
    q, v = sample_args(rng, "rotate", (1,))
    listed = q.tolist()

    def run(n):
        for _ in range(n):
            qk.rotate(q, v)
            qk.multiply(listed, q)
            qk.to_axis_angle(q)
            qk.make_continuous(q)

    run(1000)
    gc.collect()
    tracemalloc.start()
    try:
        run(1000)
        gc.collect()
        before = tracemalloc.get_traced_memory()[0]
        run(100_000)
        gc.collect()
        after = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert after - before < 16 << 10


# Façade functions with checks of their own, which then run their ufunc through
# _dispatch.call (their entry points run the function on a keyword):
# (function, its ufunc, arguments of one small call).
_AXES = np.array([[2.0, 0, 0], [0, 1, 0], [1, 0, 1]])
_POSE = np.eye(4)
_POSE[:3, 3] = [1.0, -2.0, 0.5]
CHECKED_CALLS = {
    "from_davenport": (lambda *a, **k: qk.from_davenport(*a, degrees=False, **k), _core.from_davenport_extrinsic, ([0.1, 0.2, 0.3], _AXES)),
    "to_davenport": (lambda *a, **k: qk.to_davenport(*a, "intrinsic", degrees=False, **k), _core.to_davenport_intrinsic,
                     (np.array([0.1, -0.2, 0.3, 0.9]), _AXES)),
    "pose_from_matrix": (lambda *a, **k: qk.pose_from_matrix(*a, **k), _core.pose_from_matrix, (_POSE,)),
}


@pytest.mark.parametrize("case", CHECKED_CALLS)
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_a_facades_own_ufunc_call_takes_the_direct_path(case, dtype):
    """After its own checks a façade calls its ufunc through _dispatch.call, which gives
    a call of the ufunc's inputs alone to the direct path first: taken on small float
    arrays, and the ufunc's result in every respect (numpy's dispatch)."""
    from quatkit import _dispatch

    function, ufunc, args = CHECKED_CALLS[case]
    args = tuple(np.asarray(a, dtype) for a in args)
    with np.errstate(all="ignore"):
        expected = ufunc(*args)
    same(function(*args), expected)
    direct = _core.direct_call(_dispatch._DIRECT_FIRST.get(ufunc) or _dispatch._direct_first(ufunc), *args)
    assert direct is not None, "the direct path declined"
    same(direct, expected)
    # with a keyword (out=) the call is the ufunc's own
    expected = expected if isinstance(expected, tuple) else (expected,)
    outs = tuple(np.empty_like(e) for e in expected)
    got = function(*args, out=outs)
    assert all(g is o for g, o in zip(got if isinstance(got, tuple) else (got,), outs))
    for o, e in zip(outs, expected):
        same(o, e)
