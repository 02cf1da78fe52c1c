"""Concurrency and processes: many Python threads at once, fork, interrupts, latency.

quatkit releases the GIL inside every call and splits large batches over its own
pool (quatkit.set_num_threads); each test runs with the pool at 1 and at 2 threads.
Nothing here may hang CI: threads are joined and processes waited for with timeouts,
and a watchdog dumps every thread's traceback and exits if a test blocks anyway.
"""

from __future__ import annotations

import _thread
import ctypes
import ctypes.util
import multiprocessing
import os
import platform
import re
import select
import signal
import threading
import time

import numpy as np
import pytest

import quatkit as qk
import reference as ref
from conftest import LARGE, assert_close, assert_same_results, quats, unit_quats, vectors

# Python 3.12+ warns that fork() in a process with threads (the pool's) may deadlock
# the child; the pool is built for exactly that, and the tests below prove it.
FORK_WARNING = "ignore:This process .* is multi-threaded, use of fork:DeprecationWarning"
TIMEOUT = 60.0


pytestmark = pytest.mark.usefixtures("watchdog")


@pytest.fixture(params=[1, 2], ids=lambda n: f"pool{n}")
def pool_threads(request):
    before = qk.get_num_threads()
    qk.set_num_threads(request.param)
    yield request.param
    qk.set_num_threads(before)


def frozen(a):
    a = np.ascontiguousarray(a)
    a.flags.writeable = False  # shared inputs: no call may write them
    return a


@pytest.fixture(scope="module")
def shared():
    """Read-only inputs shared by every thread, and the results of one serial call each."""
    rng = np.random.default_rng(77)
    n = 120_000  # large enough to be split over the pool
    q, p, v = frozen(quats(rng, n)), frozen(unit_quats(rng, n)), frozen(vectors(rng, n))
    jobs = {
        "rotate": (qk.rotate, (q, v), {}),
        "rotate one pose": (qk.rotate, (q[0], v), {}),
        "to_matrix": (qk.to_matrix, (q,), {}),
        "multiply": (qk.multiply, (p, q), {}),
        "to_euler": (qk.to_euler, (q, "ZXY"), {}),
        "exp": (qk.exp, (p,), {}),
        "to_axis_angle": (qk.to_axis_angle, (q,), {}),
        "normalize small": (qk.normalize, (q[:5],), {}),
        "angular_distance one": (qk.angular_distance, (p[7], q[9]), {}),
    }
    before = qk.get_num_threads()
    qk.set_num_threads(1)
    expected = {name: f(*args, **kw) for name, (f, args, kw) in jobs.items()}
    qk.set_num_threads(before)
    return jobs, expected


def as_tuple(result):
    return result if isinstance(result, tuple) else (result,)


def assert_identical(got, expected):
    # Bit for bit: results do not depend on the thread count or on other callers.
    for g, e in zip(as_tuple(got), as_tuple(expected)):
        np.testing.assert_array_equal(g, e)


def run_threads(targets):
    """Start one daemon thread per target, all released at once; re-raise the first
    error; fail (instead of hanging) if any is still running after TIMEOUT."""
    barrier = threading.Barrier(len(targets))
    errors = []

    def wrap(target):
        try:
            barrier.wait(TIMEOUT)
            target()
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=wrap, args=(t,), daemon=True) for t in targets]
    for t in threads:
        t.start()
    deadline = time.monotonic() + TIMEOUT
    for t in threads:
        t.join(max(0.0, deadline - time.monotonic()))
    assert not any(t.is_alive() for t in threads), "threads still running: deadlock or hang"
    if errors:
        raise errors[0]


# ------------------------------------------------------------ Python threads


def test_many_threads_on_shared_inputs(shared, pool_threads):
    jobs, expected = shared
    names = list(jobs)

    def worker(offset):
        def run():
            for k in range(2 * len(names)):
                name = names[(offset + k) % len(names)]
                f, args, kw = jobs[name]
                assert_identical(f(*args, **kw), expected[name])

        return run

    run_threads([worker(i) for i in range(8)])


