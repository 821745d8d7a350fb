#!/usr/bin/env bash
# The calibration certificate of `hrcsim posterior --certify N --out DIR`: per unknown, the ECDF
# of the truths' ranks minus the uniform's (a calibrated posterior stays near 0) inside its
# simultaneous 95 % band (Saeilynoja, Buerkner & Vehtari 2022), as PNG and SVG.
# Usage: scripts/plot_certificate.sh DIR   (writes DIR/certificate_ecdf.{png,svg})
# Needs gnuplot (Debian: gnuplot-nox), asked before it is installed (scripts/require_gnuplot.sh).
set -euo pipefail
dir=${1:?usage: scripts/plot_certificate.sh DIR (from hrcsim posterior --certify N --out DIR)}
csv=$dir/ecdf.csv
[ -f "$csv" ] || { echo "plot_certificate: $csv not found (run hrcsim posterior --certify N --out $dir)" >&2; exit 2; }
"$(dirname "$0")/require_gnuplot.sh" plot_certificate || exit 2
# The unknowns, in the file's order.
mapfile -t paths < <(awk -F, 'NR > 1 && !seen[$1]++ { print $1 }' "$csv")
n=${#paths[@]}
[ "$n" -ge 1 ] || { echo "plot_certificate: $csv has no rows" >&2; exit 2; }
cols=$(( n < 4 ? n : 4 ))
rows=$(( (n + cols - 1) / cols ))
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for ((k = 0; k < n; k++)); do
  awk -F, -v p="${paths[$k]}" 'NR > 1 && $1 == p { print $2, $3, $4, $5 }' "$csv" > "$work/$k.dat"
done

draw() {
  local term=$1 opts=$2
  {
    echo "set terminal $term $opts"
    echo "set output '$dir/certificate_ecdf.$term'"
    echo "set termoption noenhanced"
    echo "unset key"
    echo "set xrange [0:1]"
    echo "set xlabel 'fractional rank'"
    echo "set multiplot layout $rows,$cols title 'Rank ECDF minus uniform, with the simultaneous 95% band (inside: calibrated)'"
    for ((k = 0; k < n; k++)); do
      echo "set title '${paths[$k]}'"
      echo "plot '$work/$k.dat' using 1:3:4 with filledcurves lc rgb '#c8d8e8', \
              '' using 1:2 with steps lw 2 lc rgb '#20406a', 0 with lines dt 2 lc rgb 'black'"
    done
    echo "unset multiplot"
  } | gnuplot
}

side=$(( 300 * cols )); height=$(( 240 * rows ))
draw png "size $side,$height font ',9'"
draw svg "size $side,$height"
echo "wrote $dir/certificate_ecdf.{png,svg}"
