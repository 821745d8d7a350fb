#include "lab/abc.hpp"
#include "lab/cluster.hpp"

#include "sim/random.hpp"

#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/normal.hpp>
#include <boost/random/normal_distribution.hpp>

#include <atomic>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <limits>
#include <numeric>
#include <utility>
#include <vector>

using namespace hrcsim::lab;

namespace {

// A normal mean mu with a uniform prior on [-10, 10]; the data are n = 20 draws of N(mu, 1)
// summarised by their mean 1.3 (sufficient). The exact posterior is N(1.3, 1/sqrt(20)),
// truncated to the prior (a negligible truncation). The ABC posterior at tolerance eps has the
// likelihood convolved with a uniform on [-eps, eps]: its variance is 1/20 + eps^2 / 3.
constexpr double observed = 1.3;
const double sigma_mean = 1 / std::sqrt(20.0);

double simulate_normal_mean(const std::vector<double>& theta, std::uint64_t simulation) {
  hrcsim::sim::Rng rng = hrcsim::sim::make_stream(99, simulation, 0, 1);
  boost::random::normal_distribution<double> normal(theta[0], sigma_mean);
  return std::abs(normal(rng) - observed);
}

struct Moments {
  double mean = 0, sd = 0;
};
Moments moments(const AbcResult& r, std::size_t k = 0) {
  Moments m;
  for (std::size_t i = 0; i < r.weights.size(); ++i)
    m.mean += r.weights[i] * r.particles[i][k];
  for (std::size_t i = 0; i < r.weights.size(); ++i)
    m.sd += r.weights[i] * (r.particles[i][k] - m.mean) * (r.particles[i][k] - m.mean);
  m.sd = std::sqrt(m.sd);
  return m;
}

AbcOptions toy_options() {
  AbcOptions o;
  o.particles = 2000;
  o.min_acceptance = 0.05;
  o.max_simulations = 400000;
  o.seed = 7;
  o.threads = 2;
  return o;
}

// One run of the toy model shared by the tests that read it.
const AbcResult& toy_run() {
  static const AbcResult r = abc_smc({{"mu", -10, 10}}, simulate_normal_mean, toy_options());
  return r;
}

} // namespace

TEST(AbcSmc, RecoversTheNormalMeanPosterior) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  const AbcResult& r = toy_run();
  ASSERT_EQ(r.particles.size(), 2000u);
  const double eps = r.generations.back().tolerance;
  const Moments m = moments(r);
  const double abc_sd = std::sqrt(sigma_mean * sigma_mean + eps * eps / 3);
  // Monte Carlo error of a weighted mean with ESS >= 500: sd / sqrt(500) = 0.01.
  EXPECT_NEAR(m.mean, observed, 0.04) << "tolerance " << eps;
  EXPECT_NEAR(m.sd, abc_sd, 0.03) << "exact sd " << sigma_mean << ", tolerance " << eps;
  EXPECT_LT(eps, 0.1) << "the schedule should shrink the tolerance well below the posterior sd";
  EXPECT_GT(r.generations.size(), 4u);
  EXPECT_NE(r.stopped.find("acceptance rate"), std::string::npos) << r.stopped;
}

TEST(AbcSmc, WeightsSumToOneAndTheEssIsTheirInverseSquareSum) {
  AbcOptions o = toy_options();
  if (hrcsim::testing::sanitized_build()) // the same invariants on a smaller run
    o.particles = 200;
  const AbcResult r = hrcsim::testing::sanitized_build()
                          ? abc_smc({{"mu", -10, 10}}, simulate_normal_mean, o)
                          : toy_run();
  EXPECT_NEAR(std::accumulate(r.weights.begin(), r.weights.end(), 0.0), 1.0, 1e-12);
  double sum_squares = 0;
  for (double w : r.weights) {
    EXPECT_GE(w, 0.0);
    sum_squares += w * w;
  }
  EXPECT_DOUBLE_EQ(r.generations.back().ess, 1 / sum_squares);
  EXPECT_DOUBLE_EQ(effective_sample_size({0.25, 0.25, 0.25, 0.25}), 4.0);
  EXPECT_DOUBLE_EQ(effective_sample_size({1.0, 0.0}), 1.0);
  // Generation 0 is the prior: every proposal accepted, equal weights.
  EXPECT_TRUE(std::isinf(r.generations.front().tolerance));
  EXPECT_EQ(r.generations.front().acceptance_rate, 1.0);
  EXPECT_NEAR(r.generations.front().ess, static_cast<double>(r.particles.size()), 1e-9);
  std::uint64_t total = 0;
  for (const auto& g : r.generations) {
    total += g.simulations;
    if (g.index > 0) {
      EXPECT_LE(g.tolerance, r.generations[static_cast<std::size_t>(g.index - 1)].tolerance);
    }
  }
  EXPECT_EQ(total, r.simulations);
  for (double dist : r.distances)
    EXPECT_LE(dist, r.generations.back().tolerance);
}

