#!/usr/bin/env bash
# GL (OSMesa, and the LLVM it pulls in) is loaded only by a run that renders: the dynamic
# loader's own log (LD_DEBUG=libs) must not name OSMesa for --help, solve, compare or a
# headless run, and must for a run that draws (which shows the check can see it).
#   gl_loading_test.sh HANDSIM SOURCE_DIR
set -euo pipefail
handsim=$1 source=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cd "$source"
loads_gl() {  # exit 0 if running handsim with these arguments maps libOSMesa
  LD_DEBUG=libs "$handsim" "$@" 2>"$out/loader.log" >/dev/null || true
  grep -q 'calling init: .*libOSMesa' "$out/loader.log"
}
expect_no_gl() {
  if loads_gl "$@"; then
    echo "FAIL: handsim $* loads OSMesa" >&2
    exit 1
  fi
}
expect_no_gl --help
expect_no_gl solve scenes/grasps/paper_example1.yaml
"$handsim" run scenes/box_on_table.yaml --quiet --no-render --out "$out/a"
"$handsim" run scenes/box_on_table.yaml --quiet --no-render --out "$out/b"
expect_no_gl compare "$out/a/log.csv" "$out/b/log.csv"
expect_no_gl run scenes/box_on_table.yaml --quiet --no-render --out "$out/c"
if ! loads_gl run scenes/box_on_table.yaml --quiet --set render.fps=5 --set duration=0.2 \
  --set render.snapshots=[] --out "$out/d"; then
  echo "FAIL: a rendering run does not show OSMesa in the loader's log" >&2
  exit 1
fi
echo "GL loaded only by the rendering run"
