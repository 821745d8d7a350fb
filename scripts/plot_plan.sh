#!/usr/bin/env bash
# Draws a `hrcsim plan --out FILE.csv` table with gnuplot (Debian: gnuplot-nox, asked before
# it is installed: scripts/require_gnuplot.sh): one panel per claim, the probability that a study of that many
# subjects reproduces it against the number of subjects, with its Wilson 95 % band and the 0.8
# and 0.9 lines. Writes PREFIX_plan.{png,svg}.
# Usage: scripts/plot_plan.sh FILE.csv [PREFIX]   (PREFIX defaults to the CSV's name)
set -euo pipefail
csv=${1:?usage: scripts/plot_plan.sh FILE.csv [PREFIX]}
prefix=${2:-${csv%.csv}}
[ -f "$csv" ] || { echo "plot_plan: $csv not found" >&2; exit 2; }
[ "$(head -1 "$csv")" = "subjects,claim,probability,low,high,reps,mode,ci_half_width_pp" ] ||
  { echo "plot_plan: $csv is not a hrcsim plan table (first line: subjects,claim,probability,low,high,reps,mode,ci_half_width_pp)" >&2; exit 2; }
"$(dirname "$0")/require_gnuplot.sh" plot_plan || exit 2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# One data file per claim, in the table's order; a claim quoted for its comma keeps its text.
/usr/bin/python3 - "$csv" "$tmp" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
order, mode = [], rows[0]["mode"] if rows else ""
for r in rows:
    if r["claim"] not in order:
        order.append(r["claim"])
with open(sys.argv[2] + "/titles", "w") as titles:
    for i, claim in enumerate(order, 1):
        titles.write(claim.replace("'", "") + "\n")
        with open(f"{sys.argv[2]}/{i:02d}.dat", "w") as f:
            for r in rows:
                if r["claim"] == claim:
                    f.write(f'{r["subjects"]} {r["probability"]} {r["low"]} {r["high"]}\n')
open(sys.argv[2] + "/mode", "w").write(mode)
PY
count=$(wc -l < "$tmp/titles")
mode=$(cat "$tmp/mode")
cols=$(( count < 4 ? count : 4 )); rows=$(( (count + cols - 1) / cols ))
for term in png svg; do
  {
    echo "set terminal $term size $(( 360 * cols )),$(( 300 * rows ))"
    echo "set output '${prefix}_plan.$term'"
    echo "set termoption noenhanced"
    echo "set multiplot layout $rows,$cols title 'P(the claim reproduces) against subjects ($mode; band: Wilson 95 %)'"
    echo "set yrange [0:1]; set grid; unset key; set xlabel 'subjects'"
    k=0
    while IFS= read -r claim; do
      k=$((k + 1))
      file=$(printf '%s/%02d.dat' "$tmp" "$k")
      echo "set title '$claim' font ',8'"
      echo "plot '$file' using 1:3:4 with filledcurves lc rgb '#c6dbef', '' using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#08519c', 0.8 dt 2 lc rgb '#969696', 0.9 dt 3 lc rgb '#969696'"
    done < "$tmp/titles"
    echo "unset multiplot"
  } | gnuplot
done
echo "wrote ${prefix}_plan.png and ${prefix}_plan.svg"
