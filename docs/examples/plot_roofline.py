"""
The roofline: quatkit against the copy limit
============================================

A kernel that reads its inputs and writes its outputs once cannot beat ``np.copyto`` of
the same number of bytes: that copy's throughput is the roofline of the benchmark
(``bash scripts/run.sh bench``, :doc:`/performance`). This page runs a small piece of
that benchmark when the documentation is built, with the benchmark's own code
(``benchmarks/``): three kernels at N = 10² to 10⁶ in float64, quatkit writing into
``out=`` arrays, the pure-NumPy formula and the copy limit. The full run, every kernel
up to N = 10⁷ in both dtypes, is the picture of :doc:`/performance`.

A memory-bound kernel (``rotate``) reaches the roofline at large N (one that streams
its output past the cache can even pass it); transcendental ones (``slerp``,
``from_euler``) stay below it, bound by arithmetic.
The machine building the documentation is shared, so the numbers vary between builds.
"""

import matplotlib.pyplot as plt
import numpy as np

from benchmarks import plot
from benchmarks.cases import CASES
from benchmarks.harness import Timing
from benchmarks.roofline import CopyLimit
from benchmarks.run import Layout, SizeCache, measure_case
from quatkit import ufuncs

names = ("rotate (N q)", "slerp", "from_euler (xyz)")  # cases of benchmarks/bench_*.py
chosen = [case for case in CASES if case.name in names]
sizes = [10**2, 10**3, 10**4, 10**5, 10**6]
timing = Timing(budget=0.01)  # a tenth of the benchmark's budget per measurement
copy_limit = CopyLimit(timing)
layouts = {case.name: Layout.of(case, getattr(ufuncs, case.kernel), np.float64) for case in chosen}

rows = []
for n in sizes:
    cache = SizeCache()
    copy_limit.reserve(max(layout.bytes_at(n) for layout in layouts.values()))
    for case in chosen:
        ufunc = getattr(ufuncs, case.kernel)
        rows.append(measure_case(case, ufunc, layouts[case.name], n, np.float64, cache, copy_limit,
                                 timing, compare=True, peers=False))

for row in rows:
    if row["n"] == sizes[-1]:
        print(f"{row['op']:>18}: {row['ns_per_element']:6.2f} ns per element, "
              f"{row['speedup_vs_numpy']:5.0f}x NumPy, "
              f"{row['copy_fraction']:.2f} of the copy limit")

plot.figure(rows, [case.name for case in chosen], "float64, measured while this page was built")
plt.show()
