"""numpy gufunc semantics of every quatkit function: loops and dtypes, broadcasting,
out= (and aliasing), strides, empty batches, axes=, and the small helpers.

Results computed through unusual memory layouts are compared with the same call on
contiguous copies (the machinery must not change a single value); the math itself is
checked against independent references in the other test modules.
"""

from __future__ import annotations

import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatkit as qk
import quatkit._core as core
import reference as ref
from conftest import (
    DTYPES,
    FUNCTIONS,
    IDENTITY,
    NOT_ARRAY_FUNCTIONS,
    OUTPUTS,
    REGISTRY,
    SIGNATURES,
    assert_close,
    quats,
    sample_args,
    unit_quats,
    vectors,
)


def call(name, *args, **kwargs):
    return getattr(qk, name)(*args, **kwargs)


def as_tuple(result):
    return result if isinstance(result, tuple) else (result,)


def assert_same_results(a, b, dtype=np.float64):
    """Equal up to a couple of rounding errors (a fast path may reorder nothing else)."""
    a, b = as_tuple(a), as_tuple(b)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        x, y = np.asarray(x), np.asarray(y)
        assert x.shape == y.shape and x.dtype == y.dtype
        e = np.finfo(dtype).eps
        np.testing.assert_allclose(x, y, rtol=4 * e, atol=4 * e)


# ------------------------------------------------------------ the raw ufuncs


def signature_of(name):
    ins = ",".join("(" + ",".join(map(str, c)) + ")" for c in SIGNATURES[name].values())
    outs = ",".join("(" + ",".join(map(str, c)) + ")" for c in OUTPUTS[name])
    return f"{ins}->{outs}"


@pytest.mark.parametrize("name", FUNCTIONS)
def test_raw_ufunc_signature_and_loops(name):
    uf = getattr(qk.ufuncs, name)
    assert isinstance(uf, np.ufunc)
    assert uf.__name__ == name
    assert uf.signature == signature_of(name)
    assert uf.nin == len(SIGNATURES[name]) and uf.nout == len(OUTPUTS[name])
    # float32 loop first, then float64 (so numpy's casting rules pick the loop as for np.sin)
    f, d = "f" * uf.nin + "->" + "f" * uf.nout, "d" * uf.nin + "->" + "d" * uf.nout
    assert uf.types == [f, d]


def test_ufuncs_module_lists_every_function():
    public = {n for n in dir(qk.ufuncs) if isinstance(getattr(qk.ufuncs, n), np.ufunc)}
    assert public >= set(FUNCTIONS)
    assert set(qk.ufuncs.__all__) == public


@pytest.mark.parametrize("name", FUNCTIONS)
def test_facade_function_exists_and_passes_through(name, rng):
    func = getattr(qk, name)
    assert callable(func) and func.__doc__
    assert name in qk.__all__
    args = sample_args(rng, name, (3, 2))
    assert_same_results(func(*args), getattr(qk.ufuncs, name)(*args))


def test_the_registry_has_a_row_for_every_public_function():
    # Every sweep runs over REGISTRY: a public name with no row there (and no named
    # reason in NOT_ARRAY_FUNCTIONS) would go unswept.
    rows = {row.name for row in REGISTRY.values()}
    assert set(qk.__all__) - NOT_ARRAY_FUNCTIONS == rows
    assert not rows & NOT_ARRAY_FUNCTIONS


def test_core_argument_names_match_the_facade():
    for name, arguments in SIGNATURES.items():
        assert tuple(core.ARGUMENTS[name]) == tuple(arguments), name


@pytest.mark.parametrize("name", FUNCTIONS)
def test_facade_accepts_keyword_arguments(name, rng):
    args = sample_args(rng, name, 3)
    kwargs = dict(zip(SIGNATURES[name], args))
    assert_same_results(call(name, **kwargs), call(name, *args))


# ----------------------------------------------------------------- dtypes


def integer_args(name, dtype):
    """Small non-negative values representable in every integer dtype and bool."""
    values = {
        "m": np.eye(3)[[1, 2, 0]],
        "v": [1, 0, 1],
        "translation": [0, 1, 1],
        "axis": [0, 1, 1],
        "r": [1, 0, 0],
        "t": 1,
        "angle": 1,
    }
    args = []
    for arg, c in SIGNATURES[name].items():
        if arg in values:
            args.append(np.array(values[arg]).astype(dtype))
        else:
            args.append(np.array([1, 0, 1, 1]).astype(dtype))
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
@pytest.mark.parametrize("name", FUNCTIONS)
def test_loop_selection_follows_numpy_casting(name, in_dtype, loop_dtype):
    args = integer_args(name, in_dtype)
    got = as_tuple(call(name, *args))
    expected = as_tuple(call(name, *(a.astype(loop_dtype) for a in args)))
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


