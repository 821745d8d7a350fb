#!/usr/bin/env python3
"""Do two posteriors of `hrcsim posterior` agree within their Monte Carlo error?

    scripts/compare_posteriors.py DIR_A DIR_B [--json OUT]

Reads each folder's posterior.json and prints, per unknown, both weighted means with their
Monte Carlo standard errors (sd / sqrt(ESS), the importance-sampling rule of thumb), the
difference in units of the combined error (z), and both central 90 % intervals. The
populations are independent runs, so the combined error is sqrt(se_a^2 + se_b^2). Also the
run-level figures: simulations, final tolerance, ESS, particles.

Only the standard library: it runs on a bare machine beside the hrcsim binary.
"""
import argparse
import json
import math
import os
import sys


def load(folder):
    path = os.path.join(folder, "posterior.json")
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"compare_posteriors: {path}: {e}")


def compare(a, b):
    """Per unknown: means, errors, z and intervals; the unknowns of `a` that `b` lacks refused."""
    rows = []
    b_free = {f["path"]: f for f in b["free"]}
    for fa in a["free"]:
        fb = b_free.get(fa["path"])
        if fb is None:
            sys.exit(f"compare_posteriors: {fa['path']} is in the first posterior only")
        se_a = fa["sd"] / math.sqrt(a["ess"])
        se_b = fb["sd"] / math.sqrt(b["ess"])
        se = math.hypot(se_a, se_b)
        rows.append({"path": fa["path"], "mean_a": fa["mean"], "se_a": se_a, "mean_b": fb["mean"],
                     "se_b": se_b, "z": (fb["mean"] - fa["mean"]) / se if se > 0 else 0.0,
                     "q05_a": fa["q05"], "q95_a": fa["q95"], "q05_b": fb["q05"], "q95_b": fb["q95"]})
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a")
    parser.add_argument("b")
    parser.add_argument("--json", help="also write the rows and the run figures here")
    args = parser.parse_args()
    a, b = load(args.a), load(args.b)
    rows = compare(a, b)
    for name, d in (("A", a), ("B", b)):
        print(f"{name}: {d['simulations']} studies, final tolerance {d['tolerance']:.4g}, "
              f"ESS {d['ess']:.1f} of {d['particles']} particles")
    print(f"{'unknown':32} {'mean A (se)':>18} {'mean B (se)':>18} {'z':>6}  {'90 % A':>17}  {'90 % B':>17}")
    for r in rows:
        print(f"{r['path']:32} {r['mean_a']:9.4g} ({r['se_a']:.2g}) {r['mean_b']:9.4g} ({r['se_b']:.2g}) "
              f"{r['z']:6.2f}  ({r['q05_a']:.3g}, {r['q95_a']:.3g})  ({r['q05_b']:.3g}, {r['q95_b']:.3g})")
    worst = max(abs(r["z"]) for r in rows)
    print(f"largest |z|: {worst:.2f} over {len(rows)} unknowns")
    if args.json:
        doc = {"a": args.a, "b": args.b, "rows": rows,
               "runs": {k: {"simulations": d["simulations"], "tolerance": d["tolerance"], "ess": d["ess"],
                            "particles": d["particles"]} for k, d in (("a", a), ("b", b))}}
        tmp = args.json + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            json.dump(doc, f, indent=2)
            f.write("\n")
        os.replace(tmp, args.json)


if __name__ == "__main__":
    main()
