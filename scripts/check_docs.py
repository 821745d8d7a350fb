#!/usr/bin/python3
"""Checks the figures README.md and docs/ quote from the program against a fresh run of it.

A figure the program computes and a document quotes drifts when the program changes and the
document does not. This script reruns the commands the documents quote (`hrcsim replicate`,
`replicate --json`, `replicate --seeds 200 --json`, `replicate --out-dir`: about 3 s together)
and compares every figure of:
  - README's replication table (the seed-20161 column, the posterior predictive column, the
    held-out 200-study columns) and the line under it (every claim, every satisfiable claim,
    the joint predictive p);
  - the fluency table, in README.md and in docs/fluency.md;
  - the robot's holding times per round and per cycle in docs/human_model.md;
  - the what-if tables over the shipped posterior (`sweep` at 400 draws: Adaptive and Sensor
    against Timing per interval, Adaptive against Sensor per trigger pick) and the line that
    reads Adaptive vs Sensor; only the quoted grid points are rerun (about 8 s), since a point's
    studies and draws do not depend on the rest of its grid;
  - the two plan tables (`plan --subjects 10,20,40,60,80,120,160 --reps 400`, about 11 s): each
    claim's probability of reproducing and each percentage's expected CI half-width;
  - the Sobol' sensitivity table (the README's own `sensitivity` command, read from its code
    block: 12 352 studies, about 10-20 s): each quoted ST and interval, that the inputs called
    negligible are exactly those with ST < 0.01, the study-noise column, the warning line's count
    and the counts of unreliable rows the prose under it gives;
  - the Shapley effects over the shipped posterior (`sensitivity --method shapley --samples
    8000`, about 20-30 s): each effect and interval the paragraph quotes, the Sobol' figure it
    sets beside them, and its counts of unreliable rows;
  - the leave-one-out coverage paragraph against the committed
    data/validation/loo_coverage_recycle/coverage.json (what `scripts/loo_coverage.py` wrote):
    the truths done, the figures inside with the share and its Wilson interval, the posteriors
    that converged and how many of their figures are inside.
A quoted number matches when it equals the program's value rounded to the decimals it is quoted
with. Each mismatch is printed with the document, the row and both values; the exit code is 1 if
there is any.

  scripts/check_docs.py [--hrcsim build/app/hrcsim] [--root .] [--self-test]

--self-test also changes one quoted number in each checked passage (in memory) and requires
that the check then fails: a check that cannot fail checks nothing.
"""
import argparse
import csv
import json
import os
import re
import subprocess
import sys
import tempfile
from collections import defaultdict

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# A number, signed unless its minus joins two numbers (the range 71-80).
NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e-?\d+)?")


def run(hrcsim, *args, stderr=False):
    """The command's standard output (with `stderr`, its standard error: a warning line)."""
    done = subprocess.run([hrcsim, *args], cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"check_docs.py: hrcsim {' '.join(args)} failed ({done.returncode}): {done.stderr.strip()}")
    return done.stderr if stderr else done.stdout


def matches(quoted, value):
    """Whether the quoted text of a number is `value` rounded to the decimals it shows."""
    if "e" in quoted:
        return False  # a threshold such as 1e-4 is checked by the caller
    decimals = len(quoted.split(".")[1]) if "." in quoted else 0
    return abs(float(quoted) - value) <= 0.5 * 10 ** -decimals + 1e-9


class Checker:
    def __init__(self):
        self.problems = []
        self.checked = 0

    def numbers(self, where, text, expected):
        """The numbers in `text`, in order, against `expected` (None: not checked)."""
        quoted = NUMBER.findall(text)
        if len(quoted) != len(expected):
            self.problems.append(f"{where}: {len(quoted)} numbers quoted ({text.strip()!r}), "
                                 f"{len(expected)} expected")
            return
        for q, v in zip(quoted, expected):
            if v is None:
                continue
            self.checked += 1
            if not matches(q, v):
                self.problems.append(f"{where}: quoted {q}, the program gives {v:.6g}")


def section(text, start, end):
    """The text from `start` to `end`; in prose (no table row at the start) line breaks and
    runs of spaces count as one space, as the rendered page shows them."""
    if not start.startswith("#") and not start.startswith("|"):
        text = " ".join(text.split())
    a = text.index(start)
    return text[a:text.index(end, a)]


