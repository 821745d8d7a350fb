#!/usr/bin/python3
"""The hrcsim work cell (Timing, Sensor, Adaptive) written for SimPy, for `hrcsim bench`.

The same task and robot behaviour as sim/work_cell.hpp: the robot brings cube A, the human takes
and attaches it, then picks and places the cycle's B cubes (the IR sensor sees each pick midway);
the robot fills waits with secondary chunks as its pacing model allows. Parameters come from the
shipped scenario (scenarios/paper.json and its includes). Every process resumption counts as one
event. The model is written twice, once per SimPy API, over one shared description of the cell
(`Cell`): SimPy 2.3's classic API (Debian's python3-simpy) and SimPy 4's generator API (not
packaged by Debian: name its folder with --simpy4-path or HRCSIM_SIMPY4, or have `simpy` on the
path). Prints one JSON line: {"events_per_s", "events", "seconds", "rounds", "version", "api"},
or {"skipped": why} when that SimPy is not there.

Usage: /usr/bin/python3 scripts/simpy_workcell.py [--simpy 2|4] [--simpy4-path DIR]
                                                  [--subjects 80] [--replications 1]
"""
import argparse
import importlib
import json
import math
import os
import random
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class SimPyMissing(Exception):
    """The requested SimPy is not installed or not where it was said to be."""


def load_scenario(path):
    """The scenario with its includes merged underneath (the including file wins)."""
    with open(path) as f:
        doc = json.load(f)
    for inc in reversed(doc.pop("include", [])):
        base = load_scenario(os.path.join(os.path.dirname(path), inc))
        for group, values in base.items():
            if isinstance(values, dict):
                merged = dict(values)
                for k, v in doc.get(group, {}).items():
                    if isinstance(v, dict) and isinstance(merged.get(k), dict):
                        merged[k] = {**merged[k], **v}
                    else:
                        merged[k] = v
                doc[group] = merged
            else:
                doc.setdefault(group, values)
    return doc


