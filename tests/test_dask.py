"""dask arrays through every quatkit function, and a process-based distributed cluster.

Every function takes dask arrays and returns dask arrays: lazy, chunked along the
loop dimensions, core dimensions joined into one chunk when split, the dtypes and
the numbers of the numpy call. The ufuncs and façade functions pickle by reference,
so process workers compute with their own import of quatkit.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys

import numpy as np
import pytest

import quatkit as qk
import quatkit._dispatch as dispatch
from conftest import DTYPES, FUNCTIONS, OUTPUTS, REGISTRY, SIGNATURES, batched, cast_args, quats, sample_args, vectors

da = pytest.importorskip("dask.array", reason="dask is optional: pip install 'quatkit[dask]'")


def as_tuple(result):
    return result if isinstance(result, tuple) else (result,)


def split(a: np.ndarray, loop_chunk: int = 3) -> "da.Array":
    """A dask array with small loop chunks and every core axis split too (sizes 2 + rest)."""
    chunks = tuple([loop_chunk] * (a.ndim - 1) + [2]) if a.ndim else ()
    return da.from_array(a, chunks=chunks)


def assert_lazy_equal(lazy, expected):
    lazy, expected = as_tuple(lazy), as_tuple(expected)
    assert len(lazy) == len(expected)
    for x, y in zip(lazy, expected):
        assert isinstance(x, da.Array), type(x)
        assert x.shape == np.shape(y) and x.dtype == np.asarray(y).dtype
        computed = x.compute()
        assert computed.dtype == np.asarray(y).dtype
        # The same kernels on the same elements, in other batch sizes: the atan2-based
        # kernels (vector libm in full batches, scalar libm in short ones) may differ
        # in the last bit, nothing more.
        e = np.finfo(computed.dtype).eps
        np.testing.assert_allclose(computed, y, rtol=4 * e, atol=4 * e)


def assert_same(actual, expected):
    e = np.finfo(np.asarray(expected).dtype).eps
    np.testing.assert_allclose(actual, expected, rtol=4 * e, atol=4 * e)


# ------------------------------------------------------------ importing


def test_importing_quatkit_imports_no_dask():
    code = (
        "import sys, quatkit, quatkit.ufuncs;"
        "import numpy as np; quatkit.rotate(np.array([0., 0, 0, 1]), np.ones((5, 3)));"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('dask', 'distributed', 'xarray'));"
        "assert not bad, bad"
    )
    subprocess.run([sys.executable, "-c", code], check=True, env=os.environ.copy())


def test_holds_dask_looks_only_at_dask_arrays():
    x = da.zeros((3, 4), chunks=2)
    assert dispatch.holds_dask(np.zeros(4), x)
    assert dispatch.holds_dask(None, (np.zeros(3), x))  # out= tuples
    assert not dispatch.holds_dask(np.zeros(4), [1.0, 2.0], 3.0, None)


# ------------------------------------------------------ every function, lazily


@pytest.mark.parametrize("dtype", DTYPES, ids=lambda d: np.dtype(d).name)
@pytest.mark.parametrize("name", FUNCTIONS)
def test_every_function_on_dask_arrays_matches_numpy(name, dtype, rng):
    args = cast_args(REGISTRY[name], sample_args(rng, name, (7, 5)), dtype)
    expected = REGISTRY[name](*args)  # with the options that make it its ufunc's call (AS_GUFUNC)
    lazy = REGISTRY[name](*[split(a) for a in args])
    for out, core in zip(as_tuple(lazy), OUTPUTS[name]):
        # Core axes come out whole; loop axes keep (possibly finer) chunks.
        assert all(len(c) == 1 for c in out.chunks[out.ndim - len(core) :])
    assert_lazy_equal(lazy, expected)


@pytest.mark.parametrize("name", FUNCTIONS)
def test_dask_mixed_with_numpy_lists_and_broadcasting(name, rng):
    """Only the last argument lazy, the others numpy with one element (broadcast) or lists."""
    args = sample_args(rng, name, (6,))
    first = [a[0] if i in batched(REGISTRY[name]) else a for i, a in enumerate(args[:-1])]
    expected = getattr(qk, name)(*first, args[-1])
    assert_lazy_equal(getattr(qk, name)(*first, split(args[-1], 4)), expected)
    listed = [a.tolist() for a in first]
    assert_lazy_equal(getattr(qk, name)(*listed, split(args[-1], 4)), getattr(qk, name)(*listed, args[-1]))


def _interpolation_and_motion_cases(rng):
    """(function, numpy arguments, keywords, which arguments go lazy) for the
    interpolation and motion functions, which call ufuncs with named lengths too."""
    n, k = 6, 5
    p, q, a1, b2 = quats(rng, n), quats(rng, n), quats(rng, n), quats(rng, n)
    t = rng.uniform(-0.5, 1.5, n)
    omega, dt = vectors(rng, n), rng.uniform(0.01, 0.1, n)
    track_t = rng.uniform(0.0, 3.0, n)
    times, keys = np.arange(4.0), quats(rng, 4)
    return [
        ("slerp", (p, q, t), {}, (0, 1, 2)),
        ("slerp", (p, q, t), {"spins": np.arange(n) % 3}, (0, 1, 2)),
        ("nlerp", (p, q, t), {}, (0, 1, 2)),
        ("squad", (p, a1, b2, q, t), {}, (0, 1, 2, 3, 4)),
        ("squad_control", (p, a1, q), {}, (0, 1, 2)),
        ("integrate", (p, omega, dt), {}, (0, 1)),
        ("integrate", (p, omega, dt), {"frame": "body"}, (0, 1, 2)),
        ("angular_velocity", (p, q, dt), {}, (0, 1, 2)),
        ("integrate_path", (p, vectors(rng, (n, k)), 0.1), {}, (0, 1)),
        ("integrate_path", (p, vectors(rng, (n, k)), rng.uniform(0.01, 0.1, (n, k))), {"frame": "body"}, (1, 2)),
        ("from_two_vectors", (vectors(rng, n), vectors(rng, n)), {}, (0, 1)),
        ("arcball", (vectors(rng, n), vectors(rng, n)), {}, (0, 1)),
        ("arcball_point", (rng.uniform(-1.0, 1.0, (n, 2)),), {}, (0,)),
        ("swing_twist", (p, vectors(rng, n)), {}, (0, 1)),
        ("mean", (quats(rng, (n, k)),), {}, (0,)),
        ("mean", (quats(rng, (n, k)), rng.uniform(0.0, 1.0, (n, k))), {}, (0, 1)),
        ("align_vectors", (vectors(rng, (n, k)), vectors(rng, (n, k))), {}, (0, 1)),
        ("interpolate", (times, keys, track_t), {}, (2,)),
        ("interpolate", (times, keys, track_t), {"method": "squad"}, (2,)),
    ]


@pytest.mark.parametrize("case", range(19))
def test_interpolation_and_motion_functions_on_dask_arrays(case, rng):
    name, args, kwargs, lazy = _interpolation_and_motion_cases(rng)[case]
    expected = getattr(qk, name)(*args, **kwargs)
    chunked = [da.from_array(a, chunks=(2,) + np.shape(a)[1:]) if i in lazy else a for i, a in enumerate(args)]
    assert_lazy_equal(getattr(qk, name)(*chunked, **kwargs), expected)


def test_named_lengths_split_over_chunks_are_joined(rng):
    """integrate_path's step axis n is a core axis: split, it is joined into one chunk."""
    q0, omega = quats(rng, 4), vectors(rng, (4, 9))
    lazy = qk.integrate_path(q0, da.from_array(omega, chunks=(2, 4, 2)), 0.05)
    assert lazy.chunks[1:] == ((9,), (4,))
    assert_lazy_equal(lazy, qk.integrate_path(q0, omega, 0.05))


