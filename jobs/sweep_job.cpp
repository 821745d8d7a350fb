#include "jobs/sweep_job.hpp"

#include "common/atomic_file.hpp"
#include "common/format.hpp"
#include "common/hash.hpp"
#include "lab/cluster.hpp"
#include "jobs/farm.hpp"
#include "jobs/html_report.hpp"
#include "lab/limits.hpp"
#include "jobs/parts.hpp"
#include "lab/streams.hpp"
#include "jobs/tables.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace hrcsim::lab {

std::string sweep_csv_header(const std::vector<SweepAxis>& axes, bool posterior) {
  std::string s;
  for (const auto& a : axes)
    s += a.path + ',';
  return s + "kind,level,measure,n,mean,sd,ci_low,ci_high,significant_share" +
         (posterior ? ",q05,q95,prob_less\n" : "\n");
}

namespace {

using Type = Table::Type;

// The label as a T when the whole of it reads as one (std::from_chars: no sign, space or suffix
// beyond the number's own).
template <class T> std::optional<T> read_whole(const std::string& label) {
  T value{};
  const auto r = std::from_chars(label.data(), label.data() + label.size(), value);
  if (r.ec != std::errc() || r.ptr != label.data() + label.size())
    return std::nullopt;
  return value;
}

Type axis_type(const SweepAxis& axis) {
  const auto all = [&axis](auto reads) {
    return std::all_of(axis.labels.begin(), axis.labels.end(), [&](const std::string& l) { return reads(l).has_value(); });
  };
  if (all(read_whole<std::int64_t>))
    return Type::integer;
  if (all(read_whole<double>))
    return Type::real;
  return Type::text;
}

// A cell of an axis column typed by axis_type, so the label reads as its type.
void add_label(Table& table, std::size_t c, const std::string& label) {
  switch (table.columns()[c].type) {
  case Type::integer:
    table.add(c, *read_whole<std::int64_t>(label));
    break;
  case Type::real:
    table.add(c, *read_whole<double>(label));
    break;
  default: // text: no scenario value is a boolean
    table.add(c, std::string_view(label));
    break;
  }
}

const double not_applicable = std::numeric_limits<double>::quiet_NaN(); // written NA

// The point's rows into `table` from column `first` on (the columns after the axes).
void add_point_rows(Table& table, std::size_t first, const std::vector<std::string>& labels,
                    const PointResult& p, bool posterior) {
  const auto row = [&](std::string_view kind, std::string_view level, std::string_view measure, std::int64_t n,
                       double mean, double sd, double ci_low, double ci_high, double share, double q05, double q95,
                       double prob_less) {
    for (std::size_t a = 0; a < first; ++a)
      add_label(table, a, labels[a]);
    std::size_t c = first;
    table.add(c++, kind);
    table.add(c++, level);
    table.add(c++, measure);
    table.add(c++, n);
    for (double x : {mean, sd, ci_low, ci_high, share})
      table.add(c++, x);
    if (posterior)
      for (double x : {q05, q95, prob_less})
        table.add(c++, x);
  };
  for (const auto& m : p.models)
    row("model", to_string(m.model), m.measure, static_cast<std::int64_t>(m.n), m.mean, m.sd, m.ci_low, m.ci_high,
        not_applicable, m.q05, m.q95, not_applicable);
  for (const auto& c : p.comparisons)
    row("comparison", c.a + "-" + c.b, c.measure, static_cast<std::int64_t>(c.n), c.mean, c.sd, c.ci_low, c.ci_high,
        c.significant_share, c.q05, c.q95, c.prob_less);
}

std::vector<std::pair<std::string, Type>> point_columns(bool posterior) {
  std::vector<std::pair<std::string, Type>> columns = {
      {"kind", Type::text}, {"level", Type::text},  {"measure", Type::text}, {"n", Type::integer},
      {"mean", Type::real}, {"sd", Type::real},     {"ci_low", Type::real},  {"ci_high", Type::real},
      {"significant_share", Type::real}};
  if (posterior)
    for (const char* name : {"q05", "q95", "prob_less"})
      columns.emplace_back(name, Type::real);
  return columns;
}

} // namespace

