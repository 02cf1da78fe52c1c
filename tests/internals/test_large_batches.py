"""Large batches through the loop machinery: the thread pool's split, the SIMD
blocks, streaming stores above 16 MiB of output, misaligned and unaligned buffers and
the floating-point flags raised on workers. Each result is compared with a reference
or with the same rows computed in calls too small to take those paths."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatkit as qk
import reference as ref
from conftest import (
    LARGE,
    REGISTRY,
    as_tuple,
    assert_close,
    assert_same_results,
    call,
    concrete,
    overlapping_layouts,
    quats,
    sample_args,
    unit_quats,
    vectors,
)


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


#: Bytes of output above which a call writes with streaming stores.
STREAMING = 16 << 20


@pytest.mark.parametrize("key", ["multiply", "to_matrix", "rotate"])
def test_large_out_overlapping_an_input_on_the_streaming_path(key, rng):
    # Outputs over 16 MiB are written with streaming stores from a buffer; an out= that
    # overlaps an input there (in place, or reversed) must still see the input as it was.
    row = REGISTRY[key]
    n = STREAMING * 5 // 4 // (8 * int(np.prod(concrete(row.outputs[0]))))  # a quarter over the threshold
    for label, args, out in overlapping_layouts(row, 0, 0, n, np.float64, rng):
        if label not in ("same start", "out reversed"):
            continue
        expected = row(*(np.array(a, copy=True) for a in args))
        assert out.nbytes > STREAMING
        row(*args, out=out)
        np.testing.assert_array_equal(out, expected, err_msg=label)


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
        assert sum(x.nbytes for x in whole) > STREAMING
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

