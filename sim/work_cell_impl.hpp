// The work cell's implementation, a template over its event engine. Included by work_cell.cpp
// (which instantiates it for Simulation) and by the benchmark (for its reference heap).
#pragma once

#include "sim/work_cell.hpp"

#include "common/format.hpp"
#include "sim/error.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace hrcsim::sim {

namespace work_cell_detail {
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

/// An engine that lets its caller hold an event outside its list (SmallEventQueue).
template <class E>
concept HoldsEvents = requires(E& e, const E& c, double t, EventId id) {
  e.take_sequence();
  c.precedes_next(t, id);
  E::in_order(t, id, t, id);
  e.enter(t);
  e.run_one();
  c.stopped();
};
} // namespace work_cell_detail

template <class Engine>
BasicWorkCell<Engine>::BasicWorkCell(const Scenario& scenario)
    : scenario_(scenario), cycles_(scenario.task.cycles),
      cubes_per_cycle_(scenario.task.cubes_per_cycle), pick_fraction_(scenario.human.pick_fraction),
      slowed_factor_(1.0 + scenario.human.proximity_slowdown), horizon_s_(scenario.limits.horizon_s),
      chunk_s_(scenario.robot.secondary_chunk_s) {
  sim_.reserve(16);
  result_.cycles.reserve(static_cast<std::size_t>(scenario.task.cycles));
}

template <class Engine>
const RoundResult& BasicWorkCell<Engine>::run_round(PacingPolicy& policy, std::span<const double> cube_times,
                                       TraceSink* trace) {
  const auto& task = scenario_.task;
  if (cube_times.size() != static_cast<std::size_t>(task.cycles * task.cubes_per_cycle))
    throw std::invalid_argument("WorkCell::run_round: expected " +
                                std::to_string(task.cycles * task.cubes_per_cycle) +
                                " cube times, got " + std::to_string(cube_times.size()));
  policy_ = &policy;
  trace_ = trace;
  cube_times_ = cube_times;
  policy.reset();
  sim_.reset();
  sim_.set_event_limit(scenario_.limits.max_events_per_round);
  human_ = {};
  robot_ = {};
  concurrent_ = joint_since_ = 0;
  human_.state = h_waiting;
  robot_.state = r_waiting;
  human_active_ = robot_active_ = false;
  cycle_ = picks_ = placed_ = deliveries_ = 0;
  cycle_start_ = ready_time_ = arrival_time_ = last_cube_s_ = 0;
  wake_ = 0;
  chunk_end_.pending = placement_.pending = false;
  ask_at_placements_ = !shortcuts_ || policy.observes_placements();
  chunks_until_ = -std::numeric_limits<double>::infinity();
  pick_events_.resize(static_cast<std::size_t>(task.cubes_per_cycle));
  for (int pick = 1; pick <= task.cubes_per_cycle; ++pick)
    pick_events_[static_cast<std::size_t>(pick - 1)] =
        !shortcuts_ || trace != nullptr || policy.observes_pick(pick);
  result_.secondary_chunks = 0;
  result_.cycles.clear();

  // Every model has the first cube brought at task start: there is nothing to pace against yet.
  start_delivery();
  try {
    run_events();
  } catch (const HorizonError&) {
    if (sim_.events_run() < scenario_.limits.max_events_per_round)
      throw; // the time horizon, already named
    // The engine's own message knows no scenario: say which value stopped the round.
    throw HorizonError(scenario_.source + ": limits.max_events_per_round: round stopped after " +
                       std::to_string(sim_.events_run()) + " events at t = " +
                       format_rounded(sim_.now()) +
                       " s; raise the limit or check for durations near zero");
  }
  if (human_.state != h_done)
    throw std::logic_error("WorkCell: round ended with the human in state " +
                           std::to_string(human_.state) + " (a policy never delivered)");
  return result_;
}