def test_concurrent_calls_from_python_threads(rng):
    from concurrent.futures import ThreadPoolExecutor

    qs = [quats(rng, LARGE // 2) for _ in range(4)]
    vs = [vectors(rng, LARGE // 2) for _ in range(4)]
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(qk.rotate, qs, vs))
    for q, v, got in zip(qs, vs, results):
        assert_same_results(got, qk.rotate(q, v))
        assert_close(got[:100], ref.rotate(q[:100], v[:100]), scale=5)


def test_threads_writing_disjoint_slices_of_one_out(shared, pool_threads):
    jobs, expected = shared
    f, (q, v), _ = jobs["rotate"]
    out = np.full(v.shape, np.nan)
    chunks = np.array_split(np.arange(len(v)), 6)
    run_threads([lambda c=c: f(q[c[0] : c[-1] + 1], v[c[0] : c[-1] + 1], out=out[c[0] : c[-1] + 1]) for c in chunks])
    assert_identical(out, expected["rotate"])


def test_set_num_threads_while_other_threads_compute(shared):
    jobs, expected = shared
    before = qk.get_num_threads()
    stop = threading.Event()

    def worker(name):
        def run():
            f, args, kw = jobs[name]
            while not stop.is_set():
                assert_identical(f(*args, **kw), expected[name])

        return run

    def switcher():
        try:
            for k in range(40):
                qk.set_num_threads(1 + k % 3)
                time.sleep(0.005)
        finally:
            stop.set()

    try:
        run_threads([worker("rotate"), worker("to_matrix"), worker("exp"), switcher])
    finally:
        qk.set_num_threads(before)


_CALIBRATED: dict = {}


def long_call(target_seconds=0.3):
    """A call that takes about ``target_seconds`` (calibrated on this machine, once per
    pool size), on broadcast inputs that take no memory: (function, args, expected
    result, seconds)."""
    key = (target_seconds, qk.get_num_threads())
    if key not in _CALIBRATED:
        _CALIBRATED[key] = _calibrate(target_seconds)
    return _CALIBRATED[key]


def _calibrate(target_seconds):
    q = np.broadcast_to(np.array([0.1, -0.5, 0.3, 0.8], np.float32), (1, 4))
    n = 100_000
    for _ in range(4):
        args = (np.broadcast_to(q, (n, 4)), np.broadcast_to(np.float32(0.3), (n,)))
        t0 = time.perf_counter()
        result = qk.power(*args)
        elapsed = time.perf_counter() - t0
        if elapsed > 0.6 * target_seconds or n >= 16_000_000:
            return qk.power, args, result, elapsed
        n = min(16_000_000, int(n * target_seconds / max(elapsed, 1e-4)))
    return qk.power, args, result, elapsed


def test_the_gil_is_released_during_a_call(pool_threads):
    f, args, expected, seconds = long_call()
    done = threading.Event()

    def call():
        try:
            assert_identical(f(*args), expected)
        finally:
            done.set()

    thread = threading.Thread(target=call, daemon=True)
    thread.start()
    count = 0
    while not done.is_set():  # pure Python: runs only while the other thread has let go of the GIL
        count += 1
    thread.join(TIMEOUT)
    # A call holding the GIL for ~0.3 s would leave this loop a switch interval (5 ms) at most.
    assert count > 10_000, (count, seconds)


# ------------------------------------------------------------ the thread count

MAX_THREADS = min(4 * (os.cpu_count() or 1), 1024)  # the documented maximum


def test_set_num_threads_accepts_numpy_integers_up_to_the_maximum():
    from quatkit.threads import MAX_NUM_THREADS

    assert MAX_NUM_THREADS == MAX_THREADS
    before = qk.get_num_threads()
    try:
        for n in (np.int64(2), np.int32(1), np.uint8(3), MAX_THREADS):
            qk.set_num_threads(n)
            assert qk.get_num_threads() == int(n) and type(qk.get_num_threads()) is int
    finally:
        qk.set_num_threads(before)


@pytest.mark.parametrize("n", [0, -1, MAX_THREADS + 1, 10**6, 10**30, np.int64(-5)])
def test_set_num_threads_refuses_counts_outside_one_to_the_maximum(n):
    before = qk.get_num_threads()
    expected = f"set_num_threads: `n` must be an integer from 1 to {MAX_THREADS} (4 × os.cpu_count(), at most 1024), got {int(n)}"
    with pytest.raises(ValueError, match=f"^{re.escape(expected)}$"):
        qk.set_num_threads(n)
    assert qk.get_num_threads() == before


@pytest.mark.parametrize("n", [True, np.bool_(True), 2.0, np.float64(2), "2", None])
def test_set_num_threads_refuses_what_is_not_an_integer(n):
    with pytest.raises(TypeError, match=rf"^set_num_threads: `n` must be an integer, got {type(n).__name__}$"):
        qk.set_num_threads(n)


def threads_in_a_fresh_process(value):
    """(get_num_threads(), warning messages) of a new interpreter importing quatkit with
    QUATKIT_NUM_THREADS=value."""
    import json
    import subprocess
    import sys

    code = (
        "import json, warnings\n"
        "with warnings.catch_warnings(record=True) as caught:\n"
        "    warnings.simplefilter('always')\n"
        "    import quatkit as qk\n"
        "print(json.dumps([qk.get_num_threads(), [str(w.message) for w in caught if w.category is RuntimeWarning]]))\n"
    )
    package_root = os.path.dirname(os.path.dirname(os.path.abspath(qk.__file__)))
    env = dict(os.environ, QUATKIT_NUM_THREADS=value, PYTHONPATH=package_root)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True, timeout=60)
    count, messages = json.loads(out.stdout)
    return count, messages


@pytest.mark.parametrize("value", ["1", "3", f" {MAX_THREADS}\n"])
def test_quatkit_num_threads_within_the_bounds_is_used(value):
    assert threads_in_a_fresh_process(value) == (int(value), [])


@pytest.mark.parametrize("value", [str(MAX_THREADS + 1), "1000000", "0", "-2", "four", "2.5", "3x", ""])
def test_quatkit_num_threads_outside_the_bounds_is_ignored_with_a_warning(value):
    default = len(os.sched_getaffinity(0))
    count, messages = threads_in_a_fresh_process(value)
    assert count == default
    expected = (f"QUATKIT_NUM_THREADS must be an integer from 1 to {MAX_THREADS} (4 × os.cpu_count(), at most 1024), "
                f"got {value!r}; ignored: quatkit uses {default} threads")
    assert messages == [expected]


# ------------------------------------------------------------------- fork


def child_work(conn):
    try:
        rng = np.random.default_rng(3)
        q, v = quats(rng, 150_000), vectors(rng, 150_000)
        conn.send((qk.get_num_threads(), qk.rotate(q, v), qk.to_matrix(q[:1000]), qk.normalize(q[:3])))
    except BaseException as exc:  # noqa: BLE001 - sent to the parent
        conn.send(exc)
    finally:
        conn.close()


def run_children(count=1):
    """``count`` fork children running child_work; their results (a hang fails)."""
    ctx = multiprocessing.get_context("fork")
    pipes, procs = [], []
    for _ in range(count):
        parent, child = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=child_work, args=(child,), daemon=True)
        proc.start()
        child.close()
        pipes.append(parent)
        procs.append(proc)
    results = []
    for parent, proc in zip(pipes, procs):
        if not parent.poll(TIMEOUT):
            proc.kill()
            pytest.fail("a forked child hung")
        results.append(parent.recv())
        proc.join(TIMEOUT)
        assert proc.exitcode == 0
    for r in results:
        if isinstance(r, BaseException):
            raise r
    return results


def expected_child_results():
    rng = np.random.default_rng(3)
    q, v = quats(rng, 150_000), vectors(rng, 150_000)
    return qk.rotate(q, v), qk.to_matrix(q[:1000]), qk.normalize(q[:3])


@pytest.mark.filterwarnings(FORK_WARNING)
def test_fork_after_the_pool_has_started(shared, pool_threads):
    jobs, expected = shared
    f, args, kw = jobs["rotate"]
    assert_identical(f(*args, **kw), expected["rotate"])  # the pool's workers now exist
    want = expected_child_results()
    for threads, *got in run_children(2):
        assert threads == pool_threads  # the setting survives fork
        assert_identical(tuple(got), want)


@pytest.mark.parametrize("pause", [0.0, 1e-4, 5e-3])  # within and past the workers' 2 ms spin
def test_calls_split_or_not_as_the_pool_wakes_give_the_same_bits(pool_threads, pause):
    # Batches of a few thousand elements are shared in pieces with a worker that joins
    # whenever it is awake: at once after a call (workers spin for a while), late or
    # not at all after a pause that put it to sleep. Pauses longer and shorter than
    # that spin make a run of calls go through cold, waking and warm pools in turn, so
    # the pieces fall differently from call to call. Every call must give the bits of
    # the unsplit one-thread call.
    rng = np.random.default_rng(11)
    q, v = quats(rng, 12_000), vectors(rng, 12_000)
    before = qk.get_num_threads()
    qk.set_num_threads(1)
    try:
        want = [qk.rotate(q[:n], v[:n]) for n in (3000, 7000, 12_000)], qk.to_rotvec(q)
    finally:
        qk.set_num_threads(before)
    for _ in range(40):
        for n, expected in zip((3000, 7000, 12_000), want[0]):
            assert_identical(qk.rotate(q[:n], v[:n]), expected)
        assert_identical(qk.to_rotvec(q), want[1])
        time.sleep(pause)


@pytest.mark.parametrize("pause", [0.0, 1e-4, 5e-3])  # within and past the workers' 2 ms spin
def test_a_flag_raised_in_any_piece_reaches_numpy(pool_threads, pause):
    # The pieces a worker takes depend on when it wakes, so a bad row anywhere, in a
    # batch of any size the pool shares, must raise numpy's warning or error whichever
    # thread computed it; and the batch without it must raise nothing.
    rng = np.random.default_rng(12)
    q = quats(rng, 60_000)
    for _ in range(25):
        n = int(rng.integers(3_000, len(q)))
        row = int(rng.integers(0, n))
        bad = q[:n].copy()
        bad[row] = 0.0
        with np.errstate(all="raise"):
            qk.log(q[:n])
            with pytest.raises(FloatingPointError):
                qk.log(bad)
        time.sleep(pause)


@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="FE_UPWARD's value is x86's")
def test_workers_compute_under_the_callers_rounding_mode():
    # The workers exist before the caller changes its rounding mode (a library built
    # with -ffast-math changes FTZ/DAZ the same way): the elements they compute must
    # still be rounded as the caller's are, so that the bits match one thread's.
    libm = ctypes.CDLL(ctypes.util.find_library("m"))
    fe_upward, fe_tonearest = 0x800, 0
    rng = np.random.default_rng(13)
    q, v = quats(rng, 200_000), vectors(rng, 200_000)
    before = qk.get_num_threads()
    try:
        qk.set_num_threads(1)
        nearest = qk.rotate(q, v)
        libm.fesetround(fe_upward)
        upward = qk.rotate(q, v)
        libm.fesetround(fe_tonearest)
        assert not np.array_equal(upward, nearest)  # the mode reaches the kernel
        qk.set_num_threads(2)
        assert_identical(qk.rotate(q, v), nearest)  # the workers are running now
        libm.fesetround(fe_upward)
        got = [qk.rotate(q, v) for _ in range(5)]
        libm.fesetround(fe_tonearest)
        for g in got:
            assert_identical(g, upward)
        assert_identical(qk.rotate(q, v), nearest)  # and back
    finally:
        libm.fesetround(fe_tonearest)
        qk.set_num_threads(before)


