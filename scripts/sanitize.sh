#!/usr/bin/env bash
# The memory-safety job: build the extension with AddressSanitizer and
# UndefinedBehaviorSanitizer and run the whole test suite under them.
#   bash scripts/sanitize.sh [pytest flags]
# Needs what the developer build needs (GLM, pybind11, numpy, the test extras) and a
# GCC or Clang with the sanitizer runtimes. The instrumented extension is built in
# build/asan and installed with the façade into a temporary directory, which the tests
# import: the developer build in python/quatkit is left alone.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
CXX=${CXX:-c++}
build=build/asan

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
# Release's -O3: the optimised loops (vectorised, one clone per instruction set) are what
# ships; RelWithDebInfo's name keeps the symbols (pybind11 strips Release builds), and
# line tables (-g1) are all the reports' stacks need.
cmake -S . -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O3 -g1 -DNDEBUG" \
  -DQUATKIT_SANITIZE=ON \
  -DCMAKE_CXX_COMPILER="$CXX" -DPython_EXECUTABLE="$(command -v "$PY")" \
  -Dpybind11_DIR="$("$PY" -m pybind11 --cmakedir)"
cmake --build "$build"

prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
cp python/quatkit/*.py python/quatkit/py.typed python/quatkit/_core.pyi "$prefix/quatkit/"

# CPython is not instrumented, so the ASan runtime must be loaded before anything else
# (and UBSan's with it). Leak checking stays off: the interpreter does not free its own
# allocations at exit, and every one of them would be reported; test_memory.py checks
# quatkit's leaks instead (traced memory, reference counts, RSS); a small quarantine
# keeps that RSS check meaningful. Python's own allocator stays: the kernels touch only
# numpy's buffers, which are malloc'd (so checked) anyway, and under PYTHONMALLOC=malloc
# tracemalloc reports growth that the process's memory does not show.
asan=$("$CXX" -print-file-name=libasan.so)
ubsan=$("$CXX" -print-file-name=libubsan.so)
export LD_PRELOAD="$asan $ubsan${LD_PRELOAD:+ $LD_PRELOAD}"
export ASAN_OPTIONS=detect_leaks=0:quarantine_size_mb=16:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export PYTHONPATH="$prefix"

# The suite must run the instrumented build, nothing else.
"$PY" -c "import sys, quatkit._core as c; sys.exit(not c.__file__.startswith('$prefix'))"
"$PY" -m pytest -p no:cacheprovider "$@"