TEST(AbcSmc, IdenticalForAnyThreadCount) {
  AbcOptions o = toy_options();
  o.particles = 300;
  o.threads = 1;
  const AbcResult one = abc_smc({{"mu", -10, 10}, {"k", 0, 5, true}}, simulate_normal_mean, o);
  o.threads = 3;
  const AbcResult three = abc_smc({{"mu", -10, 10}, {"k", 0, 5, true}}, simulate_normal_mean, o);
  EXPECT_EQ(one.particles, three.particles);
  EXPECT_EQ(one.weights, three.weights);
  EXPECT_EQ(one.simulations, three.simulations);
  // The integer unknown stays on its lattice and inside its bounds.
  for (const auto& p : one.particles) {
    EXPECT_EQ(p[1], std::round(p[1]));
    EXPECT_GE(p[1], 0.0);
    EXPECT_LE(p[1], 5.0);
  }
}

// Interrupted after three generations and resumed from their checkpoints, the sampler gives the
// uninterrupted result to the last bit: replayed generations are taken as they were, the later
// ones simulated from them (and, recycling, the earlier proposals' densities rebuilt from them).
TEST(AbcSmc, ResumedFromCheckpointsGivesTheUninterruptedResult) {
  for (const bool recycle : {false, true}) {
    AbcOptions o = toy_options();
    o.particles = 150;
    o.recycle = recycle;
    const std::vector<AbcParameter> ps = {{"mu", -10, 10}, {"k", 0, 5, true}};
    std::vector<AbcCheckpoint> saved;
    AbcCheckpoints keep;
    keep.save = [&saved](const AbcCheckpoint& c) { saved.push_back(c); };
    const AbcResult whole = abc_smc(ps, simulate_normal_mean, o, {}, {}, keep);
    ASSERT_EQ(saved.size(), whole.generations.size());
    ASSERT_GE(saved.size(), 5u);

    std::atomic<bool> stop{false};
    JobControl control;
    control.cancel = &stop;
    std::vector<AbcCheckpoint> first;
    AbcCheckpoints cut;
    cut.save = [&](const AbcCheckpoint& c) {
      first.push_back(c);
      if (first.size() == 3)
        stop = true; // as Ctrl-C during generation 3
    };
    EXPECT_THROW(abc_smc(ps, simulate_normal_mean, o, control, {}, cut), Interrupted);
    ASSERT_EQ(first.size(), 3u);

    std::size_t saved_after = 0;
    AbcCheckpoints resume;
    resume.finished = first;
    resume.save = [&saved_after](const AbcCheckpoint&) { ++saved_after; };
    const AbcResult resumed = abc_smc(ps, simulate_normal_mean, o, {}, {}, resume);
    EXPECT_EQ(resumed.particles, whole.particles) << (recycle ? "recycled" : "last generation");
    EXPECT_EQ(resumed.weights, whole.weights);
    EXPECT_EQ(resumed.distances, whole.distances);
    EXPECT_EQ(resumed.simulations, whole.simulations);
    EXPECT_EQ(resumed.recycled_per_generation, whole.recycled_per_generation);
    ASSERT_EQ(resumed.generations.size(), whole.generations.size());
    for (std::size_t t = 0; t < whole.generations.size(); ++t)
      EXPECT_EQ(resumed.generations[t].tolerance, whole.generations[t].tolerance) << t;
    EXPECT_EQ(saved_after, whole.generations.size() - 3) << "only the generations simulated anew are saved";

    // A checkpoint that does not follow from the ones before it (another sampler made it).
    AbcCheckpoints foreign;
    foreign.finished = first;
    foreign.finished[2].tolerance *= 1.5;
    EXPECT_THROW(abc_smc(ps, simulate_normal_mean, o, {}, {}, foreign), OptionError);
  }
}

