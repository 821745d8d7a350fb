#!/usr/bin/python3
"""Simulation-based calibration of `hrcsim posterior` on known truths.

Each truth is a parameter vector drawn from the posterior's own uniform prior (the calibration's
eight unknowns and bounds, read from data/calibration_report.json). For each truth the script
  1. simulates one study of the paper's size there (`hrcsim posterior --make-targets`),
  2. runs `hrcsim posterior` on those figures, starting from the shipped scenario, and
  3. records whether the posterior's 90 % interval [q05, q95] holds the truth.
A calibrated posterior covers about 90 % of truths drawn from its prior; an ABC posterior at a
finite tolerance is wider than the exact one, so it may cover more. Prints the coverage table
(markdown) and writes OUT/coverage.csv (per parameter) and OUT/truths.csv (per truth).

Usage: scripts/sbc.py [--truths 20] [--particles 400] [--max-simulations 40000] [--seed 1]
                      [--hrcsim build/app/hrcsim] [--out sbc]
Deterministic: truth i is drawn from random.Random(seed * 1000 + i), and its study and the
sampler both run on study.seed = seed * 1000 + i.
"""
import json
import os
import random
import subprocess
import sys
import time

from truth_study import ROOT, parse_options, write_csv


def main():
    a = parse_options(__doc__, "sbc.py", 40000, "sbc")

    report = json.load(open(os.path.join(ROOT, "data/calibration_report.json")))
    free = [(p["path"], p["lower"], p["upper"]) for p in report["parameters"]]
    identified = {p["path"]: pr["identified"]
                  for p, pr in zip(report["parameters"], report["identifiability"]["profiles"])}
    os.makedirs(a.out, exist_ok=True)
    rows = []
    started = time.time()
    for i in range(1, a.truths + 1):
        seed = a.seed * 1000 + i
        rng = random.Random(seed)
        truth = {path: lo + rng.random() * (hi - lo) for path, lo, hi in free}
        folder = os.path.join(a.out, f"truth_{i:02d}")
        os.makedirs(folder, exist_ok=True)
        sets = [f"--set=study.seed={seed}"] + [f"--set={p}={v!r}" for p, v in truth.items()]
        targets = os.path.join(folder, "targets.json")
        subprocess.run([a.hrcsim, "posterior", *sets, "--make-targets", targets],
                       check=True, stdout=subprocess.DEVNULL)
        # The posterior's prior must be the one the truths come from: uniform on the same boxes
        # (not data/priors.json, whose shapes and supports differ).
        boxes = [f"--free={path}={lo!r}:{hi!r}" for path, lo, hi in free]
        subprocess.run([a.hrcsim, "posterior", f"--set=study.seed={seed}", "--targets", targets, *boxes,
                        "--particles", str(a.particles), "--max-simulations", str(a.max_simulations),
                        "--quiet", "--out", folder], check=True, stdout=subprocess.DEVNULL)
        post = json.load(open(os.path.join(folder, "posterior.json")))
        for f in post["free"]:
            t = truth[f["path"]]
            rows.append({"truth": i, "seed": seed, "path": f["path"], "value": t,
                         "q05": f["q05"], "median": f["median"], "q95": f["q95"],
                         "covered": int(f["q05"] <= t <= f["q95"]),
                         "width_share": (f["q95"] - f["q05"]) / (f["hi"] - f["lo"]),
                         "tolerance": post["tolerance"], "simulations": post["simulations"]})
        print(f"truth {i}/{a.truths}: tolerance {post['tolerance']:.3g}, "
              f"{post['simulations']} studies, {time.time() - started:.0f} s", file=sys.stderr)

    write_csv(os.path.join(a.out, "truths.csv"), rows)
    summary = []
    for path, lo, hi in free:
        mine = [r for r in rows if r["path"] == path]
        covered = sum(r["covered"] for r in mine)
        summary.append({"path": path, "identified": identified.get(path, True), "truths": len(mine),
                        "covered": covered, "coverage": covered / len(mine),
                        "mean_width_share": sum(r["width_share"] for r in mine) / len(mine)})
    write_csv(os.path.join(a.out, "coverage.csv"), summary)
    print(f"| parameter | identified | 90 % interval covers the truth | mean interval width (share of prior) |")
    print("|---|---|---|---|")
    for s in summary:
        print(f"| `{s['path']}` | {'yes' if s['identified'] else 'no'} | {s['covered']}/{s['truths']} "
              f"({100 * s['coverage']:.0f} %) | {100 * s['mean_width_share']:.0f} % |")
    bar = [s for s in summary if s["identified"] and s["coverage"] < 0.75]
    print(f"\n{a.truths} truths, {a.particles} particles, at most {a.max_simulations} studies each; "
          f"{time.time() - started:.0f} s", file=sys.stderr)
    if bar:
        print("below the 75 % bar: " + ", ".join(s["path"] for s in bar), file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