def test_result_is_lazy_until_computed(rng):
    calls = []

    def counting(block):
        if block.size:  # dask's meta calls see 0-size blocks only
            calls.append(block.shape)
        return block

    points = da.from_array(vectors(rng, 40), chunks=(10, 3)).map_blocks(counting, dtype=np.float64)
    moved = qk.rotate(qk.from_rotvec([0.0, 0.0, 0.5]), points)
    assert isinstance(moved, da.Array) and moved.chunks == ((10, 10, 10, 10), (3,))
    assert calls == []  # nothing computed yet
    moved.compute()
    assert sorted(calls) == [(10, 3)] * 4


def test_to_axis_angle_returns_a_tuple_of_dask_arrays(rng):
    q = quats(rng, 20)
    axis, angle = qk.to_axis_angle(split(q, 6))
    assert isinstance(axis, da.Array) and isinstance(angle, da.Array)
    assert axis.chunks[-1] == (3,)
    expected_axis, expected_angle = qk.to_axis_angle(q)
    assert_same(axis.compute(), expected_axis)
    assert_same(angle.compute(), expected_angle)


@pytest.mark.parametrize("seq", ["xyz", "ZYX", "zxz", "YXY"])
@pytest.mark.parametrize("degrees", [False, True])
def test_euler_functions_on_dask_arrays(seq, degrees, rng):
    q = quats(rng, 12)
    angles = qk.to_euler(q, seq, degrees=degrees)
    lazy_angles = qk.to_euler(split(q, 5), seq, degrees=degrees)
    assert_lazy_equal(lazy_angles, angles)
    assert_lazy_equal(qk.from_euler(lazy_angles, seq, degrees=degrees), qk.from_euler(angles, seq, degrees=degrees))


