"""The timing harness: medians of batched samples, paired sampling, and the two checks
that are not table rows (the cost of a call on one element, two threads against one).

Times are medians of samples with the garbage collector off. A short call is batched
so that a sample lasts at least MIN_SAMPLE_SECONDS, the batch sized from warm calls by
doubling runs (timeit's autorange). Two calls whose ratio is wanted (quatkit and its
copy limit, the façade and the raw ufunc, two threads and one) are sampled
alternately, and the ratio reported is the median of the pairs' ratios: on a shared
machine the load changes from one second to the next, and a pair measured back to
back sees the same load.
"""

from __future__ import annotations

import gc
import math
import time
from dataclasses import dataclass, replace

import numpy as np

from benchmarks import bench_algebra, bench_rotation
from benchmarks.suite import Rotation, Samples, as_tuple, npq
from benchmarks.targets import THREAD_SCALING_N

MIN_SAMPLE_SECONDS = 2e-4  # short calls are batched so that each sample lasts at least this
MIN_SAMPLES, MAX_SAMPLES = 3, 50
# Pairs of a kernel and its copy limit at least: at 10⁷ a pair is long enough that the
# budget alone buys only a few, and the median of so few ratios moves a row between
# runs more than the differences the table is read for.
MIN_PAIRS = 5


@dataclass(frozen=True)
class Timing:
    budget: float = 0.03  # seconds of samples per measurement, at least MIN_SAMPLES of them
    repeats: int | None = None  # exactly this many samples instead, if given
    long_call: float = 0.25  # a call longer than this is timed once (its first run)


def one_sample(call, number: int) -> float:
    """Seconds taken by `number` calls of `call` in a row."""
    start = time.perf_counter()
    for _ in range(number):
        call()
    return time.perf_counter() - start


def batch_size(call, first: float) -> int:
    """How many calls one sample runs: enough to last MIN_SAMPLE_SECONDS, counted on warm
    calls. `first` is the warm-up's time. The warm-up alone is a poor guide to a short
    call: a batch sized from it varies by orders of magnitude from one measurement to
    the next, and in a short batch the first call after the other side of a pair
    (caches and branch history left to it) weighs as much as the façade's overhead."""
    if first >= MIN_SAMPLE_SECONDS:
        return 1
    number = 1
    while True:  # doubling runs of warm calls until one lasts half a sample
        elapsed = one_sample(call, number)
        if elapsed >= MIN_SAMPLE_SECONDS / 2:
            return max(1, math.ceil(MIN_SAMPLE_SECONDS * number / elapsed))
        number *= 2


def enough(count: int, spent: float, budget: float, timing: Timing, least: int = MIN_SAMPLES) -> bool:
    """Whether `count` samples that took `spent` seconds end a measurement of this budget."""
    if timing.repeats is not None:
        return count >= timing.repeats
    return (spent >= budget and count >= least) or count >= MAX_SAMPLES


class _CollectorOff:
    """The garbage collector off inside the block (a collection inside a sample is
    noise that can be avoided), restored on leaving it."""

    def __enter__(self):
        self.was_enabled = gc.isenabled()
        gc.disable()

    def __exit__(self, *exc):
        if self.was_enabled:
            gc.enable()


def seconds_per_call(call, timing: Timing) -> tuple[float, int]:
    """(median wall time of one `call()` in seconds, number of samples).

    The first call is a warm-up (caches, lazy initialisation) and sizes the batches.
    Samples are then taken until `timing.budget` seconds are spent and there are at
    least MIN_SAMPLES (at most MAX_SAMPLES), or exactly `timing.repeats`. Without
    --repeats, a call longer than the budget counts its warm-up as a sample (at that
    length a second run is no warmer), and one longer than `long_call` is not
    repeated at all, so that the slowest NumPy and peer calls at large N do not hold
    up the run.
    """
    with _CollectorOff():
        start = time.perf_counter()
        call()
        first = time.perf_counter() - start
        if timing.repeats is None and first > timing.long_call:
            return first, 1
        number = batch_size(call, first)
        samples = [first] if (timing.repeats is None and first > timing.budget) else []
        spent = 0.0
        while not enough(len(samples), spent, timing.budget, timing):
            elapsed = one_sample(call, number)
            samples.append(elapsed / number)
            spent += elapsed
        return float(np.median(samples)), len(samples)


