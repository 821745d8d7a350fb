#include "stats/rank_ecdf.hpp"

#include <boost/math/distributions/binomial.hpp>
#include <boost/random/mersenne_twister.hpp>
#include <boost/random/uniform_int_distribution.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hrcsim::stats {

namespace {

// Per point i (z = i / (L + 1)), the binomial CDF of the count below i at 0..N, and from it the
// two-sided tail probability of a count: 2 min(P(X <= c), P(X >= c)), at most 1.
class TailTable {
public:
  TailTable(int n, int max_rank) : n_(n), cdf_(static_cast<std::size_t>(max_rank)) {
    for (int i = 1; i <= max_rank; ++i) {
      const boost::math::binomial_distribution<double> counts(n, static_cast<double>(i) / (max_rank + 1));
      auto& row = cdf_[static_cast<std::size_t>(i - 1)];
      row.resize(static_cast<std::size_t>(n) + 1);
      for (int c = 0; c <= n; ++c)
        row[static_cast<std::size_t>(c)] = boost::math::cdf(counts, c);
    }
  }
  double lower_tail(int point, int c) const { return cdf_[static_cast<std::size_t>(point)][static_cast<std::size_t>(c)]; }
  double upper_tail(int point, int c) const { return c == 0 ? 1.0 : 1.0 - lower_tail(point, c - 1); }
  double tail(int point, int c) const { return std::min(1.0, 2 * std::min(lower_tail(point, c), upper_tail(point, c))); }
  int points() const { return static_cast<int>(cdf_.size()); }
  int n() const { return n_; }

private:
  int n_;
  std::vector<std::vector<double>> cdf_;
};

// The count of ranks below each point i = 1..L.
std::vector<int> counts_below(const std::vector<int>& ranks, int max_rank) {
  std::vector<int> histogram(static_cast<std::size_t>(max_rank) + 1, 0);
  for (int r : ranks)
    ++histogram[static_cast<std::size_t>(r)];
  std::vector<int> below(static_cast<std::size_t>(max_rank));
  int running = 0;
  for (int i = 1; i <= max_rank; ++i) {
    running += histogram[static_cast<std::size_t>(i - 1)];
    below[static_cast<std::size_t>(i - 1)] = running;
  }
  return below;
}

double smallest_tail(const TailTable& table, const std::vector<int>& below) {
  double smallest = 1;
  for (int p = 0; p < table.points(); ++p)
    smallest = std::min(smallest, table.tail(p, below[static_cast<std::size_t>(p)]));
  return smallest;
}

} // namespace

RankEcdf rank_ecdf(const std::vector<int>& ranks, int max_rank, double level, int simulations,
                   std::uint64_t seed) {
  if (ranks.empty())
    throw std::invalid_argument("rank_ecdf: no ranks");
  if (max_rank < 1)
    throw std::invalid_argument("rank_ecdf: max_rank must be at least 1, got " + std::to_string(max_rank));
  if (!(level > 0 && level < 1))
    throw std::invalid_argument("rank_ecdf: level must be in (0, 1)");
  if (simulations < 100)
    throw std::invalid_argument("rank_ecdf: at least 100 simulations");
  for (int r : ranks)
    if (r < 0 || r > max_rank)
      throw std::invalid_argument("rank_ecdf: rank " + std::to_string(r) + " outside 0.." + std::to_string(max_rank));
  const int n = static_cast<int>(ranks.size());
  const TailTable table(n, max_rank);

  // gamma: the (1 - level) quantile of the smallest tail probability over the points, among sets
  // of n uniform ranks. A set is outside the band exactly when its smallest tail is below gamma.
  boost::random::mt19937_64 rng(seed);
  boost::random::uniform_int_distribution<int> uniform_rank(0, max_rank);
  std::vector<double> smallest(static_cast<std::size_t>(simulations));
  std::vector<int> draw(static_cast<std::size_t>(n));
  for (auto& s : smallest) {
    for (int& r : draw)
      r = uniform_rank(rng);
    s = smallest_tail(table, counts_below(draw, max_rank));
  }
  std::sort(smallest.begin(), smallest.end());
  const auto k = static_cast<std::size_t>(std::floor((1 - level) * simulations));
  RankEcdf e;
  e.max_rank = max_rank;
  e.level = level;
  e.gamma = smallest[std::min(k, smallest.size() - 1)];

  const std::vector<int> below = counts_below(ranks, max_rank);
  for (int p = 0; p < max_rank; ++p) {
    const double z = static_cast<double>(p + 1) / (max_rank + 1);
    // The band's counts: those whose lower and upper tails are both at least gamma / 2.
    int lo = 0;
    while (lo < n && table.lower_tail(p, lo) < e.gamma / 2)
      ++lo;
    int hi = n;
    while (hi > 0 && table.upper_tail(p, hi) < e.gamma / 2)
      --hi;
    const int c = below[static_cast<std::size_t>(p)];
    e.z.push_back(z);
    e.difference.push_back(static_cast<double>(c) / n - z);
    e.lower.push_back(static_cast<double>(lo) / n - z);
    e.upper.push_back(static_cast<double>(hi) / n - z);
    if (table.tail(p, c) < e.gamma)
      e.inside = false;
  }
  double sum = 0;
  for (int r : ranks)
    sum += static_cast<double>(r) / max_rank;
  e.mean_fraction = sum / n;
  return e;
}

} // namespace hrcsim::stats
