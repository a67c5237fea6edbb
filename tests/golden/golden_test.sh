#!/usr/bin/env bash
# Runs the screwing scenario and compares it with the golden log (see README.md here).
set -euo pipefail
handsim=$1 source=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$source"
"$handsim" run scenes/screwing.yaml --quiet --no-render --out "$out"
"$handsim" compare "$out/log.csv" tests/golden/screwing_log.csv \
  --columns '^(obj_[xyz]|f[0-9]_(des|meas)_[xyz])$' --atol 1e-4 --rtol 0
