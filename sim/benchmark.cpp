#include "sim/benchmark.hpp"

#include "sim/random.hpp"
#include "sim/simulation.hpp"
#include "sim/study.hpp"
#include "sim/work_cell_impl.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <thread>

namespace hrcsim::sim {

namespace {

using Clock = std::chrono::steady_clock;

// The reference: a plain binary heap of (time, seq, function pointer) plus the context and
// argument the work cell's events need, through std::push_heap / std::pop_heap. Cancelled
// events are skipped by a flag per sequence number. This is the few-dozen-line engine any
// simulation starts with; hrcsim's engine must beat it.
class ReferenceEngine {
public:
  using Callback = void (*)(void*, std::uint64_t);
  double now() const { return now_; }
  template <auto Method, class T> std::uint64_t schedule(double delay, T* object, std::uint64_t arg = 0) {
    return schedule_at<Method>(now_ + delay, object, arg);
  }
  template <auto Method, class T> std::uint64_t schedule_at(double time, T* object, std::uint64_t arg = 0) {
    return push(time, [](void* o, std::uint64_t a) { (static_cast<T*>(o)->*Method)(a); }, object, arg);
  }
  std::uint64_t push(double time, Callback fn, void* context, std::uint64_t arg) {
    heap_.push_back({time, seq_, fn, context, arg});
    std::push_heap(heap_.begin(), heap_.end(), later);
    cancelled_.push_back(0);
    return seq_++;
  }
  bool cancel(std::uint64_t id) {
    if (id >= cancelled_.size() || cancelled_[id])
      return false;
    cancelled_[id] = 1;
    return true;
  }
  void run() {
    stop_ = false;
    while (!stop_ && !heap_.empty()) {
      std::pop_heap(heap_.begin(), heap_.end(), later);
      const Item item = heap_.back();
      heap_.pop_back();
      if (cancelled_[item.seq])
        continue;
      cancelled_[item.seq] = 1; // ran: a later cancel is a no-op
      now_ = item.time;
      ++events_;
      item.fn(item.context, item.arg);
    }
  }
  void stop() { stop_ = true; }
  void reset() {
    heap_.clear();
    cancelled_.clear();
    now_ = 0;
    seq_ = 0;
    events_ = 0;
  }
  void reserve(std::size_t n) { heap_.reserve(n); }
  void set_event_limit(std::uint64_t) {}
  std::uint64_t events_run() const { return events_; }
  std::size_t size() const { return heap_.size(); }

private:
  struct Item {
    double time;
    std::uint64_t seq;
    Callback fn;
    void* context;
    std::uint64_t arg;
  };
  static bool later(const Item& a, const Item& b) {
    return a.time > b.time || (a.time == b.time && a.seq > b.seq);
  }
  std::vector<Item> heap_;
  std::vector<char> cancelled_;
  double now_ = 0;
  std::uint64_t seq_ = 0, events_ = 0;
  bool stop_ = false;
};

// Exp(1) draws shared by both engines, cycled: the RNG is not what is being measured.
const std::vector<double>& exponentials() {
  static const std::vector<double> table = [] {
    std::mt19937_64 rng(12345);
    std::exponential_distribution<double> exp(1.0);
    std::vector<double> t(1 << 16);
    for (auto& x : t)
      x = exp(rng);
    return t;
  }();
  return table;
}

template <class Engine> struct Hold {
  Engine* engine;
  std::size_t next = 0;
  std::uint64_t left = 0;
  void fire(std::uint64_t) {
    if (left == 0) {
      engine->stop();
      return;
    }
    --left;
    const auto& e = exponentials();
    engine->template schedule<&Hold::fire>(e[next++ & (e.size() - 1)], this);
  }
};

template <class Engine> double hold_rate(std::size_t pending, std::size_t events, int repeats) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < repeats; ++r) {
    Engine engine;
    engine.reserve(pending + 1);
    Hold<Engine> hold{&engine};
    hold.left = pending; // seeding: each call schedules one of the `pending` events
    for (std::size_t i = 0; i < pending; ++i)
      hold.fire(0);
    hold.left = events;
    const auto start = Clock::now();
    engine.run();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - start).count());
  }
  return static_cast<double>(events) / best;
}

