"""numpy gufunc semantics of every quatkit function beyond the contract files' own:
the raw ufuncs and their signatures, the façade's pass-through and keyword arguments,
unusual strides, axes=, and the small helpers (identity, version).

Results computed through unusual memory layouts are compared with the same call on
contiguous copies (the machinery must not change a single value); the math itself is
checked against independent references in the other test modules."""

from __future__ import annotations

import re

import numpy as np
import pytest

import quatkit as qk
import quatkit._core as core
from conftest import (
    DTYPES,
    FUNCTIONS,
    IDENTITY,
    NOT_ARRAY_FUNCTIONS,
    OUTPUTS,
    REGISTRY,
    SIGNATURES,
    assert_same_results,
    call,
    is_index,
    quats,
    sample_args,
    unit_quats,
    valid_args,
    vectors,
)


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
    # (an index argument, conftest.INDICES, is npy_intp in both)
    ins = [np.dtype(np.intp).char if is_index(REGISTRY[name], i) else "{}" for i in range(uf.nin)]
    f, d = ("".join(ins).format(*c * uf.nin) + "->" + c * uf.nout for c in "fd")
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
    assert_same_results(REGISTRY[name](*args), getattr(qk.ufuncs, name)(*args))


def test_the_registry_has_a_row_for_every_public_function():
    # Every sweep runs over REGISTRY: a public name with no row there (and no named
    # reason in NOT_ARRAY_FUNCTIONS) would go unswept.
    rows = {row.name for row in REGISTRY.values()}
    assert set(qk.__all__) - NOT_ARRAY_FUNCTIONS == rows
    assert not rows & NOT_ARRAY_FUNCTIONS


def test_core_argument_names_match_the_facade():
    for name, arguments in SIGNATURES.items():
        assert tuple(core.ARGUMENTS[name]) == tuple(arguments), name


@pytest.mark.parametrize("key", list(REGISTRY))
def test_facade_accepts_keyword_arguments(key, rng):
    row = REGISTRY[key]
    args = valid_args(rng, row, (3,))
    kwargs = dict(zip(row.arguments, args))
    assert_same_results(call(row.name, **kwargs, **row.options), row(*args))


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


@pytest.mark.parametrize("key", list(REGISTRY))
def test_unusual_strides_give_the_same_values(key, rng, dtype):
    row = REGISTRY[key]
    args = valid_args(rng, row, (11,), dtype)
    expected = row(*args)
    for i, a in enumerate(args):
        for label, view in layouts(a):
            assert np.array_equal(view, a)
            got = row(*args[:i], view, *args[i + 1 :])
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
