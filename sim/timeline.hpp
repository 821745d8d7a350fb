// Timelines: a round's trace events turned into one interval per agent state, the form a Gantt
// chart and the fluency metrics need (`hrcsim run --timeline-out`).
#pragma once

#include "sim/fluency.hpp"
#include "sim/work_cell.hpp"

#include <functional>
#include <vector>

namespace hrcsim::sim {

/// A TraceSink that rebuilds each round's state intervals from its events and hands the round's
/// timeline to `on_round` when the round ends, in start order. Zero-length intervals are dropped.
/// With `proximity_slowdown` (the scenario's human.proximity_slowdown > 0), B cubes begun while
/// the robot holds cube A at the handover point are the state "cubes_slowed": the work cell
/// slows exactly those.
class TimelineRecorder final : public TraceSink {
public:
  using RoundSink = std::function<void(int subject, int round, Model model,
                                       const std::vector<Interval>& timeline)>;
  explicit TimelineRecorder(RoundSink on_round, bool proximity_slowdown = false);

  void begin_round(int subject, int round, Model model) override;
  void on_event(const TraceEvent& event) override;

private:
  struct Agent {
    const char* actor;
    const char* state;
    double since = 0;
    int cycle = 0;
  };
  void enter(Agent& agent, const char* state, double now, int cycle);
  bool slowed() const;

  RoundSink on_round_;
  bool proximity_slowdown_ = false;
  bool robot_holding_ = false; // from the robot's arrival to the handover
  int subject_ = 0, round_ = 0;
  Model model_ = Model::timing;
  Agent human_{"human", "waiting"}, robot_{"robot", "waiting"};
  double last_place_ = 0;
  int deliveries_ = 0;
  std::vector<Interval> timeline_;
};

} // namespace hrcsim::sim