TEST(AbcSmc, StopsWhenTheBudgetIsSpentAndKeepsTheLastCompleteGeneration) {
  AbcOptions o = toy_options();
  o.particles = 100;
  o.max_simulations = 450;
  o.min_acceptance = 0;
  const AbcResult r = abc_smc({{"mu", -10, 10}}, simulate_normal_mean, o);
  EXPECT_NE(r.stopped.find("budget"), std::string::npos) << r.stopped;
  EXPECT_LE(r.simulations, 450u);
  EXPECT_EQ(r.particles.size(), 100u);
}

TEST(AbcSmc, RejectsBadOptions) {
  AbcOptions o = toy_options();
  o.particles = 9;
  EXPECT_THROW(abc_smc({{"mu", -10, 10}}, simulate_normal_mean, o), OptionError);
  EXPECT_THROW(abc_smc({{"mu", 1, 1}}, simulate_normal_mean, toy_options()), OptionError);
  EXPECT_THROW(abc_smc({{"mu", 2, 1}}, simulate_normal_mean, toy_options()), OptionError);
  EXPECT_THROW(abc_smc({}, simulate_normal_mean, toy_options()), OptionError);
}

namespace {

// Model choice on a normal mean: one observation y = 1 of N(mu, 1). Model 0 holds mu = 0; model 1
// gives mu a uniform prior on [-5, 5]. The exact marginal likelihoods are phi(1) = 0.2419707 and
// (Phi(4) - Phi(-6)) / 10 = 0.0999968, so with equal priors P(model 0 | y) = 0.7075867. The ABC
// approximation at tolerance eps replaces each by the mass of [1 - eps, 1 + eps] over 2 eps,
// which moves this probability by less than 1e-4 for eps <= 0.1.
constexpr double exact_null_probability = 0.7075867;

double simulate_one_normal(std::size_t, const std::vector<double>& theta, std::uint64_t simulation) {
  hrcsim::sim::Rng rng = hrcsim::sim::make_stream(98, simulation, 0, 1);
  boost::random::normal_distribution<double> normal(theta[0], 1.0);
  return std::abs(normal(rng) - 1.0);
}

const std::vector<AbcModel> null_and_free = {{"mu = 0", {0.0}, 1},
                                             {"mu free", {std::numeric_limits<double>::quiet_NaN()}, 1}};

} // namespace

TEST(AbcModelChoice, RecoversTheExactPosteriorModelProbability) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  AbcOptions o = toy_options();
  o.min_acceptance = 0.03;
  const AbcResult r = abc_smc({{"mu", -5, 5}}, null_and_free, simulate_one_normal, o);
  ASSERT_EQ(r.models.size(), r.particles.size());
  std::vector<bool> null(r.models.size());
  double p0 = 0;
  for (std::size_t i = 0; i < r.models.size(); ++i) {
    null[i] = r.models[i] == 0;
    p0 += null[i] ? r.weights[i] : 0.0;
    if (null[i]) {
      EXPECT_EQ(r.particles[i][0], 0.0) << "model 0 holds mu at 0";
    }
  }
  const double se = weighted_share_se(r.weights, null);
  EXPECT_LT(r.generations.back().tolerance, 0.1);
  EXPECT_GT(se, 0.002);
  EXPECT_LT(se, 0.03);
  EXPECT_NEAR(p0, exact_null_probability, 4 * se) << "se " << se;
  std::printf("P(mu = 0 | y) = %.4f (se %.4f), exact %.4f; tolerance %.3g\n", p0, se, exact_null_probability,
              r.generations.back().tolerance);
  EXPECT_NEAR(r.generations.back().model_probabilities[0], p0, 1e-12);
  EXPECT_NEAR(r.generations.back().model_probabilities[0] + r.generations.back().model_probabilities[1], 1.0,
              1e-12);
}

