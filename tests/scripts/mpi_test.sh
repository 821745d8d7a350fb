#!/usr/bin/env bash
# hrcsim built with HRCSIM_MPI, under mpirun: the output is the single-process output byte for
# byte, at 2 and 3 ranks; a failing point fails the whole job with its message and writes no
# file; shards and resume still work under MPI.
#   tests/scripts/mpi_test.sh MPI_HRCSIM PLAIN_HRCSIM
set -euo pipefail
mpi_hrcsim=$1
plain_hrcsim=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpirun=(mpirun --oversubscribe --allow-run-as-root)
grid=(sweep --vary timing.interval=50:90:10 --vary sensor.trigger_pick=10,13 --reps 3 --subjects 10 --quiet)
"$plain_hrcsim" "${grid[@]}" --out "$work/single.csv"
for np in 2 3; do
  "${mpirun[@]}" -np "$np" "$mpi_hrcsim" "${grid[@]}" --out "$work/np$np.csv"
  cmp "$work/single.csv" "$work/np$np.csv"
  echo "mpirun -np $np: identical to the single-process output"
done
# Without --out, rank 0 prints the same bytes.
"${mpirun[@]}" -np 2 "$mpi_hrcsim" "${grid[@]}" > "$work/stdout.csv"
cmp "$work/single.csv" "$work/stdout.csv"
# One shard under MPI, merged with shards run on one process.
"${mpirun[@]}" -np 2 "$mpi_hrcsim" "${grid[@]}" --shard 1/2 --out "$work/p1.jsonl"
"$plain_hrcsim" "${grid[@]}" --shard 2/2 --out "$work/p2.jsonl"
"$plain_hrcsim" merge "$work/p1.jsonl" "$work/p2.jsonl" --out "$work/merged.csv"
cmp "$work/single.csv" "$work/merged.csv"
echo "shard 1/2 under mpirun + shard 2/2 on one process: merged output identical"
# replicate --seeds under MPI: the same report as one process.
"$plain_hrcsim" replicate --seeds 6 --subjects 12 --json > "$work/seeds_single.json"
"${mpirun[@]}" -np 3 "$mpi_hrcsim" replicate --seeds 6 --subjects 12 --json > "$work/seeds_np3.json"
cmp "$work/seeds_single.json" "$work/seeds_np3.json"
echo "replicate --seeds under mpirun -np 3: identical report"
# A point that fails on a worker fails the job (exit 2), names the rank, and leaves no file.
set +e
"${mpirun[@]}" -np 3 "$mpi_hrcsim" sweep --vary limits.max_events_per_round=100,1000000 --reps 2 \
  --subjects 4 --quiet --out "$work/bad.csv" 2> "$work/bad.err"
code=$?
set -e
[ "$code" -ne 0 ] || { echo "a failing point did not fail the job"; exit 1; }
grep -q "rank [12]: .*limits.max_events_per_round: round stopped after 100 events" "$work/bad.err" ||
  { echo "the failing rank's message is missing:"; cat "$work/bad.err"; exit 1; }
[ ! -e "$work/bad.csv" ] || { echo "a failed job left an output file"; exit 1; }
echo "a failing worker fails the job with its message, no output file"
# posterior under MPI: the proposals' studies are farmed to the workers; the same three files as
# one process, with and without model choice.
abc=(posterior --subjects 12 --particles 30 --max-simulations 400 --quiet
     --free human.proximity_slowdown=0:1 --free population.cube_median_s=1.5:4 --free sensor.trigger_pick=8:16)
"$plain_hrcsim" "${abc[@]}" --out "$work/post_single" > /dev/null
"$plain_hrcsim" "${abc[@]}" --compare-models --out "$work/models_single" > /dev/null
# Recycled, with a narrower and defensive kernel: the pooled weights need each proposal's
# attempts, which the workers send back.
recycled=(--recycle --kernel-scale 0.7 --defensive 0.2)
"$plain_hrcsim" "${abc[@]}" "${recycled[@]}" --out "$work/recycled_single" > /dev/null
for np in 2 3; do
  "${mpirun[@]}" -np "$np" "$mpi_hrcsim" "${abc[@]}" --out "$work/post_np$np" > /dev/null
  "${mpirun[@]}" -np "$np" "$mpi_hrcsim" "${abc[@]}" --compare-models --out "$work/models_np$np" > /dev/null
  "${mpirun[@]}" -np "$np" "$mpi_hrcsim" "${abc[@]}" "${recycled[@]}" --out "$work/recycled_np$np" > /dev/null
  for f in particles.csv generations.csv posterior.json; do
    cmp "$work/post_single/$f" "$work/post_np$np/$f"
    cmp "$work/models_single/$f" "$work/models_np$np/$f"
    cmp "$work/recycled_single/$f" "$work/recycled_np$np/$f"
  done
  echo "posterior (and --compare-models, and --recycle) under mpirun -np $np: identical files"
