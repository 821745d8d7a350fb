#include "sim/timeline.hpp"

#include <algorithm>
#include <cstring>
#include <string_view>

namespace hrcsim::sim {

TimelineRecorder::TimelineRecorder(RoundSink on_round, bool proximity_slowdown)
    : on_round_(std::move(on_round)), proximity_slowdown_(proximity_slowdown) {}

void TimelineRecorder::begin_round(int subject, int round, Model model) {
  subject_ = subject;
  round_ = round;
  model_ = model;
  human_ = {"human", "waiting", 0, 1};
  robot_ = {"robot", "waiting", 0, 0};
  last_place_ = 0;
  deliveries_ = 0;
  robot_holding_ = false;
  timeline_.clear();
}

void TimelineRecorder::enter(Agent& agent, const char* state, double now, int cycle) {
  if (now > agent.since)
    timeline_.push_back({agent.actor, agent.state, agent.since, now, agent.cycle});
  agent.state = state;
  agent.since = now;
  agent.cycle = cycle;
}

bool TimelineRecorder::slowed() const { return proximity_slowdown_ && robot_holding_; }

void TimelineRecorder::on_event(const TraceEvent& e) {
  const double t = e.time;
  const std::string_view kind = e.kind;
  if (kind == "deliver_start") {
    ++deliveries_;
    enter(robot_, "delivering", t, deliveries_);
  } else if (kind == "arrive") {
    enter(robot_, "holding", t, deliveries_);
    robot_holding_ = true;
  } else if (kind == "handover_start") {
    robot_holding_ = false;
    // The cubes interval ended with the cycle's last placement; the human waited from then.
    if (std::strcmp(human_.state, "cubes") == 0 || std::strcmp(human_.state, "cubes_slowed") == 0)
      enter(human_, "waiting", last_place_, e.cycle);
    enter(human_, "taking", t, e.cycle);
    enter(robot_, "handover", t, e.cycle);
  } else if (kind == "attach_start") {
    enter(human_, "attaching", t, e.cycle);
    enter(robot_, "returning", t, e.cycle);
  } else if (kind == "picking_start") {
    enter(human_, slowed() ? "cubes_slowed" : "cubes", t, e.cycle);
  } else if (kind == "place") {
    last_place_ = t;
    // The next cube begins now; beside a holding robot it is slowed, and so is every later one of
    // the cycle (the robot holds until the handover, which waits for the cycle's last cube).
    if (slowed() && std::strcmp(human_.state, "cubes") == 0)
      enter(human_, "cubes_slowed", t, e.cycle);
  } else if (kind == "returned" || kind == "chunk_done") {
    enter(robot_, "waiting", t, robot_.cycle);
  } else if (kind == "chunk_start") {
    enter(robot_, "secondary", t, robot_.cycle);
  } else if (kind == "done") {
    enter(human_, "done", t, human_.cycle);
    enter(robot_, "done", t, robot_.cycle);
    // Intervals close in event order; readers want them in start order (stable: human first
    // where both agents change state at once, as the events come).
    std::stable_sort(timeline_.begin(), timeline_.end(),
                     [](const Interval& a, const Interval& b) { return a.start < b.start; });
    on_round_(subject_, round_, model_, timeline_);
  }
}

} // namespace hrcsim::sim
