// hrcsim._hrcsim: the library core (lab/, sim/, stats/) for Python. Thin: each function
// translates its arguments into the options struct the CLI fills too, runs one library call
// with the GIL released, and returns plain values, JSON text or columns as NumPy arrays; the
// pandas-facing API is hrcsim/__init__.py. Errors map through lab::exit_code_of, so bad input
// raises hrcsim.InputError with the CLI's one-line message.
#include "jobs/analyze_job.hpp"
#include "lab/job.hpp"
#include "lab/limits.hpp"
#include "jobs/plan_job.hpp"
#include "jobs/replicate_job.hpp"
#include "jobs/sensitivity_job.hpp"
#include "jobs/sweep_job.hpp"
#include "jobs/tables.hpp"
#include "sim/scenario.hpp"
#include "stats/error.hpp"
#include "stats/long_table.hpp"
#include "stats/studentized_range.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <array>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <limits>
#include <mutex>
#include <thread>

namespace py = pybind11;
using namespace hrcsim;

namespace {

// Set by the module init: hrcsim.InputError (a ValueError subclass defined in Python).
py::object input_error;

sim::Scenario load(const std::string& path, const std::vector<std::string>& overrides) {
  return sim::load_scenario(path.empty() ? lab::default_scenario_base() : path, overrides,
                            lab::default_scenario_base());
}

// {"source", "resolved" (JSON text), "warnings" [...]}.
py::dict scenario_info(const std::string& path, const std::vector<std::string>& overrides) {
  std::string source, base, resolved;
  std::vector<std::string> warnings;
  {
    py::gil_scoped_release release;
    const sim::Scenario s = load(path, overrides);
    source = s.source;
    base = s.base;
    resolved = s.resolved.dump();
    for (const auto& w : s.warnings)
      warnings.push_back(w.message);
  }
  py::dict d;
  d["source"] = source;
  d["base"] = base;
  d["resolved"] = resolved;
  d["warnings"] = warnings;
  return d;
}

template <class T> py::array_t<T> to_array(const std::vector<T>& values) {
  py::array_t<T> a(static_cast<py::ssize_t>(values.size()));
  if (!values.empty())
    std::memcpy(a.mutable_data(), values.data(), values.size() * sizeof(T));
  return a;
}

// A table as [(name, kind, values, categories)], kind "int", "float", "bool" or "category";
// categorical values are the codes (int32), as pandas.Categorical.from_codes takes them.
py::list table_columns(const lab::Table& table) {
  py::list columns;
  for (const auto& c : table.columns()) {
    switch (c.type) {
    case lab::Table::Type::integer:
      columns.append(py::make_tuple(c.name, "int", to_array(c.integers), py::none()));
      break;
    case lab::Table::Type::real:
      columns.append(py::make_tuple(c.name, "float", to_array(c.reals), py::none()));
      break;
    case lab::Table::Type::boolean: {
      py::array_t<bool> a(static_cast<py::ssize_t>(c.integers.size()));
      for (std::size_t i = 0; i < c.integers.size(); ++i)
        a.mutable_at(static_cast<py::ssize_t>(i)) = c.integers[i] != 0;
      columns.append(py::make_tuple(c.name, "bool", a, py::none()));
      break;
    }
    case lab::Table::Type::text: {
      std::vector<std::int32_t> codes(c.codes.begin(), c.codes.end());
      columns.append(py::make_tuple(c.name, "category", to_array(codes), c.categories));
      break;
    }
    }
  }
  return columns;
}

py::dict run_tables(const std::string& path, const std::vector<std::string>& overrides,
                    const std::vector<std::string>& tables, int threads) {
  lab::StudyTablesRequest request;
  for (const auto& t : tables) {
    lab::check_choice(lab::limits::tables, t);
    if (t == "cycles")
      request.cycles = true;
    else if (t == "trace")
      request.trace = true;
    else if (t == "timeline")
      request.timeline = true;
  }
  request.threads = threads;
  lab::StudyTables result;
  {
    py::gil_scoped_release release;
    const sim::Scenario scenario = load(path, overrides);
    result = lab::simulate_study_tables(scenario, request);
  }
  py::dict out;
  out["rounds"] = table_columns(result.rounds);
  if (request.cycles)
    out["cycles"] = table_columns(result.cycles);
  if (request.trace)
    out["trace"] = table_columns(result.trace);
  if (request.timeline)
    out["timeline"] = table_columns(result.timeline);
  return out;
}

// One DataFrame column as the cells of a CSV, without a Python string per row: numbers as
// arrays (NaN missing), text and factor columns as codes into their distinct texts (-1 missing),
// as pandas.factorize gives them.
struct FrameColumn {
  enum class Kind { real, integer, codes } kind = Kind::real;
  std::vector<double> reals;
  std::vector<std::int64_t> integers; ///< integer values, or codes
  std::vector<std::string> texts;
  std::size_t size() const { return kind == Kind::real ? reals.size() : integers.size(); }
};

template <class T> std::vector<T> array_values(const py::handle& values) {
  const auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(values);
  if (!a || a.ndim() != 1)
    throw std::logic_error("analyze: a column is not a one-dimensional array");
  return std::vector<T>(a.data(), a.data() + a.size());
}

FrameColumn frame_column(const py::tuple& column) {
  const auto kind = column[0].cast<std::string>();
  FrameColumn c;
  if (kind == "real") {
    c.reals = array_values<double>(column[1]);
  } else if (kind == "int") {
    c.kind = FrameColumn::Kind::integer;
    c.integers = array_values<std::int64_t>(column[1]);
  } else if (kind == "codes") {
    c.kind = FrameColumn::Kind::codes;
    c.integers = array_values<std::int64_t>(column[1]);
    c.texts = column[2].cast<std::vector<std::string>>();
  } else {
    throw std::logic_error("analyze: column kind '" + kind + "'");
  }
  return c;
}

// The cell of row r, in `buffer` for a number: the shortest text that reads back as the same
// double; NA for a missing value.
std::string_view frame_cell(const FrameColumn& c, std::size_t r, std::array<char, 32>& buffer) {
  switch (c.kind) {
  case FrameColumn::Kind::real: {
    if (std::isnan(c.reals[r]))
      return "NA";
    const auto end = std::to_chars(buffer.data(), buffer.data() + buffer.size(), c.reals[r]).ptr;
    return {buffer.data(), static_cast<std::size_t>(end - buffer.data())};
  }
  case FrameColumn::Kind::integer: {
    const auto end = std::to_chars(buffer.data(), buffer.data() + buffer.size(), c.integers[r]).ptr;
    return {buffer.data(), static_cast<std::size_t>(end - buffer.data())};
  }
  case FrameColumn::Kind::codes: {
    const std::int64_t code = c.integers[r];
    if (code < 0)
      return "NA";
    if (static_cast<std::size_t>(code) >= c.texts.size())
      throw std::logic_error("analyze: a code past its column's texts");
    return c.texts[static_cast<std::size_t>(code)];
  }
  }
  return {};
}

// analyze on a DataFrame's columns, as if read from a CSV of them.
std::string analyze_columns(const std::vector<std::string>& header, const std::vector<FrameColumn>& columns,
                            const std::string& source, const lab::AnalyzeRequest& request) {
  py::gil_scoped_release release;
  stats::CsvFile csv;
  csv.source = source;
  csv.header = header;
  const std::size_t rows = columns.empty() ? 0 : columns.front().size();
  for (std::size_t c = 0; c < columns.size(); ++c)
    if (columns[c].size() != rows)
      throw stats::DataError(source + ": column '" + header[c] + "' has a different length");
  std::vector<std::string_view> row(columns.size());
  std::vector<std::array<char, 32>> buffers(columns.size());
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < columns.size(); ++c)
      row[c] = frame_cell(columns[c], r, buffers[c]);
    csv.rows.add_row(row);
  }
  for (std::size_t r = 0; r < rows; ++r)
    csv.lines.push_back(r + 2); // as in a CSV file: the header is line 1
  return lab::analyze_table(csv, request).to_json().dump();
}

