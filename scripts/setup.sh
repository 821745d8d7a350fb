#!/usr/bin/env bash
# Installs the Debian packages hrcsim needs (only those missing), then configures and builds.
# Usage: scripts/setup.sh [build-dir]   (default: build). Needs root for apt-get on a fresh machine.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}

packages=(g++ cmake make libboost-dev libboost-math-dev libeigen3-dev libcli11-dev
          nlohmann-json3-dev libgtest-dev libnlopt-cxx-dev gnuplot-nox python3-simpy)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2
