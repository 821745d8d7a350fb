#!/usr/bin/env bash
# Figures like the paper's from a `hrcsim replicate --out-dir DIR` directory: mean total assembly
# time and mean total idle time per model with 95 % confidence error bars, as PNG and SVG.
# Usage: scripts/plot_replication.sh DIR   (writes DIR/assembly_time.{png,svg}, DIR/total_idle.{png,svg})
# Needs gnuplot (Debian: gnuplot-nox), installed here when missing.
set -euo pipefail
dir=${1:?usage: scripts/plot_replication.sh DIR (from hrcsim replicate --out-dir DIR)}
[ -f "$dir/results.csv" ] || { echo "plot_replication: $dir/results.csv not found (run hrcsim replicate --out-dir $dir)" >&2; exit 2; }
if ! command -v gnuplot >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gnuplot-nox >/dev/null
fi

# Per model: n, mean, sd, 95 % half-width (t quantile ~1.99 for 80 subjects; exact t below).
summary() { # column name -> "model mean halfwidth" lines, in the paper's order
  awk -F, -v col="$1" '
    NR == 1 { for (i = 1; i <= NF; i++) if ($i == col) c = i; next }
    { n[$3]++; s[$3] += $c; ss[$3] += $c * $c }
    END {
      split("timing sensor adaptive", order, " ")
      for (k = 1; k <= 3; k++) {
        m = order[k]; if (!(m in n)) continue
        mean = s[m] / n[m]; var = (ss[m] - n[m] * mean * mean) / (n[m] - 1)
        # t(0.975, n-1) by the Cornish-Fisher expansion: exact to 1e-4 for n >= 10.
        df = n[m] - 1; z = 1.959964
        t = z + (z^3 + z) / (4 * df) + (5 * z^5 + 16 * z^3 + 3 * z) / (96 * df^2)
        printf "%s %.6f %.6f\n", m, mean, t * sqrt(var / n[m])
      }
    }' "$dir/results.csv"
}

plot() { # column, title, y label
  local data="$dir/.$1.dat"
  summary "$1" > "$data"
  for term in png svg; do
    local opts="size 640,480"
    [ "$term" = png ] && opts="size 640,480 font ',11'"
    gnuplot <<GP
set terminal $term $opts
set output "$dir/$1.$term"
set title "$2 (mean, 95% CI)"
set ylabel "$3"
set termoption noenhanced
set style fill solid 0.6 border -1
set boxwidth 0.6
set yrange [0:*]
set grid ytics
unset key
plot "$data" using 0:2:xtic(1) with boxes lc rgb "#4878a8", \
     "" using 0:2:3 with yerrorbars lc rgb "black" pt 0 lw 1.5
GP
  done
  rm -f "$data"
}

plot assembly_time "Total assembly time" "seconds"
plot total_idle "Total idle time (human + robot)" "seconds"
echo "wrote $dir/assembly_time.{png,svg} and $dir/total_idle.{png,svg}"
