#include "lab/experiment.hpp"

#include "sim/fluency.hpp"

#include <stdexcept>

namespace hrcsim::lab {

RoundRow to_row(const SubjectRound& r) {
  RoundRow row;
  row.subject = r.profile.subject;
  row.round = r.round;
  row.model = r.model;
  row.speed_factor = r.profile.speed_factor;
  row.assembly_time = r.result.assembly_time;
  row.human_idle = r.result.human_idle;
  row.robot_idle = r.result.robot_idle;
  row.total_idle = r.result.total_idle();
  row.robot_hold = r.result.robot_hold;
  row.robot_wait = r.result.robot_wait;
  row.secondary_chunks = r.result.secondary_chunks;
  const sim::Fluency f = sim::fluency_of(r.result);
  row.h_idle = f.h_idle;
  row.r_idle = f.r_idle;
  row.c_act = f.c_act;
  row.f_del = f.f_del;
  return row;
}

std::vector<RoundRow> run_replication(StudyRunner& runner, const Scenario& s,
                                      std::uint64_t replication, const StudyRunner::Sink* also) {
  std::vector<RoundRow> rows;
  rows.reserve(static_cast<std::size_t>(s.study.subjects) * s.study.models.size());
  runner.run(replication, [&rows, also](const SubjectRound& r) {
    rows.push_back(to_row(r));
    if (also)
      (*also)(r);
  });
  return rows;
}

namespace {
// Every measure a RoundRow carries, by its results.csv column name, in column order.
using Measure = std::pair<std::string, double RoundRow::*>;
const std::vector<Measure>& measures() {
  static const std::vector<Measure> all = {
      {"assembly_time", &RoundRow::assembly_time}, {"human_idle", &RoundRow::human_idle},
      {"robot_idle", &RoundRow::robot_idle},       {"total_idle", &RoundRow::total_idle},
      {"h_idle", &RoundRow::h_idle},               {"r_idle", &RoundRow::r_idle},
      {"c_act", &RoundRow::c_act},                 {"f_del", &RoundRow::f_del}};
  return all;
}
} // namespace

const std::vector<std::string>& measure_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& m : measures())
      n.push_back(m.first);
    return n;
  }();
  return names;
}

double measure_value(const RoundRow& row, const std::string& measure) {
  for (const auto& [name, member] : measures())
    if (name == measure)
      return row.*member;
  throw std::invalid_argument("unknown measure " + measure);
}

stats::LongTable to_long_table(const std::vector<RoundRow>& rows, const std::string& measure,
                               const std::vector<Model>& models, const std::string& source) {
  stats::LongTable t;
  t.source = source;
  t.measure = measure;
  std::vector<std::size_t> level_of_model(3, 0);
  for (std::size_t i = 0; i < models.size(); ++i) {
    t.levels.emplace_back(to_string(models[i]));
    level_of_model[static_cast<std::size_t>(models[i])] = i;
  }
  int last_subject = -1;
  for (const RoundRow& r : rows) {
    if (r.subject != last_subject) {
      // Appended rather than "s" + to_string(...): GCC 12 warns falsely (-Wrestrict) on that.
      std::string name = "s";
      name += std::to_string(r.subject);
      t.subjects.push_back(std::move(name));
      last_subject = r.subject;
    }
    t.level_of.push_back(level_of_model[static_cast<std::size_t>(r.model)]);
    t.subject_of.push_back(t.subjects.size() - 1);
    t.values.push_back(measure_value(r, measure));
    t.lines.push_back(0);
  }
  return t;
}

} // namespace hrcsim::lab
