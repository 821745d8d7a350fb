"""run() against the CLI's CSV files, bit for bit on every value."""
import numpy as np
import pandas as pd
import pytest

import hrcsim


def assert_same_frame(ours: pd.DataFrame, csv: pd.DataFrame):
    assert list(ours.columns) == list(csv.columns)
    assert len(ours) == len(csv)
    for column in csv.columns:
        a, b = ours[column], csv[column]
        if isinstance(a.dtype, pd.CategoricalDtype):
            a = a.astype(object)
        if a.dtype == object or b.dtype == object:
            assert a.astype(str).tolist() == b.astype(str).tolist(), column
        else:
            assert a.dtype == b.dtype, column
            # Bit for bit: the same doubles, NaN where the CSV has NA.
            assert np.array_equal(a.to_numpy(), b.to_numpy(), equal_nan=True), column
            if a.dtype.kind == "f":
                assert np.array_equal(a.to_numpy().view(np.int64), b.to_numpy().view(np.int64)), column


def test_run_equals_the_cli_csv(cli, tmp_path):
    files = {name: tmp_path / f"{name}.csv" for name in ("rounds", "cycles", "trace", "timeline")}
    cli("run", "--subjects", 4, "--out", files["rounds"], "--cycles-out", files["cycles"],
        "--trace-out", files["trace"], "--timeline-out", files["timeline"])
    ours = hrcsim.run(subjects=4, tables=list(files))
    for name, path in files.items():
        assert_same_frame(ours[name], pd.read_csv(path, float_precision="round_trip"))


def test_default_study_equals_cli_stdout(cli, tmp_path):
    path = tmp_path / "r.csv"
    path.write_text(cli("run").stdout)
    rounds = hrcsim.run()
    assert_same_frame(rounds, pd.read_csv(path, float_precision="round_trip"))
    assert len(rounds) == 240


def test_dtypes_a_pandas_user_expects():
    tables = hrcsim.run(subjects=2, tables=["rounds", "cycles", "trace"])
    rounds = tables["rounds"]
    assert isinstance(rounds["model"].dtype, pd.CategoricalDtype)
    assert list(rounds["model"].cat.categories) == ["timing", "sensor", "adaptive"]
    assert rounds["subject"].dtype == np.int64 and rounds["secondary_chunks"].dtype == np.int64
    assert isinstance(tables["trace"]["actor"].dtype, pd.CategoricalDtype)
    # Timing and Sensor cycles have no Adaptive weights: NA in the CSV, NaN here.
    cycles = tables["cycles"]
    assert cycles.loc[cycles["model"] == "timing", "alpha"].isna().all()
    assert cycles.loc[cycles["model"] == "adaptive", "alpha"].notna().all()


@pytest.mark.parametrize("threads", [1, 2, 5])
def test_same_tables_for_any_thread_count(threads):
    one = hrcsim.run(subjects=7, tables=["rounds", "timeline"], threads=1)
    many = hrcsim.run(subjects=7, tables=["rounds", "timeline"], threads=threads)
    for name in one:
        pd.testing.assert_frame_equal(one[name], many[name])


def test_one_table_by_name_is_a_frame():
    assert isinstance(hrcsim.run(subjects=1, tables="cycles"), pd.DataFrame)


def test_scenario_overrides_reach_the_simulation():
    base = hrcsim.load_scenario()
    slow = base.with_overrides({"timing.interval": 90})
    assert base["timing.interval"] == 70 and slow["timing.interval"] == 90
    assert slow.overrides == ["timing.interval=90"]
    assert "timing" in slow and isinstance(slow.to_dict()["robot"], dict)
    a = hrcsim.run(base, subjects=3)
    b = hrcsim.run(slow, subjects=3)
    timing = a["model"] == "timing"
    assert (b.loc[timing, "assembly_time"].to_numpy() > a.loc[timing, "assembly_time"].to_numpy()).all()
    sensor = a["model"] == "sensor"
    assert np.array_equal(a.loc[sensor, "assembly_time"], b.loc[sensor, "assembly_time"])
