#include "stats/repeated_measures.hpp"

#include "common/format.hpp"
#include "common/numbers.hpp"
#include "stats/anova.hpp"
#include "stats/detail/sphericity.hpp"
#include "stats/detail/subject_matrix.hpp"
#include "stats/error.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/fisher_f.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace hrcsim::stats {

namespace detail {

namespace {
} // namespace

double f_upper(double F, double df1, double df2) {
  if (!std::isfinite(F))
    return std::isinf(F) ? 0.0 : nan;
  return boost::math::cdf(boost::math::complement(boost::math::fisher_f(df1, df2), F));
}

Eigen::MatrixXd orthonormal_contrasts(Eigen::Index k) {
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(k, k - 1);
  for (Eigen::Index j = 1; j < k; ++j) {
    const double scale = 1.0 / std::sqrt(static_cast<double>(j * (j + 1)));
    c.block(0, j - 1, j, 1).setConstant(scale);
    c(j, j - 1) = -static_cast<double>(j) * scale;
  }
  return c;
}

// car's w2 has "3 K", K the number of response columns (all within cells: k = p + 1 levels with
// one factor), where stats::mauchly.test has "3 p"; we follow car, the reference users compare
// with (the two p-values differ in the third digit on small samples).
void mauchly(const Eigen::MatrixXd& t, double n, double cells, RmAnova& r) {
  const auto p = static_cast<double>(t.rows());
  if (n < p)
    return;
  const Eigen::LLT<Eigen::MatrixXd> llt(t);
  double log_det = -std::numeric_limits<double>::infinity();
  if (llt.info() == Eigen::Success)
    log_det = 2 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  const double log_w = log_det - p * std::log(t.trace() / p);
  const double rho = 1 - (2 * p * p + p + 2) / (6 * p * n);
  const double w2 = (p + 2) * (p - 1) * (p - 2) * (2 * p * p * p + 6 * p * p + 3 * cells + 2) /
                    (288 * (n * p * rho) * (n * p * rho));
  const double z = -n * rho * log_w;
  const double f = p * (p + 1) / 2 - 1;
  auto upper = [z](double df) {
    return std::isinf(z)
               ? 0.0
               : boost::math::cdf(boost::math::complement(boost::math::chi_squared(df), z));
  };
  const double pr1 = upper(f), pr2 = upper(f + 4);
  r.mauchly_W = std::exp(log_w);
  r.mauchly_p = pr1 + w2 * (pr2 - pr1);
  r.mauchly_chi2 = z;
  r.mauchly_df = f;
}

namespace {
std::string number_text(double x) { return format_printf("%.3g", x); }
} // namespace

void sphericity(const Eigen::MatrixXd& t, double error_df, double cells, RmAnova& r) {
  const auto p = static_cast<double>(t.rows());
  if (!(t.trace() > 0)) { // no variation in any contrast: sphericity is undefined
    r.gg_epsilon = r.hf_epsilon = nan;
    return;
  }
  r.gg_epsilon = t.trace() * t.trace() / (p * (t * t).trace());
  r.hf_epsilon = ((error_df + 1) * p * r.gg_epsilon - 2) / (p * (error_df - p * r.gg_epsilon));
  mauchly(t, error_df, cells, r);
}

void apply_corrections(RmAnova& r) {
  auto corrected = [&](double epsilon) {
    const double e = std::min(1.0, epsilon);
    return CorrectedDf{r.df1 * e, r.df2 * e, f_upper(r.F, r.df1 * e, r.df2 * e)};
  };
  r.gg = corrected(r.gg_epsilon);
  r.hf = corrected(r.hf_epsilon);
}

void choose_correction(RmAnova& r, double alpha, SphericityCorrection choice, std::size_t levels) {
  switch (choice) {
  case SphericityCorrection::none:
    r.correction = "none";
    r.correction_reason = "no sphericity correction (--correction none)";
    return;
  case SphericityCorrection::greenhouse_geisser:
    r.correction = "gg";
    r.correction_reason =
        "Greenhouse-Geisser correction (--correction gg), epsilon=" + number_text(r.gg_epsilon);
    return;
  case SphericityCorrection::huynh_feldt:
    r.correction = "hf";
    r.correction_reason =
        "Huynh-Feldt correction (--correction hf), epsilon=" + number_text(r.hf_epsilon);
    return;
  case SphericityCorrection::automatic:
    break;
  }
  if (levels == 2) {
    r.correction = "none";
    r.correction_reason = "2 levels: sphericity holds by construction, no correction";
    return;
  }
  if (std::isnan(r.gg_epsilon)) {
    r.correction = "none";
    r.correction_reason = "no variation in the differences between levels: sphericity undefined, "
                          "no correction";
    return;
  }
  if (!r.mauchly_p) {
    r.correction = "gg";
    r.correction_reason = "Mauchly's test needs at least as many subjects as levels: "
                          "Greenhouse-Geisser correction used to be safe, epsilon=" +
                          number_text(r.gg_epsilon);
    return;
  }
  const double mp = *r.mauchly_p;
  const std::string test = "Mauchly W=" + number_text(*r.mauchly_W) + ", " +
                           (mp < 0.001 ? "p<0.001" : "p=" + format_p_value(mp));
  if (!(*r.mauchly_p < alpha)) {
    r.correction = "none";
    r.correction_reason = "sphericity not rejected (" + test + "): no correction";
  } else if (r.gg_epsilon < 0.75) {
    r.correction = "gg";
    r.correction_reason =
        "sphericity violated (" + test +
        "): Greenhouse-Geisser correction used, epsilon=" + number_text(r.gg_epsilon);
  } else {
    r.correction = "hf";
    r.correction_reason =
        "sphericity violated (" + test +
        "), Greenhouse-Geisser epsilon=" + number_text(r.gg_epsilon) +
        " >= 0.75: Huynh-Feldt correction used, epsilon=" + number_text(r.hf_epsilon);
  }
}

} // namespace detail