TEST(AbcModelChoice, IdenticalForAnyThreadCountAndOneModelIsPlainAbc) {
  AbcOptions o = toy_options();
  o.particles = 200;
  o.threads = 1;
  const AbcResult one = abc_smc({{"mu", -5, 5}}, null_and_free, simulate_one_normal, o);
  o.threads = 3;
  const AbcResult three = abc_smc({{"mu", -5, 5}}, null_and_free, simulate_one_normal, o);
  EXPECT_EQ(one.particles, three.particles);
  EXPECT_EQ(one.weights, three.weights);
  EXPECT_EQ(one.models, three.models);
  // One model with every parameter free is the plain sampler, draw for draw.
  const AbcResult plain = abc_smc({{"mu", -5, 5}}, [](const std::vector<double>& theta, std::uint64_t s) {
    return simulate_one_normal(0, theta, s);
  }, o);
  const AbcResult single = abc_smc({{"mu", -5, 5}}, {null_and_free[1]}, simulate_one_normal, o);
  EXPECT_EQ(plain.particles, single.particles);
  EXPECT_EQ(plain.weights, single.weights);
  EXPECT_EQ(std::vector<std::size_t>(plain.particles.size(), 0), single.models);
}

TEST(AbcModelChoice, RejectsBadModels) {
  const AbcOptions o = toy_options();
  EXPECT_THROW(abc_smc({{"mu", -5, 5}}, std::vector<AbcModel>{}, simulate_one_normal, o), OptionError);
  EXPECT_THROW(abc_smc({{"mu", -5, 5}}, {{"two", {0.0, 0.0}, 1}}, simulate_one_normal, o), OptionError);
  EXPECT_THROW(abc_smc({{"mu", -5, 5}}, {{"a", {0.0}, 0}, null_and_free[1]}, simulate_one_normal, o),
               OptionError);
}

TEST(WeightedShareSe, IsTheSelfNormalisedImportanceSamplingError) {
  // Equal weights: the binomial error sqrt(p (1 - p) / n).
  EXPECT_NEAR(weighted_share_se({0.25, 0.25, 0.25, 0.25}, {true, false, false, false}),
              std::sqrt(0.25 * 0.75 / 4), 1e-15);
  EXPECT_EQ(weighted_share_se({0.5, 0.5}, {true, true}), 0.0);
}

TEST(WeightedQuantile, IsTheSmallestValueReachingTheCumulativeWeight) {
  EXPECT_EQ(weighted_quantile({3, 1, 2}, {1, 1, 1}, 0.5), 2);
  EXPECT_EQ(weighted_quantile({3, 1, 2}, {0.1, 0.1, 0.8}, 0.5), 2);
  EXPECT_EQ(weighted_quantile({3, 1, 2}, {0.6, 0.2, 0.2}, 0.5), 3);
  EXPECT_EQ(weighted_quantile({5}, {1}, 0.01), 5);
}

TEST(ExactNumbersText, ReadsBackBitForBit) {
  // What MPI ranks exchange (ABC proposals, sensitivity outputs): every double, to the last bit.
  const std::vector<double> values = {0.1, -0.0, 1e-310, 317.0000000000001, std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::max(), 3.0};
  const std::vector<double> back = parse_exact_numbers(exact_numbers_text(values), values.size());
  ASSERT_EQ(back.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    EXPECT_EQ(std::memcmp(&back[i], &values[i], sizeof(double)), 0) << i;
  EXPECT_TRUE(std::isnan(parse_exact_numbers(exact_numbers_text({std::nan("")}), 1)[0]));
}

// The same data with an informative prior, N(0, 0.5^2) truncated to [-10, 10] (a negligible
// truncation): conjugate, so the posterior is normal with precision 1/0.5^2 + 1/v and mean
// (1.3 / v) / that precision, where v = 1/20 + eps^2/3 is the ABC likelihood's variance. A
// sampler that ignored the prior in its weights would centre on 1.3 instead of about 1.08, one
// posterior sd away. (A prior much sharper than the likelihood, N(0, 0.25^2), leaves an ESS of
// 40 to 190 of 2000 with this kernel: the mean is then right only within its wider Monte Carlo
// error, which is why the check uses 0.5.)
TEST(AbcSmc, WeighsByANonUniformPrior) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  AbcParameter mu{"mu", -10, 10};
  mu.shape = {hrcsim::stats::PriorShape::Kind::normal, 0.0, 0.5};
  const AbcResult r = abc_smc({mu}, simulate_normal_mean, toy_options());
  const double eps = r.generations.back().tolerance;
  const double v = sigma_mean * sigma_mean + eps * eps / 3;
  const double precision = 1 / (0.5 * 0.5) + 1 / v;
  const Moments m = moments(r);
  // Monte Carlo error with an ESS of about 800: 0.2 / sqrt(800) = 0.007.
  EXPECT_GT(r.generations.back().ess, 400);
  EXPECT_NEAR(m.mean, (observed / v) / precision, 0.03) << "tolerance " << eps;
  EXPECT_NEAR(m.sd, 1 / std::sqrt(precision), 0.025) << "tolerance " << eps;
}

