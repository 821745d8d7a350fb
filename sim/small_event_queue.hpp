// SmallEventQueue: the future-event list of one work-cell round. A round never has more than a
// handful of pending events (the human's next pick and placement, the robot's next motion or
// chunk, a wake-up), so a flat array kept in order beats a heap with lazy cancellation: no
// sifting, no slot pool, the next event is the last entry, a cancel removes its entry at once.
// The order is the one of Simulation, (time, priority, insertion sequence), so a round runs the
// same events in the same order on either engine (tests/sim/work_cell_test.cpp compares them).
#pragma once

#include "sim/error.hpp"
#include "sim/detail/member_events.hpp"
#include "sim/simulation.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

namespace hrcsim::sim {

class SmallEventQueue : public detail::MemberEvents<SmallEventQueue> {
public:
  using Callback = Simulation::Callback;
  static constexpr std::size_t capacity = 16;

  double now() const { return now_; }
  std::uint64_t events_run() const { return events_run_; }
  std::size_t pending() const { return size_; }
  void set_event_limit(std::uint64_t max_events) { event_limit_ = max_events; }
  void reserve(std::size_t) {} // fixed capacity
  void stop() { stop_requested_ = true; }
  void reset() {
    now_ = 0;
    size_ = 0;
    next_seq_ = 1;
    events_run_ = 0;
    stop_requested_ = false;
  }

  EventId schedule_at(double time, Callback fn, void* context, std::uint64_t arg = 0,
                      int priority = 0) {
    if (!(time >= now_) || size_ == capacity) [[unlikely]]
      refuse(time);
    const std::uint64_t seq = next_seq_++;
    const Entry e{time, (std::uint64_t(priority) << 56) | seq, fn, context, arg};
    // Kept latest first, so the next event is the last entry: insertion shifts the few earlier
    // ones up (a new event usually lands near the end: the earliest of a handful).
    std::size_t i = size_++;
    while (i > 0 && earlier(entries_[i - 1], e)) {
      entries_[i] = entries_[i - 1];
      --i;
    }
    entries_[i] = e;
    return seq;
  }
  EventId schedule(double delay, Callback fn, void* context, std::uint64_t arg = 0,
                   int priority = 0) {
    if (!(delay >= 0.0)) [[unlikely]]
      refuse(-1.0);
    return schedule_at(now_ + delay, fn, context, arg, priority);
  }
  using detail::MemberEvents<SmallEventQueue>::schedule;
  using detail::MemberEvents<SmallEventQueue>::schedule_at;

  bool cancel(EventId id) {
    for (std::size_t i = 0; i < size_; ++i)
      if ((entries_[i].key & seq_mask) == id) {
        for (--size_; i < size_; ++i) // keep the order
          entries_[i] = entries_[i + 1];
        return true;
      }
    return false;
  }

  // An event the caller holds outside the list (the work cell's chain of secondary chunks) keeps
  // its place in the order with these: take a sequence number when it is scheduled, ask whether
  // it precedes the next listed event, and enter it (counted and limited as any other).

  /// The sequence number an event scheduled now would get (priority 0).
  EventId take_sequence() { return next_seq_++; }
  /// The order of events: by time, then priority and sequence (`key`: the priority in the top
  /// byte, so a priority-0 event's key is its sequence number).
  static bool in_order(double time_a, std::uint64_t key_a, double time_b, std::uint64_t key_b) {
    return time_a < time_b || (time_a == time_b && key_a < key_b);
  }
  /// Whether an event at `time` with sequence `id` (priority 0) runs before every listed one.
  bool precedes_next(double time, EventId id) const {
    return size_ == 0 || in_order(time, id, entries_[size_ - 1].time, entries_[size_ - 1].key);
  }
  /// Advances the clock to a held event's time, counting it (the event limit applies).
  void enter(double time) {
    if (events_run_ >= event_limit_) [[unlikely]]
      stop_at_limit();
    now_ = time;
    ++events_run_;
  }
  bool stopped() const { return stop_requested_; }
  /// Runs the next listed event; false when none is left or stop() was called.
  bool run_one() {
    if (size_ == 0 || stop_requested_)
      return false;
    const Entry e = entries_[--size_];
    enter(e.time);
    e.fn(e.context, e.arg);
    return true;
  }

  /// Runs events in (time, priority, sequence) order until none is left or stop() is called.
  void run() {
    stop_requested_ = false;
    while (run_one()) {
    }
  }

private:
  struct Entry {
    double time;
    std::uint64_t key; // priority in the top byte, then the insertion sequence
    Callback fn;
    void* context;
    std::uint64_t arg;
  };
  static constexpr std::uint64_t seq_mask = (std::uint64_t{1} << 56) - 1;
  static bool earlier(const Entry& a, const Entry& b) { return in_order(a.time, a.key, b.time, b.key); }
  // The error paths, out of line so that scheduling inlines into the work cell.
  [[noreturn, gnu::cold, gnu::noinline]] void refuse(double time) const {
    if (size_ == capacity)
      throw std::length_error("SmallEventQueue: more than 16 pending events in one round");
    throw std::invalid_argument("SmallEventQueue: time " + std::to_string(time) +
                                " is before now " + std::to_string(now_) + ", or a NaN or negative delay");
  }
  [[noreturn, gnu::cold, gnu::noinline]] void stop_at_limit() const {
    throw HorizonError("simulation stopped: more than " + std::to_string(event_limit_) +
                       " events (the model does not terminate, or the horizon is too small)");
  }

  std::array<Entry, capacity> entries_{};
  std::size_t size_ = 0;
  double now_ = 0;
  std::uint64_t next_seq_ = 1;
  std::uint64_t events_run_ = 0;
  std::uint64_t event_limit_ = std::numeric_limits<std::uint64_t>::max();
  bool stop_requested_ = false;
};

} // namespace hrcsim::sim