# ----------------------------------------------------------- broadcasting


BROADCASTS = [
    ("multiply", [(5, 1), (3,)], (5, 3)),
    ("multiply", [(), (7,)], (7,)),
    ("multiply", [(2, 1, 3), (1, 6, 1)], (2, 6, 3)),
    ("multiply", [(), ()], ()),
    ("dot", [(5, 1), (3,)], (5, 3)),
    ("similarity", [(4, 1), (1, 2)], (4, 2)),
    ("angular_distance", [(), (2, 3)], (2, 3)),
    ("rotate", [(5, 1), (3,)], (5, 3)),
    ("rotate", [(), (4, 2)], (4, 2)),
    ("rotate", [(6,), ()], (6,)),
    ("power", [(6,), (2, 1)], (2, 6)),
    ("power", [(), (5,)], (5,)),
    ("from_axis_angle", [(), (5,)], (5,)),
    ("from_axis_angle", [(2, 1), (4,)], (2, 4)),
]


@pytest.mark.parametrize("name, loops, expected", BROADCASTS)
def test_broadcasting_leading_shapes(name, loops, expected, rng, dtype):
    args = [a.astype(dtype) for a in (sample_args(rng, name, s)[i] for i, s in enumerate(loops))]
    got = as_tuple(call(name, *args))
    for g, out_core in zip(got, OUTPUTS[name]):
        assert g.shape == expected + out_core and g.dtype == dtype
    # Element by element: the same as calling on explicitly broadcast copies.
    cores = list(SIGNATURES[name].values())
    full = [np.ascontiguousarray(np.broadcast_to(a, expected + c)) for a, c in zip(args, cores)]
    assert_same_results(call(name, *full), got, dtype)


MULTI_INPUT = [name for name in FUNCTIONS if len(SIGNATURES[name]) > 1]


@pytest.mark.parametrize("name", MULTI_INPUT)
def test_operands_broadcast_over_many_blocks_give_the_same_bits(name, rng, dtype):
    # Some operands with a zero stride over up to 1000 elements (one vector, a chunk and
    # one more, blocks and a short last one): their rows are replicated and transposed
    # once a block, not per chunk, and every element must come out bit for bit as from
    # contiguous copies.
    cores = list(SIGNATURES[name].values())
    count = len(cores)
    for n in (16, 65, 257, 1000):
        for subset in range(1, 2**count - 1):
            args = [a.astype(dtype) for a in sample_args(rng, name, n)]
            args = [a[0] if subset >> i & 1 else a for i, a in enumerate(args)]
            full = [np.ascontiguousarray(np.broadcast_to(a, (n,) + c)) for a, c in zip(args, cores)]
            for g, e in zip(as_tuple(call(name, *args)), as_tuple(call(name, *full))):
                np.testing.assert_array_equal(g, e)


def test_broadcast_against_reference(rng):
    p, q = quats(rng, (5, 1)), quats(rng, 3)
    got = qk.multiply(p, q)
    assert got.shape == (5, 3, 4)
    assert_close(got, ref.multiply(p, q), scale=10)


# ------------------------------------------------------------------- out=


@pytest.mark.parametrize("name", FUNCTIONS)
def test_out_is_filled_and_returned(name, rng, dtype):
    args = [a.astype(dtype) for a in sample_args(rng, name, (2, 3))]
    expected = as_tuple(call(name, *args))
    outs = tuple(np.full(e.shape, np.nan, dtype) for e in expected)
    result = call(name, *args, out=outs if len(outs) > 1 else outs[0])
    for r, o in zip(as_tuple(result), outs):
        assert r is o
    assert_same_results(outs, expected, dtype)


@pytest.mark.parametrize(
    "name, index",
    [
        ("multiply", 0),
        ("multiply", 1),
        ("conjugate", 0),
        ("inverse", 0),
        ("normalize", 0),
        ("canonical", 0),
        ("exp", 0),
        ("log", 0),
        ("power", 0),
        ("rotate", 1),
        ("to_rotvec", None),
    ],
)
def test_out_aliasing_an_input(name, index, rng, dtype):
    args = [a.astype(dtype) for a in sample_args(rng, name, 10)]
    expected = call(name, *(a.copy() for a in args))
    if index is None:  # to_rotvec: (4)->(3) writes into a view of its own input
        buf = args[0]
        out = buf[:, :3]
    else:
        out = args[index]
    result = call(name, *args, out=out)
    assert result is out
    assert_same_results(out, expected, dtype)


