#!/usr/bin/env bash
# `cmake --install` gives an hrcsim that runs from any folder on the files it installed, and keeps
# running when the whole prefix is moved (nothing points back into the source tree or the prefix).
#   tests/scripts/install_test.sh BUILD_DIR
set -euo pipefail
build=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/first" >/dev/null
mv "$work/first" "$work/moved"
cd /
hrcsim=$work/moved/bin/hrcsim
shipped=$work/moved/share/hrcsim
"$hrcsim" scenario >"$work/scenario.out"
grep -q "^scenario $shipped/scenarios/paper.json$" "$work/scenario.out" ||
  { echo "install_test: the default scenario is not the installed one:"; head -2 "$work/scenario.out"; exit 1; }
grep -q "$shipped/data/calibrated.json" "$work/scenario.out" ||
  { echo "install_test: the calibration is not read from the installed data"; exit 1; }
"$hrcsim" replicate --subjects 6 >"$work/replicate.out" ||
  { echo "install_test: replicate failed from /"; exit 1; }
grep -q "Paper vs simulation" "$work/replicate.out" || { echo "install_test: no claim table"; exit 1; }
for script in plot_replication.sh plot_sweep.sh plot_gantt.sh; do
  [ -x "$shipped/scripts/$script" ] || { echo "install_test: $script not installed"; exit 1; }
done
echo "install_test: installed, moved and run from /: ok"
