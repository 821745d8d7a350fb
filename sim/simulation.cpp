#include "sim/simulation.hpp"

#include "sim/error.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hrcsim::sim {

namespace {
// Error paths out of line, so the scheduling fast path stays small.
[[noreturn, gnu::cold, gnu::noinline]] void bad_delay(double delay) {
  throw std::invalid_argument("Simulation::schedule: negative or NaN delay " +
                              std::to_string(delay));
}
[[noreturn, gnu::cold, gnu::noinline]] void bad_time(double time, double now) {
  throw std::invalid_argument("Simulation::schedule_at: time " + std::to_string(time) +
                              " is before now " + std::to_string(now) + " or NaN");
}
[[noreturn, gnu::cold, gnu::noinline]] void bad_priority(int priority) {
  throw std::invalid_argument("Simulation::schedule: priority " + std::to_string(priority) +
                              " outside 0.." + std::to_string(Simulation::max_priority));
}
[[noreturn, gnu::cold, gnu::noinline]] void sequence_exhausted() {
  throw std::overflow_error("Simulation: event sequence exhausted; call reset()");
}
} // namespace

EventId Simulation::schedule(double delay, Callback fn, void* context, std::uint64_t arg,
                             int priority) {
  if (!(delay >= 0.0)) [[unlikely]] // also rejects NaN
    bad_delay(delay);
  return schedule_at(now_ + delay, fn, context, arg, priority);
}

EventId Simulation::schedule_at(double time, Callback fn, void* context, std::uint64_t arg,
                                int priority) {
  if (!(time >= now_)) [[unlikely]]
    bad_time(time, now_);
  if (static_cast<unsigned>(priority) > static_cast<unsigned>(max_priority)) [[unlikely]]
    bad_priority(priority);
  if (next_seq_ > max_seq) [[unlikely]]
    sequence_exhausted();
  const std::uint32_t slot = acquire_slot();
  const std::uint64_t key = (std::uint64_t(priority) << (seq_bits + slot_bits)) |
                            (next_seq_++ << slot_bits) | slot;
  slots_[slot] = Slot{fn, context, arg, key};
  heap_.push_back(Entry{time, key});
  sift_up(heap_.size() - 1);
  ++pending_;
  return key;
}

bool Simulation::is_pending(EventId id) const {
  const std::uint64_t slot = id & slot_mask;
  return id != 0 && slot < slots_.size() && slots_[slot].key == id;
}

bool Simulation::cancel(EventId id) {
  if (!is_pending(id))
    return false;
  // The heap entry stays where it is and is skipped when it reaches the top (its key no longer
  // matches the slot's): cancelling is O(1) and the slot can be reused at once.
  const auto slot = static_cast<std::uint32_t>(id & slot_mask);
  slots_[slot].key = 0;
  free_slots_.push_back(slot);
  --pending_;
  return true;
}

std::uint32_t Simulation::acquire_slot() {
  if (!free_slots_.empty()) {
    const std::uint32_t slot = free_slots_.back();
    free_slots_.pop_back();
    return slot;
  }
  if (slots_.size() > slot_mask)
    throw std::length_error("Simulation: more than 2^24 pending events");
  slots_.push_back(Slot{});
  return static_cast<std::uint32_t>(slots_.size() - 1);
}

void Simulation::sift_up(std::size_t i) {
  const Entry moving = heap_[i];
  while (i > 0) {
    const std::size_t parent = (i - 1) / arity;
    if (!earlier(moving, heap_[parent]))
      break;
    heap_[i] = heap_[parent];
    i = parent;
  }
  heap_[i] = moving;
}

void Simulation::sift_down(std::size_t i) {
  const std::size_t n = heap_.size();
  const Entry moving = heap_[i];
  for (;;) {
    const std::size_t first = i * arity + 1;
    if (first >= n)
      break;
    std::size_t best = first;
    const std::size_t last = first + arity < n ? first + arity : n;
    for (std::size_t c = first + 1; c < last; ++c)
      if (earlier(heap_[c], heap_[best]))
        best = c;
    if (!earlier(heap_[best], moving))
      break;
    heap_[i] = heap_[best];
    i = best;
  }
  heap_[i] = moving;
}

void Simulation::pop_top() {
  heap_.front() = heap_.back();
  heap_.pop_back();
  if (!heap_.empty())
    sift_down(0);
}

void Simulation::drop_cancelled_top() {
  while (!heap_.empty() && slots_[heap_.front().key & slot_mask].key != heap_.front().key)
    pop_top();
}

double Simulation::peek_time() {
  drop_cancelled_top();
  return heap_.empty() ? std::numeric_limits<double>::infinity() : heap_.front().time;
}

void Simulation::check_event_limit() const {
  if (events_run_ >= event_limit_)
    throw HorizonError("simulation stopped: more than " + std::to_string(event_limit_) +
                       " events (the model does not terminate, or the horizon is too small)");
}

bool Simulation::step() {
  drop_cancelled_top();
  if (heap_.empty())
    return false;
  check_event_limit();
  const Entry top = heap_.front();
  const auto slot = static_cast<std::uint32_t>(top.key & slot_mask);
  const Slot action = slots_[slot];
  // Free the slot before running: the action may schedule (and so reuse it) or cancel itself.
  slots_[slot].key = 0;
  free_slots_.push_back(slot);
  --pending_;
  pop_top();
  now_ = top.time;
  ++events_run_;
  action.fn(action.context, action.arg);
  return true;
}

void Simulation::run() {
  stop_requested_ = false;
  while (!stop_requested_ && step()) {
  }
}

void Simulation::run_until(double t) {
  if (!(t >= now_))
    throw std::invalid_argument("Simulation::run_until: time " + std::to_string(t) +
                                " is before now " + std::to_string(now_) + " or NaN");
  stop_requested_ = false;
  while (!stop_requested_ && peek_time() <= t)
    step();
  if (!stop_requested_)
    now_ = t;
}

void Simulation::reset() {
  now_ = 0.0;
  stop_requested_ = false;
  next_seq_ = 1;
  pending_ = 0;
  events_run_ = 0;
  heap_.clear();
  slots_.clear();
  free_slots_.clear();
}

void Simulation::reserve(std::size_t n) {
  heap_.reserve(n);
  slots_.reserve(n);
  free_slots_.reserve(n);
}

} // namespace hrcsim::sim