// The study loop without StudyRunner, so it can run on any engine's work cell.
template <class Engine> std::uint64_t study_events(const Scenario& s, int first, int count) {
  BasicWorkCell<Engine> cell(s);
  std::vector<std::unique_ptr<PacingPolicy>> policies;
  for (Model m : {Model::timing, Model::sensor, Model::adaptive})
    policies.push_back(make_policy(m, s));
  std::vector<double> cubes;
  std::uint64_t events = 0;
  for (int rep = first; rep < first + count; ++rep)
    for (int subject = 1; subject <= s.study.subjects; ++subject) {
      const SubjectProfile profile = sim::draw_subject(s, static_cast<std::uint64_t>(rep), subject);
      for (std::size_t r = 0; r < profile.order.size(); ++r) {
        sim::draw_cube_times(s, profile, static_cast<std::uint64_t>(rep), static_cast<int>(r) + 1, cubes);
        events += cell.run_round(*policies[static_cast<std::size_t>(profile.order[r])], cubes).events;
      }
    }
  return events;
}

template <class Engine>
std::pair<double, std::uint64_t> timed_study(const Scenario& s, int replications, int threads,
                                             int repeats) {
  double best = std::numeric_limits<double>::infinity();
  std::uint64_t events = 0;
  for (int r = 0; r < repeats; ++r) {
    std::vector<std::uint64_t> counts(static_cast<std::size_t>(threads), 0);
    const auto start = Clock::now();
    std::vector<std::thread> pool;
    const int per = (replications + threads - 1) / threads;
    for (int t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        const int first = t * per, count = std::max(0, std::min(per, replications - first));
        counts[static_cast<std::size_t>(t)] = study_events<Engine>(s, first, count);
      });
    for (auto& th : pool)
      th.join();
    best = std::min(best, std::chrono::duration<double>(Clock::now() - start).count());
    events = 0;
    for (auto c : counts)
      events += c;
  }
  return {best, events};
}

} // namespace

std::vector<HoldFigure> bench_hold(const std::vector<std::size_t>& sizes, std::size_t events,
                                   int repeats) {
  std::vector<HoldFigure> out;
  for (std::size_t n : sizes) {
    const std::size_t e = std::max(events, 4 * n);
    out.push_back({n, hold_rate<Simulation>(n, e, repeats), hold_rate<ReferenceEngine>(n, e, repeats)});
  }
  return out;
}

StudyTiming time_study(const Scenario& s, int replications, int threads) {
  const auto [seconds, events] = timed_study<SmallEventQueue>(s, replications, threads, 1);
  return {seconds,
          static_cast<double>(replications) * s.study.subjects * static_cast<double>(s.study.models.size()),
          static_cast<double>(events)};
}

StudyFigure bench_study(const Scenario& s, int replications, int threads, int repeats) {
  StudyFigure f;
  f.replications = replications;
  f.threads = threads;
  const double rounds = static_cast<double>(replications) * s.study.subjects *
                        static_cast<double>(s.study.models.size());
  const auto [t1, e1] = timed_study<SmallEventQueue>(s, replications, 1, repeats);
  f.events_per_s = static_cast<double>(e1) / t1;
  f.subject_rounds_per_s = rounds / t1;
  f.events_per_round = static_cast<double>(e1) / rounds;
  const auto [tn, en] = timed_study<SmallEventQueue>(s, replications, threads, repeats);
  f.threaded_events_per_s = static_cast<double>(en) / tn;
  f.threaded_subject_rounds_per_s = rounds / tn;
  const auto [tr, er] = timed_study<ReferenceEngine>(s, replications, 1, repeats);
  f.reference_events_per_s = static_cast<double>(er) / tr;
  return f;
}

} // namespace hrcsim::sim
