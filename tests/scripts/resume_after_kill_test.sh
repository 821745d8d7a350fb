#!/usr/bin/env bash
# Every long job with a journal, killed with SIGKILL mid-run (no handler runs, the journal may end
# mid-line) and then resumed with --resume, writes exactly the bytes of an uninterrupted run and
# leaves no journal: sweep, plan, sensitivity, replicate --seeds and posterior.
set -euo pipefail
hrcsim=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# kill_and_resume LABEL FLAG INNER LINES COMMAND...: COMMAND with `FLAG PATH` runs whole, then is
# killed once its journal (PATH[/INNER].journal) has LINES lines, then resumed; PATH[/INNER], the
# file the job writes, must equal the whole run's. Each command takes about a second on one
# thread, so the kill lands mid-run even on a loaded machine.
kill_and_resume() {
  local label=$1 flag=$2 inner=$3 lines=$4
  shift 4
  local whole=$work/$label-whole cut=$work/$label-cut
  local whole_file=$whole${inner:+/$inner} cut_file=$cut${inner:+/$inner}
  local journal=$cut_file.journal
  "$hrcsim" "$@" "$flag" "$whole" > /dev/null
  "$hrcsim" "$@" "$flag" "$cut" > /dev/null 2>&1 &
  local pid=$!
  for _ in $(seq 1 1000); do
    [ -f "$journal" ] && [ "$(wc -l < "$journal")" -ge "$lines" ] && break
    sleep 0.01
  done
  kill -9 "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  # A folder output (posterior) is made at the start; it is done when it holds files.
  [ ! -f "$cut_file" ] && [ -z "$(ls -A "$cut_file" 2>/dev/null)" ] ||
    { echo "$label finished before it could be killed; give it more work"; exit 1; }
  local kept=$(($(wc -l < "$journal") - 1))
  "$hrcsim" "$@" "$flag" "$cut" --resume > /dev/null
  diff -r "$whole_file" "$cut_file"
  [ ! -e "$journal" ] || { echo "$label: journal left after a finished run"; exit 1; }
  echo "$label killed after $kept finished tasks; resumed output identical to the uninterrupted run"
}

kill_and_resume sweep --out "" 4 \
  sweep --vary timing.interval=40:120:5 --reps 40 --subjects 40 --threads 1 --quiet
kill_and_resume plan --out "" 4 \
  plan --subjects 6,12 --reps 60 --point --threads 1 --quiet
kill_and_resume sensitivity --out "" 6 \
  sensitivity --vary human.proximity_slowdown=0:1 --vary sensor.trigger_pick=8:16 --samples 64 \
  --set study.subjects=20 --bootstrap 20 --threads 1 --quiet
# The seed study's journal lives in --out-dir, beside the seeds.json it writes; the report
# carries the build's commit, the same for both runs.
kill_and_resume seeds --out-dir seeds.json 4 \
  replicate --seeds 80 --set study.subjects=40 --threads 1 --quiet --json
# The posterior's journal holds its finished generations (DIR.journal beside the folder); a
# resumed run replays them and simulates the rest.
kill_and_resume posterior --out "" 4 \
  posterior --particles 60 --max-simulations 4000 --set study.subjects=20 --threads 1 --quiet
