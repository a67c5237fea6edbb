#!/usr/bin/env bash
# Installs everything handsim needs to build, test, plot and benchmark: Debian packages,
# then the 3D replay's npm packages (pinned by src/scenario/replay/package-lock.json).
# Uses sudo when not run as root; installs only what is missing, so it is safe to run
# twice.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libode-dev libyaml-cpp-dev libosmesa6-dev libpng-dev nlohmann-json3-dev libre2-dev
  liburdfdom-dev
  libgtest-dev libgmock-dev libbenchmark-dev clang-14 libclang-rt-14-dev clang-format-14
  python3 python3-numpy python3-yaml python3-matplotlib python3-cvxopt
  pybind11-dev python3-dev python3-distributed python3-pytest
  ffmpeg python3-pil
  chromium  # the 3D replay's browser test (tests/scenario/replay_browser_test.py)
  libmujoco-dev  # the physics peer benchmark only (tests/bench/physics_peer_bench.cpp)
)

# Node.js and npm build the 3D replay of report.html; Debian's where the machine has none.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then packages+=(nodejs npm); fi

sudo=()
if [ "$(id -u)" -ne 0 ]; then sudo=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages already installed"
else
  echo "setup: installing ${missing[*]}"
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# three.js and esbuild for the 3D replay, at the versions of the lock file; again only
# when the lock file changed since the last install.
replay="$(dirname "$0")/../src/scenario/replay"
stamp="$replay/node_modules/.handsim-lock.json"
if cmp -s "$replay/package-lock.json" "$stamp"; then
  echo "setup: the replay's npm packages already installed"
else
  echo "setup: npm ci in src/scenario/replay"
  (cd "$replay" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$replay/package-lock.json" "$stamp"
fi
