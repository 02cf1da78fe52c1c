"""Memory: hundreds of calls of every public function (conftest.REGISTRY), with and
without out=, on the success and on the error paths, leave nothing behind: no growth
of the memory tracemalloc traces (Python objects and numpy's array data), none in the
reference counts of the arguments, and no native growth of the process.

The sanitizer build (scripts/sanitize.sh) checks the C++ side's memory accesses.
"""

from __future__ import annotations

import gc
import sys
import tracemalloc

import numpy as np
import pytest

from conftest import REGISTRY, concrete, valid_args

# Calls per pattern. A leak shows as 100 bytes and more per call (below), against a
# tolerance of 4096 + 16 bytes per call: any pattern of more than 49 calls detects it.
CALLS = 400  # per success pattern
ERROR_CALLS = 100  # the error paths build messages: slower, and their leaks are big


def patterns(pub, rng):
    """(label, calls, function, objects whose reference counts must not change)."""
    args = valid_args(rng, pub, (8,))
    single = valid_args(rng, pub, ())
    big = valid_args(rng, pub, (3000,))  # split over the pool when it has threads
    outs = tuple(np.empty((8,) + concrete(c)) for c in pub.outputs)
    out = outs if len(outs) > 1 else outs[0]
    wrong = list(args)
    wrong[0] = np.ones(wrong[0].shape[:-1] + (wrong[0].shape[-1] + 1,)) if wrong[0].ndim > 1 else np.ones((8, 2))
    complex_args = [args[0].astype(complex)] + list(args[1:])

    def refused(bad):
        def call():
            try:
                pub(*bad)
            except (ValueError, TypeError):
                pass
            else:
                raise AssertionError("the call should have failed")

        return call

    yield "plain", CALLS, lambda: pub(*args), args
    yield "out=", CALLS, lambda: pub(*args, out=out), list(args) + list(outs)
    yield "single element", CALLS // 4, lambda: pub(*single), single
    yield "large batch", CALLS // 8, lambda: pub(*big), big
    yield "wrong shape", ERROR_CALLS, refused(wrong), wrong
    yield "complex input", ERROR_CALLS, refused(complex_args), complex_args


@pytest.fixture(scope="module", autouse=True)
def frozen_heap():
    """Move the test session's objects out of the collector's sight: the collections
    below then look only at what the calls made, in microseconds instead of tens of ms."""
    gc.collect()
    gc.freeze()
    yield
    gc.unfreeze()


def settled():
    """Collect the cycles the calls may have made (an error path's exception and the
    frame it holds) and empty CPython's type attribute cache. That cache
    keeps a reference to each attribute name it saw, in a slot chosen by the name's
    address: strings a call builds and drops (an error message, a dtype's name) stay
    there until a later name takes the slot, so over the first few thousand calls the
    traced memory grows by ~60 bytes a call, then stops."""
    gc.collect()
    clear_type_cache = getattr(sys, "_clear_type_cache", None)
    if clear_type_cache is not None:
        clear_type_cache()


def traced_growth(call, calls):
    """Bytes of traced memory gained over ``calls`` calls."""
    settled()
    before = tracemalloc.get_traced_memory()[0]
    for _ in range(calls):
        call()
    settled()
    return tracemalloc.get_traced_memory()[0] - before


@pytest.mark.parametrize("key", list(REGISTRY))
def test_repeated_calls_leave_no_traced_memory(key, rng):
    pub = REGISTRY[key]
    for label, calls, call, _ in patterns(pub, rng):
        for _ in range(calls):  # numpy's small-array cache and the like fill here
            call()
        tracemalloc.start()
        try:
            # Two rounds: a leak grows both alike; the few kilobytes that numpy's and
            # CPython's caches (interned strings, dicts growing) take settle in one.
            growth = min(traced_growth(call, calls), traced_growth(call, calls))
        finally:
            tracemalloc.stop()
        # A leaked array or exception per call is 100 bytes and more (an exception with
        # its message and traceback, a kilobyte).
        assert growth < 4096 + 16 * calls, f"{label}: {growth} bytes more after {calls} calls"


@pytest.mark.parametrize("key", list(REGISTRY))
def test_repeated_calls_leave_reference_counts_alone(key, rng):
    pub = REGISTRY[key]
    for label, calls, call, objects in patterns(pub, rng):
        call()
        settled()
        before = [sys.getrefcount(o) for o in objects]
        for _ in range(calls // 2):
            call()
        settled()  # the error paths' exceptions hold their frames in cycles
        after = [sys.getrefcount(o) for o in objects]
        assert after == before, f"{label}: {before} -> {after}"


def resident_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_no_native_memory_growth(rng):
    # What tracemalloc cannot see (C++ allocations, the pool's threads): thousands of
    # pooled calls of the functions must not grow the process.
    calls = []
    for pub in REGISTRY.values():
        big = valid_args(rng, pub, (3000,))
        outs = tuple(np.empty((3000,) + concrete(c)) for c in pub.outputs)
        calls.append(lambda pub=pub, big=big, outs=outs: pub(*big, out=outs if len(outs) > 1 else outs[0]))
    for call in calls:
        call()
    gc.collect()
    before = resident_bytes()
    # A leak in the shared loops of a call's 3000-element result (24 KB and more) grows
    # the process by hundreds of megabytes over these calls.
    rounds = 100
    for _ in range(rounds):
        for call in calls:
            call()
    gc.collect()
    growth = resident_bytes() - before
    assert growth < 16 << 20, f"{growth / 2**20:.1f} MB more after {rounds * len(calls)} calls"
