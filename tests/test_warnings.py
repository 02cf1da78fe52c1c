"""Floating-point warnings and errors: at the caller's line, naming the function called.

numpy issues a ufunc's RuntimeWarning at the Python frame that called the ufunc,
naming the ufunc. A quatkit function must do as a numpy function does: point at
the user's line (``filename`` and ``lineno`` of the warning are the caller's) and
name the public function, not the compiled variant it runs (``slerp_spins``,
``track_slerp``). The error modes other than "warn" keep numpy's meaning.
"""

import threading
import warnings

import numpy as np
import pytest

import quatkit as qk
import quatkit._dispatch as dispatch

ZERO = np.zeros(4)
UNIT = np.array([0.0, 0.0, 0.0, 1.0])
INF3 = np.full((3, 3), np.inf)

# Each case is one call on one line of this file (its lambda's line), and the
# public name its warnings must carry. Zero quaternions and infinite inputs give
# "divide by zero" and "invalid value" flags in the kernels.
CASES = {
    "keyword": ("inverse", lambda: qk.inverse(ZERO, out=np.empty(4))),
    "keyword-casting": ("normalize", lambda: qk.normalize(ZERO, casting="same_kind")),
    "slerp-spins": ("slerp", lambda: qk.slerp(ZERO, ZERO, 0.5, spins=1)),
    # exp(-log 0): log 0 divides by zero, then 0 · inf is invalid
    "power": ("power", lambda: qk.power(ZERO, -1.0, out=np.empty(4))),
    "interpolate": ("interpolate", lambda: qk.interpolate([0.0, 1.0], np.zeros((2, 4)), 0.5)),
    "interpolate-squad": ("interpolate", lambda: qk.interpolate(np.arange(3.0), np.zeros((3, 4)), 0.5, method="squad")),
    "align_vectors": ("align_vectors", lambda: qk.align_vectors(INF3, np.eye(3))),
    "integrate_path": ("integrate_path", lambda: qk.integrate_path(UNIT, INF3, 1.0)),
    "integrate-body": ("integrate", lambda: qk.integrate(UNIT, INF3[0], 1.0, frame="body")),
    "from_euler": ("from_euler", lambda: qk.from_euler(INF3[0], "xyz")),
    "from_euler-intrinsic": ("from_euler", lambda: qk.from_euler(INF3[:2], "ZXZ")),
    # Bare calls of entry points that run the function where the direct path declines
    "integrate": ("integrate", lambda: qk.integrate(UNIT, INF3[0], 1.0)),
    "angular_velocity": ("angular_velocity", lambda: qk.angular_velocity(ZERO, ZERO, 0.0)),
    "pose_power": ("pose_power", lambda: qk.pose_power(UNIT, INF3[0], 0.5)),
    "sclerp": ("sclerp", lambda: qk.sclerp(UNIT, INF3[0], UNIT, np.zeros(3), 0.5)),
    "bare": ("inverse", lambda: qk.inverse(ZERO)),  # the entry point's C path: numpy's own warning
    # A façade with checks of its own, whose ufunc call tries the direct path first
    "from_davenport": ("from_davenport", lambda: qk.from_davenport(INF3[0], np.eye(3))),
}


def recorded(call):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call()
    return caught


def assert_at_callers_line(caught, call, name):
    assert caught, "no warning was issued"
    for w in caught:
        assert w.category is RuntimeWarning
        assert (w.filename, w.lineno) == (__file__, call.__code__.co_firstlineno), str(w.message)
        assert str(w.message).endswith(f" encountered in {name}")
        assert str(w.message).split(" encountered")[0] in ("divide by zero", "invalid value", "overflow")


@pytest.mark.parametrize("case", CASES)
def test_warning_points_at_the_callers_line_and_names_the_function(case):
    name, call = CASES[case]
    assert_at_callers_line(recorded(call), call, name)


def caller_of_a_helper():
    return helper_in_user_code()


def helper_in_user_code():
    return qk.slerp(ZERO, ZERO, 0.5, spins=1)


def test_warning_points_at_the_innermost_frame_outside_quatkit():
    (w, *_) = recorded(caller_of_a_helper)
    assert (w.filename, w.lineno) == (__file__, helper_in_user_code.__code__.co_firstlineno + 1)


