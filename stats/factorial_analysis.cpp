#include "stats/factorial_analysis.hpp"

#include "common/numbers.hpp"
#include "stats/descriptive.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace hrcsim::stats {

namespace {

std::string within_cell_name(const FactorialData& d, std::size_t w) {
  const std::vector<std::size_t> levels = unflatten(w, d.within);
  std::string name;
  for (std::size_t f = 0; f < d.within.size(); ++f)
    name += (f ? ", " : "") + d.within[f].name + "=" + d.within[f].levels[levels[f]];
  return name;
}

CellSummary cell_summary(std::vector<std::string> levels, const std::vector<double>& values, double conf) {
  const GroupSummary s = summarize("", values);
  CellSummary c;
  c.levels = std::move(levels);
  c.n = s.n;
  c.mean = s.mean;
  c.sd = s.sd;
  c.se = s.n > 1 ? s.sd / std::sqrt(static_cast<double>(s.n)) : nan;
  if (s.n > 1) {
    const double q = boost::math::quantile(boost::math::students_t(static_cast<double>(s.n - 1)), 0.5 + conf / 2);
    c.ci_low = c.mean - q * c.se;
    c.ci_high = c.mean + q * c.se;
  } else {
    c.ci_low = c.ci_high = nan;
  }
  return c;
}

} // namespace

FactorialAnalysis analyze_factorial(const FactorialData& d, const FactorialAnalysisOptions& options) {
  FactorialAnalysis a;
  a.measure = d.measure;
  a.notes = d.notes;
  for (const auto& f : d.between)
    a.factors.push_back(f.name);
  for (const auto& f : d.within)
    a.factors.push_back(f.name);
  for (std::size_t g = 0; g < d.between_cells(); ++g) {
    const std::vector<std::size_t> b = unflatten(g, d.between);
    for (std::size_t w = 0; w < d.within_cells(); ++w) {
      std::vector<std::string> levels;
      for (std::size_t f = 0; f < d.between.size(); ++f)
        levels.push_back(d.between[f].levels[b[f]]);
      const std::vector<std::size_t> wl = unflatten(w, d.within);
      for (std::size_t f = 0; f < d.within.size(); ++f)
        levels.push_back(d.within[f].levels[wl[f]]);
      a.cells.push_back(cell_summary(std::move(levels), cell_values(d, g, w), options.conf_level));
    }
  }
  a.anova = factorial_anova(d, options.alpha, options.correction);

  std::set<std::string> by_done;
  for (const auto& e : a.anova.effects) {
    if (!(e.test.reported_p() < options.alpha))
      continue;
    a.follow_ups.push_back(marginal_means(d, a.anova, e, options.conf_level));
    if (e.between.size() + e.within.size() < 2)
      continue;
    for (const FactorRef& by : effect_factors(e)) {
      const std::string name = by.within ? d.within[by.index].name : d.between[by.index].name;
      if (!by_done.insert(name).second)
        continue;
      for (auto& t : joint_tests(d, a.anova, by))
        a.simple_effects.push_back(std::move(t));
    }
  }

  const std::vector<std::size_t> sizes = d.group_sizes();
  if (d.within.empty() && d.between.size() == 1 && d.between[0].size() == 2) {
    const std::vector<double> x = cell_values(d, 0, 0), y = cell_values(d, 1, 0);
    if (x.size() >= 2 && y.size() >= 2)
      a.two_group = two_group_tests(d.between[0].levels[0], x, d.between[0].levels[1], y,
                                    options.conf_level);
  }
  const bool levene_applies =
      !d.between.empty() && *std::min_element(sizes.begin(), sizes.end()) >= 2;
  if (levene_applies)
    for (std::size_t w = 0; w < d.within_cells(); ++w) {
      LongTable t;
      t.source = d.source;
      t.measure = d.measure;
      for (std::size_t g = 0; g < d.between_cells(); ++g)
        t.levels.push_back(std::to_string(g));
      for (std::size_t s = 0; s < d.subjects.size(); ++s) {
        t.level_of.push_back(d.group_of[s]);
        t.subject_of.push_back(s);
        t.values.push_back(d.y(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(w)));
      }
      t.subjects = d.subjects;
      a.homogeneity.push_back({within_cell_name(d, w), levene_test(t, false), levene_test(t, true)});
    }
  else if (!d.between.empty())
    a.notes.push_back("Levene's test not run: a between cell has fewer than 2 subjects");

  std::vector<double> residuals;
  residuals.reserve(static_cast<std::size_t>(d.y.size()));
  for (Eigen::Index s = 0; s < d.y.rows(); ++s)
    for (Eigen::Index w = 0; w < d.y.cols(); ++w)
      residuals.push_back(d.y(s, w) - a.anova.cell_means(static_cast<Eigen::Index>(d.group_of[static_cast<std::size_t>(s)]), w));
  a.residual_normality = shapiro_wilk(residuals, &a.residual_normality_note);
  if (!a.residual_normality)
    a.notes.push_back(a.residual_normality_note);
  return a;
}

} // namespace hrcsim::stats
