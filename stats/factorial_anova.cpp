#include "stats/factorial_anova.hpp"

#include "common/numbers.hpp"
#include "stats/anova.hpp"
#include "stats/detail/sphericity.hpp"
#include "stats/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrcsim::stats {

namespace {

Eigen::MatrixXd kronecker(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  Eigen::MatrixXd k(a.rows() * b.rows(), a.cols() * b.cols());
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index j = 0; j < a.cols(); ++j)
      k.block(i * b.rows(), j * b.cols(), b.rows(), b.cols()) = a(i, j) * b;
  return k;
}

// R's contr.sum: l x (l - 1), the identity over the last row of -1.
Eigen::MatrixXd sum_contrasts(Eigen::Index l) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(l, l - 1);
  c.topRows(l - 1).setIdentity();
  c.row(l - 1).setConstant(-1);
  return c;
}

bool contains(const std::vector<std::size_t>& term, std::size_t f) {
  return std::find(term.begin(), term.end(), f) != term.end();
}

// The columns that code `term` over the cells of `factors` (first factor slowest): the kronecker
// product of each factor's contrasts (in the term) or its ones vector (not in it).
template <class Contrasts, class Constant>
Eigen::MatrixXd term_coding(const std::vector<Factor>& factors, const std::vector<std::size_t>& term,
                            Contrasts contrasts, Constant constant) {
  Eigen::MatrixXd coding = Eigen::MatrixXd::Ones(1, 1);
  for (std::size_t f = 0; f < factors.size(); ++f) {
    const auto l = static_cast<Eigen::Index>(factors[f].size());
    coding = kronecker(coding, contains(term, f) ? contrasts(l) : constant(l));
  }
  return coding;
}

std::string term_name(const FactorialData& d, const std::vector<std::size_t>& between,
                      const std::vector<std::size_t>& within) {
  std::string name;
  for (std::size_t f : between)
    name += (name.empty() ? "" : ":") + d.between[f].name;
  for (std::size_t f : within)
    name += (name.empty() ? "" : ":") + d.within[f].name;
  return name;
}

} // namespace

std::vector<std::vector<std::size_t>> factorial_terms(std::size_t count) {
  std::vector<std::vector<std::size_t>> terms;
  for (std::size_t size = 1; size <= count; ++size) {
    // Combinations of `size` indices in lexicographic order.
    std::vector<std::size_t> c(size);
    for (std::size_t i = 0; i < size; ++i)
      c[i] = i;
    while (true) {
      terms.push_back(c);
      std::size_t i = size;
      while (i-- > 0 && c[i] == count - size + i) {
      }
      if (i == static_cast<std::size_t>(-1))
        break;
      ++c[i];
      for (std::size_t j = i + 1; j < size; ++j)
        c[j] = c[j - 1] + 1;
    }
  }
  return terms;
}

