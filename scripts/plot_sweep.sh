#!/usr/bin/env bash
# Draws a `hrcsim sweep --out sweep.csv` file with gnuplot (Debian: gnuplot-nox, installed here
# when missing).
#   One swept parameter:  PREFIX_<measure>.{png,svg}: the measure against the parameter, one line
#                         per model with its 95 % CI band.
#   Two swept parameters: PREFIX_winner_<measure>.{png,svg}: a heat map of which model has the
#                         lowest mean at each grid point.
# Usage: scripts/plot_sweep.sh sweep.csv [PREFIX]   (PREFIX defaults to the CSV's name without .csv)
set -euo pipefail
csv=${1:?usage: scripts/plot_sweep.sh sweep.csv [PREFIX]}
prefix=${2:-${csv%.csv}}
[ -f "$csv" ] || { echo "plot_sweep: $csv not found" >&2; exit 2; }
command -v gnuplot >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gnuplot-nox >/dev/null

# The swept parameters are the columns before "kind".
axes=$(head -1 "$csv" | awk -F, '{ for (i = 1; i <= NF; i++) if ($i == "kind") { print i - 1; exit } }')
[ -n "$axes" ] && [ "$axes" -ge 1 ] || { echo "plot_sweep: $csv has no 'kind' column: not a sweep file" >&2; exit 2; }
names=$(head -1 "$csv" | cut -d, -f1-"$axes")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

for measure in assembly_time total_idle; do
  if [ "$axes" -eq 1 ]; then
    for model in timing sensor adaptive; do
      awk -F, -v m="$model" -v me="$measure" '$2 == "model" && $3 == m && $4 == me { print $1, $6, $8, $9 }' "$csv" > "$tmp/$model.dat"
    done
    for term in png svg; do
      gnuplot <<GP
set terminal $term size 720,480
set output "${prefix}_${measure}.$term"
set datafile missing "NA"
set termoption noenhanced
set title "$measure vs $names (mean over replications, 95% CI)"
set xlabel "$names"
set ylabel "$measure (s)"
set key top left
set grid
set style fill transparent solid 0.25 noborder
plot "$tmp/timing.dat" using 1:3:4 with filledcurves lc rgb "#d95f02" notitle, \
     "" using 1:2 with lines lw 2 lc rgb "#d95f02" title "timing", \
     "$tmp/sensor.dat" using 1:3:4 with filledcurves lc rgb "#7570b3" notitle, \
     "" using 1:2 with lines lw 2 lc rgb "#7570b3" title "sensor", \
     "$tmp/adaptive.dat" using 1:3:4 with filledcurves lc rgb "#1b9e77" notitle, \
     "" using 1:2 with lines lw 2 lc rgb "#1b9e77" title "adaptive"
GP
    done
    echo "wrote ${prefix}_${measure}.{png,svg}"
  elif [ "$axes" -eq 2 ]; then
    # Winner per point: 0 timing, 1 sensor, 2 adaptive (lowest mean).
    awk -F, -v me="$measure" '
      $3 == "model" && $5 == me {
        key = $1 SUBSEP $2
        code = ($4 == "timing") ? 0 : ($4 == "sensor") ? 1 : 2
        if (!(key in best) || $7 < best[key]) { best[key] = $7; win[key] = code }
        if (!(key in seen)) { seen[key] = 1; order[++n] = key }
      }
      END { for (i = 1; i <= n; i++) { split(order[i], k, SUBSEP); print k[1], k[2], win[order[i]] } }' "$csv" > "$tmp/win.dat"
    x=$(echo "$names" | cut -d, -f1); y=$(echo "$names" | cut -d, -f2)
    for term in png svg; do
      gnuplot <<GP
set terminal $term size 720,540
set output "${prefix}_winner_${measure}.$term"
set title "lowest mean $measure: which model wins"
set xlabel "$x"
set ylabel "$y"
set termoption noenhanced
set cbrange [-0.5:2.5]
set palette maxcolors 3
set palette defined (0 "#d95f02", 1 "#7570b3", 2 "#1b9e77")
set cbtics ("timing" 0, "sensor" 1, "adaptive" 2)
plot "$tmp/win.dat" using 1:2:3 with points pt 5 ps 2.5 palette notitle
GP
    done
    echo "wrote ${prefix}_winner_${measure}.{png,svg}"
  else
    echo "plot_sweep: $axes swept parameters; plots take one or two" >&2
    exit 2
  fi
done
