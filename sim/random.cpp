#include "sim/random.hpp"

#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_int_distribution.hpp>

#include <algorithm>
#include <cmath>

namespace hrcsim::sim {

Rng make_stream(std::uint64_t seed, std::uint64_t replication, std::uint64_t subject,
                std::uint64_t round) {
  // The tag ("hrcs") keeps these streams apart from any other use of the same seed.
  Rng rng(Rng::key_type{{seed, 0x68726373ull}});
  rng.setcounter(Rng::ctr_type{{0, round, subject, replication}}, 0);
  return rng;
}

LogNormal::LogNormal(double median, double cv)
    : median_(median), sigma_(std::sqrt(std::log1p(cv * cv))) {}

double LogNormal::operator()(Rng& rng) {
  double x;
  fill(rng, {&x, 1});
  return x;
}

// Flattened: Boost's ziggurat and the Philox block inline into the loop (GCC keeps them a call
// per draw otherwise), 2 % of a study's instructions.
[[gnu::flatten]] void LogNormal::fill(Rng& rng, std::span<double> out) const {
  if (sigma_ == 0.0) {
    std::fill(out.begin(), out.end(), median_);
    return;
  }
  boost::random::normal_distribution<double> normal(0.0, sigma_); // stateless (ziggurat)
  for (double& x : out)
    x = median_ * std::exp(normal(rng));
}

double draw_lognormal(Rng& rng, double median, double cv) { return LogNormal(median, cv)(rng); }

int draw_index(Rng& rng, int n) {
  boost::random::uniform_int_distribution<int> pick(0, n - 1);
  return pick(rng);
}

} // namespace hrcsim::sim
