"""quatkit's main benchmark: every kernel against the pure-NumPy baseline, the installed
peers (SciPy's Rotation, numpy-quaternion) and the memory-bandwidth limit.

    PYTHONPATH=python python3 -m benchmarks.run        # the default set, a minute or two
    PYTHONPATH=python python3 -m benchmarks.run --quick --ops rotate,multiply --dtypes float64
    PYTHONPATH=python python3 -m benchmarks.run --compare-max-n 1e7   # NumPy and peers at 10⁷ too

Before timing, each case is checked once: quatkit and every peer must agree with the
baseline, and a disagreement is printed loudly (and makes the exit status 1). Then each
(op, N, dtype) prints a progress line to stderr, and at the end one table goes to
stdout: time per element, speed-up over NumPy and over the fastest peer, fraction of
the copy limit, and the verdict where one of issue 5's targets applies. The results
go to JSON and a PNG (throughput against N, one panel per op, the copy limit as the
roofline).

Times are medians of repeats (the machine is shared and noisy), with the garbage
collector off. quatkit is timed twice: writing into preallocated arrays (`out=`, the
kernel's own throughput, like a copy into an existing array: "ns/elt" and "copy
frac") and allocating its result as a user's call does (for the speed-ups, since the
baseline and the peers allocate theirs).
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import platform
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from benchmarks import baseline
from benchmarks.cases import CASES, Case, Rotation, Samples, npq

RESULTS_DIR = Path(__file__).resolve().parent / "results"
DEFAULT_SIZES = [1, 10**2, 10**4, 10**6, 10**7]
QUICK_SIZES = [1, 10**2, 10**4, 10**6]
CHECK_SIZE = 1000  # elements in the one-off correctness check of each case
TOLERANCE = {np.dtype(np.float32): {"rtol": 1e-4, "atol": 1e-5}, np.dtype(np.float64): {"rtol": 1e-9, "atol": 1e-11}}

# Issue 5's targets: a fraction of the copy limit for the memory-bound kernels, speed-ups
# for the transcendental ones, each at one N; and the cost of a call on one element.
MEMORY_TARGETS = {10**7: 0.9, 10**4: 0.5}
TRANSCENDENTAL_TARGET = (10**6, 15.0, 5.0)  # N, times faster than NumPy, than the best peer
SMALL_CALL_TARGET_US, FACADE_OVERHEAD_TARGET_US = 1.0, 0.2

UFUNC_CALL, FACADE_CALL = "quatkit.ufuncs.rotate", "quatkit.rotate (facade)"
NUMPY_GUFUNC_CALL = "np.matmul(3x3, 3), floor"  # numpy's own gufunc on as little data


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- quatkit


def import_quatkit(wait_seconds: float = 180.0):
    """(the module holding the raw ufuncs, the façade package or None).

    The extension may be missing or half-written for a few seconds while it is rebuilt,
    so an ImportError is retried for a while before giving up."""
    deadline = time.monotonic() + wait_seconds
    while True:
        try:
            try:
                from quatkit import ufuncs
            except ImportError:
                import quatkit._core as ufuncs
            import quatkit

            return ufuncs, (quatkit if hasattr(quatkit, "rotate") else None)
        except ImportError as error:
            if time.monotonic() > deadline:
                raise
            log(f"quatkit is not importable ({error}); retrying in 5 s")
            time.sleep(5)


def quatkit_version() -> str:
    import quatkit

    version = getattr(quatkit, "__version__", None)
    if version is None:
        from quatkit._version import __version__ as version
    return version


def quatkit_threads(ufuncs, facade):
    for module in (facade, ufuncs):
        if hasattr(module, "get_num_threads"):
            return module.get_num_threads()
    return None


# --------------------------------------------------------------------------- timing


MIN_SAMPLE_SECONDS = 2e-4  # short calls are batched so that each sample lasts at least this
MIN_SAMPLES, MAX_SAMPLES = 3, 50
# Pairs of the kernel and its copy limit: at 10⁷ a pair lasts 50-100 ms, so the budget
# alone gave 3, and the median of 3 ratios moved a row by ±15% between runs (from
# 0.75 to 1.1 of the copy limit for to_axis_angle); 5 cost some 5-10 s of a run.
MIN_PAIRS = 5


@dataclass(frozen=True)
class Timing:
    budget: float = 0.03  # seconds of samples per measurement, at least MIN_SAMPLES of them
    repeats: int | None = None  # exactly this many samples instead, if given
    long_call: float = 0.25  # a call longer than this is timed once (its first run)


def batch_size(call, first: float) -> int:
    """How many calls one sample runs: enough to last MIN_SAMPLE_SECONDS, counted on warm
    calls. `first` is the warm-up's time. The warm-up alone is a poor guide to a short
    call: sized from it, the batches of the same 0.65 µs call came out anywhere from 3
    to 200 calls, and in a short batch the first call after the other side of a pair
    (caches and branch history left to it) counted up to 0.1 µs a call, as much as the
    façade's whole overhead."""
    if first >= MIN_SAMPLE_SECONDS:
        return 1
    number = 1
    while True:  # doubling runs of warm calls until one lasts half a sample (timeit's autorange)
        elapsed = one_sample(call, number)
        if elapsed >= MIN_SAMPLE_SECONDS / 2:
            return max(1, math.ceil(MIN_SAMPLE_SECONDS * number / elapsed))
        number *= 2


