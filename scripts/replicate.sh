#!/usr/bin/env bash
# Sets everything up (scripts/setup.sh) and replicates the study: `hrcsim replicate` on
# scenarios/paper.json. Extra arguments go to hrcsim replicate (e.g. --seeds 200, --out-dir out).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$here/build}
"$here/scripts/setup.sh" "$build" >/dev/null
cd "$here"
exec "$build/app/hrcsim" replicate "$@"