def table_rows(text):
    """The body rows of the first markdown table in `text`, as lists of cells."""
    rows = []
    for line in text.splitlines():
        line = line.strip()  # a table inside a list item is indented
        if line.startswith("|") and not line.startswith("|---"):
            rows.append([c.strip() for c in line.strip().strip("|").split("|")])
    return rows[1:]


def check_replication_table(c, readme, one, seeds):
    claims = {x["claim"]: x for x in one["claims"]}
    held = {x["claim"]: x for x in seeds["claims"]}
    passage = section(readme, "## Replication results (default scenario, seed 20161)", "Read the two probability columns")
    rows = table_rows(passage)
    if len(rows) < 9:
        c.problems.append(f"README replication table: {len(rows)} rows found, 9 expected")
    for cells in rows:
        label = cells[0]
        where = f"README replication table, row {label!r}"
        m = re.fullmatch(r"(assembly|idle): (\w+ vs \w+)", label)
        if m:
            prefix = ("assembly_time: " if m.group(1) == "assembly" else "total_idle: ") + m.group(2)
        elif label.startswith("block effect, "):
            prefix = ("assembly_time" if label.endswith("assembly") else "total_idle") + ": block (subject) effect"
        elif label == "mean total time":
            prefix = "mean total assembly time"
        else:
            c.problems.append(f"{where}: not a claim this check knows")
            continue
        mine = [k for k in claims if k.startswith(prefix)]
        value = next((claims[k] for k in mine if claims[k]["kind"] in ("percent", "mean_time")), None)
        test = next((claims[k] for k in mine if claims[k]["kind"] in ("significance", "block")), None)
        first = value or test
        if first is None:
            c.problems.append(f"{where}: no claim of `replicate --json` starts with {prefix!r}")
            continue
        # The seed-20161 column: the figure, then the p-value unless it is quoted as a threshold.
        seed_cell = cells[2].replace("p < 1e-4", "")
        if "p < 1e-4" in cells[2] and not (test and test["simulated_p"] < 1e-4):
            c.problems.append(f"{where}: quotes p < 1e-4, the program gives {test and test['simulated_p']}")
        expected = ([value["simulated"]] if value else []) + ([test["simulated_p"]] if "p =" in seed_cell else [])
        c.numbers(where + ", seed 20161", seed_cell, expected)
        # Over the posterior: P [95 %] of the first claim, then its predictive p where it has one.
        post = [100 * first["posterior_probability"], *(100 * x for x in first["posterior_probability_95"])]
        if "p =" in cells[3]:
            post.append(first["predictive_p"])
        c.numbers(where + ", over the posterior", cells[3], post)
        # Held out at the point: the mean over the 200 studies and their central 95 %.
        if value:
            h = held[value["claim"]]
            c.numbers(where + ", held out", cells[4], [h["mean_simulated"], *h["simulated_95"]])
        else:
            c.numbers(where + ", held out", cells[4], [])
        shares = [100 * held[x["claim"]]["fraction_reproduced"] for x in (value, test) if x]
        if "+-" in cells[5]:
            shares.append(one["mean_total_time_tolerance_s"])
        c.numbers(where + ", reproduced in those 200", cells[5].replace("+-", ""), shares)
    line = section(readme, "Over the posterior, every claim in one study:", "(`hrcsim replicate --seeds 200`")
    p = one["posterior"]
    c.numbers("README, the line under the replication table", line,
              [100 * p["all_claims_reproduced"], *(100 * x for x in p["all_claims_reproduced_95"]),
               100 * p["all_satisfiable_claims_reproduced"],
               *(100 * x for x in p["all_satisfiable_claims_reproduced_95"]), p["joint_predictive_p"]])