namespace {

using detail::f_upper;

RmAnova rm_anova(const Eigen::MatrixXd& y, double alpha, SphericityCorrection choice) {
  const auto n = static_cast<double>(y.rows());
  const auto k = static_cast<double>(y.cols());
  const double grand = y.mean();
  const Eigen::VectorXd subject_means = y.rowwise().mean();
  const Eigen::RowVectorXd level_means = y.colwise().mean();
  const Eigen::MatrixXd residual =
      (y.colwise() - subject_means).rowwise() - (level_means.array() - grand).matrix();
  RmAnova r;
  const double floor = round_off_floor(static_cast<std::size_t>(y.size()), y.cwiseAbs().maxCoeff());
  auto snapped = [floor](double ss) { return ss <= floor ? 0.0 : ss; };
  r.ss_effect = snapped(n * (level_means.array() - grand).square().sum());
  r.ss_subject = snapped(k * (subject_means.array() - grand).square().sum());
  r.ss_error = snapped(residual.squaredNorm());
  r.df1 = k - 1;
  r.df2 = (k - 1) * (n - 1);
  r.F = r.ss_error > 0    ? (r.ss_effect / r.df1) / (r.ss_error / r.df2)
        : r.ss_effect > 0 ? std::numeric_limits<double>::infinity()
                          : nan;
  r.p = f_upper(r.F, r.df1, r.df2);
  r.ges = r.ss_effect / (r.ss_effect + r.ss_subject + r.ss_error);
  r.pes = r.ss_effect / (r.ss_effect + r.ss_error);
  r.lb_epsilon = 1 / (k - 1);
  if (y.cols() > 2) {
    const Eigen::MatrixXd centred = y.rowwise() - level_means;
    const Eigen::MatrixXd c = detail::orthonormal_contrasts(y.cols());
    detail::sphericity(c.transpose() * (centred.transpose() * centred / (n - 1)) * c, n - 1, k, r);
  }
  detail::apply_corrections(r);
  detail::choose_correction(r, alpha, choice, static_cast<std::size_t>(y.cols()));
  return r;
}

std::vector<double> column(const Eigen::MatrixXd& y, Eigen::Index j) {
  return std::vector<double>(y.col(j).data(), y.col(j).data() + y.rows());
}

} // namespace