@pytest.mark.filterwarnings(FORK_WARNING)
def test_the_thread_count_survives_a_fork_of_a_fork(shared):
    # A child that forks again before it has used the pool passes the setting on.
    jobs, expected = shared
    before = qk.get_num_threads()
    qk.set_num_threads(3)
    try:
        f, args, kw = jobs["rotate"]
        assert_identical(f(*args, **kw), expected["rotate"])
        read_end, write_end = os.pipe()
        pid = os.fork()
        if pid == 0:  # the child forks at once, without a call of its own
            try:
                grandchild = os.fork()
                if grandchild == 0:
                    os.write(write_end, str(qk.get_num_threads()).encode())
                    os._exit(0)
                os.waitpid(grandchild, 0)
            finally:
                os._exit(0)
        os.close(write_end)
        ready, _, _ = select.select([read_end], [], [], TIMEOUT)
        if not ready:
            os.kill(pid, signal.SIGKILL)
            pytest.fail("a forked grandchild hung")
        reported = os.read(read_end, 16)
        os.close(read_end)
        os.waitpid(pid, 0)
        assert reported == b"3"
    finally:
        qk.set_num_threads(before)


def test_more_threads_than_cpus(shared):
    # Spinning threads yield, so a pool larger than the machine (QUATKIT_NUM_THREADS
    # above the CPU count, or other work taking cores) still finishes each call, with
    # the bits of the one-thread call, also from several Python threads at once.
    jobs, expected = shared
    before = qk.get_num_threads()
    qk.set_num_threads(2 * (os.cpu_count() or 1) + 1)
    try:
        def run():
            for name, (f, args, kw) in jobs.items():
                assert_identical(f(*args, **kw), expected[name])

        run_threads([run, run, run])
    finally:
        qk.set_num_threads(before)


