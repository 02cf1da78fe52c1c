#!/usr/bin/env bash
# quatkit's one entry point on a fresh Debian/Ubuntu machine:
#   bash scripts/run.sh bench [benchmark flags]   build, then the benchmark against NumPy
#   bash scripts/run.sh test  [pytest flags]      build, then the test suite
#   bash scripts/run.sh sanitize [pytest flags]   the test suite on an ASan + UBSan build
#   bash scripts/run.sh avx2 [pytest flags]       the test suite on a build without AVX-512 code
#   bash scripts/run.sh docs [sphinx flags]       the documentation site, into docs/_build/html
# It installs what the machine lacks (GLM headers, a virtual environment with the
# Python dependencies), builds quatkit into .venv and runs from there.
set -euo pipefail
cd "$(dirname "$0")/.."
task=${1:-test}
shift || true

have_glm() {
  for d in /usr/share/cmake/glm /usr/lib/cmake/glm /usr/local/lib/cmake/glm /usr/local/share/cmake/glm \
           /usr/lib/*/cmake/glm; do
    [ -f "$d/glmConfig.cmake" ] && return 0
  done
  return 1
}

as_root() { if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi; }

apt_install() {
  as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
}

if ! have_glm; then
  echo "run.sh: installing GLM headers (libglm-dev)" >&2
  apt_install libglm-dev
fi
command -v c++ >/dev/null || apt_install g++

PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  # --system-site-packages reuses numpy/scipy already on the machine; pip adds what is missing.
  "$PY" -m venv --system-site-packages .venv 2>/dev/null || { apt_install python3-venv; "$PY" -m venv --system-site-packages .venv; }
fi
VPY=.venv/bin/python
pip_install() { "$VPY" -m pip install -q --disable-pip-version-check "$@"; }
extras=test
[ "$task" = bench ] && extras=test,bench
[ "$task" = docs ] && extras=docs

# quatkit is reinstalled only when what it is built from has changed: the sources, the
# build configuration, the interpreter, the extras asked for. The build has no build
# isolation, so CMake, pybind11 and the compiler keep their paths from one build to
# the next, and CMake and Ninja in build/<wheel tag> recompile only what changed.
built_from() {
  {
    "$VPY" -VV
    echo "$extras"
    find cpp python CMakeLists.txt pyproject.toml -type f ! -name '*.so' ! -path '*/__pycache__/*' -print0 |
      LC_ALL=C sort -z | xargs -0 sha256sum
  } | sha256sum | cut -d' ' -f1
}
stamp=.venv/quatkit-built-from
if [ "$(cat "$stamp" 2>/dev/null)" != "$(built_from)" ]; then
  pip_install --upgrade "pip>=23"
  # the build requirements of pyproject.toml's [build-system], and CMake and Ninja
  mapfile -t requires < <("$VPY" -c 'import ast, re, sys
text = open("pyproject.toml").read().split("[build-system]", 1)[1]
print(*ast.literal_eval(re.search(r"requires\s*=\s*(\[.*?\])", text, re.S).group(1)), sep="\n")')
  pip_install "${requires[@]}" cmake ninja
  pip_install --no-build-isolation ".[$extras]"
  built_from > "$stamp"
fi

case "$task" in
  # The suite runs on every core (pytest-xdist; `-n 1` or `-p no:xdist` for one process);
  # pytest-benchmark, where installed, would refuse to run beside xdist.
  test)  exec "$VPY" -m pytest -n auto -p no:benchmark "$@" ;;
  bench) exec "$VPY" -m benchmarks.run "$@" ;;
  sanitize)  # the ASan + UBSan build and test run; it builds with CMake itself
    PATH="$PWD/.venv/bin:$PATH" PYTHON="$VPY" exec bash scripts/sanitize.sh "$@" ;;
  avx2)  # the test run on the AVX2 and baseline code; it builds with CMake itself
    PATH="$PWD/.venv/bin:$PATH" PYTHON="$VPY" exec bash scripts/avx2.sh "$@" ;;
  docs)  # warnings are errors (numpydoc's validation, unresolved references, broken links)
    exec "$VPY" -m sphinx -b html -W --keep-going -n "$@" docs docs/_build/html ;;
  *) echo "usage: bash scripts/run.sh {test|bench|sanitize|avx2|docs} [args...]" >&2; exit 2 ;;
esac
