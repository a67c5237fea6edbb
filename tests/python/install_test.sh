#!/usr/bin/env bash
# The python component of BUILD_DIR installs into a scratch prefix as the handsim package
# (the compiled module and the pure-Python modules, nothing else), and Debian's python3
# imports it from there, away from the build tree, and runs Example 1 and a scenario.
#   install_test.sh SOURCE_DIR BUILD_DIR SCRATCH_DIR
set -euo pipefail
src=$1
build=$2
scratch=$3
rm -rf "$scratch"
mkdir -p "$scratch"
fail() { echo "python install_test: $*" >&2; exit 1; }

cmake --install "$build" --component python --prefix "$scratch/prefix" >"$scratch/install.log"
site=$(find "$scratch/prefix" -type d -name dist-packages)
[ -n "$site" ] || fail "no dist-packages directory under the prefix"
case "$site" in */lib/python3.*/dist-packages) ;; *) fail "installed into $site" ;; esac
others=$(find "$scratch/prefix" -type f | grep -v -e "^$site/handsim/[a-z_]*\.py$" \
           -e "^$site/handsim/_core\..*\.so$" || true)
[ -z "$others" ] || fail "the python component installed more: $others"

cd "$scratch"
PYTHONPATH="$site" /usr/bin/python3 - "$src" "$site" <<'PY'
import os, sys
import handsim
src, site = sys.argv[1], sys.argv[2]
assert os.path.dirname(handsim.__file__) == os.path.join(site, "handsim"), handsim.__file__
g = handsim.gfo.load_grasp(os.path.join(src, "scenes/grasps/paper_example1.yaml"))
r = handsim.gfo.SigmaSolver(alpha=g["alpha"], dead_band=g["dead_band"]).solve(
    g["positions"], g["normals"], g["mu"], g["wrench"], g["mass"])
assert r["iterations"] == 32 and round(r["norm"], 2) == 19.57, r
run = handsim.run(os.path.join(src, "scenes/screwing.yaml"))
assert run["summary"]["status"] == "completed"
assert handsim.criteria(run, handsim.load_scenario(os.path.join(src, "scenes/screwing.yaml")))["ok"]
print("installed package imports and runs:", handsim.__file__)
PY
