#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan, build-fuzz/) and runs each for SECONDS
# (default 60), both at once on separate cores. Fails on a crash, a hang (a single input over
# 10 s), a sanitizer report, an undocumented exception or a broken invariant; the input that did
# it is left in build-fuzz/artifacts/ -- copy it to tests/fuzz/regressions/<target>/ so CTest
# replays it from then on (on failure the input is also printed as base64, for CI logs). New
# interesting inputs go to build-fuzz/corpus/, never into the repo.
#   scripts/fuzz.sh [SECONDS]
#   scripts/fuzz.sh --build-only   configure and build everything there, tests too, and run nothing
#                                  (scripts/test.sh runs the test suite in this build: one clang
#                                  ASan + UBSan build serves both the sanitizer pass and fuzzing)
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_only=0
if [ "${1:-}" = --build-only ]; then build_only=1; shift; fi
seconds=${1:-60}
build=${FUZZ_BUILD_DIR:-$here/build-fuzz}
# clang and its runtime (libFuzzer, the sanitizers); the rest comes with scripts/setup.sh.
source "$here/scripts/packages.sh"
"$here/scripts/install_packages.sh" "${hrcsim_clang_packages[@]}"
generator=()
[ -f "$build/CMakeCache.txt" ] || ! command -v ninja >/dev/null || generator=(-G Ninja)
# The libraries that compute (common, sim, stats, lab) at -O1; the tests (HRCSIM_TEST_FLAGS'
# default) and the layers that translate and orchestrate (jobs, app: HRCSIM_GLUE_FLAGS) at -O0.
# The programs link the computing libraries' objects first, so their -O1 copies of shared
# templates are the ones kept.
cmake -S "$here" -B "$build" "${generator[@]}" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DHRCSIM_FUZZ=ON \
      "-DHRCSIM_GLUE_FLAGS=${HRCSIM_GLUE_FLAGS--O0}" -DHRCSIM_PYTHON=OFF >/dev/null
if [ $build_only = 1 ]; then
  cmake --build "$build" -j2
  exit 0
fi
cmake --build "$build" -j2 --target fuzz_scenario fuzz_csv
mkdir -p "$build/artifacts"
pids=()
for target in scenario csv; do
  mkdir -p "$build/corpus/$target"
  # The run directory holds nothing, so fuzzed "include" paths find no files.
  mkdir -p "$build/run-$target"
  (cd "$build/run-$target" &&
   ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
   "$build/tests/fuzz/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
     -max_len=4096 -print_final_stats=1 -artifact_prefix="$build/artifacts/$target-" \
     "$build/corpus/$target" "$here/tests/fuzz/corpus/$target" \
     >"$build/fuzz-$target.log" 2>&1) &
  pids+=($!)
done
status=0
for i in 0 1; do
  target=$([ $i = 0 ] && echo scenario || echo csv)
  if wait "${pids[$i]}"; then
    echo "fuzz $target: $(grep -E '^stat::number_of_executed_units' "$build/fuzz-$target.log" | awk '{print $2}') inputs in ${seconds} s, no failure"
  else
    status=1
    input=$(ls -t "$build/artifacts" | grep "^$target-" | head -1 || true)
    echo "fuzz $target: FAILED; log: $build/fuzz-$target.log; input: ${input:-none saved}"
    tail -40 "$build/fuzz-$target.log"
    # A CI machine is gone once the job ends: print the input so the log alone can restore it as
    # a regression (base64 -d > tests/fuzz/regressions/$target/NAME).
    if [ -n "$input" ]; then
      echo "input as base64 (base64 -d > tests/fuzz/regressions/$target/NAME):"
      base64 -w 0 "$build/artifacts/$input"; echo
    fi
  fi
done
exit $status
