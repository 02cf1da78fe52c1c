#!/usr/bin/env bash
# The AVX2 job: build the extension with the AVX-512 clone of every fast loop left out
# (QUATKIT_NO_AVX512), so that the AVX2 code, which an AVX-512 machine never runs,
# passes the whole test suite too.
#   bash scripts/avx2.sh [pytest flags]
#   bash scripts/avx2.sh --bench [benchmarks.run flags]   the benchmark on that build
# Needs what the developer build needs. Built in build/avx2 and installed with the
# façade into a temporary directory, which the tests import: the developer build in
# python/quatkit is left alone.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
build=build/avx2

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S . -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DQUATKIT_NO_AVX512=ON \
  -DPython_EXECUTABLE="$(command -v "$PY")" -Dpybind11_DIR="$("$PY" -m pybind11 --cmakedir)"
cmake --build "$build"

prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
cp python/quatkit/*.py python/quatkit/py.typed python/quatkit/_core.pyi "$prefix/quatkit/"
export PYTHONPATH="$prefix"
"$PY" -c "import sys, quatkit._core as c; sys.exit(not c.__file__.startswith('$prefix'))"
# Which clone runs is the CPU's choice: say so when this machine could not run the AVX2
# clone (x86-64-v3: AVX2 with FMA) at all.
{ grep -qw avx2 /proc/cpuinfo && grep -qw fma /proc/cpuinfo; } 2>/dev/null ||
  echo "avx2.sh: this CPU has no AVX2 with FMA; the baseline clone is tested" >&2
if [ "${1:-}" = --bench ]; then
  shift
  PYTHONPATH="$prefix:$PWD" "$PY" -m benchmarks.run "$@"
else
  "$PY" -m pytest -p no:cacheprovider "$@"
fi
