// Experiment: one replication of the study as plain rows, and those rows as the long tables the
// statistics library analyses. The bridge between the simulator and stats/.
#pragma once

#include "lab/model_names.hpp"
#include "sim/scenario.hpp"
#include "sim/study.hpp"

#include "stats/long_table.hpp"

#include <string>
#include <vector>

namespace hrcsim::lab {

/// One subject-round's measures (a copy, unlike SubjectRound, so rows can be kept).
struct RoundRow {
  int subject = 0;
  int round = 0;
  Model model = Model::timing;
  double speed_factor = 1;
  double assembly_time = 0, human_idle = 0, robot_idle = 0, total_idle = 0;
  double robot_hold = 0, robot_wait = 0;
  int secondary_chunks = 0;
  /// Hoffman's (2019) objective fluency metrics, as shares of assembly_time: human idle (H-IDLE),
  /// robot idle (R-IDLE), concurrent activity (C-ACT), functional delay (F-DEL, signed).
  double h_idle = 0, r_idle = 0, c_act = 0, f_del = 0;
};

RoundRow to_row(const SubjectRound& round);

/// Simulates replication `replication` of the scenario's study on `runner`; `also`, if given,
/// sees every round as well (e.g. to write its cycles).
std::vector<RoundRow> run_replication(StudyRunner& runner, const Scenario& scenario,
                                      std::uint64_t replication,
                                      const StudyRunner::Sink* also = nullptr);

/// The measures a RoundRow carries, by the column names of the results CSV.
const std::vector<std::string>& measure_names();
double measure_value(const RoundRow& row, const std::string& measure);

/// One measure as a long table: subject "s<N>" as block, model name as treatment, levels in the
/// scenario's model order.
stats::LongTable to_long_table(const std::vector<RoundRow>& rows, const std::string& measure,
                               const std::vector<Model>& models, const std::string& source);

} // namespace hrcsim::lab