std::string analyze_frame(const std::vector<std::string>& header, const py::list& column_list,
                          const std::string& source, const std::string& subject, const std::string& treatment,
                          const std::vector<std::string>& measures, const std::string& design, double alpha,
                          double conf, bool drop_incomplete, const std::string& correction, bool subject_given,
                          const std::string& aggregate, const std::vector<std::string>& levels,
                          const std::vector<std::string>& within, const std::vector<std::string>& between,
                          bool ids_restart, const std::map<std::string, std::vector<std::string>>& factor_levels) {
  lab::AnalyzeRequest r;
  r.within = within;
  r.between = between;
  r.ids_restart = ids_restart;
  r.factor_levels = factor_levels;
  r.correction = correction;
  r.subject_given = subject_given;
  r.aggregate = aggregate;
  r.levels = levels;
  r.subject = subject;
  r.treatment = treatment;
  r.measures = measures;
  r.design = design;
  if (!(alpha > 0 && alpha < 1))
    throw lab::OptionError("--alpha: expected a number strictly between 0 and 1");
  if (!(conf > 0 && conf < 1))
    throw lab::OptionError("--conf: expected a number strictly between 0 and 1");
  r.analysis.alpha = alpha;
  r.analysis.conf_level = conf;
  r.analysis.drop_incomplete = drop_incomplete;
  std::vector<FrameColumn> columns;
  for (const auto& column : column_list)
    columns.push_back(frame_column(column.cast<py::tuple>()));
  return analyze_columns(header, columns, source, r);
}