class Cell:
    """Shared state of one round, the pacing decision and the idle accounting; both SimPy
    versions' processes drive it, so they differ only in how they wait."""

    def __init__(self, sc, model, cubes):
        self.sc, self.model, self.cubes = sc, model, cubes
        self.cycles = sc["task"]["cycles"]
        self.per_cycle = sc["task"]["cubes_per_cycle"]
        self.slowed = 1 + sc["human"].get("proximity_slowdown", 0.0)
        self.events = 0
        self.cycle = 0
        self.deliveries = 0
        self.cycle_start = 0.0
        self.human_waiting = False
        self.robot_at_handover = False
        self.robot_waiting_free = False
        self.requested_after = 0
        self.done = False
        # The measures hrcsim reports per round (sim/work_cell.hpp's RoundResult).
        self.arrival = 0.0
        self.human_idle = self.robot_hold = self.robot_wait = 0.0
        # Adaptive state
        w = sc["adaptive"]["weights"]
        s1 = w["alpha"] + w["beta"] + w["gamma"]
        s2 = w["delta"] + w["epsilon"] + w["theta"]
        self.w = [w["alpha"] / s1, w["beta"] / s1, w["gamma"] / s1,
                  w["delta"] / s2, w["epsilon"] / s2, w["theta"] / s2]
        pop = sc["population"]
        self.d_t = pop["cube_median_s"] * math.sqrt(1 + pop["cube_cv"] ** 2) * math.sqrt(1 + pop["subject_cv"] ** 2)
        self.seen, self.total, self.last = 0, 0.0, [0.0, 0.0, 0.0]
        self.ready_prediction = 0.0
        self.predictions = []

    def unit(self, d_s, lags):
        w = self.w
        return w[0] * self.d_t + w[1] * d_s + w[2] * (w[3] * lags[0] + w[4] * lags[1] + w[5] * lags[2])

    def snapshot(self):
        d_s = self.total / self.seen if self.seen else self.d_t
        lags = [self.last[j] if j < self.seen else d_s for j in range(3)]
        return d_s, lags

    def learn_cube(self, duration):
        self.total += duration
        self.seen += 1
        self.last = [duration, self.last[0], self.last[1]]

    def predict(self, now, placed):
        d_s, lags = self.snapshot()
        remaining = self.per_cycle - placed
        self.predictions.append((now, remaining, d_s, lags))
        self.ready_prediction = now + remaining * self.unit(d_s, lags)

    def correct(self, end):
        c = self.sc["adaptive"]["correction"] if "correction" in self.sc["adaptive"] else {}
        small, large = c.get("small_error", 0.05), c.get("large_error", 0.15)
        rate_medium, rate_large = c.get("rate_medium", 0.1), c.get("rate_large", 0.3)
        actual_sum = combined = 0.0
        outer, lag = [0.0] * 3, [0.0] * 3
        for t, r, d_s, lags in self.predictions:
            actual = end - t
            actual_sum += actual
            combined += abs(r * self.unit(d_s, lags) - actual)
            mix = self.w[3] * lags[0] + self.w[4] * lags[1] + self.w[5] * lags[2]
            for i, term in enumerate((self.d_t, d_s, mix)):
                outer[i] += abs(r * term - actual)
            for j in range(3):
                lag[j] += abs(r * lags[j] - actual)
        if not self.predictions:
            return
        rel = combined / actual_sum
        rate = rate_large if rel >= large else rate_medium if rel >= small else 0.0
        if rate == 0.0:
            return
        floor = 1e-12 * actual_sum
        for base, err in ((0, outer), (3, lag)):
            inv = [1 / (e + floor) for e in err]
            s = sum(inv)
            for j in range(3):
                self.w[base + j] = (1 - rate) * self.w[base + j] + rate * inv[j] / s

    def decide(self, now):
        """'deliver', 'secondary' or the time to wait until (inf: until the next observation)."""
        robot = self.sc["robot"]
        if self.deliveries >= self.cycles:
            return "secondary"
        if self.model == "sensor":
            due = self.requested_after == self.deliveries and self.deliveries == self.cycle
            return "deliver" if due else "secondary"
        if self.model == "timing":
            timing = self.sc["timing"]
            if timing.get("anchor", "task_start") == "task_start":
                start = self.deliveries * timing["interval"]
            else:
                start = self.cycle_start + timing["interval"] - robot["deliver_s"]
        else:
            start = self.ready_prediction - robot["deliver_s"] - self.sc["adaptive"].get("lead_s", 0.0)
        if now >= start:
            return "deliver"
        if now + robot["secondary_chunk_s"] <= start:
            return "secondary"
        return start

    # The steps both versions share, named by when they happen.
    def cycle_begins(self, cycle, now):
        self.human_waiting = False
        self.robot_hold += now - self.arrival
        self.cycle, self.cycle_start = cycle, now
        if self.model == "adaptive":
            sc = self.sc
            self.predictions = []
            d_s, lags = self.snapshot()
            self.ready_prediction = now + sc["human"]["take_s"] + sc["human"]["attach_s"] + self.per_cycle * self.unit(d_s, lags)

    def cube_time(self, cycle, n):
        d = self.cubes[(cycle - 1) * self.per_cycle + n - 1]
        if self.robot_at_handover:  # working next to the waiting robot slows the cube
            d *= self.slowed
        return d

    def picked(self, cycle, n):
        """True when the pick wakes a robot that waits free."""
        if self.model == "sensor" and n == self.sc["sensor"]["trigger_pick"]:
            self.requested_after = cycle
            return self.robot_waiting_free
        return False

    def placed(self, n, d, now):
        """True when the placement wakes a robot that waits free."""
        if self.model != "adaptive":
            return False
        self.learn_cube(d)
        if n < self.per_cycle:
            self.predict(now, n)
        else:
            self.correct(now)
            self.ready_prediction = now
        return self.robot_waiting_free

    def result(self, end):
        return {"assembly_time": end, "human_idle": self.human_idle,
                "robot_idle": self.robot_hold + self.robot_wait, "robot_hold": self.robot_hold,
                "robot_wait": self.robot_wait, "events": self.events}


