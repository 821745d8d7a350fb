#include "stats/marginal_means.hpp"

#include "common/numbers.hpp"
#include "stats/detail/sphericity.hpp"
#include "stats/paired_tests.hpp"

#include <boost/math/distributions/students_t.hpp>

#include <cmath>
#include <functional>
#include <limits>

namespace hrcsim::stats {

namespace {

const Factor& factor_of(const FactorialData& d, FactorRef f) {
  return f.within ? d.within[f.index] : d.between[f.index];
}

// The level of factor f in cell (g, w).
struct CellLevels {
  std::vector<std::size_t> between, within;
  std::size_t of(FactorRef f) const { return f.within ? within[f.index] : between[f.index]; }
};

// Weights over the cells (between cells x within cells) of linear functions of the cell means,
// and their estimates and covariance under the multivariate model.
class CellFunctions {
public:
  CellFunctions(const FactorialData& d, const FactorialAnova& a) : a_(a) {
    for (std::size_t g = 0; g < d.between_cells(); ++g)
      between_.push_back(unflatten(g, d.between));
    for (std::size_t w = 0; w < d.within_cells(); ++w)
      within_.push_back(unflatten(w, d.within));
  }
  std::size_t between_cells() const { return between_.size(); }
  std::size_t within_cells() const { return within_.size(); }
  CellLevels levels(std::size_t g, std::size_t w) const { return {between_[g], within_[w]}; }