def check_reading(c, readme, one, seeds):
    """The paragraph that reads the table: how far the held-out means are from the paper, the
    posterior's range of reproduction rates, and the default seed's misses."""
    percent = [x for x in seeds["claims"] if "=" in x["claim"] and x["claim"].endswith("%")]
    mean = next(x for x in seeds["claims"] if x["claim"].startswith("mean total"))
    off = [abs(x["mean_simulated"] - x["paper"]) for x in percent]
    passage = section(readme, "**At the point**, held out,", "and one study reproduces")
    c.numbers("README, the held-out means' distance to the paper", passage,
              [max(off), *off, abs(mean["mean_simulated"] - mean["paper"])])
    rates = defaultdict(list)
    for x in one["claims"]:
        if x["kind"] == "percent":
            rates[x["claim"].split(":")[0]].append(100 * x["posterior_probability"])
    passage = section(readme, "one study reproduces them", ": the point's high rates")
    c.numbers("README, the posterior's reproduction rates", passage,
              [min(rates["assembly_time"]), max(rates["assembly_time"]),
               min(rates["total_idle"]), max(rates["total_idle"])])
    by_name = {x["claim"]: x for x in one["claims"]}
    passage = section(readme, "on it, timing vs sensor idle misses by", "The paper's two figures")
    c.numbers("README, the default seed's misses", passage,
              [abs(by_name[k]["simulated"] - by_name[k]["paper"])
               for k in ("total_idle: timing vs sensor = -35%", "total_idle: adaptive vs timing = -39%")])


def check_fluency(c, name, text, one):
    f = one["fluency"]
    passage = text[text.index("| metric | timing | sensor | adaptive |"):]
    rows = table_rows(passage)[:4]
    if [r[0] for r in rows] != ["H-IDLE", "R-IDLE", "C-ACT", "F-DEL"]:
        c.problems.append(f"{name} fluency table: rows {[r[0] for r in rows]}, expected H-IDLE, R-IDLE, C-ACT, F-DEL")
        return
    for r in rows:
        key = r[0].lower().replace("-", "_")
        c.numbers(f"{name} fluency table, row {r[0]}", " ".join(r[1:]),
                  [f[key][m] for m in ("timing", "sensor", "adaptive")])


def check_holding(c, text, results_csv, cycles):
    hold = defaultdict(list)
    with open(results_csv, newline="") as f:
        for row in csv.DictReader(f):
            hold[row["model"]].append(float(row["robot_hold"]))
    mean = {m: sum(v) / len(v) for m, v in hold.items()}
    passage = section(text, "it holds the cube there", "at the shipped point")
    c.numbers("docs/human_model.md, the robot's holding times", passage.split("(the mean")[0],
              [mean["sensor"], mean["sensor"] / cycles, mean["adaptive"], mean["timing"]])


# The grid points the what-if tables quote (README, "The same question over the posterior").
INTERVALS = ["40", "50", "55", "58", "60", "61", "65", "70", "80", "90", "100", "110", "120"]
TRIGGER_PICKS = ["8", "13", "15", "16", "17", "18"]


def sweep_rows(text, axis):
    """A sweep CSV's comparison rows by (grid value, level, measure)."""
    rows = csv.DictReader(line for line in text.splitlines() if not line.startswith("#"))
    return {(r[axis], r["level"], r["measure"]): r for r in rows if r["kind"] == "comparison"}


def predictive(row):
    """mean, q05, q95, prob_less of a comparison row, as the tables quote them."""
    return [float(row[k]) for k in ("mean", "q05", "q95", "prob_less")]


def check_what_if(c, readme, by_interval, by_trigger):
    def at(point, level, measure, table=by_interval):
        return predictive(table[(point, level, measure)])
    passage = section(readme, "| interval | adaptive vs timing, assembly", "(58 and 61 s from")
    for cells in table_rows(passage):
        where = f"README what-if table over the posterior, row {cells[0]!r}"
        point = cells[0].split()[0]
        if point in INTERVALS:
            a, s = at(point, "adaptive-timing", "assembly_time"), at(point, "sensor-timing", "assembly_time")
            expected = a + s + [at(point, "adaptive-timing", "total_idle")[3]]
        elif point == "80-120":
            span = [p for p in INTERVALS if int(p) >= 80]
            a = [at(p, "adaptive-timing", "assembly_time") for p in span]
            s = [at(p, "sensor-timing", "assembly_time") for p in span]
            idle = [at(p, "adaptive-timing", "total_idle")[3] for p in span]
            expected = [a[0][0], a[-1][0], min(x[3] for x in a), s[0][0], s[-1][0], min(x[3] for x in s), min(idle)]
        else:
            c.problems.append(f"{where}: not a grid point this check runs")
            continue
        c.numbers(where, " ".join(cells[1:]), expected)
    passage = section(readme, "| trigger pick | adaptive vs sensor, assembly", "A Sensor robot that fires")
    for cells in table_rows(passage):
        where = f"README trigger-pick table over the posterior, row {cells[0]!r}"
        point = cells[0].split()[0]
        if point not in TRIGGER_PICKS:
            c.problems.append(f"{where}: not a grid point this check runs")
            continue
        c.numbers(where, " ".join(cells[1:]), at(point, "adaptive-sensor", "assembly_time", by_trigger) +
                  at(point, "adaptive-sensor", "total_idle", by_trigger))
    passage = section(readme, "Adaptive vs Sensor does not depend on the interval (", "the same bytes at every point")
    a = at("13", "adaptive-sensor", "assembly_time", by_trigger)
    idle = at("13", "adaptive-sensor", "total_idle", by_trigger)
    c.numbers("README, Adaptive vs Sensor over the posterior", passage,
              [a[0], None, a[1], a[2], idle[0], idle[1], idle[2], min(a[3], idle[3])])