TEST(AbcSmc, RefusesAShapedPriorOnAnIntegerUnknownOrOutsideItsSupport) {
  AbcParameter k{"k", 0, 5, true};
  k.shape = {hrcsim::stats::PriorShape::Kind::normal, 2.0, 1.0};
  EXPECT_THROW(check_abc_options({k}, toy_options()), OptionError);
  AbcParameter far{"x", 40, 41};
  far.shape = {hrcsim::stats::PriorShape::Kind::normal, 0.0, 1.0};
  EXPECT_THROW(check_abc_options({far}, toy_options()), OptionError);
}

// A posterior piled against a bound of its box: uniform prior on [0, 10], the data's mean 0.05.
// The ABC posterior is proportional to P(|N(mu, 1/20) - 0.05| <= eps) on [0, 10]; its mean and
// sd come from a midpoint sum here. A proposal that leaves the box is redrawn from a new parent;
// redrawing around the same parent would put too much weight next to the bound (mean 0.185 to
// 0.190 against 0.198 on four seeds, measured before the fix).
namespace {

double simulate_next_to_bound(const std::vector<double>& theta, std::uint64_t simulation) {
  hrcsim::sim::Rng rng = hrcsim::sim::make_stream(99, simulation, 0, 1);
  boost::random::normal_distribution<double> normal(theta[0], sigma_mean);
  return std::abs(normal(rng) - 0.05);
}

// The exact ABC posterior's mean and sd at tolerance eps, by a midpoint sum.
Moments exact_next_to_bound(double eps) {
  boost::math::normal standard;
  double mass = 0, first = 0, second = 0;
  const int cells = 300000;
  const double h = (eps + 3.0) / cells; // beyond eps + 3 the likelihood is below 1e-40
  for (int i = 0; i < cells; ++i) {
    const double mu = (i + 0.5) * h;
    const double like = boost::math::cdf(standard, (0.05 + eps - mu) / sigma_mean) -
                        boost::math::cdf(standard, (0.05 - eps - mu) / sigma_mean);
    mass += like, first += like * mu, second += like * mu * mu;
  }
  const double mean = first / mass;
  return {mean, std::sqrt(second / mass - mean * mean)};
}

} // namespace

TEST(AbcSmc, WeighsRightNextToABoundOfTheBox) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  const AbcResult r = abc_smc({{"mu", 0, 10}}, simulate_next_to_bound, toy_options());
  const double eps = r.generations.back().tolerance;
  const Moments exact = exact_next_to_bound(eps), m = moments(r);
  // Monte Carlo error with an ESS of about 1800: 0.144 / sqrt(1800) = 0.0034.
  EXPECT_NEAR(m.mean, exact.mean, 0.008) << "tolerance " << eps;
  EXPECT_NEAR(m.sd, exact.sd, 0.008) << "tolerance " << eps;
}

