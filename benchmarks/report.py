"""The benchmark's report: the table as text, the machine it ran on, the JSON document."""

from __future__ import annotations

import json
import math
import os
import platform
from pathlib import Path

import numpy as np

from benchmarks import targets
from benchmarks.harness import FACADE_CALL, UFUNC_CALL
from benchmarks.suite import npq

#: Instruction-set extensions named beside the CPU (those quatkit's loops are compiled for).
CPU_FLAGS = ("avx512f", "avx2", "fma")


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
    """One table row: op, N, dtype, ns/elt, vs NumPy, vs NumPy on unit inputs, vs best
    peer, copy frac, target."""
    if not row["compared"]:
        numpy_cell = unit_cell = peer_cell = "skip"
    else:
        numpy_cell = format_ratio(row["speedup_vs_numpy"])
        unit = row.get("speedup_vs_numpy_unit")
        unit_cell = format_ratio(unit) if unit is not None else "-"
        peer_cell = f"{format_ratio(row['speedup_vs_best_peer'])} {row['best_peer']}" if row["best_peer"] else "-"
    return [row["op"], format_n(row["n"]), row["dtype"], format_ns(row["ns_per_element"]),
            numpy_cell, unit_cell, peer_cell, f"{row['copy_fraction']:.2f}", row["target"] or ""]


def table(rows: list[dict], order: list[str], with_targets: bool) -> list[str]:
    """The table's lines, rows in `order` of their op, then dtype and N; a blank line
    between ops. The target column only `with_targets`."""
    header = ["op", "N", "dtype", "ns/elt", "vs NumPy", "vs NumPy unit", "vs best peer", "copy frac", "target"]
    right_aligned = {1, 3, 4, 5, 7}
    rank = {name: i for i, name in enumerate(order)}
    body = [table_cells(r) for r in sorted(rows, key=lambda r: (rank[r["op"]], r["dtype"], r["n"]))]
    if not with_targets:
        header, body = header[:-1], [cells[:-1] for cells in body]
    widths = [max(len(cell) for cell in column) for column in zip(header, *body)]

    def line(cells):
        return "  ".join(c.rjust(w) if i in right_aligned else c.ljust(w)
                         for i, (c, w) in enumerate(zip(cells, widths))).rstrip()

    lines = [line(header), "  ".join("-" * w for w in widths)]
    for previous, cells in zip([None] + body, body):
        if previous is not None and previous[0] != cells[0]:
            lines.append("")
        lines.append(line(cells))
    return lines


def report(rows: list[dict], order: list[str], small: dict, scaling: dict, scaling_fractions: dict,
           notes: list[str], args, calls: dict | None = None) -> str:
    """The final text: the table, the small-call times, the thread scaling, notes; the
    verdicts against benchmarks/targets.py with `args.targets`."""
    lines = table(rows, order, args.targets)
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
    if args.targets and verdicts:
        met = sum(v == "ok" for v in verdicts)
        lines.append(f"Targets met on the rows they apply to: {met} of {len(verdicts)}.")
    if small:
        lines += ["", "Small call (one quaternion, one point, float64), µs per call:"]
        width = max(map(len, small))
        for name, micros in small.items():
            lines.append(f"  {name.ljust(width)}  {micros:8.3f}")
        if args.targets:
            lines.append(f"  target <= {targets.SMALL_CALL_TARGET_US:g} µs for the raw ufunc: "
                         f"{targets.small_call_verdict(small[UFUNC_CALL])}")
        if FACADE_CALL in small:
            overhead = small[FACADE_CALL] - small[UFUNC_CALL]
            line = f"  facade overhead {overhead:+.3f} µs"
            if args.targets:
                line += f", target <= {targets.FACADE_OVERHEAD_TARGET_US:g} µs: {targets.facade_verdict(overhead)}"
            lines.append(line)
    if calls and (calls["rows"] or calls["lists"]):
        lines += small_calls_report(calls, args.targets)
    if scaling:
        lines += ["", f"Two threads vs one (float64, N = {format_n(targets.THREAD_SCALING_N)}), speed-up:"]
        width = max(map(len, scaling))
        for name, ratio in scaling.items():
            line = f"  {name.ljust(width)}  {ratio:5.2f}x"
            if args.targets:
                line += f"  {targets.scaling_verdict(ratio)}"
            fraction = scaling_fractions.get(name)
            if fraction is not None:
                line += f"  (two threads at {fraction:.2f} of the copy limit)"
            lines.append(line)
    if notes:
        lines.append("")
        lines += [f"Note: {n}" for n in notes]
    return "\n".join(lines)


def small_calls_report(calls: dict, verdicts: bool) -> list[str]:
    """The lines of harness.small_calls' results: a row per case and N, then the lists."""
    matmul = calls["matmul"]
    lines = ["", f"Small calls through the facade (float64), µs per call; np.matmul(3x3, 3) {matmul:.3f} µs "
                 "(facade/matmul: the median ratio of the two timed in turn):"]
    header = ["case", "N", "facade", "raw ufunc", "numpy-quaternion", "npq/facade", "facade/matmul"]
    def peer(r):
        if r["numpy-quaternion"] is None:
            return ["-", "-"]
        return [f"{r['numpy-quaternion']:.3f}", f"{r['speedup_vs_numpy_quaternion']:.2f}x"]

    cells = [[r["case"], format_n(r["n"]), f"{r['facade']:.3f}", f"{r['raw']:.3f}", *peer(r),
              f"{r['facade_over_matmul']:.2f}"] for r in calls["rows"]]
    if verdicts:
        header.append("target")
        for row, line in zip(calls["rows"], cells):
            line.append(targets.small_facade_verdict(row) or "")
    widths = [max(len(c[i]) for c in [header] + cells) for i in range(len(header))]
    for line in [header, ["-" * w for w in widths]] + cells:
        lines.append("  " + "  ".join(c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(line, widths))))
    if calls["lists"]:
        lines.append("  Python lists and tuples of one element, through the facade:")
        width = max(len(r["call"]) for r in calls["lists"])
        for r in calls["lists"]:
            verdict = f"  target <= {targets.LIST_CALL_TARGET_US:g} µs: {targets.list_call_verdict(r['facade'])}"
            lines.append(f"    {r['call'].ljust(width)}  {r['facade']:8.3f}" + (verdict if verdicts else ""))
    return lines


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


def cpu_description() -> tuple[str, list[str]]:
    """(the CPU's model name, which of CPU_FLAGS it has), from /proc/cpuinfo."""
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return "unknown", []
    fields = dict(line.split(":", 1) for line in lines if ":" in line)
    fields = {key.strip(): value.strip() for key, value in fields.items()}
    flags = set(fields.get("flags", "").split())
    return fields.get("model name", "unknown"), [f for f in CPU_FLAGS if f in flags]


def machine_info(ufuncs, facade) -> dict:
    cpu, flags = cpu_description()
    try:
        import scipy

        scipy_version = scipy.__version__
    except ImportError:
        scipy_version = None
    return {
        "cpu": cpu,
        "cpu_flags": flags,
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


def write_json(path: Path, document: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(document, indent=1))