PLAN_SUBJECTS = ["10", "20", "40", "60", "80", "120", "160"]


def plan_rows(text):
    """plan.csv's rows by (subjects, claim)."""
    return {(r["subjects"], r["claim"]): r for r in csv.DictReader(text.splitlines())}


def plan_claim(label):
    """The plan.csv claim a README row names: 'idle: adaptive vs sensor = -60 %' is
    'total_idle: adaptive vs sensor = -60%', 'every satisfiable claim' 'all satisfiable claims'."""
    if label == "every satisfiable claim":
        return "all satisfiable claims"
    if label.startswith("mean total time = "):
        return "mean total assembly time = " + label.split(" = ")[1].split(" (")[0]
    measure, rest = label.split(": ", 1)
    rest = rest.split(" (")[0].replace(" %", "%").replace("block effect", "block (subject) effect")
    return {"assembly": "assembly_time", "idle": "total_idle"}[measure] + ": " + rest


def check_plan(c, readme, plan):
    """The two plan tables: P(reproduced) per claim in percent, and the expected CI half-width
    per percentage claim, at each number of subjects."""
    for start, end, column, scale, claim_of in (
            ("| claim | 10 | 20 |", "And how precisely one study", "probability", 100.0, plan_claim),
            ("| percentage | 10 | 20 |", "(These tables are after", "ci_half_width_pp", 1.0,
             lambda label: next(claim for (_, claim) in plan if claim.startswith(plan_claim(label) + " = ")))):
        passage = section(readme, start, end)
        header = [h.strip() for h in passage.splitlines()[0].strip("|").split("|")][1:]
        if header != PLAN_SUBJECTS:
            c.problems.append(f"README plan table {start!r}: subjects {header}, the check runs {PLAN_SUBJECTS}")
            continue
        for cells in table_rows(passage):
            where = f"README plan table, row {cells[0]!r}"
            try:
                claim = claim_of(cells[0])
                expected = [float(plan[(n, claim)][column]) * scale for n in PLAN_SUBJECTS]
            except (KeyError, StopIteration, ValueError):
                c.problems.append(f"{where}: no such claim in plan.csv")
                continue
            c.numbers(where, " ".join(cells[1:]), expected)


SENSITIVITY_HEADING = "## Sensitivity: which unknowns drive each finding"
# The README's short names of the inputs.
SENSITIVITY_INPUTS = {"cube median": "population.cube_median_s", "cube CV": "population.cube_cv",
                      "subject CV": "population.subject_cv", "deliver": "robot.deliver_s",
                      "return": "robot.return_s", "chunk": "robot.secondary_chunk_s",
                      "slowdown": "human.proximity_slowdown", "lead": "adaptive.lead_s",
                      "interval": "timing.interval", "trigger pick": "sensor.trigger_pick",
                      "trigger": "sensor.trigger_pick"}
SHARE = re.compile(r"([A-Za-z][A-Za-z ]*?) (-?\d+\.\d+)(?: \((-?\d+\.\d+), (-?\d+\.\d+)\))?")


