#!/usr/bin/env bash
# glibc's libmvec against SLEEF (Debian's libsleef-dev, not a dependency of quatkit):
# compiles compare.cpp and prints ns per element and the largest error in ulp of each
# vector function at each width this CPU runs.
#   bash benchmarks/vector_math/run.sh
set -euo pipefail
cd "$(dirname "$0")"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
"${CXX:-g++}" -O2 -std=c++17 -mavx2 -mfma -mavx512f compare.cpp -o "$out" -lsleef -ldl -lm
grep -m1 "model name" /proc/cpuinfo
"$out"
