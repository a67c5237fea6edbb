#!/usr/bin/env bash
# Builds the libFuzzer targets (clang 14, ASan + UBSan) in build-fuzz/ and runs each for
# SECONDS (default 60) from the seed corpus in tests/fuzz/corpus/ (and the shipped scenes).
#   tools/fuzz.sh [SECONDS] [TARGET...]     default: every target
# With FUZZ_RUNS=N set, each target runs N executions instead of for SECONDS, and with
# FUZZ_SEED=S from libFuzzer's seed S (else a random one) on the same inputs. With
# FUZZ_BUILD_DIR=DIR, the targets of that already configured build (-DHANDSIM_FUZZ=ON) are
# used: tools/sanitize.sh does so. A crash leaves its input as crash-* in the build
# directory; make it a seed and a regression test. Exits non-zero on the first finding.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
all=(grasp_file_fuzz solver_fuzz scenario_fuzz run_fuzz compare_fuzz set_fuzz mesh_fuzz urdf_fuzz)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")
build=${FUZZ_BUILD_DIR:-build-fuzz}
if [ -z "${FUZZ_BUILD_DIR:-}" ]; then
  CXX=clang++-14 cmake -S . -B build-fuzz -DHANDSIM_FUZZ=ON -DHANDSIM_BUILD_TESTS=OFF \
    -DHANDSIM_BUILD_BENCHMARKS=OFF -DHANDSIM_PYTHON=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$build" -j2 --target "${targets[@]}"
seeds() {  # the corpus folder of a target, and where its seeds come from
  case $1 in
    grasp_file_fuzz) echo grasp tests/fuzz/corpus/grasp ;;
    solver_fuzz) echo solver tests/fuzz/corpus/solver ;;
    scenario_fuzz | run_fuzz) echo scenario scenes tests/fuzz/corpus/scenario ;;
    compare_fuzz) echo compare tests/fuzz/corpus/compare ;;
    set_fuzz) echo set tests/fuzz/corpus/set ;;
    mesh_fuzz) echo mesh tests/fuzz/corpus/mesh ;;
    urdf_fuzz) echo urdf tests/fuzz/corpus/urdf tests/scenario/hands ;;
  esac
}
export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp"
for t in "${targets[@]}"; do
  read -r corpus sources <<<"$(seeds "$t")"
  mkdir -p "$build/corpus/$corpus"
  for src in $sources; do
    [ -d "$src" ] && find "$src" -maxdepth 1 -type f -exec cp -n {} "$build/corpus/$corpus/" \;
  done
  limit=(-max_total_time="$seconds")
  [ -n "${FUZZ_RUNS:-}" ] && limit=(-runs="$FUZZ_RUNS")
  [ -n "${FUZZ_SEED:-}" ] && limit+=(-seed="$FUZZ_SEED")
  echo "fuzz: $t"
  (cd "$build" && set +e && "./tests/fuzz/$t" "${limit[@]}" -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 \
     "corpus/$corpus" >"fuzz-$t.log" 2>&1
   rc=$?
   grep -E "^(stat::number_of_executed_units|==[0-9]+==ERROR|SUMMARY|Test unit written|artifact_prefix)" "fuzz-$t.log"
   exit $rc)
done