def test_multiply_out_aliasing_both_inputs(rng, dtype):
    q = quats(rng, 10).astype(dtype)
    expected = ref.multiply(q, q)
    qk.multiply(q, q, out=q)
    assert_close(q, expected, dtype, scale=10)


def test_out_partially_overlapping_input(rng):
    # out overlaps the input shifted by one element: numpy must buffer, not race.
    a = quats(rng, 12)
    p, q = a[:-1].copy(), a[1:].copy()
    expected = ref.multiply(p, q)
    qk.multiply(a[:-1], a[1:], out=a[1:])
    assert_close(a[1:], expected, scale=10)


def test_out_with_lower_precision(rng):
    q, v = quats(rng, 6), vectors(rng, 6)
    out = np.empty((6, 3), np.float32)
    qk.rotate(q, v, out=out)
    assert_close(out, ref.rotate(q, v), np.float32, scale=5)


def test_to_axis_angle_out_pair(rng):
    q = quats(rng, 8)
    axis, angle = np.empty((8, 3)), np.empty(8)
    a, t = qk.to_axis_angle(q, out=(axis, angle))
    assert a is axis and t is angle
    ra, rt = ref.to_axis_angle(q)
    assert_close(axis, ra)
    assert_close(angle, rt)


@pytest.mark.parametrize("name", ["to_matrix", "rotate", "multiply", "norm"])
def test_non_contiguous_out(name, rng, dtype):
    args = [a.astype(dtype) for a in sample_args(rng, name, 7)]
    expected = call(name, *args)
    big = np.full((14,) + expected.shape[1:] + (2,), np.nan, dtype)
    out = big[::2, ..., 1]  # strided along the loop and the core axes
    call(name, *args, out=out)
    assert_same_results(out, expected, dtype)
    assert np.isnan(big[1::2]).all() and np.isnan(big[..., 0]).all()  # nothing else written


def test_fortran_order_out(rng):
    q = quats(rng, 9)
    out = np.empty((9, 3, 3), order="F")
    qk.to_matrix(q, out=out)
    assert_same_results(out, qk.to_matrix(q))


# --------------------------------------------------------------- strides


def layouts(a):
    """Views of (copies of) ``a`` with unusual strides, each equal in value to ``a``."""
    yield "reversed", np.ascontiguousarray(a[::-1])[::-1]
    big = np.repeat(a, 3, axis=0)
    yield "every_third", big[::3]
    yield "fortran", np.asfortranarray(a)
    if a.ndim >= 2:
        rev_core = np.ascontiguousarray(a[..., ::-1])
        yield "reversed_core", rev_core[..., ::-1]
        padded = np.zeros(a.shape[:-1] + (a.shape[-1] + 3,), a.dtype)
        padded[..., 1 : a.shape[-1] + 1] = a
        yield "padded_rows", padded[..., 1 : a.shape[-1] + 1]
        wide = np.zeros(a.shape + (2,), a.dtype)
        wide[..., 1] = a
        yield "strided_core", wide[..., 1]


@pytest.mark.parametrize("name", FUNCTIONS)
def test_unusual_strides_give_the_same_values(name, rng, dtype):
    args = [a.astype(dtype) for a in sample_args(rng, name, 11)]
    expected = call(name, *args)
    for i, a in enumerate(args):
        for label, view in layouts(a):
            assert np.array_equal(view, a)
            got = call(name, *args[:i], view, *args[i + 1 :])
            assert_same_results(got, expected, dtype)


def test_zero_strides(rng, dtype):
    # One quaternion broadcast over a batch by a zero stride, and a zero stride inside
    # the core dimension (all four components read from one number).
    q1 = unit_quats(rng, 1).astype(dtype)
    v = vectors(rng, 20).astype(dtype)
    q = np.broadcast_to(q1, (20, 4))
    assert q.strides[0] == 0
    assert_same_results(qk.rotate(q, v), qk.rotate(np.ascontiguousarray(q), v), dtype)
    half = np.broadcast_to(np.asarray(0.5, dtype), (20, 4))
    assert half.strides == (0, 0)
    assert_same_results(qk.normalize(half), qk.normalize(np.full((20, 4), 0.5, dtype)), dtype)
    m = np.broadcast_to(np.eye(3, dtype=dtype), (5, 3, 3))
    assert_same_results(qk.from_matrix(m), qk.from_matrix(np.ascontiguousarray(m)), dtype)