std::string replicate_json(const std::string& path, const std::vector<std::string>& overrides,
                           int seeds, int threads, const std::string& targets, bool seed_given,
                           const std::string& posterior, bool point, int posterior_draws,
                           bool allow_unconverged) {
  py::gil_scoped_release release;
  lab::StudyPosteriorOptions po;
  po.posterior = posterior;
  po.point = point;
  po.scenario_file = path;
  po.overrides = overrides;
  po.draws = posterior_draws;
  po.allow_unconverged = allow_unconverged;
  po.threads = threads;
  lab::check_seed_study_posterior(seeds, po);
  sim::Scenario scenario = load(path, overrides);
  seed_given = seed_given || lab::overrides_set_seed(overrides);
  if (seeds > 0 && !seed_given && lab::default_seed_study_seed(scenario) != scenario.study.seed) {
    // As the CLI: a seed study never runs the replications the calibration was fitted on.
    std::vector<std::string> held_out = overrides;
    held_out.push_back("study.seed=" + std::to_string(lab::default_seed_study_seed(scenario)));
    scenario = load(path, held_out);
  }
  const lab::ReplicationSetup setup = lab::prepare_replication(scenario, targets);
  if (seeds > 0) {
    lab::SeedStudyOptions o;
    o.seeds = seeds;
    o.threads = threads;
    return lab::replicate_seed_study(scenario, setup, o).report.dump();
  }
  return lab::replicate_study_with_posterior(scenario, setup, po).study.replication.dump();
}