def one_sample(call, number: int) -> float:
    """Seconds taken by `number` calls of `call` in a row."""
    start = time.perf_counter()
    for _ in range(number):
        call()
    return time.perf_counter() - start


def enough(count: int, spent: float, budget: float, timing: Timing, least: int = MIN_SAMPLES) -> bool:
    """Whether `count` samples that took `spent` seconds end a measurement of this budget."""
    if timing.repeats is not None:
        return count >= timing.repeats
    return (spent >= budget and count >= least) or count >= MAX_SAMPLES


def seconds_per_call(call, timing: Timing) -> tuple[float, int]:
    """(median wall time of one `call()` in seconds, number of samples).

    The first call is a warm-up (caches, lazy initialisation) and sizes the batches:
    a short call runs `number` times per sample so that the clock's resolution and the
    loop do not count. Samples are then taken until `timing.budget` seconds are spent
    and there are at least MIN_SAMPLES (at most MAX_SAMPLES), or exactly
    `timing.repeats`. Without --repeats, a call longer than the budget counts its
    warm-up as a sample (at that length a second run is no warmer), and one longer
    than `long_call` is not repeated at all: the slowest NumPy and peer calls take
    most of a second at N = 10⁶, and the default run must stay near a minute.
    """
    gc_was_enabled = gc.isenabled()
    gc.disable()  # a collection inside a sample is noise we can avoid
    try:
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
    finally:
        if gc_was_enabled:
            gc.enable()


def paired_seconds(call, reference, timing: Timing) -> tuple[float, float, float, int]:
    """(median time of `call`, median time of `reference`, median of their ratios
    reference / call, number of pairs), sampled alternately: on a shared machine the
    load changes from one second to the next, and a pair measured back to back sees the
    same load, so their ratio is steadier than a ratio of times taken apart. Batching,
    warm-up and stopping rules as in seconds_per_call, with the budget spent on pairs,
    and at least MIN_PAIRS of them."""
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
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
    finally:
        if gc_was_enabled:
            gc.enable()