template <class Engine> void BasicWorkCell<Engine>::run_events() {
  if constexpr (work_cell_detail::HoldsEvents<Engine>) {
    while (!sim_.stopped()) {
      // The next event but chunk ends: the held placement, or the first listed event.
      const bool placement_next =
          placement_.pending && sim_.precedes_next(placement_.time, placement_.id);
      const HeldEvent* next = placement_next ? &placement_ : nullptr;
      if (chunk_end_.pending && precedes(chunk_end_, next)) {
        run_chunk_ends(next);
      } else if (placement_next) {
        placement_.pending = false;
        sim_.enter(placement_.time);
        on_cube_placed(static_cast<std::uint64_t>(placed_ + 1)); // cubes are placed in order
      } else if (!sim_.run_one()) {
        break;
      }
    }
  } else {
    sim_.run();
  }
}

template <class Engine> void BasicWorkCell<Engine>::emit(std::string_view actor, std::string_view kind, int cube) {
  // A delivery belongs to the cycle of the cube it brings (cycle k begins with cube A number k),
  // as in the timeline and cycles tables; every other event to the human's current cycle.
  const bool delivery = kind == "deliver_start" || kind == "arrive";
  trace_->on_event(TraceEvent{sim_.now(), actor, kind, delivery ? deliveries_ : cycle_, cube});
}

template <class Engine> void BasicWorkCell<Engine>::account_concurrency(double now) {
  if (human_active_ && robot_active_)
    concurrent_ += now - joint_since_;
  joint_since_ = now;
}

template <class Engine> void BasicWorkCell<Engine>::enter_human(Human next, double now) {
  account_concurrency(now);
  human_.enter(next, now);
  human_active_ = next == h_taking || next == h_attaching || next == h_cubes;
}

template <class Engine> void BasicWorkCell<Engine>::enter_robot(Robot next, double now) {
  account_concurrency(now);
  robot_.enter(next, now);
  robot_active_ = next != r_holding && next != r_waiting;
}

template <class Engine> void BasicWorkCell<Engine>::start_delivery() {
  if (deliveries_ >= cycles_)
    throw std::logic_error("WorkCell: a policy asked for a delivery with no cube left");
  if (!result_.cycles.empty())
    result_.cycles.back().predicted_end = policy_->predicted_ready();
  ++deliveries_;
  enter_robot(r_delivering, sim_.now());
  trace("robot", "deliver_start");
  sim_.template schedule<&BasicWorkCell::on_robot_arrived>(scenario_.robot.deliver_s, this);
}

template <class Engine> void BasicWorkCell<Engine>::on_robot_arrived(std::uint64_t) {
  enter_robot(r_holding, sim_.now());
  arrival_time_ = sim_.now();
  trace("robot", "arrive");
  if (human_.state == h_waiting)
    begin_handover();
}

template <class Engine> void BasicWorkCell<Engine>::begin_handover() {
  const double now = sim_.now();
  enter_human(h_taking, now);
  enter_robot(r_handover, now);
  ++cycle_;
  cycle_cubes_ = cube_times_.data() + static_cast<std::ptrdiff_t>(cycle_ - 1) * cubes_per_cycle_;
  picks_ = placed_ = 0;
  cycle_start_ = now;
  CycleRecord record;
  record.cycle = cycle_;
  record.ready_time = ready_time_;
  record.arrival_time = arrival_time_;
  record.handover_time = now;
  record.human_wait_s = now - ready_time_;
  record.robot_hold_s = now - arrival_time_;
  record.predicted_end = work_cell_detail::nan;
  result_.cycles.push_back(record);
  trace("human", "handover_start");
  ask(Trigger::cycle_start);
  sim_.template schedule<&BasicWorkCell::on_handover_done>(scenario_.human.take_s, this);
}

template <class Engine> void BasicWorkCell<Engine>::on_handover_done(std::uint64_t) {
  const double now = sim_.now();
  enter_human(h_attaching, now);
  enter_robot(r_returning, now);
  trace("human", "attach_start");
  sim_.template schedule<&BasicWorkCell::on_attach_done>(scenario_.human.attach_s, this);
  sim_.template schedule<&BasicWorkCell::on_robot_returned>(scenario_.robot.return_s, this);
}

template <class Engine> void BasicWorkCell<Engine>::on_attach_done(std::uint64_t) {
  enter_human(h_cubes, sim_.now());
  trace("human", "picking_start");
  ask(Trigger::picking_start);
  start_cube(1);
}

