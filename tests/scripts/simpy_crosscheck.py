#!/usr/bin/python3
"""Independent check of the work-cell model against scripts/simpy_workcell.py, the same model
written separately for SimPy, in two ways:

1. Round by round: hrcsim's trace gives every B cube's time as worked; undoing the proximity
   slowdown where the trace shows the robot holding at the cube's start gives the times hrcsim
   drew. Fed those, the SimPy model must give every round's assembly time, human idle and robot
   idle to 1e-9 relative (the two differ only in rounding: hrcsim places a cube at start + d,
   SimPy after f*d and then (1-f)*d).
2. On means, with the SimPy model's own random numbers: over 600 subjects the mean assembly time
   per model must agree with hrcsim's within 1 % (about 5 standard errors of the difference).

Both with SimPy 2.3 (Debian's python3-simpy); the round-by-round check also with SimPy 4 when
HRCSIM_SIMPY4 names its folder (Debian does not package it; without it that part is skipped).
Usage: simpy_crosscheck.py HRCSIM ROOT"""
import csv, importlib.util, io, math, os, random, subprocess, sys, tempfile

hrcsim, root = sys.argv[1], sys.argv[2]
spec = importlib.util.spec_from_file_location("w", root + "/scripts/simpy_workcell.py")
w = importlib.util.module_from_spec(spec)
spec.loader.exec_module(w)
scenario = root + "/scenarios/paper.json"
sc = w.load_scenario(scenario)
failed = False


def drawn_cubes(trace_rows, slowed):
    """Each round's B-cube times as hrcsim drew them, in order, from its trace."""
    rounds = {}
    for r in trace_rows:
        key = (int(r["subject"]), int(r["round"]), r["model"])
        st = rounds.setdefault(key, {"cubes": [], "holding": False, "start": None, "slowed": False})
        kind, t = r["kind"], float(r["time"])
        if r["actor"] == "robot":
            if kind == "arrive":
                st["holding"] = True
            continue
        if kind == "handover_start":
            st["holding"] = False
        elif kind == "picking_start":
            st["start"], st["slowed"] = t, st["holding"]
        elif kind == "place":
            d = t - st["start"]
            st["cubes"].append(d / slowed if st["slowed"] else d)
            st["start"], st["slowed"] = t, st["holding"]
    return {k: v["cubes"] for k, v in rounds.items()}


def round_by_round(version, run_round, subjects=60):
    global failed
    with tempfile.TemporaryDirectory() as tmp:
        results, trace = tmp + "/results.csv", tmp + "/trace.csv"
        subprocess.run([hrcsim, "run", "--scenario", scenario, "--subjects", str(subjects),
                        "--out", results, "--trace-out", trace], check=True, capture_output=True)
        with open(trace) as f:
            cubes = drawn_cubes(csv.DictReader(f), 1 + sc["human"].get("proximity_slowdown", 0.0))
        with open(results) as f:
            ours = list(csv.DictReader(f))
    worst = 0.0
    for row in ours:
        key = (int(row["subject"]), int(row["round"]), row["model"])
        theirs = run_round(sc, row["model"], cubes[key])
        for measure in ("assembly_time", "human_idle", "robot_idle"):
            a, b = theirs[measure], float(row[measure])
            rel = abs(a - b) / max(abs(b), 1.0)
            worst = max(worst, rel)
            if rel > 1e-9:
                failed = True
                print(f"SimPy {version}: subject {key[0]} round {key[1]} {key[2]}: {measure} "
                      f"SimPy {a!r}, hrcsim {b!r}: DIFFERENT")
    print(f"SimPy {version}, round by round on hrcsim's draws: {len(ours)} rounds, "
          f"largest relative difference {worst:.1e}")


def on_means(run_round, subjects=600):
    global failed
    rng = random.Random(7)
    simpy = {}
    for _ in range(subjects):
        speed = math.exp(rng.gauss(0, math.sqrt(math.log1p(sc["population"]["subject_cv"] ** 2))))
        for model in ["timing", "sensor", "adaptive"]:
            simpy.setdefault(model, []).append(run_round(sc, model, w.draw_cubes(sc, rng, speed))["assembly_time"])
    out = subprocess.run([hrcsim, "run", "--scenario", scenario, "--subjects", str(subjects)],
                         check=True, capture_output=True, text=True).stdout
    ours = {}
    for row in csv.DictReader(io.StringIO(out)):
        ours.setdefault(row["model"], []).append(float(row["assembly_time"]))
    for model in ["timing", "sensor", "adaptive"]:
        a, b = sum(simpy[model]) / len(simpy[model]), sum(ours[model]) / len(ours[model])
        ok = abs(a - b) <= 0.01 * b
        failed |= not ok
        print(f"{model}: SimPy {a:.2f} s, hrcsim {b:.2f} s (means over {subjects} subjects), "
              f"{'ok' if ok else 'DIFFERENT'}")


try:
    run2, version2 = w.backend(2)
except w.SimPyMissing as e:
    print(f"{e}: skipped")
    sys.exit(0)
round_by_round(version2, run2)
on_means(run2)
if os.environ.get("HRCSIM_SIMPY4"):
    run4, version4 = w.backend(4)  # named but missing is a failure, not a skip
    round_by_round(version4, run4)
else:
    print("SimPy 4: skipped (HRCSIM_SIMPY4 names its folder)")
sys.exit(1 if failed else 0)