SphericityCorrection parse_sphericity_correction(const std::string& text) {
  if (text == "auto")
    return SphericityCorrection::automatic;
  if (text == "none")
    return SphericityCorrection::none;
  if (text == "gg")
    return SphericityCorrection::greenhouse_geisser;
  if (text == "hf")
    return SphericityCorrection::huynh_feldt;
  throw std::invalid_argument("expected auto, none, gg or hf, got '" + text + "'");
}

double RmAnova::reported_p() const {
  return correction == "gg" ? gg.p : correction == "hf" ? hf.p : p;
}

Eigen::MatrixXd subject_level_matrix(const LongTable& t) {
  const auto rows = static_cast<Eigen::Index>(t.subjects.size());
  const auto cols = static_cast<Eigen::Index>(t.levels.size());
  Eigen::MatrixXd y(rows, cols);
  Eigen::MatrixXi seen = Eigen::MatrixXi::Zero(rows, cols);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(t.subject_of[i]);
    const auto c = static_cast<Eigen::Index>(t.level_of[i]);
    y(r, c) = t.values[i];
    ++seen(r, c);
  }
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < cols; ++c)
      if (seen(r, c) != 1)
        throw DataError(t.source + ": " + t.measure + ": subject '" +
                        t.subjects[static_cast<std::size_t>(r)] + "' has " +
                        (seen(r, c) == 0 ? "no" : "more than one") + " value for level '" +
                        t.levels[static_cast<std::size_t>(c)] +
                        "'; a within-subject analysis needs exactly one per subject and level "
                        "(--drop-incomplete drops such subjects)");
  return y;
}

WithinSubjectAnalysis within_subject_analysis(const LongTable& table, double alpha,
                                              SphericityCorrection correction) {
  const Eigen::MatrixXd y = subject_level_matrix(table);
  if (y.rows() < 2)
    throw DataError(table.source + ": " + table.measure +
                    ": a within-subject analysis needs at least 2 subjects");
  WithinSubjectAnalysis a;
  a.rm_anova = rm_anova(y, alpha, correction);
  std::vector<std::vector<double>> rows;
  for (Eigen::Index r = 0; r < y.rows(); ++r) {
    rows.emplace_back();
    for (Eigen::Index c = 0; c < y.cols(); ++c)
      rows.back().push_back(y(r, c));
  }
  a.friedman = friedman_test(rows);
  std::vector<double> t_p, w_p;
  for (Eigen::Index j = 0; j + 1 < y.cols(); ++j)
    for (Eigen::Index i = j + 1; i < y.cols(); ++i) {
      PairedComparison c;
      c.a = table.levels[static_cast<std::size_t>(i)];
      c.b = table.levels[static_cast<std::size_t>(j)];
      c.t = paired_t_test(column(y, i), column(y, j));
      c.wilcoxon = signed_rank_test(column(y, i), column(y, j));
      t_p.push_back(c.t.p);
      w_p.push_back(c.wilcoxon.p);
      a.pairwise.push_back(c);
    }
  const auto holm = holm_adjust(t_p), bonferroni = bonferroni_adjust(t_p),
             w_holm = holm_adjust(w_p);
  for (std::size_t i = 0; i < a.pairwise.size(); ++i) {
    a.pairwise[i].p_holm = holm[i];
    a.pairwise[i].p_bonferroni = bonferroni[i];
    a.pairwise[i].wilcoxon_p_holm = w_holm[i];
  }
  return a;
}

} // namespace hrcsim::stats
