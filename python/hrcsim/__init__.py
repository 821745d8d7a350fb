"""hrcsim: discrete-event simulation and statistics for human-robot collaboration studies.

The same library core as the ``hrcsim`` command line, with pandas DataFrames as results.

Examples
--------
>>> import hrcsim
>>> rounds = hrcsim.run(subjects=10)                      # one row per subject-round
>>> rounds.groupby("model", observed=True)["assembly_time"].mean()
>>> result = hrcsim.analyze(rounds, subject="subject", treatment="model")
>>> result.tukey_frame("total_idle")
>>> hrcsim.replicate()["claims"]                          # the paper-vs-simulation table
>>> hrcsim.sweep(vary={"timing.interval": range(40, 121, 10)}, reps=5)
>>> hrcsim.srange.ppf(0.95, 3, [10, 20, 1e6])             # Tukey critical values
"""

from __future__ import annotations

import json
import math
import numbers
import os
import re
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np
import pandas as pd

from . import _hrcsim

__all__ = [
    "InputError",
    "Scenario",
    "AnalysisResult",
    "Replication",
    "load_scenario",
    "run",
    "analyze",
    "replicate",
    "sweep",
    "sensitivity",
    "plan",
    "srange",
]

__version__ = "0.1.0"


# The CLI options whose parameter here has another name; every other option --x-y is x_y.
_PARAMETER_OF_OPTION = {"set": "overrides", "measure": "measures"}
# --set KEY[=VALUE] or --vary KEY[=VALUE] (with or without a colon after the option), VALUE ending
# where the message goes on (": ") or ends.
_KEYED_OPTION = re.compile(r"--(set|vary):? ([A-Za-z_][\w.\[\]]*)(?:=(.*?))?(?=: |$| )")
# --x-y, and a number or a list of numbers right after it (--seeds 50, --subjects 1,10).
_OPTION = re.compile(r"(?<![\w-])--([a-z][a-z0-9-]*)(?: (-?\d[\w.+-]*(?:,-?\d[\w.+-]*)*))?")


def _keyed_option(m: re.Match) -> str:
    name, key, value = _PARAMETER_OF_OPTION.get(m[1], m[1]), m[2], m[3]
    text = f"{name}[{key!r}]"
    if value is None:
        return text
    if m[1] == "vary" and value.count(":") == 1:
        return text + " = ({}, {})".format(*value.split(":"))
    if m[1] == "vary" and "," in value:
        return text + " = [" + ", ".join(value.split(",")) + "]"
    return f"{text} = {value}"


def _option(m: re.Match) -> str:
    name = _PARAMETER_OF_OPTION.get(m[1], m[1].replace("-", "_"))
    if m[2] is None:
        return name
    return f"{name}=[{', '.join(m[2].split(','))}]" if "," in m[2] else f"{name}={m[2]}"


def _python_words(message: str) -> str:
    """The core's one-line message (the CLI's) with its options named as this module's
    parameters: ``--set timing.x: unknown key`` is ``overrides['timing.x']: unknown key``,
    ``--subjects: expected ...`` is ``subjects: expected ...``, ``use --seeds 50`` is
    ``use seeds=50``."""
    return _OPTION.sub(_option, _KEYED_OPTION.sub(_keyed_option, message))


class InputError(ValueError):
    """Bad input: a malformed or misspelt scenario, option or table, or a value out of range.

    The message is the one-line message the CLI prints for the same input (without its
    ``hrcsim:`` prefix), in this module's words: it names the file, field, line or parameter
    (``overrides['timing.intervall']``, ``subjects``, never a CLI option), and what was expected.
    """

    def __init__(self, message: Any = "", *args: Any) -> None:
        super().__init__(_python_words(str(message)), *args)


_hrcsim._set_input_error(InputError)


