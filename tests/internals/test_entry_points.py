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
from quatkit import _dispatch as dispatch

ENTRY_POINTS = sorted(
    name for name in qk.__all__ if type(getattr(qk, name)) is _core.entry_point and hasattr(_core, name)
)
#: Entry points whose option, after the ufunc's inputs, picks the ufunc (chosen_first).
CHOOSING = sorted(name for name in qk.__all__ if type(getattr(qk, name)) is _core.entry_point and not hasattr(_core, name))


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
    if name == "pose_from_matrix":  # homogeneous matrices, the last row checked
        args[0][..., 3, :] = [0, 0, 0, 1]
    return args


def test_every_thin_function_is_an_entry_point():
    # The 44 functions that, given their inputs alone, are one ufunc call, make_continuous,
    # which is one on a single sequence, and pose_from_matrix, one on valid last rows; and
    # the four whose option, after the inputs, picks the ufunc (the Euler and Davenport pairs).
    assert len(ENTRY_POINTS) == 46
    for name in ("rotate", "transform", "multiply", "to_rotvec", "slerp", "squad", "from_two_vectors", "integrate",
                 "angular_velocity", "pose_power", "sclerp", "pose_from_matrix"):
        assert name in ENTRY_POINTS
    assert CHOOSING == ["from_davenport", "from_euler", "to_davenport", "to_euler"]
    for name in ("interpolate", "mean", "identity", "integrate_path"):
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


# ------------------------------------------------------------ choosing entry points


def euler_ufunc(name, seq):
    return getattr(_core, f"{name}_{seq.lower()}_{'intrinsic' if seq.isupper() else 'extrinsic'}")