def test_python_scalars_stay_weak_as_in_numpy(rng):
    """float32 quaternions to a Python-float power stay float32, as with numpy."""
    q = quats(rng, 9).astype(np.float32)
    assert_lazy_equal(qk.power(split(q), 0.5), qk.power(q, 0.5))
    assert_lazy_equal(qk.power(split(q), 2), qk.power(q, 2))
    axis = vectors(rng, 9).astype(np.float32)
    assert_lazy_equal(qk.from_axis_angle(split(axis), 1.0), qk.from_axis_angle(axis, 1.0))


def test_integer_and_half_inputs_pick_numpys_loop(rng):
    small = rng.integers(-3, 4, size=(8, 4)).astype(np.int16)
    wide = small.astype(np.int64)
    assert_lazy_equal(qk.normalize(split(small + 5)), qk.normalize(small + 5))
    assert_lazy_equal(qk.norm(split(wide)), qk.norm(wide))
    assert_lazy_equal(qk.conjugate(split(small.astype(np.float16))), qk.conjugate(small.astype(np.float16)))


def test_dtype_and_casting_keywords(rng):
    q, v = quats(rng, 10), vectors(rng, 10)
    assert_lazy_equal(qk.rotate(split(q), split(v), dtype=np.float32), qk.rotate(q, v, dtype=np.float32))
    assert_lazy_equal(
        qk.rotate(split(q), split(v), signature=(np.float32, np.float32, np.float32)),
        qk.rotate(q, v, signature=(np.float32, np.float32, np.float32)),
    )
    with pytest.raises(TypeError, match=r"^rotate: .*casting rule 'safe'"):
        qk.rotate(split(q), split(v), dtype=np.float32, casting="safe")


def test_axes_axis_and_keepdims(rng):
    q, v = quats(rng, (3, 6)), vectors(rng, 6)
    qt = np.moveaxis(q, -1, 0)  # (4, 3, 6)
    axes = [(0,), (0,), (0,)]
    assert_lazy_equal(qk.rotate(split(qt), split(v.T), axes=axes), qk.rotate(qt, v.T, axes=axes))
    assert_lazy_equal(qk.norm(split(qt), axis=0), qk.norm(qt, axis=0))
    assert_lazy_equal(qk.dot(split(q), split(q), keepdims=True), qk.dot(q, q, keepdims=True))


