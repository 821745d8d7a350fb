#!/usr/bin/env bash
# Installs the Debian packages hrcsim needs (only those missing), then configures and builds.
# Usage: scripts/setup.sh [build-dir]   (default: build). Needs root for apt-get on a fresh machine.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$here/build}

"$here/scripts/install_packages.sh" g++ cmake make libboost-dev libboost-math-dev libeigen3-dev \
  libcli11-dev nlohmann-json3-dev libgtest-dev libnlopt-cxx-dev librandom123-dev libssl-dev gnuplot-nox python3-simpy \
  pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pandas python3-scipy python3-pytest \
  python3-matplotlib jupyter-nbconvert python3-ipykernel python3-venv python3-setuptools python3-wheel

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j2