def simpy2():
    """SimPy 2.3's classic API: the processes are classes, waits are yields of tuples."""
    try:
        from SimPy.Simulation import Process, Simulation, hold, passivate
        import SimPy
    except ImportError:
        raise SimPyMissing("SimPy 2 is not installed (Debian: python3-simpy)")

    class Human(Process):
        def __init__(self, sim, cell):
            Process.__init__(self, name="human", sim=sim)
            self.cell = cell

        def run(self):
            c, sc, sim = self.cell, self.cell.sc, self.sim
            f = sc["human"]["pick_fraction"]
            for cycle in range(1, c.cycles + 1):
                if not c.robot_at_handover:
                    c.human_waiting = True
                    since = sim.now()
                    yield passivate, self
                    c.events += 1
                    c.human_idle += sim.now() - since
                c.cycle_begins(cycle, sim.now())
                yield hold, self, sc["human"]["take_s"]
                c.events += 1
                c.robot_at_handover = False
                sim.reactivate(self.robot)  # the robot leaves the handover point
                yield hold, self, sc["human"]["attach_s"]
                c.events += 1
                if c.model == "adaptive":
                    c.predict(sim.now(), 0)
                for n in range(1, c.per_cycle + 1):
                    d = c.cube_time(cycle, n)
                    yield hold, self, f * d
                    c.events += 1
                    if c.picked(cycle, n):
                        self.interrupt(self.robot)
                    yield hold, self, (1 - f) * d
                    c.events += 1
                    if c.placed(n, d, sim.now()):
                        self.interrupt(self.robot)
            c.done = True
            sim.stopSimulation()

    class Robot(Process):
        def __init__(self, sim, cell):
            Process.__init__(self, name="robot", sim=sim)
            self.cell = cell

        def deliver(self):
            c, robot = self.cell, self.cell.sc["robot"]
            c.deliveries += 1
            yield hold, self, robot["deliver_s"]
            c.events += 1
            c.robot_at_handover = True
            c.arrival = self.sim.now()
            if c.human_waiting:
                self.sim.reactivate(self.human)
            yield passivate, self  # until the human has taken the cube
            c.events += 1
            yield hold, self, robot["return_s"]
            c.events += 1

        def run(self):
            c, sim, robot = self.cell, self.sim, self.cell.sc["robot"]
            for step in self.deliver():
                yield step
            while not c.done:
                d = c.decide(sim.now())
                if d == "deliver":
                    for step in self.deliver():
                        yield step
                elif d == "secondary":
                    yield hold, self, robot["secondary_chunk_s"]
                    c.events += 1
                else:
                    c.robot_waiting_free = True
                    since = sim.now()
                    yield hold, self, max(0.0, d - sim.now())
                    c.events += 1
                    c.robot_waiting_free = False
                    c.robot_wait += sim.now() - since
                    if self.interrupted():
                        self.interruptReset()

    def run_round(sc, model, cubes):
        cell = Cell(sc, model, cubes)
        sim = Simulation()
        sim.initialize()
        human, robot = Human(sim, cell), Robot(sim, cell)
        human.robot, robot.human = robot, human
        sim.activate(human, human.run())
        sim.activate(robot, robot.run())
        sim.simulate(until=1e9)
        return cell.result(sim.now())

    return run_round, getattr(SimPy, "__version__", "2.x")