// Recycling: the pooled population answers the same exact posteriors as the last generation,
// with a larger effective sample.
TEST(AbcRecycling, RecoversTheNormalMeanPosteriorWithALargerEss) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  AbcOptions o = toy_options();
  o.particles = 500;
  o.recycle = true;
  const AbcResult r = abc_smc({{"mu", -10, 10}}, simulate_normal_mean, o);
  o.recycle = false;
  const AbcResult plain = abc_smc({{"mu", -10, 10}}, simulate_normal_mean, o);
  // The sampler is the same draw for draw: only the result grows.
  EXPECT_EQ(r.simulations, plain.simulations);
  ASSERT_EQ(r.generations.size(), plain.generations.size());
  const double eps = r.generations.back().tolerance;
  EXPECT_EQ(eps, plain.generations.back().tolerance);
  ASSERT_EQ(r.recycled_per_generation.size(), r.generations.size());
  EXPECT_EQ(std::accumulate(r.recycled_per_generation.begin(), r.recycled_per_generation.end(), std::size_t{0}),
            r.particles.size());
  EXPECT_EQ(r.recycled_per_generation.back(), 500u) << "the last generation is all inside its own tolerance";
  EXPECT_NEAR(std::accumulate(r.weights.begin(), r.weights.end(), 0.0), 1.0, 1e-12);
  for (double dist : r.distances)
    EXPECT_LE(dist, eps);
  const double ess = effective_sample_size(r.weights);
  EXPECT_GT(ess, 1.3 * plain.generations.back().ess) << "pooled ESS " << ess;
  const Moments m = moments(r);
  const double abc_sd = std::sqrt(sigma_mean * sigma_mean + eps * eps / 3);
  // Monte Carlo error with an ESS over 500: 0.23 / sqrt(500) = 0.01.
  EXPECT_NEAR(m.mean, observed, 0.04) << "tolerance " << eps << ", ESS " << ess;
  EXPECT_NEAR(m.sd, abc_sd, 0.03) << "tolerance " << eps << ", ESS " << ess;
}

// Next to a bound, where each generation's kernel mixture loses part of its mass outside the box.
// (Each generation's density is normalised by its own mass inside; leaving that out moves this
// mean by about 0.01, within what a test of this size can tell apart, so no test claims to see it.)
TEST(AbcRecycling, WeighsRightNextToABoundOfTheBox) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  AbcOptions o = toy_options();
  o.particles = 500;
  o.recycle = true;
  const AbcResult r = abc_smc({{"mu", 0, 10}}, simulate_next_to_bound, o);
  const double eps = r.generations.back().tolerance;
  const Moments exact = exact_next_to_bound(eps), m = moments(r);
  const double ess = effective_sample_size(r.weights);
  EXPECT_GT(ess, 500);
  // Monte Carlo error with an ESS over 500: 0.144 / sqrt(500) = 0.0064.
  EXPECT_NEAR(m.mean, exact.mean, 0.015) << "tolerance " << eps << ", ESS " << ess;
  EXPECT_NEAR(m.sd, exact.sd, 0.015) << "tolerance " << eps << ", ESS " << ess;
}

namespace {

// Two unknowns: x ~ N(theta, 1/20 I), the distance |x - (1.3, -0.5)|. The ABC posterior is the
// normal convolved with the uniform disc of radius eps: mean (1.3, -0.5), each coordinate's
// variance 1/20 + eps^2 / 4.
double simulate_two_means(const std::vector<double>& theta, std::uint64_t simulation) {
  hrcsim::sim::Rng rng = hrcsim::sim::make_stream(97, simulation, 0, 1);
  boost::random::normal_distribution<double> normal(0, sigma_mean);
  return std::hypot(theta[0] + normal(rng) - 1.3, theta[1] + normal(rng) + 0.5);
}

void expect_two_means_posterior(const AbcResult& r, double min_ess, const std::string& what) {
  const double eps = r.generations.back().tolerance;
  const double sd = std::sqrt(sigma_mean * sigma_mean + eps * eps / 4);
  const double ess = effective_sample_size(r.weights);
  EXPECT_GT(ess, min_ess) << what;
  const Moments a = moments(r, 0), b = moments(r, 1);
  EXPECT_NEAR(a.mean, 1.3, 0.04) << what << ", ESS " << ess;
  EXPECT_NEAR(b.mean, -0.5, 0.04) << what << ", ESS " << ess;
  EXPECT_NEAR(a.sd, sd, 0.02) << what << ", tolerance " << eps << ", ESS " << ess;
  EXPECT_NEAR(b.sd, sd, 0.02) << what << ", tolerance " << eps << ", ESS " << ess;
}

} // namespace