def sensitivity_command(readme):
    """The arguments of the README's `sensitivity` command (its code block), without --out."""
    block = section(readme, SENSITIVITY_HEADING, "scripts/plot_sensitivity.sh")
    words = " ".join(line.split("#")[0].rstrip().rstrip("\\") for line in block.splitlines()[1:]).split()
    words = words[words.index("build/app/hrcsim") + 1:]
    out = words.index("--out")
    return words[:out] + words[out + 2:]


def sensitivity_output(label):
    """The (kind, level, measure) of a table row's finding: 'idle, timing vs sensor (-35 %)' is a
    comparison of sensor-timing on total_idle, 'significance of adaptive vs timing, assembly' its
    0/1 significance on assembly_time."""
    kind = "comparison"
    if label.startswith("significance of "):
        kind, label = "significant", label[len("significance of "):]
        pair, measure = label.rsplit(", ", 1)
    else:
        measure, pair = label.split(" (")[0].split(", ", 1)
    level = "-".join(sorted(pair.split(" vs ")))
    return kind, level, {"assembly": "assembly_time", "idle": "total_idle"}[measure]


def check_sensitivity(c, readme, sens):
    """The Sobol' table (ST and its interval per named input; the negligible inputs, ST < 0.01,
    named exactly; the study noise) and the counts of unreliable rows quoted under it."""
    rows, warning = sens
    passage = section(readme, "| finding | carries most of the variance (ST) |", "(Until this commit")
    for cells in table_rows(passage):
        where = f"README sensitivity table, row {cells[0]!r}"
        try:
            by_input = rows[sensitivity_output(cells[0])]
        except (KeyError, ValueError):
            c.problems.append(f"{where}: no such output in the sensitivity CSV")
            continue
        st = {path: float(r["ST"]) for path, r in by_input.items()}
        if cells[1].startswith("none"):
            c.checked += 1
            if any(v != 0 for v in st.values()):
                c.problems.append(f"{where}: quoted 'none' (zero variance), the program gives ST {st}")
        else:
            expected = []
            for name, _, lwr, _ in SHARE.findall(cells[1]):
                r = by_input.get(SENSITIVITY_INPUTS.get(name.strip(), ""))
                if r is None:
                    c.problems.append(f"{where}: no input {name.strip()!r}")
                    expected = None
                    break
                expected += [float(r["ST"])] + ([float(r["ST_lwr"]), float(r["ST_upr"])] if lwr else [])
            if expected is not None:
                c.numbers(where, cells[1], expected)
        negligible = {p for p, v in st.items() if v < 0.01}
        named = {"all": set(st), "none": set()}.get(cells[2])
        if named is None:
            named = {SENSITIVITY_INPUTS.get(n.strip(), n.strip()) for n in cells[2].split(",")}
        c.checked += 1
        if named != negligible:
            short = {v: k for k, v in SENSITIVITY_INPUTS.items()}
            c.problems.append(f"{where}: negligible quoted as {cells[2]!r}, the program's ST < 0.01 are "
                              f"{', '.join(sorted(short.get(p, p) for p in negligible)) or 'none'}")
        c.numbers(where + " (study noise)", cells[3], [float(next(iter(by_input.values()))["noise_share"])])
    unreliable, total = reliability_counts(rows)
    prose = section(readme, "Which of these indices are noise", "A table of those rows")
    m = re.search(r"(\d+) of (\d+) index rows are not reliable", warning)
    c.numbers("README sensitivity prose (the warning line)", section(prose, "warning line says", "):"),
              [float(m.group(1)), float(m.group(2))] if m else [None, None])
    timing_interval = rows.get(("model", "timing", "assembly_time"), {}).get("timing.interval", {})
    for start, end, expected in (
            ("12 of the 60", "significance rows", [unreliable["significant"], total["significant"]]),
            ("and 29 of the 240", "model-mean rows", [unreliable["model"], total["model"]]),
            ("S1 0.66", "to 1.61", [float(timing_interval.get(k, "nan")) for k in ("S1", "S1_lwr", "S1_upr")])):
        try:
            c.numbers(f"README sensitivity prose {start!r}", section(prose, start, end) + end, expected)
        except ValueError:
            c.problems.append(f"README sensitivity prose: {start!r} ... {end!r} is not there")
    c.checked += 1
    if not re.search(r"\bone of the 60 comparison rows", prose) or unreliable["comparison"] != 1 or \
            total["comparison"] != 60:
        c.problems.append(f"README sensitivity prose: 'one of the 60 comparison rows', the program gives "
                          f"{unreliable['comparison']} of {total['comparison']}")


