#include "sim/error.hpp"
#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <vector>

using hrcsim::sim::Simulation;

namespace {

// Records (time, tag) of each event it runs.
struct Log {
  Simulation* sim = nullptr;
  std::vector<std::pair<double, std::uint64_t>> seen = {};
  static void record(void* self, std::uint64_t tag) {
    auto* log = static_cast<Log*>(self);
    log->seen.emplace_back(log->sim->now(), tag);
  }
};

} // namespace

TEST(Simulation, SameTimeEventsRunInInsertionOrder) {
  Simulation sim;
  Log log{&sim};
  for (std::uint64_t tag = 0; tag < 50; ++tag)
    sim.schedule(5.0, &Log::record, &log, tag);
  sim.run();
  ASSERT_EQ(log.seen.size(), 50u);
  for (std::uint64_t tag = 0; tag < 50; ++tag)
    EXPECT_EQ(log.seen[tag].second, tag);
}

TEST(Simulation, LowerPriorityRunsFirstAtEqualTimes) {
  Simulation sim;
  Log log{&sim};
  sim.schedule(1.0, &Log::record, &log, 1, 5);
  sim.schedule(1.0, &Log::record, &log, 2, 0);
  sim.schedule(0.5, &Log::record, &log, 3, 15);
  sim.run();
  ASSERT_EQ(log.seen.size(), 3u);
  EXPECT_EQ(log.seen[0].second, 3u);
  EXPECT_EQ(log.seen[1].second, 2u);
  EXPECT_EQ(log.seen[2].second, 1u);
}

TEST(Simulation, CancelRemovesExactlyThatEvent) {
  Simulation sim;
  Log log{&sim};
  sim.schedule(1.0, &Log::record, &log, 1);
  const auto id = sim.schedule(2.0, &Log::record, &log, 2);
  sim.schedule(3.0, &Log::record, &log, 3);
  EXPECT_TRUE(sim.is_pending(id));
  EXPECT_TRUE(sim.cancel(id));
  EXPECT_FALSE(sim.is_pending(id));
  EXPECT_FALSE(sim.cancel(id)) << "a second cancel is a no-op";
  EXPECT_EQ(sim.pending(), 2u);
  sim.run();
  ASSERT_EQ(log.seen.size(), 2u);
  EXPECT_EQ(log.seen[0].second, 1u);
  EXPECT_EQ(log.seen[1].second, 3u);
  EXPECT_TRUE(sim.empty());
}

TEST(Simulation, CancelAfterRunIsRejectedEvenWhenTheSlotIsReused) {
  Simulation sim;
  Log log{&sim};
  const auto first = sim.schedule(1.0, &Log::record, &log, 1);
  sim.run();
  const auto second = sim.schedule(1.0, &Log::record, &log, 2); // reuses the freed slot
  EXPECT_NE(first, second);
  EXPECT_FALSE(sim.cancel(first));
  EXPECT_TRUE(sim.is_pending(second));
  sim.run();
  EXPECT_EQ(log.seen.back().second, 2u);
}

TEST(Simulation, RunUntilRunsEventsExactlyAtTheLimitAndSetsTheClock) {
  Simulation sim;
  Log log{&sim};
  sim.schedule(1.0, &Log::record, &log, 1);
  sim.schedule(2.0, &Log::record, &log, 2);
  sim.schedule(2.5, &Log::record, &log, 3);
  sim.run_until(2.0);
  ASSERT_EQ(log.seen.size(), 2u);
  EXPECT_EQ(sim.now(), 2.0);
  EXPECT_EQ(sim.pending(), 1u);
  sim.run_until(2.25);
  EXPECT_EQ(sim.now(), 2.25);
  EXPECT_EQ(log.seen.size(), 2u);
  EXPECT_THROW(sim.run_until(1.0), std::invalid_argument);
}