template <class Engine> void BasicWorkCell<Engine>::start_cube(int cube) {
  double d = cycle_cubes_[cube - 1];
  if (robot_.state == r_holding)
    d *= slowed_factor_;
  const double now = sim_.now();
  const double pick_at = now + pick_fraction_ * d;
  const bool pick_event = pick_events_[static_cast<std::size_t>(cube - 1)] != 0;
  if (pick_event)
    sim_.template schedule_at<&BasicWorkCell::on_cube_picked>(pick_at, this, static_cast<std::uint64_t>(cube));
  hold_or_schedule<&BasicWorkCell::on_cube_placed>(placement_, now + d, static_cast<std::uint64_t>(cube));
  last_cube_s_ = d;
  // Without the pick event, keep its one effect on a policy that ignores the pick: the waiting
  // robot's decision at the pick repeats the one in force (nothing it reads has changed), and
  // repeating it re-schedules the pending wake-up at the same time, after this placement. The
  // re-scheduling decides which runs first should the two fall at the very same time.
  if (!pick_event && wake_ != 0 && wake_at_ > pick_at) {
    sim_.cancel(wake_);
    wake_ = sim_.template schedule_at<&BasicWorkCell::on_wake>(wake_at_, this);
  }
}

template <class Engine> void BasicWorkCell<Engine>::on_cube_picked(std::uint64_t cube) {
  picks_ = static_cast<int>(cube); // cube k is picked after cube k - 1 was placed
  trace("human", "pick", static_cast<int>(cube));
  ask(Trigger::cube_picked);
}

template <class Engine> void BasicWorkCell<Engine>::on_cube_placed(std::uint64_t cube) {
  const double now = sim_.now();
  if (now > horizon_s_) [[unlikely]]
    past_horizon(now);
  ++placed_;
  picks_ = placed_; // its pick came first, scheduled or not
  trace("human", "place", static_cast<int>(cube));
  if (placed_ < cubes_per_cycle_) {
    if (ask_at_placements_ || robot_.state == r_waiting)
      ask(Trigger::cube_placed);
    start_cube(placed_ + 1);
    return;
  }
  CycleRecord& record = result_.cycles.back();
  record.end_time = now;
  if (cycle_ == cycles_) {
    ask(Trigger::cycle_end); // lets the policy score its last cycle
    if (const AdaptiveWeights* w = policy_->weights())
      record.weights = *w;
    finish();
    return;
  }
  enter_human(h_waiting, now);
  ready_time_ = now;
  ask(Trigger::cycle_end);
  if (const AdaptiveWeights* w = policy_->weights())
    result_.cycles.back().weights = *w;
  if (robot_.state == r_holding)
    begin_handover();
}

template <class Engine> void BasicWorkCell<Engine>::past_horizon(double now) const {
  throw HorizonError(scenario_.source + ": limits.horizon_s: round still running at t = " +
                     format_rounded(now) + " s; raise the horizon or check the durations");
}

template <class Engine> void BasicWorkCell<Engine>::on_robot_returned(std::uint64_t) {
  trace("robot", "returned");
  robot_becomes_free(Trigger::robot_free);
}

template <class Engine> void BasicWorkCell<Engine>::on_chunk_done(std::uint64_t) {
  ++result_.secondary_chunks;
  trace("robot", "chunk_done");
  const double now = sim_.now();
  if (chunk_promised(now)) {
    // The policy promised a chunk for this moment: what robot_becomes_free() and act() would do,
    // without the question. The robot's instant in r_waiting would add exactly 0 to its clock.
    start_chunk(now);
    return;
  }
  robot_becomes_free(Trigger::robot_free);
}

template <class Engine>
bool BasicWorkCell<Engine>::precedes(const HeldEvent& a, const HeldEvent* next) const {
  if constexpr (work_cell_detail::HoldsEvents<Engine>)
    return next == nullptr ? sim_.precedes_next(a.time, a.id)
                           : Engine::in_order(a.time, a.id, next->time, next->id);
  else
    return false; // an engine that holds nothing has no held event to order
}

