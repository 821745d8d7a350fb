#include "sim/random.hpp"

#include <boost/random/normal_distribution.hpp>
#include <boost/random/uniform_int_distribution.hpp>

#include <cmath>

namespace hrcsim::sim {

Rng make_stream(std::uint64_t seed, std::uint64_t replication, std::uint64_t subject,
                std::uint64_t round) {
  auto lo = [](std::uint64_t x) { return static_cast<std::uint32_t>(x); };
  auto hi = [](std::uint64_t x) { return static_cast<std::uint32_t>(x >> 32); };
  // A fixed tag word keeps these streams apart from any other use of the same seed.
  std::seed_seq words{0x68726373u, lo(seed), hi(seed), lo(replication), hi(replication),
                      lo(subject), hi(subject), lo(round), hi(round)};
  return Rng(words);
}

double draw_lognormal(Rng& rng, double median, double cv) {
  if (cv == 0.0)
    return median;
  const double sigma = std::sqrt(std::log1p(cv * cv));
  boost::random::normal_distribution<double> normal(0.0, sigma);
  return median * std::exp(normal(rng));
}

int draw_index(Rng& rng, int n) {
  boost::random::uniform_int_distribution<int> pick(0, n - 1);
  return pick(rng);
}

} // namespace hrcsim::sim
