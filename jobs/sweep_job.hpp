// A whole `sweep` job: the grid over a scenario file, its output CSV, shards (`K/N` into a part
// file), a journal beside the output so an interrupted or killed run resumes, MPI farming of
// points, and a raw table of every subject-round. The CLI and the Python module both run this.
#pragma once

#include "lab/job.hpp"
#include "lab/sweep.hpp"
#include "jobs/tables.hpp"

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace hrcsim::lab {

struct SweepJobOptions {
  std::string scenario_file;          ///< the scenario the grid varies
  std::vector<std::string> overrides; ///< "key.path=value", applied to every point first
  std::vector<std::string> vary;      ///< "path=from:to:step" or "path=a,b,c" (one axis each)
  int reps = 20;
  std::vector<std::string> models; ///< empty: the scenario's
  int threads = 0;                 ///< 0: all cores
  double alpha = 0.05;
  std::string out;   ///< the summary CSV (or, with `shard`, the part file); empty: `csv` sink
  std::string raw;   ///< every subject-round, streamed to this file
  std::string shard; ///< "K/N", or empty for the whole grid
  bool resume = false; ///< keep the points the journal `out`.journal holds
  /// particles.csv of `hrcsim posterior`: replication r of every point draws its unknowns from
  /// it (draw r); the CSV gains q05, q95 (90 % posterior predictive interval) and prob_less, and
  /// a first line "# posterior: {provenance JSON}" (read with comment='#' / comment.char='#').
  /// A swept path the posterior draws is held at its grid value (the provenance lists it).
  std::string posterior;
  /// Use a posterior that did not converge (else OptionError naming its reasons).
  bool allow_unconverged = false;
  /// Answer at the scenario's own values: today's point sweep, whose intervals are Monte Carlo
  /// precision at one parameter point. Without it (and without `posterior`) a sweep of the
  /// shipped paper scenario answers over the shipped posterior (data/posterior/particles.csv);
  /// a sweep of another scenario file answers at its point and says so.
  bool point = false;
  /// A self-contained HTML report of the finished sweep (jobs/html_report.hpp); not with `shard`.
  std::string report;
  std::string command; ///< the command line the report quotes (empty: none)
  /// Also hand back the rows as typed columns (SweepJobResult::table): the Python module's
  /// DataFrame, with no CSV text between. Not with `out`, `shard` or under MPI.
  bool table = false;
};

struct SweepJobResult {
  std::size_t points_wanted = 0; ///< in this shard
  std::size_t points_kept = 0;   ///< finished (earlier runs' included)
  bool worker = false;           ///< an MPI worker rank: computed points, wrote nothing
  /// With SweepJobOptions::table: the CSV's cells as columns, in its order (sweep_table).
  Table table;
  /// The CSV's first line without its "# " and newline ("posterior: {...}" or "point: ..."), or
  /// empty: what the rows' intervals describe.
  std::string preamble;
};

/// The CSV header of a sweep over `axes` (with the posterior columns q05, q95, prob_less).
std::string sweep_csv_header(const std::vector<SweepAxis>& axes, bool posterior = false);
/// The first line of a point sweep's CSV: what its intervals are and are not.
inline constexpr const char* point_preamble =
    "# point: Monte Carlo precision at one parameter point (the scenario's values); the unknowns' "
    "uncertainty is not in these intervals (sweep without --point answers over the posterior)\n";

/// A finished point's CSV rows (kind = model, then kind = comparison).
std::string sweep_csv_rows(const PointResult& point, bool posterior = false);

/// The empty typed table of a sweep's CSV: a column per axis, typed as its labels all read
/// (integer, else real, else text: the types pandas.read_csv and R's read.csv infer from the
/// CSV), then the columns sweep_csv_header names.
Table sweep_table(const std::vector<SweepAxis>& axes, bool posterior = false);
/// Appends a finished point's rows to a table made by sweep_table (`axes` as given to it).
void add_sweep_point(Table& table, const std::vector<SweepAxis>& axes, const PointResult& point,
                     bool posterior = false);

/// Runs the job. Without `out`, the CSV goes to `csv` in pieces as points finish, in grid order
/// (under MPI, whole at the end); with it, to the file, written atomically when the sweep
/// completes. Throws Interrupted when `control.cancel` is set, after keeping the finished points
/// in the journal `out`.journal that `resume` continues (`out` itself is not written: a file
/// there is always a whole sweep); OptionError for a --vary path given twice, an unconverged
/// posterior, or a --set of a path the posterior draws; ScenarioError / PartError / OutputError
/// for bad input, before any simulation where it can be known then.
SweepJobResult run_sweep_job(const SweepJobOptions& options, const JobControl& control,
                             const std::function<void(const std::string&)>& csv);

} // namespace hrcsim::lab
