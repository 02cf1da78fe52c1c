"""The façade's entry points (cpp/entry.hpp, `_dispatch.raw_first`).

A façade function that only calls its ufunc when given exactly the ufunc's inputs is
an entry point: such a call goes to the ufunc from C, and every other call (keywords,
other argument lists, a call the ufunc refuses) runs the Python function. These tests
hold it to both halves, and to passing for the Python function wherever Python looks.
"""

import copy
import gc
import inspect
import pickle
import pydoc
import sys
import types
import weakref

import numpy as np
import pytest

import quatkit as qk
from quatkit import _core

ENTRY_POINTS = sorted(name for name in qk.__all__ if type(getattr(qk, name)) is _core.entry_point)


def arguments(name, rng, n=5, dtype=np.float64):
    """Valid inputs for the ufunc of the same name, from its signature: `n` elements,
    or for a named core length (make_continuous's sequence) one core of that length."""
    ufunc = getattr(_core, name)
    shapes = ufunc.signature.split("->")[0].split("),(")
    args = []
    for shape in shapes:
        dims = [d for d in shape.strip("()").split(",") if d]
        core = tuple(n if d.isalpha() else int(d) for d in dims)
        lead = () if any(d.isalpha() for d in dims) else (n,)
        args.append(rng.uniform(-1, 1, lead + core).astype(dtype))
    return args


def test_every_thin_function_is_an_entry_point():
    # The 40 functions that, given their inputs alone, are one ufunc call (pose_power and
    # sclerp are not: dask's own route for a lazy scalar-core argument and two outputs
    # fails with an AttributeError, which only the façade's call() reroutes), and
    # make_continuous, which is one on a single sequence.
    assert len(ENTRY_POINTS) == 41
    for name in ("rotate", "transform", "multiply", "to_rotvec", "slerp", "squad", "from_two_vectors"):
        assert name in ENTRY_POINTS
    for name in ("to_euler", "from_euler", "interpolate", "integrate", "mean", "identity", "pose_from_matrix"):
        assert type(getattr(qk, name)) is types.FunctionType


@pytest.mark.parametrize("name", ENTRY_POINTS)
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_bare_call_keywords_and_out_agree_with_the_ufunc(name, dtype, rng):
    f, ufunc = getattr(qk, name), getattr(_core, name)
    args = arguments(name, rng, dtype=dtype)
    with np.errstate(all="ignore"):
        expected = ufunc(*args)
        bare = f(*args)
        expected, bare = (expected, bare) if ufunc.nout == 2 else ((expected,), (bare,))
        outs = tuple(np.empty_like(e) for e in expected)
        returned = f(*args, out=outs if ufunc.nout == 2 else outs[0])
        by_keyword = f(**dict(zip(inspect.signature(f).parameters, args)))
    for e, b, o in zip(expected, bare, outs):
        assert b.dtype == e.dtype == dtype
        np.testing.assert_array_equal(b, e)
        np.testing.assert_array_equal(o, e)
    by_keyword = by_keyword if ufunc.nout == 2 else (by_keyword,)
    for e, k in zip(expected, by_keyword):
        np.testing.assert_array_equal(k, e)
    assert (returned[0] if ufunc.nout == 2 else returned) is outs[0]


def python_calls_during(call):
    """Names of the Python functions that `call()` runs (sys.setprofile sees each frame)."""
    names = []

    def profile(frame, event, arg):
        if event == "call":
            names.append(frame.f_code.co_name)

    sys.setprofile(profile)
    try:
        call()
    finally:
        sys.setprofile(None)
    return names


def test_a_bare_call_runs_no_python_and_others_run_the_function(rng):
    q, v = arguments("rotate", rng)
    assert "rotate" not in python_calls_during(lambda: qk.rotate(q, v))
    assert "rotate" in python_calls_during(lambda: qk.rotate(q, v, out=np.empty_like(v)))
    assert "rotate" in python_calls_during(lambda: qk.rotate(q, v=v))
    with pytest.raises(ValueError):
        python_calls_during(lambda: qk.rotate(q, v[:, :2]))
    assert "slerp" in python_calls_during(lambda: qk.slerp(q, q, 0.5, spins=1))