// Runs a job (`run(control)`, which keeps its result where the caller reads it) on a thread of
// its own while this (the interpreter's main) thread waits, calling `progress(done, total)` and
// checking for Ctrl-C (PyErr_CheckSignals works only here) every 50 ms. Ctrl-C cancels the job,
// which keeps nothing, and re-raises KeyboardInterrupt.
void run_cancellable(const std::function<void(const lab::JobControl&)>& run, const py::object& progress) {
  std::atomic<bool> cancel{false};
  std::atomic<std::size_t> done{0}, total{0};
  std::mutex mutex;
  std::condition_variable finished_cv;
  bool finished = false;
  std::exception_ptr failure;
  lab::JobControl control;
  control.cancel = &cancel;
  control.progress = [&](std::size_t d, std::size_t t) {
    done = d;
    total = t;
  };
  std::thread worker([&] {
    try {
      run(control);
    } catch (...) {
      failure = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex);
    finished = true;
    finished_cv.notify_all();
  });
  std::size_t reported = std::numeric_limits<std::size_t>::max();
  const auto report_progress = [&] {
    if (!progress.is_none() && total > 0 && done != reported) {
      reported = done;
      progress(reported, total.load());
    }
  };
  try {
    while (true) {
      {
        py::gil_scoped_release release;
        std::unique_lock<std::mutex> lock(mutex);
        finished_cv.wait_for(lock, std::chrono::milliseconds(50), [&] { return finished; });
        if (finished)
          break;
      }
      if (PyErr_CheckSignals() != 0)
        throw py::error_already_set();
      report_progress();
    }
  } catch (...) {
    cancel = true;
    {
      py::gil_scoped_release release;
      worker.join();
    }
    throw; // KeyboardInterrupt (or whatever the progress callback raised)
  }
  worker.join();
  report_progress();
  if (failure)
    std::rethrow_exception(failure);
}

// The sweep as (preamble, columns): its rows typed by the library, no CSV text between.
py::tuple sweep_table(const std::string& path, const std::vector<std::string>& overrides,
                      const std::vector<std::string>& vary, int reps, const std::vector<std::string>& models,
                      double alpha, int threads, const std::string& posterior, bool allow_unconverged,
                      const py::object& progress, bool point) {
  lab::SweepJobOptions o;
  o.posterior = posterior;
  o.allow_unconverged = allow_unconverged;
  o.point = point;
  o.scenario_file = lab::scenario_file_or_shipped(path);
  o.overrides = overrides;
  o.vary = vary;
  o.reps = reps;
  o.models = models;
  o.alpha = alpha;
  o.threads = threads;
  o.table = true;
  lab::SweepJobResult result;
  run_cancellable(
      [&o, &result](const lab::JobControl& control) {
        result = lab::run_sweep_job(o, control, [](const std::string&) {});
      },
      progress);
  return py::make_tuple(result.preamble, table_columns(result.table));
}

// The sensitivity run's table as columns.
py::list sensitivity_table(const std::string& path, const std::vector<std::string>& overrides,
                           const std::vector<std::string>& vary, const std::string& method,
                           const std::string& function, int samples, int trajectories, int levels, int reps,
                           int bootstrap, bool second_order, const std::vector<std::string>& models,
                           double alpha, int threads, const std::string& posterior, double rho,
                           bool allow_unconverged, const py::object& progress) {
  lab::SensitivityOptions o;
  o.posterior = posterior;
  o.rho = rho;
  o.allow_unconverged = allow_unconverged;
  o.scenario_file = path;
  o.overrides = overrides;
  o.vary = vary;
  o.method = method;
  o.function = function;
  o.samples = samples;
  o.trajectories = trajectories;
  o.levels = levels;
  o.reps = reps;
  o.bootstrap = bootstrap;
  o.second_order = second_order;
  o.models = models;
  o.alpha = alpha;
  o.threads = threads;
  lab::Table table;
  run_cancellable([&o, &table](const lab::JobControl& control) { table = lab::run_sensitivity(o, control).table; },
                  progress);
  return table_columns(table);
}

