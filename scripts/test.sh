#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh), builds, and runs the whole test suite with CTest.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$here/build}
"$here/scripts/setup.sh" "$build"
ctest --test-dir "$build" --output-on-failure -j2