@pytest.mark.filterwarnings(FORK_WARNING)
def test_fork_just_after_the_workers_were_woken(shared, pool_threads):
    # A call too short to split wakes the sleeping workers for the next call and
    # returns at once; a fork then copies a pool whose workers are waking up.
    rng = np.random.default_rng(12)
    q = quats(rng, 6000)
    want = expected_child_results()
    for _ in range(3):
        time.sleep(0.01)  # the workers' spin is over: the pool sleeps
        qk.to_rotvec(q)
        for threads, *got in run_children(1):
            assert threads == pool_threads
            assert_identical(tuple(got), want)


@pytest.mark.filterwarnings(FORK_WARNING)
def test_fork_while_another_thread_is_inside_a_call(shared):
    # The worst moment: the parent's pool is busy (its locks held) when fork() copies it.
    jobs, expected = shared
    before = qk.get_num_threads()
    qk.set_num_threads(2)
    stop = threading.Event()

    def busy():
        f, args, kw = jobs["to_matrix"]
        while not stop.is_set():
            assert_identical(f(*args, **kw), expected["to_matrix"])

    thread = threading.Thread(target=busy, daemon=True)
    thread.start()
    try:
        want = expected_child_results()
        for _ in range(3):
            for threads, *got in run_children(2):
                assert threads == 2
                assert_identical(tuple(got), want)
    finally:
        stop.set()
        thread.join(TIMEOUT)
        qk.set_num_threads(before)
    assert not thread.is_alive()


