"""What scripts/sbc.py and scripts/loo_coverage.py share: their options for a study over truths
(how many, the sampler's budget, the seed, the hrcsim to run, the output folder), checked."""
import argparse
import csv
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def parse_options(doc, script, max_simulations, out, extra=lambda ap: None):
    ap = argparse.ArgumentParser(description=doc.split("\n")[0])
    ap.add_argument("--truths", type=int, default=20)
    ap.add_argument("--particles", type=int, default=400)
    ap.add_argument("--max-simulations", type=int, default=max_simulations)
    extra(ap)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--hrcsim", default=os.path.join(ROOT, "build/app/hrcsim"))
    ap.add_argument("--out", default=out)
    a = ap.parse_args()
    if a.truths < 1:
        sys.exit(f"{script}: --truths: expected at least 1")
    if not os.access(a.hrcsim, os.X_OK):
        sys.exit(f"{script}: {a.hrcsim}: not an executable (build first, or pass --hrcsim)")
    return a


def write_csv(path, rows):
    """rows (dicts with the same keys) as a CSV with a header."""
    with open(path, "w", newline="") as out:
        w = csv.DictWriter(out, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