def test_transposed_batch(rng):
    q = quats(rng, (6, 5))
    qt = np.ascontiguousarray(q.transpose(1, 0, 2)).transpose(1, 0, 2)  # loop axes swapped in memory
    assert_same_results(qk.to_matrix(qt), qk.to_matrix(q))
    assert_same_results(qk.multiply(qt, q[::-1]), qk.multiply(q, q[::-1].copy()))


def test_large_batch_matches_small_batches(rng):
    # Big enough to take any threaded / fast path; every chunk must agree with a small call.
    q, v = quats(rng, 100_003), vectors(rng, 100_003)
    got = qk.rotate(q, v)
    for start in (0, 4096, 50_000, 100_000):
        assert_same_results(got[start : start + 3], qk.rotate(q[start : start + 3], v[start : start + 3]))


# ---------------------------------------------------------- empty batches


@pytest.mark.parametrize("name", FUNCTIONS)
@pytest.mark.parametrize("lead", [(0,), (2, 0), (0, 3)])
def test_empty_batches(name, lead, rng, dtype):
    args = [a.astype(dtype) for a in sample_args(rng, name, lead)]
    got = as_tuple(call(name, *args))
    assert len(got) == len(OUTPUTS[name])
    for g, c in zip(got, OUTPUTS[name]):
        assert g.shape == lead + c and g.dtype == dtype


def test_empty_broadcasts_against_one(rng):
    assert qk.multiply(np.empty((0, 4)), quats(rng, 1)).shape == (0, 4)
    assert qk.rotate(quats(rng, (1,)), np.empty((0, 3))).shape == (0, 3)


# ------------------------------------------------------------------ axes=


def test_axes_quaternion_along_axis_0(rng, dtype):
    q = quats(rng, 5).astype(dtype)
    qt = np.ascontiguousarray(q.T)  # shape (4, 5): the quaternion axis first
    got = qk.normalize(qt, axes=[(0,), (0,)])
    assert got.shape == (4, 5)
    assert_same_results(got, qk.normalize(q).T.copy(), dtype)
    got = qk.norm(qt, axes=[(0,), ()])
    assert got.shape == (5,)
    assert_same_results(got, qk.norm(q), dtype)


def test_axes_rotate_and_matrix(rng, dtype):
    q, v = quats(rng, 6).astype(dtype), vectors(rng, 6).astype(dtype)
    got = qk.rotate(q.T, v.T, axes=[(0,), (0,), (0,)])
    assert got.shape == (3, 6)
    assert_same_results(got, np.ascontiguousarray(qk.rotate(q, v).T), dtype)
    m = qk.to_matrix(q.T, axes=[(0,), (0, 1)])
    assert m.shape == (3, 3, 6)
    assert_same_results(m, np.ascontiguousarray(np.moveaxis(qk.to_matrix(q), 0, -1)), dtype)
    back = qk.from_matrix(m, axes=[(0, 1), (0,)])
    assert back.shape == (4, 6)
    assert_same_results(back, np.ascontiguousarray(qk.from_matrix(qk.to_matrix(q)).T), dtype)


def test_axes_middle_axis(rng):
    q = quats(rng, (2, 3))
    q_mid = np.ascontiguousarray(np.moveaxis(q, -1, 1))  # (2, 4, 3)
    got = qk.conjugate(q_mid, axes=[(1,), (1,)])
    assert got.shape == (2, 4, 3)
    assert_same_results(np.moveaxis(got, 1, -1).copy(), qk.conjugate(q))


def test_axes_two_outputs(rng):
    q = quats(rng, 5)
    axis, angle = qk.to_axis_angle(q.T, axes=[(0,), (0,), ()])
    assert axis.shape == (3, 5) and angle.shape == (5,)
    ea, et = qk.to_axis_angle(q)
    assert_same_results(axis, ea.T.copy())
    assert_same_results(angle, et)


# ----------------------------------------------------- identity, version