def paired_seconds(call, reference, timing: Timing) -> tuple[float, float, float, int]:
    """(median time of `call`, median time of `reference`, median of their ratios
    reference / call, number of pairs), sampled alternately. Batching, warm-up and
    stopping rules as in seconds_per_call, with the budget spent on pairs, and at
    least MIN_PAIRS of them."""
    with _CollectorOff():
        numbers = [batch_size(f, one_sample(f, 1)) for f in (call, reference)]
        pairs: list[tuple[float, float]] = []
        spent = 0.0
        while not enough(len(pairs), spent, 2 * timing.budget, timing, MIN_PAIRS):
            elapsed = [one_sample(f, number) for f, number in zip((call, reference), numbers)]
            pairs.append((elapsed[0] / numbers[0], elapsed[1] / numbers[1]))
            spent += sum(elapsed)
        ours = float(np.median([a for a, _ in pairs]))
        theirs = float(np.median([b for _, b in pairs]))
        ratio = float(np.median([b / a for a, b in pairs]))
        return ours, theirs, ratio, len(pairs)


def other_threads_cpu_ns() -> int:
    """CPU time (ns) used so far by this process's threads other than the calling one,
    those that have ended included: the process's CPU clock less the thread's own."""
    return time.process_time_ns() - time.thread_time_ns()


def wait_for_idle_threads(window: float = 0.005, busy: float = 0.2, longest: float = 0.5) -> float:
    """Wait (at most `longest` s) until the process's other threads use under `busy` of
    a CPU over `window` s; returns the seconds waited. OpenBLAS's threads spin for a
    while after a multi-threaded BLAS call (SciPy's and numpy-quaternion's rotations
    of many points are matrix products), on the core that quatkit's second thread and
    the copy limit's second half need: timed then, the next case would measure the
    spinning rather than itself."""
    start = time.perf_counter()
    before, then = other_threads_cpu_ns(), start
    while then - start < longest:
        time.sleep(window)
        after, now = other_threads_cpu_ns(), time.perf_counter()
        if after - before < busy * (now - then) * 1e9:
            break
        before, then = after, now
    return time.perf_counter() - start


# --------------------------------------------------------------------------- small call


UFUNC_CALL, FACADE_CALL = "quatkit.ufuncs.rotate", "quatkit.rotate (facade)"
NUMPY_GUFUNC_CALL = "np.matmul(3x3, 3), floor"  # numpy's own gufunc on as little data


def small_call(ufuncs, facade, timing: Timing) -> dict:
    """µs per call on one quaternion and one point (float64): the cost of a call itself."""
    rng = np.random.default_rng(0)
    q = bench_algebra.normalize(rng.standard_normal(4))
    v = rng.standard_normal(3)

    def raw():
        return ufuncs.rotate(q, v)

    calls, result = {}, {}
    if facade is None:
        calls[UFUNC_CALL] = raw
    else:
        # The façade against the raw ufunc alternately: its overhead is a small part of
        # a call, less than the load on a shared machine moves a call between two
        # measurements taken apart.
        wait_for_idle_threads()
        facade_s, raw_s = paired_seconds(lambda: facade.rotate(q, v), raw, timing)[:2]
        result = {UFUNC_CALL: raw_s * 1e6, FACADE_CALL: facade_s * 1e6}
    # numpy's own generalized ufunc on as little data: the floor a gufunc call can reach
    # on this machine and numpy (argument parsing, broadcasting, the iterator's set-up).
    m = np.eye(3)
    calls[NUMPY_GUFUNC_CALL] = lambda: np.matmul(m, v)
    calls["numpy baseline"] = lambda: bench_rotation.rotate(q, v)
    if Rotation is not None:
        calls["scipy"] = lambda: Rotation.from_quat(q).apply(v)
    if npq is not None:
        q_npq = npq.as_quat_array(q[[3, 0, 1, 2]])
        calls["numpy-quaternion"] = lambda: npq.rotate_vectors(q_npq, v)
    return result | {name: seconds_per_call(call, timing)[0] * 1e6 for name, call in calls.items()}


SMALL_CALL_SIZES = (1, 100)
LIST_CALLS = "lists"


