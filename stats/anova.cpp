#include "stats/anova.hpp"

#include "common/format.hpp"
#include "common/numbers.hpp"
#include "stats/descriptive.hpp"
#include "stats/detail/subject_matrix.hpp"
#include "stats/error.hpp"

#include <Eigen/Dense>
#include <boost/math/distributions/fisher_f.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrcsim::stats {

namespace {

// F and its upper-tail p-value; a zero residual mean square gives F = +inf (p = 0) when the
// effect is positive and NaN when there is no variation at all.
AnovaRow effect_row(std::string source, double df, double ss, double residual_ms,
                    double residual_df) {
  AnovaRow row{std::move(source), df, ss, ss / df, nan, nan};
  if (residual_ms > 0) {
    row.F = row.ms / residual_ms;
    row.p = boost::math::cdf(
        boost::math::complement(boost::math::fisher_f(df, residual_df), row.F));
  } else if (row.ms > 0) {
    row.F = std::numeric_limits<double>::infinity();
    row.p = 0;
  }
  return row;
}

AnovaRow residual_row(double df, double ss) { return AnovaRow{"Residual", df, ss, ss / df, nan, nan}; }

} // namespace

double round_off_floor(std::size_t n, double largest) {
  const double unit = 64 * std::numeric_limits<double>::epsilon() * largest;
  return static_cast<double>(n) * unit * unit;
}

namespace {
double largest_magnitude(const std::vector<double>& values) {
  double m = 0;
  for (double v : values)
    m = std::max(m, std::abs(v));
  return m;
}
double snapped(double ss, double floor) { return ss <= floor ? 0.0 : ss; }
} // namespace

AnovaTable one_way_anova(const LongTable& t) {
  const auto groups = summarize_groups(t);
  for (const auto& g : groups)
    if (g.n < 2)
      throw DataError(t.source + ": " + t.measure + ": level '" + g.level +
                      "' has 1 observation; a one-way ANOVA needs at least 2 per level to "
                      "estimate its variance");
  double grand = 0;
  for (double v : t.values)
    grand += v;
  grand /= static_cast<double>(t.size());
  double ss_between = 0, ss_within = 0;
  for (const auto& g : groups)
    ss_between += static_cast<double>(g.n) * (g.mean - grand) * (g.mean - grand);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double e = t.values[i] - groups[t.level_of[i]].mean;
    ss_within += e * e;
  }
  const double floor = round_off_floor(t.size(), largest_magnitude(t.values));
  ss_between = snapped(ss_between, floor);
  ss_within = snapped(ss_within, floor);
  const double df_between = static_cast<double>(groups.size() - 1);
  const double df_within = static_cast<double>(t.size() - groups.size());
  AnovaTable table;
  table.rows.push_back(effect_row("treatment", df_between, ss_between,
                                  ss_within / df_within, df_within));
  table.rows.push_back(residual_row(df_within, ss_within));
  return table;
}

AnovaTable randomized_block_anova(const LongTable& t) {
  const BlockStructure structure = block_structure(t);
  if (!structure.complete)
    throw DataError(t.source + ": " + t.measure +
                    ": a randomized block design needs every subject to have every treatment; "
                    "incomplete: " + join_names(structure.incomplete) + " (--drop-incomplete drops them)");
  const auto blocks = static_cast<Eigen::Index>(t.subjects.size());
  const auto treatments = static_cast<Eigen::Index>(t.levels.size());
  if (blocks < 2)
    throw DataError(t.source + ": " + t.measure + ": a randomized block design needs at least 2 subjects");
  const Eigen::MatrixXd y = subject_level_matrix(t);
  // Centre first: sums of squares of deviations, never of raw values.
  const double grand = y.mean();
  const Eigen::VectorXd block_means = y.rowwise().mean();
  const Eigen::RowVectorXd treatment_means = y.colwise().mean();
  const Eigen::MatrixXd residual =
      (y.colwise() - block_means).rowwise() - (treatment_means.array() - grand).matrix();
  const double ss_treatment = snapped(
      static_cast<double>(blocks) * (treatment_means.array() - grand).square().sum(),
      round_off_floor(t.size(), largest_magnitude(t.values)));
  const double ss_block = snapped(
      static_cast<double>(treatments) * (block_means.array() - grand).square().sum(),
      round_off_floor(t.size(), largest_magnitude(t.values)));
  const double floor = round_off_floor(t.size(), largest_magnitude(t.values));
  const double ss_residual = snapped(residual.squaredNorm(), floor);
  const double df_treatment = static_cast<double>(treatments - 1);
  const double df_block = static_cast<double>(blocks - 1);
  const double df_residual = df_treatment * df_block;
  const double ms_residual = ss_residual / df_residual;
  AnovaTable table;
  table.rows.push_back(effect_row("treatment", df_treatment, ss_treatment, ms_residual, df_residual));
  table.rows.push_back(effect_row("block", df_block, ss_block, ms_residual, df_residual));
  table.rows.push_back(residual_row(df_residual, ss_residual));
  return table;
}

std::vector<double> one_way_residuals(const LongTable& t) {
  const auto groups = summarize_groups(t);
  std::vector<double> residuals;
  for (std::size_t i = 0; i < t.size(); ++i)
    residuals.push_back(t.values[i] - groups[t.level_of[i]].mean);
  return residuals;
}

std::vector<double> block_residuals(const LongTable& t) {
  const Eigen::MatrixXd y = subject_level_matrix(t);
  const double grand = y.mean();
  const Eigen::VectorXd block_means = y.rowwise().mean();
  const Eigen::RowVectorXd treatment_means = y.colwise().mean();
  std::vector<double> residuals;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(t.subject_of[i]);
    const auto c = static_cast<Eigen::Index>(t.level_of[i]);
    residuals.push_back(y(r, c) - block_means(r) - treatment_means(c) + grand);
  }
  return residuals;
}

} // namespace hrcsim::stats
