#include "stats/morris.hpp"

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/uniform_int_distribution.hpp>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace hrcsim::stats {

MorrisDesign morris_design(std::size_t r, std::size_t d, std::size_t levels, std::uint64_t seed) {
  if (r < 2 || d < 1 || d > 1000)
    throw std::invalid_argument("morris_design: expected at least 2 trajectories and 1 to 1000 inputs");
  if (levels < 2 || levels % 2 != 0 || levels > 1000)
    throw std::invalid_argument("morris_design: expected an even number of levels >= 2, got " +
                                std::to_string(levels));
  MorrisDesign m;
  m.d = d;
  m.levels = levels;
  const double unit = 1.0 / static_cast<double>(levels - 1);
  m.delta = static_cast<double>(levels) * unit / 2;
  // With an even level count, delta is levels/2 grid steps: from any of the lower half of the
  // levels one step up stays on the grid, and a coordinate that moves down starts delta higher.
  const auto lower_levels = levels / 2;
  boost::random::mt19937_64 rng(seed);
  for (std::size_t t = 0; t < r; ++t) {
    std::vector<double> base(d), x(d);
    std::vector<int> direction(d);
    for (std::size_t k = 0; k < d; ++k) {
      base[k] = static_cast<double>(boost::random::uniform_int_distribution<std::size_t>(0, lower_levels - 1)(rng)) * unit;
      direction[k] = boost::random::uniform_int_distribution<int>(0, 1)(rng) == 0 ? -1 : 1;
      x[k] = direction[k] > 0 ? base[k] : base[k] + m.delta;
    }
    std::vector<std::size_t> order(d);
    std::iota(order.begin(), order.end(), std::size_t{0});
    for (std::size_t k = d; k > 1; --k) // Fisher-Yates, on Boost's portable distribution
      std::swap(order[k - 1], order[boost::random::uniform_int_distribution<std::size_t>(0, k - 1)(rng)]);
    std::vector<std::vector<double>> points{x};
    std::vector<double> steps;
    for (std::size_t k : order) {
      const double s = direction[k] * m.delta;
      x[k] += s;
      points.push_back(x);
      steps.push_back(s);
    }
    m.points.push_back(std::move(points));
    m.moved.push_back(std::move(order));
    m.step.push_back(std::move(steps));
  }
  return m;
}

std::vector<MorrisIndex> morris_indices(const MorrisDesign& m, const std::vector<std::vector<double>>& f) {
  if (f.size() != m.points.size())
    throw std::invalid_argument("morris_indices: one row of outputs per trajectory expected");
  std::vector<std::vector<double>> effects(m.d);
  for (std::size_t t = 0; t < f.size(); ++t) {
    if (f[t].size() != m.d + 1)
      throw std::invalid_argument("morris_indices: d + 1 outputs per trajectory expected");
    for (std::size_t s = 0; s < m.d; ++s)
      effects[m.moved[t][s]].push_back((f[t][s + 1] - f[t][s]) / m.step[t][s]);
  }
  std::vector<MorrisIndex> out;
  for (const auto& e : effects) {
    const double n = static_cast<double>(e.size());
    MorrisIndex index;
    for (double x : e) {
      index.mu += x / n;
      index.mu_star += std::abs(x) / n;
    }
    double ss = 0;
    for (double x : e)
      ss += (x - index.mu) * (x - index.mu);
    index.sigma = std::sqrt(ss / (n - 1));
    out.push_back(index);
  }
  return out;
}

} // namespace hrcsim::stats
