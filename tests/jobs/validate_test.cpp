// validate --leave-one-out on a small budget: one row per calibration target with an ordered
// predictive interval and the inside flag its numbers imply, the coverage that counts them, the
// non-target statements, the verdicts, and the same bytes for one and two threads.
#include "jobs/validate_job.hpp"

#include "jobs/parts.hpp"

#include "../support/cli.hpp"
#include "../support/scenarios.hpp"
#include "../support/small_posterior.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hrcsim::lab {
namespace {

ValidateOptions small(int threads) {
  ValidateOptions o;
  o.posterior = hrcsim::testing::small_posterior(threads);
  o.posterior.abc.particles = 20;
  o.posterior.abc.max_simulations = 200;
  // Fewer predictive draws under the sanitizers: the same code paths, a third of the studies.
  o.draws = hrcsim::testing::sanitized_build() ? 10 : 30;
  return o;
}

TEST(Validate, LeaveOneOutReportsEveryTargetWithItsPredictiveInterval) {
  const std::string dir = hrcsim::testing::fresh_dir("validate_loo");
  ValidateOptions o = small(2);
  o.out_dir = dir + "/loo";
  const ValidateRun run = run_leave_one_out(o);
  const auto& r = run.report;
  ASSERT_EQ(r["targets"].size(), 6u); // five stated percentages and the mean time
  std::size_t inside = 0;
  for (const auto& t : r["targets"]) {
    const double q05 = t["q05"], q50 = t["q50"], q95 = t["q95"], paper = t["paper"];
    EXPECT_LE(q05, q50) << t.dump();
    EXPECT_LE(q50, q95) << t.dump();
    EXPECT_EQ(t["inside_90"].get<bool>(), paper >= q05 && paper <= q95) << t.dump();
    inside += t["inside_90"].get<bool>() ? 1 : 0;
    EXPECT_TRUE(t["posterior"].contains("converged"));
  }
  EXPECT_EQ(r["targets"][0]["target"], "assembly_time: adaptive vs sensor (%)");
  EXPECT_EQ(r["targets"][5]["target"], "mean total assembly time (s)");
  EXPECT_EQ(r["coverage"]["inside"], inside);
  EXPECT_EQ(r["coverage"]["of"], 6);
  EXPECT_EQ(r["all_converged"], false) << "20 particles and 200 studies are no converged posterior";
  // The paper's two non-significant statements are among those predicted.
  int found = 0;
  for (const auto& s : r["statements"]) {
    const std::string claim = s["claim"];
    found += claim.find("block (subject) effect not significant (p = 0.192)") != std::string::npos ||
             claim.find("timing vs sensor not significant (p = 0.103)") != std::string::npos;
    EXPECT_LE(s["probability_95"][0].get<double>(), s["probability"].get<double>());
  }
  EXPECT_EQ(found, 2);
  EXPECT_TRUE(std::filesystem::exists(o.out_dir + "/loo.json"));
  // The same bytes on one thread.
  ValidateOptions one = small(1);
  EXPECT_EQ(run_leave_one_out(one).report.dump(), r.dump());
}

// Without the statements: the same rows, no posterior given every figure, and the stage count
// says n, not n + 1.
TEST(Validate, WithoutStatementsGivesTheSameRowsAndNoFinalPosterior) {
  ValidateOptions with = small(2);
  const nlohmann::json full = run_leave_one_out(with).report;
  ValidateOptions without = small(2);
  without.statements = false;
  std::vector<std::string> stages;
  const nlohmann::json rows = run_leave_one_out(without, {}, [&](const std::string& s) { stages.push_back(s); }).report;
  EXPECT_EQ(rows["targets"], full["targets"]);
  EXPECT_EQ(rows["coverage"], full["coverage"]);
  EXPECT_TRUE(rows["statements"].empty());
  EXPECT_TRUE(rows["posterior_given_all"].is_null());
  ASSERT_EQ(stages.size(), 6u);
  EXPECT_NE(stages.back().find("(6 of 6)"), std::string::npos) << stages.back();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Stopped as the third stage starts (as Ctrl-C would), the journal keeps the two finished stages;
// --resume runs only the rest and writes the bytes of an uninterrupted run, then drops the journal.
// A journal of another validation is refused with --resume, discarded with a warning without.
TEST(Validate, ResumeKeepsFinishedStagesAndGivesTheUninterruptedBytes) {
  const std::string dir = hrcsim::testing::fresh_dir("validate_resume");
  ValidateOptions whole = small(2);
  whole.out_dir = dir + "/whole";
  run_leave_one_out(whole);
  const std::string expected = slurp(whole.out_dir + "/loo.json");
  EXPECT_FALSE(std::filesystem::exists(dir + "/whole.journal")) << "a finished run leaves no journal";

  ValidateOptions cut = small(2);
  cut.out_dir = dir + "/cut/";
  std::atomic<bool> cancel{false};
  JobControl control;
  control.cancel = &cancel;
  int stages = 0;
  EXPECT_THROW(run_leave_one_out(cut, control, [&](const std::string&) {
                 if (++stages == 3)
                   cancel = true;
               }),
               Interrupted);
  EXPECT_FALSE(std::filesystem::exists(dir + "/cut/loo.json"));
  ASSERT_TRUE(std::filesystem::exists(dir + "/cut.journal")) << "beside the folder, not in it";

  cut.resume = true;
  std::vector<std::string> seen;
  run_leave_one_out(cut, {}, [&](const std::string& stage) { seen.push_back(stage); });
  ASSERT_EQ(seen.size(), 7u);
  EXPECT_NE(seen[0].find("kept from the journal"), std::string::npos) << seen[0];
  EXPECT_NE(seen[1].find("kept from the journal"), std::string::npos) << seen[1];
  EXPECT_EQ(seen[2].find("kept from the journal"), std::string::npos) << seen[2];
  EXPECT_EQ(slurp(dir + "/cut/loo.json"), expected);
  EXPECT_FALSE(std::filesystem::exists(dir + "/cut.journal"));

  // Another validation (more draws) against the first's journal.
  ValidateOptions other = small(2);
  other.out_dir = dir + "/other";
  cancel = false;
  stages = 0;
  EXPECT_THROW(run_leave_one_out(other, control, [&](const std::string&) {
                 if (++stages == 2)
                   cancel = true;
               }),
               Interrupted);
  other.draws = 31;
  other.resume = true;
  EXPECT_THROW(run_leave_one_out(other), PartError);
  other.resume = false;
  std::vector<std::string> warnings;
  JobControl warn;
  warn.warning = [&](const std::string& w) { warnings.push_back(w); };
  run_leave_one_out(other, warn);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("discarding the journal"), std::string::npos) << warnings[0];
}

TEST(Validate, RejectsTooFewTargetsAndFewDraws) {
  ValidateOptions o = small(1);
  o.draws = 5;
  EXPECT_THROW(run_leave_one_out(o), OptionError);
  PosteriorOptions p = small(1).posterior;
  p.leave_out = {"no such target"};
  EXPECT_THROW(run_posterior(p), OptionError);
}

} // namespace
} // namespace hrcsim::lab