std::string sweep_csv_rows(const PointResult& p, bool posterior) {
  // The labels go in as the prefix, as typed: the CSV shows them as the grid wrote them.
  Table rows(point_columns(posterior));
  add_point_rows(rows, 0, {}, p, posterior);
  std::string prefix;
  for (const auto& label : p.labels)
    prefix += label + ",";
  std::ostringstream out;
  rows.write_rows(out, 0, prefix);
  return out.str();
}

Table sweep_table(const std::vector<SweepAxis>& axes, bool posterior) {
  std::vector<std::pair<std::string, Type>> columns;
  for (const auto& a : axes)
    columns.emplace_back(a.path, axis_type(a));
  for (auto& c : point_columns(posterior))
    columns.push_back(std::move(c));
  return Table(columns);
}

void add_sweep_point(Table& table, const std::vector<SweepAxis>& axes, const PointResult& p, bool posterior) {
  add_point_rows(table, axes.size(), p.labels, p, posterior);
}

namespace {


nlohmann::json posterior_provenance(const SweepProblem& p) {
  if (!p.posterior)
    return nullptr;
  std::vector<std::string> swept;
  for (const auto& a : p.axes)
    swept.push_back(a.path);
  nlohmann::json j = p.posterior->provenance.to_json(static_cast<std::size_t>(p.reps));
  j["held_at_grid_value"] = held_draws(*p.posterior, swept);
  j["held_at_set_value"] = p.held_overrides;
  j["draws_per_point"] = j["draws"];
  j["common_draws"] = "replication r of every point uses draw r";
  return j;
}

// Everything the output bytes depend on: parts and journals carry it so they are never mixed up.
nlohmann::json sweep_identity(const SweepProblem& p, const std::string& csv_header) {
  const Scenario base = sim::scenario_from_json(p.scenario, p.source, p.overrides, p.base_dir);
  const std::string hash = fnv1a_hex(base.resolved.dump());
  nlohmann::json grid = nlohmann::json::array();
  for (const auto& a : p.axes)
    grid.push_back({{"path", a.path}, {"labels", a.labels}});
  nlohmann::json identity = {{"command", "sweep"}, {"scenario_hash", hash}, {"seed", base.study.seed},
                             {"grid", grid},       {"reps", p.reps},        {"alpha", p.alpha},
                             {"csv_header", csv_header},
                             // Parts written before common random numbers drew other humans:
                             // refused on --resume and merge rather than mixed in.
                             {"streams", "common-random-numbers"}};
  if (p.posterior)
    identity["posterior_hash"] =
        fnv1a_hex(nlohmann::json{p.posterior->paths, p.posterior->values, p.posterior->weights}.dump());
  return identity;
}

// The CSV's first line with a posterior: its provenance, as a comment every reader can skip.
std::string posterior_preamble(const SweepProblem& p) {
  return p.posterior ? "# posterior: " + posterior_provenance(p).dump() + "\n" : point_preamble;
}

std::size_t grid_size(const std::vector<SweepAxis>& axes) {
  std::size_t n = 1;
  for (const auto& a : axes)
    n *= a.values.size();
  return n;
}

SweepProblem make_problem(const SweepJobOptions& o) {
  check_count(limits::study_reps, o.reps);
  if (!(o.alpha >= 1e-12 && o.alpha <= 0.5))
    throw OptionError("--alpha: expected a number in [1e-12, 0.5], got " + format_number(o.alpha));
  if (o.vary.empty())
    throw OptionError("--vary: at least one axis is required (path=from:to:step or path=a,b,c)");
  SweepProblem problem;
  for (const auto& v : o.vary) {
    SweepAxis axis = parse_axis(v);
    for (const auto& earlier : problem.axes)
      if (earlier.path == axis.path)
        throw OptionError("--vary " + axis.path + " is given twice (" + earlier.path + "=" +
                          [&] {
                            std::string labels;
                            for (const auto& l : earlier.labels)
                              labels += (labels.empty() ? "" : ",") + l;
                            return labels;
                          }() +
                          " and " + v + "): give one axis per path");
    problem.axes.push_back(std::move(axis));
  }
  problem.scenario = sim::read_scenario_document(o.scenario_file, default_scenario_base());
  problem.source = o.scenario_file;
  problem.base_dir = std::filesystem::path(o.scenario_file).parent_path().string();
  problem.overrides = o.overrides;
  if (!o.models.empty())
    problem.overrides.push_back("study.models=" + nlohmann::json(o.models).dump());
  problem.reps = o.reps;
  problem.alpha = o.alpha;
  AnswerPosterior drawn = answer_posterior(
      o.posterior, o.point, o.scenario_file,
      sim::scenario_from_json(problem.scenario, problem.source, problem.overrides, problem.base_dir), o.overrides,
      o.allow_unconverged);
  problem.posterior = std::move(drawn.particles);
  problem.held_overrides = std::move(drawn.held_overrides);
  return problem;
}


// The options that cannot go together, and the output files writable, before any work.
void check_output_options(const SweepJobOptions& o) {
  const bool sharded = !o.shard.empty();
  if (sharded && !o.report.empty())
    throw PartError("--report cannot be combined with --shard (write it from the merged sweep's run)");
  if (sharded && !o.raw.empty())
    throw PartError("--raw cannot be combined with --shard (run the shard's points unsharded for raw rows)");
  if (o.resume && o.out.empty())
    throw PartError("--resume needs --out: the journal of finished points lives beside it");
  for (const std::string* path : {&o.out, &o.raw, &o.report})
    if (!path->empty())
      check_writable(*path);
}

// What the user is told about the posterior before the points run.
void warn_about_posterior(const SweepProblem& problem, const JobControl& control) {
  if (!problem.posterior || !control.warning)
    return;
  for (const auto& held : posterior_provenance(problem)["held_at_grid_value"].get<std::vector<std::string>>())
    control.warning("--vary " + held + " is a path --posterior draws: it is held at the grid value at "
                    "each point, the other unknowns drawn (stated in the CSV's first line)");
  if (!problem.posterior->provenance.converged)
    control.warning("using a posterior that did not converge (--allow-unconverged): " +
                    problem.posterior->provenance.in_words(static_cast<std::size_t>(problem.reps)));
}

// --raw: every subject-round of every point, written in grid and replication order as the
// points finish; committed at the end.
class RawRows {
public:
  RawRows(const std::string& path, const std::vector<SweepAxis>& axes) {
    if (path.empty())
      return;
    file_ = std::make_unique<AtomicFile>(path);
    for (const auto& a : axes)
      file_->stream() << a.path << ',';
    file_->stream() << "rep,";
    rounds_table().write_header(file_->stream());
  }
  bool wanted() const { return file_ != nullptr; }
  /// A replication's rows as the file's lines (computed where the replication ran).
  static std::string lines(const std::vector<std::string>& labels, int rep, const std::vector<RoundRow>& rows) {
    std::string prefix;
    for (const auto& label : labels)
      prefix += label + ",";
    prefix += std::to_string(rep) + ",";
    Table table = rounds_table();
    for (const auto& r : rows)
      add_round(table, r);
    std::ostringstream out;
    table.write_rows(out, 0, prefix);
    return out.str();
  }
  void write(const std::string& text) { file_->stream() << text; }
  void commit() {
    if (file_)
      file_->commit();
  }

private:
  std::unique_ptr<AtomicFile> file_;
};

// Without an output file, the CSV goes to its sink as points finish, in grid order (under
// mpirun, whole at the end). The header goes out with the first point, so a grid point that
// fails validation leaves the output empty rather than a header alone.
class PointSink {
public:
  PointSink(std::string csv_header, const std::function<void(const std::string&)>& csv, bool streaming)
      : header_(std::move(csv_header)), csv_(csv), streaming_(streaming) {}