def test_chunks_of_different_sizes_are_unified(rng):
    q, v = quats(rng, 30), vectors(rng, 30)
    lazy = qk.rotate(da.from_array(q, chunks=(7, 4)), da.from_array(v, chunks=(11, 3)))
    assert_lazy_equal(lazy, qk.rotate(q, v))


def test_empty_dask_arrays(rng):
    assert_lazy_equal(qk.rotate(da.zeros((0, 4), chunks=1), da.zeros((0, 3))), qk.rotate(np.zeros((0, 4)), np.zeros((0, 3))))


# ------------------------------------------------------------------ errors


def test_errors_are_raised_when_the_graph_is_built(rng):
    q, v = split(quats(rng, 10)), split(vectors(rng, 10))
    with pytest.raises(ValueError, match=r"^rotate: `q` must have shape \(\.\.\., 4\), got \(10, 3\)$"):
        qk.rotate(v, v)
    with pytest.raises(ValueError, match=r"^rotate: cannot broadcast `q` with shape \(5, 4\) against `v` with shape \(10, 3\)$"):
        qk.rotate(q[:5], v)
    with pytest.raises(TypeError, match=r"^rotate: `q` must be a real number array .* got complex128$"):
        qk.rotate(q.astype(complex), v)
    with pytest.raises(ValueError, match=r"^to_euler: `q` must have shape \(\.\.\., 4\)"):
        qk.to_euler(v, "xyz")
    with pytest.raises(ValueError, match=r"^from_euler: `seq` must be 3 letters"):
        qk.from_euler(v, "xyy")


def test_out_and_where_are_refused_with_dask(rng):
    q, v = split(quats(rng, 10)), split(vectors(rng, 10))
    with pytest.raises(TypeError, match=r"^rotate: `out` cannot be given with dask arrays"):
        qk.rotate(q, v, out=np.empty((10, 3)))
    with pytest.raises(TypeError, match=r"^normalize: `out` cannot be given with dask arrays"):
        qk.normalize(np.ones((10, 4)), out=da.zeros((10, 4)))
    with pytest.raises(TypeError, match=r"^to_axis_angle: `out` cannot be given with dask arrays"):
        qk.to_axis_angle(np.ones((10, 4)), out=(np.empty((10, 3)), da.zeros(10)))
    # gufuncs take no `where`; the message is numpy's, with or without dask.
    with pytest.raises(TypeError, match=r"^rotate: rotate\(\) got an unexpected keyword argument 'where'$"):
        qk.rotate(q, v, where=np.ones(10, bool))
    with pytest.raises(TypeError, match=r"^rotate: rotate\(\) got an unexpected keyword argument 'where'$"):
        qk.rotate(q.compute(), v.compute(), where=np.ones(10, bool))


# ------------------------------------------------------- nothing computed early


class Loads:
    """Dask arrays whose one task counts its runs (``count``): a ``dask.delayed``
    returning the numpy array, wrapped by ``da.from_delayed``, in chunks of 2 along
    every axis (core axes included, which the call joins)."""

    def __init__(self):
        self.count = 0

    def __call__(self, a):
        import dask

        def load():
            self.count += 1
            return a

        lazy = da.from_delayed(dask.delayed(load)(), shape=a.shape, dtype=a.dtype)
        return lazy.rechunk(2) if a.ndim else lazy


