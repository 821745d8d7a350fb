// The posterior's verdict: each rule fails on a population made to fail it, and a healthy one
// passes; the numbers in the reasons are the population's own.
#include "lab/posterior_verdict.hpp"

#include "../support/cli.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrcsim::lab {
namespace {

AbcResult population(std::vector<double> weights, std::vector<double> tolerances, bool budget = false) {
  AbcResult r;
  r.weights = std::move(weights);
  r.particles.assign(r.weights.size(), {0.0});
  for (std::size_t g = 0; g < tolerances.size(); ++g) {
    AbcGeneration gen;
    gen.index = static_cast<int>(g);
    gen.tolerance = tolerances[g];
    gen.acceptance_rate = 0.1;
    r.generations.push_back(gen);
  }
  r.budget_exhausted = budget;
  r.stopped = budget ? "the simulation budget ran out" : "the acceptance rate fell";
  return r;
}

constexpr double inf = std::numeric_limits<double>::infinity();

TEST(PosteriorVerdict, EvenWeightsAndALevelledScheduleConverge) {
  const PosteriorVerdict v = judge_posterior(population(std::vector<double>(500, 1.0 / 500), {inf, 10, 5, 4.9}));
  EXPECT_TRUE(v.converged) << v.in_words();
  EXPECT_NEAR(v.ess, 500, 1e-9);
  EXPECT_NEAR(v.ess_fraction, 1, 1e-12);
  EXPECT_NEAR(v.tolerance_trend, 0.1 / 5, 1e-12);
  EXPECT_EQ(v.in_words().rfind("verdict: converged (ESS 500 of 500 particles", 0), 0u) << v.in_words();
}

// A recycled pool is judged against the population per generation, not against the pool, which
// recycling fills with light particles of earlier generations: 2400 pooled particles whose ESS
// is 300 are 30 % of the 1000 per generation and pass; the same weights without the pool's
// record (12.5 % of 2400) fail.
TEST(PosteriorVerdict, ARecycledPoolIsJudgedByItsPopulationPerGeneration) {
  // 300 particles of equal weight carry everything (ESS 300); 2100 weigh almost nothing.
  std::vector<double> w(2400, 1e-12);
  for (std::size_t i = 0; i < 300; ++i)
    w[i] = (1 - 2100 * 1e-12) / 300;
  AbcResult pooled = population(w, {inf, 10, 5, 4.9});
  pooled.recycled_per_generation = {0, 700, 700, 1000};
  const PosteriorVerdict v = judge_posterior(pooled);
  EXPECT_NEAR(v.ess, 300, 1e-3);
  EXPECT_EQ(v.population, 1000u);
  EXPECT_NEAR(v.ess_fraction, 0.3, 1e-6);
  EXPECT_TRUE(v.converged) << v.in_words();
  EXPECT_EQ(v.in_words().rfind("verdict: converged (ESS 300 of 2400 pooled particles (30 % of the 1000 per generation)", 0), 0u)
      << v.in_words();
  EXPECT_EQ(v.to_json()["population"], 1000);
  // A pool's ESS can exceed one generation's size: then it is said as a multiple, not over 100 %.
  AbcResult rich = population(std::vector<double>(2400, 1.0 / 2400), {inf, 10, 5, 4.9});
  rich.recycled_per_generation = {0, 700, 700, 1000};
  EXPECT_NE(judge_posterior(rich).in_words().find("(ESS 2400 of 2400 pooled particles (2.4 times the 1000 per generation)"),
            std::string::npos)
      << judge_posterior(rich).in_words();
  const PosteriorVerdict unpooled = judge_posterior(population(w, {inf, 10, 5, 4.9}));
  EXPECT_FALSE(unpooled.converged);
  EXPECT_FALSE(unpooled.to_json().contains("population"));
  pooled.recycled_per_generation.back() = 2000; // a population of 2000: 300 is 15 %, below 20 %
  const PosteriorVerdict thin = judge_posterior(pooled);
  ASSERT_EQ(thin.reasons.size(), 1u);
  EXPECT_EQ(thin.reasons[0],
            "ESS 300 of 2400 pooled particles is below 400 (20 % of the 2000 per generation, and at least 100)");
}

TEST(PosteriorVerdict, OneHeavyParticleFailsTwoRules) {
  // 200 particles, one with 54 % of the weight (the small-budget run).
  std::vector<double> w(200, 0.46 / 199);
  w[7] = 0.54;
  const PosteriorVerdict v = judge_posterior(population(w, {inf, 50, 30, 20}));
  EXPECT_FALSE(v.converged);
  ASSERT_EQ(v.reasons.size(), 2u);
  // ESS = 1 / (0.54^2 + 199 (0.46/199)^2) = 1 / (0.2916 + 0.00106) = 3.42
  EXPECT_NEAR(v.ess, 1 / (0.54 * 0.54 + 0.46 * 0.46 / 199), 1e-9);
  EXPECT_EQ(v.reasons[0], "ESS 3.42 of 200 particles is below 100 (20 % of the particles, and at least 100)");
  EXPECT_EQ(v.reasons[1], "one particle holds 54 % of the weight (more than 5 %)");
  EXPECT_NE(v.in_words().find("NOT converged"), std::string::npos);
}

TEST(PosteriorVerdict, ABudgetStopWhileTheToleranceFallsFails) {
  std::vector<double> even(1000, 1.0 / 1000);
  const PosteriorVerdict falling = judge_posterior(population(even, {inf, 20, 10, 8}, true));
  EXPECT_FALSE(falling.converged);
  EXPECT_NEAR(falling.tolerance_trend, 0.2, 1e-12);
  EXPECT_EQ(falling.reasons.at(0), "the simulation budget ran out while the tolerance still fell by 20 % a "
                                   "generation (more than 5 %): raise --max-simulations");
  // The same schedule stopped by the sampler's own rule, or levelled off, passes.
  EXPECT_TRUE(judge_posterior(population(even, {inf, 20, 10, 8}, false)).converged);
  EXPECT_TRUE(judge_posterior(population(even, {inf, 20, 10, 9.8}, true)).converged);
}

TEST(PosteriorVerdict, FewGenerationsFail) {
  const PosteriorVerdict v = judge_posterior(population(std::vector<double>(300, 1.0 / 300), {inf, 97}));
  EXPECT_FALSE(v.converged);
  EXPECT_EQ(v.reasons.at(0), "only 2 generation(s), fewer than 3: barely past the prior");
  const auto j = v.to_json();
  EXPECT_EQ(j["converged"], false);
  EXPECT_EQ(j["rules"]["min_ess"], 100);
  EXPECT_TRUE(j["tolerance_trend"].is_null()); // the prior's tolerance is infinite
}

TEST(PosteriorVerdict, ASmallBudgetRunSaysSoLastAndInItsJson) {
  const std::string dir = hrcsim::testing::fresh_dir("posterior_verdict");
  const auto r = hrcsim::testing::cli({"posterior", "--particles", "50", "--max-simulations", "600",
                                       "--subjects", "12", "--out", dir, "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err; // a verdict, not a failure
  const std::string last = r.out.substr(r.out.rfind("verdict: "));
  EXPECT_EQ(last.rfind("verdict: NOT converged: ESS ", 0), 0u) << r.out;
  EXPECT_EQ(last.back(), '\n');
  EXPECT_EQ(std::count(last.begin(), last.end(), '\n'), 1) << "the verdict is the last line";
  const auto j = nlohmann::json::parse(hrcsim::testing::slurp(dir + "/posterior.json"));
  EXPECT_EQ(j["diagnostics"]["converged"], false);
  EXPECT_EQ(j["diagnostics"]["particles"], 50);
  EXPECT_GE(j["diagnostics"]["reasons"].size(), 1u);
  EXPECT_NEAR(j["diagnostics"]["ess"].get<double>(), j["ess"].get<double>(), 1e-9);
}

// A model-choice run on a small budget: its shares are a few particles' weights, so the command
// prints no probability (never "se 0.0000"), and the JSON's interval is not a point.
TEST(PosteriorVerdict, AnUnconvergedModelChoiceGivesNoProbability) {
  const std::string dir = hrcsim::testing::fresh_dir("posterior_verdict_models");
  const auto r = hrcsim::testing::cli({"posterior", "--particles", "30", "--max-simulations", "300",
                                       "--subjects", "12", "--compare-models", "--free",
                                       "human.proximity_slowdown=0:1", "--free",
                                       "population.cube_median_s=1.5:4", "--out", dir, "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("restricted (human.proximity_slowdown = 0)"), std::string::npos) << r.out;
  std::size_t refusals = 0;
  for (std::size_t at = 0; (at = r.out.find("P not estimated (posterior not converged)", at)) != std::string::npos; ++at)
    ++refusals;
  EXPECT_EQ(refusals, 2u) << r.out;
  EXPECT_EQ(r.out.find("(se "), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("P = "), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(hrcsim::testing::slurp(dir + "/posterior.json"));
  EXPECT_EQ(j["diagnostics"]["converged"], false);
  for (const auto& m : j["models"])
    EXPECT_GT(m["probability_high"].get<double>() - m["probability_low"].get<double>(), 0.0) << m.dump();
  const std::string particles = hrcsim::testing::slurp(dir + "/particles.csv");
  EXPECT_EQ(particles.find(",null,"), std::string::npos);
}

} // namespace
} // namespace hrcsim::lab