def _override_text(path: str, value: Any) -> str:
    """One ``key.path=value`` override, the value as JSON (as ``--set`` takes it)."""
    if not isinstance(path, str) or not path:
        raise InputError(f"overrides: expected a dotted key path, got {path!r}")
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, str):
        return f"{path}={json.dumps(value)}"
    try:
        text = json.dumps(value, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise InputError(f"--set {path}: expected a JSON value (number, text, list, object), got {value!r}") from e
    return f"{path}={text}"


def _override_list(overrides: Mapping[str, Any] | Iterable[str] | None) -> list[str]:
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        return [_override_text(k, v) for k, v in overrides.items()]
    if isinstance(overrides, str):
        raise InputError("overrides: expected a mapping {'key.path': value} or a list of 'key.path=value'")
    items = list(overrides)
    for item in items:
        if not isinstance(item, str) or "=" not in item:
            raise InputError(f"overrides: expected 'key.path=value', got {item!r}")
    return items


# The whole-number options' ranges: key -> (CLI option, lo, hi), from lab/limits.hpp, the table
# the library and the CLI check against too.
_LIMITS: dict[str, tuple[str, int, int]] = _hrcsim.count_limits()


def _limited(key: str, value: Any, allow_none: bool = True) -> int:
    """A whole-number argument in its range of lab/limits.hpp (None: the job's default, 0)."""
    option, lo, hi = _LIMITS[key]
    return _count(option, value, lo, hi, allow_none)


# The word options' choices: key -> (CLI option, [choices], the choices as the library's messages
# list them), from lab/limits.hpp too.
_CHOICES: dict[str, tuple[str, list[str], str]] = _hrcsim.choice_limits()


def _choice(key: str, value: Any) -> str:
    """A word argument, one of its row's choices in lab/limits.hpp (InputError as the library's)."""
    option, choices, listed = _CHOICES[key]
    if isinstance(value, str) and value in choices:
        return value
    raise InputError(f"--{option}: expected {listed}, got {value!r}")


def _count(name: str, value: Any, lo: int, hi: int, allow_none: bool = True) -> int:
    """A whole-number option, checked like the CLI's (InputError naming the option)."""
    if value is None and allow_none:
        return 0
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(f"--{name}: expected an integer in [{lo}, {hi}], got {value!r}")
    value = int(value)
    if not lo <= value <= hi:
        raise InputError(f"--{name}: expected an integer in [{lo}, {hi}], got {value}")
    return value


class Scenario(Mapping[str, Any]):
    """A scenario: a file plus overrides, validated and resolved (includes merged, defaults filled).

    Read access is by dotted path (``scenario["timing.interval"]``) or by top-level section
    (``scenario["robot"]`` is a dict). Scenarios are immutable: ``with_overrides`` returns a new one.

    Parameters
    ----------
    path : str, optional
        The scenario file; the shipped ``scenarios/paper.json`` when omitted.
    overrides : mapping or list of str, optional
        ``{"timing.interval": 60}`` or ``["timing.interval=60"]``, applied in order.
    """

    def __init__(self, path: str | None = None, overrides: Mapping[str, Any] | Iterable[str] | None = None):
        if path is not None and not isinstance(path, str):
            raise InputError(f"scenario: expected a file path, got {path!r}")
        self._path = path or ""
        self._overrides = _override_list(overrides)
        info = _hrcsim.scenario_info(self._path, self._overrides)
        self.source: str = info["source"]
        #: What the file's values layer over: the shipped calibrated paper scenario (a file without
        #: "include"), its includes, or "none" (the uncalibrated defaults).
        self.base: str = info["base"]
        self.warnings: list[str] = list(info["warnings"])
        self._resolved: dict[str, Any] = json.loads(info["resolved"])

    @property
    def path(self) -> str:
        """The scenario file as given ("" for the shipped paper scenario)."""
        return self._path

    @property
    def overrides(self) -> list[str]:
        """The overrides as ``key.path=value`` texts, in the order they apply."""
        return list(self._overrides)

    def to_dict(self) -> dict[str, Any]:
        """The resolved scenario document (a deep copy)."""
        return json.loads(json.dumps(self._resolved))

    def with_overrides(self, overrides: Mapping[str, Any] | Iterable[str]) -> "Scenario":
        """A new scenario: these overrides applied after the current ones."""
        return Scenario(self._path or None, self._overrides + _override_list(overrides))

    def __getitem__(self, key: str) -> Any:
        node: Any = self._resolved
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                raise KeyError(key)
            node = node[part]
        return json.loads(json.dumps(node))

    def __iter__(self):
        return iter(self._resolved)

    def __len__(self) -> int:
        return len(self._resolved)

    def __repr__(self) -> str:
        extra = f", overrides={self._overrides!r}" if self._overrides else ""
        return f"Scenario({self.source!r}{extra})"


def load_scenario(path: str | None = None, overrides: Mapping[str, Any] | Iterable[str] | None = None) -> Scenario:
    """Load and validate a scenario file (the shipped paper scenario by default).

    Raises
    ------
    InputError
        For a malformed file, an unknown or misspelt key, or a value out of range.
    """
    return Scenario(path, overrides)


def _scenario_args(scenario: Scenario | str | None, seed: Any, subjects: Any) -> tuple[str, list[str]]:
    if scenario is None:
        path, overrides = "", []
    elif isinstance(scenario, Scenario):
        path, overrides = scenario.path, scenario.overrides
    elif isinstance(scenario, str):
        path, overrides = scenario, []
    else:
        raise InputError(f"scenario: expected a Scenario or a file path, got {type(scenario).__name__}")
    if seed is not None:
        overrides.append(f"study.seed={_count('seed', seed, 0, 2**64 - 1)}")
    if subjects is not None:
        overrides.append(f"study.subjects={_limited('subjects', subjects)}")
    return path, overrides


def _frame(columns: list[tuple[str, str, np.ndarray, list[str] | None]]) -> pd.DataFrame:
    """A DataFrame from the core's columns, without touching a row in Python."""
    data: dict[str, Any] = {}
    for name, kind, values, categories in columns:
        if kind == "category":
            categorical = pd.Categorical.from_codes(values, categories=categories)
            if name == "model":  # the models in the paper's order, whichever came first
                known = [m for m in ("timing", "sensor", "adaptive") if m in categories]
                categorical = categorical.reorder_categories(known + [c for c in categories if c not in known])
            # model and actor are categoricals (a fixed, small set); other text columns are the
            # plain strings pandas.read_csv gives.
            data[name] = categorical if name in ("model", "actor") else np.asarray(categorical, dtype=object)
        else:
            data[name] = values  # int64, float64 or bool, as pandas.read_csv types the CSV's column
    return pd.DataFrame(data)



def run(
    scenario: Scenario | str | None = None,
    seed: int | None = None,
    subjects: int | None = None,
    tables: Sequence[str] | str = ("rounds",),
    threads: int | None = None,
) -> pd.DataFrame | dict[str, pd.DataFrame]:
    """Simulate the study of a scenario (``hrcsim run``).

    Parameters
    ----------
    scenario : Scenario or str, optional
        The scenario (the shipped paper scenario by default).
    seed : int, optional
        Overrides ``study.seed``; by default the scenario's own (20161 for the shipped one), as
        the CLI does.
    subjects : int, optional
        Overrides ``study.subjects``.
    tables : {"rounds", "cycles", "trace", "timeline"}, or a sequence of them
        The CSVs of ``run --out``,
        ``--cycles-out``, ``--trace-out`` and ``--timeline-out``.
    threads : int, optional
        Threads (all cores by default); the same tables for any count.

    Returns
    -------
    pandas.DataFrame or dict of str to pandas.DataFrame
        One DataFrame when a single table is asked for, else a dict by table name. Columns are
        those of the CSV; ``model`` and ``actor`` are categoricals; ``NA`` cells are NaN.
    """
    single = isinstance(tables, str)
    names = [tables] if single else list(tables)
    for name in names:
        _choice("run.tables", name)
    path, overrides = _scenario_args(scenario, seed, subjects)
    result = _hrcsim.run_tables(path, overrides, names, _limited("threads", threads))
    frames = {name: _frame(result[name]) for name in names}
    return frames[names[0]] if single or len(names) == 1 else frames


def _level_text(v: Any) -> str:
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    if isinstance(v, (float, np.floating)) and float(v).is_integer():
        return str(int(v))
    return str(v)


def _categorical_levels(series: pd.Series) -> list[str] | None:
    """The level order of a pandas Categorical (as R keeps a factor's levels): its categories that
    occur, in order; None for other columns."""
    if not isinstance(series.dtype, pd.CategoricalDtype):
        return None
    present = set(series.dropna().tolist())
    return [_level_text(c) for c in series.cat.categories if c in present]


def _frame_column(series: pd.Series, is_factor: bool) -> tuple[Any, ...]:
    """A column as the core reads it, with no Python string per row: numbers as an array (NaN
    missing), text as codes into its distinct texts (pandas.factorize; -1 missing). A factor's
    level keeps its text (1 stays "1", even in a float column that pandas made float by a
    missing value)."""
    if not is_factor:
        if pd.api.types.is_bool_dtype(series) or (pd.api.types.is_integer_dtype(series) and not series.isna().any()):
            return ("int", series.to_numpy(dtype=np.int64))  # booleans as 0 and 1
        if pd.api.types.is_numeric_dtype(series):
            return ("real", series.to_numpy(dtype=float, na_value=np.nan))
    codes, uniques = pd.factorize(series, use_na_sentinel=True)
    texts = [_level_text(v) if is_factor else str(v) for v in uniques]
    return ("codes", codes.astype(np.int64, copy=False), texts)


class AnalysisResult(dict):
    """The structure ``hrcsim analyze --json`` prints, with DataFrame views of its tables."""

    def _measure(self, measure: str) -> dict[str, Any]:
        try:
            return self["measures"][measure]
        except KeyError:
            raise KeyError(f"{measure!r}: analysed measures are {list(self['measures'])}") from None

    def tukey_frame(self, measure: str) -> pd.DataFrame:
        """Tukey HSD pairs of a measure: a, b, diff, lwr, upr, q, p_adj, se, d (diff / sqrt(MSE)), percent."""
        m = self._measure(measure)
        frame = pd.DataFrame(m["tukey"]["pairs"])
        frame["percent"] = [d.get("percent", math.nan) for d in m["percent_differences"]]
        return frame.astype({c: float for c in ("diff", "lwr", "upr", "q", "p_adj", "se", "percent")})

    def anova_frame(self, measure: str) -> pd.DataFrame:
        """The ANOVA table of the design used (block or one-way): source, df, ss, ms, F, p."""
        m = self._measure(measure)
        table = m["block_anova"] if m["design"] == "block" else m["oneway_anova"]
        order = [s for s in ("treatment", "block", "residual") if s in table]  # as R prints it
        rows = [{"source": s, **{k: table[s].get(k) for k in ("df", "ss", "ms", "F", "p")}} for s in order]
        return pd.DataFrame(rows).astype({c: float for c in ("df", "ss", "ms", "F", "p")})

    def effects_frame(self, measure: str) -> pd.DataFrame:
        """The factorial ANOVA of a declared design, one row per effect: effect, df1, df2, F, p,
        ges, pes, mauchly_W, mauchly_p, gg_epsilon, hf_epsilon, gg_df1, gg_df2, gg_p, hf_df1,
        hf_df2, hf_p, correction (NaN where a value does not apply)."""
        m = self._measure(measure)
        if m.get("design") != "factorial":
            raise KeyError(f"{measure!r}: not a declared design (within=/between=)")
        rows = []
        for e in m["anova"]:
            row = {k: e.get(k, math.nan) for k in ("effect", "df1", "df2", "F", "p", "ges", "pes",
                                                   "mauchly_W", "mauchly_p", "gg_epsilon", "hf_epsilon")}
            for c in ("gg", "hf"):
                for k in ("df1", "df2", "p"):
                    row[f"{c}_{k}"] = e.get(c, {}).get(k, math.nan)
            row["correction"] = e["correction"]
            rows.append(row)
        return pd.DataFrame(rows)

    def cells_frame(self, measure: str) -> pd.DataFrame:
        """Descriptives of a declared design: one column per factor, n, mean, sd, se, ci_low, ci_high."""
        m = self._measure(measure)
        return pd.DataFrame([{**g["levels"], **{k: g.get(k, math.nan) for k in
                                                ("n", "mean", "sd", "se", "ci_low", "ci_high")}}
                             for g in m["groups"]])

    def emmeans_frame(self, measure: str, effect: str) -> pd.DataFrame:
        """Marginal means of a significant effect: one column per factor, emmean, se, df, lower, upper."""
        m = self._measure(measure)
        if effect not in m.get("emmeans", {}):
            raise KeyError(f"{effect!r}: marginal means exist for the significant effects {list(m.get('emmeans', {}))}")
        return pd.DataFrame([{**e["levels"], **{k: e[k] for k in ("emmean", "se", "df", "lower", "upper")}}
                             for e in m["emmeans"][effect]])

    def contrasts_frame(self, measure: str, effect: str) -> pd.DataFrame:
        """Holm-adjusted pairs of a significant effect's marginal means: contrast, estimate, se,
        df, lower, upper (unadjusted CI), t, p, p_holm, d."""
        m = self._measure(measure)
        if effect not in m.get("pairwise", {}) or m.get("design") != "factorial":
            raise KeyError(f"{effect!r}: pairs exist for the significant effects {list(m.get('emmeans', {}))}")
        return pd.DataFrame(m["pairwise"][effect]).reindex(
            columns=["contrast", "estimate", "se", "df", "lower", "upper", "t", "p", "p_holm", "d"])

    def simple_effects_frame(self, measure: str) -> pd.DataFrame:
        """Joint tests of significant interactions: by, level, effect, df1, df2, F, p."""
        m = self._measure(measure)
        return pd.DataFrame(m.get("simple_effects", [])).reindex(
            columns=["by", "level", "effect", "df1", "df2", "F", "p"])

    def pairwise_frame(self, measure: str) -> pd.DataFrame:
        """Paired comparisons of a within-subject measure: a, b, mean_diff, t, df, p, p_holm,
        p_bonferroni, d_z, wilcoxon_V, wilcoxon_p, wilcoxon_p_holm, wilcoxon_method (NaN where a
        test is undefined)."""
        m = self._measure(measure)
        if "pairwise" not in m:
            raise KeyError(f"{measure!r}: no pairwise paired comparisons (not a complete within-subject design)")
        columns = ["a", "b", "mean_diff", "t", "df", "p", "p_holm", "p_bonferroni", "d_z",
                   "wilcoxon_V", "wilcoxon_p", "wilcoxon_p_holm", "wilcoxon_method"]
        return pd.DataFrame(m["pairwise"]).reindex(columns=columns)


def analyze(
    df: pd.DataFrame,
    subject: str | None = None,
    treatment: str = "model",
    measures: Sequence[str] | None = None,
    design: str = "auto",
    alpha: float = 0.05,
    conf: float = 0.95,
    drop_incomplete: bool = False,
    correction: str = "auto",
    aggregate: str = "none",
    levels: Sequence[str] | Mapping[str, Sequence[str]] | None = None,
    within: Sequence[str] | str | None = None,
    between: Sequence[str] | str | None = None,
    ids_restart: bool = False,
) -> AnalysisResult:
    """``hrcsim analyze`` on a tidy long table: block and one-way ANOVA and Tukey HSD, the
    repeated-measures ANOVA with sphericity corrections, paired and rank tests (within
    subjects) or Welch, Levene, Games-Howell and Kruskal-Wallis (between), and Shapiro-Wilk on
    the residuals, per measure.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per subject x treatment.
    subject : str, optional
        The subject (block) column. By default ``"subject"``, and a frame without one is read
        as a between-subject design (each row its own subject).
    treatment : str
        The treatment column.
    measures : sequence of str, optional
        Measure columns (default: every other numeric column).
    design : {"auto", "paper", "block", "oneway"}
        auto: the within-subject model when every subject has every level; paper: the paper's
        keep-the-block-if-significant procedure.
    alpha : float
        Significance level of the block decision.
    conf : float
        Confidence level of the Tukey intervals.
    drop_incomplete : bool
        Drop subjects missing a treatment instead of failing.
    correction : {"auto", "none", "gg", "hf"}
        Sphericity correction of the repeated-measures F (``--correction``).
    aggregate : {"none", "mean", "median"}
        Combine repeated trials per subject x level (``--aggregate``).
    levels : sequence of str, or dict of factor to sequence, optional
        The level order (``--levels``): pair order and percent baselines. A pandas Categorical
        column keeps its categories' order; otherwise R's sorted order (numbers numerically).
    within, between : sequence of str, optional
        Declared within- and between-subject factors (``--within``, ``--between``): the
        factorial ANOVA equal to afex's ``aov_ez``, with marginal means, Holm pairs and simple
        effects; ``treatment`` is then not used.
    ids_restart : bool
        Subject ids restart in each between group (``--ids-restart``).

    Returns
    -------
    AnalysisResult
        A dict shaped like ``analyze --json`` (``file`` is ``"<DataFrame>"``).
    """
    if not isinstance(df, pd.DataFrame):
        raise InputError(f"analyze: expected a pandas DataFrame, got {type(df).__name__}")
    for key, value in (("design", design), ("aggregate", aggregate), ("correction", correction)):
        _choice("analyze." + key, value)
    for name, level in (("alpha", alpha), ("conf", conf)):
        if not isinstance(level, numbers.Real) or not 0 < float(level) < 1:
            raise InputError(f"--{name}: expected a number strictly between 0 and 1, got {level!r}")
    def names(arg: Sequence[str] | str | None, option: str) -> list[str]:
        if arg is None:
            return []
        if isinstance(arg, str):
            return [arg]
        if not isinstance(arg, Iterable):
            raise InputError(f"--{option}: expected column names, got {arg!r}")
        return [str(a) for a in arg]

    within_names, between_names = names(within, "within"), names(between, "between")
    declared = bool(within_names or between_names)
    factors = set(within_names + between_names) if declared else {treatment}
    subject_given = subject is not None
    subject_name = subject if subject_given else "subject"
    header = [str(c) for c in df.columns]
    columns = []
    factor_levels: dict[str, list[str]] = {}
    for i, name in enumerate(header):
        series = df.iloc[:, i]
        is_factor = name in factors or name == subject_name
        columns.append(_frame_column(series, is_factor))
        order = _categorical_levels(series) if name in factors else None
        if order is not None:
            factor_levels[name] = order
    plain_levels: list[str] = []
    if isinstance(levels, Mapping):
        given = {str(k): [_level_text(v) for v in vs] for k, vs in levels.items()}
    else:
        given = {}
        plain_levels = [] if levels is None else [_level_text(v) for v in levels]
    factor_levels.update(given)
    if not declared:
        # The one-factor form takes one list, for the treatment.
        unknown = [k for k in given if k != treatment]
        if unknown:
            raise InputError(f"--levels: without within/between only the treatment {treatment!r} has levels to order")
        if not plain_levels and treatment in factor_levels:
            plain_levels = factor_levels[treatment]
        factor_levels = {}
    measures = [] if measures is None else [str(m) for m in measures]
    text = _hrcsim.analyze_frame(header, columns, "<DataFrame>", subject_name,
                                 treatment, measures, design, float(alpha), float(conf),
                                 bool(drop_incomplete), correction, subject_given, aggregate,
                                 plain_levels, within_names, between_names, bool(ids_restart),
                                 factor_levels)
    return AnalysisResult(json.loads(text))


class Replication(dict):
    """``replication.json`` (one study) or the ``--seeds`` report, with ``claims`` as a DataFrame."""

    @property
    def claims_frame(self) -> pd.DataFrame:
        """One row per claim of the paper-vs-simulation table."""
        return pd.DataFrame(self["claims"])


def replicate(
    scenario: Scenario | str | None = None,
    seed: int | None = None,
    seeds: int | None = None,
    threads: int | None = None,
    targets: str | None = None,
    posterior: str | os.PathLike[str] | None = None,
    point: bool = False,
    posterior_draws: int = 400,
    allow_unconverged: bool = False,
) -> Replication:
    """Replicate the paper's study (``hrcsim replicate``, or ``--seeds N``).

    Parameters
    ----------
    scenario : Scenario or str, optional
    seed : int, optional
        Overrides ``study.seed`` (default: the scenario's, 20161 for the shipped one).
    seeds : int, optional
        Run this many independent replications and report how often each claim reproduces.
        Without ``seed``, a scenario whose seed is 20161 runs seed 900001 instead: the shipped
        calibration was fitted on replications 0..399 of 20161 (as ``hrcsim replicate --seeds``).
    threads : int, optional
        Threads for ``seeds`` (all cores by default); the same report for any count.
    targets : str, optional
        The paper's claims (default: the shipped ``data/paper_targets.json``).
    posterior : str, optional
        ``particles.csv`` of ``hrcsim posterior``: beside the one study, each claim's posterior
        predictive probability (``posterior_probability``) over ``posterior_draws`` studies. The
        shipped scenario uses the shipped posterior by default, as the CLI does.
    point : bool
        The one study at the scenario's values only, without the posterior's probabilities.
    posterior_draws : int
        Studies drawn from the posterior (400).
    allow_unconverged : bool
        Use a ``posterior`` that did not converge (its verdict is kept in the output).

    Returns
    -------
    Replication
        The ``replication.json`` (or seeds report) dict; ``.claims_frame`` is its claim table.
    """
    path, overrides = _scenario_args(scenario, seed, None)
    n = 0 if seeds is None else _limited("replicate.seeds", seeds)
    if targets is not None and not isinstance(targets, str):
        raise InputError(f"--targets: expected a file path, got {targets!r}")
    if posterior is not None and not isinstance(posterior, (str, os.PathLike)):
        raise InputError(f"posterior: expected a particles.csv path, got {posterior!r}")
    text = _hrcsim.replicate_json(path, overrides, n, _limited("threads", threads), targets or "",
                                  seed is not None, os.fspath(posterior) if posterior is not None else "",
                                  bool(point), _limited("replicate.posterior_draws", posterior_draws),
                                  bool(allow_unconverged))
    return Replication(json.loads(text))


def _axis_text(path: str, values: Any) -> str:
    """One ``--vary`` axis, ``path=a,b,c``, each value as the JSON the CLI would parse."""
    if not isinstance(path, str) or not path:
        raise InputError(f"--vary: expected a dotted key path, got {path!r}")
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        values = [values]
    items = []
    for v in np.asarray(list(values), dtype=object).ravel().tolist():
        if isinstance(v, np.generic):
            v = v.item()
        if isinstance(v, bool) or v is None:
            raise InputError(f"--vary {path}: expected numbers or words, got {v!r}")
        if isinstance(v, numbers.Real):
            if not math.isfinite(float(v)):
                raise InputError(f"--vary {path}: expected finite numbers, got {v!r}")
            items.append(repr(int(v)) if isinstance(v, numbers.Integral) else repr(float(v)))
        elif isinstance(v, str) and v and "," not in v:
            items.append(v)
        else:
            raise InputError(f"--vary {path}: expected numbers or words without commas, got {v!r}")
    if not items:
        raise InputError(f"--vary {path}: expected at least one value")
    return f"{path}={','.join(items)}"


def sweep(
    vary: Mapping[str, Any],
    reps: int = 20,
    scenario: Scenario | str | None = None,
    seed: int | None = None,
    subjects: int | None = None,
    models: Sequence[str] | None = None,
    alpha: float = 0.05,
    threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    posterior: str | os.PathLike[str] | None = None,
    allow_unconverged: bool = False,
    point: bool = False,
) -> pd.DataFrame:
    """Replicate the study at every point of a parameter grid (``hrcsim sweep``).

    Parameters
    ----------
    vary : mapping of str to values
        ``{"timing.interval": numpy.arange(40, 121, 5)}``; several keys make a full grid, the
        last varying fastest.
    reps : int
        Replications of the study per point.
    scenario, seed, subjects
        As for :func:`run`.
    models : sequence of str, optional
        A subset of ``timing``, ``sensor``, ``adaptive``.
    alpha : float
        Significance level of the Tukey comparisons.
    threads : int, optional
        Threads (all cores by default); the same result for any count.
    progress : callable, optional
        ``progress(done, total)`` in replications, called from this thread as they finish.
    posterior : path, optional
        ``particles.csv`` of ``hrcsim posterior``: replication r of every point draws the
        unknowns from it (draw r, the same at every point); a swept path it draws is held at its
        grid value. A posterior that did not converge (its ``posterior.json`` verdict, or its
        weights when that file is absent) raises :class:`InputError` naming the reasons.
        Without it (and without ``point``), a sweep of the shipped scenario (``scenario=None``)
        answers over the shipped posterior ``data/posterior/particles.csv``.
    allow_unconverged : bool
        Use such a posterior anyway; its verdict is in ``attrs["posterior"]``.
    point : bool
        Answer at the scenario's own values instead: the intervals are then Monte Carlo
        precision at one parameter point (``attrs["point"]`` says so), not what is known.

    Returns
    -------
    pandas.DataFrame
        The sweep CSV: one row per (point, model, measure) with ``kind == "model"`` and per
        (point, Tukey comparison, measure) with ``kind == "comparison"``. With ``posterior``,
        also ``q05`` and ``q95`` (a 90 % posterior predictive interval for one study) and, for
        comparisons, ``prob_less`` (the posterior predictive probability that a's mean is below
        b's), and ``attrs["posterior"]``: the posterior's provenance (file, sha256, particles,
        ess, final_tolerance, converged, reasons, draws, held_at_grid_value), the CLI's
        ``# posterior:`` line.

    Raises
    ------
    KeyboardInterrupt
        On Ctrl-C: the sweep stops within about 50 ms and returns nothing.
    """
    if not isinstance(vary, Mapping) or not vary:
        raise InputError("--vary: expected a mapping {'key.path': values} with at least one axis")
    axes = [_axis_text(k, v) for k, v in vary.items()]
    path, overrides = _scenario_args(scenario, seed, subjects)
    if models is not None:
        if isinstance(models, str):
            models = models.split(",")
        models = [str(m) for m in models]
    if not isinstance(alpha, numbers.Real) or not 1e-12 <= float(alpha) <= 0.5:
        raise InputError(f"--alpha: expected a number in [1e-12, 0.5], got {alpha!r}")
    if progress is not None and not callable(progress):
        raise InputError("progress: expected a callable progress(done, total)")
    preamble, columns = _hrcsim.sweep_table(path, overrides, axes, _limited("sweep.reps", reps, allow_none=False),
                                            models or [], float(alpha), _limited("threads", threads),
                                            "" if posterior is None else os.fspath(posterior),
                                            bool(allow_unconverged), progress, bool(point))
    frame = _frame(columns)
    # The CSV's first line: the posterior's provenance (JSON, as the CLI writes it) or what a
    # point sweep's intervals are.
    kind, _, note = preamble.partition(": ")
    if kind == "posterior":
        frame.attrs["posterior"] = json.loads(note)
    elif kind == "point":
        frame.attrs["point"] = note
    return frame


def plan(
    subjects: Sequence[int] | str,
    reps: int = 200,
    scenario: Scenario | str | None = None,
    seed: int | None = None,
    posterior: str | os.PathLike[str] | None = None,
    point: bool = False,
    allow_unconverged: bool = False,
    targets: str | os.PathLike[str] | None = None,
    function: str | None = None,
    effect: float = 0.5,
    sd: float = 1.0,
    alpha: float = 0.05,
    threads: int | None = None,
    analysis: str = "paper",
) -> pd.DataFrame:
    """How many subjects a study needs (``hrcsim plan``).

    Parameters
    ----------
    subjects : sequence of int, or str
        The numbers of subjects, ``[20, 40, 80]`` or ``"20:200:20"``.
    reps : int
        Simulated studies per number of subjects.
    scenario, seed
        As for :func:`run`; the studies run the scenario's seed-study seed unless ``seed`` is given
        (900001 for the shipped scenario, as :func:`replicate` with ``seeds``).
    posterior : path, optional
        ``particles.csv`` each study draws its unknowns from (default for the shipped scenario:
        the shipped posterior): the probabilities are then the assurance.
    point : bool
        Classic power at the scenario's values instead.
    analysis : {"paper", "rm"}
        ``"paper"`` (the block ANOVA and Tukey, as :func:`replicate`) or ``"rm"`` (the
        repeated-measures ANOVA and Holm-adjusted paired t tests; block claims are not judged and
        are listed in ``attrs["not_judged"]``).
    function : {"paired-t"}, optional
        ``"paired-t"``: the closed-form check (``effect``, ``sd``, ``alpha``).

    Returns
    -------
    pandas.DataFrame
        ``subjects, claim, probability, low, high, reps, mode, ci_half_width_pp``, one row per
        (subjects, claim) and the joint rows (``ci_half_width_pp``: for a percent claim, the
        expected half-width of its Tukey 95 % interval in percentage points; NaN otherwise); ``attrs["n_for"]`` holds, per claim and target 0.8 and 0.9, the
        subjects needed with their interval, ``attrs["posterior"]`` the posterior's provenance.
    """
    # The numbers are checked by the library, as for the CLI's --subjects (one rule, one message).
    if isinstance(subjects, str):
        spec = subjects
    else:
        try:
            spec = ",".join(str(n) for n in subjects)
        except TypeError:
            raise InputError(f"--subjects: expected numbers of subjects, got {subjects!r}") from None
    path, overrides = _scenario_args(scenario, None, None)
    for name, value in (("effect", effect), ("sd", sd), ("alpha", alpha)):
        if not isinstance(value, numbers.Real) or isinstance(value, bool):
            raise InputError(f"--{name}: expected a number, got {value!r}")
    report = json.loads(_hrcsim.plan_json(
        path, overrides, spec, _limited("sweep.reps", reps, allow_none=False),
        "" if posterior is None else os.fspath(posterior), bool(point), bool(allow_unconverged),
        "" if targets is None else os.fspath(targets), _choice("plan.function", function) if function else "",
        float(effect), float(sd), float(alpha),
        0 if seed is None else _count("seed", seed, 0, 2**64 - 1), seed is not None,
        _limited("threads", threads), _choice("plan.analysis", analysis)))
    frame = pd.DataFrame(report["rows"], columns=["subjects", "claim", "probability", "low", "high", "reps", "mode",
                                                  "ci_half_width_pp"])
    frame["ci_half_width_pp"] = frame["ci_half_width_pp"].astype(float)  # null (no percentage): NaN
    frame.attrs["n_for"] = report["n_for"]
    frame.attrs["analysis"] = report["analysis"]
    frame.attrs["not_judged"] = report["not_judged"]
    frame.attrs["posterior"] = report["posterior"]
    return frame


def _sensitivity_samples(method: str, samples: Any) -> int:
    """--samples is the Sobol' base samples or Shapley's budget (two rows of lab/limits.hpp); Morris
    does not read it, so only its type is checked then, as the library does."""
    key = {"sobol": "sensitivity.sobol_samples", "shapley": "sensitivity.shapley_samples"}.get(method)
    if key is None:
        return _count("samples", samples, -(2**31), 2**31 - 1, allow_none=False)
    return _limited(key, samples, allow_none=False)


def sensitivity(
    vary: Mapping[str, tuple[float, float]] | None = None,
    method: str = "sobol",
    samples: int = 1024,
    trajectories: int = 50,
    levels: int = 4,
    reps: int = 1,
    bootstrap: int = 200,
    second_order: bool = False,
    function: str | None = None,
    scenario: Scenario | str | None = None,
    seed: int | None = None,
    subjects: int | None = None,
    models: Sequence[str] | None = None,
    alpha: float = 0.05,
    threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    posterior: str | os.PathLike[str] | None = None,
    rho: float = 0.5,
    allow_unconverged: bool = False,
) -> pd.DataFrame:
    """Global sensitivity of every finding to the unknowns (``hrcsim sensitivity``).

    Parameters
    ----------
    vary : mapping of str to (lo, hi)
        ``{"human.proximity_slowdown": (0.4, 0.75), ...}``: each input uniform on its range
        (integer keys on the integers in it). Leave out with ``function``.
    method : {"sobol", "morris", "shapley"}
        Sobol' first and total indices (``samples`` base rows, a power of two), Morris
        screening (``trajectories`` on a ``levels``-level grid), or Shapley effects of dependent
        inputs (``samples`` evaluations in all), whose inputs are the unknowns of ``posterior``
        (a Gaussian copula fitted to its particles keeps their marginals and correlations) or
        the ``correlated-linear`` test function's.
    reps, bootstrap, second_order
        Studies averaged per sample point; bootstrap resamples of the Sobol' intervals; also the
        second-order index of every pair.
    function : {"ishigami", "sobol-g", "correlated-linear"}, optional
        A test function with closed-form indices instead of the simulator; correlated-linear
        (Y = x1 + 2 x2 + 3 x3, corr(x1, x2) = ``rho``) goes with ``method="shapley"``.
    posterior : path, optional
        ``particles.csv`` of ``hrcsim posterior``, with ``method="shapley"``. An unconverged one
        raises :class:`InputError` unless ``allow_unconverged``.
    scenario, seed, subjects, models, alpha, threads, progress
        As for :func:`sweep`.

    Returns
    -------
    pandas.DataFrame
        The sensitivity CSV: one row per (output, input) with ``S1, S1_lwr, S1_upr, ST, ST_lwr,
        ST_upr, noise_share`` (Sobol'), ``mu_star, mu, sigma, noise_share`` (Morris) or
        ``shapley, shapley_low, shapley_high, noise_share`` (Shapley), then ``reliable`` (False:
        noise_share >= 0.5, an interval wider than 0.5, or an index outside [-0.05, 1.05]).
    """
    axes: list[str] = []
    if vary is not None:
        if not isinstance(vary, Mapping):
            raise InputError("--vary: expected a mapping {'key.path': (lo, hi)}")
        for key, bounds in vary.items():
            try:
                lo, hi = (float(b) for b in bounds)
            except (TypeError, ValueError):
                raise InputError(f"--vary {key}: expected a pair (lo, hi) of numbers, got {bounds!r}") from None
            axes.append(f"{key}={lo!r}:{hi!r}")
    path, overrides = _scenario_args(scenario, seed, subjects)
    if models is not None:
        models = models.split(",") if isinstance(models, str) else [str(m) for m in models]
    if progress is not None and not callable(progress):
        raise InputError("progress: expected a callable progress(done, total)")
    columns = _hrcsim.sensitivity_table(
        path, overrides, axes, _choice("sensitivity.method", method),
        "" if function is None else _choice("sensitivity.function", function), _sensitivity_samples(method, samples),
        _limited("sensitivity.trajectories", trajectories, allow_none=False),
        _limited("sensitivity.levels", levels, allow_none=False), _limited("sensitivity.reps", reps, allow_none=False),
        _limited("sensitivity.bootstrap", bootstrap, allow_none=False), bool(second_order), models or [],
        float(alpha), _limited("threads", threads), "" if posterior is None else os.fspath(posterior),
        float(rho), bool(allow_unconverged), progress)
    return _frame(columns)


class _StudentizedRange:
    """The studentized range distribution, vectorised like ``scipy.stats.studentized_range``.

    Every function broadcasts its arguments with NumPy's rules and returns a float for scalar
    input, else an array. Parameters outside the domain (k < 2, df <= 0, NaN) give NaN.
    Accuracy: about 1e-12 absolute for the cdf and 1e-12 relative for the quantile.
    """

    @staticmethod
    def _apply(function: Callable[..., np.ndarray], x: Any, k: Any, df: Any) -> Any:
        try:
            xb, kb, dfb = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (x, k, df)))
        except (TypeError, ValueError) as e:
            raise InputError(f"srange: expected numbers or arrays that broadcast together ({e})") from None
        out = function(np.ascontiguousarray(xb).ravel(), np.ascontiguousarray(kb).ravel(),
                       np.ascontiguousarray(dfb).ravel()).reshape(xb.shape)
        return float(out) if out.ndim == 0 else out

    def cdf(self, q: Any, k: Any, df: Any) -> Any:
        """P(Q <= q) for k means and df error degrees of freedom (df may be inf)."""
        return self._apply(_hrcsim.srange_cdf, q, k, df)

    def sf(self, q: Any, k: Any, df: Any) -> Any:
        """P(Q > q), computed directly, so small p-values keep their digits."""
        return self._apply(_hrcsim.srange_sf, q, k, df)

    def ppf(self, p: Any, k: Any, df: Any) -> Any:
        """The q with P(Q <= q) = p (NaN for p outside [0, 1])."""
        return self._apply(_hrcsim.srange_ppf, p, k, df)


srange = _StudentizedRange()