  void stream(const std::string& rows) {
    if (!streaming_)
      return;
    if (!header_sent_)
      csv_(header_);
    header_sent_ = true;
    csv_(rows);
  }
  /// Finished points in grid order: the whole sweep, or a valid CSV of what an interrupt left.
  std::string whole_csv(const std::map<std::size_t, std::string>& finished) const {
    std::string text = header_;
    for (const auto& [point, rows] : finished)
      text += rows;
    return text;
  }
  /// What has not gone out yet (under mpirun everything; after an interrupt before any point
  /// finished, the header alone: still a valid, empty CSV).
  void flush(const std::map<std::size_t, std::string>& finished) {
    if (!streaming_)
      csv_(whole_csv(finished));
    else if (!header_sent_)
      csv_(header_);
  }

private:
  std::string header_;
  const std::function<void(const std::string&)>& csv_;
  bool streaming_;
  bool header_sent_ = false;
};

// What a finished point feeds beside its CSV rows, in grid order: the typed table and the raw
// file, with what is assembled and not yet handed on.
struct SweepOutputs {
  const SweepGrid& grid;
  const std::vector<SweepAxis>& axes;
  bool posterior;
  RawRows& raw;
  PointSink& sink;
  Table* table; ///< null: no typed table
  std::map<std::size_t, PointResult> for_table;
  std::map<std::size_t, std::string> for_raw;
};

// The sweep as lab::run_farm's work. A unit is one replication of one point, so a few points at
// many replications still keep every thread busy; its text is the replication's figures, then
// (--raw) its rows' lines. A point's replications fold in replication order into its rows.
FarmWork sweep_work(SweepOutputs& out, int reps) {
  FarmWork work;
  work.units_per_task = static_cast<std::size_t>(reps);
  work.compute = [&out](std::size_t point, std::size_t unit) {
    const int rep = static_cast<int>(unit);
    const SweepReplication r = out.grid.replicate(point, rep, out.raw.wanted());
    std::string text = out.grid.text_of(r);
    if (out.raw.wanted())
      text += '\n' + RawRows::lines(out.grid.labels(point), rep, r.rows);
    return text;
  };
  work.assemble = [&out](std::size_t point, std::vector<std::string>&& units) {
    std::vector<SweepReplication> replications;
    std::string raw_lines;
    for (const auto& text : units) {
      const auto newline = text.find('\n');
      replications.push_back(out.grid.read(text.substr(0, newline)));
      if (newline != std::string::npos)
        raw_lines += text.substr(newline + 1);
    }
    PointResult p = out.grid.summarize(point, replications);
    std::string rows = sweep_csv_rows(p, out.posterior);
    if (out.table)
      out.for_table.emplace(point, std::move(p));
    if (out.raw.wanted())
      out.for_raw.emplace(point, std::move(raw_lines));
    return rows;
  };
  work.in_order = [&out](std::size_t point, const std::string& rows) {
    out.sink.stream(rows);
    if (const auto it = out.for_table.find(point); it != out.for_table.end()) {
      add_sweep_point(*out.table, out.axes, it->second, out.posterior);
      out.for_table.erase(it);
    }
    if (const auto it = out.for_raw.find(point); it != out.for_raw.end()) {
      out.raw.write(it->second);
      out.for_raw.erase(it);
    }
  };
  return work;
}

// The finished points where they go: the part file of a shard, --out, or the stream's tail; and
// --report. Nothing but the stream's tail for an interrupted sweep, whose points are in the
// journal: --out is always whole.
void write_outputs(const SweepJobOptions& o, const SweepProblem& problem, const PartHeader& header,
                   const std::map<std::size_t, std::string>& finished, PointSink& sink, bool complete) {
  if (!o.shard.empty()) {
    if (complete)
      write_part_file(o.out, header, finished);
  } else if (!o.out.empty()) {
    if (complete)
      write_file_atomically(o.out, sink.whole_csv(finished));
  } else {
    sink.flush(finished);
  }
  if (complete && !o.report.empty())
    write_file_atomically(o.report, sweep_report_html(sim::scenario_from_json(problem.scenario, problem.source,
                                                                              problem.overrides, problem.base_dir),
                                                      sink.whole_csv(finished), problem.reps, o.command));
}

} // namespace

