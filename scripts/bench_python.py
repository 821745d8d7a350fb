#!/usr/bin/python3
"""What the Python face costs: hrcsim.run() for the default study against the same study inside
the C++ core alone, and against a whole `hrcsim run` CLI process, in alternating runs (median).
    PYTHONPATH=build/python scripts/bench_python.py [build/app/hrcsim] [--runs N]
"""
import argparse
import os
import statistics
import subprocess
import time

import hrcsim
from hrcsim import _hrcsim

parser = argparse.ArgumentParser()
parser.add_argument("cli", nargs="?", default=os.path.join(os.path.dirname(__file__), "..", "build", "app", "hrcsim"))
parser.add_argument("--runs", type=int, default=31)
parser.add_argument("--threads", type=int, default=1)
parser.add_argument("--subjects", type=int, default=80)
args = parser.parse_args()

core, python, process = [], [], []
hrcsim.run(subjects=args.subjects, threads=args.threads)  # warm up: first-touch page faults, the scenario file in the cache
for _ in range(args.runs):
    core.append(_hrcsim.time_core_run("", ["study.seed=20161", f"study.subjects={args.subjects}"], args.threads))
    start = time.perf_counter()
    hrcsim.run(subjects=args.subjects, threads=args.threads)
    python.append(time.perf_counter() - start)
    start = time.perf_counter()
    subprocess.run([args.cli, "run", "--threads", str(args.threads), "--subjects", str(args.subjects)], stdout=subprocess.DEVNULL, check=True)
    process.append(time.perf_counter() - start)

c, p, q = (statistics.median(x) * 1e3 for x in (core, python, process))
print(f"study of {args.subjects} subjects x 3 rounds, {args.threads} thread(s), median of {args.runs} alternating runs")
print(f"  core alone (lab::simulate_study_tables)  {c:8.2f} ms")
print(f"  hrcsim.run() -> DataFrame               {p:8.2f} ms   {p / c:5.3f}x the core")
print(f"  hrcsim run CLI process (CSV to stdout)  {q:8.2f} ms   {q / c:5.3f}x the core")