done
# posterior --resume under MPI: a journal cut to its first two generations by one process (killed,
# then truncated to whole lines), continued under mpirun -np 3: every rank replays the
# generations rank 0 read (it broadcasts the journal), and the files are the uninterrupted run's.
long=(posterior --subjects 12 --particles 30 --max-simulations 3000 --quiet --threads 1
      --free human.proximity_slowdown=0:1 --free population.cube_median_s=1.5:4 --free sensor.trigger_pick=8:16)
"$plain_hrcsim" "${long[@]}" --out "$work/long_single" > /dev/null
"$plain_hrcsim" "${long[@]}" --out "$work/long_cut" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 1 1000); do
  [ -f "$work/long_cut.journal" ] && [ "$(wc -l < "$work/long_cut.journal")" -ge 3 ] && break
  sleep 0.01
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
[ -f "$work/long_cut.journal" ] || { echo "posterior finished before it could be killed; give it more work"; exit 1; }
head -3 "$work/long_cut.journal" > "$work/long_cut.head" && mv "$work/long_cut.head" "$work/long_cut.journal"
"${mpirun[@]}" -np 3 "$mpi_hrcsim" "${long[@]}" --out "$work/long_cut" --resume > /dev/null
for f in particles.csv generations.csv posterior.json; do
  cmp "$work/long_single/$f" "$work/long_cut/$f"
done
[ ! -e "$work/long_cut.journal" ] || { echo "posterior --resume under mpirun left its journal"; exit 1; }
echo "posterior --resume under mpirun -np 3 from a one-process journal of 2 generations: identical files"
# sensitivity under MPI: the sample points are farmed; the same table as one process.
sens=(sensitivity --vary human.proximity_slowdown=0:1 --vary sensor.trigger_pick=8:16 --samples 8 --subjects 6 --quiet)
"$plain_hrcsim" "${sens[@]}" --out "$work/sens_single.csv"
"${mpirun[@]}" -np 3 "$mpi_hrcsim" "${sens[@]}" --out "$work/sens_np3.csv"
cmp "$work/sens_single.csv" "$work/sens_np3.csv"
echo "sensitivity under mpirun -np 3: identical table"
"${mpirun[@]}" -np 2 "$mpi_hrcsim" "${sens[@]}" --shard 1/2 --out "$work/sens_p1.jsonl" > /dev/null
"$plain_hrcsim" "${sens[@]}" --shard 2/2 --out "$work/sens_p2.jsonl" > /dev/null
"$plain_hrcsim" merge "$work/sens_p2.jsonl" "$work/sens_p1.jsonl" --out "$work/sens_merged.csv" 2>/dev/null
cmp "$work/sens_single.csv" "$work/sens_merged.csv"
echo "sensitivity: a shard under mpirun merged with one on one process: identical table"
# Shapley effects under MPI: the permutations' points are farmed; the same table as one process.
shap=(sensitivity --method shapley --posterior "$work/post_single/particles.csv" --allow-unconverged
      --samples 200 --subjects 6 --quiet)
"$plain_hrcsim" "${shap[@]}" --out "$work/shap_single.csv" 2>/dev/null
"${mpirun[@]}" -np 3 "$mpi_hrcsim" "${shap[@]}" --out "$work/shap_np3.csv" 2>/dev/null
cmp "$work/shap_single.csv" "$work/shap_np3.csv"
echo "sensitivity --method shapley under mpirun -np 3: identical table"
# plan's studies farmed over the ranks (lab::run_farm): the same table as one process, and a
# shard under MPI merged with a shard on one process.
plan=(plan --subjects 6,10 --reps 9 --point --quiet)
"$plain_hrcsim" "${plan[@]}" --out "$work/plan_single.csv" > /dev/null
"${mpirun[@]}" -np 3 "$mpi_hrcsim" "${plan[@]}" --out "$work/plan_np3.csv" > /dev/null
cmp "$work/plan_single.csv" "$work/plan_np3.csv"
"${mpirun[@]}" -np 2 "$mpi_hrcsim" "${plan[@]}" --shard 1/2 --out "$work/plan_p1.jsonl" > /dev/null
"$plain_hrcsim" "${plan[@]}" --shard 2/2 --out "$work/plan_p2.jsonl" > /dev/null
"$plain_hrcsim" merge "$work/plan_p1.jsonl" "$work/plan_p2.jsonl" --out "$work/plan_merged.csv"
cmp "$work/plan_single.csv" "$work/plan_merged.csv"
echo "plan under mpirun -np 3, and a shard under mpirun merged with one on one process: identical table"
# calibrate's starts, then its profiles, farmed over the ranks (lab::run_farm; rank 0 shares the
# polished fit before the profiles): the same fitted scenario and report as one process, and a
# run stopped after two starts on one process resumed under MPI.
calibrate=(calibrate --set study.subjects=6 --starts 2 --global-evals 6 --max-evals 8 --replications 2 --holdout 4
           --profile-points 3 --profile-evals 3 --quiet)