SweepJobResult run_sweep_job(const SweepJobOptions& o, const JobControl& control,
                             const std::function<void(const std::string&)>& csv) {
  SweepProblem problem = make_problem(o);
  const bool sharded = !o.shard.empty();
  const Shard shard = shard_option(o.shard, o.out);
  check_output_options(o);
  warn_about_posterior(problem, control);
  const bool posterior = problem.posterior != nullptr;
  // With a posterior the provenance line comes first; parts carry it in their header, so a
  // merged sweep starts with it too.
  const std::string csv_header = posterior_preamble(problem) + sweep_csv_header(problem.axes, posterior);
  const PartHeader header{sweep_identity(problem, csv_header), shard, grid_size(problem.axes)};
  const std::vector<std::size_t> wanted = header.shard.points(header.points_total);
  SweepJobResult result;
  result.points_wanted = wanted.size();
  if (o.table) {
    // Programming errors of a face, not the user's: the faces never ask for both.
    if (!o.out.empty() || sharded)
      throw std::logic_error("sweep: the typed table is for a sweep without --out or --shard");
    result.table = sweep_table(problem.axes, posterior);
    const std::string first_line = posterior_preamble(problem);
    result.preamble = first_line.substr(2, first_line.size() - 3);
  }

  // Under mpirun every rank gets here with the same problem. Rank 0 validates the whole grid
  // and warns; a worker validates the shard's points, any of which it may be handed.
  Cluster& cluster = Cluster::world();
  if (cluster.distributed() && !o.raw.empty())
    throw PartError("--raw is not available under mpirun (run the points you need on one rank)");
  if (cluster.distributed() && o.table)
    throw std::logic_error("sweep: the typed table is not made under mpirun");
  const bool worker = cluster.distributed() && cluster.rank() != 0;
  problem.points = wanted;
  problem.validate_all = !worker;
  const SweepGrid grid(problem, worker ? nullptr : control.warning);

  RawRows raw(worker ? "" : o.raw, problem.axes);
  PointSink sink(csv_header, csv, o.out.empty() && !cluster.distributed());
  SweepOutputs outputs{grid, problem.axes, posterior, raw, sink, o.table ? &result.table : nullptr, {}, {}};
  const FarmWork work = sweep_work(outputs, problem.reps);
  // With an output file, finished points go to a journal as they complete, so a killed or
  // interrupted sweep can be resumed.
  const std::string journal_path = o.out.empty() ? "" : o.out + ".journal";
  const FarmOptions farm{header.identity, header.points_total, header.shard, journal_path, o.resume,
                         thread_count(o.threads), "sweep"};
  const FarmRun run = run_farm(farm, work, control);
  if (run.worker) {
    result.worker = true;
    return result;
  }
  raw.commit();
  write_outputs(o, problem, header, run.texts, sink, run.complete);
  if (run.complete && !journal_path.empty())
    std::filesystem::remove(journal_path);
  result.points_kept = run.kept;
  if (!run.complete)
    throw interrupted_run(result.points_kept, wanted.size(), "points", journal_path, o.out);
  return result;
}

} // namespace hrcsim::lab