@pytest.mark.parametrize("shape", [(), (1,), (3,), (2, 5), (0,)])
@pytest.mark.parametrize("dtype_", DTYPES)
def test_identity(shape, dtype_):
    e = qk.identity(shape, dtype=dtype_)
    assert e.shape == shape + (4,) and e.dtype == dtype_
    np.testing.assert_array_equal(e, np.broadcast_to(IDENTITY, shape + (4,)))
    e[...] = 0  # a fresh, writable array
    np.testing.assert_array_equal(qk.identity(shape, dtype=dtype_), np.broadcast_to(IDENTITY, shape + (4,)))


def test_identity_defaults_and_int_shape(rng):
    e = qk.identity()
    assert e.shape == (4,) and e.dtype == np.float64
    np.testing.assert_array_equal(e, IDENTITY)
    assert qk.identity(3).shape == (3, 4)
    v = vectors(rng, 3)
    np.testing.assert_array_equal(qk.rotate(qk.identity(3), v), v)


def test_version():
    assert isinstance(qk.__version__, str)
    assert re.fullmatch(r"\d+\.\d+(\.\d+)?([.\-+].*)?", qk.__version__)


# -------------------------------------------------------------------- NaN


def _with_nan_row(name, rng, dtype, index):
    args = [a.astype(dtype) for a in sample_args(rng, name, 3)]
    clean = as_tuple(call(name, *args))
    args[index][1] = np.nan
    return args, clean


@pytest.mark.parametrize("name", FUNCTIONS)
def test_nan_in_nan_out(name, rng, dtype):
    # An all-NaN argument poisons every output component of its row; the other rows of
    # the batch are unaffected. (Values only: the warning is the next test's business.)
    for index in range(len(SIGNATURES[name])):
        args, clean = _with_nan_row(name, rng, dtype, index)
        with np.errstate(all="ignore"):
            got = as_tuple(call(name, *args))
        for g, c in zip(got, clean):
            assert np.isnan(g[1]).all(), (name, index, g[1])
            assert_same_results(g[[0, 2]], c[[0, 2]], dtype)


@pytest.mark.parametrize("name", FUNCTIONS)
def test_nan_input_raises_no_warning(name, rng, dtype):
    # NaN in -> NaN out quietly, as for np.sin(np.nan): numpy's default errstate turns a
    # floating-point "invalid" flag into a RuntimeWarning (an error under this suite's
    # filterwarnings), so the kernels must not raise it for quiet NaN input.
    for index in range(len(SIGNATURES[name])):
        args, _ = _with_nan_row(name, rng, dtype, index)
        call(name, *args)


@pytest.mark.parametrize("name", ["multiply", "rotate", "to_matrix", "normalize", "to_rotvec", "from_matrix"])
def test_single_nan_component_propagates(name, rng):
    args = sample_args(rng, name, 4)
    args[0].reshape(4, -1)[:, 0] = np.nan  # first component of the first argument only
    with np.errstate(all="ignore"):
        got = as_tuple(call(name, *args))
    for g in got:
        assert np.isnan(g.reshape(4, -1)).any(axis=-1).all()


# ------------------------------------- large batches: threads, SIMD, streaming


LARGE = 300_000


@pytest.mark.parametrize("name", ["multiply", "rotate", "to_matrix", "normalize", "from_matrix", "to_axis_angle"])
def test_large_batch_matches_reference(name):
    rng = np.random.default_rng(7)
    args = sample_args(rng, name, LARGE)
    got = as_tuple(call(name, *args))
    rows = np.r_[0:5, rng.integers(0, LARGE, 200), LARGE - 5 : LARGE]  # start, middle, tail
    if name == "from_matrix":  # no NumPy reference: SciPy's, on the w >= 0 sheet
        expected = (Rotation.from_matrix(args[0][rows]).as_quat(canonical=True),)
    else:
        expected = as_tuple(getattr(ref, name)(*(a[rows] for a in args)))
    for g, e in zip(got, expected):
        assert_close(g[rows], e, scale=10)


def test_large_strided_and_broadcast_batches(rng):
    q1 = unit_quats(rng, 1)
    v = vectors(rng, 2 * LARGE)[::2]  # strided input
    got = qk.rotate(q1, v)  # one pose for the whole cloud
    assert_close(got, ref.rotate(q1, v), scale=5)
    q = np.broadcast_to(q1, (LARGE, 4))  # zero stride
    assert_same_results(qk.rotate(q, v), got)