def _sequence_cases(rng):
    """(function, numpy arguments, keywords) of the functions that read a whole
    sequence axis: every argument is made lazy in turn."""
    q, weights = quats(rng, (3, 5)), rng.uniform(0.1, 1.0, (3, 5))
    a, b = vectors(rng, (3, 5)), vectors(rng, (3, 5))
    times, keys, t = np.cumsum(rng.uniform(0.5, 1.5, 6)), quats(rng, 6), rng.uniform(-1.0, 8.0, 10)
    q0, omega = quats(rng, 3), vectors(rng, (3, 5))
    return {
        "mean": (qk.mean, [q, weights], {}),
        "mean-unweighted": (qk.mean, [q], {}),
        "align_vectors": (qk.align_vectors, [a, b, weights], {}),
        "align_vectors-unweighted": (qk.align_vectors, [a, b], {}),
        "interpolate": (qk.interpolate, [times, keys, t], {}),
        "interpolate-squad": (qk.interpolate, [times, keys, t], {"method": "squad"}),
        "interpolate-float32": (
            qk.interpolate,
            [times.astype(np.float32), keys.astype(np.float32), np.float32(2.5)],
            {"method": "nlerp"},
        ),
        "interpolate-dtype": (qk.interpolate, [times, keys, t], {"dtype": np.float32}),
        "integrate_path": (qk.integrate_path, [q0, omega, np.array(0.05)], {}),
        "integrate_path-python-step": (lambda q0, omega: qk.integrate_path(q0, omega, 0.05), [q0, omega], {}),
        "integrate_path-body": (qk.integrate_path, [q0, omega, rng.uniform(0.01, 0.1, (3, 5))], {"frame": "body"}),
    }


SEQUENCE_CASES = [
    (case, i) for case, (_, args, _) in _sequence_cases(np.random.default_rng(0)).items() for i in range(len(args))
]


@pytest.mark.parametrize("case, lazy", SEQUENCE_CASES)
def test_a_dask_argument_stays_lazy_and_the_result_is_dask(case, lazy, rng):
    function, args, kwargs = _sequence_cases(rng)[case]
    expected = function(*args, **kwargs)
    loads = Loads()
    result = function(*[loads(a) if i == lazy else a for i, a in enumerate(args)], **kwargs)
    assert loads.count == 0  # building the graph computed nothing
    assert isinstance(result, da.Array)
    computed = result.compute()
    assert loads.count >= 1 and computed.dtype == expected.dtype
    assert_same(computed, expected)


def test_interpolate_with_numpy_queries_into_a_dask_track_is_dask(rng):
    times, keys, t = np.arange(5.0), quats(rng, 5), np.linspace(-1.0, 5.0, 7)
    result = qk.interpolate(da.from_array(times), da.from_array(keys), t)
    assert isinstance(result, da.Array) and result.shape == (7, 4)
    assert_same(result.compute(), qk.interpolate(times, keys, t))


def test_checks_that_need_the_values_run_when_computed(rng):
    loads = Loads()
    weights = loads(np.array([[1.0, -1.0, 1.0]]))
    result = qk.mean(quats(rng, (1, 3)), weights)
    assert loads.count == 0
    with pytest.raises(ValueError, match=r"^mean: `weights` must be non-negative$"):
        result.compute()
    unsorted = qk.interpolate(loads(np.array([0.0, 2.0, 1.0])), quats(rng, 3), 0.5)
    with pytest.raises(ValueError, match=r"^interpolate: `times` must be strictly increasing"):
        unsorted.compute()


def test_interpolate_checks_shapes_and_dtypes_when_the_graph_is_built(rng):
    times, keys = da.from_array(np.arange(3.0)), da.from_array(quats(rng, 3))
    message = r"^interpolate: `keys` must have shape \(K, 4\) with K = 3 as in `times`, got \(2, 4\)$"
    with pytest.raises(ValueError, match=message):
        qk.interpolate(times, keys[:2], 0.5)
    with pytest.raises(TypeError, match=r"^interpolate: `t` must be a real number array .* got complex128$"):
        qk.interpolate(times, keys, da.ones(3, dtype=complex))
    with pytest.raises(TypeError, match=r"^interpolate: `keys` must be float32 or float64 .* got longdouble$"):
        qk.interpolate(times, keys.astype(np.longdouble), 0.5)
    with pytest.raises(TypeError, match=r"^interpolate: `out` cannot be given with dask arrays"):
        qk.interpolate(times, keys, np.zeros(3), out=np.empty((3, 4)))


# ------------------------------------------------------------------ pickling


UFUNC_NAMES = sorted(qk.ufuncs.__all__)
FACADE_NAMES = sorted(n for n in qk.__all__ if callable(getattr(qk, n)))