# The Shapley paragraph's figures: the words that lead to each (an effect and its interval) and
# the output and input they are.
SHAPLEY_QUOTES = [
    ("the proximity slowdown's, ", ("comparison", "adaptive-sensor", "assembly_time"), "human.proximity_slowdown"),
    ("then the cube median ", ("comparison", "adaptive-sensor", "assembly_time"), "population.cube_median_s"),
    ("secondary chunk's, ", ("comparison", "adaptive-sensor", "total_idle"), "robot.secondary_chunk_s"),
    ("then the delivery time ", ("comparison", "adaptive-sensor", "total_idle"), "robot.deliver_s"),
    ("the Adaptive lead ", ("comparison", "adaptive-sensor", "total_idle"), "adaptive.lead_s"),
    ("population's, cube median ", ("comparison", "adaptive-timing", "assembly_time"), "population.cube_median_s"),
    ("and cube CV ", ("comparison", "adaptive-timing", "assembly_time"), "population.cube_cv"),
    ("on idle time the chunk ", ("comparison", "adaptive-timing", "total_idle"), "robot.secondary_chunk_s"),
    ("the return time ", ("comparison", "adaptive-timing", "total_idle"), "robot.return_s"),
    ("and the cube CV ", ("comparison", "adaptive-timing", "total_idle"), "population.cube_cv"),
]


def check_shapley(c, readme, shapley, sobol):
    """The Shapley paragraph: each quoted effect with its interval, the Sobol' figure beside
    them, and the counts of unreliable rows."""
    rows, warning = shapley
    passage = section(readme, "- **Over the shipped posterior** (the physical priors'", "## Python")
    for lead, output, path in SHAPLEY_QUOTES:
        where = f"README Shapley paragraph, {lead.strip()!r}"
        r = rows.get(output, {}).get(path)
        at = passage.find(lead)
        if r is None or at < 0:
            c.problems.append(f"{where}: {'not in the paragraph' if at < 0 else 'no such row in the CSV'}")
            continue
        m = re.compile(r"-?\d+\.\d+ \(-?\d+\.\d+, -?\d+\.\d+\)").match(passage, at + len(lead))
        if m is None:
            c.problems.append(f"{where}: no 'effect (low, high)' after it")
            continue
        c.numbers(where, m.group(0), [float(r[k]) for k in ("shapley", "shapley_low", "shapley_high")])
    slowdown = sobol[0].get(("comparison", "adaptive-sensor", "assembly_time"), {}).get("human.proximity_slowdown", {})
    try:
        c.numbers("README Shapley paragraph, the Sobol' box's slowdown", section(passage, "slowdown with ST", "of the first"),
                  [float(slowdown.get(k, "nan")) for k in ("ST", "S1")] if slowdown else [None, None])
    except ValueError:
        c.problems.append("README Shapley paragraph: 'slowdown with ST ... of the first' is not there")
    unreliable, total = reliability_counts(rows)
    m = re.search(r"(\d+) of (\d+) index rows are not reliable", warning)
    try:
        counts = section(passage, "rows are marked not reliable", "no comparison row")
        c.numbers("README Shapley paragraph, the unreliable rows",
                  section(passage, "remaining uncertainty in that finding is about.", "rows are marked") + counts,
                  [float(m.group(1)) if m else None, float(sum(total.values())), unreliable["significant"], None, None,
                   unreliable["model"]])  # (the None: "0/1")
        c.checked += 1
        if unreliable["comparison"] != 0:
            c.problems.append(f"README Shapley paragraph: 'no comparison row', the program marks "
                              f"{unreliable['comparison']}")
    except ValueError:
        c.problems.append("README Shapley paragraph: its count of unreliable rows is not there")


NUMBER_WORDS = {w: i + 1 for i, w in enumerate(
    "One Two Three Four Five Six Seven Eight Nine Ten Eleven Twelve Thirteen Fourteen Fifteen Sixteen "
    "Seventeen Eighteen Nineteen Twenty".split())}


