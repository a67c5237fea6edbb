#!/usr/bin/env bash
# Builds the libFuzzer targets (clang 14, ASan + UBSan) in build-fuzz/ and runs each for
# SECONDS (default 60) from the seed corpus in tests/fuzz/corpus/. A crash leaves its
# input as crash-* in build-fuzz/; make it a regression test.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
CXX=clang++-14 cmake -S . -B build-fuzz -DHANDSIM_FUZZ=ON -DHANDSIM_BUILD_TESTS=OFF \
  -DHANDSIM_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-fuzz -j2 --target grasp_file_fuzz solver_fuzz scenario_fuzz
mkdir -p build-fuzz/corpus/grasp build-fuzz/corpus/solver build-fuzz/corpus/scenario
cp -n tests/fuzz/corpus/grasp/* build-fuzz/corpus/grasp/
cp -n tests/fuzz/corpus/solver/* build-fuzz/corpus/solver/  # inputs that once crashed
cp -n scenes/*.yaml build-fuzz/corpus/scenario/  # the shipped scenes are the seeds
cd build-fuzz
export LSAN_OPTIONS="suppressions=$PWD/../tests/lsan.supp"
./tests/fuzz/grasp_file_fuzz -max_total_time="$seconds" -timeout=5 corpus/grasp
./tests/fuzz/solver_fuzz -max_total_time="$seconds" -timeout=5 corpus/solver
./tests/fuzz/scenario_fuzz -max_total_time="$seconds" -timeout=5 corpus/scenario