@pytest.mark.parametrize("name", UFUNC_NAMES)
def test_ufuncs_pickle_by_reference_to_the_extension(name):
    ufunc = getattr(qk.ufuncs, name)
    data = pickle.dumps(ufunc)
    assert b"quatkit._core" in data and len(data) < 100  # a reference, not a value
    assert pickle.loads(data) is ufunc


@pytest.mark.parametrize("name", FACADE_NAMES)
def test_facade_functions_pickle_by_reference(name):
    function = getattr(qk, name)
    data = pickle.dumps(function)
    assert function.__module__.encode() in data and len(data) < 100
    assert pickle.loads(data) is function


def test_fallback_reducer_for_numpy_without_ufunc_dict():
    """On numpy releases whose ufuncs take no __module__, a reducer pins quatkit._core."""
    reduced = dispatch._reduce_ufunc(qk.ufuncs.rotate)
    assert reduced == (dispatch._core_ufunc, ("rotate",))
    assert reduced[0](*reduced[1]) is qk.ufuncs.rotate
    assert pickle.loads(pickle.dumps(reduced[0])) is dispatch._core_ufunc
    assert dispatch._reduce_ufunc(np.add) == "add"  # other ufuncs: numpy's own reduction


def test_partial_with_keywords_pickles(rng):
    """dtype=/casting= reach the chunks through a functools.partial of the ufunc."""
    q, v = quats(rng, 10), vectors(rng, 10)
    lazy = qk.rotate(split(q), split(v), dtype=np.float32)
    restored = pickle.loads(pickle.dumps(lazy))
    assert_same(restored.compute(), qk.rotate(q, v, dtype=np.float32))


# ------------------------------------------------------- distributed workers


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed", reason="pip install 'quatkit[dask]' for dask.distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=40
    ) as cluster, distributed.Client(cluster) as c:
        yield c


def test_cluster_uses_separate_processes(client):
    pids = client.run(os.getpid)
    assert len(pids) == 2 and os.getpid() not in pids.values()


def test_distributed_graph_matches_numpy(client, rng):
    q, points = quats(rng, 1), vectors(rng, 5_000)
    lazy_points = da.from_array(points, chunks=(500, 3))
    moved = qk.rotate(q[0], lazy_points)
    posed = qk.transform(q[0], [1.0, 2.0, 3.0], lazy_points)
    qs = da.from_array(quats(rng, 3_000), chunks=(250, 2))  # core axis split across chunks
    angles = qk.to_euler(qs, "ZYX", degrees=True)
    axis, angle = qk.to_axis_angle(qs)
    results = client.compute([moved, posed, angles, axis, angle, qk.norm(qs).sum()], sync=True)
    qs_np = qs.compute(scheduler="sync")
    assert_same(results[0], qk.rotate(q[0], points))
    assert_same(results[1], qk.transform(q[0], [1.0, 2.0, 3.0], points))
    assert_same(results[2], qk.to_euler(qs_np, "ZYX", degrees=True))
    assert_same(results[3], qk.to_axis_angle(qs_np)[0])
    assert_same(results[4], qk.to_axis_angle(qs_np)[1])
    np.testing.assert_allclose(results[5], qk.norm(qs_np).sum(), rtol=1e-12)


def test_submitted_ufuncs_and_facade_functions_run_on_workers(client, rng):
    q, v = quats(rng, 50), vectors(rng, 50)
    futures = [
        client.submit(qk.ufuncs.rotate, q, v, pure=False),
        client.submit(qk.rotate, q, v, pure=False),
        client.submit(qk.from_euler, v, "xyz", degrees=True, pure=False),
        client.submit(qk.ufuncs.to_axis_angle, q, pure=False),
    ]
    rotated_raw, rotated, from_euler, (axis, angle) = client.gather(futures)
    assert_same(rotated_raw, qk.rotate(q, v))
    assert_same(rotated, qk.rotate(q, v))
    assert_same(from_euler, qk.from_euler(v, "xyz", degrees=True))
    assert_same(angle, qk.to_axis_angle(q)[1])