namespace {

// The multivariate model y ~ between cells: the cell means and the residual covariance into `a`;
// returns the residual SSP matrix.
Eigen::MatrixXd fit_cell_means(const FactorialData& d, FactorialAnova& a) {
  const Eigen::Index n = d.y.rows();
  const auto cells = static_cast<Eigen::Index>(d.between_cells());
  const Eigen::Index k = d.y.cols();
  a.cell_means = Eigen::MatrixXd::Zero(cells, k);
  for (Eigen::Index s = 0; s < n; ++s)
    a.cell_means.row(static_cast<Eigen::Index>(d.group_of[static_cast<std::size_t>(s)])) += d.y.row(s);
  for (Eigen::Index g = 0; g < cells; ++g)
    a.cell_means.row(g) /= static_cast<double>(a.group_sizes[static_cast<std::size_t>(g)]);
  Eigen::MatrixXd residual(n, k);
  for (Eigen::Index s = 0; s < n; ++s)
    residual.row(s) = d.y.row(s) - a.cell_means.row(static_cast<Eigen::Index>(d.group_of[static_cast<std::size_t>(s)]));
  const Eigen::MatrixXd error_ssp = residual.transpose() * residual;
  a.residual_covariance = error_ssp / a.error_df;
  return error_ssp;
}

// Type III hypotheses on the sum-to-zero coded between model: with X the cell coding
// (invertible on a full factorial), beta = X^-1 M and Var(beta) = X^-1 N^-1 X^-T per unit of
// error variance. Term t's coefficients are rows first_column[t] .. + coding[t].cols().
struct BetweenModel {
  std::vector<std::vector<std::size_t>> terms{{}}; ///< the intercept, then every factorial term
  std::vector<Eigen::MatrixXd> coding;
  std::vector<Eigen::Index> first_column;
  Eigen::MatrixXd beta, beta_variance;
};

BetweenModel between_model(const FactorialData& d, const FactorialAnova& a) {
  const auto cells = static_cast<Eigen::Index>(d.between_cells());
  BetweenModel m;
  for (auto& t : factorial_terms(d.between.size()))
    m.terms.push_back(t);
  Eigen::Index columns = 0;
  for (const auto& t : m.terms) {
    m.coding.push_back(term_coding(d.between, t, sum_contrasts, [](Eigen::Index l) { return Eigen::MatrixXd::Ones(l, 1); }));
    m.first_column.push_back(columns);
    columns += m.coding.back().cols();
  }
  Eigen::MatrixXd x(cells, columns);
  for (std::size_t t = 0; t < m.terms.size(); ++t)
    x.middleCols(m.first_column[t], m.coding[t].cols()) = m.coding[t];
  const Eigen::PartialPivLU<Eigen::MatrixXd> x_lu(x);
  const Eigen::MatrixXd x_inv = x_lu.inverse();
  Eigen::VectorXd inverse_sizes(cells);
  for (Eigen::Index g = 0; g < cells; ++g)
    inverse_sizes(g) = 1.0 / static_cast<double>(a.group_sizes[static_cast<std::size_t>(g)]);
  m.beta = x_inv * a.cell_means;
  m.beta_variance = x_inv * inverse_sizes.asDiagonal() * x_inv.transpose();
  return m;
}

// The within strata: a term's orthonormal contrasts, its error SSP matrix C' E C and error SS
// (its trace; ges divides by all of them, as afex does).
struct WithinStrata {
  std::vector<std::vector<std::size_t>> terms{{}}; ///< the intercept stratum, then every term
  std::vector<Eigen::MatrixXd> contrasts;
  std::vector<Eigen::MatrixXd> sspe;
  std::vector<double> error;
  double all_errors = 0;
};

template <typename Snap>
WithinStrata within_strata(const FactorialData& d, const Eigen::MatrixXd& error_ssp, const Snap& snapped) {
  WithinStrata w;
  for (auto& t : factorial_terms(d.within.size()))
    w.terms.push_back(t);
  for (const auto& t : w.terms) {
    w.contrasts.push_back(term_coding(d.within, t, detail::orthonormal_contrasts, [](Eigen::Index l) {
      return Eigen::MatrixXd::Constant(l, 1, 1.0 / std::sqrt(static_cast<double>(l)));
    }));
    const Eigen::MatrixXd& c = w.contrasts.back();
    w.sspe.push_back(c.transpose() * error_ssp * c);
    w.error.push_back(snapped(w.sspe.back().trace()));
  }
  for (double e : w.error)
    w.all_errors += e;
  return w;
}

// The F test of between term bi within stratum wi, with its effect sizes and, for a within
// effect, its sphericity check and the correction chosen.
template <typename Snap>
FactorialEffect effect_test(const FactorialData& d, const FactorialAnova& a, const BetweenModel& between,
                            const WithinStrata& within, std::size_t bi, std::size_t wi, double alpha,
                            SphericityCorrection choice, const Snap& snapped) {
  const Eigen::MatrixXd& c = within.contrasts[wi];
  const Eigen::MatrixXd& sspe = within.sspe[wi];
  const auto dw = static_cast<double>(c.cols());
  const Eigen::Index first = between.first_column[bi], q = between.coding[bi].cols();
  const Eigen::MatrixXd b = between.beta.middleRows(first, q) * c;
  const Eigen::MatrixXd v = between.beta_variance.block(first, first, q, q);
  const Eigen::MatrixXd ssph = b.transpose() * v.ldlt().solve(b);
  FactorialEffect e;
  e.between = between.terms[bi];
  e.within = within.terms[wi];
  e.name = term_name(d, e.between, e.within);
  e.within_df = static_cast<std::size_t>(c.cols());
  RmAnova& r = e.test;
  r.ss_effect = snapped(ssph.trace());
  r.ss_error = within.error[wi];
  r.ss_subject = within.all_errors - r.ss_error;
  r.df1 = static_cast<double>(q) * dw;
  r.df2 = a.error_df * dw;
  r.F = r.ss_error > 0    ? (r.ss_effect / r.df1) / (r.ss_error / r.df2)
        : r.ss_effect > 0 ? std::numeric_limits<double>::infinity()
                          : nan;
  r.p = detail::f_upper(r.F, r.df1, r.df2);
  r.ges = r.ss_effect / (r.ss_effect + within.all_errors);
  r.pes = r.ss_effect / (r.ss_effect + r.ss_error);
  if (e.is_within()) {
    r.lb_epsilon = 1 / dw;
    if (c.cols() > 1)
      detail::sphericity(sspe, a.error_df, static_cast<double>(d.y.cols()), r);
    detail::apply_corrections(r);
    detail::choose_correction(r, alpha, choice, e.within_df + 1);
  } else {
    r.correction = "none";
    r.correction_reason = "between-subject effect: no sphericity assumption";
    r.gg = r.hf = CorrectedDf{r.df1, r.df2, r.p};
  }
  return e;
}

} // namespace

FactorialAnova factorial_anova(const FactorialData& d, double alpha, SphericityCorrection choice) {
  FactorialAnova a;
  a.group_sizes = d.group_sizes();
  a.error_df = static_cast<double>(d.y.rows() - static_cast<Eigen::Index>(d.between_cells()));
  if (!(a.error_df >= 1))
    throw DataError(d.source + ": " + d.measure + ": no error degrees of freedom");
  const Eigen::MatrixXd error_ssp = fit_cell_means(d, a);
  const BetweenModel between = between_model(d, a);
  const double floor = round_off_floor(static_cast<std::size_t>(d.y.size()), d.y.cwiseAbs().maxCoeff());
  auto snapped = [floor](double ss) { return ss <= floor ? 0.0 : ss; };
  const WithinStrata within = within_strata(d, error_ssp, snapped);
  for (std::size_t wi = 0; wi < within.terms.size(); ++wi)
    for (std::size_t bi = 0; bi < between.terms.size(); ++bi)
      if (wi != 0 || bi != 0) // the intercept: not an effect
        a.effects.push_back(effect_test(d, a, between, within, bi, wi, alpha, choice, snapped));
  return a;
}

} // namespace hrcsim::stats
