// lab::run_farm with tasks made of units, and lab::farm_units beneath it: a task's text is
// assembled from its units in unit order, tasks go out in task order, progress counts units, a
// stop loses only the task it cut, and the texts are the same at any thread count.
#include "jobs/farm.hpp"
#include "jobs/parts.hpp"
#include "lab/unit_farm.hpp"

#include "../support/cli.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <string>
#include <vector>

using namespace hrcsim::lab;

namespace {

// Task t, unit u: "t.u"; a task's text its units joined by '+', so any misordering shows.
FarmWork joined_units(std::size_t per_task) {
  FarmWork work;
  work.units_per_task = per_task;
  work.compute = [](std::size_t task, std::size_t unit) { return std::to_string(task) + "." + std::to_string(unit); };
  work.assemble = [](std::size_t, std::vector<std::string>&& units) {
    std::string text;
    for (const auto& u : units)
      text += (text.empty() ? "" : "+") + u;
    return text;
  };
  return work;
}

FarmOptions options(std::size_t tasks, int threads, const std::string& journal = "") {
  FarmOptions o;
  o.identity = {{"test", "farm"}};
  o.tasks = tasks;
  o.threads = threads;
  o.journal = journal;
  return o;
}

} // namespace

TEST(Farm, TasksAreAssembledFromTheirUnitsInOrderAtAnyThreadCount) {
  for (int threads : {1, 2, 5}) {
    FarmWork work = joined_units(4);
    std::vector<std::size_t> order;
    work.in_order = [&](std::size_t task, const std::string& text) {
      order.push_back(task);
      EXPECT_EQ(text, std::to_string(task) + ".0+" + std::to_string(task) + ".1+" + std::to_string(task) + ".2+" +
                          std::to_string(task) + ".3");
    };
    std::vector<std::size_t> progress;
    JobControl control;
    control.progress = [&](std::size_t done, std::size_t total) {
      EXPECT_EQ(total, 24u);
      progress.push_back(done);
    };
    const FarmRun run = run_farm(options(6, threads), work, control);
    EXPECT_TRUE(run.complete);
    EXPECT_EQ(run.texts.size(), 6u);
    EXPECT_EQ(run.texts.at(5), "5.0+5.1+5.2+5.3");
    EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5})) << threads << " threads";
    ASSERT_EQ(progress.size(), 24u); // one call a unit, counting up
    for (std::size_t i = 0; i < progress.size(); ++i)
      EXPECT_EQ(progress[i], i + 1);
  }
}

TEST(Farm, OneShardsTasksOnly) {
  FarmOptions o = options(7, 2);
  o.shard = Shard{2, 3}; // tasks 1 and 4 (every third from the second)
  const FarmRun run = run_farm(o, joined_units(2), {});
  EXPECT_EQ(run.wanted, 2u);
  ASSERT_EQ(run.texts.size(), 2u);
  EXPECT_EQ(run.texts.at(1), "1.0+1.1");
  EXPECT_EQ(run.texts.at(4), "4.0+4.1");
}

TEST(Farm, AStopKeepsWholeTasksAndAResumeComputesOnlyTheRest) {
  const std::string dir = hrcsim::testing::fresh_dir("farm_stop");
  const std::string journal = dir + "/run.journal";
  std::atomic<bool> stop{false};
  JobControl control;
  control.cancel = &stop;
  control.progress = [&](std::size_t done, std::size_t) {
    if (done == 7)
      stop = true; // one thread: units finish in order, so task 2 has one of its three units
  };
  const FarmRun first = run_farm(options(5, 1, journal), joined_units(3), control);
  EXPECT_FALSE(first.complete);
  EXPECT_EQ(first.texts.size(), 2u);
  EXPECT_EQ(read_part(journal).rows.size(), 2u); // the cut task is not journalled

  FarmWork work = joined_units(3);
  std::mutex mutex;
  std::vector<std::size_t> computed_tasks;
  const auto compute = work.compute;
  work.compute = [&](std::size_t task, std::size_t unit) {
    std::lock_guard<std::mutex> lock(mutex);
    if (unit == 0)
      computed_tasks.push_back(task);
    return compute(task, unit);
  };
  std::vector<std::size_t> order;
  work.in_order = [&](std::size_t task, const std::string&) { order.push_back(task); };
  std::vector<std::size_t> progress;
  JobControl resumed;
  resumed.progress = [&](std::size_t done, std::size_t) { progress.push_back(done); };
  FarmOptions o = options(5, 2, journal);
  o.resume = true;
  const FarmRun second = run_farm(o, work, resumed);
  EXPECT_TRUE(second.complete);
  EXPECT_EQ(second.resumed, 2u);
  std::sort(computed_tasks.begin(), computed_tasks.end());
  EXPECT_EQ(computed_tasks, (std::vector<std::size_t>{2, 3, 4}));
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4})); // the journal's tasks first
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.front(), 6u); // the two resumed tasks' units
  EXPECT_EQ(progress.back(), 15u);
  const FarmRun whole = run_farm(options(5, 3), joined_units(3), {});
  EXPECT_EQ(second.texts, whole.texts);
}

