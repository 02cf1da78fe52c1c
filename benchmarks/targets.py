"""The project's speed targets, and the verdict of one table row against them.

The report shows the verdicts with ``--targets``; the JSON always records them.
"""

from __future__ import annotations

#: Memory-bound kernels (Case.target "memory"): at least this fraction of the copy
#: limit, per N.
MEMORY_TARGETS = {10**7: 0.9, 10**4: 0.5}
#: Transcendental kernels (Case.target "transcendental"): at N, at least these times
#: faster than the NumPy baseline and than the best peer.
TRANSCENDENTAL_TARGET = (10**6, 15.0, 5.0)
#: ... and, in float64, at least this many times faster than the lean NumPy version for
#: unit inputs ("NumPy, unit inputs", Case.unit_baseline) where the case has one.
UNIT_NUMPY_TARGET = 15.0
#: The kernels that compute trigonometry or series, by kernel name: at each N of
#: COMPUTE_COPY_SIZES (two threads, both dtypes) at least this fraction of the copy limit,
#: as the memory-bound kernels reach it. The tracks (10⁶ random queries into 10⁵ keys,
#: N = 10⁶ only) gather from memory: theirs is three times the fraction measured when the
#: target was set (0.09 and 0.05).
COMPUTE_COPY_TARGETS = {
    "slerp": 0.8, "nlerp": 0.8, "exp": 0.8, "log": 0.8, "power": 0.8,
    "from_euler_xyz_extrinsic": 0.8, "to_euler_xyz_extrinsic": 0.8,
    "from_axis_angle": 0.8, "to_axis_angle": 0.8, "integrate_path": 0.8, "squad": 0.5,
}
TRACK_COPY_TARGETS = {"track_slerp": 0.27, "track_squad": 0.15}
COMPUTE_COPY_SIZES, TRACK_COPY_SIZE = (10**6, 10**7), 10**6
#: Skinning (Case.target "skinning"): at N, at least this many times faster than the
#: NumPy baseline.
SKINNING_TARGET = (10**6, 20.0)
#: Ports of SciPy's Rotation (Case.target "scipy"): at N, at least this many times
#: faster than SciPy.
SCIPY_TARGET = (10**6, 20.0)
#: One rotate on one quaternion and one point (float64): the raw ufunc's µs per call,
#: and what the façade may add to it.
SMALL_CALL_TARGET_US, FACADE_OVERHEAD_TARGET_US = 1.0, 0.2
#: Small calls through the façade, float64, exact ndarrays, no keywords: at N = 1 at
#: most this many µs and this fraction of np.matmul's 3 x 3 by 3 call in the same run;
#: Python lists and tuples of one element at most this many µs; at N = 100 at least this
#: many times faster than numpy-quaternion.
SMALL_FACADE_TARGET_US, SMALL_FACADE_MATMUL_FRACTION = 0.3, 0.25
LIST_CALL_TARGET_US = 1.0
SMALL_VS_NUMPY_QUATERNION = (100, 1.5)
#: Two threads against one on the compute-bound kernels, float64, out= given.
THREAD_SCALING_N = 10**6
THREAD_SCALING_TARGET = 1.7


def row_verdict(target: str | None, row: dict) -> str | None:
    """'ok' or 'MISS ...' where a target of kind `target`, or a copy-fraction target of
    the row's kernel, applies to this row, else None."""
    verdicts = [v for v in (kind_verdict(target, row), compute_copy_verdict(row)) if v is not None]
    if not verdicts:
        return None
    misses = [v.removeprefix("MISS ") for v in verdicts if v != "ok"]
    return "MISS " + ",".join(misses) if misses else "ok"


def compute_copy_verdict(row: dict) -> str | None:
    """The verdict of COMPUTE_COPY_TARGETS or TRACK_COPY_TARGETS on this row, if one applies."""
    kernel, n = row["kernel"], row["n"]
    if kernel in COMPUTE_COPY_TARGETS and n in COMPUTE_COPY_SIZES:
        goal = COMPUTE_COPY_TARGETS[kernel]
    elif kernel in TRACK_COPY_TARGETS and n == TRACK_COPY_SIZE:
        goal = TRACK_COPY_TARGETS[kernel]
    else:
        return None
    return "ok" if row["copy_fraction"] >= goal else f"MISS copy<{goal}"


def kind_verdict(target: str | None, row: dict) -> str | None:
    """'ok' or 'MISS ...' where a target of kind `target` (Case.target) applies to this row, else None."""
    n = row["n"]
    if target == "memory" and n in MEMORY_TARGETS:
        goal = MEMORY_TARGETS[n]
        return "ok" if row["copy_fraction"] >= goal else f"MISS copy<{goal}"
    if target == "transcendental" and n == TRANSCENDENTAL_TARGET[0] and row["compared"]:
        _, vs_numpy, vs_peer = TRANSCENDENTAL_TARGET
        misses = []
        if row["speedup_vs_numpy"] is not None and row["speedup_vs_numpy"] < vs_numpy:
            misses.append(f"numpy<{vs_numpy:g}x")
        unit = row.get("speedup_vs_numpy_unit")
        if row["dtype"] == "float64" and unit is not None and unit < UNIT_NUMPY_TARGET:
            misses.append(f"numpy-unit<{UNIT_NUMPY_TARGET:g}x")
        if row["speedup_vs_best_peer"] is not None and row["speedup_vs_best_peer"] < vs_peer:
            misses.append(f"peer<{vs_peer:g}x")
        return "MISS " + ",".join(misses) if misses else "ok"
    if target == "skinning" and n == SKINNING_TARGET[0] and row["compared"]:
        goal = SKINNING_TARGET[1]
        speedup = row["speedup_vs_numpy"]
        return "ok" if speedup is None or speedup >= goal else f"MISS numpy<{goal:g}x"
    if target == "scipy" and n == SCIPY_TARGET[0] and row["compared"]:
        goal = SCIPY_TARGET[1]
        seconds = row["seconds"]
        if "scipy" not in seconds:
            return None
        return "ok" if seconds["scipy"] / seconds["quatkit_allocating"] >= goal else f"MISS scipy<{goal:g}x"
    return None


def small_call_verdict(micros: float) -> str:
    return "ok" if micros <= SMALL_CALL_TARGET_US else "MISS"


def facade_verdict(overhead_micros: float) -> str:
    return "ok" if overhead_micros <= FACADE_OVERHEAD_TARGET_US else "MISS"


def scaling_verdict(speedup: float) -> str:
    return "ok" if speedup >= THREAD_SCALING_TARGET else f"MISS <{THREAD_SCALING_TARGET:g}x"


def small_facade_verdict(row: dict) -> str | None:
    """The verdict of a small-call row (harness.small_calls) at N = 1 or at the N of
    SMALL_VS_NUMPY_QUATERNION; None at other N. At N = 1 the fraction of np.matmul is
    the median ratio of the two calls timed in turn."""
    if row["n"] == 1:
        if row["facade_over_matmul"] > SMALL_FACADE_MATMUL_FRACTION:
            return f"MISS >{SMALL_FACADE_MATMUL_FRACTION:g} matmul"
        return "ok" if row["facade"] <= SMALL_FACADE_TARGET_US else f"MISS >{SMALL_FACADE_TARGET_US:g} µs"
    n, speedup = SMALL_VS_NUMPY_QUATERNION
    if row["n"] == n:
        return "ok" if row["speedup_vs_numpy_quaternion"] >= speedup else f"MISS <{speedup:g}x"
    return None


def list_call_verdict(micros: float) -> str:
    return "ok" if micros <= LIST_CALL_TARGET_US else "MISS"