def check_loo_coverage(c, readme, coverage):
    """The leave-one-out coverage paragraph against coverage.json: the truths done, the figures
    inside (count, share, Wilson 95 %), the posteriors that converged and what they cover."""
    text = " ".join(readme.split())
    m = re.search(r"(\w+) of the 20 truths are done \(", text)
    if m is None:
        c.problems.append("README leave-one-out paragraph: 'N of the 20 truths are done' is not there")
        return
    passage = text[m.start():text.index("answer is the one to read once it is in", m.start())]
    everything, converged = coverage["all"], coverage["converged_only"]
    quotes = (
        ("the truths done", r"^(\w+) of the 20 truths", [coverage["truths"]]),
        ("the figures inside", r"(\d+) of the (\d+) left-out figures fall inside their 90 % predictive intervals \((\d+) %, "
         r"Wilson 95 %: (\d+)-(\d+) %\)",
         [everything["inside"], everything["of"], 100 * everything["share"], 100 * everything["wilson_95"][0],
          100 * everything["wilson_95"][1]]),
        ("the posteriors converged", r"(\d+) of the (\d+) posteriors converged", [converged["of"], everything["of"]]),
        ("what they cover", r"they cover (\d+) of (\d+)", [converged["inside"], converged["of"]]),
    )
    for label, pattern, expected in quotes:
        found = re.search(pattern, passage)
        where = f"README leave-one-out paragraph, {label}"
        if found is None:
            c.problems.append(f"{where}: not there")
            continue
        for q, v in zip(found.groups(), expected):
            c.checked += 1
            value = NUMBER_WORDS.get(q)
            if not (value == v if value is not None else matches(q, v)):
                c.problems.append(f"{where}: quoted {q}, coverage.json gives {v:.6g}")


def reliability_counts(rows):
    """Per output kind (model, comparison, significant): the index rows marked reliable = false,
    and all the rows."""
    unreliable, total = defaultdict(int), defaultdict(int)
    for (kind, _, _), by_input in rows.items():
        for r in by_input.values():
            total[kind] += 1
            unreliable[kind] += r["reliable"] == "false"
    return unreliable, total


def sensitivity_rows(text):
    """sensitivity.csv's rows by (kind, level, measure), then by input."""
    rows = defaultdict(dict)
    for r in csv.DictReader(text.splitlines()):
        rows[(r["kind"], r["level"], r["measure"])][r["input"]] = r
    return rows


def check_all(docs, one, seeds, results_csv, what_if, plan, sens, shapley, coverage):
    c = Checker()
    check_loo_coverage(c, docs["README.md"], coverage)
    check_sensitivity(c, docs["README.md"], sens)
    check_shapley(c, docs["README.md"], shapley, sens)
    check_plan(c, docs["README.md"], plan)
    check_what_if(c, docs["README.md"], *what_if)
    check_replication_table(c, docs["README.md"], one, seeds)
    check_reading(c, docs["README.md"], one, seeds)
    check_fluency(c, "README.md", docs["README.md"], one)
    check_fluency(c, "docs/fluency.md", docs["docs/fluency.md"], one)
    check_holding(c, docs["docs/human_model.md"], results_csv, one["scenario"]["task"]["cycles"])
    return c


def mutated(text, anchor):
    """`text` with the first decimal number after `anchor` changed in its last digit."""
    a = text.index(anchor)
    m = re.compile(r"\d+\.\d+").search(text, a)
    digits = m.group(0)
    last = str((int(digits[-1]) + 5) % 10)
    return text[:m.start()] + digits[:-1] + last + text[m.end():]