template <class Engine> void BasicWorkCell<Engine>::run_chunk_ends(const HeldEvent* next) {
  if constexpr (work_cell_detail::HoldsEvents<Engine>) {
    // on_chunk_done() and start_chunk() for each promised chunk end before `next`, in place:
    // no trace, and the robot stays in r_secondary, so only its clock and the concurrency sum
    // move.
    do {
      const double now = chunk_end_.time;
      chunk_end_.pending = false;
      sim_.enter(now);
      if (trace_ != nullptr || !chunk_promised(now)) {
        on_chunk_done(0); // may schedule what comes next: the caller looks again
        return;
      }
      ++result_.secondary_chunks;
      enter_robot(r_secondary, now);
      chunk_end_ = {now + chunk_s_, sim_.take_sequence(), true};
    } while (precedes(chunk_end_, next));
  }
}

template <class Engine> void BasicWorkCell<Engine>::on_wake(std::uint64_t) {
  wake_ = 0;
  ask(Trigger::wake);
}

template <class Engine> void BasicWorkCell<Engine>::robot_becomes_free(Trigger trigger) {
  enter_robot(r_waiting, sim_.now());
  ask(trigger);
}

template <class Engine> void BasicWorkCell<Engine>::ask(Trigger trigger) {
  Observation o;
  o.trigger = trigger;
  o.now = sim_.now();
  o.cycle = cycle_;
  o.picks_in_cycle = picks_;
  o.placed_in_cycle = placed_;
  o.deliveries_started = deliveries_;
  o.cycle_start_time = cycle_start_;
  o.last_cube_s = last_cube_s_;
  o.robot_free = robot_.state == r_waiting;
  const Decision decision = policy_->decide(o);
  chunks_until_ = decision.chunks_until;
  if (o.robot_free && human_.state != h_done)
    act(decision);
}

template <class Engine> void BasicWorkCell<Engine>::act(const Decision& decision) {
  if (wake_ != 0) {
    sim_.cancel(wake_);
    wake_ = 0;
  }
  switch (decision.action) {
  case Decision::Action::deliver:
    start_delivery();
    return;
  case Decision::Action::secondary:
    start_chunk(sim_.now());
    return;
  case Decision::Action::wait:
    if (std::isfinite(decision.wake_at)) {
      wake_at_ = std::max(decision.wake_at, sim_.now());
      wake_ = sim_.template schedule_at<&BasicWorkCell::on_wake>(wake_at_, this);
    }
    return;
  }
}

template <class Engine> void BasicWorkCell<Engine>::start_chunk(double now) {
  enter_robot(r_secondary, now);
  trace("robot", "chunk_start");
  hold_or_schedule<&BasicWorkCell::on_chunk_done>(chunk_end_, now + chunk_s_);
}

template <class Engine>
template <auto Method>
void BasicWorkCell<Engine>::hold_or_schedule(HeldEvent& held, double time, std::uint64_t arg) {
  if constexpr (work_cell_detail::HoldsEvents<Engine>) {
    if (shortcuts_) {
      held = {time, sim_.take_sequence(), true};
      return;
    }
  }
  sim_.template schedule_at<Method>(time, this, arg);
}

template <class Engine> void BasicWorkCell<Engine>::finish() {
  const double end = sim_.now();
  enter_human(h_done, end);
  enter_robot(static_cast<Robot>(robot_.state), end);
  trace("human", "done");
  RoundResult& r = result_;
  r.assembly_time = end;
  r.human_idle = human_.total[h_waiting];
  r.human_busy = human_.total[h_taking] + human_.total[h_attaching] + human_.total[h_cubes];
  r.robot_hold = robot_.total[r_holding];
  r.robot_wait = robot_.total[r_waiting];
  r.robot_idle = r.robot_hold + r.robot_wait;
  r.robot_busy = robot_.total[r_delivering] + robot_.total[r_handover] +
                 robot_.total[r_returning] + robot_.total[r_secondary];
  r.concurrent_activity = concurrent_;
  r.functional_delay = 0;
  for (const CycleRecord& c : r.cycles)
    r.functional_delay += c.arrival_time - c.ready_time;
  r.events = sim_.events_run();
  // busy + idle = elapsed for each agent: the state clocks telescope, so only rounding differs.
  const double tolerance = 1e-9 * std::max(1.0, end);
  if (std::abs(r.human_busy + r.human_idle - end) > tolerance ||
      std::abs(r.robot_busy + r.robot_idle - end) > tolerance)
    throw std::logic_error("WorkCell: busy + idle != elapsed");
  sim_.stop();
}

} // namespace hrcsim::sim
