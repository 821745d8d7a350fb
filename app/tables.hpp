// Tidy CSV tables of simulated rounds: one row per subject-round, per cycle, or per trace event.
// Column names are the public interface that pandas and R scripts address.
#pragma once

#include "sim/experiment.hpp"
#include "sim/study.hpp"

#include <ostream>
#include <string>

namespace hrcsim::app {

void write_round_header(std::ostream& out);
void write_round_row(std::ostream& out, const sim::RoundRow& round);

void write_cycle_header(std::ostream& out);
void write_cycle_rows(std::ostream& out, const sim::SubjectRound& round);

/// Collects the trace of the current round as CSV rows (subject, round and model set per round).
class TraceTable final : public sim::TraceSink {
public:
  explicit TraceTable(std::ostream& out);
  void begin_round(int subject, int round, sim::Model model) override;
  void on_event(const sim::TraceEvent& event) override;

private:
  std::ostream& out_;
  std::string prefix_;
};

} // namespace hrcsim::app
