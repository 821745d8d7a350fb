// Analysis of variance: one-way (balanced or not) and the randomized complete block design
// (treatment + block, no interaction, one observation per cell), with F tests from Boost.Math.
#pragma once

#include "stats/long_table.hpp"

#include <string>
#include <vector>

namespace hrcsim::stats {

/// One line of an ANOVA table. F and p are NaN on the residual line.
struct AnovaRow {
  std::string source;
  double df = 0;
  double ss = 0;
  double ms = 0;
  double F = 0;
  double p = 0;
};

/// Rows in order: treatment, [block,] residual.
struct AnovaTable {
  std::vector<AnovaRow> rows;
  const AnovaRow& treatment() const { return rows.front(); }
  const AnovaRow& residual() const { return rows.back(); }
  const AnovaRow* block() const { return rows.size() == 3 ? &rows[1] : nullptr; }
};

/// A sum of squares of deviations of `n` values of size up to `largest` is rounding alone below
/// n (64 eps largest)^2: each deviation carries an error of a few eps x largest. Sums below it
/// are snapped to exactly 0, so that an F made of round-off is reported as no variation (NaN)
/// rather than as a number (a subject attribute analysed as a measure gave F = 2e31).
double round_off_floor(std::size_t n, double largest);

/// y ~ treatment. DataError when a level has fewer than 2 observations (its variance is needed).
/// With a zero residual mean square F is +inf (p = 0) if the treatment mean square is positive.
AnovaTable one_way_anova(const LongTable& table);

/// y ~ treatment + block (subjects as blocks). Requires a complete design: every subject has
/// every treatment exactly once (DataError otherwise, naming the subjects). Laid out as the
/// blocks x treatments matrix, residual = y - row mean - column mean + grand mean.
AnovaTable randomized_block_anova(const LongTable& table);

/// Residuals of y ~ treatment (y - level mean), in row order.
std::vector<double> one_way_residuals(const LongTable& table);

/// Residuals of y ~ treatment + block on a complete design (y - subject mean - level mean +
/// grand mean), in row order. DataError as randomized_block_anova.
std::vector<double> block_residuals(const LongTable& table);

} // namespace hrcsim::stats
