"""The copy-bandwidth roofline: how long np.copyto takes to move as many bytes as a
kernel's inputs and outputs together, the bound a memory-bound kernel can reach.

A row's "copy frac" is that time over the kernel's (into out=), the median ratio of
the two sampled alternately (harness.paired_seconds). A kernel that streams its output
past the cache can exceed 1.
"""

from __future__ import annotations

import math
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np

from benchmarks.harness import Timing, seconds_per_call


class CopyLimit:
    """Time of np.copyto of `nbytes` from one array into another, the memory-bandwidth
    bound of a kernel whose inputs and outputs add up to that many bytes. The faster of
    one thread and two Python threads each copying half (np.copyto releases the GIL),
    so that a kernel using both cores is held to a limit that uses both too.

    One measurement serves every case whose byte count is the same to 3 significant
    digits (a broadcast quaternion's 32 bytes do not change a copy's time), with a
    double budget, since each one is the yardstick of several cases.

    The two buffers are reserved once per N for the largest case and written at once:
    first touching memory (page faults) costs more than the kernels take, so it must
    neither be timed nor paid again for every case. quatkit's out= arrays
    are carved from the destination buffer for the same reason (the copy overwrites
    them, which does not matter)."""

    def __init__(self, timing: Timing):
        self.timing = replace(timing, budget=timing.budget * 2)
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
        """{"copy": the faster, "copy_1_thread", "copy_2_threads"}: seconds per copy of
        `nbytes`, measured once per 3 significant digits of `nbytes`."""
        key = float(f"{nbytes:.3g}")
        if key not in self.cache:
            one_thread, two_threads = self.copies(nbytes)
            one, _ = seconds_per_call(one_thread, self.timing)
            two, _ = seconds_per_call(two_threads, self.timing)
            self.cache[key] = {"copy": min(one, two), "copy_1_thread": one, "copy_2_threads": two}
        return self.cache[key]