TEST(Farm, AUnitThatThrowsFailsTheRun) {
  FarmWork work = joined_units(2);
  work.compute = [](std::size_t task, std::size_t unit) -> std::string {
    if (task == 3 && unit == 1)
      throw std::runtime_error("unit 3.1 failed");
    return "x";
  };
  EXPECT_THROW(
      {
        try {
          run_farm(options(5, 2), work, {});
        } catch (const std::runtime_error& e) {
          EXPECT_STREQ(e.what(), "unit 3.1 failed");
          throw;
        }
      },
      std::runtime_error);
}

TEST(UnitFarm, ABatchHoldsEveryUnitByIndexAndAStopLeavesItIncomplete) {
  const auto square = [](std::size_t i) { return std::to_string(i * i); };
  const UnitBatch batch = farm_batch(50, 3, square);
  ASSERT_TRUE(batch.complete);
  ASSERT_EQ(batch.texts.size(), 50u);
  for (std::size_t i = 0; i < 50; ++i)
    EXPECT_EQ(batch.texts[i], std::to_string(i * i));
  std::atomic<bool> stop{true};
  const UnitBatch stopped = farm_batch(50, 2, square, &stop);
  EXPECT_FALSE(stopped.complete);
}

TEST(Farm, TasksOfUnevenSizeAreEachAssembledWhole) {
  // Blocks of 4 over 10 items: 4, 4, 2 units.
  FarmWork work = joined_units(0);
  work.units_in = [](std::size_t task) { return task < 2 ? std::size_t{4} : std::size_t{2}; };
  std::vector<std::size_t> progress;
  JobControl control;
  control.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 10u);
    progress.push_back(done);
  };
  const FarmRun run = run_farm(options(3, 3), work, control);
  ASSERT_TRUE(run.complete);
  EXPECT_EQ(run.texts.at(0), "0.0+0.1+0.2+0.3");
  EXPECT_EQ(run.texts.at(1), "1.0+1.1+1.2+1.3");
  EXPECT_EQ(run.texts.at(2), "2.0+2.1");
  EXPECT_EQ(progress.size(), 10u);
  EXPECT_EQ(progress.back(), 10u);
  work.units_in = [](std::size_t task) { return task == 1 ? std::size_t{0} : std::size_t{1}; };
  EXPECT_THROW(run_farm(options(3, 1), work, {}), std::logic_error);
}

TEST(Farm, TextsDroppedOnceHandedOnStillJournalAndResume) {
  // keep_texts = false: each task's text goes to in_order and is dropped; the journal still
  // holds every finished task, resumed ones included, and a resume hands them on first.
  const std::string dir = hrcsim::testing::fresh_dir("farm_drop");
  const std::string journal = dir + "/run.journal";
  FarmOptions o = options(4, 1, journal);
  o.keep_texts = false;
  std::atomic<bool> stop{false};
  JobControl control;
  control.cancel = &stop;
  control.progress = [&](std::size_t done, std::size_t) {
    if (done == 4)
      stop = true; // two tasks of two units
  };
  FarmWork work = joined_units(2);
  std::vector<std::string> seen;
  work.in_order = [&](std::size_t, const std::string& text) { seen.push_back(text); };
  const FarmRun first = run_farm(o, work, control);
  EXPECT_FALSE(first.complete);
  EXPECT_EQ(first.kept, 2u);
  EXPECT_TRUE(first.texts.empty());
  EXPECT_EQ(seen, (std::vector<std::string>{"0.0+0.1", "1.0+1.1"}));
  seen.clear();
  o.resume = true;
  const FarmRun second = run_farm(o, work, {});
  EXPECT_TRUE(second.complete);
  EXPECT_EQ(second.kept, 4u);
  EXPECT_TRUE(second.texts.empty());
  EXPECT_EQ(seen, (std::vector<std::string>{"0.0+0.1", "1.0+1.1", "2.0+2.1", "3.0+3.1"}));
  EXPECT_EQ(read_part(journal).rows.size(), 4u); // the resumed tasks were written back first
}
