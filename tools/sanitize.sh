#!/usr/bin/env bash
# Builds everything with ASan + UBSan (clang 14) in build-asan/ and runs the tests that
# exercise the project's C++ (ctest labels unit and e2e; the oracle, golden and install
# tiers add nothing under a sanitizer that the plain build has not checked), then each
# fuzz target for FUZZ_RUNS executions (default 2000) from its seeds with seed 1: the same
# inputs on every machine, so that CI never turns on luck (search longer and at random
# with tools/fuzz.sh). The libraries carry the fuzzers' coverage instrumentation too, so
# that one build serves both.
# The Release flags that users build with, plus the line tables that the reports' stack
# traces need (CMakeLists.txt). Leaks inside Mesa's OSMesa are suppressed
# (tests/lsan.supp); nothing of ours is.
set -euo pipefail
cd "$(dirname "$0")/.."
CXX=clang++-14 cmake -S . -B build-asan -DHANDSIM_SANITIZE=ON -DHANDSIM_FUZZ=ON -DHANDSIM_BUILD_BENCHMARKS=OFF -DHANDSIM_PYTHON=OFF \
  -DCMAKE_BUILD_TYPE=Release
cmake --build build-asan -j2
LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp" UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j2 -L 'unit|e2e'
FUZZ_RUNS=${FUZZ_RUNS:-2000} FUZZ_SEED=${FUZZ_SEED:-1} FUZZ_BUILD_DIR=build-asan tools/fuzz.sh