def test_floating_point_flags_from_every_part_of_a_large_batch(rng):
    # A zero quaternion at the very end of a batch large enough to be split over
    # threads: the flag raised on a worker must still reach numpy.
    q = quats(rng, LARGE)
    for row in (0, LARGE // 2, LARGE - 1):
        q_row = q.copy()
        q_row[row] = 0.0
        with pytest.warns(RuntimeWarning, match="invalid value|divide by zero"):
            got = qk.normalize(q_row)
        assert np.isnan(got[row]).all()
        with np.errstate(all="raise"), pytest.raises(FloatingPointError):
            qk.normalize(q_row)
    with np.errstate(all="raise"):  # and no flag at all without a zero
        qk.normalize(q)


def test_large_output_misaligned_for_streaming_stores(rng):
    # > 16 MB of output (the streaming-store path) into an out= that is 8- but not
    # 16-byte aligned, and into an out with a leading offset.
    n = 800_000
    q, v = unit_quats(rng, 1), vectors(rng, n)
    buf = np.empty(3 * n + 1)
    out = buf[1:].reshape(n, 3)
    assert out.ctypes.data % 16 == 8
    qk.rotate(q, v, out=out)
    rows = np.r_[0:3, rng.integers(0, n, 100), n - 3 : n]
    assert_close(out[rows], ref.rotate(q, v[rows]), scale=5)
    assert_same_results(out, qk.rotate(q, v))


def test_unaligned_inputs(rng):
    q = quats(rng, 50)
    raw = bytearray(q.nbytes + 1)
    unaligned = np.frombuffer(raw, dtype=np.float64, offset=1, count=q.size).reshape(q.shape)
    unaligned[...] = q
    assert not unaligned.flags.aligned
    assert_same_results(qk.to_matrix(unaligned), qk.to_matrix(q))
    assert_same_results(qk.multiply(unaligned, q), qk.multiply(q, q))


def test_concurrent_calls_from_python_threads(rng):
    from concurrent.futures import ThreadPoolExecutor

    qs = [quats(rng, LARGE // 2) for _ in range(4)]
    vs = [vectors(rng, LARGE // 2) for _ in range(4)]
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(qk.rotate, qs, vs))
    for q, v, got in zip(qs, vs, results):
        assert_same_results(got, qk.rotate(q, v))
        assert_close(got[:100], ref.rotate(q[:100], v[:100]), scale=5)


STREAMED = ["conjugate", "normalize", "to_matrix", "from_matrix", "to_rotvec", "to_axis_angle", "from_axis_angle", "rotate"]


@pytest.mark.parametrize("name", STREAMED)
def test_a_streamed_call_gives_the_bits_of_small_ones(name, rng):
    # Above 16 MiB of output a call writes with streaming stores, drained chunk by chunk
    # while the next one computes, and rechecked blocks (a NaN, a zero, an infinity
    # among ordinary rows) are streamed again: the bits must be those of the same rows
    # computed in pieces too small to stream, whatever block the special rows land in.
    n = 700_003
    args = [np.ascontiguousarray(a) for a in sample_args(rng, name, n)]
    with np.errstate(all="ignore"):
        for a in args:
            if a.ndim and a.shape[0] == n:
                a[[5, 256 * 700 + 1, n - 2]] = np.nan
                a[[17, 256 * 1000]] = 0
                a[[300_000]] = np.inf
        whole = as_tuple(call(name, *args))
        assert sum(x.nbytes for x in whole) > 16 << 20
        pieces = [as_tuple(call(name, *(a[i : i + 50_000] for a in args))) for i in range(0, n, 50_000)]
    for k, got in enumerate(whole):
        np.testing.assert_array_equal(got, np.concatenate([p[k] for p in pieces]))


@pytest.mark.parametrize("name", ["exp", "inverse", "normalize", "log", "conjugate"])
def test_a_streamed_call_in_place_keeps_its_inputs_for_the_recheck(name, rng):
    # out= the input, above 16 MiB: rows are streamed as they are computed, except
    # over this block's own inputs, which the later chunks and the recheck of a
    # flagged element still read. An overflowing exp and a subnormal inverse raise
    # flags, so their blocks are rechecked from the inputs.
    q = quats(rng, 700_003) * 0.1
    q[5] = [0.1, 0.2, 0.3, 1000.0]
    q[300] = [1e-320, 0.0, 0.0, 1.0]
    q[256 * 900 + 3] = 0.0
    with np.errstate(all="ignore"):
        expected = call(name, q)
        in_place = q.copy()
        assert call(name, in_place, out=in_place) is in_place
    np.testing.assert_array_equal(in_place, expected)
