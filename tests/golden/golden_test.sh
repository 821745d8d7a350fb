#!/usr/bin/env bash
# The CLI's bytes for every README command on the default seed equal the committed ones
# (tests/golden/expected/, made by make_golden.sh before the orchestration moved into lab/).
#   tests/golden/golden_test.sh HRCSIM
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
got=$(mktemp -d)
trap 'rm -rf "$got"' EXIT
bash "$here/make_golden.sh" "$1" "$got"
if ! diff -r "$here/expected" "$got" >"$got.diff"; then
  head -c 4000 "$got.diff"
  echo "golden_cli: outputs differ from tests/golden/expected (diff above; regenerate with make_golden.sh only for an intended change)"
  rm -f "$got.diff"
  exit 1
fi
rm -f "$got.diff"
echo "golden_cli: $(ls "$here/expected" | wc -l) outputs byte-identical"
