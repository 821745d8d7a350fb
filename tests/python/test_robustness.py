"""Bad input raises hrcsim.InputError with the CLI's message in Python's words (parameters, not
options); nothing crashes the interpreter; the
GIL is released while the core works; a sweep equals the CLI's and stops cleanly on Ctrl-C."""
import hashlib
import io
import json
import math
import os
import signal
import threading
import time

import numpy as np
import pandas as pd
import pytest

import hrcsim


def test_input_error_is_a_value_error():
    assert issubclass(hrcsim.InputError, ValueError)


@pytest.mark.parametrize("override, option", [
    ({"timing.intervall": 60}, "timing.intervall=60"),
    ({"timing.interval": -5}, "timing.interval=-5"),
    ({"study.models": ["timing", "sensr"]}, 'study.models=["timing","sensr"]'),
])
def test_scenario_errors_carry_the_cli_message(cli, override, option):
    expected = cli.error("run", "--set", option)
    with pytest.raises(hrcsim.InputError) as e:
        hrcsim.run(hrcsim.Scenario(overrides=override))
    assert str(e.value) == hrcsim._python_words(expected)


def test_a_missing_scenario_file_has_the_cli_message(cli):
    expected = cli.error("run", "--scenario", "no/such.json")
    with pytest.raises(hrcsim.InputError) as e:
        hrcsim.load_scenario("no/such.json")
    assert str(e.value) == hrcsim._python_words(expected)