def small_calls(ufuncs, facade, cases, sizes, timing: Timing) -> dict:
    """The façade's small calls against the raw ufunc, numpy-quaternion and np.matmul's
    floor, float64, µs per call: ``{"rows": [...], "matmul": µs, "lists": [...]}``.

    A row is a case with a façade call (Case.facade) at N = 1, and one with a
    numpy-quaternion peer at each N of SMALL_CALL_SIZES in `sizes`, on the case's own
    inputs: the façade paired with the raw ufunc, with np.matmul's call ("matmul", µs,
    and "facade_over_matmul", the median ratio) and with numpy-quaternion (on its own
    dtype, prepared untimed), so that each ratio is of calls sampled under the same load
    (None for a case without that peer)."""
    m, v = np.eye(3), np.ones(3)
    result: dict = {"rows": [], "lists": []}
    wait_for_idle_threads()

    def matmul():
        return np.matmul(m, v)

    result["matmul"] = seconds_per_call(matmul, timing)[0] * 1e6
    for n in (n for n in SMALL_CALL_SIZES if n in sizes):
        for case in cases:
            peer = next((p for p in case.peers if p.name == "numpy-quaternion"), None)
            function, raw = case.facade(facade), getattr(ufuncs, case.kernel)
            # Without the peer, a row at N = 1 of a kernel on single elements: not on a
            # sequence (a core dimension of its own length, as (n,3)), where one element is no call.
            if function is None or (peer is None and (n != 1 or any(c.isalpha() for c in raw.signature))):
                continue
            args = case.inputs(Samples(n, np.float64))
            facade_s, raw_s = paired_seconds(lambda: function(*args), lambda: raw(*args), timing)[:2]
            matmul_s, over_facade = paired_seconds(lambda: function(*args), matmul, timing)[1:3]
            row = {"case": case.name, "n": n, "facade": facade_s * 1e6, "raw": raw_s * 1e6,
                   "matmul": matmul_s * 1e6, "facade_over_matmul": 1 / over_facade,
                   "numpy-quaternion": None, "speedup_vs_numpy_quaternion": None}
            if peer is not None:
                prepared = peer.prepare(*args)
                peer_s, speedup = paired_seconds(lambda: function(*args), lambda: peer.run(*prepared), timing)[1:3]
                row |= {"numpy-quaternion": peer_s * 1e6, "speedup_vs_numpy_quaternion": speedup}
            result["rows"].append(row)
    # Python lists and tuples of one element, converted by the call.
    rng = np.random.default_rng(0)
    q = bench_algebra.normalize(rng.standard_normal(4))
    p = bench_algebra.normalize(rng.standard_normal(4))
    point = rng.standard_normal(3)
    for label, function, args in [
        ("rotate(list, list)", facade.rotate, (q.tolist(), point.tolist())),
        ("rotate(tuple, tuple)", facade.rotate, (tuple(q.tolist()), tuple(point.tolist()))),
        ("multiply(list, list)", facade.multiply, (q.tolist(), p.tolist())),
        ("multiply(list, ndarray)", facade.multiply, (q.tolist(), p)),
    ]:
        result["lists"].append({"call": label, "facade": seconds_per_call(lambda: function(*args), timing)[0] * 1e6})
    return result


# --------------------------------------------------------------------------- thread scaling


# The compute-bound kernels. The report gives, beside each speed-up, the fraction of the
# copy limit of its bytes that the two threads reach: near 1, a kernel is close to
# memory-bound at this N and a second thread has little left to gain.
THREAD_SCALING_KERNELS = ("slerp", "squad", "exp", "log", "power", "from_euler_xyz_extrinsic",
                          "to_euler_xyz_extrinsic")
# Seconds of pairs at least: a burst of steal time on the other vCPU of a shared VM can
# outlast the few pairs the default budget buys.
THREAD_SCALING_BUDGET = 0.3


def thread_scaling(ufuncs, timing: Timing, copy_limit) -> tuple[dict, dict]:
    """Two threads against one on THREAD_SCALING_KERNELS at THREAD_SCALING_N (float64,
    out= given). Same inputs, same process, the thread count set before each call
    (the pool keeps its threads), the two sampled alternately. Returns the speed-ups
    and the fractions of the copy limit (a roofline.CopyLimit) the two threads reach."""
    from quatkit import get_num_threads, set_num_threads

    n = THREAD_SCALING_N
    rng = np.random.default_rng(1)
    q = rng.standard_normal((n, 4))
    p = rng.standard_normal((n, 4))
    t = rng.uniform(0, 1, n)
    angles = rng.uniform(-3, 3, (n, 3))
    a, b = rng.standard_normal((2, n, 4))
    inputs = {"slerp": (p, q, t), "squad": (p, a, b, q, t), "exp": (q,), "log": (q,), "power": (q, t),
              "from_euler_xyz_extrinsic": (angles,), "to_euler_xyz_extrinsic": (q,)}
    pairs_timing = replace(timing, budget=max(timing.budget, THREAD_SCALING_BUDGET))
    before = get_num_threads()
    result, fractions = {}, {}
    try:
        for name in THREAD_SCALING_KERNELS:
            if not hasattr(ufuncs, name):
                continue
            ufunc, args = getattr(ufuncs, name), inputs[name]
            # Into preallocated outputs: a fresh result costs page faults that the
            # kernel serialises, whatever the thread count.
            outputs = tuple(np.empty_like(o) for o in as_tuple(ufunc(*args)))

            def on(threads, ufunc=ufunc, args=args, outputs=outputs):
                def run():
                    set_num_threads(threads)
                    ufunc(*args, out=outputs)
                return run

            wait_for_idle_threads()
            two_threads, _, result[name], _ = paired_seconds(on(2), on(1), pairs_timing)
            nbytes = sum(x.nbytes for x in args) + sum(o.nbytes for o in outputs)
            fractions[name] = copy_limit.seconds(nbytes)["copy"] / two_threads
    finally:
        set_num_threads(before)
    return result, fractions
