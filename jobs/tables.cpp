#include "jobs/tables.hpp"

#include "common/format.hpp"
#include "common/parallel.hpp"
#include "lab/job.hpp"

#include <algorithm>
#include <limits>
#include <memory>
#include <sstream>

namespace hrcsim::lab {

using Type = Table::Type;

Table::Table(const std::vector<std::pair<std::string, Type>>& columns) {
  for (const auto& [name, type] : columns)
    columns_.push_back(Column{name, type, {}, {}, {}, {}});
}

std::size_t Table::size_of(const Column& c) {
  switch (c.type) {
  case Type::integer:
  case Type::boolean:
    return c.integers.size();
  case Type::real:
    return c.reals.size();
  case Type::text:
    return c.codes.size();
  }
  return 0;
}

void Table::add(std::size_t c, std::string_view text) {
  Column& col = columns_[c];
  // Few categories per column (models, actors, event kinds), so a linear search is the fastest.
  auto it = std::find(col.categories.begin(), col.categories.end(), text);
  if (it == col.categories.end()) {
    col.categories.emplace_back(text);
    it = col.categories.end() - 1;
  }
  col.codes.push_back(static_cast<std::uint32_t>(it - col.categories.begin()));
}

void Table::append(const Table& other) {
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    Column& col = columns_[c];
    const Column& from = other.columns_[c];
    col.integers.insert(col.integers.end(), from.integers.begin(), from.integers.end());
    col.reals.insert(col.reals.end(), from.reals.begin(), from.reals.end());
    for (std::uint32_t code : from.codes)
      add(c, from.categories[code]);
  }
}

void Table::write_header(std::ostream& out) const {
  for (std::size_t c = 0; c < columns_.size(); ++c)
    out << (c ? "," : "") << columns_[c].name;
  out << '\n';
}

void Table::write_rows(std::ostream& out, std::size_t first, const std::string& prefix) const {
  const std::size_t n = rows();
  std::string line;
  for (std::size_t r = first; r < n; ++r) {
    line = prefix;
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      const Column& col = columns_[c];
      if (c)
        line += ',';
      switch (col.type) {
      case Type::integer:
        line += std::to_string(col.integers[r]);
        break;
      case Type::real:
        line += format_number(col.reals[r]);
        break;
      case Type::text:
        line += col.categories[col.codes[r]];
        break;
      case Type::boolean:
        line += col.integers[r] ? "true" : "false";
        break;
      }
    }
    line += '\n';
    out << line;
  }
}

void Table::write_csv(std::ostream& out) const {
  write_header(out);
  write_rows(out);
}

std::string Table::csv() const {
  std::ostringstream out;
  write_csv(out);
  return out.str();
}

Table rounds_table() {
  return Table({{"subject", Type::integer},      {"round", Type::integer},
                {"model", Type::text},           {"speed_factor", Type::real},
                {"assembly_time", Type::real},   {"human_idle", Type::real},
                {"robot_idle", Type::real},      {"total_idle", Type::real},
                {"robot_hold", Type::real},      {"robot_wait", Type::real},
                {"secondary_chunks", Type::integer}, {"h_idle", Type::real},
                {"r_idle", Type::real},          {"c_act", Type::real},
                {"f_del", Type::real}});
}

Table cycles_table() {
  std::vector<std::pair<std::string, Type>> columns = {
      {"subject", Type::integer},      {"round", Type::integer},    {"model", Type::text},
      {"cycle", Type::integer},        {"ready_time", Type::real},  {"arrival_time", Type::real},
      {"handover_time", Type::real},   {"end_time", Type::real},    {"human_wait", Type::real},
      {"robot_hold", Type::real},      {"predicted_end", Type::real},
      {"prediction_error", Type::real}};
  for (const char* w : {"alpha", "beta", "gamma", "delta", "epsilon", "theta"})
    columns.emplace_back(w, Type::real);
  return Table(columns);
}

Table trace_table() {
  return Table({{"subject", Type::integer}, {"round", Type::integer}, {"model", Type::text},
                {"time", Type::real},       {"actor", Type::text},   {"kind", Type::text},
                {"cycle", Type::integer},   {"cube", Type::real}}); // real: NA where no B cube
}

Table timeline_table() {
  return Table({{"subject", Type::integer}, {"round", Type::integer}, {"model", Type::text},
                {"actor", Type::text},      {"state", Type::text},   {"start", Type::real},
                {"end", Type::real},        {"cycle", Type::integer}});
}

void add_round(Table& t, const RoundRow& x) {
  std::size_t c = 0;
  t.add(c++, std::int64_t{x.subject});
  t.add(c++, std::int64_t{x.round});
  t.add(c++, to_string(x.model));
  for (double v : {x.speed_factor, x.assembly_time, x.human_idle, x.robot_idle, x.total_idle,
                   x.robot_hold, x.robot_wait})
    t.add(c++, v);
  t.add(c++, std::int64_t{x.secondary_chunks});
  for (double v : {x.h_idle, x.r_idle, x.c_act, x.f_del})
    t.add(c++, v);
}

