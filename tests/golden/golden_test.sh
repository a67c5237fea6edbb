#!/usr/bin/env bash
# Runs a shipped scenario and compares it with its golden log (see README.md here).
#   golden_test.sh HANDSIM SOURCE_DIR SCENE      (SCENE: scenes/SCENE.yaml, SCENE_log.csv)
set -euo pipefail
handsim=$1 source=$2 scene=$3
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$source"
"$handsim" run "scenes/$scene.yaml" --quiet --no-render --out "$out"
"$handsim" compare "$out/log.csv" "tests/golden/${scene}_log.csv" \
  --columns '^(obj_[xyz]|f[0-9]_(des|meas)_[xyz])$' --atol 1e-4 --rtol 0