// The plan's report, as the JSON `hrcsim plan --out` writes.
std::string plan_json(const std::string& path, const std::vector<std::string>& overrides,
                      const std::string& subjects, int reps, const std::string& posterior, bool point,
                      bool allow_unconverged, const std::string& targets, const std::string& function,
                      double effect, double sd, double alpha, std::uint64_t seed, bool seed_given, int threads,
                      const std::string& analysis) {
  lab::PlanOptions o;
  o.analysis = analysis;
  o.scenario_file = lab::scenario_file_or_shipped(path);
  o.overrides = overrides;
  o.subjects = subjects;
  o.reps = reps;
  o.posterior = posterior;
  o.point = point;
  o.allow_unconverged = allow_unconverged;
  o.targets_file = targets;
  o.function = function;
  o.effect = effect;
  o.sd = sd;
  o.alpha = alpha;
  o.seed = seed;
  o.seed_given = seed_given;
  o.threads = threads;
  std::string report;
  run_cancellable([&o, &report](const lab::JobControl& control) { report = lab::run_plan(o, control).report.dump(); },
                  py::none());
  return report;
}

// For scripts/bench_python.py: the same study as run_tables, timed inside the core alone (no
// NumPy arrays, no DataFrame), so the Python face's overhead can be measured side by side.
double time_core_run(const std::string& path, const std::vector<std::string>& overrides, int threads) {
  py::gil_scoped_release release;
  const auto start = std::chrono::steady_clock::now();
  const sim::Scenario scenario = load(path, overrides);
  lab::StudyTablesRequest request;
  request.threads = threads;
  const lab::StudyTables tables = lab::simulate_study_tables(scenario, request);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// One translator for every function: bad input (exit code 2 in the CLI) is InputError with the
// CLI's message, Interrupted is KeyboardInterrupt, anything else a RuntimeError.
void translate_errors(std::exception_ptr p) {
  try {
    if (p)
      std::rethrow_exception(p);
  } catch (const py::error_already_set&) {
    throw;
  } catch (const py::builtin_exception&) {
    throw;
  } catch (const std::exception& e) {
    const int code = lab::exit_code_of(e);
    if (code == lab::bad_input && input_error) {
      PyErr_SetString(input_error.ptr(), e.what());
    } else if (code == lab::interrupted) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    } else {
      PyErr_SetString(PyExc_RuntimeError, (std::string("internal error: ") + e.what()).c_str());
    }
  }
}

// P(Q <= q), P(Q > q) or the quantile, element by element over equal-length arrays; NaN where
// the parameters are outside the distribution's domain (as scipy.stats does).
enum class SrangeFunction { cdf, sf, ppf };
using Values = py::array_t<double, py::array::c_style | py::array::forcecast>;
py::array_t<double> srange_apply(SrangeFunction f, const Values& x, const Values& k, const Values& df) {
  const py::ssize_t n = x.size();
  if (k.size() != n || df.size() != n)
    throw lab::OptionError("srange: x, k and df must have the same size after broadcasting");
  py::array_t<double> out(n);
  const double *xs = x.data(), *ks = k.data(), *dfs = df.data();
  double* o = out.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t i = 0; i < n; ++i) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      if (!stats::in_domain(ks[i], dfs[i]) || std::isnan(xs[i])) {
        o[i] = nan;
        continue;
      }
      const stats::StudentizedRange d(ks[i], dfs[i]);
      switch (f) {
      case SrangeFunction::cdf:
        o[i] = stats::cdf(d, xs[i]);
        break;
      case SrangeFunction::sf:
        o[i] = stats::sf(d, xs[i]);
        break;
      case SrangeFunction::ppf:
        o[i] = xs[i] >= 0 && xs[i] <= 1 ? stats::quantile(d, xs[i]) : nan;
        break;
      }
    }
  }
  return out;
}

} // namespace