"$plain_hrcsim" "${calibrate[@]}" --out "$work/cal_single.json" --report "$work/cal_single_report.json" > /dev/null
for np in 2 3; do
  "${mpirun[@]}" -np "$np" "$mpi_hrcsim" "${calibrate[@]}" --out "$work/cal_np$np.json" \
    --report "$work/cal_np${np}_report.json" > /dev/null
  cmp "$work/cal_single.json" "$work/cal_np$np.json"
  cmp <(grep -v '"commit"' "$work/cal_single_report.json") <(grep -v '"commit"' "$work/cal_np${np}_report.json")
done
set +e
"$plain_hrcsim" "${calibrate[@]}" --out "$work/cal_resumed.json" --report "$work/cal_resumed_report.json" \
  --stop-after-units 2 > /dev/null 2>&1
code=$?
set -e
[ "$code" -eq 130 ] || { echo "calibrate --stop-after-units 2 exited $code, not 130"; exit 1; }
"${mpirun[@]}" -np 3 "$mpi_hrcsim" "${calibrate[@]}" --out "$work/cal_resumed.json" \
  --report "$work/cal_resumed_report.json" --resume > /dev/null
cmp "$work/cal_single.json" "$work/cal_resumed.json"
cmp <(grep -v '"commit"' "$work/cal_single_report.json") <(grep -v '"commit"' "$work/cal_resumed_report.json")
echo "calibrate under mpirun -np 2 and 3, and resumed under mpirun -np 3 from a one-process journal: identical files"
# posterior --certify's studies farmed over the ranks in blocks (lab::run_farm): the same four
# files as one process, and a run stopped on one process resumed under MPI.
certify=(posterior --certify 20 --table 2100 --accept 20 --set study.subjects=6 --quiet)
"$plain_hrcsim" "${certify[@]}" --out "$work/cert_single" > /dev/null
"${mpirun[@]}" -np 3 "$mpi_hrcsim" "${certify[@]}" --out "$work/cert_np3" > /dev/null
set +e
"$plain_hrcsim" "${certify[@]}" --out "$work/cert_resumed" --stop-after-units 1500 > /dev/null 2>&1
code=$?
set -e
[ "$code" -eq 130 ] || { echo "posterior --certify --stop-after-units 1500 exited $code, not 130"; exit 1; }
"${mpirun[@]}" -np 2 "$mpi_hrcsim" "${certify[@]}" --out "$work/cert_resumed" --resume > /dev/null
for f in ranks.csv ecdf.csv coverage.csv; do
  cmp "$work/cert_single/$f" "$work/cert_np3/$f"
  cmp "$work/cert_single/$f" "$work/cert_resumed/$f"
done
for d in cert_np3 cert_resumed; do
  cmp <(grep -v '"commit"' "$work/cert_single/certificate.json") <(grep -v '"commit"' "$work/$d/certificate.json")
done
echo "posterior --certify under mpirun -np 3, and resumed under mpirun -np 2 from a one-process journal: identical files"
# A --certify shard under MPI, merged with one on one process: the unsharded folder.
"${mpirun[@]}" -np 2 "$mpi_hrcsim" "${certify[@]}" --shard 1/2 --out "$work/cert_p1.jsonl" > /dev/null
"$plain_hrcsim" "${certify[@]}" --shard 2/2 --out "$work/cert_p2.jsonl" > /dev/null
"$plain_hrcsim" merge "$work/cert_p1.jsonl" "$work/cert_p2.jsonl" --out "$work/cert_merged" > /dev/null
for f in ranks.csv ecdf.csv coverage.csv; do cmp "$work/cert_single/$f" "$work/cert_merged/$f"; done
cmp <(grep -v '"commit"' "$work/cert_single/certificate.json") <(grep -v '"commit"' "$work/cert_merged/certificate.json")
echo "posterior --certify: a shard under mpirun merged with one on one process: identical folder"
# A journal of another run, refused on rank 0 before any unit: the workers are let go and the
# job ends with the message and exit 2 (it used to hang, every worker waiting for work).
set +e
"$plain_hrcsim" sweep --vary timing.interval=50,70,90 --reps 3 --subjects 6 --point --quiet \
  --out "$work/foreign.csv" --stop-after-units 4 > /dev/null 2>&1
timeout 120 "${mpirun[@]}" -np 2 "$mpi_hrcsim" sweep --vary timing.interval=50,70,90 --reps 4 --subjects 6 \
  --point --quiet --out "$work/foreign.csv" --resume > /dev/null 2> "$work/foreign.err"
code=$?
set -e
[ "$code" -eq 2 ] || { echo "a foreign journal under mpirun exited $code, not 2"; cat "$work/foreign.err"; exit 1; }
grep -q "the journal belongs to a different sweep or shard" "$work/foreign.err"
echo "a foreign journal under mpirun -np 2: refused with exit 2, no hang"
