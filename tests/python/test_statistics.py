"""analyze(), replicate() and srange against the CLI and an independent implementation (SciPy)."""
import json
import math

import numpy as np
import pandas as pd
import pytest

import hrcsim


def test_analyze_equals_analyze_json(cli, tmp_path):
    path = tmp_path / "own.csv"
    cli("run", "--subjects", 12, "--out", path)
    expected = json.loads(cli("analyze", path, "--json").stdout)
    ours = hrcsim.analyze(pd.read_csv(path, float_precision="round_trip"))
    assert ours["file"] == "<DataFrame>"
    expected["file"] = ours["file"]
    assert ours == expected


def test_analyze_options_match_the_cli(cli, tmp_path):
    path = tmp_path / "own.csv"
    cli("run", "--subjects", 9, "--out", path)
    expected = json.loads(cli("analyze", path, "--json", "--design", "oneway", "--measure", "total_idle",
                              "--alpha", "0.01", "--conf", "0.9").stdout)
    ours = hrcsim.analyze(pd.read_csv(path, float_precision="round_trip"), measures=["total_idle"], design="oneway", alpha=0.01, conf=0.9)
    expected["file"] = ours["file"]
    assert ours == expected


def test_analysis_frames():
    result = hrcsim.analyze(hrcsim.run(subjects=10), measures=["assembly_time"])
    tukey = result.tukey_frame("assembly_time")
    pairs = result["measures"]["assembly_time"]["tukey"]["pairs"]
    assert list(tukey[["a", "b"]].itertuples(index=False, name=None)) == [(p["a"], p["b"]) for p in pairs]
    assert {frozenset(p) for p in tukey[["a", "b"]].itertuples(index=False, name=None)} == {
        frozenset(("timing", "sensor")), frozenset(("timing", "adaptive")), frozenset(("sensor", "adaptive"))}
    assert tukey["p_adj"].tolist() == [p["p_adj"] for p in pairs]
    assert tukey["p_adj"].between(0, 1).all()
    anova = result.anova_frame("assembly_time")
    assert anova["source"].tolist() in (["treatment", "block", "residual"], ["treatment", "residual"])
    assert np.isnan(anova["F"].iloc[-1])
    with pytest.raises(KeyError, match="analysed measures"):
        result.tukey_frame("nope")


def test_within_subject_checks_and_pairwise_frame(cli, tmp_path):
    path = tmp_path / "own.csv"
    cli("run", "--subjects", 15, "--out", path)
    df = pd.read_csv(path, float_precision="round_trip")
    expected = json.loads(cli("analyze", path, "--json", "--measure", "total_idle", "--correction", "hf").stdout)
    ours = hrcsim.analyze(df, measures=["total_idle"], correction="hf")
    expected["file"] = ours["file"]
    assert ours == expected
    assert ours["measures"]["total_idle"]["rm_anova"]["correction"] == "hf"
    pairs = ours.pairwise_frame("total_idle")
    assert list(pairs.columns[:3]) == ["a", "b", "mean_diff"]
    tukey = ours.tukey_frame("total_idle")
    assert list(pairs[["a", "b"]].itertuples(index=False, name=None)) == list(tukey[["a", "b"]].itertuples(index=False, name=None))
    # The paired t statistic is mean / (sd / sqrt n) of the per-subject differences.
    wide = df.pivot(index="subject", columns="model", values="total_idle")
    d = wide[pairs["a"][0]] - wide[pairs["b"][0]]
    assert pairs["t"][0] == pytest.approx(d.mean() / (d.std() / math.sqrt(len(d))), rel=1e-12)
    with pytest.raises(hrcsim.InputError, match="^correction: "):
        hrcsim.analyze(df, correction="greenhouse")


def test_analyze_real_data_options_match_the_cli(cli):
    import pathlib
    root = pathlib.Path(__file__).resolve().parents[2]
    trials = root / "tests" / "data" / "analyze" / "repeated_trials.csv"
    expected = json.loads(cli("analyze", trials, "--json", "--aggregate", "median", "--levels", "b,a").stdout)
    ours = hrcsim.analyze(pd.read_csv(trials), aggregate="median", levels=["b", "a"])
    expected["file"] = ours["file"]
    assert ours == expected
    # A frame without a subject column is a between-subject design.
    between = hrcsim.analyze(pd.DataFrame({"model": ["a"] * 3 + ["b"] * 3, "y": [1.0, 2.0, 3.0, 2.0, 4.0, 5.0]}))
    assert between["measures"]["y"]["design"] == "oneway"
    assert any("each row is its own subject" in n for n in between["notes"])


def test_replicate_equals_replicate_json(cli):
    # As the CLI: the shipped scenario's one study with the shipped posterior's probabilities.
    default = hrcsim.replicate()
    assert default == json.loads(cli("replicate", "--json").stdout)
    assert "posterior_probability" in default["claims"][0]
    point = hrcsim.replicate(point=True, seed=7)
    assert point == json.loads(cli("replicate", "--json", "--point", "--seed", 7).stdout)
    assert "posterior" not in point and "posterior_probability" not in point["claims"][0]
    with pytest.raises(hrcsim.InputError, match="point goes with one replication"):
        hrcsim.replicate(seeds=3, point=True)


