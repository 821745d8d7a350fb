#!/usr/bin/python3
"""Coverage of `hrcsim validate --leave-one-out` on synthetic truths drawn from the priors.

`validate --leave-one-out` on the paper's six figures says whether each published figure falls
inside the 90 % predictive interval of the posterior given the other five. That reading is only
worth something if, for a study the model itself generated, the left-out figure falls inside
about nine times in ten. This script checks it. For each truth i:
  1. draw the eight unknowns from data/priors.json (the priors validate uses, so the check is
     simulation-based calibration of the whole leave-one-out procedure);
  2. simulate one study of the paper's size there (`hrcsim posterior --make-targets`): its six
     figures stand in for the paper's;
  3. run `hrcsim validate --leave-one-out` on them and read each left-out figure's inside_90.
It prints the coverage over every left-out figure and per figure, with Wilson 95 % intervals,
and over the stages whose posterior converged only; writes OUT/rows.csv (one row per truth and
figure) and OUT/coverage.json.

Usage: scripts/loo_coverage.py [--truths 20] [--particles 400] [--max-simulations 20000] [--recycle]
                               [--draws 200] [--seed 1] [--hrcsim build/app/hrcsim] [--out loo_cov]
Deterministic: truth i is drawn from random.Random(seed * 1000 + i) and its study and samplers run
on study.seed = seed * 1000 + i. A truth whose OUT/truth_NN/loo.json exists is read, not rerun,
so an interrupted run continues where it stopped (refused if made with other options).
"""
import json
import math
import os
import random
import statistics
import subprocess
import sys
import time

from truth_study import ROOT, parse_options, write_csv


def draw(prior, u):
    """The u-quantile of one data/priors.json entry (uniform, or lognormal truncated to its support)."""
    lo, hi = prior["lower"], prior["upper"]
    if prior["distribution"] == "uniform":
        return lo + u * (hi - lo)
    if prior["distribution"] != "lognormal":
        sys.exit(f"loo_coverage.py: {prior['path']}: distribution {prior['distribution']!r} not handled "
                 "(uniform or lognormal expected)")
    z = statistics.NormalDist(math.log(prior["median"]), prior["log_sd"])
    a, b = z.cdf(math.log(lo)), z.cdf(math.log(hi))
    return min(hi, max(lo, math.exp(z.inv_cdf(a + u * (b - a)))))


def wilson(k, n, z=1.959963984540054):
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def share(rows):
    """inside/of with its Wilson interval; share and interval null (JSON has no NaN) when of = 0."""
    k, n = sum(r["inside_90"] for r in rows), len(rows)
    if n == 0:
        return {"inside": 0, "of": 0, "share": None, "wilson_95": None}
    return {"inside": k, "of": n, "share": k / n, "wilson_95": list(wilson(k, n))}


def main():
    def extra(ap):
        ap.add_argument("--draws", type=int, default=200)
        ap.add_argument("--recycle", action="store_true",
                        help="recycled posteriors (validate --recycle): converged at far fewer studies")
    a = parse_options(__doc__, "loo_coverage.py", 20000, "loo_cov", extra)
    priors = json.load(open(os.path.join(ROOT, "data/priors.json")))["priors"]
    os.makedirs(a.out, exist_ok=True)
    rows, started = [], time.time()
    for i in range(1, a.truths + 1):
        truth_started = time.time()
        seed = a.seed * 1000 + i
        rng = random.Random(seed)
        truth = {p["path"]: draw(p, rng.random()) for p in priors}
        folder = os.path.join(a.out, f"truth_{i:02d}")
        loo = os.path.join(folder, "loo.json")
        if not os.path.exists(loo):
            os.makedirs(folder, exist_ok=True)
            sets = [f"--set=study.seed={seed}"] + [f"--set={p}={v!r}" for p, v in truth.items()]
            targets = os.path.join(folder, "targets.json")
            subprocess.run([a.hrcsim, "posterior", *sets, "--make-targets", targets],
                           check=True, stdout=subprocess.DEVNULL)
            # The sampler starts from the shipped scenario (only the seed set), as on the paper's figures.
            subprocess.run([a.hrcsim, "validate", "--leave-one-out", f"--set=study.seed={seed}",
                            "--targets", targets, "--particles", str(a.particles),
                            "--max-simulations", str(a.max_simulations), "--draws", str(a.draws),
                            *(["--recycle"] if a.recycle else []),
                            "--no-statements", "--quiet", "--resume", "--out", folder], check=True, stdout=subprocess.DEVNULL)
        report = json.load(open(loo))
        # A truth finished by an earlier run counts only if it was made with these options.
        made = {k: report.get(k) for k in ("particles", "max_simulations", "draws")}
        made["recycle"] = report.get("recycle", False)
        if made != {"particles": a.particles, "max_simulations": a.max_simulations, "draws": a.draws,
                    "recycle": a.recycle}:
            sys.exit(f"loo_coverage.py: {loo}: made with {made}, not these options; "
                     "use another --out or the same options")
        for t in report["targets"]:
            rows.append({"truth": i, "seed": seed, "target": t["target"], "figure": t["paper"],
                         "q05": t["q05"], "q50": t["q50"], "q95": t["q95"],
                         "inside_90": int(t["inside_90"]), "converged": int(t["posterior"]["converged"]),
                         "ess": t["posterior"]["ess"], **{"truth." + p: v for p, v in truth.items()}})
        now = time.time()
        # This truth's own time and the run's so far: the second alone read as the first once
        # overstated a truth's cost several times over.
        print(f"truth {i}/{a.truths}: {sum(t['inside_90'] for t in report['targets'])} of "
              f"{len(report['targets'])} inside, {now - truth_started:.0f} s (this run {now - started:.0f} s)",
              file=sys.stderr)

    write_csv(os.path.join(a.out, "rows.csv"), rows)
    targets = list(dict.fromkeys(r["target"] for r in rows))
    summary = {"truths": a.truths, "particles": a.particles, "max_simulations": a.max_simulations,
               "draws": a.draws, "seed": a.seed, "nominal": 0.9, **({"recycle": True} if a.recycle else {}),
               "all": share(rows), "converged_only": share([r for r in rows if r["converged"]]),
               "per_target": {t: share([r for r in rows if r["target"] == t]) for t in targets}}
    with open(os.path.join(a.out, "coverage.json"), "w") as out:
        json.dump(summary, out, indent=2)
        out.write("\n")

    def cell(s):
        if s["of"] == 0:
            return "none"
        return f"{s['inside']}/{s['of']} ({100 * s['share']:.0f} %, {100 * s['wilson_95'][0]:.0f}-{100 * s['wilson_95'][1]:.0f})"
    print("| left-out figure | inside its 90 % predictive interval (Wilson 95 %) |")
    print("|---|---|")
    for t in targets:
        print(f"| {t} | {cell(summary['per_target'][t])} |")
    print(f"| every figure | {cell(summary['all'])} |")
    print(f"| every figure, converged posteriors only | {cell(summary['converged_only'])} |")
    print(f"\n{a.truths} truths, {a.particles} particles, at most {a.max_simulations} studies per posterior, "
          f"{a.draws} predictive studies; {time.time() - started:.0f} s", file=sys.stderr)


if __name__ == "__main__":
    main()