def test_analysis_errors_carry_the_cli_message(cli, tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text("subject,model,t\n1,a,1\n1,b,2\n2,a,3\n")
    expected = cli.error("analyze", path)
    with pytest.raises(hrcsim.InputError) as e:
        hrcsim.analyze(pd.read_csv(path, float_precision="round_trip"))
    assert str(e.value) == hrcsim._python_words(expected.replace(str(path), "<DataFrame>"))
    expected = cli.error("analyze", path, "--subject", "participant")
    with pytest.raises(hrcsim.InputError) as e:
        hrcsim.analyze(pd.read_csv(path, float_precision="round_trip"), subject="participant")
    assert str(e.value) == hrcsim._python_words(expected.replace(str(path), "<DataFrame>"))


def test_sweep_errors_carry_the_cli_message(cli):
    expected = cli.error("sweep", "--vary", "timing.intervall=40,50", "--reps", 1)
    with pytest.raises(hrcsim.InputError) as e:
        hrcsim.sweep({"timing.intervall": [40, 50]}, reps=1)
    assert str(e.value) == hrcsim._python_words(expected)


@pytest.mark.parametrize("cli_message, python_message", [
    ("--set timing.intervall: unknown key (did you mean 'timing.interval'?)",
     "overrides['timing.intervall']: unknown key (did you mean 'timing.interval'?)"),
    ("--set: timing.interval: expected a number > 0, got -5", "overrides['timing.interval']: expected a number > 0, got -5"),
    ("--vary timing.intervall: unknown scenario path", "vary['timing.intervall']: unknown scenario path"),
    ("--vary timing.interval=60.0:50.0: expected lower < upper", "vary['timing.interval'] = (60.0, 50.0): expected lower < upper"),
    ("--subjects: expected an integer in [1, 1000000], got 0", "subjects: expected an integer in [1, 1000000], got 0"),
    ("--posterior-draws: expected an integer", "posterior_draws: expected an integer"),
    ("--measure t: no column", "measures t: no column"),
    ("warning: --seed 50 sets the study's random seed; for 50 studies use --seeds 50",
     "warning: seed=50 sets the study's random seed; for 50 studies use seeds=50"),
    ("raise --samples or --reps", "raise samples or reps"),
    ("--subjects 1,10: expected whole numbers", "subjects=[1, 10]: expected whole numbers"),
    ("scenarios/paper.json: timing.interval: expected a number > 0", "scenarios/paper.json: timing.interval: expected a number > 0"),
])
def test_the_cli_message_in_python_words(cli_message, python_message):
    assert hrcsim._python_words(cli_message) == python_message
    assert str(hrcsim.InputError(cli_message)) == python_message


@pytest.mark.parametrize("call", [
    lambda: hrcsim.run(subjects="ten"),
    lambda: hrcsim.run(subjects=10**9),
    lambda: hrcsim.run(subjects=0),
    lambda: hrcsim.run(subjects=2.5),
    lambda: hrcsim.run(threads=10**6),
    lambda: hrcsim.run(threads=-1),
    lambda: hrcsim.run(seed=-3),
    lambda: hrcsim.run(tables=["rounds", "gantt"]),
    lambda: hrcsim.run(scenario=42),
    lambda: hrcsim.Scenario(overrides={"timing.interval": math.nan}),
    lambda: hrcsim.Scenario(overrides={"timing.interval": 1e400}),
    lambda: hrcsim.Scenario(overrides="timing.interval=60"),
    lambda: hrcsim.Scenario(overrides=[60]),
    lambda: hrcsim.analyze([1, 2, 3]),
    lambda: hrcsim.analyze(pd.DataFrame({"subject": [1], "model": ["a"], "t": [1.0]}), design="anova"),
    lambda: hrcsim.analyze(pd.DataFrame({"subject": [1], "model": ["a"], "t": [1.0]}), alpha=1.5),
    lambda: hrcsim.analyze(pd.DataFrame({"subject": [1, 1, 2, 2], "model": ["a", "b"] * 2,
                                         "t": [1.0, math.nan, 2.0, 3.0]})),
    lambda: hrcsim.replicate(seeds=0),
    lambda: hrcsim.replicate(seeds=10**7),
    lambda: hrcsim.replicate(targets=3),
    lambda: hrcsim.sweep({}, reps=1),
    lambda: hrcsim.sweep({"timing.interval": []}, reps=1),
    lambda: hrcsim.sweep({"timing.interval": [math.inf]}, reps=1),
    lambda: hrcsim.sweep({"timing.interval": [60]}, reps=0),
    lambda: hrcsim.sweep({"timing.interval": [60]}, reps=10**12),
    lambda: hrcsim.sweep({"timing.interval": [60]}, reps=1, alpha=0.9),
    lambda: hrcsim.sweep({"timing.interval": [60]}, reps=1, models=["timing", "robot"]),
    lambda: hrcsim.sweep({"timing.interval": [60]}, reps=1, progress="yes"),
    lambda: hrcsim.srange.cdf("three", 3, 10),
    lambda: hrcsim.srange.cdf([1, 2], [3, 4, 5], 10),
])
def test_bad_input_raises_input_error_in_python_words(call):
    with pytest.raises(hrcsim.InputError) as e:
        call()
    assert str(e.value) and "--" not in str(e.value), "a CLI option in a Python message: " + str(e.value)


def test_gil_is_released_while_the_core_works():
    ticks = 0
    running = True

    def count():
        nonlocal ticks
        while running:
            ticks += 1
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        # Studies until 0.2 s have passed: long enough to measure on any machine (one study took
        # 50 ms on a fast day and failed a fixed 50 ms bound).
        start_ticks, start = ticks, time.perf_counter()
        while time.perf_counter() - start < 0.2:
            hrcsim.run(subjects=3000, threads=1)
        elapsed = time.perf_counter() - start
        during = ticks - start_ticks
    finally:
        running = False
        counter.join()
    # With the GIL held the counter would advance only between the calls (a tick or two each);
    # released, it ticks about once a millisecond throughout.
    assert during > 0.2 * elapsed / 0.001, (during, elapsed)


def test_sweep_equals_the_cli_csv(cli):
    expected = pd.read_csv(io.StringIO(cli("sweep", "--vary", "timing.interval=60:80:10", "--vary",
                                           "population.cube_cv=0.5,0.7", "--reps", 3, "--quiet").stdout),
                           float_precision="round_trip", comment="#")
    calls = []
    ours = hrcsim.sweep({"timing.interval": np.arange(60, 81, 10), "population.cube_cv": [0.5, 0.7]},
                        reps=3, progress=lambda done, total: calls.append((done, total)))
    pd.testing.assert_frame_equal(ours, expected)
    assert calls and calls[-1] == (18, 18)
    assert all(a[0] <= b[0] for a, b in zip(calls, calls[1:]))


def test_sweep_of_words_and_a_model_subset_equals_the_cli(cli):
    expected = pd.read_csv(io.StringIO(cli("sweep", "--vary", "timing.anchor=task_start,handover", "--reps", 2,
                                           "--models", "timing,adaptive", "--threads", 1, "--quiet").stdout),
                           float_precision="round_trip", comment="#")
    ours = hrcsim.sweep({"timing.anchor": ["task_start", "handover"]}, reps=2, models=["timing", "adaptive"],
                        threads=2)
    pd.testing.assert_frame_equal(ours, expected)


def test_sweep_columns_have_the_types_read_csv_gives_the_cli_csv(cli):
    """The frame comes from the library's typed columns, not CSV text: an integer axis is int64,
    an axis with a decimal label float64, words object, as pandas reads the CLI's CSV."""
    args = ["--vary", "sensor.trigger_pick=10,12", "--vary", "timing.interval=60,60.5", "--reps", 2,
            "--subjects", 6, "--point", "--quiet"]
    expected = pd.read_csv(io.StringIO(cli("sweep", *args).stdout), float_precision="round_trip", comment="#")
    ours = hrcsim.sweep({"sensor.trigger_pick": [10, 12], "timing.interval": [60, 60.5]}, reps=2, subjects=6,
                        point=True)
    pd.testing.assert_frame_equal(ours, expected)
    assert ours["sensor.trigger_pick"].dtype == np.int64 and ours["timing.interval"].dtype == np.float64
    assert ours["significant_share"].isna().sum() == (ours["kind"] == "model").sum()


def test_sweep_answers_over_the_shipped_posterior_unless_point():
    over = hrcsim.sweep({"timing.interval": [60, 80]}, reps=2, subjects=12)
    assert over.attrs["posterior"]["file"].endswith("data/posterior/particles.csv")
    assert over.attrs["posterior"]["converged"] is True
    assert {"q05", "q95", "prob_less"} <= set(over.columns)
    at_point = hrcsim.sweep({"timing.interval": [60, 80]}, reps=2, subjects=12, point=True)
    assert "posterior" not in at_point.attrs
    assert at_point.attrs["point"].startswith("Monte Carlo precision at one parameter point")
    assert "q05" not in at_point.columns


def test_sweep_over_a_posterior_equals_the_cli_and_gains_its_columns(cli, tmp_path):
    particles = tmp_path / "particles.csv"
    particles.write_text("human.proximity_slowdown,robot.deliver_s,weight,distance\n"
                         "0.2,3,0.25,1\n0.6,8,0.75,2\n")
    # Two particles are no converged posterior: refused unless allowed, as by the CLI.
    with pytest.raises(hrcsim.InputError, match="the posterior did not converge .*allow_unconverged"):
        hrcsim.sweep({"timing.interval": [60, 80]}, reps=3, subjects=12, posterior=particles)
    expected = pd.read_csv(io.StringIO(cli("sweep", "--vary", "timing.interval=60,80", "--reps", 3, "--subjects", 12,
                                           "--posterior", particles, "--allow-unconverged", "--quiet").stdout),
                           float_precision="round_trip", comment="#")
    ours = hrcsim.sweep({"timing.interval": [60, 80]}, reps=3, subjects=12, posterior=particles,
                        allow_unconverged=True)
    pd.testing.assert_frame_equal(ours, expected)
    # What the draws rest on travels with the frame.
    provenance = ours.attrs["posterior"]
    assert provenance["file"] == str(particles)
    assert provenance["sha256"] == hashlib.sha256(particles.read_bytes()).hexdigest()
    assert provenance["converged"] is False and provenance["particles"] == 2
    assert provenance["draws"] == 3
    assert list(ours.columns[-3:]) == ["q05", "q95", "prob_less"]
    comparisons = ours[ours.kind == "comparison"]
    assert comparisons.prob_less.between(0, 1).all()
    assert ours[ours.kind == "model"].prob_less.isna().all()
    assert (ours.q05 <= ours.q95).all()
    with pytest.raises(hrcsim.InputError, match="'distance' is missing"):
        bad = tmp_path / "bad.csv"
        bad.write_text("human.proximity_slowdown,weight\n0.5,1\n")
        hrcsim.sweep({"timing.interval": [60]}, reps=1, posterior=bad)


def test_sensitivity_equals_the_cli_and_checks_on_ishigami(cli):
    expected = pd.read_csv(io.StringIO(cli("sensitivity", "--vary", "human.proximity_slowdown=0.4:0.7", "--vary",
                                           "sensor.trigger_pick=10:16", "--samples", 8, "--subjects", 6,
                                           "--bootstrap", 20, "--quiet").stdout),
                           float_precision="round_trip")
    calls = []
    ours = hrcsim.sensitivity({"human.proximity_slowdown": (0.4, 0.7), "sensor.trigger_pick": (10, 16)},
                              samples=8, subjects=6, bootstrap=20, progress=lambda d, t: calls.append((d, t)))
    pd.testing.assert_frame_equal(ours, expected)
    assert calls and calls[-1][0] == calls[-1][1]
    ish = hrcsim.sensitivity(function="ishigami", samples=4096, bootstrap=0)
    assert list(ish.input) == ["x1", "x2", "x3"]
    assert np.allclose(ish.ST, [0.5576, 0.4424, 0.2437], atol=0.03)
    with pytest.raises(hrcsim.InputError, match="power of two"):
        hrcsim.sensitivity(function="ishigami", samples=1000)
    with pytest.raises(hrcsim.InputError, match="expected a pair"):
        hrcsim.sensitivity({"robot.deliver_s": 3})


def test_sweep_stops_cleanly_on_keyboard_interrupt():
    # Python's own SIGINT handler, whatever the suite inherited: a shell's background job starts
    # with SIGINT ignored, and Python then never installs the handler that raises KeyboardInterrupt.
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            hrcsim.sweep({"timing.interval": np.arange(40, 121, 1)}, reps=200, threads=1)
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
    assert time.perf_counter() - start < 5
    # The interpreter and the module still work.
    assert len(hrcsim.run(subjects=1)) == 3


def test_an_exception_in_progress_stops_the_sweep():
    def progress(done, total):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        hrcsim.sweep({"timing.interval": np.arange(40, 121, 1)}, reps=50, threads=1, progress=progress)


def test_a_file_without_include_layers_over_the_calibrated_scenario(tmp_path):
    layer = tmp_path / "layer.json"
    layer.write_text('{"timing": {"interval": 60}}')
    layered = hrcsim.Scenario(str(layer))
    paper = hrcsim.Scenario()
    assert layered.base.startswith("paper")
    assert layered["timing.interval"] == 60
    assert layered["population.cube_median_s"] == paper["population.cube_median_s"]
    none = tmp_path / "none.json"
    none.write_text('{"base": "none"}')
    assert hrcsim.Scenario(str(none)).base.startswith("none")
    assert hrcsim.Scenario(str(none))["population.cube_median_s"] == 2.7


def test_shapley_equals_the_cli_and_the_closed_form(cli, tmp_path):
    expected = pd.read_csv(io.StringIO(cli("sensitivity", "--method", "shapley", "--function", "correlated-linear",
                                           "--rho", 0.3, "--samples", 20000, "--bootstrap", 50).stdout),
                           float_precision="round_trip")
    ours = hrcsim.sensitivity(method="shapley", function="correlated-linear", rho=0.3, samples=20000, bootstrap=50)
    pd.testing.assert_frame_equal(ours, expected)
    rho = 0.3
    variance = 14 + 4 * rho
    exact = [(2 + 4 * rho + 3 * rho ** 2) / 2 / variance, (8 + 4 * rho - 3 * rho ** 2) / 2 / variance, 9 / variance]
    assert np.allclose(ours.shapley, exact, atol=0.02)
    assert ours.reliable.all()
    # Over a posterior that did not converge: refused unless allowed.
    particles = tmp_path / "particles.csv"
    particles.write_text("human.proximity_slowdown,sensor.trigger_pick,weight,distance\n0.2,10,0.5,1\n0.6,14,0.5,2\n")
    with pytest.raises(hrcsim.InputError, match="the posterior did not converge"):
        hrcsim.sensitivity(method="shapley", posterior=particles, samples=100, subjects=4)


def test_a_scenario_files_own_seed_is_kept_as_by_the_cli(cli, tmp_path, repo):
    own = tmp_path / "own_seed.json"
    own.write_text('{"include": "%s", "study": {"seed": 7, "subjects": 6}}' % (repo / "scenarios" / "paper.json"))
    expected = pd.read_csv(io.StringIO(cli("run", "--scenario", own).stdout), float_precision="round_trip")
    ours = hrcsim.run(scenario=str(own))
    assert ours["assembly_time"].tolist() == expected["assembly_time"].tolist()
    other = hrcsim.run(scenario=str(own), seed=20161)
    assert other["assembly_time"].tolist() != expected["assembly_time"].tolist()
    # The CLI's seed range: up to 2^64 - 1.
    assert len(hrcsim.run(scenario=str(own), seed=2**64 - 1)) == 18


def test_plan_equals_the_cli_and_the_closed_form(cli):
    import json as json_module
    expected = json_module.loads(cli("plan", "--subjects", "12,24", "--reps", 6, "--point", "--json").stdout)
    ours = hrcsim.plan([12, 24], reps=6, point=True)
    # JSON's null (a claim without a percentage) is NaN in the frame's float column.
    nan_as_null = [{k: (None if isinstance(v, float) and v != v else v) for k, v in row.items()}
                   for row in ours.to_dict("records")]
    assert nan_as_null == expected["rows"]
    assert ours["ci_half_width_pp"].dtype == float
    assert ours.attrs["n_for"] == expected["n_for"]
    assert ours.attrs["posterior"] is None
    power = hrcsim.plan("10:40:10", reps=20000, function="paired-t", effect=0.5, sd=1, alpha=0.05)
    exact = [0.2928285673, 0.5644828967, 0.7539627250, 0.8693979112]  # R's power.t.test
    for p, q in zip(power["probability"], exact):
        assert abs(p - q) < 4 * (q * (1 - q) / 20000) ** 0.5
    with pytest.raises(hrcsim.InputError, match="expected whole numbers of subjects"):
        hrcsim.plan("1,10", reps=2)
    # A list is checked by the same library rule as the CLI's text, with the CLI's message.
    assert cli.error("plan", "--subjects", "1,10", "--reps", 2) == "--subjects 1,10: expected whole numbers of subjects in [2, 1000000], got 1"
    with pytest.raises(hrcsim.InputError) as raised:
        hrcsim.plan([1, 10], reps=2)
    assert str(raised.value) == "subjects=[1, 10]: expected whole numbers of subjects in [2, 1000000], got 1"


@pytest.mark.parametrize("call, key", [
    (lambda v: hrcsim.run(subjects=2, threads=v), "threads"),
    (lambda v: hrcsim.run(subjects=v), "subjects"),
    (lambda v: hrcsim.replicate(seeds=v), "replicate.seeds"),
    (lambda v: hrcsim.replicate(posterior_draws=v), "replicate.posterior_draws"),
    (lambda v: hrcsim.sweep({"timing.interval": [60]}, reps=v), "sweep.reps"),
    (lambda v: hrcsim.plan([10], reps=v), "sweep.reps"),
    (lambda v: hrcsim.sensitivity(method="morris", trajectories=v), "sensitivity.trajectories"),
    (lambda v: hrcsim.sensitivity(reps=v), "sensitivity.reps"),
    (lambda v: hrcsim.sensitivity(bootstrap=v), "sensitivity.bootstrap"),
    (lambda v: hrcsim.sensitivity(samples=v), "sensitivity.sobol_samples"),
    (lambda v: hrcsim.sensitivity(method="shapley", function="correlated-linear", samples=v),
     "sensitivity.shapley_samples"),
    (lambda v: hrcsim.sensitivity(method="morris", levels=v), "sensitivity.levels"),
])
def test_the_limits_are_the_librarys(call, key):
    """The package's argument ranges are lab/limits.hpp's rows (the CLI's and the library's)."""
    option, lo, hi = hrcsim._LIMITS[key]
    for outside in (lo - 1, hi + 1):
        with pytest.raises(hrcsim.InputError) as e:
            call(outside)
        assert str(e.value) == f"{option.replace('-', '_')}: expected an integer in [{lo}, {hi}], got {outside}"


# Where each word row of lab/limits.hpp is a parameter of this package: function, parameter, key.
# The rows of options the package does not have (--sep and --decimal read a CSV file) are listed
# apart, so a new row that the package neither checks nor excuses fails the test below.
_CHOICE_PARAMETERS = [
    (hrcsim.analyze, "design", "analyze.design"),
    (hrcsim.analyze, "correction", "analyze.correction"),
    (hrcsim.analyze, "aggregate", "analyze.aggregate"),
    (hrcsim.plan, "analysis", "plan.analysis"),
    (hrcsim.plan, "function", "plan.function"),
    (hrcsim.sensitivity, "method", "sensitivity.method"),
    (hrcsim.sensitivity, "function", "sensitivity.function"),
    (hrcsim.run, "tables", "run.tables"),
]
_CLI_ONLY_CHOICES = {"analyze.sep", "analyze.decimal"}


def _documented_choices(function, parameter):
    """The {"a", "b"} set on the numpy-style docstring line 'parameter : {...}'."""
    import inspect
    import re
    doc = inspect.getdoc(function)
    line = re.search(rf"^{parameter} : \{{([^}}]*)\}}", doc, re.MULTILINE)
    assert line, f"{function.__name__}'s docstring has no '{parameter} : {{...}}' line"
    return [w.strip().strip('"') for w in line[1].split(",")]


def test_the_choices_are_the_librarys():
    """Each word parameter's docstring set, default and refusal are lab/limits.hpp's row."""
    import inspect
    assert {key for _, _, key in _CHOICE_PARAMETERS} | _CLI_ONLY_CHOICES == set(hrcsim._CHOICES)
    frame = pd.DataFrame({"subject": [1, 1, 2, 2], "model": ["a", "b", "a", "b"], "y": [1.0, 2.0, 3.0, 5.0]})
    calls = {
        "analyze": lambda name, v: hrcsim.analyze(frame, **{name: v}),
        "plan": lambda name, v: hrcsim.plan([10], reps=2, **{name: v}),
        "sensitivity": lambda name, v: hrcsim.sensitivity(samples=4, reps=1, bootstrap=0, **{name: v}),
        "run": lambda name, v: hrcsim.run(subjects=1, **{name: v}),
    }
    for function, parameter, key in _CHOICE_PARAMETERS:
        option, choices, _ = hrcsim._CHOICES[key]
        assert _documented_choices(function, parameter) == choices, key
        default = inspect.signature(function).parameters[parameter].default
        assert default is None or default in choices or default == (choices[0],), key
        with pytest.raises(hrcsim.InputError) as e:
            calls[function.__name__](parameter, "bogus")
        listed = ", ".join(choices[:-1]) + " or " + choices[-1] if len(choices) > 1 else choices[0]
        assert str(e.value) == f"{parameter}: expected {listed}, got 'bogus'", key
