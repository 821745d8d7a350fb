#include "sim/random.hpp"

#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_int_distribution.hpp>

#include <cmath>

namespace hrcsim::sim {

namespace {
// SplitMix64's output function: a bijective 64-bit mix with full avalanche.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
} // namespace

Rng make_stream(std::uint64_t seed, std::uint64_t replication, std::uint64_t subject,
                std::uint64_t round) {
  // A fixed tag ("hrcs") keeps these streams apart from any other use of the same seed; each
  // word is folded in through a full mix, so the order of the words matters.
  std::uint64_t h = mix(0x68726373ull);
  for (std::uint64_t word : {seed, replication, subject, round})
    h = mix(h ^ word);
  return Rng(h);
}

LogNormal::LogNormal(double median, double cv)
    : median_(median), sigma_(std::sqrt(std::log1p(cv * cv))) {}

double LogNormal::operator()(Rng& rng) {
  if (sigma_ == 0.0)
    return median_;
  boost::random::normal_distribution<double> normal(0.0, sigma_);
  return median_ * std::exp(normal(rng));
}

double draw_lognormal(Rng& rng, double median, double cv) { return LogNormal(median, cv)(rng); }

int draw_index(Rng& rng, int n) {
  boost::random::uniform_int_distribution<int> pick(0, n - 1);
  return pick(rng);
}

} // namespace hrcsim::sim
