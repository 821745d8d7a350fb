// Tidy tables of simulated rounds, held column by column: one row per subject-round, per cycle,
// per trace event or per agent state interval. The CLI writes them as CSV and the Python module
// hands the same columns to pandas as NumPy arrays, so both faces show the same cells. Column
// names are the public interface that pandas and R scripts address (README: Output columns).
#pragma once

#include "lab/experiment.hpp"
#include "sim/study.hpp"
#include "sim/timeline.hpp"

#include <cstdint>
#include <ostream>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace hrcsim::lab {

/// A table of typed columns of equal length. Text columns are dictionary-encoded (a code per row
/// into the column's categories, in order of first appearance), as pandas' Categorical is.
class Table {
public:
  enum class Type { integer, real, text, boolean };
  struct Column {
    std::string name;
    Type type;
    std::vector<std::int64_t> integers; ///< integer, and boolean as 0 or 1 (written false, true)
    std::vector<double> reals; ///< NaN is written "NA"
    std::vector<std::uint32_t> codes;
    std::vector<std::string> categories;
  };

  Table() = default;
  explicit Table(const std::vector<std::pair<std::string, Type>>& columns);

  std::size_t rows() const { return columns_.empty() ? 0 : size_of(columns_.front()); }
  const std::vector<Column>& columns() const { return columns_; }

  /// Appends one cell to column `c` (rows are built left to right, one column after another).
  void add(std::size_t c, std::int64_t value) { columns_[c].integers.push_back(value); }
  void add(std::size_t c, double value) { columns_[c].reals.push_back(value); }
  void add(std::size_t c, std::string_view text);
  void add(std::size_t c, bool value) { columns_[c].integers.push_back(value ? 1 : 0); }
  /// Text-typed strings must not reach add(c, bool): a string literal would convert to bool.
  void add(std::size_t c, const char* text) { add(c, std::string_view(text)); }

  /// Appends every row of `other`, which has the same columns.
  void append(const Table& other);

  /// The header line ("a,b,c\n").
  void write_header(std::ostream& out) const;
  /// Rows [first, rows()) as CSV lines, each after `prefix` (e.g. a sweep point's labels).
  void write_rows(std::ostream& out, std::size_t first = 0, const std::string& prefix = "") const;
  /// Header and every row.
  void write_csv(std::ostream& out) const;
  /// Header and every row, as text.
  std::string csv() const;

private:
  static std::size_t size_of(const Column& c);
  std::vector<Column> columns_;
};

/// Empty tables with the columns of results.csv, cycles.csv, the trace and the timeline.
Table rounds_table();
Table cycles_table();
Table trace_table();
Table timeline_table();

void add_round(Table& rounds, const RoundRow& round);
void add_cycles(Table& cycles, const sim::SubjectRound& round);
void add_trace_event(Table& trace, int subject, int round, Model model, const sim::TraceEvent& event);
void add_timeline(Table& timeline, int subject, int round, Model model,
                  const std::vector<sim::Interval>& intervals);

/// A TraceSink that appends every event to a trace table.
class TraceTable final : public sim::TraceSink {
public:
  explicit TraceTable(Table& table) : table_(table) {}
  void begin_round(int subject, int round, Model model) override;
  void on_event(const sim::TraceEvent& event) override;

private:
  Table& table_;
  int subject_ = 0, round_ = 0;
  Model model_ = Model::timing;
};

/// Forwards every trace event to several sinks (e.g. the trace table and the timeline).
class TraceTee final : public sim::TraceSink {
public:
  void add(sim::TraceSink* sink) { sinks_.push_back(sink); }
  bool empty() const { return sinks_.empty(); }
  void begin_round(int subject, int round, Model model) override {
    for (auto* s : sinks_)
      s->begin_round(subject, round, model);
  }
  void on_event(const sim::TraceEvent& event) override {
    for (auto* s : sinks_)
      s->on_event(event);
  }

private:
  std::vector<sim::TraceSink*> sinks_;
};

/// Which tables a study run produces besides the rounds.
struct StudyTablesRequest {
  bool cycles = false;
  bool trace = false;
  bool timeline = false;
  int threads = 1; ///< subjects are split over threads (0: all cores); the same tables for any count
};

struct StudyTables {
  Table rounds, cycles, trace, timeline; ///< the ones not requested are empty
};

/// Simulates replication 0 of the scenario's study (`hrcsim run`) into tables, in (subject,
/// round) order whatever the thread count.
StudyTables simulate_study_tables(const Scenario& scenario, const StudyTablesRequest& request);

/// The same rows in blocks of consecutive subjects (at most 256 each), handed to `block` in
/// subject order as soon as each is done: a caller that writes and drops them needs memory for a
/// few blocks per thread, whatever the number of subjects. Concatenated, the blocks are
/// simulate_study_tables().
void stream_study_tables(const Scenario& scenario, const StudyTablesRequest& request,
                         const std::function<void(const StudyTables& block)>& block);

} // namespace hrcsim::lab