TEST(AbcRecycling, RecoversATwoDimensionalPosterior) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  AbcOptions o = toy_options();
  o.particles = 500;
  o.recycle = true;
  expect_two_means_posterior(abc_smc({{"a", -5, 5}, {"b", -5, 5}}, simulate_two_means, o), 500, "recycled");
}

// A narrower kernel and a defensive share change the proposal, not the target: the weights must
// follow the proposal's density exactly, with and without recycling. (Weighed without its own
// normalising constant, widen^(-d/2), the defensive component fails both sds here.)
TEST(AbcKernelShape, NarrowKernelsAndADefensiveShareKeepTheWeightsRight) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a statistical check, run in the plain build";
  for (const bool recycle : {false, true}) {
    AbcOptions o = toy_options();
    o.particles = 700;
    o.kernel_scale = 0.5;
    o.defensive = 0.5;
    o.defensive_widen = 25; // far enough that its density, right or wrong, moves the weights
    o.recycle = recycle;
    expect_two_means_posterior(abc_smc({{"a", -5, 5}, {"b", -5, 5}}, simulate_two_means, o), 300,
                               recycle ? "recycled" : "last generation");
  }
}

TEST(AbcSmc, StopsAtTheTargetTolerance) {
  AbcOptions o = toy_options();
  o.particles = 200;
  o.target_tolerance = 0.5;
  const AbcResult r = abc_smc({{"mu", -10, 10}}, simulate_normal_mean, o);
  EXPECT_NE(r.stopped.find("--target-tolerance"), std::string::npos) << r.stopped;
  EXPECT_EQ(r.generations.back().tolerance, 0.5) << "the last step lands on the target";
  ASSERT_GE(r.generations.size(), 3u);
  EXPECT_GT(r.generations[r.generations.size() - 2].tolerance, 0.5) << "the first generation to reach it is the last";
  for (double d : r.distances)
    EXPECT_LE(d, 0.5);
  // A target the acceptance rule stops short of is named in the reason, with the tolerance reached.
  o.target_tolerance = 1e-6;
  o.min_acceptance = 0.3;
  const AbcResult short_of = abc_smc({{"mu", -10, 10}}, simulate_normal_mean, o);
  EXPECT_GT(short_of.generations.back().tolerance, 1e-6);
  EXPECT_NE(short_of.stopped.find("fell below --min-acceptance 0.3 in generation " +
                                  std::to_string(short_of.generations.size() - 1) +
                                  ", before the tolerance reached --target-tolerance 1e-06 (it is "),
            std::string::npos)
      << short_of.stopped;
  o.target_tolerance = -1;
  EXPECT_THROW(check_abc_options({{"mu", -10, 10}}, o), OptionError);
}

TEST(AbcKernelShape, RefusesAScaleOrShareOutOfRange) {
  for (const auto& [scale, share] : std::vector<std::pair<double, double>>{{0, 0}, {-1, 0}, {1, 1}, {1, -0.1}}) {
    AbcOptions o = toy_options();
    o.kernel_scale = scale;
    o.defensive = share;
    EXPECT_THROW(check_abc_options({{"mu", -10, 10}}, o), OptionError) << scale << " " << share;
  }
}

TEST(AbcRecycling, IdenticalForAnyThreadCountAndRefusedWithModelChoice) {
  AbcOptions o = toy_options();
  o.particles = 100;
  o.recycle = true;
  o.kernel_scale = 0.5;
  o.defensive = 0.1;
  o.threads = 1;
  const AbcResult one = abc_smc({{"mu", -10, 10}, {"k", 0, 5, true}}, simulate_normal_mean, o);
  o.threads = 3;
  const AbcResult three = abc_smc({{"mu", -10, 10}, {"k", 0, 5, true}}, simulate_normal_mean, o);
  EXPECT_GT(one.particles.size(), 100u);
  EXPECT_EQ(one.particles, three.particles);
  EXPECT_EQ(one.weights, three.weights);
  EXPECT_EQ(one.recycled_per_generation, three.recycled_per_generation);
  EXPECT_THROW(abc_smc({{"mu", -5, 5}}, null_and_free, simulate_one_normal, o), OptionError);
}