class CopyLimit:
    """Time of np.copyto of `nbytes` from one array into another, the memory-bandwidth
    bound of a kernel whose inputs and outputs add up to that many bytes. The faster of
    one thread and two Python threads each copying half (np.copyto releases the GIL),
    so that a kernel using both cores is held to a limit that uses both too.

    One measurement serves every case whose byte count is the same to 3 significant
    digits (a broadcast quaternion's 32 bytes do not change a copy's time), with a
    double budget, since each one is the yardstick of several cases.

    The two buffers are reserved once per N for the largest case and written at once:
    first touching memory costs this machine more than the kernels take (0.2-2 GB/s),
    so it must neither be timed nor paid again for every case. quatkit's out= arrays
    are carved from the destination buffer for the same reason (the copy overwrites
    them, which does not matter)."""

    def __init__(self, timing: Timing):
        self.timing = Timing(timing.budget * 2, timing.repeats, timing.long_call)
        self.src = self.dst = np.empty(0, np.uint8)
        self.pool = ThreadPoolExecutor(max_workers=1)  # the second thread; the caller is the first
        self.cache: dict[float, dict] = {}

    def reserve(self, nbytes: int) -> None:
        nbytes += 4096  # room for aligning the carved arrays
        if nbytes > self.src.size:
            self.src = self.dst = None  # let the old pair go before the new one is touched
            self.src = np.full(nbytes, 1, np.uint8)
            self.dst = np.full(nbytes, 2, np.uint8)

    def carve(self, specs) -> tuple:
        """Arrays of the given (shape, dtype)s, 64-byte aligned, in the destination buffer."""
        arrays, offset = [], 0
        for shape, dtype in specs:
            offset = -(-offset // 64) * 64
            size = math.prod(shape) * np.dtype(dtype).itemsize
            arrays.append(self.dst[offset:offset + size].view(dtype).reshape(shape))
            offset += size
        return tuple(arrays)

    def copies(self, nbytes: int):
        """(one-thread copy, two-thread copy) of `nbytes` between the reserved buffers."""
        self.reserve(nbytes)
        src, dst = self.src[:nbytes], self.dst[:nbytes]
        half = nbytes // 2

        def two_threads():
            other = self.pool.submit(np.copyto, dst[half:], src[half:])
            np.copyto(dst[:half], src[:half])
            other.result()

        return (lambda: np.copyto(dst, src)), two_threads

    def call(self, nbytes: int):
        """The faster of the two copies of `nbytes` (by seconds()), as a call to time again."""
        timing = self.seconds(nbytes)
        one, two = self.copies(nbytes)
        return one if timing["copy_1_thread"] <= timing["copy_2_threads"] else two

    def seconds(self, nbytes: int) -> dict:
        key = float(f"{nbytes:.3g}")
        if key not in self.cache:
            one_thread, two_threads = self.copies(nbytes)
            one, _ = seconds_per_call(one_thread, self.timing)
            two, _ = seconds_per_call(two_threads, self.timing)
            self.cache[key] = {"copy": min(one, two), "copy_1_thread": one, "copy_2_threads": two}
        return self.cache[key]


# --------------------------------------------------------------------------- correctness


def as_tuple(result) -> tuple:
    return result if isinstance(result, tuple) else (result,)


def disagreement(actual, expected, dtype, up_to_sign: bool) -> str | None:
    """None when every output agrees within the dtype's tolerance, else what differs.
    An output whose last axis has length 4 is a quaternion; with `up_to_sign` each one
    may match either q or −q (the same rotation)."""
    actual, expected = as_tuple(actual), as_tuple(expected)
    if len(actual) != len(expected):
        return f"{len(actual)} outputs, expected {len(expected)}"
    tolerance = TOLERANCE[np.dtype(dtype)]
    for index, (a, e) in enumerate(zip(actual, expected)):
        a, e = np.asarray(a, dtype=np.float64), np.asarray(e, dtype=np.float64)
        if a.shape != e.shape:
            return f"output {index}: shape {a.shape}, expected {e.shape}"
        is_quaternion = a.ndim > 0 and a.shape[-1] == 4
        close = np.isclose(a, e, equal_nan=True, **tolerance)
        difference = np.abs(a - e)
        if is_quaternion:
            close = close.all(axis=-1)
            difference = difference.max(axis=-1, initial=0)
            if up_to_sign:  # each quaternion against the nearer of e and −e
                close |= np.isclose(a, -e, equal_nan=True, **tolerance).all(axis=-1)
                difference = np.minimum(difference, np.abs(a + e).max(axis=-1, initial=0))
        elif a.ndim > 1:
            close = close.reshape(a.shape[0], -1).all(axis=-1)  # one verdict per element
        if not close.all():
            bad = close.size - np.count_nonzero(close)
            worst = np.nanmax(difference)
            return f"output {index}: {bad} of {close.size} elements differ (max |difference| {worst:.3g})"
    return None


def check_case(case: Case, ufunc, dtype, inputs_cache: dict) -> list[str]:
    """Compare quatkit and every peer with the baseline on CHECK_SIZE seeded inputs;
    the problems found, empty when all agree. Lets an exception from quatkit through
    (the case cannot be timed); a peer's is reported."""
    inputs = case.make_inputs(Samples(CHECK_SIZE, dtype, inputs_cache))
    expected = case.baseline(*inputs)
    name = np.dtype(dtype).name
    problems = []
    actual = ufunc(*inputs)
    problem = disagreement(actual, expected, dtype, up_to_sign=case.rotation_valued)
    if problem and not case.rotation_valued and disagreement(actual, expected, dtype, up_to_sign=True) is None:
        problem = "agrees only up to the sign of the quaternion; " + problem
    if problem:
        problems.append(f"MISMATCH quatkit vs NumPy baseline: {case.name} {name}: {problem}")
    for peer in case.peers:
        try:
            # Peers may return either sign of a quaternion, and are held to our dtype's
            # tolerance (the libraries compute in float64).
            problem = disagreement(peer.result(peer.run(*peer.prepare(*inputs))), expected, dtype, up_to_sign=True)
        except Exception as error:  # a broken peer call is reported, not fatal
            problem = f"raised {type(error).__name__}: {error}"
        if problem:
            problems.append(f"peer differs from the NumPy baseline: {peer.name} on {case.name} {name}: {problem}")
    return problems


# --------------------------------------------------------------------------- one case


@dataclass(frozen=True)
class Layout:
    """A case's arrays for one dtype, read off a call on one element: its outputs'
    trailing shapes and dtypes, and its input+output bytes as fixed + per_element × N
    (arrays with a leading axis of 1 there grow with N; a broadcast quaternion does not)."""

    outputs: tuple
    fixed_bytes: int
    bytes_per_element: int

    @classmethod
    def of(cls, case: Case, ufunc, dtype) -> Layout:
        inputs = case.make_inputs(Samples(1, dtype, {}))
        outputs = as_tuple(ufunc(*inputs))
        grows = [a for a in inputs + outputs if a.ndim and a.shape[0] == 1]
        fixed = [a for a in inputs + outputs if not (a.ndim and a.shape[0] == 1)]
        return cls(tuple((o.shape[1:], o.dtype) for o in outputs),
                   sum(a.nbytes for a in fixed), sum(a.nbytes for a in grows))

    def bytes_at(self, n: int) -> int:
        return self.fixed_bytes + self.bytes_per_element * n


@dataclass
class SizeCache:
    """What the cases of one N share: their inputs (drawn once for all cases and both
    dtypes) and the times of float64-only peers."""

    inputs: dict = field(default_factory=dict)
    peer_times: dict = field(default_factory=dict)


def other_threads_cpu_ns() -> int:
    """CPU time (ns) used so far by this process's threads other than the calling one,
    those that have ended included: the process's CPU clock less the thread's own."""
    return time.process_time_ns() - time.thread_time_ns()


def wait_for_idle_threads(window: float = 0.005, busy: float = 0.2, longest: float = 0.5) -> float:
    """Wait (at most `longest` s) until the process's other threads use under `busy` of
    a CPU over `window` s; returns the seconds waited. OpenBLAS's threads spin for
    about 0.1 s after a multi-threaded BLAS call (SciPy's and numpy-quaternion's
    rotations of 10⁶ points are matrix products), on the core that quatkit's second
    thread and the copy limit's second half need: timed then, the next case would
    measure the spinning rather than itself."""
    start = time.perf_counter()
    before, then = other_threads_cpu_ns(), start
    while then - start < longest:
        time.sleep(window)
        after, now = other_threads_cpu_ns(), time.perf_counter()
        if after - before < busy * (now - then) * 1e9:
            break
        before, then = after, now
    return time.perf_counter() - start


def measure_case(case: Case, ufunc, layout: Layout, n: int, dtype, cache: SizeCache, copy_limit: CopyLimit,
                 timing: Timing, compare: bool, peers: bool) -> dict:
    """Time one (case, N, dtype): quatkit and its copy limit always; with `compare`,
    quatkit's allocating call, the baseline and (with `peers`) the peers too."""
    inputs = case.make_inputs(Samples(n, dtype, cache.inputs))
    outputs = copy_limit.carve([((n,) + shape, out_dtype) for shape, out_dtype in layout.outputs])
    try:
        ufunc(*inputs, out=outputs)
    except ValueError:  # outputs not shaped (N, ...), e.g. integrate_path's (paths, steps, 4)
        outputs = copy_limit.carve([(o.shape, o.dtype) for o in as_tuple(ufunc(*inputs))])
    row = {"op": case.name, "kernel": case.kernel, "n": n, "dtype": np.dtype(dtype).name, "compared": compare,
           "bytes": sum(a.nbytes for a in inputs) + sum(o.nbytes for o in outputs),
           "seconds": {}, "samples": {}, "shared_times": [], "errors": {}}
    seconds, samples = row["seconds"], row["samples"]
    wait_for_idle_threads()  # the previous case's peers may have left BLAS threads spinning

    def timed(name, call):
        seconds[name], samples[name] = seconds_per_call(call, timing)

    seconds.update(copy_limit.seconds(row["bytes"]))
    # quatkit into out= and the copy limit, alternately (paired_seconds); the copy of
    # the same bytes overwrites the out= arrays, which does not matter.
    copy_call = copy_limit.call(row["bytes"])
    seconds["quatkit"], seconds["copy_paired"], row["copy_fraction"], samples["quatkit"] = paired_seconds(
        lambda: ufunc(*inputs, out=outputs), copy_call, timing)

    if compare:
        timed("quatkit_allocating", lambda: ufunc(*inputs))
        contenders = [("numpy", case.baseline, lambda *a: a, False)]
        if peers:
            contenders += [(p.name, p.run, p.prepare, p.float64_only) for p in case.peers]
        for name, run, prepare, float64_only in contenders:
            # A float64-only library is timed once per N, on the first dtype (float64
            # comes first), and that time stands for the other dtype too.
            if float64_only and (case.name, name) in cache.peer_times:
                seconds[name], samples[name] = cache.peer_times[case.name, name]
                row["shared_times"].append(name)
                continue
            try:
                prepared = prepare(*inputs)
                timed(name, lambda run=run, prepared=prepared: run(*prepared))
            except Exception as error:  # one broken peer call must not end the run
                row["errors"][name] = f"{type(error).__name__}: {error}"
                log(f"  !! {name} failed on {case.name} N={n} {row['dtype']}: {row['errors'][name]}")
                continue
            if float64_only:
                cache.peer_times[case.name, name] = seconds[name], samples[name]

    peer_seconds = {p.name: seconds[p.name] for p in case.peers if p.name in seconds}
    row["best_peer"] = min(peer_seconds, key=peer_seconds.get) if peer_seconds else None
    row["ns_per_element"] = seconds["quatkit"] / n * 1e9
    row["speedup_vs_numpy"] = seconds["numpy"] / seconds["quatkit_allocating"] if "numpy" in seconds else None
    row["speedup_vs_best_peer"] = (peer_seconds[row["best_peer"]] / seconds["quatkit_allocating"]
                                   if peer_seconds else None)
    row["target"] = target_verdict(case, row)
    return row


def target_verdict(case: Case, row: dict) -> str | None:
    """'ok' or 'MISS ...' where one of issue 5's targets applies to this row, else None."""
    n = row["n"]
    if case.target == "memory" and n in MEMORY_TARGETS:
        goal = MEMORY_TARGETS[n]
        return "ok" if row["copy_fraction"] >= goal else f"MISS copy<{goal}"
    if case.target == "transcendental" and n == TRANSCENDENTAL_TARGET[0] and row["compared"]:
        _, vs_numpy, vs_peer = TRANSCENDENTAL_TARGET
        misses = []
        if row["speedup_vs_numpy"] is not None and row["speedup_vs_numpy"] < vs_numpy:
            misses.append(f"numpy<{vs_numpy:g}x")
        if row["speedup_vs_best_peer"] is not None and row["speedup_vs_best_peer"] < vs_peer:
            misses.append(f"peer<{vs_peer:g}x")
        return "MISS " + ",".join(misses) if misses else "ok"
    return None


# --------------------------------------------------------------------------- small call


def small_call(ufuncs, facade, timing: Timing) -> dict:
    """µs per call on one quaternion and one point (float64): the cost of a call itself."""
    rng = np.random.default_rng(0)
    q = baseline.normalize(rng.standard_normal(4))
    v = rng.standard_normal(3)

    def raw():
        return ufuncs.rotate(q, v)

    calls, result = {}, {}
    if facade is None:
        calls[UFUNC_CALL] = raw
    else:
        # The façade against the raw ufunc alternately, as the copy limit: the overhead
        # is a tenth of a call, less than the load on a shared machine moves a call
        # between two measurements taken apart.
        wait_for_idle_threads()
        facade_s, raw_s = paired_seconds(lambda: facade.rotate(q, v), raw, timing)[:2]
        result = {UFUNC_CALL: raw_s * 1e6, FACADE_CALL: facade_s * 1e6}
    # numpy's own generalized ufunc on as little data: the floor a gufunc call can reach
    # on this machine and numpy (argument parsing, broadcasting, the iterator's set-up).
    m = np.eye(3)
    calls[NUMPY_GUFUNC_CALL] = lambda: np.matmul(m, v)
    calls["numpy baseline"] = lambda: baseline.rotate(q, v)
    if Rotation is not None:
        calls["scipy"] = lambda: Rotation.from_quat(q).apply(v)
    if npq is not None:
        q_npq = npq.as_quat_array(q[[3, 0, 1, 2]])
        calls["numpy-quaternion"] = lambda: npq.rotate_vectors(q_npq, v)
    return result | {name: seconds_per_call(call, timing)[0] * 1e6 for name, call in calls.items()}


THREAD_SCALING_N = 10**6
THREAD_SCALING_TARGET = 1.7
# The transcendental kernels. The report gives, beside each speed-up, the fraction of
# the copy limit of its bytes that the two threads reach: near 1, a kernel is close to
# memory-bound at 10⁶ and a second thread has little left to gain (exp and log come
# close; from_rotvec, once listed, got there when its sines and cosines became series).
THREAD_SCALING_KERNELS = ("slerp", "squad", "exp", "log", "power", "from_euler_xyz_extrinsic",
                          "to_euler_xyz_extrinsic")
# Seconds of pairs at least: 3 pairs of 20-40 ms calls are too few, and a burst of
# steal time on the other vCPU (a shared VM) can last most of 0.15 s.
THREAD_SCALING_BUDGET = 0.3


def thread_scaling(ufuncs, timing: Timing, copy_limit: CopyLimit) -> tuple[dict, dict]:
    """Two threads against one on the transcendental kernels at N = 10⁶ (float64, out=
    given): the issue's target 5. Same inputs, same process, the thread count set
    before each call, the two sampled alternately. Returns the speed-ups and the
    fractions of the copy limit that the two threads reach."""
    from quatkit import get_num_threads, set_num_threads

    rng = np.random.default_rng(1)
    q = rng.standard_normal((THREAD_SCALING_N, 4))
    p = rng.standard_normal((THREAD_SCALING_N, 4))
    t = rng.uniform(0, 1, THREAD_SCALING_N)
    angles = rng.uniform(-3, 3, (THREAD_SCALING_N, 3))
    a, b = rng.standard_normal((2, THREAD_SCALING_N, 4))
    inputs = {"slerp": (p, q, t), "squad": (p, a, b, q, t), "exp": (q,), "log": (q,), "power": (q, t),
              "from_euler_xyz_extrinsic": (angles,), "to_euler_xyz_extrinsic": (q,)}
    before = get_num_threads()
    result, fractions = {}, {}
    try:
        for name in THREAD_SCALING_KERNELS:
            if not hasattr(ufuncs, name):
                continue
            ufunc, args = getattr(ufuncs, name), inputs[name]
            # Into preallocated outputs: a fresh 10⁶-element result costs page faults
            # that the kernel serialises, whatever the thread count.
            outputs = tuple(np.empty_like(o) for o in as_tuple(ufunc(*args)))
            def on(threads, ufunc=ufunc, args=args, outputs=outputs):
                def run():
                    set_num_threads(threads)  # ~0.25 µs: the pool keeps its threads
                    ufunc(*args, out=outputs)
                return run

            # One and two threads alternately, the median of the pairs' ratios: the
            # other core's load on a shared machine comes and goes within seconds.
            pairs_timing = replace(timing, budget=max(timing.budget, THREAD_SCALING_BUDGET))
            wait_for_idle_threads()
            two_threads, _, result[name], _ = paired_seconds(on(2), on(1), pairs_timing)
            nbytes = sum(x.nbytes for x in args) + sum(o.nbytes for o in outputs)
            fractions[name] = copy_limit.seconds(nbytes)["copy"] / two_threads
    finally:
        set_num_threads(before)
    return result, fractions


# --------------------------------------------------------------------------- reporting


def format_n(n: int) -> str:
    exponent = round(math.log10(n)) if n > 0 else 0
    return f"1e{exponent}" if n >= 10**4 and n == 10**exponent else str(n)


def format_ratio(value) -> str:
    if value is None:
        return "-"
    return f"{value:.3g}x" if value < 1000 else f"{value:.0f}x"


def format_ns(value: float) -> str:
    return f"{value:.3g}" if value < 1000 else f"{value:.0f}"


def table_cells(row: dict) -> list[str]:
    """One table row: op, N, dtype, ns/elt, vs NumPy, vs best peer, copy frac, target."""
    if not row["compared"]:
        numpy_cell = peer_cell = "skip"
    else:
        numpy_cell = format_ratio(row["speedup_vs_numpy"])
        peer_cell = f"{format_ratio(row['speedup_vs_best_peer'])} {row['best_peer']}" if row["best_peer"] else "-"
    return [row["op"], format_n(row["n"]), row["dtype"], format_ns(row["ns_per_element"]),
            numpy_cell, peer_cell, f"{row['copy_fraction']:.2f}", row["target"] or ""]


def report(rows: list[dict], small: dict, scaling: dict, scaling_fractions: dict, problems: list[str],
           notes: list[str], args) -> str:
    """The final text: the table, the small-call times, the correctness verdict, notes."""
    header = ["op", "N", "dtype", "ns/elt", "vs NumPy", "vs best peer", "copy frac", "target"]
    right_aligned = {1, 3, 4, 6}
    order = {case.name: i for i, case in enumerate(CASES)}
    body = [table_cells(r) for r in sorted(rows, key=lambda r: (order[r["op"]], r["dtype"], r["n"]))]
    widths = [max(len(cell) for cell in column) for column in zip(header, *body)]

    def line(cells):
        return "  ".join(c.rjust(w) if i in right_aligned else c.ljust(w)
                         for i, (c, w) in enumerate(zip(cells, widths))).rstrip()

    lines = [line(header), "  ".join("-" * w for w in widths)]
    for previous, cells in zip([None] + body, body):
        if previous is not None and previous[0] != cells[0]:
            lines.append("")  # a blank line between ops
        lines.append(line(cells))
    lines += [
        "",
        "ns/elt: quatkit writing into out= arrays. copy frac: time of np.copyto of the case's input+output",
        "bytes (faster of 1 and 2 threads) / that time, the median over samples of the two taken alternately.",
        "Speed-ups: the other's time / quatkit's allocating call.",
        f"skip: NumPy and peers not timed above N = {format_n(int(args.compare_max_n))} (--compare-max-n); "
        "-: no peer has the op.",
        f"Medians of repeats; calls over {args.long_call:g} s timed once (JSON: samples). SciPy and numpy-quaternion",
        "compute in float64 only: timed on float64 inputs, that time also stands for float32 (JSON: shared_times).",
    ]
    verdicts = [r["target"] for r in rows if r["target"]]
    if verdicts:
        met = sum(v == "ok" for v in verdicts)
        lines.append(f"Issue 5 targets met on the rows they apply to: {met} of {len(verdicts)}.")
    if small:
        lines += ["", "Small call (one quaternion, one point, float64), µs per call:"]
        width = max(map(len, small))
        for name, micros in small.items():
            lines.append(f"  {name.ljust(width)}  {micros:8.3f}")
        verdict = "ok" if small[UFUNC_CALL] <= SMALL_CALL_TARGET_US else "MISS"
        lines.append(f"  target <= {SMALL_CALL_TARGET_US:g} µs for the raw ufunc: {verdict}")
        if FACADE_CALL in small:
            overhead = small[FACADE_CALL] - small[UFUNC_CALL]
            verdict = "ok" if overhead <= FACADE_OVERHEAD_TARGET_US else "MISS"
            lines.append(f"  facade overhead {overhead:+.3f} µs, target <= {FACADE_OVERHEAD_TARGET_US:g} µs: {verdict}")
    if scaling:
        lines += ["", f"Two threads vs one (float64, N = {format_n(THREAD_SCALING_N)}), speed-up:"]
        width = max(map(len, scaling))
        for name, ratio in scaling.items():
            verdict = "ok" if ratio >= THREAD_SCALING_TARGET else f"MISS <{THREAD_SCALING_TARGET:g}x"
            fraction = scaling_fractions.get(name)
            if fraction is not None:
                verdict += f"  (two threads at {fraction:.2f} of the copy limit)"
            lines.append(f"  {name.ljust(width)}  {ratio:5.2f}x  {verdict}")
    lines.append("")
    if problems:
        lines.append(f"!!! {len(problems)} CORRECTNESS PROBLEM(S):")
        lines += [f"!!! {p}" for p in problems]
    else:
        lines.append("Correctness: quatkit and every peer agree with the NumPy baseline on every case checked.")
    lines += [f"Note: {n}" for n in notes]
    return "\n".join(lines)


def machine_info(ufuncs, facade) -> dict:
    cpu = "unknown"
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                   if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    try:
        import scipy

        scipy_version = scipy.__version__
    except ImportError:
        scipy_version = None
    return {
        "cpu": cpu,
        "logical_cpus": os.cpu_count(),
        "cpus_available": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count(),
        "platform": platform.platform(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy_version,
        "numpy-quaternion": getattr(npq, "__version__", None),
        "quatkit": quatkit_version(),
        "quatkit_threads": quatkit_threads(ufuncs, facade),
        "QUATKIT_NUM_THREADS": os.environ.get("QUATKIT_NUM_THREADS"),
        "quatkit_facade": facade is not None,
        "ufuncs_module": ufuncs.__name__,
    }


def draw_png(rows: list[dict], path: Path, subtitle: str) -> str | None:
    """Throughput against N, log-log, one panel per op, the copy limit as the roofline.
    Returns a note when it cannot draw."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.lines import Line2D
        from matplotlib.ticker import NullLocator
    except ImportError:
        return "matplotlib is not installed: no PNG drawn (pip install matplotlib)"
    ops = [case.name for case in CASES if any(r["op"] == case.name for r in rows)]
    if not ops:
        return None
    colours = {"quatkit": "C0", "numpy": "C1", "scipy": "C2", "numpy-quaternion": "C3", "copy": "black"}
    labels = {"quatkit": "quatkit (out=)", "numpy": "NumPy baseline", "scipy": "SciPy",
              "numpy-quaternion": "numpy-quaternion", "copy": "copy limit (roofline)"}
    styles = {"float64": "-", "float32": "--"}
    columns = min(4, len(ops))
    rows_of_panels = math.ceil(len(ops) / columns)
    figure, axes = plt.subplots(rows_of_panels, columns, squeeze=False, figsize=(4 * columns, 3 * rows_of_panels + 1.6))
    for ax, op in zip(axes.flat, ops):
        for dtype, style in styles.items():
            mine = sorted((r for r in rows if r["op"] == op and r["dtype"] == dtype), key=lambda r: r["n"])
            for name, colour in colours.items():
                points = [(r["n"], r["n"] / r["seconds"][name]) for r in mine if name in r["seconds"]]
                if points:
                    ax.plot(*zip(*points, strict=True), style, color=colour, linewidth=1 if name == "copy" else 1.5,
                            marker=None if name == "copy" else ".")
        ax.set_xscale("log")
        ax.set_yscale("log")
        # Minor ticks on two dozen log axes cost matplotlib seconds; decades are enough.
        ax.xaxis.set_minor_locator(NullLocator())
        ax.yaxis.set_minor_locator(NullLocator())
        ax.set_title(op, fontsize=10)
        ax.set_xlabel("N", fontsize=8)
        ax.set_ylabel("elements / s", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(ops):]:
        ax.axis("off")
    legend = [Line2D([], [], color=c, label=labels[name]) for name, c in colours.items()]
    legend += [Line2D([], [], color="grey", linestyle=s, label=d) for d, s in styles.items()]
    figure.legend(handles=legend, loc="lower center", ncol=len(legend), fontsize=8, frameon=False)
    figure.suptitle(f"quatkit throughput against N\n{subtitle}", fontsize=10)
    # Fixed margins in inches: tight_layout measures every tick label and takes seconds.
    height = figure.get_figheight()
    figure.subplots_adjust(left=0.06, right=0.98, top=1 - 1.1 / height, bottom=0.7 / height, hspace=0.5, wspace=0.3)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=100)
    plt.close(figure)
    return None


# --------------------------------------------------------------------------- main


def parse_args(argv=None):
    parser = argparse.ArgumentParser(prog="python -m benchmarks.run", description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", help="comma-separated N, e.g. 1,1e4,1e6 (default 1,1e2,1e4,1e6,1e7)")
    parser.add_argument("--quick", action="store_true", help="sizes up to 1e6 only")
    parser.add_argument("--ops", help="comma-separated ops, case or kernel names, e.g. rotate,from_euler "
                                      "(default: every one quatkit has)")
    parser.add_argument("--dtypes", default="float32,float64", help="comma-separated (default float32,float64)")
    parser.add_argument("--repeats", type=int, help="exactly this many samples per measurement (default: adaptive)")
    parser.add_argument("--budget", type=float, default=0.03, help="seconds of samples per measurement (default 0.03)")
    parser.add_argument("--long-call", type=float, default=0.25,
                        help="a call longer than this many seconds is timed once (default 0.25)")
    parser.add_argument("--compare-max-n", type=float, default=1e6,
                        help="time NumPy and the peers up to this N (default 1e6; 1e7 takes several minutes more)")
    parser.add_argument("--json", type=Path, default=RESULTS_DIR / "latest.json", help="results file")
    parser.add_argument("--png", type=Path, default=RESULTS_DIR / "latest.png", help="plot file")
    parser.add_argument("--no-peers", action="store_true", help="time quatkit, NumPy and the copy limit only")
    args = parser.parse_args(argv)
    args.sizes_given = bool(args.sizes)
    if args.sizes:
        args.sizes = sorted({int(float(s)) for s in args.sizes.split(",")})
    else:
        args.sizes = QUICK_SIZES if args.quick else DEFAULT_SIZES
    # float64 first: float64-only peers are timed on it and that time shared with float32
    args.dtypes = sorted({np.dtype(d) for d in args.dtypes.split(",")}, key=lambda d: -d.itemsize)
    args.ops = set(args.ops.split(",")) if args.ops else None
    return args


def main(argv=None) -> int:
    args = parse_args(argv)
    started = time.perf_counter()
    ufuncs, facade = import_quatkit()
    notes = []
    if Rotation is None:
        notes.append("SciPy is not installed: no SciPy peer (pip install scipy)")
    if npq is None:
        notes.append("numpy-quaternion is not installed: no numpy-quaternion peer (pip install numpy-quaternion)")
    if args.no_peers:
        notes.append("--no-peers: peers not timed")

    def names(case):
        return {case.name, case.op, case.kernel}

    if args.ops:
        unknown = args.ops - set().union(*map(names, CASES))
        if unknown:
            log(f"unknown --ops {', '.join(sorted(unknown))}; known: {', '.join(c.name for c in CASES)}")
            return 2
    selected = [c for c in CASES if args.ops is None or names(c) & args.ops]
    missing = sorted({c.kernel for c in selected if not hasattr(ufuncs, c.kernel)})
    if missing:
        notes.append(f"not in quatkit yet, skipped: {', '.join(missing)}")

    log(f"checking {len(selected) - len(missing)} cases against the NumPy baseline (N = {CHECK_SIZE})")
    problems: list[str] = []
    cases = []
    check_inputs: dict = {}
    for case in (c for c in selected if hasattr(ufuncs, c.kernel)):
        try:
            case_problems = [p for dtype in args.dtypes
                             for p in check_case(case, getattr(ufuncs, case.kernel), dtype, check_inputs)]
        except Exception as error:  # e.g. a kernel whose signature is not the one this table expects
            case_problems = [f"quatkit raised on {case.name}, not timed: {type(error).__name__}: {error}"]
        else:
            cases.append(case)
        for problem in case_problems:
            log(f"!!! {problem}")
        problems += case_problems
    del check_inputs

    timing = Timing(args.budget, args.repeats, args.long_call)
    copy_limit = CopyLimit(timing)
    layouts = {(case.name, dtype): Layout.of(case, getattr(ufuncs, case.kernel), dtype)
               for case in cases for dtype in args.dtypes}
    rows = []

    def wanted(case, n):
        # The default run keeps N = 10⁷ for the memory-bound kernels, whose target is
        # there; the others' targets are at 10⁶ and 10⁷ would take most of the minute.
        return args.sizes_given or n <= 10**6 or case.target == "memory"

    total = sum(wanted(case, n) for n in args.sizes for case in cases) * len(args.dtypes)
    if not args.sizes_given and max(args.sizes) > 10**6:
        notes.append("N = 1e7 only for memory-bound kernels by default (--sizes 1,1e2,1e4,1e6,1e7 for all)")
    for n in args.sizes:
        cache = SizeCache()
        copy_limit.reserve(max(layout.bytes_at(n) for layout in layouts.values()))
        for case in cases:
            if not wanted(case, n):
                continue
            for dtype in args.dtypes:
                case_started = time.perf_counter()
                row = measure_case(case, getattr(ufuncs, case.kernel), layouts[case.name, dtype], n, dtype, cache,
                                   copy_limit, timing, compare=n <= args.compare_max_n, peers=not args.no_peers)
                rows.append(row)
                cells = table_cells(row)
                log(f"[{len(rows):3d}/{total}] {case.name} N={cells[1]} {cells[2]}: {cells[3]} ns/elt, "
                    f"vs NumPy {cells[4]}, vs best peer {cells[5]}, copy frac {cells[6]} "
                    f"({time.perf_counter() - case_started:.2f} s)")
        del cache  # this N's inputs, before the next N's are drawn

    small = small_call(ufuncs, facade, timing) if any(c.kernel == "rotate" for c in cases) else {}
    log("thread scaling (1 vs 2 threads, N = 1e6)")
    scaling, scaling_fractions = thread_scaling(ufuncs, timing, copy_limit) if facade is not None else ({}, {})
    machine = machine_info(ufuncs, facade)
    png_note = draw_png(rows, args.png, f"{machine['cpu']}, {machine['cpus_available']} CPUs, "
                                        f"quatkit {machine['quatkit']} on {machine['quatkit_threads']} threads, "
                                        f"numpy {machine['numpy']}")
    if png_note:
        notes.append(png_note)
    wall = time.perf_counter() - started
    document = {
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "command": " ".join(["python3 -m benchmarks.run"] + (sys.argv[1:] if argv is None else list(argv))),
        "wall_seconds": wall,
        "machine": machine,
        "settings": {"sizes": args.sizes, "dtypes": [d.name for d in args.dtypes], "repeats": args.repeats,
                     "budget_seconds": args.budget, "long_call_seconds": args.long_call,
                     "compare_max_n": args.compare_max_n, "peers": not args.no_peers},
        "results": rows,
        "small_call_microseconds": small,
        "two_thread_speedup": scaling,
        "two_thread_copy_fraction": scaling_fractions,
        "correctness_problems": problems,
        "notes": notes,
    }
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(document, indent=1))
    print(report(rows, small, scaling, scaling_fractions, problems, notes, args))
    print(f"\nWall time {wall:.1f} s; results in {args.json}" + ("" if png_note else f" and {args.png}"))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