TEST(Simulation, ClockNeverGoesBackwardsUnderRandomLoad) {
  Simulation sim;
  std::mt19937_64 rng(7);
  // A hold model: 100 pending events, each reschedules itself at now + Exp(1).
  struct Hold {
    Simulation* sim;
    std::mt19937_64* rng;
    double last = 0;
    bool ok = true;
    static void fire(void* p, std::uint64_t left) {
      auto* h = static_cast<Hold*>(p);
      h->ok = h->ok && h->sim->now() >= h->last;
      h->last = h->sim->now();
      if (left > 0) {
        std::exponential_distribution<double> exp(1.0);
        h->sim->schedule(exp(*h->rng), &Hold::fire, h, left - 1);
      }
    }
  } hold{&sim, &rng};
  for (int i = 0; i < 100; ++i)
    sim.schedule(0.0, &Hold::fire, &hold, 200);
  sim.run();
  EXPECT_TRUE(hold.ok);
  EXPECT_EQ(sim.events_run(), 100u * 201u);
}

TEST(Simulation, ReusedEngineGivesTheSameRunAsAFreshOne) {
  auto run_once = [](Simulation& sim) {
    Log log{&sim};
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0.0, 10.0);
    for (std::uint64_t i = 0; i < 500; ++i)
      sim.schedule(std::floor(u(rng)), &Log::record, &log, i); // many ties
    std::vector<hrcsim::sim::EventId> ids;
    for (std::uint64_t i = 500; i < 600; ++i)
      ids.push_back(sim.schedule(u(rng), &Log::record, &log, i));
    for (std::size_t i = 0; i < ids.size(); i += 3)
      sim.cancel(ids[i]);
    sim.run();
    return log.seen;
  };
  Simulation reused;
  const auto first = run_once(reused);
  reused.reset();
  const auto second = run_once(reused);
  Simulation fresh;
  EXPECT_EQ(first, second);
  EXPECT_EQ(first, run_once(fresh));
  EXPECT_EQ(first.size(), 600u - 34u);
}

TEST(Simulation, RejectsNegativeOrNanDelaysAndBadPriorities) {
  Simulation sim;
  Log log{&sim};
  EXPECT_THROW(sim.schedule(-1.0, &Log::record, &log), std::invalid_argument);
  EXPECT_THROW(sim.schedule(std::nan(""), &Log::record, &log), std::invalid_argument);
  EXPECT_THROW(sim.schedule(1.0, &Log::record, &log, 0, 16), std::invalid_argument);
  EXPECT_THROW(sim.schedule(1.0, &Log::record, &log, 0, -1), std::invalid_argument);
}

TEST(Simulation, ExceptionsFromActionsPropagateOutOfRun) {
  Simulation sim;
  sim.schedule(1.0, +[](void*, std::uint64_t) { throw std::runtime_error("model failed"); },
               nullptr);
  EXPECT_THROW(sim.run(), std::runtime_error);
}

TEST(Simulation, EventLimitStopsARunawayModel) {
  Simulation sim;
  sim.set_event_limit(1000);
  struct Loop {
    static void fire(void* p, std::uint64_t) {
      static_cast<Simulation*>(p)->schedule(0.0, &Loop::fire, p);
    }
  };
  sim.schedule(0.0, &Loop::fire, &sim);
  EXPECT_THROW(sim.run(), hrcsim::sim::HorizonError);
  EXPECT_EQ(sim.events_run(), 1000u);
}

TEST(Simulation, StopReturnsAfterTheCurrentEventAndKeepsTheRest) {
  Simulation sim;
  Log log{&sim};
  sim.schedule(1.0, +[](void* p, std::uint64_t) { static_cast<Simulation*>(p)->stop(); }, &sim);
  sim.schedule(2.0, &Log::record, &log, 7);
  sim.run();
  EXPECT_EQ(sim.now(), 1.0);
  EXPECT_EQ(sim.pending(), 1u);
  sim.run();
  ASSERT_EQ(log.seen.size(), 1u);
  EXPECT_EQ(log.seen[0], std::make_pair(2.0, std::uint64_t{7}));
}

TEST(Simulation, MemberFunctionEvents) {
  struct Counter {
    int total = 0;
    void add(std::uint64_t n) { total += static_cast<int>(n); }
  } counter;
  Simulation sim;
  sim.schedule<&Counter::add>(1.0, &counter, 3);
  sim.schedule_at<&Counter::add>(2.0, &counter, 4);
  sim.run();
  EXPECT_EQ(counter.total, 7);
  EXPECT_EQ(sim.now(), 2.0);
}
