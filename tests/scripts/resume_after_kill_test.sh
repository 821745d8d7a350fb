#!/usr/bin/env bash
# A sweep killed with SIGKILL mid-run (no handler runs, the journal may end mid-line) and then
# resumed with --resume writes exactly the bytes of an uninterrupted run.
set -euo pipefail
hrcsim=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# About 1 s on one thread, so the kill lands mid-run even on a loaded machine.
args=(sweep --vary timing.interval=40:120:5 --reps 40 --subjects 40 --threads 1 --quiet)
"$hrcsim" "${args[@]}" --out "$work/full.csv"
"$hrcsim" "${args[@]}" --out "$work/r.csv" &
pid=$!
# Kill once a few points are in the journal (each point takes a few milliseconds).
for _ in $(seq 1 500); do
  [ -f "$work/r.csv.journal" ] && [ "$(wc -l < "$work/r.csv.journal")" -ge 4 ] && break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -f "$work/r.csv" ]; then
  echo "the sweep finished before it could be killed; make the grid larger"; exit 1
fi
kept=$(($(wc -l < "$work/r.csv.journal") - 1))
"$hrcsim" "${args[@]}" --out "$work/r.csv" --resume
cmp "$work/full.csv" "$work/r.csv"
[ ! -e "$work/r.csv.journal" ] || { echo "journal left after a finished sweep"; exit 1; }
echo "killed after $kept of 17 points; resumed output identical to the uninterrupted run"

# The same for plan, whose studies run on lab::run_farm (the farm every long job is moving to).
plan=(plan --subjects 6,12 --reps 60 --point --threads 1 --quiet)
"$hrcsim" "${plan[@]}" --out "$work/plan_full.csv" > /dev/null
"$hrcsim" "${plan[@]}" --out "$work/plan.csv" > /dev/null &
pid=$!
for _ in $(seq 1 1000); do
  [ -f "$work/plan.csv.journal" ] && [ "$(wc -l < "$work/plan.csv.journal")" -ge 4 ] && break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -f "$work/plan.csv" ]; then
  echo "the plan finished before it could be killed; give it more studies"; exit 1
fi
kept=$(($(wc -l < "$work/plan.csv.journal") - 1))
"$hrcsim" "${plan[@]}" --out "$work/plan.csv" --resume > /dev/null
cmp "$work/plan_full.csv" "$work/plan.csv"
[ ! -e "$work/plan.csv.journal" ] || { echo "journal left after a finished plan"; exit 1; }
echo "plan killed after $kept of 60 studies; resumed output identical to the uninterrupted run"

# And for sensitivity, whose sample points run on the same farm.
sens=(sensitivity --vary human.proximity_slowdown=0:1 --vary sensor.trigger_pick=8:16 --samples 64
      --set study.subjects=20 --bootstrap 20 --threads 1 --quiet)
"$hrcsim" "${sens[@]}" --out "$work/sens_full.csv" 2> /dev/null
"$hrcsim" "${sens[@]}" --out "$work/sens.csv" 2> /dev/null &
pid=$!
for _ in $(seq 1 1000); do
  [ -f "$work/sens.csv.journal" ] && [ "$(wc -l < "$work/sens.csv.journal")" -ge 6 ] && break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -f "$work/sens.csv" ]; then
  echo "the sensitivity run finished before it could be killed; give it more samples"; exit 1
fi
kept=$(($(wc -l < "$work/sens.csv.journal") - 1))
"$hrcsim" "${sens[@]}" --out "$work/sens.csv" --resume 2> /dev/null
cmp "$work/sens_full.csv" "$work/sens.csv"
[ ! -e "$work/sens.csv.journal" ] || { echo "journal left after a finished sensitivity run"; exit 1; }
echo "sensitivity killed after $kept of its points; resumed output identical to the uninterrupted run"

# And for replicate --seeds, whose replications run on the same farm (journal in --out-dir).
seeds=(replicate --seeds 80 --set study.subjects=40 --threads 1 --quiet --json)
"$hrcsim" "${seeds[@]}" --out-dir "$work/seeds_full" > /dev/null
"$hrcsim" "${seeds[@]}" --out-dir "$work/seeds" > /dev/null &
pid=$!
for _ in $(seq 1 1000); do
  [ -f "$work/seeds/seeds.json.journal" ] && [ "$(wc -l < "$work/seeds/seeds.json.journal")" -ge 4 ] && break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -f "$work/seeds/seeds.json" ]; then
  echo "the seed study finished before it could be killed; give it more replications"; exit 1
fi
kept=$(($(wc -l < "$work/seeds/seeds.json.journal") - 1))
"$hrcsim" "${seeds[@]}" --out-dir "$work/seeds" --resume > /dev/null
# Same bytes: the same build wrote both (its commit is in the report).
cmp "$work/seeds_full/seeds.json" "$work/seeds/seeds.json"
[ ! -e "$work/seeds/seeds.json.journal" ] || { echo "journal left after a finished seed study"; exit 1; }
echo "replicate --seeds killed after $kept of 80 replications; resumed report identical to the uninterrupted run"
