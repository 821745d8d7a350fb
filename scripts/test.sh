#!/usr/bin/env bash
# Installs what the build needs, builds (scripts/setup.sh) while the rest of the packages install
# beside it, and runs the whole test suite with CTest; then
# builds again with clang, AddressSanitizer + UndefinedBehaviorSanitizer (any report fails the
# run), runs the suite once more there, and runs each libFuzzer target of that same build for
# HRCSIM_FUZZ_SECONDS (default 60).
# In between, scripts/test_python.sh runs the Python module's pytest suite, executes the notebook
# and installs the package into a virtual environment; scripts/test_mpi.sh adds hrcsim-mpi to the
# same build (two files compile) and checks it against hrcsim.
# HRCSIM_SKIP_SANITIZE=1 skips the sanitizer and fuzzing passes (a quick local check).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$here/build}
# Each stage's wall time, so a slow CI run says where its minutes went.
started=$SECONDS
stage() { echo "test.sh: $1 took $((SECONDS - started)) s"; started=$SECONDS; }
# This machine's speed moves by up to 1.7x within an hour, so two runs' stage times say little
# side by side. A fixed workload that uses nothing of the repository (two 500 000-step bash loops
# at once, one per core), timed before the first stage and after the last, says how fast the
# machine was during the run.
reference() {
  local t0 pids=()
  t0=$(date +%s.%N)
  for _ in 1 2; do
    bash -c 'for ((i = 0; i < 500000; i++)); do :; done' &
    pids+=($!)
  done
  wait "${pids[@]}"
  echo "test.sh: reference workload ($1; two 500 000-step bash loops, one per core) took" \
       "$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.2f", b - a }') s"
  started=$SECONDS
}
reference "before the first stage"
source "$here/scripts/packages.sh"
# What the build needs first; everything else the stages need (the suite's Python, gnuplot and
# SimPy, the browser, MPI, clang) in one apt-get run in the background while the plain build
# compiles: apt and dpkg wait mostly on the network and the disk, the build on the cores.
"$here/scripts/install_packages.sh" "${hrcsim_core_packages[@]}" "${hrcsim_module_packages[@]}"
stage "build packages"
later=("${hrcsim_test_packages[@]}" "${hrcsim_browser_packages[@]}" "${hrcsim_mpi_packages[@]}")
[ "${HRCSIM_SKIP_SANITIZE:-0}" = 1 ] || later+=("${hrcsim_clang_packages[@]}")
mkdir -p "$build"
"$here/scripts/install_packages.sh" "${later[@]}" >"$build/later_packages.log" 2>&1 &
later_pid=$!
"$here/scripts/setup.sh" --no-install "$build"
stage "setup and build"
if ! wait "$later_pid"; then
  echo "test.sh: installing ${later[*]} failed:" >&2
  cat "$build/later_packages.log" >&2
  exit 1
fi
cat "$build/later_packages.log" >&2
stage "waiting for the later packages"
ctest --test-dir "$build" --output-on-failure -j2
stage "ctest"
"$here/scripts/test_python.sh" "$build"
stage "python"
"$here/scripts/test_browser.sh" "$build"
stage "browser"
"$here/scripts/test_mpi.sh" "$build"
stage "mpi"
if [ "${HRCSIM_SKIP_SANITIZE:-0}" != 1 ]; then
  # One clang build with ASan + UBSan (and the fuzzers' coverage hooks, which cost the tests
  # nothing) serves the sanitizer pass and the fuzzing: a separate gcc sanitizer build took
  # about 4 more minutes of CI for the same checks.
  export FUZZ_BUILD_DIR=${FUZZ_BUILD_DIR:-$here/build-fuzz}
  "$here/scripts/fuzz.sh" --build-only
  stage "sanitizer build"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir "$FUZZ_BUILD_DIR" --output-on-failure -j2
  stage "sanitizer ctest"
  "$here/scripts/fuzz.sh" "${HRCSIM_FUZZ_SECONDS:-60}"
  stage "fuzzing"
fi
reference "after the last stage"