PYBIND11_MODULE(_hrcsim, m) {
  m.doc() = "hrcsim's C++ core; use the hrcsim package, not this module";
  py::register_exception_translator(&translate_errors);
  m.def("_set_input_error", [](py::object cls) { input_error = std::move(cls); });
  // Released at interpreter exit, while Python objects can still be released.
  py::module_::import("atexit").attr("register")(py::cpp_function([] { input_error = py::object(); }));

  m.def("shipped_file", &lab::shipped_file);
  // lab/limits.hpp's table: key -> (option, lo, hi), so the package checks the library's ranges.
  m.def("count_limits", [] {
    py::dict limits;
    for (const auto& l : lab::limits::all)
      limits[py::str(std::string(l.key))] = py::make_tuple(std::string(l.option), l.lo, l.hi);
    return limits;
  });
  // Its word options: key -> (option, [choices], the choices as the library's messages list
  // them), so the package checks the library's lists and words its refusals alike.
  m.def("choice_limits", [] {
    py::dict limits;
    for (const auto& l : lab::limits::all_choices) {
      py::list choices;
      for (const auto choice : l.choices)
        choices.append(std::string(choice));
      limits[py::str(std::string(l.key))] = py::make_tuple(std::string(l.option), choices, lab::choice_list(l));
    }
    return limits;
  });
  m.def("scenario_info", &scenario_info, py::arg("path"), py::arg("overrides"));
  m.def("run_tables", &run_tables, py::arg("path"), py::arg("overrides"), py::arg("tables"),
        py::arg("threads"));
  m.def("time_core_run", &time_core_run, py::arg("path"), py::arg("overrides"), py::arg("threads"));
  m.def("analyze_frame", &analyze_frame, py::arg("header"), py::arg("columns"), py::arg("source"),
        py::arg("subject"), py::arg("treatment"), py::arg("measures"), py::arg("design"), py::arg("alpha"),
        py::arg("conf"), py::arg("drop_incomplete"), py::arg("correction") = "auto",
        py::arg("subject_given") = true, py::arg("aggregate") = "none",
        py::arg("levels") = std::vector<std::string>{}, py::arg("within") = std::vector<std::string>{},
        py::arg("between") = std::vector<std::string>{}, py::arg("ids_restart") = false,
        py::arg("factor_levels") = std::map<std::string, std::vector<std::string>>{});
  m.def("replicate_json", &replicate_json, py::arg("path"), py::arg("overrides"), py::arg("seeds"),
        py::arg("threads"), py::arg("targets"), py::arg("seed_given"), py::arg("posterior"), py::arg("point"),
        py::arg("posterior_draws"), py::arg("allow_unconverged"));
  m.def("sweep_table", &sweep_table, py::arg("path"), py::arg("overrides"), py::arg("vary"), py::arg("reps"),
        py::arg("models"), py::arg("alpha"), py::arg("threads"), py::arg("posterior"),
        py::arg("allow_unconverged"), py::arg("progress"), py::arg("point") = false);
  m.def("sensitivity_table", &sensitivity_table, py::arg("path"), py::arg("overrides"), py::arg("vary"),
        py::arg("method"), py::arg("function"), py::arg("samples"), py::arg("trajectories"), py::arg("levels"),
        py::arg("reps"), py::arg("bootstrap"), py::arg("second_order"), py::arg("models"), py::arg("alpha"),
        py::arg("threads"), py::arg("posterior"), py::arg("rho"), py::arg("allow_unconverged"),
        py::arg("progress"));
  m.def("plan_json", &plan_json, py::arg("path"), py::arg("overrides"), py::arg("subjects"), py::arg("reps"),
        py::arg("posterior"), py::arg("point"), py::arg("allow_unconverged"), py::arg("targets"),
        py::arg("function"), py::arg("effect"), py::arg("sd"), py::arg("alpha"), py::arg("seed"),
        py::arg("seed_given"), py::arg("threads"), py::arg("analysis") = "paper");
  for (const auto& [name, f] : {std::pair{"srange_cdf", SrangeFunction::cdf},
                                std::pair{"srange_sf", SrangeFunction::sf},
                                std::pair{"srange_ppf", SrangeFunction::ppf}})
    m.def(name, [f = f](Values x, Values k, Values df) { return srange_apply(f, x, k, df); });
}