@pytest.mark.parametrize("name", ["from_euler", "to_euler"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_a_chosen_bare_call_is_the_functions_call(name, dtype, rng):
    # Every sequence: the bare call (the direct path), the direct path alone, and the
    # function's own run (a keyword makes the call not bare) give the ufunc's bits.
    f = getattr(qk, name)
    core = 3 if name == "from_euler" else 4
    for seq in dispatch.VARIANTS[name]:
        args = rng.uniform(-4, 4, (int(rng.integers(1, 9)), core)).astype(dtype)
        expected = euler_ufunc(name, seq)(args)
        for result in (f(args, seq), _core.direct_call(f, args, seq), f(args, seq, degrees=False), f(args, seq=seq)):
            assert result.dtype == dtype
            np.testing.assert_array_equal(result, expected)
        assert f(args.tolist(), seq).dtype == np.float64


@pytest.mark.parametrize("name", ["from_davenport", "to_davenport"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_a_davenport_bare_call_takes_the_direct_path_where_its_axes_pass(name, dtype, rng):
    # The direct path checks each axis set as the function does (davenport_axes_condition_of,
    # with the function's bound): valid sets run there with the ufunc's bits, in every
    # spelling of the order and by default; a zero axis or a middle axis off perpendicular,
    # in any set, is left to the function, which raises its error.
    f = getattr(qk, name)
    good = np.array([[2.0, 0, 0], [0, 1, 0], [1, 0, 1]], dtype)
    args = rng.uniform(-1, 1, (3, 3 if name == "from_davenport" else 4)).astype(dtype)
    for order, ufunc in dispatch.VARIANTS[name].items():
        expected = ufunc(args, good)
        for result in (f(args, good, order), _core.direct_call(f, args, good, order), f(args, good, order=order)):
            assert result.dtype == dtype
            np.testing.assert_array_equal(result, expected)
    np.testing.assert_array_equal(_core.direct_call(f, args, good), dispatch.VARIANTS[name]["extrinsic"](args, good))
    assert name not in python_calls_during(lambda: f(args, good))
    tilted, zero = good.copy(), good.copy()
    tilted[1], zero[2] = [0, 1, 1e-3], 0
    for bad in (tilted, zero, np.stack([good, tilted, good])):
        assert _core.direct_call(f, args, bad) is None
        assert name in python_calls_during(lambda: pytest.raises(ValueError, f, args, bad))
        with pytest.raises(ValueError, match=f"{name}: `axes` must"):
            f(args, bad)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_pose_from_matrix_takes_the_direct_path_where_its_last_rows_pass(dtype, rng):
    # The direct path checks every last row as the function does (exactly [0, 0, 0, 1],
    # -0 as 0): valid matrices run there with the ufunc's bits; any other last row, in
    # any matrix, NaN included, is left to the function, which raises its error.
    f = qk.pose_from_matrix
    m = qk.pose_to_matrix(qk.normalize(rng.normal(size=(3, 4))), rng.normal(size=(3, 3))).astype(dtype)
    m[1, 3, :3] = -0.0
    expected = _core.pose_from_matrix(m)
    for args in ((m,), (m[0],), (m.tolist(),)):
        for result in (f(*args), _core.direct_call(f, *args)):
            assert all(r.dtype == (dtype if isinstance(args[0], np.ndarray) else np.float64) for r in result)
        np.testing.assert_array_equal(_core.direct_call(f, *args)[0], _core.pose_from_matrix(*args)[0])
    np.testing.assert_array_equal(f(m)[1], expected[1])
    assert "pose_from_matrix" not in python_calls_during(lambda: f(m))
    for column, value in ((0, 1e-30), (2, np.nan), (3, 1 + 2**-20), (3, -1.0)):
        bad = m.copy()
        bad[2, 3, column] = value
        for args in ((bad,), (bad[2],)):
            assert _core.direct_call(f, *args) is None
            assert "pose_from_matrix" in python_calls_during(lambda: pytest.raises(ValueError, f, *args))
            with pytest.raises(ValueError, match="pose_from_matrix: the last row of `m` must be exactly"):
                f(*args)


def test_a_chosen_bare_call_runs_no_python_and_others_run_the_function(rng):
    angles = rng.uniform(-1, 1, (4, 3))
    assert "from_euler" not in python_calls_during(lambda: qk.from_euler(angles, "zyx"))
    assert "from_euler" in python_calls_during(lambda: qk.from_euler(angles, "zyx", degrees=True))
    assert "from_euler" in python_calls_during(lambda: qk.from_euler(angles, seq="zyx"))
    # Declined by the direct path (a strided input): the function runs, not the ufunc from C.
    assert "from_euler" in python_calls_during(lambda: qk.from_euler(angles[::2], "zyx"))
    assert _core.direct_call(qk.from_euler, angles[::2], "zyx") is None


class Sequence(str):
    pass


@pytest.mark.parametrize(
    "seq, error, match",
    [
        ("xyy", ValueError, "from_euler: `seq` must be 3 letters"),
        ("xYz", ValueError, "from_euler: `seq` must be 3 letters"),
        (["x", "y", "z"], ValueError, r"from_euler: `seq` must be .*, got \['x', 'y', 'z'\]"),
        (b"xyz", ValueError, "from_euler: `seq` must be .*, got b'xyz'"),
        (Sequence("xyz"), None, None),  # a str subclass: the function's own lookup takes it
    ],
)
def test_an_option_the_table_lacks_runs_the_function(seq, error, match, rng):
    angles = rng.uniform(-1, 1, (2, 3))
    if error is None:
        np.testing.assert_array_equal(qk.from_euler(angles, seq), qk.from_euler(angles, "xyz"))
        return
    with pytest.raises(error, match=match):
        qk.from_euler(angles, seq)
    with pytest.raises(TypeError, match="bare call"):
        _core.direct_call(qk.from_euler, angles, seq)


def test_argument_lists_of_a_chosen_entry_point_are_the_functions(rng):
    angles = rng.uniform(-1, 1, 3)
    with pytest.raises(TypeError, match="seq"):
        qk.from_euler(angles)  # no default: the function's own TypeError
    with pytest.raises(TypeError, match="positional"):
        qk.from_euler(angles, "xyz", False)


def _pick(q, which="exp", **kwargs):
    return {"exp": _core.exp, "log": _core.log}[which](q, **kwargs)


def test_a_default_option_chooses_the_inputs_alone(rng):
    f = _core.entry_point_choosing(_pick, {"exp": _core.exp, "log": _core.log}, default="exp")
    q = rng.uniform(-1, 1, (3, 4))
    for call, expected in ((lambda: f(q), _core.exp(q)), (lambda: f(q, "log"), _core.log(q))):
        np.testing.assert_array_equal(call(), expected)
        assert "_pick" not in python_calls_during(call)
    np.testing.assert_array_equal(_core.direct_call(f, q), _core.exp(q))
    assert "_pick" in python_calls_during(lambda: f(q, which="log"))
    no_default = _core.entry_point_choosing(_pick, {"exp": _core.exp, "log": _core.log})
    assert "_pick" in python_calls_during(lambda: no_default(q))


def test_a_chosen_entry_point_passes_for_the_function():
    for name in CHOOSING:
        f = getattr(qk, name)
        assert isinstance(f, types.FunctionType) and f.__name__ == name and "Examples" in f.__doc__
        first = "angles" if name.startswith("from") else "q"
        assert list(inspect.signature(f).parameters)[:2] == [first, "seq" if name.endswith("euler") else "axes"]
        for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
            assert pickle.loads(pickle.dumps(f, protocol)) is f
        assert weakref.ref(f)() is f


def test_no_reference_leaks_in_chosen_calls(rng):
    angles = rng.uniform(-1, 1, (4, 3))
    strided, seq, bad = angles[::2], "ZXZ", "xxz"

    def calls(n):
        for _ in range(n):
            qk.from_euler(angles, seq)
            qk.from_euler(strided, seq)
            qk.to_euler(qk.from_euler(angles, seq), seq)
            try:
                qk.from_euler(angles, bad)
            except ValueError:
                pass
        gc.collect()
        return [sys.getrefcount(a) for a in (angles, strided, seq, bad, qk.from_euler)]

    assert calls(1000) == calls(10)


def test_a_choosing_table_is_checked():
    with pytest.raises(TypeError, match="keys of `table` must be str"):
        _core.entry_point_choosing(_pick, {1: _core.exp})
    with pytest.raises(TypeError, match="values of `table` must be numpy ufuncs"):
        _core.entry_point_choosing(_pick, {"exp": np.exp.__call__})
    with pytest.raises(ValueError, match="must not be empty"):
        _core.entry_point_choosing(_pick, {})
    with pytest.raises(ValueError, match="as many inputs"):
        _core.entry_point_choosing(_pick, {"exp": _core.exp, "power": _core.power})
    with pytest.raises(ValueError, match="`default` must be None or a key"):
        _core.entry_point_choosing(_pick, {"exp": _core.exp}, default="log")