  // weight(levels) for every cell.
  Eigen::MatrixXd weights(const std::function<double(const CellLevels&)>& weight) const {
    Eigen::MatrixXd m(static_cast<Eigen::Index>(between_cells()), static_cast<Eigen::Index>(within_cells()));
    for (std::size_t g = 0; g < between_cells(); ++g)
      for (std::size_t w = 0; w < within_cells(); ++w)
        m(static_cast<Eigen::Index>(g), static_cast<Eigen::Index>(w)) = weight(levels(g, w));
    return m;
  }
  double estimate(const Eigen::MatrixXd& w) const { return (w.array() * a_.cell_means.array()).sum(); }
  double covariance(const Eigen::MatrixXd& u, const Eigen::MatrixXd& v) const {
    double c = 0;
    for (Eigen::Index g = 0; g < u.rows(); ++g)
      c += (u.row(g) * a_.residual_covariance * v.row(g).transpose())(0, 0) /
           static_cast<double>(a_.group_sizes[static_cast<std::size_t>(g)]);
    return c;
  }

private:
  const FactorialAnova& a_;
  std::vector<std::vector<std::size_t>> between_, within_;
};

} // namespace

std::vector<FactorRef> effect_factors(const FactorialEffect& e) {
  std::vector<FactorRef> f;
  for (std::size_t b : e.between)
    f.push_back({false, b});
  for (std::size_t w : e.within)
    f.push_back({true, w});
  return f;
}

MarginalMeans marginal_means(const FactorialData& d, const FactorialAnova& a,
                             const FactorialEffect& effect, double conf) {
  const CellFunctions cells(d, a);
  const std::vector<FactorRef> factors = effect_factors(effect);
  MarginalMeans out;
  out.effect = effect.name;
  // Level combinations, the first factor fastest (emmeans' grid).
  std::size_t combinations = 1;
  for (const FactorRef& f : factors)
    combinations *= factor_of(d, f).size();
  const double q = boost::math::quantile(boost::math::students_t(a.error_df), 0.5 + conf / 2);
  std::vector<Eigen::MatrixXd> w;
  for (std::size_t c = 0; c < combinations; ++c) {
    std::vector<std::size_t> level(factors.size());
    std::size_t rest = c;
    for (std::size_t f = 0; f < factors.size(); ++f) {
      level[f] = rest % factor_of(d, factors[f]).size();
      rest /= factor_of(d, factors[f]).size();
    }
    Eigen::MatrixXd weight = cells.weights([&](const CellLevels& l) {
      for (std::size_t f = 0; f < factors.size(); ++f)
        if (l.of(factors[f]) != level[f])
          return 0.0;
      return 1.0;
    });
    weight /= weight.sum();
    MarginalMean m;
    for (std::size_t f = 0; f < factors.size(); ++f)
      m.levels.push_back(factor_of(d, factors[f]).levels[level[f]]);
    m.emmean = cells.estimate(weight);
    m.se = std::sqrt(cells.covariance(weight, weight));
    m.df = a.error_df;
    m.lower = m.emmean - q * m.se;
    m.upper = m.emmean + q * m.se;
    out.means.push_back(m);
    w.push_back(std::move(weight));
  }
  const double pooled_sd = std::sqrt(a.residual_covariance.diagonal().mean());
  std::vector<double> p;
  for (std::size_t i = 0; i < w.size(); ++i)
    for (std::size_t j = i + 1; j < w.size(); ++j) {
      const Eigen::MatrixXd diff = w[i] - w[j];
      MarginalPair pair;
      auto label = [](const MarginalMean& m) {
        std::string s;
        for (const auto& l : m.levels)
          s += (s.empty() ? "" : " ") + l;
        return s;
      };
      pair.contrast = label(out.means[i]) + " - " + label(out.means[j]);
      pair.estimate = cells.estimate(diff);
      pair.se = std::sqrt(cells.covariance(diff, diff));
      pair.df = a.error_df;
      pair.t = pair.se > 0 ? pair.estimate / pair.se : nan;
      pair.p = t_two_sided_p(pair.t, pair.df);
      pair.d = pooled_sd > 0 ? pair.estimate / pooled_sd : nan;
      pair.lower = pair.estimate - q * pair.se;
      pair.upper = pair.estimate + q * pair.se;
      p.push_back(pair.p);
      out.pairs.push_back(pair);
    }
  const std::vector<double> holm = holm_adjust(p);
  for (std::size_t i = 0; i < holm.size(); ++i)
    out.pairs[i].p_holm = holm[i];
  return out;
}

std::vector<JointTest> joint_tests(const FactorialData& d, const FactorialAnova& a, FactorRef by) {
  const CellFunctions cells(d, a);
  std::vector<FactorRef> rest;
  for (std::size_t b = 0; b < d.between.size(); ++b)
    if (by.within || by.index != b)
      rest.push_back({false, b});
  for (std::size_t w = 0; w < d.within.size(); ++w)
    if (!by.within || by.index != w)
      rest.push_back({true, w});
  const Factor& by_factor = factor_of(d, by);
  std::vector<JointTest> out;
  for (std::size_t level = 0; level < by_factor.size(); ++level)
    for (const auto& term : factorial_terms(rest.size())) {
      // Sum-to-zero contrasts of the term's factors, the other factors averaged, `by` fixed.
      std::size_t columns = 1;
      for (std::size_t f : term)
        columns *= factor_of(d, rest[f]).size() - 1;
      std::vector<Eigen::MatrixXd> functions;
      for (std::size_t c = 0; c < columns; ++c) {
        std::vector<std::size_t> column(term.size());
        std::size_t left = c;
        for (std::size_t t = term.size(); t-- > 0;) {
          const std::size_t l = factor_of(d, rest[term[t]]).size() - 1;
          column[t] = left % l;
          left /= l;
        }
        Eigen::MatrixXd weight = cells.weights([&](const CellLevels& l) {
          if (l.of(by) != level)
            return 0.0;
          double w = 1;
          for (std::size_t t = 0; t < term.size(); ++t) {
            const std::size_t lv = l.of(rest[term[t]]);
            const std::size_t last = factor_of(d, rest[term[t]]).size() - 1;
            w *= lv == column[t] ? 1.0 : lv == last ? -1.0 : 0.0;
          }
          return w;
        });
        functions.push_back(std::move(weight));
      }
      const auto r = static_cast<Eigen::Index>(functions.size());
      Eigen::VectorXd est(r);
      Eigen::MatrixXd v(r, r);
      for (Eigen::Index i = 0; i < r; ++i) {
        est(i) = cells.estimate(functions[static_cast<std::size_t>(i)]);
        for (Eigen::Index j = 0; j < r; ++j)
          v(i, j) = cells.covariance(functions[static_cast<std::size_t>(i)], functions[static_cast<std::size_t>(j)]);
      }
      JointTest jt;
      jt.by = by_factor.name;
      jt.level = by_factor.levels[level];
      for (std::size_t f : term)
        jt.term += (jt.term.empty() ? "" : ":") + factor_of(d, rest[f]).name;
      jt.df1 = static_cast<double>(r);
      jt.df2 = a.error_df;
      jt.F = est.dot(v.ldlt().solve(est)) / jt.df1;
      jt.p = detail::f_upper(jt.F, jt.df1, jt.df2);
      out.push_back(jt);
    }
  return out;
}

} // namespace hrcsim::stats
