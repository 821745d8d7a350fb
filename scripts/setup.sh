#!/usr/bin/env bash
# Installs the Debian packages hrcsim needs (only those missing), then configures and builds.
# Usage: scripts/setup.sh [--main | --no-install] [build-dir]   (default: build). Needs root for
# apt-get on a fresh machine.
#   --main        only what `hrcsim replicate` needs: the compiler and the libraries the program
#                 links, and only the hrcsim executable (the test command installs and builds the rest)
#   --no-install  build everything and install nothing: the caller has installed what the build
#                 needs (scripts/test.sh installs the suite's packages beside the build)
# Prints one line per stage with its elapsed time, and the build's progress in steps of 10 %;
# the build's full output goes to BUILD/setup.log.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
main=0 install=1
if [ "${1:-}" = --main ]; then main=1; shift; elif [ "${1:-}" = --no-install ]; then install=0; shift; fi
case "${1:-}" in
  -*) echo "setup: unknown option '$1' (expected --main, --no-install or a build folder)" >&2; exit 2 ;;
esac
build=${1:-$here/build}
start=$SECONDS
stage() { echo "setup: $1 ($((SECONDS - start)) s)" >&2; }

source "$here/scripts/packages.sh"
if ((main)); then
  "$here/scripts/install_packages.sh" "${hrcsim_core_packages[@]}"
elif ((install)); then
  "$here/scripts/install_packages.sh" "${hrcsim_core_packages[@]}" "${hrcsim_test_packages[@]}"
fi
stage "packages present"

mkdir -p "$build"
log=$build/setup.log
# Ninja for a new build directory: unlike make it compiles a library's files while the libraries
# it depends on are still building, so both cores stay busy (the hrcsim target: 173 s against
# 238 s with make). A directory configured before keeps its generator (CMake refuses a change).
generator=()
[ -f "$build/CMakeCache.txt" ] || generator=(-G Ninja)
cmake -S "$here" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release >"$log" 2>&1 || { cat "$log" >&2; exit 1; }
stage "configured"

target=()
((main)) && target=(--target hrcsim)
echo "setup: building ${target[1]:-everything} with -j2 (full output: $log)" >&2
# make prints "[ 42%]" per step, Ninja "[17/40]": say each tenth once, so a long build is never
# silent. Read by bash line by line: mawk buffers a pipe's input, which held the tenths back
# until the build was nearly done.
say_tenths() {
  local last=0 line p
  while IFS= read -r line; do
    if [[ $line =~ ^\[\ *([0-9]+)%\] ]]; then
      p=${BASH_REMATCH[1]}
    elif [[ $line =~ ^\[([0-9]+)/([0-9]+)\] ]] && ((BASH_REMATCH[2] > 0)); then
      p=$((100 * BASH_REMATCH[1] / BASH_REMATCH[2]))
    else
      continue
    fi
    p=$((p / 10 * 10))
    if ((p > last)); then
      last=$p
      echo "setup: build $p % ($((SECONDS - start)) s)" >&2
    fi
  done
}
set +e
cmake --build "$build" -j2 "${target[@]}" 2>&1 | tee -a "$log" | say_tenths
status=${PIPESTATUS[0]}
set -e
if ((status != 0)); then
  echo "setup: the build failed; the last lines of $log:" >&2
  tail -n 30 "$log" >&2
  exit "$status"
fi
stage "built"
