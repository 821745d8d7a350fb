// Simulation: a small, general discrete-event engine (simulated clock + future-event list).
// It knows nothing about robots or cubes; models schedule plain callbacks on it.
#pragma once

#include "sim/detail/member_events.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace hrcsim::sim {

/// Handle of a scheduled event; 0 never names an event.
using EventId = std::uint64_t;

/// A discrete-event simulation: clock, future-event list, schedule / cancel / step / run.
///
/// Events are ordered by (time, priority, insertion sequence): among events at the same time the
/// lower priority runs first and equal priorities run in the order they were scheduled, so a run is
/// fully deterministic. An action is a plain function pointer with a context pointer and a 64-bit
/// argument, stored by value: scheduling allocates nothing once the pool has grown, and running an
/// event is one indirect call. `reset()` keeps the capacity, so one Simulation serves many
/// replications without re-allocating. Not thread-safe: use one Simulation per thread.
/// An exception thrown by an action propagates out of step()/run()/run_until() unchanged.
class Simulation : public detail::MemberEvents<Simulation> {
public:
  using Callback = void (*)(void* context, std::uint64_t arg);

  /// Highest priority value accepted by schedule(); lower values run first at equal times.
  static constexpr int max_priority = 15;

  Simulation() = default;

  /// Current simulated time (starts at 0, never decreases).
  double now() const { return now_; }

  /// Schedules `fn(context, arg)` at now() + delay. Throws std::invalid_argument for a negative
  /// or NaN delay and for a priority outside 0..max_priority.
  EventId schedule(double delay, Callback fn, void* context, std::uint64_t arg = 0,
                   int priority = 0);

  /// Schedules at an absolute time >= now().
  EventId schedule_at(double time, Callback fn, void* context, std::uint64_t arg = 0,
                      int priority = 0);

  /// schedule<&T::method>(delay, object): a member function as an event without a wrapper object.
  using detail::MemberEvents<Simulation>::schedule;
  using detail::MemberEvents<Simulation>::schedule_at;

  /// Cancels a pending event. Returns false (and does nothing) if it already ran or was cancelled.
  bool cancel(EventId id);

  /// True if `id` names an event that is still pending.
  bool is_pending(EventId id) const;

  /// Runs the earliest pending event. Returns false if there was none.
  bool step();

  /// Runs events until none is left or the event horizon is reached.
  void run();

  /// Runs every event with time <= t (including ones those schedule at <= t), then sets now() = t.
  void run_until(double t);

  /// Makes the running run()/run_until() return after the current event (pending events stay).
  void stop() { stop_requested_ = true; }

  /// Time of the earliest pending event, or +infinity if none.
  double peek_time();

  bool empty() const { return pending_ == 0; }
  std::size_t pending() const { return pending_; }

  /// Number of events run since construction or the last reset().
  std::uint64_t events_run() const { return events_run_; }

  /// Guard against runaway models: run()/run_until()/step() throw HorizonError once more than
  /// `max_events` events have run since the last reset(). Default: no limit.
  void set_event_limit(std::uint64_t max_events) { event_limit_ = max_events; }

  /// Drops all pending events and sets the clock back to 0; keeps allocated capacity.
  void reset();

  /// Pre-allocates room for `n` simultaneously pending events.
  void reserve(std::size_t n);

private:
  // A heap entry is 16 bytes: the time and one key that packs priority, sequence and pool slot,
  // so ordering is a comparison of (double, uint64) and ties fall to priority, then FIFO.
  struct Entry {
    double time;
    std::uint64_t key;
  };
  struct Slot {
    Callback fn;
    void* context;
    std::uint64_t arg;
    std::uint64_t key; // key of the event occupying the slot; 0 when free or cancelled
  };

  static constexpr unsigned slot_bits = 24;
  static constexpr unsigned seq_bits = 36;
  static constexpr std::uint64_t slot_mask = (std::uint64_t{1} << slot_bits) - 1;
  static constexpr std::uint64_t max_seq = (std::uint64_t{1} << seq_bits) - 1;
  static constexpr std::size_t arity = 4; // 4-ary heap: half the depth of a binary heap


  static bool earlier(const Entry& a, const Entry& b) {
    return a.time < b.time || (a.time == b.time && a.key < b.key);
  }
  void sift_up(std::size_t i);
  void sift_down(std::size_t i);
  void pop_top();
  void drop_cancelled_top();
  std::uint32_t acquire_slot();
  void check_event_limit() const;

  double now_ = 0.0;
  bool stop_requested_ = false;
  std::uint64_t next_seq_ = 1;
  std::size_t pending_ = 0;
  std::uint64_t events_run_ = 0;
  std::uint64_t event_limit_ = std::numeric_limits<std::uint64_t>::max();
  std::vector<Entry> heap_;
  std::vector<Slot> slots_;
  std::vector<std::uint32_t> free_slots_;
};

} // namespace hrcsim::sim