def mutated_integer(text, anchor):
    """`text` with the first whole number after `anchor` changed in its last digit."""
    m = re.compile(r"\d+").search(text, text.index(anchor) + len(anchor))
    digits = m.group(0)
    return text[:m.start()] + digits[:-1] + str((int(digits[-1]) + 5) % 10) + text[m.end():]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--hrcsim", default=os.path.join(ROOT, "build/app/hrcsim"))
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    if not os.access(a.hrcsim, os.X_OK):
        sys.exit(f"check_docs.py: {a.hrcsim}: not an executable (build first, or pass --hrcsim)")
    docs = {}
    for name in ("README.md", "docs/fluency.md", "docs/human_model.md"):
        with open(os.path.join(ROOT, name), encoding="utf-8") as f:
            docs[name] = f.read()
    what_if = (sweep_rows(run(a.hrcsim, "sweep", "--vary", "timing.interval=" + ",".join(INTERVALS), "--reps", "400",
                              "--quiet"), "timing.interval"),
               sweep_rows(run(a.hrcsim, "sweep", "--vary", "sensor.trigger_pick=" + ",".join(TRIGGER_PICKS), "--reps",
                              "400", "--quiet"), "sensor.trigger_pick"))
    with tempfile.TemporaryDirectory() as tmp:
        run(a.hrcsim, "plan", "--subjects", ",".join(PLAN_SUBJECTS), "--reps", "400", "--out",
            os.path.join(tmp, "plan.csv"), "--quiet")
        with open(os.path.join(tmp, "plan.csv"), encoding="utf-8") as f:
            plan = plan_rows(f.read())
        sens_csv = os.path.join(tmp, "sensitivity.csv")
        warning = run(a.hrcsim, *sensitivity_command(docs["README.md"]), "--out", sens_csv, "--quiet",
                      stderr=True)
        with open(sens_csv, encoding="utf-8") as f:
            sens = (sensitivity_rows(f.read()), warning)
        shapley_csv = os.path.join(tmp, "shapley.csv")
        warning = run(a.hrcsim, "sensitivity", "--method", "shapley", "--samples", "8000", "--out", shapley_csv,
                      "--quiet", stderr=True)
        with open(shapley_csv, encoding="utf-8") as f:
            shapley = (sensitivity_rows(f.read()), warning)
    with open(os.path.join(ROOT, "data/validation/loo_coverage_recycle/coverage.json"), encoding="utf-8") as f:
        coverage = json.load(f)
    one = json.loads(run(a.hrcsim, "replicate", "--json"))
    seeds = json.loads(run(a.hrcsim, "replicate", "--seeds", "200", "--json"))
    with tempfile.TemporaryDirectory() as tmp:
        run(a.hrcsim, "replicate", "--out-dir", os.path.join(tmp, "out"))
        results_csv = os.path.join(tmp, "out", "results.csv")
        c = check_all(docs, one, seeds, results_csv, what_if, plan, sens, shapley, coverage)
        for p in c.problems:
            print(p)
        print(f"check_docs.py: {c.checked} quoted figures checked, {len(c.problems)} mismatches")
        status = 1 if c.problems else 0
        if a.self_test:
            for name, anchor in (("README.md", "| assembly: adaptive vs sensor |"),
                                 ("README.md", "| idle: timing vs sensor |"),
                                 ("README.md", "every satisfiable claim together:"),
                                 ("README.md", "(0.47, "),
                                 ("README.md", "misses by "),
                                 ("README.md", "| C-ACT |"),
                                 ("docs/fluency.md", "| F-DEL |"),
                                 ("docs/human_model.md", "it holds the cube there"),
                                 ("README.md", "| 58 s |"),
                                 ("README.md", "| 80-120 s |"),
                                 ("README.md", "| 16 |"),
                                 ("README.md", "not depend on the interval ("),
                                 ("README.md", "| idle: adaptive vs timing = -39 % | 19.0 |"),
                                 ("README.md", "| idle: adaptive vs sensor | 19.4 |"),
                                 ("README.md", "| idle, timing vs sensor (-35 %) |"),
                                 ("README.md", "Timing's assembly time on the interval:"),
                                 ("README.md", "then the delivery time ")):
                changed = dict(docs, **{name: mutated(docs[name], anchor)})
                if not check_all(changed, one, seeds, results_csv, what_if, plan, sens, shapley, coverage).problems:
                    print(f"self-test: a changed figure after {anchor!r} in {name} went unnoticed")
                    status = 1
            # A passage of whole numbers: one of them changed.
            anchor = "left-out figures fall inside their 90 % predictive intervals ("
            changed = dict(docs, **{"README.md": mutated_integer(docs["README.md"], anchor)})
            if not check_all(changed, one, seeds, results_csv, what_if, plan, sens, shapley, coverage).problems:
                print(f"self-test: a changed figure after {anchor!r} in README.md went unnoticed")
                status = 1
            if status == 0:
                print("self-test: a changed figure in each of the 18 checked passages is caught")
    return status


if __name__ == "__main__":
    sys.exit(main())
