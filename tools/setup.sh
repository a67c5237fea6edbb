#!/usr/bin/env bash
# Installs everything handsim needs to build, test, plot and benchmark, from Debian
# packages. Uses sudo when not run as root; installs only what is missing, so it is safe
# to run twice.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libode-dev libyaml-cpp-dev libosmesa6-dev libpng-dev nlohmann-json3-dev libre2-dev
  liburdfdom-dev
  libgtest-dev libgmock-dev libbenchmark-dev clang-14 libclang-rt-14-dev clang-format-14
  python3 python3-numpy python3-yaml python3-matplotlib python3-cvxopt
  pybind11-dev python3-dev python3-distributed python3-pytest
  ffmpeg
  libmujoco-dev  # the physics peer benchmark only (tests/bench/physics_peer_bench.cpp)
)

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
  exit 0
fi
echo "setup: installing ${missing[*]}"
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
