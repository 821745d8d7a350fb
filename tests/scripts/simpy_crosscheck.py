#!/usr/bin/python3
"""Independent check of the work-cell model: scripts/simpy_workcell.py implements the same model
separately in SimPy (its own code and random numbers). Over 600 subjects the mean assembly time
per model must agree with hrcsim's within 1 % (about 5 standard errors of the difference).
Usage: simpy_crosscheck.py HRCSIM ROOT"""
import csv, importlib.util, io, math, random, subprocess, sys

hrcsim, root = sys.argv[1], sys.argv[2]
spec = importlib.util.spec_from_file_location("w", root + "/scripts/simpy_workcell.py")
w = importlib.util.module_from_spec(spec)
try:
    spec.loader.exec_module(w)
except SystemExit:
    print("SimPy not installed: skipped")
    sys.exit(0)
sc = w.load_scenario(root + "/scenarios/paper.json")
rng = random.Random(7)
simpy = {}
for _ in range(600):
    speed = math.exp(rng.gauss(0, math.sqrt(math.log1p(sc["population"]["subject_cv"] ** 2))))
    for model in ["timing", "sensor", "adaptive"]:
        cell = w.Cell(sc, model, w.draw_cubes(sc, rng, speed))
        sim = w.Simulation()
        sim.initialize()
        h, r = w.Human(sim, cell), w.Robot(sim, cell)
        h.robot, r.human = r, h
        sim.activate(h, h.run())
        sim.activate(r, r.run())
        sim.simulate(until=1e9)
        simpy.setdefault(model, []).append(sim.now())
out = subprocess.run([hrcsim, "run", "--scenario", root + "/scenarios/paper.json", "--subjects", "600"],
                     check=True, capture_output=True, text=True).stdout
ours = {}
for row in csv.DictReader(io.StringIO(out)):
    ours.setdefault(row["model"], []).append(float(row["assembly_time"]))
failed = False
for model in ["timing", "sensor", "adaptive"]:
    a, b = sum(simpy[model]) / len(simpy[model]), sum(ours[model]) / len(ours[model])
    ok = abs(a - b) <= 0.01 * b
    failed |= not ok
    print(f"{model}: SimPy {a:.2f} s, hrcsim {b:.2f} s, {'ok' if ok else 'DIFFERENT'}")
sys.exit(1 if failed else 0)
