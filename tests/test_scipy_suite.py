"""SciPy's own tests of Rotation, Slerp, RotationSpline and the symmetry groups, on quatkit.

Each of SciPy's test files runs in a fresh interpreter, ``python -m pytest <file>
-p scipy_backend``, the plugin making quatkit compute every number SciPy's
``Rotation`` backend computes, ``RotationSpline`` and ``Rotation.create_group``
(tests/scipy_backend.py). SciPy's tests run on numpy only: ``SCIPY_ARRAY_API`` is
unset, so SciPy's ``xp`` fixture has the one parameter ``numpy``. The run must
pass with only the tests in DESELECTED left out, and must have reached quatkit
through every entry point its file exercises (the plugin counts the calls).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import quatkit
from scipy_backend import BACKEND_FUNCTIONS, CALLS_PREFIX

scipy = pytest.importorskip("scipy")
SCIPY_DIR = Path(scipy.__file__).parent
SCIPY_TESTS = SCIPY_DIR / "spatial" / "transform" / "tests"

# SciPy tests left out, each with the reason. Every entry must match a test SciPy
# collects (checked from the run's count of deselected tests).
DESELECTED = {
    "test_rotation.py::test_cython_backend_selection": (
        "asserts which of SciPy's modules backs a Rotation (`r._backend is "
        "cython_backend`): the implementation detail this suite replaces"
    ),
    "test_rotation.py::test_align_vectors_no_noise[numpy]": (
        "compares the components of `Rotation.random(rng=seed)` with those of "
        "`align_vectors`' estimate of it, signs included. Neither SciPy's nor "
        "quatkit's random rotations have a sign rule; quatkit draws another sample "
        "from the seed (Shoemake's method), one whose largest component is negative, "
        "and the estimate is the same rotation with the other sign (-q to rounding), "
        "the sign of SciPy's matrix-to-quaternion rule (largest component positive)"
    ),
}

# Under the sanitizers' instrumented build (scripts/sanitize.sh preloads libasan) the
# kernels' sines and cosines come from scalar libm where the release build calls
# libmvec's vector variants; both are within their documented bounds, and they differ in
# the last bits (from_euler's cos 40° by 2 ulp). These tests ask for agreement to 1e-16.
if "libasan" in os.environ.get("LD_PRELOAD", ""):
    DESELECTED["test_rotation.py::test_slerp_call_scalar_time[numpy]"] = (
        "asks for 1e-16 rad from a chain of from_euler, Slerp and magnitude: the "
        "instrumented build's scalar sines round differently in the last bit"
    )

# The spline and group files test quatkit through these entry points.
ENTRY_POINTS = {
    "test_rotation.py": BACKEND_FUNCTIONS,
    "test_rotation_spline.py": ("RotationSpline",),
    "test_rotation_groups.py": ("create_group", "reduce"),
}


def _run_scipy_tests(path: Path, workdir: Path) -> subprocess.CompletedProcess[str]:
    here = Path(__file__).parent
    package_root = Path(quatkit.__file__).parent.parent
    env = {k: v for k, v in os.environ.items() if k != "SCIPY_ARRAY_API"}
    env["PYTHONPATH"] = os.pathsep.join(
        [str(package_root), str(here)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])
    )
    ini = workdir / "pytest.ini"
    ini.write_text("[pytest]\n")  # none of quatkit's settings (warnings as errors, markers)
    # With SciPy's test folder as the root directory the node ids are DESELECTED's.
    deselect = [
        arg
        for test_id in DESELECTED
        if test_id.startswith(path.name + "::")
        for arg in ("--deselect", test_id)
    ]
    command = [
        sys.executable, "-m", "pytest", str(path), "-q", "-p", "no:cacheprovider",
        "-p", "scipy_backend", "-c", str(ini), "--rootdir", str(path.parent),
        # SciPy's conftest.py (the xp fixture, its markers) sits at the package root.
        "--confcutdir", str(SCIPY_DIR), *deselect,
    ]
    return subprocess.run(
        command, cwd=workdir, env=env, capture_output=True, text=True, timeout=600, check=False
    )


@pytest.mark.parametrize("name", list(ENTRY_POINTS))
def test_scipy_rotation_tests_pass_with_quatkit_numbers(name: str, tmp_path: Path) -> None:
    path = SCIPY_TESTS / name
    if not path.exists():
        pytest.skip(f"SciPy's tests are not installed ({path} is missing)")
    result = _run_scipy_tests(path, tmp_path)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-20000:]

    summary = re.findall(r"(\d+) (passed|failed|errors?|deselected)", output)
    counts = {kind: int(n) for n, kind in summary}
    assert counts.get("passed", 0) > 0, output[-5000:]
    expected_deselected = sum(test_id.startswith(name + "::") for test_id in DESELECTED)
    assert counts.get("deselected", 0) == expected_deselected, output[-5000:]

    line = next(ln for ln in output.splitlines() if ln.startswith(CALLS_PREFIX))
    calls = json.loads(line[len(CALLS_PREFIX):])
    uncalled = [entry for entry in ENTRY_POINTS[name] if not calls.get(entry)]
    assert not uncalled, f"SciPy's {name} never reached quatkit's {uncalled}"