void add_cycles(Table& t, const SubjectRound& r) {
  const double na = std::numeric_limits<double>::quiet_NaN();
  for (const sim::CycleRecord& cy : r.result.cycles) {
    std::size_t c = 0;
    t.add(c++, std::int64_t{r.profile.subject});
    t.add(c++, std::int64_t{r.round});
    t.add(c++, to_string(r.model));
    t.add(c++, std::int64_t{cy.cycle});
    for (double v : {cy.ready_time, cy.arrival_time, cy.handover_time, cy.end_time,
                     cy.human_wait_s, cy.robot_hold_s, cy.predicted_end,
                     cy.end_time - cy.predicted_end})
      t.add(c++, v);
    if (cy.weights) {
      const auto& w = *cy.weights;
      for (double v : {w.alpha, w.beta, w.gamma, w.delta, w.epsilon, w.theta})
        t.add(c++, v);
    } else {
      for (int k = 0; k < 6; ++k)
        t.add(c++, na);
    }
  }
}

void add_trace_event(Table& t, int subject, int round, Model model, const sim::TraceEvent& e) {
  t.add(0, std::int64_t{subject});
  t.add(1, std::int64_t{round});
  t.add(2, to_string(model));
  t.add(3, e.time);
  t.add(4, e.actor);
  t.add(5, e.kind);
  t.add(6, std::int64_t{e.cycle});
  t.add(7, e.cube > 0 ? double(e.cube) : std::numeric_limits<double>::quiet_NaN()); // NA: no B cube
}

void add_timeline(Table& t, int subject, int round, Model model,
                  const std::vector<sim::Interval>& intervals) {
  for (const sim::Interval& iv : intervals) {
    t.add(0, std::int64_t{subject});
    t.add(1, std::int64_t{round});
    t.add(2, to_string(model));
    t.add(3, std::string_view(iv.actor));
    t.add(4, std::string_view(iv.state));
    t.add(5, iv.start);
    t.add(6, iv.end);
    t.add(7, std::int64_t{iv.cycle});
  }
}

void TraceTable::begin_round(int subject, int round, Model model) {
  subject_ = subject;
  round_ = round;
  model_ = model;
}

void TraceTable::on_event(const sim::TraceEvent& event) {
  add_trace_event(table_, subject_, round_, model_, event);
}

namespace {

StudyTables empty_tables(const StudyTablesRequest& request) {
  StudyTables t;
  t.rounds = rounds_table();
  if (request.cycles)
    t.cycles = cycles_table();
  if (request.trace)
    t.trace = trace_table();
  if (request.timeline)
    t.timeline = timeline_table();
  return t;
}

// Subjects [first, last] on a runner of their own.
StudyTables simulate_subjects(const Scenario& scenario, const StudyTablesRequest& request,
                              int first, int last) {
  StudyTables t = empty_tables(request);
  StudyRunner runner(scenario);
  TraceTee tee;
  TraceTable trace(t.trace);
  sim::TimelineRecorder timeline(
      [&t](int subject, int round, Model model, const std::vector<sim::Interval>& intervals) {
        add_timeline(t.timeline, subject, round, model, intervals);
      },
      scenario.human.proximity_slowdown > 0);
  if (request.trace)
    tee.add(&trace);
  if (request.timeline)
    tee.add(&timeline);
  if (!tee.empty())
    runner.set_trace(&tee);
  for (int subject = first; subject <= last; ++subject)
    runner.run_subject(0, subject, [&](const SubjectRound& r) {
      add_round(t.rounds, to_row(r));
      if (request.cycles)
        add_cycles(t.cycles, r);
    });
  return t;
}

} // namespace

void stream_study_tables(const Scenario& scenario, const StudyTablesRequest& request,
                         const std::function<void(const StudyTables& block)>& block) {
  const int subjects = scenario.study.subjects;
  const int threads = std::max(1, std::min(thread_count(request.threads), subjects));
  // Blocks of consecutive subjects, a few per thread so uneven rounds balance, at most 256
  // subjects each so memory stays bounded; simulated a wave at a time, handed on in order.
  const int per_block = std::clamp((subjects + threads * 8 - 1) / (threads * 8), 1, 256);
  const int blocks = (subjects + per_block - 1) / per_block;
  const int wave = threads * 8;
  for (int first_block = 0; first_block < blocks; first_block += wave) {
    const int in_wave = std::min(wave, blocks - first_block);
    std::vector<StudyTables> parts(static_cast<std::size_t>(in_wave));
    parallel_for(parts.size(), threads, [&](std::size_t b) {
      const int first = 1 + (first_block + static_cast<int>(b)) * per_block;
      const int last = std::min(subjects, first + per_block - 1);
      parts[b] = simulate_subjects(scenario, request, first, last);
      return true;
    });
    for (const StudyTables& p : parts)
      block(p);
  }
}

StudyTables simulate_study_tables(const Scenario& scenario, const StudyTablesRequest& request) {
  StudyTables all = empty_tables(request);
  stream_study_tables(scenario, request, [&all](const StudyTables& p) {
    all.rounds.append(p.rounds);
    all.cycles.append(p.cycles);
    all.trace.append(p.trace);
    all.timeline.append(p.timeline);
  });
  return all;
}

} // namespace hrcsim::lab
