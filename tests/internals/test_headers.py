"""Every header in cpp/ compiles on its own: a translation unit holding only
``#include "<header>"`` passes the compiler's syntax check, so each header includes
what it uses. (CMake's ``header_check`` target builds the same units in a developer
build.)"""

from __future__ import annotations

import concurrent.futures
import os
import shutil
import subprocess
import sysconfig
from pathlib import Path

import numpy as np
import pytest

CPP = Path(__file__).resolve().parents[2] / "cpp"


def compiler() -> str | None:
    for name in (os.environ.get("CXX"), "c++", "g++", "clang++"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def glm_include() -> Path | None:
    """A directory holding glm/vec3.hpp: $GLM_INCLUDE_DIR, the system's, or a CMake fetch."""
    root = CPP.parent
    candidates = [os.environ.get("GLM_INCLUDE_DIR"), "/usr/include", "/usr/local/include"]
    candidates += ["/opt/homebrew/include", *map(str, sorted(root.glob("build/*/_deps/glm-src")))]
    for c in candidates:
        if c and (Path(c) / "glm" / "vec3.hpp").is_file():
            return Path(c)
    return None


@pytest.fixture(scope="module")
def command() -> list[str]:
    """The compiler's syntax check of a C++17 translation unit read from stdin."""
    cxx = compiler()
    if cxx is None:
        pytest.skip("no C++ compiler found (c++, g++, clang++ or $CXX)")
    glm = glm_include()
    if glm is None:
        pytest.skip("GLM headers not found (set GLM_INCLUDE_DIR, or install libglm-dev)")
    python = Path(sysconfig.get_paths()["include"])
    if not (python / "Python.h").is_file():
        pytest.skip(f"Python.h not found in {python} (install the Python development headers)")
    includes = [CPP, glm, python, Path(np.get_include())]
    return [cxx, "-std=c++17", "-fsyntax-only", *(f"-I{i}" for i in includes), "-x", "c++", "-"]


def compile_alone(command: list[str], header: str, extra: tuple[str, ...] = ()) -> subprocess.CompletedProcess:
    """The syntax check of a translation unit holding only ``#include "<header>"``."""
    return subprocess.run(
        command[:-3] + list(extra) + command[-3:],
        input=f'#include "{header}"\n',
        capture_output=True,
        text=True,
        timeout=120,
    )


def headers() -> list[str]:
    return sorted(p.relative_to(CPP).as_posix() for p in CPP.rglob("*.hpp"))


def test_every_header_compiles_alone(command):
    found = headers()
    # The kernels, the loops and the entry point: the glob sees every room.
    assert {"entry.hpp", "loops/adapters.hpp", "quatkit/common.hpp"} <= set(found), found
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        results = dict(zip(found, pool.map(lambda h: compile_alone(command, h), found)))
    failures = {h: r.stderr.strip().splitlines()[:8] for h, r in results.items() if r.returncode != 0}
    assert not failures, "headers that do not compile alone:\n" + "\n".join(
        f"{h}:\n  " + "\n  ".join(lines) for h, lines in failures.items()
    )


def test_the_check_fails_for_a_header_missing_an_include(command, tmp_path):
    # std::vector used without <vector>: alone, this header must not compile.
    (tmp_path / "lacking.hpp").write_text("#pragma once\ninline std::vector<int> v;\n")
    result = compile_alone(command, "lacking.hpp", (f"-I{tmp_path}",))
    assert result.returncode != 0
    assert "vector" in result.stderr
