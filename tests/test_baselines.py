"""The benchmark's pure-NumPy baselines and peer calls compute what quatkit computes.

Every case of benchmarks/cases.py times quatkit against a baseline written separately
in NumPy (beside the case, in its benchmarks/bench_<family>.py) and against
SciPy's and numpy-quaternion's calls; a speed-up means something only if they all
compute the same thing. Here each one is compared with quatkit on the case's own seeded
inputs, two independently written implementations that must agree. Also: the cases
keep asv's layout, so that asv can run the suite as it stands.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # the benchmarks package sits beside tests/, not in python/
    sys.path.insert(0, str(ROOT))

import benchmarks  # noqa: E402
from benchmarks.cases import CASES  # noqa: E402
from benchmarks.suite import Case, Samples, as_tuple  # noqa: E402
from quatkit import ufuncs  # noqa: E402

SIZE = 1000  # elements per comparison
DTYPES = ("float32", "float64")
TOLERANCE = {"float32": {"rtol": 1e-4, "atol": 1e-5}, "float64": {"rtol": 1e-9, "atol": 1e-11}}


def disagreement(actual, expected, dtype, up_to_sign: bool) -> str | None:
    """None when every output agrees within the dtype's tolerance, else what differs.
    An output whose last axis has length 4 is a quaternion; with `up_to_sign` each one
    may match either q or −q (the same rotation)."""
    actual, expected = as_tuple(actual), as_tuple(expected)
    if len(actual) != len(expected):
        return f"{len(actual)} outputs, expected {len(expected)}"
    tolerance = TOLERANCE[dtype]
    for index, (a, e) in enumerate(zip(actual, expected)):
        a, e = np.asarray(a, dtype=np.float64), np.asarray(e, dtype=np.float64)
        if a.shape != e.shape:
            return f"output {index}: shape {a.shape}, expected {e.shape}"
        close = np.isclose(a, e, equal_nan=True, **tolerance)
        difference = np.abs(a - e)
        if a.ndim > 0 and a.shape[-1] == 4:
            close = close.all(axis=-1)
            difference = difference.max(axis=-1, initial=0)
            if up_to_sign:  # each quaternion against the nearer of e and −e
                close |= np.isclose(a, -e, equal_nan=True, **tolerance).all(axis=-1)
                difference = np.minimum(difference, np.abs(a + e).max(axis=-1, initial=0))
        elif a.ndim > 1:
            close = close.reshape(a.shape[0], -1).all(axis=-1)  # one verdict per element
        if not close.all():
            bad = close.size - np.count_nonzero(close)
            return (f"output {index}: {bad} of {close.size} elements differ "
                    f"(max |difference| {np.nanmax(difference):.3g})")
    return None


def quatkit_and_baseline(case: Case, dtype: str):
    inputs = case.inputs(Samples(SIZE, dtype))
    return inputs, getattr(ufuncs, case.kernel)(*inputs), case.baseline(*inputs)


CASE_IDS = [case.name for case in CASES]


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_baseline_agrees_with_quatkit(case, dtype):
    _, ours, expected = quatkit_and_baseline(case, dtype)
    problem = disagreement(ours, expected, dtype, up_to_sign=case.rotation_valued)
    assert problem is None, f"{case.name} {dtype}: {problem}"


UNIT_CASES = [case for case in CASES if case.unit_baseline is not None]


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("case", UNIT_CASES, ids=[case.name for case in UNIT_CASES])
def test_unit_input_baseline_agrees_with_quatkit(case, dtype):
    # The lean NumPy version (benchmarks' "NumPy, unit inputs") on the case's own inputs.
    inputs = case.inputs(Samples(SIZE, dtype))
    problem = disagreement(getattr(ufuncs, case.kernel)(*inputs), case.unit_baseline(*inputs), dtype,
                           up_to_sign=case.rotation_valued)
    assert problem is None, f"{case.name} {dtype}: {problem}"


PEERS = [(case, peer) for case in CASES for peer in case.peers]


@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("case, peer", PEERS, ids=[f"{case.name}-{peer.name}" for case, peer in PEERS])
def test_peer_computes_what_the_baseline_does(case, peer, dtype):
    # Peers may return either sign of a quaternion, and are held to our dtype's
    # tolerance (the libraries compute in float64).
    inputs = case.inputs(Samples(SIZE, dtype))
    expected = case.baseline(*inputs)
    problem = disagreement(peer.result(peer.run(*peer.prepare(*inputs))), expected, dtype, up_to_sign=True)
    assert problem is None, f"{peer.name} on {case.name} {dtype}: {problem}"


def test_every_case_names_a_ufunc_quatkit_has():
    assert [case.name for case in CASES if not hasattr(ufuncs, case.kernel)] == []
    assert len(set(CASE_IDS)) == len(CASES)


# --------------------------------------------------------------------------- asv's layout

# asv's benchmark prefixes, in either spelling (its "Writing benchmarks" page).
ASV_NAME = re.compile(r"^(time_|track_|mem_|peakmem_|timeraw_"
                      r"|Time[A-Z_]|Track[A-Z_]|Mem[A-Z_]|PeakMem[A-Z_]|Timeraw[A-Z_])")


def asv_benchmarks():
    """(module, class or None, name) of what asv would time in benchmarks/: every
    function or method with a benchmark prefix, in every module, where the module's
    attribute is public and its class not abstract."""
    found = []
    for info in pkgutil.walk_packages(benchmarks.__path__, "benchmarks."):
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            if name.startswith("_"):
                continue
            if inspect.isclass(value) and not inspect.isabstract(value):
                found += [(info.name, value, member) for member, attr in inspect.getmembers(value)
                          if inspect.isfunction(attr) and ASV_NAME.match(member)]
            elif inspect.isfunction(value) and ASV_NAME.match(name):
                found.append((info.name, None, name))
    return found


def test_asv_finds_only_the_cases_timed_methods():
    strays = [(module, cls and cls.__name__, name) for module, cls, name in asv_benchmarks()
              if not (cls is not None and issubclass(cls, Case) and name.startswith("time_"))]
    assert strays == []


def test_asv_times_every_case_on_quatkit_the_baseline_and_each_peer():
    found = {(cls, name) for _, cls, name in asv_benchmarks()}
    for case in CASES:
        expected = {"time_quatkit", "time_quatkit_allocating", "time_numpy"} | {p.method for p in case.peers}
        assert {name for cls, name in found if cls is type(case)} == expected, case.name


@pytest.mark.parametrize("case", CASES, ids=CASE_IDS)
def test_asv_setup_and_timed_methods_run(case):
    n, dtype = 20, "float32"
    case.setup(n, dtype)
    for name, method in inspect.getmembers(case, inspect.ismethod):
        if name.startswith("time_"):
            method(n, dtype)
    reference = case.baseline(*case.args)
    case.time_quatkit(n, dtype)  # writes into case.out
    assert disagreement(case.out, reference, dtype, up_to_sign=case.rotation_valued) is None


def test_every_copy_fraction_target_names_a_case_kernel():
    from benchmarks import targets

    kernels = {case.kernel for case in CASES}
    named = set(targets.COMPUTE_COPY_TARGETS) | set(targets.TRACK_COPY_TARGETS)
    assert named <= kernels, sorted(named - kernels)


@pytest.mark.parametrize(
    ("target", "row", "verdict"),
    [
        ("transcendental", {"kernel": "slerp", "n": 10**7, "copy_fraction": 0.79}, "MISS copy<0.8"),
        ("transcendental", {"kernel": "slerp", "n": 10**7, "copy_fraction": 0.81}, "ok"),
        ("transcendental", {"kernel": "squad", "n": 10**6, "copy_fraction": 0.55, "compared": False}, "ok"),
        ("transcendental", {"kernel": "track_slerp", "n": 10**7, "copy_fraction": 0.01}, None),
        ("transcendental", {"kernel": "track_squad", "n": 10**6, "copy_fraction": 0.1, "compared": False},
         "MISS copy<0.15"),
        ("memory", {"kernel": "to_axis_angle", "n": 10**7, "copy_fraction": 0.85}, "MISS copy<0.9"),
        (None, {"kernel": "integrate_path", "n": 10**4, "copy_fraction": 0.1}, None),
        ("transcendental", {"kernel": "exp", "n": 10**6, "copy_fraction": 0.5, "compared": True, "dtype": "float64",
                            "speedup_vs_numpy": 20.0, "speedup_vs_best_peer": 4.0}, "MISS peer<5x,copy<0.8"),
    ],
)
def test_row_verdict_combines_the_case_target_and_the_copy_target(target, row, verdict):
    from benchmarks import targets

    assert targets.row_verdict(target, row) == verdict
