#!/usr/bin/env bash
# analyze at scale: 10^6 rows (500 subjects x 3 x 4 within cells x 167 trials, 2 between
# groups), made deterministically with awk, analysed as declared (2 within, 1 between), as one
# within factor, and through Python; prints wall time and peak RSS of each (GNU time).
#   scripts/bench_analyze.sh [HRCSIM] [BUILD_DIR_FOR_PYTHON]
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
hrcsim=${1:-$here/build/app/hrcsim}
build=${2:-$here/build}
"$here/scripts/install_packages.sh" time gawk
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
awk 'BEGIN { srand(7); print "subject,group,a,b,trial,rt";
  for (s = 1; s <= 500; s++) { g = (s % 2) ? "novice" : "expert";
    for (a = 1; a <= 3; a++) for (b = 1; b <= 4; b++) for (t = 1; t <= 167; t++)
      printf "s%d,%s,a%d,b%d,%d,%.4f\n", s, g, a, b, t, 0.5 + 0.05 * a + 0.02 * b + (g == "novice") * 0.1 + rand() * 0.3 } }' \
  > "$work/big.csv"
cut -d, -f1,3,5,6 "$work/big.csv" > "$work/one.csv"
echo "rows: $(($(wc -l < "$work/big.csv") - 1))"
measure() {
  local label=$1; shift
  /usr/bin/time -f "%e %M" -o "$work/t" "$@" > /dev/null
  read -r seconds kb < "$work/t"
  printf '%-44s %7.2f s %8.1f MB peak RSS\n' "$label" "$seconds" "$(echo "$kb / 1024" | bc -l)"
}
measure "CLI: --within a,b --between group" "$hrcsim" analyze "$work/big.csv" --within a,b --between group --measure rt --aggregate mean
measure "CLI: --within a (one factor, 4 columns)" "$hrcsim" analyze "$work/one.csv" --within a --measure rt --aggregate mean
measure "CLI: --treatment a (one factor, 4 columns)" "$hrcsim" analyze "$work/one.csv" --treatment a --measure rt --aggregate mean
if [ -d "$build/python/hrcsim" ]; then
  measure "Python: analyze(within=[a,b], between=group)" env PYTHONPATH="$build/python" /usr/bin/python3 -c "
import pandas as pd, hrcsim
df = pd.read_csv('$work/big.csv')
hrcsim.analyze(df, within=['a', 'b'], between=['group'], measures=['rt'], aggregate='mean')"
fi