def simpy4(path=None):
    """SimPy 4's API: processes are generators over an Environment, waits are yields of events,
    a free robot is woken by Process.interrupt."""
    path = path or os.environ.get("HRCSIM_SIMPY4")
    if path:
        if not os.path.isfile(os.path.join(path, "simpy", "__init__.py")):
            raise SimPyMissing(f"no SimPy 4 in {path} (expected {path}/simpy/__init__.py)")
        sys.path.insert(0, path)
    try:
        simpy = importlib.import_module("simpy")
    except ImportError:
        raise SimPyMissing("SimPy 4 is not installed (Debian does not package it): "
                           "--simpy4-path DIR or HRCSIM_SIMPY4=DIR names its folder")
    version = getattr(simpy, "__version__", "4.x")
    if not str(version).startswith("4"):
        raise SimPyMissing(f"the simpy found is version {version}, not 4")

    def human(env, c, wake):
        sc = c.sc
        f = sc["human"]["pick_fraction"]
        take, attach = sc["human"]["take_s"], sc["human"]["attach_s"]
        for cycle in range(1, c.cycles + 1):
            if not c.robot_at_handover:
                c.human_waiting = True
                since = env.now
                wake["human"] = env.event()
                yield wake["human"]
                c.events += 1
                c.human_idle += env.now - since
            c.cycle_begins(cycle, env.now)
            yield env.timeout(take)
            c.events += 1
            c.robot_at_handover = False
            wake["robot_taken"].succeed()  # the robot leaves the handover point
            yield env.timeout(attach)
            c.events += 1
            if c.model == "adaptive":
                c.predict(env.now, 0)
            for n in range(1, c.per_cycle + 1):
                d = c.cube_time(cycle, n)
                yield env.timeout(f * d)
                c.events += 1
                if c.picked(cycle, n):
                    wake["robot"].interrupt()
                yield env.timeout((1 - f) * d)
                c.events += 1
                if c.placed(n, d, env.now):
                    wake["robot"].interrupt()
        c.done = True

    def robot(env, c, wake):
        r = c.sc["robot"]

        def deliver():
            c.deliveries += 1
            yield env.timeout(r["deliver_s"])
            c.events += 1
            c.robot_at_handover = True
            c.arrival = env.now
            wake["robot_taken"] = env.event()
            if c.human_waiting:
                wake["human"].succeed()
            yield wake["robot_taken"]  # until the human has taken the cube
            c.events += 1
            yield env.timeout(r["return_s"])
            c.events += 1

        yield from deliver()
        while not c.done:
            d = c.decide(env.now)
            if d == "deliver":
                yield from deliver()
            elif d == "secondary":
                yield env.timeout(r["secondary_chunk_s"])
                c.events += 1
            else:
                c.robot_waiting_free = True
                since = env.now
                try:
                    yield env.timeout(max(0.0, d - env.now))
                except simpy.Interrupt:
                    pass
                c.events += 1
                c.robot_waiting_free = False
                c.robot_wait += env.now - since

    def run_round(sc, model, cubes):
        cell = Cell(sc, model, cubes)
        env = simpy.Environment()
        wake = {}
        h = env.process(human(env, cell, wake))
        wake["robot"] = env.process(robot(env, cell, wake))
        env.run(until=h)
        return cell.result(env.now)

    return run_round, version


def backend(version, simpy4_path=None):
    """(run_round(sc, model, cubes) -> the round's measures, SimPy's version string)."""
    return simpy2() if version == 2 else simpy4(simpy4_path)


def draw_cubes(sc, rng, speed):
    pop = sc["population"]
    sigma = math.sqrt(math.log1p(pop["cube_cv"] ** 2))
    n = sc["task"]["cycles"] * sc["task"]["cubes_per_cycle"]
    return [speed * pop["cube_median_s"] * math.exp(rng.gauss(0, sigma)) for _ in range(n)]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--simpy", type=int, choices=[2, 4], default=2)
    parser.add_argument("--simpy4-path", help="folder holding SimPy 4's simpy/ package")
    parser.add_argument("--subjects", type=int, default=80)
    parser.add_argument("--replications", type=int, default=1)
    parser.add_argument("--scenario", default=os.path.join(ROOT, "scenarios", "paper.json"))
    args = parser.parse_args()
    try:
        run_round, version = backend(args.simpy, args.simpy4_path)
    except SimPyMissing as e:
        print(json.dumps({"skipped": str(e)}))
        return
    sc = load_scenario(args.scenario)
    rng = random.Random(20161)
    models = sc["study"].get("models", ["timing", "sensor", "adaptive"])
    events = rounds = 0
    start = time.perf_counter()
    for _ in range(args.replications):
        for _subject in range(args.subjects):
            speed = math.exp(rng.gauss(0, math.sqrt(math.log1p(sc["population"]["subject_cv"] ** 2))))
            order = models[:]
            rng.shuffle(order)
            for model in order:
                events += run_round(sc, model, draw_cubes(sc, rng, speed))["events"]
                rounds += 1
    seconds = time.perf_counter() - start
    print(json.dumps({"events_per_s": events / seconds, "events": events, "seconds": seconds,
                      "rounds": rounds, "version": version, "api": args.simpy}))


if __name__ == "__main__":
    main()
