#!/usr/bin/env bash
# The plot scripts on real output: replicate --out-dir, two sweeps (one and two parameters), and
# a run's timeline (Gantt) and cycles (prediction error, weights), and a small posterior;
# every figure must exist and be a non-trivial PNG.
set -euo pipefail
hrcsim=$1
root=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$root"
"$hrcsim" replicate --subjects 20 --out-dir "$work/rep" >/dev/null
scripts/plot_replication.sh "$work/rep" >/dev/null
"$hrcsim" sweep --vary timing.interval=50:90:10 --reps 2 --subjects 10 --quiet --out "$work/one.csv"
scripts/plot_sweep.sh "$work/one.csv" >/dev/null
"$hrcsim" sweep --vary timing.interval=50,70 --vary sensor.trigger_pick=10,13 --reps 2 --subjects 10 \
  --quiet --out "$work/two.csv"
scripts/plot_sweep.sh "$work/two.csv" >/dev/null
scripts/plot_sweep.sh "$work/two.csv" "$work/pair" --pair sensor,timing >/dev/null
# Over a posterior: the CSV starts with its provenance line, which the plot reads into its title.
printf 'human.proximity_slowdown,robot.deliver_s,weight,distance\n0.2,3,0.25,1\n0.6,8,0.75,2\n' > "$work/particles.csv"
"$hrcsim" sweep --vary timing.interval=50:90:20 --reps 3 --subjects 10 --quiet --out "$work/post_sweep.csv" \
  --posterior "$work/particles.csv" --allow-unconverged 2>/dev/null
scripts/plot_sweep.sh "$work/post_sweep.csv" >/dev/null
grep -q "NOT converged; 3 draws/point" "$work/post_sweep_assembly_time.svg" ||
  { echo "the posterior sweep's plot does not say what it was drawn from"; exit 1; }
# A text-valued parameter, and a subset of the models: drawn, and without a word on stderr.
"$hrcsim" sweep --vary timing.anchor=task_start,handover --models timing,adaptive --reps 2 \
  --subjects 6 --quiet --out "$work/anchor.csv"
scripts/plot_sweep.sh "$work/anchor.csv" >/dev/null 2>"$work/anchor.err"
[ ! -s "$work/anchor.err" ] || { echo "plot_sweep warned:"; cat "$work/anchor.err"; exit 1; }
"$hrcsim" sweep --vary timing.anchor=task_start,handover --vary sensor.trigger_pick=10,13 \
  --models sensor,adaptive --reps 2 --subjects 6 --quiet --out "$work/anchor2.csv"
scripts/plot_sweep.sh "$work/anchor2.csv" >/dev/null 2>"$work/anchor2.err"
[ ! -s "$work/anchor2.err" ] || { echo "plot_sweep warned:"; cat "$work/anchor2.err"; exit 1; }
mkdir -p "$work/run"
"$hrcsim" run --subjects 3 --out "$work/run/results.csv" --timeline-out "$work/run/timeline.csv" \
  --cycles-out "$work/run/cycles.csv" >/dev/null
scripts/plot_gantt.sh "$work/run" 2 >/dev/null
scripts/plot_prediction.sh "$work/run/cycles.csv" >/dev/null
"$hrcsim" posterior --subjects 12 --particles 20 --max-simulations 200 --threads 2 --quiet \
  --free human.proximity_slowdown=0:1 --free population.cube_median_s=1.5:4 --free adaptive.lead_s=0:10 \
  --out "$work/post" >/dev/null
scripts/plot_posterior.sh "$work/post" >/dev/null
# Model choice adds a model column before weight: the plots read past it.
"$hrcsim" posterior --subjects 12 --particles 20 --max-simulations 200 --threads 2 --quiet --compare-models \
  --free human.proximity_slowdown=0:1 --free population.cube_median_s=1.5:4 --out "$work/models" >/dev/null
scripts/plot_posterior.sh "$work/models" >/dev/null
"$hrcsim" posterior --certify 20 --table 400 --accept 10 --subjects 12 --threads 2 --quiet \
  --free human.proximity_slowdown=0:1 --free population.cube_median_s=1.5:4 --out "$work/cert" >/dev/null
scripts/plot_certificate.sh "$work/cert" >/dev/null
"$hrcsim" sensitivity --vary human.proximity_slowdown=0:1 --vary sensor.trigger_pick=8:16 --samples 8 \
  --subjects 6 --bootstrap 20 --quiet --out "$work/sens.csv"
scripts/plot_sensitivity.sh "$work/sens.csv" >/dev/null
"$hrcsim" sensitivity --function ishigami --method morris --trajectories 20 --quiet --out "$work/ish.csv"
scripts/plot_sensitivity.sh "$work/ish.csv" >/dev/null
"$hrcsim" plan --subjects 6,12 --reps 4 --point --out "$work/plan.csv" >/dev/null
scripts/plot_plan.sh "$work/plan.csv" >/dev/null
for png in rep/assembly_time.png rep/total_idle.png one_assembly_time.png one_total_idle.png \
           two_diff_assembly_time.png two_diff_total_idle.png pair_diff_total_idle.png \
           anchor_assembly_time.png anchor_total_idle.png anchor2_diff_assembly_time.png run/gantt_s2.png \
           run/cycles_error.png run/cycles_weights.png post/posterior_marginals.png \
           post/posterior_pairs.png models/posterior_marginals.png models/posterior_pairs.png cert/certificate_ecdf.png \
           sens_sobol.png ish_morris.png post_sweep_assembly_time.png post_sweep_total_idle.png plan_plan.png; do
  file="$work/$png"
  [ -s "$file" ] || { echo "missing $png"; exit 1; }
  head -c 8 "$file" | od -An -tx1 | grep -q "89 50 4e 47" || { echo "$png is not a PNG"; exit 1; }
  [ "$(stat -c %s "$file")" -gt 2000 ] || { echo "$png is suspiciously small"; exit 1; }
done
# Figures for a paper: the replication PNGs are at least 1600 px wide, with an SVG beside them.
width=$(/usr/bin/python3 -c "import struct,sys; d=open(sys.argv[1],'rb').read(24); print(struct.unpack('>I', d[16:20])[0])" "$work/rep/assembly_time.png")
[ "$width" -ge 1600 ] || { echo "rep/assembly_time.png is $width px wide"; exit 1; }
[ -s "$work/rep/assembly_time.svg" ] || { echo "rep/assembly_time.svg missing"; exit 1; }
grep -q "within-subject CI (Cousineau-Morey)" "$work/rep/assembly_time.svg" || { echo "caption missing"; exit 1; }
# Without gnuplot a plot script asks (on a terminal) or says what to install, and fails: never
# an unasked apt-get.
bin="$work/nognuplot"
mkdir -p "$bin"
for tool in bash head dirname id; do ln -s "$(command -v "$tool")" "$bin/$tool"; done
set +e
PATH=$bin "$bin/bash" scripts/plot_plan.sh "$work/plan.csv" "$work/none" </dev/null 2>"$work/nognuplot.err"
status=$?
set -e
[ "$status" = 2 ] || { echo "plot_plan without gnuplot exited $status, expected 2"; exit 1; }
grep -q "needs gnuplot: apt-get install gnuplot-nox" "$work/nognuplot.err" ||
  { echo "plot_plan without gnuplot did not say what to install:"; cat "$work/nognuplot.err"; exit 1; }
echo "21 figures drawn"
