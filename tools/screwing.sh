#!/usr/bin/env bash
# The main job: the paper's screwing task (its criteria in runs/screwing/summary.json and
# its page, runs/screwing/report.html), its warm-start comparison and a repeat run for
# determinism (printed by tools/screwing_report.py), the plots and the frames of the main
# run (runs/screwing/frames/).
set -euo pipefail
cd "$(dirname "$0")/.."
handsim=${HANDSIM:-build/handsim}
"$handsim" run scenes/screwing.yaml --force --out runs/screwing
"$handsim" run scenes/screwing.yaml --force --quiet --no-render --out runs/screwing_cold \
  --set control.grasp.warm_start=false
"$handsim" run scenes/screwing.yaml --force --quiet --no-render --out runs/screwing_repeat
tools/plot_run.py runs/screwing
status=0
tools/screwing_report.py runs/screwing --cold runs/screwing_cold --repeat runs/screwing_repeat ||
  status=$?
exit "$status"
