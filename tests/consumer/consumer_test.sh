#!/usr/bin/env bash
# gfo on its own:
#  1. the project configures with HANDSIM_GFO_ONLY=ON looking for no package but Eigen;
#  2. the gfo component of BUILD_DIR (the same target, built once) installs into a scratch
#     prefix with its headers, library and package config, and nothing else;
#  3. tests/consumer finds it with find_package(handsim COMPONENTS gfo), builds and runs.
#   consumer_test.sh SOURCE_DIR BUILD_DIR SCRATCH_DIR
set -euo pipefail
src=$1
build=$2
scratch=$3
rm -rf "$scratch"
mkdir -p "$scratch"
fail() { echo "consumer_test: $*" >&2; exit 1; }

cmake -S "$src" -B "$scratch/gfo-only" -DHANDSIM_GFO_ONLY=ON >"$scratch/configure.log" ||
  fail "configuring with HANDSIM_GFO_ONLY=ON failed: $scratch/configure.log"
if grep -E '^(yaml-cpp|nlohmann_json|PNG|PkgConfig|GTest|benchmark)_DIR|^(ODE|OSMESA|RE2)_FOUND' \
     "$scratch/gfo-only/CMakeCache.txt"; then
  fail "HANDSIM_GFO_ONLY=ON looked for more than Eigen"
fi
grep -q '^Eigen3_DIR' "$scratch/gfo-only/CMakeCache.txt" || fail "Eigen was not looked for"

cmake --install "$build" --component gfo --prefix "$scratch/prefix" >"$scratch/install.log"
others=$(find "$scratch/prefix" -type f | grep -v -e '/include/handsim/gfo/' -e '/include/handsim/version.h$' \
           -e '/libhandsim_gfo\.a$' -e '/cmake/handsim/handsim-' || true)
[ -z "$others" ] || fail "the gfo component installed more: $others"

cmake -S "$src/tests/consumer" -B "$scratch/consumer" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
  >"$scratch/consumer-configure.log" || fail "find_package failed: $scratch/consumer-configure.log"
cmake --build "$scratch/consumer" >"$scratch/consumer-build.log" ||
  fail "the consumer did not build: $scratch/consumer-build.log"
"$scratch/consumer/consumer"
