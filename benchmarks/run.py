"""quatkit's main benchmark: every kernel against the pure-NumPy baseline, the installed
peers (SciPy's Rotation, numpy-quaternion) and the memory-bandwidth limit.

    PYTHONPATH=python python3 -m benchmarks.run        # the default set
    PYTHONPATH=python python3 -m benchmarks.run --quick --ops rotate,multiply --dtypes float64
    PYTHONPATH=python python3 -m benchmarks.run --compare-max-n 1e7   # NumPy and peers at 10⁷ too
    PYTHONPATH=python python3 -m benchmarks.run --targets   # with the verdicts of benchmarks/targets.py

The cases are the classes of benchmarks/bench_*.py (benchmarks/cases.py lists them).
Each (op, N, dtype) prints a progress line to stderr, and at the end one table goes to
stdout: time per element, speed-up over NumPy and over the fastest peer, and fraction
of the copy limit (benchmarks/roofline.py); then the cost of a call on one element and
two threads against one (benchmarks/harness.py). The results go to JSON and a PNG
(benchmarks/report.py, benchmarks/plot.py). That the baselines and the peers compute
what quatkit does is tests/test_baselines.py's job.

quatkit is timed twice: writing into preallocated arrays (`out=`, the kernel's own
throughput, like a copy into an existing array: "ns/elt" and "copy frac") and
allocating its result as a user's call does (for the speed-ups, since the baseline and
the peers allocate theirs).
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from benchmarks import plot, report, targets
from benchmarks.cases import CASES
from benchmarks.harness import (SMALL_CALL_SIZES, Timing, paired_seconds, seconds_per_call, small_call,
                                small_calls, thread_scaling, wait_for_idle_threads)
from benchmarks.roofline import CopyLimit
from benchmarks.suite import SIZES, Case, Rotation, Samples, as_tuple, npq

RESULTS_DIR = Path(__file__).resolve().parent / "results"
QUICK_SIZES = [n for n in SIZES if n <= 10**6]


def log(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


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
        inputs = case.inputs(Samples(1, dtype))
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


def measure_case(case: Case, ufunc, layout: Layout, n: int, dtype, cache: SizeCache, copy_limit: CopyLimit,
                 timing: Timing, compare: bool, peers: bool) -> dict:
    """Time one (case, N, dtype): quatkit and its copy limit always; with `compare`,
    quatkit's allocating call, the baseline and (with `peers`) the peers too."""
    inputs = case.inputs(Samples(n, dtype, cache.inputs))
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
    # quatkit into out= and the copy limit, alternately; the copy of the same bytes
    # overwrites the out= arrays, which does not matter.
    copy_call = copy_limit.call(row["bytes"])
    seconds["quatkit"], seconds["copy_paired"], row["copy_fraction"], samples["quatkit"] = paired_seconds(
        lambda: ufunc(*inputs, out=outputs), copy_call, timing)

    if compare:
        timed("quatkit_allocating", lambda: ufunc(*inputs))
        contenders = [("numpy", case.baseline, lambda *a: a, False)]
        if case.unit_baseline is not None:
            contenders.append(("numpy_unit", case.unit_baseline, lambda *a: a, False))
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
    row["speedup_vs_numpy_unit"] = (seconds["numpy_unit"] / seconds["quatkit_allocating"]
                                     if "numpy_unit" in seconds else None)
    row["speedup_vs_best_peer"] = (peer_seconds[row["best_peer"]] / seconds["quatkit_allocating"]
                                   if peer_seconds else None)
    row["target"] = targets.row_verdict(case.target, row)
    return row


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
                        help="time NumPy and the peers up to this N (default 1e6; at 1e7 they are most of the run)")
    parser.add_argument("--json", type=Path, default=RESULTS_DIR / "latest.json", help="results file")
    parser.add_argument("--png", type=Path, default=RESULTS_DIR / "latest.png", help="plot file")
    parser.add_argument("--no-peers", action="store_true", help="time quatkit, NumPy and the copy limit only")
    parser.add_argument("--targets", action="store_true",
                        help="show the verdicts against the project's targets (benchmarks/targets.py)")
    args = parser.parse_args(argv)
    args.sizes_given = bool(args.sizes)
    if args.sizes:
        args.sizes = sorted({int(float(s)) for s in args.sizes.split(",")})
    else:
        args.sizes = QUICK_SIZES if args.quick else SIZES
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

    # One call per case and dtype on one element: the layout of its arrays, and a case
    # whose call fails (e.g. a signature not the one its inputs are drawn for) is left out.
    cases, layouts, failed = [], {}, []
    for case in (c for c in selected if hasattr(ufuncs, c.kernel)):
        try:
            for dtype in args.dtypes:
                layouts[case.name, dtype] = Layout.of(case, getattr(ufuncs, case.kernel), dtype)
        except Exception as error:
            failed.append(f"quatkit raised on {case.name}, not timed: {type(error).__name__}: {error}")
            log(f"!!! {failed[-1]}")
        else:
            cases.append(case)
    notes += failed

    timing = Timing(args.budget, args.repeats, args.long_call)
    copy_limit = CopyLimit(timing)
    rows = []

    def wanted(case, n):
        # The default run keeps N = 10⁷ for the memory-bound kernels, whose target is
        # there; the others' targets are at 10⁶.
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
                cells = report.table_cells(row)
                log(f"[{len(rows):3d}/{total}] {case.name} N={cells[1]} {cells[2]}: {cells[3]} ns/elt, "
                    f"vs NumPy {cells[4]}, vs NumPy unit {cells[5]}, vs best peer {cells[6]}, copy frac {cells[7]} "
                    f"({time.perf_counter() - case_started:.2f} s)")
        del cache  # this N's inputs, before the next N's are drawn

    small = small_call(ufuncs, facade, timing) if any(c.kernel == "rotate" for c in cases) else {}
    calls = None
    if facade is not None and not args.no_peers and set(SMALL_CALL_SIZES) & set(args.sizes):
        log("small calls through the facade")
        calls = small_calls(ufuncs, facade, cases, args.sizes, timing)
    log(f"thread scaling (1 vs 2 threads, N = {report.format_n(targets.THREAD_SCALING_N)})")
    scaling, scaling_fractions = thread_scaling(ufuncs, timing, copy_limit) if facade is not None else ({}, {})
    machine = report.machine_info(ufuncs, facade)
    order = [case.name for case in CASES]
    cpu = machine["cpu"] + (f" ({', '.join(machine['cpu_flags']).upper()})" if machine["cpu_flags"] else "")
    png_note = plot.draw_png(rows, order, args.png, f"{cpu}, {machine['cpus_available']} CPUs, "
                                                    f"quatkit {machine['quatkit']} on {machine['quatkit_threads']} "
                                                    f"threads, numpy {machine['numpy']}")
    if png_note:
        notes.append(png_note)
    wall = time.perf_counter() - started
    report.write_json(args.json, {
        "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "command": " ".join(["python3 -m benchmarks.run"] + (sys.argv[1:] if argv is None else list(argv))),
        "wall_seconds": wall,
        "machine": machine,
        "settings": {"sizes": args.sizes, "dtypes": [d.name for d in args.dtypes], "repeats": args.repeats,
                     "budget_seconds": args.budget, "long_call_seconds": args.long_call,
                     "compare_max_n": args.compare_max_n, "peers": not args.no_peers},
        "results": rows,
        "small_call_microseconds": small,
        "small_calls_microseconds": calls,
        "two_thread_speedup": scaling,
        "two_thread_copy_fraction": scaling_fractions,
        "notes": notes,
    })
    print(report.report(rows, order, small, scaling, scaling_fractions, notes, args, calls))
    print(f"\nWall time {wall:.1f} s; results in {args.json}" + ("" if png_note else f" and {args.png}"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