def pool_task(seed):
    rng = np.random.default_rng(seed)
    q, v = quats(rng, 50_000), vectors(rng, 50_000)
    return qk.rotate(q, v).sum(), qk.to_euler(q, "xyz").sum()


@pytest.mark.filterwarnings(FORK_WARNING)
def test_multiprocessing_pool_with_fork(shared, pool_threads):
    jobs, expected = shared
    f, args, kw = jobs["exp"]
    assert_identical(f(*args, **kw), expected["exp"])
    with multiprocessing.get_context("fork").Pool(2) as pool:
        got = pool.map_async(pool_task, range(4)).get(TIMEOUT)
    assert got == [pool_task(s) for s in range(4)]


# ------------------------------------------------------------- interrupts


@pytest.fixture
def sigint_handled():
    """Python's own SIGINT handler for the test: a process started in the background
    inherits SIGINT ignored, and then interrupt_main() does nothing."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def interrupt_after(seconds):
    timer = threading.Timer(seconds, _thread.interrupt_main)
    timer.daemon = True
    timer.start()
    return timer


def test_keyboard_interrupt_is_delivered_when_a_long_call_returns(pool_threads, sigint_handled):
    f, args, expected, seconds = long_call()
    out = np.full(expected.shape, np.nan, expected.dtype)
    timer = interrupt_after(seconds / 3)
    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        f(*args, out=out)
        # Not reached when the interrupt came during the call: it is raised as the call
        # returns. On a loaded machine the timer thread may only run after the call;
        # interrupt_main() does not wake a sleep, so wait in short sleeps.
        for _ in range(int((10 * seconds + 5) / 0.01)):
            time.sleep(0.01)
    elapsed = time.perf_counter() - t0
    timer.join(TIMEOUT)
    # The call ran to its end (out complete and right), and the interrupt came promptly.
    assert_identical(out, expected)
    assert elapsed < 5 * seconds + 1.0, (elapsed, seconds)  # generous: a shared machine stalls calls
    assert_identical(f(*args), expected)  # and nothing is left broken


def test_sigalrm_handler_runs_when_a_long_call_returns(pool_threads):
    f, args, expected, seconds = long_call()
    out = np.full(expected.shape, np.nan, expected.dtype)

    def handler(signum, frame):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, handler)
    try:
        t0 = time.perf_counter()
        with pytest.raises(KeyboardInterrupt):
            signal.setitimer(signal.ITIMER_REAL, seconds / 3)
            f(*args, out=out)
            time.sleep(10 * seconds + 5)
        elapsed = time.perf_counter() - t0
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert_identical(out, expected)
    assert elapsed < 5 * seconds + 1.0, (elapsed, seconds)  # generous: a shared machine stalls calls
    assert_identical(f(*args), expected)


# ----------------------------------------------------------------- latency


def best_of(repeats, f, *args):
    best = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        f(*args)
        best = min(best, time.perf_counter() - t0)
    return best


def test_small_calls_are_cheap(pool_threads):
    # A single element costs the façade and numpy's dispatch, no thread wake-up.
    q, v = np.array([0.1, 0.2, 0.3, 0.9]), np.array([1.0, 2.0, 3.0])
    for f, args in [(qk.rotate, (q, v)), (qk.to_matrix, (q,)), (qk.to_euler, (q, "xyz"))]:
        assert best_of(200, f, *args) < 200e-6


def test_time_grows_with_the_data_only(pool_threads):
    # No fixed waits: 4x the data takes about 4x the time, and a batch just above the
    # size at which the pool is considered costs no wake-up latency worth a millisecond.
    rng = np.random.default_rng(1)
    q, v = quats(rng, 400_000), vectors(rng, 400_000)
    small = best_of(5, qk.rotate, q[:100_000], v[:100_000])
    large = best_of(5, qk.rotate, q, v)
    assert large < 8 * small + 2e-3, (small, large)
    mid = best_of(30, qk.rotate, q[:3000], v[:3000])
    assert mid < 2e-3, mid


def test_a_call_does_not_wait_for_another_threads_pool(shared):
    # While one Python thread's long call holds the pool, a short call from another
    # thread runs on its own thread at once instead of queueing behind it.
    before = qk.get_num_threads()
    qk.set_num_threads(2)
    try:
        f, args, expected, seconds = long_call(0.6)
        ends = {}
        started = threading.Event()

        def long():
            started.set()
            f(*args)
            ends["long"] = time.perf_counter()

        def short():
            started.wait(TIMEOUT)
            time.sleep(seconds / 10)  # the long call is under way
            jobs, want = shared
            g, gargs, kw = jobs["rotate"]  # big enough to want the pool itself
            assert_identical(g(*gargs, **kw), want["rotate"])
            ends["short"] = time.perf_counter()

        run_threads([long, short])
        assert ends["short"] < ends["long"], ends
    finally:
        qk.set_num_threads(before)
