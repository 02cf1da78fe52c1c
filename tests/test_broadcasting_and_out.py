"""The broadcasting and ``out=`` contract of every public function: leading shapes
broadcast as numpy's, operands broadcast by zero strides give the bits of contiguous
copies, and ``out=`` (aliasing an input, overlapping it, strided, Fortran-ordered, of
a lower precision) is filled and returned, or (read-only, or the call failing) refused
and left untouched."""

from __future__ import annotations

import numpy as np
import pytest

import quatkit as qk
import reference as ref
from conftest import (
    OUTPUTS,
    REGISTRY,
    SIGNATURES,
    as_tuple,
    assert_close,
    assert_same_results,
    assert_untouched,
    batched,
    call,
    concrete,
    filled,
    is_index,
    one_or_tuple,
    overlapping_layouts,
    quats,
    sample_args,
    sentinel_outs,
    valid_args,
    vectors,
    with_arg,
)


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


#: Rows with two or more batched arguments (the others are one value for the call).
MULTI_INPUT = [key for key, row in REGISTRY.items() if len(batched(row)) > 1]


@pytest.mark.parametrize("key", MULTI_INPUT)
def test_operands_broadcast_over_many_blocks_give_the_same_bits(key, rng, dtype):
    # Some operands with a zero stride over up to 1000 elements (one vector, a chunk and
    # one more, blocks and a short last one): their rows are replicated and transposed
    # once a block, not per chunk, and every element must come out bit for bit as from
    # contiguous copies.
    row = REGISTRY[key]
    cores = [concrete(c) for c in row.arguments.values()]
    indices = batched(row)
    for n in (16, 65, 257, 1000):
        for subset in range(1, 2 ** len(indices) - 1):
            args = valid_args(rng, row, (n,), dtype)
            picked = {i for bit, i in enumerate(indices) if subset >> bit & 1}
            args = [a[0] if i in picked else a for i, a in enumerate(args)]
            full = [
                np.ascontiguousarray(np.broadcast_to(a, (n,) + c)) if i in indices else a
                for i, (a, c) in enumerate(zip(args, cores))
            ]
            for g, e in zip(as_tuple(row(*args)), as_tuple(row(*full))):
                np.testing.assert_array_equal(g, e)


def test_broadcast_against_reference(rng):
    p, q = quats(rng, (5, 1)), quats(rng, 3)
    got = qk.multiply(p, q)
    assert got.shape == (5, 3, 4)
    assert_close(got, ref.multiply(p, q), scale=10)


@pytest.mark.parametrize("key", list(REGISTRY))
def test_out_is_filled_and_returned(key, rng, dtype):
    row = REGISTRY[key]
    args = valid_args(rng, row, (2, 3), dtype)
    expected = as_tuple(row(*args))
    outs = tuple(np.full(e.shape, np.nan, dtype) for e in expected)
    result = row(*args, out=outs if len(outs) > 1 else outs[0])
    for r, o in zip(as_tuple(result), outs):
        assert r is o
    assert_same_results(outs, expected, dtype)


def test_multiply_out_aliasing_both_inputs(rng, dtype):
    q = quats(rng, 10).astype(dtype)
    expected = ref.multiply(q, q)
    qk.multiply(q, q, out=q)
    assert_close(q, expected, dtype, scale=10)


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


@pytest.mark.parametrize("key", list(REGISTRY))
def test_read_only_out_is_refused(key, dtype, rng):
    row = REGISTRY[key]
    args = valid_args(rng, row, (4,), dtype)
    outs = sentinel_outs(row, (4,), dtype)
    for o in outs:
        o.flags.writeable = False
    with pytest.raises(ValueError, match=f"^{row.name}: .*read-only"):
        row(*args, out=one_or_tuple(outs))
    assert_untouched(outs)
    # a broadcast view is read-only too
    views = tuple(np.broadcast_to(np.full(concrete(c), 7.0, dtype), (4,) + concrete(c)) for c in row.outputs)
    with pytest.raises(ValueError, match=f"^{row.name}: .*read-only"):
        row(*args, out=one_or_tuple(views))
    assert_untouched(views)


@pytest.mark.parametrize("key", list(REGISTRY))
def test_out_untouched_when_the_call_fails(key, rng):
    row = REGISTRY[key]
    args = valid_args(rng, row, (5,))

    def refused(bad_args, error=(ValueError, TypeError), **kwargs):
        outs = sentinel_outs(row, (5,), np.float64)
        with pytest.raises(error):
            row(*bad_args, out=one_or_tuple(outs), **kwargs)
        assert_untouched(outs)

    for index, core in enumerate(row.arguments.values()):
        core = concrete(core)
        if core:
            refused(with_arg(args, index, filled(row, index, (5,) + core[:-1] + (core[-1] + 1,))), ValueError)
        refused(with_arg(args, index, args[index].astype(complex)), TypeError)
        if len(args[index]) != 3:  # (one set of Davenport axes is left as it is)
            refused(with_arg(args, index, args[index][:3]), ValueError)  # loop shape (3,) against out's (5,)
    refused([a.astype(np.int64) for a in args], TypeError, casting="no")
    refused(args, TypeError, dtype=np.complex128)


OVERLAPS = [
    (key, index, k)
    for key, row in REGISTRY.items()
    for index in range(len(row.arguments))
    if not is_index(row, index)  # an integer input never shares memory with a float out
    for k in range(len(row.outputs))
]


@pytest.mark.parametrize("key, index, k", OVERLAPS, ids=[f"{key}-{i}-{k}" for key, i, k in OVERLAPS])
def test_out_overlapping_an_input(key, index, k, dtype, rng):
    # numpy copies an input that overlaps out= other than element for element (and the
    # façade one that a whole sequence or track is read from); the result must be
    # exactly that of the call on copies, for small and large batches. The layouts
    # include out= the input itself, in place.
    row = REGISTRY[key]
    for n in (7, 3000):
        for label, args, out in overlapping_layouts(row, index, k, n, dtype, rng):
            expected = as_tuple(row(*(np.array(a, copy=True) for a in args)))
            outs = list(np.empty_like(e) for e in expected)
            outs[k] = out
            result = as_tuple(row(*args, out=one_or_tuple(tuple(outs))))
            assert result[k] is out, label
            np.testing.assert_array_equal(out, expected[k], err_msg=f"{label}, n={n}")