def test_a_refused_call_gets_the_functions_message(rng):
    q, v = arguments("rotate", rng)
    with pytest.raises(ValueError, match=r"rotate: `v` must have shape \(\.\.\., 3\), got \(5, 2\)"):
        qk.rotate(q, v[:, :2])
    with pytest.raises(TypeError, match="rotate"):
        qk.rotate(q.astype(complex), v)
    # An error that is not about the arguments comes through as it is.
    with np.errstate(over="raise"), pytest.raises(FloatingPointError):
        qk.exp([0.0, 0.0, 0.0, 1000.0])


def test_an_error_that_names_no_argument_comes_from_one_run():
    # np.errstate's callback runs once per run of the ufunc: an error of its own is not
    # a refusal of the arguments, and the function would only run the ufunc again.
    calls = []

    def callback(kind, flag):
        calls.append(kind)
        raise RuntimeError("from the callback")

    with np.errstate(over="call", call=callback), pytest.raises(RuntimeError, match="from the callback"):
        qk.exp([0.0, 0.0, 0.0, 1000.0])
    assert calls == ["overflow"]


def test_argument_lists_are_the_functions(rng):
    q, v = arguments("rotate", rng)
    # out= by position is numpy's, not the façade's: the function refuses it, as it did.
    with pytest.raises(TypeError, match="positional"):
        qk.rotate(q, v, np.empty_like(v))
    with pytest.raises(TypeError, match="'v'"):
        qk.rotate(q)
    with pytest.raises(TypeError, match="unexpected keyword"):
        qk.rotate(q, v, spins=1)


@pytest.mark.parametrize("name", ENTRY_POINTS)
def test_it_passes_for_the_function(name):
    f = getattr(qk, name)
    assert isinstance(f, types.FunctionType) and inspect.isfunction(f) and inspect.isroutine(f)
    assert f.__name__ == f.__qualname__ == name
    assert f.__module__.startswith("quatkit.") and getattr(sys.modules[f.__module__], name) is f
    shown = pydoc.plain(pydoc.render_doc(f))  # help(f)
    assert f"{name}(" in shown and inspect.getdoc(f).splitlines()[0] in shown and "Examples" in shown
    parameters = list(inspect.signature(f).parameters)
    # The entry point hands the ufunc its first nin arguments: they must be the function's inputs.
    assert parameters[: getattr(_core, name).nin] == list(_core.ARGUMENTS[name])
    assert parameters[-1] == "kwargs"
    assert f.__code__.co_name == name and f.__globals__ is vars(sys.modules[f.__module__])
    assert repr(f).startswith(f"<function {name} at ")
    assert not hasattr(f, "__wrapped__")
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        assert pickle.loads(pickle.dumps(f, protocol)) is f
    assert copy.copy(f) is f and copy.deepcopy(f) is f
    assert weakref.ref(f)() is f
    assert hash(f) == f.__hash__() and f.__eq__(f) is True


def test_it_binds_as_a_method_as_a_function_does(rng):
    q, v = arguments("rotate", rng)

    class Points:
        rotate = qk.rotate

    assert Points.rotate is qk.rotate
    with pytest.raises(TypeError, match="positional"):
        Points().rotate(q, v)  # bound: the instance is a third positional argument
    assert staticmethod(qk.rotate).__get__(None, Points)(q, v).shape == v.shape


def test_no_reference_leaks(rng):
    q, v = arguments("rotate", rng)
    bad = v[:, :2]

    def calls(n):
        for _ in range(n):
            qk.rotate(q, v)
            qk.rotate(q, v=v)
            try:
                qk.rotate(q, bad)
            except ValueError:
                pass
        gc.collect()
        return [sys.getrefcount(a) for a in (q, v, bad, qk.rotate, _core.rotate)]

    assert calls(1000) == calls(10)


def test_the_type_is_not_for_users():
    with pytest.raises(TypeError):
        _core.entry_point()
    with pytest.raises(TypeError, match="ufunc"):
        _core.entry_point_for(print, np.sin.__call__)