def test_warnings_as_errors_raise_the_public_functions_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(RuntimeWarning, match=r"^(divide by zero|invalid value) encountered in interpolate$"):
            CASES["interpolate"][1]()


@pytest.mark.parametrize("case", ["keyword", "slerp-spins", "interpolate", "integrate_path", "bare"])
def test_raise_mode_names_the_public_function(case):
    name, call = CASES[case]
    with np.errstate(all="raise"):
        with pytest.raises(FloatingPointError, match=rf"^(divide by zero|invalid value) encountered in {name}$"):
            call()


@pytest.mark.parametrize("case", ["keyword", "slerp-spins", "interpolate", "align_vectors"])
def test_ignore_mode_stays_silent(case):
    _, call = CASES[case]
    with np.errstate(all="ignore"):
        caught = recorded(call)
        result = call()
    assert caught == []
    assert np.isnan(result).all()


def test_users_errcall_receives_what_numpy_gives_it():
    seen = []
    with np.errstate(all="call", call=lambda kind, flag: seen.append(kind)):
        caught = recorded(CASES["power"][1])
        seen_raw = seen[:]
        seen.clear()
        qk.ufuncs.power(ZERO, -1.0)  # the ufunc alone, no façade
    assert caught == []
    assert seen_raw == seen == ["divide by zero", "invalid value"]


def test_users_errcall_for_one_kind_and_warnings_for_the_others():
    seen = []
    _, call = CASES["power"]
    with np.errstate(divide="call", invalid="warn", call=lambda kind, flag: seen.append(kind)):
        caught = recorded(call)
    assert seen == ["divide by zero"]
    assert [str(w.message) for w in caught] == ["invalid value encountered in power"]
    assert_at_callers_line(caught, call, "power")


def test_log_mode_writes_to_the_users_log():
    class Log:
        def __init__(self):
            self.lines = []

        def write(self, message):
            self.lines.append(message)

    log = Log()
    with np.errstate(all="log", call=log):
        CASES["integrate_path"][1]()
    assert len(log.lines) == 1 and "invalid value" in log.lines[0]


def test_print_mode_prints(capfd):
    with np.errstate(all="print"):
        CASES["integrate_path"][1]()
    assert "invalid value encountered in integrate_path" in capfd.readouterr().err


def test_a_changed_mode_is_seen_on_the_next_call():
    name, call = CASES["slerp-spins"]
    assert recorded(call)
    with np.errstate(all="ignore"):
        assert recorded(call) == []
    with np.errstate(invalid="raise", divide="ignore"):
        with pytest.raises(FloatingPointError, match=f"invalid value encountered in {name}"):
            call()
    assert_at_callers_line(recorded(call), call, name)


@pytest.mark.parametrize("case", ["keyword", "slerp-spins", "interpolate"])
def test_without_numpys_error_state_variable_the_public_errstate_does_the_same(case, monkeypatch):
    # numpy 1.x has no error-state context variable: the façade uses np.errstate.
    monkeypatch.setattr(dispatch, "_extobj_contextvar", None)
    name, call = CASES[case]
    assert_at_callers_line(recorded(call), call, name)
    with np.errstate(all="raise"):
        with pytest.raises(FloatingPointError, match=f"encountered in {name}$"):
            call()


def test_warning_state_is_restored_after_the_call():
    before = (np.geterr(), np.geterrcall())
    recorded(CASES["interpolate"][1])
    with np.errstate(all="raise"), pytest.raises(FloatingPointError):
        CASES["keyword"][1]()
    assert (np.geterr(), np.geterrcall()) == before


def test_each_thread_keeps_its_own_error_mode():
    # numpy's error state is per thread (and per context): one thread's "raise" must
    # not leak into another's "ignore" through the state the façade runs its ufuncs in.
    _, call = CASES["slerp-spins"]
    failures = []

    def raising():
        with np.errstate(all="raise"):
            for _ in range(300):
                try:
                    call()
                    failures.append("no FloatingPointError under 'raise'")
                except FloatingPointError:
                    pass

    def ignoring():
        with np.errstate(all="ignore"):
            for _ in range(300):
                try:
                    assert np.isnan(call()).all()
                except FloatingPointError:
                    failures.append("FloatingPointError under 'ignore'")

    threads = [threading.Thread(target=raising), threading.Thread(target=ignoring)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert failures == []