def test_seed_study_equals_the_cli_and_any_thread_count(cli):
    expected = json.loads(cli("replicate", "--seeds", 6, "--json").stdout)
    one = hrcsim.replicate(seeds=6, threads=1)
    assert one == expected
    assert hrcsim.replicate(seeds=6, threads=2) == one
    frame = one.claims_frame
    assert {"claim", "fraction_reproduced"} <= set(frame.columns) and len(frame) == len(one["claims"])


def test_srange_vectorised_equals_scalar_calls():
    q = np.array([[0.5, 2.0, 3.5], [4.0, 6.0, 10.0]])
    k = np.array([3, 10, 50])
    df = np.array([[5.0], [math.inf]])
    vector = hrcsim.srange.cdf(q, k, df)
    assert vector.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            assert vector[i, j] == hrcsim.srange.cdf(float(q[i, j]), int(k[j]), float(df[i, 0]))
            assert hrcsim.srange.sf(q, k, df)[i, j] == hrcsim.srange.sf(float(q[i, j]), int(k[j]), float(df[i, 0]))
    p = hrcsim.srange.ppf([0.05, 0.5, 0.95], 4, 20)
    assert np.allclose(hrcsim.srange.cdf(p, 4, 20), [0.05, 0.5, 0.95], rtol=0, atol=1e-12)
    assert isinstance(hrcsim.srange.ppf(0.95, 3, 10), float)


def test_srange_outside_the_domain_is_nan_like_scipy():
    out = hrcsim.srange.cdf([1.0, 1.0, math.nan, 1.0, 1.0], [1, 3, 3, math.inf, 3], [10, -1, 10, 10, 10])
    assert np.isnan(out[:4]).all() and 0 < out[4] < 1
    assert math.isnan(hrcsim.srange.ppf(1.5, 3, 10))
    assert math.isnan(hrcsim.srange.sf(1.0, math.inf, 10))  # an infinite k: NaN, not an internal error


def test_srange_agrees_with_scipy_where_scipy_is_reliable():
    scipy_stats = pytest.importorskip("scipy.stats")
    for k in (2, 3, 5, 10):
        for df in (5, 10, 30, 120):
            for q in (1.0, 2.5, 4.0):
                ours = hrcsim.srange.cdf(q, k, df)
                theirs = scipy_stats.studentized_range.cdf(q, k, df)
                assert abs(ours - theirs) < 1e-7, (q, k, df, ours, theirs)


REFERENCE = __import__("pathlib").Path(__file__).resolve().parents[2] / "data" / "reference" / "factorial"


def test_declared_design_equals_the_cli_and_afex(cli):
    csv = REFERENCE / "obk_mixed.csv"
    args = ["--subject", "id", "--within", "phase", "--between", "treatment", "--aggregate", "mean",
            "--measure", "value"]
    expected = json.loads(cli("analyze", csv, *args, "--json").stdout)
    ours = hrcsim.analyze(pd.read_csv(csv, float_precision="round_trip"), subject="id", within=["phase"],
                          between=["treatment"], aggregate="mean", measures=["value"])
    expected["file"] = ours["file"]
    assert ours == expected
    afex = json.loads((REFERENCE / "obk_mixed.expected.json").read_text())
    effects = ours.effects_frame("value").set_index("effect")
    for row in afex["anova"]:
        assert effects.loc[row["effect"], "F"] == pytest.approx(row["F"], rel=1e-9)
        assert effects.loc[row["effect"], "ges"] == pytest.approx(row["ges"], rel=1e-9)
    means = ours.emmeans_frame("value", "phase")
    assert list(means["phase"]) == ["fup", "post", "pre"]
    assert list(means["emmean"]) == pytest.approx([m["emmean"] for m in afex["emmeans"]["phase"]], rel=1e-9)
    assert len(ours.simple_effects_frame("value")) == 6


def test_factor_levels_keep_their_text_and_a_categorical_its_order():
    # A missing value makes pandas store the factor as float; its level 1 must stay "1".
    df = pd.DataFrame({"subject": ["a", "a", "b", "b", "c", "c", "d", "d"],
                       "dose": [1.0, 2.0, 1.0, 2.0, 1.0, 2.0, 1.0, None],
                       "y": [1.0, 2.0, 2.0, 3.5, 1.0, 3.0, 2.0, 9.0]})
    complete = df.iloc[:6]
    assert complete["dose"].dtype == float
    one = hrcsim.analyze(complete, treatment="dose", measures=["y"])
    assert [g["level"] for g in one["measures"]["y"]["groups"]] == ["1", "2"]
    # With d under one level only, --treatment could be misreading the design: refused.
    with pytest.raises(hrcsim.InputError, match="declare the design: within dose"):
        hrcsim.analyze(df, treatment="dose", measures=["y"], drop_incomplete=True)
    declared = hrcsim.analyze(df, within="dose", measures=["y"], drop_incomplete=True)
    assert list(declared.cells_frame("y")["dose"]) == ["1", "2"]
    df["dose"] = pd.Categorical(df["dose"].map({1.0: "low", 2.0: "high"}), ["low", "high"])
    ordered = hrcsim.analyze(df, within="dose", measures=["y"], drop_incomplete=True)
    assert list(ordered.cells_frame("y")["dose"]) == ["low", "high"]  # not R's sorted high, low
