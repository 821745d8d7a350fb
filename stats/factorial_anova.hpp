// The factorial ANOVA of a design with any number of within- and between-subject factors, as
// afex's aov_ez computes it (car's Anova on the multivariate linear model, type III sums of
// squares with sum-to-zero contrasts, the univariate tests): every effect and interaction with F,
// df, p, generalized and partial eta squared, and for within effects with more than one df per
// subject Mauchly's test, the Greenhouse-Geisser and Huynh-Feldt corrections and the correction a
// report should read.
#pragma once

#include "stats/factorial_data.hpp"
#include "stats/repeated_measures.hpp"

#include <Eigen/Dense>

#include <string>
#include <vector>

namespace hrcsim::stats {

struct FactorialEffect {
  /// afex's name: the between factors of the effect, then its within factors, joined by ':'.
  std::string name;
  std::vector<std::size_t> between, within; ///< indices into FactorialData::between / within
  /// F, df1, df2, p, ss_effect, ss_error, ges, pes; for within effects with more than one
  /// contrast (a factor with > 2 levels) the sphericity fields and gg, hf; `correction` says
  /// which test to read and why. ss_subject holds the sum of the other strata's error SS that
  /// ges divides by.
  RmAnova test;
  bool is_within() const { return !within.empty(); }
  /// Contrasts of the within part (1 for between effects): Mauchly and the epsilons exist from 2.
  std::size_t within_df = 1;
};

struct FactorialAnova {
  std::vector<FactorialEffect> effects; ///< afex's order: between terms, then each within term
                                        ///< followed by its interactions with the between terms
  double error_df = 0;                  ///< subjects minus between cells
  /// The multivariate model's estimates, for marginal means: between cells x within cells cell
  /// means, the within cells' residual covariance (error SSP / error_df), subjects per cell.
  Eigen::MatrixXd cell_means;
  Eigen::MatrixXd residual_covariance;
  std::vector<std::size_t> group_sizes;
};

/// The terms of a full factorial on `count` factors as R orders them: main effects, then the
/// two-way interactions (0:1, 0:2, 1:2...), then higher; each term's factor indices ascending.
std::vector<std::vector<std::size_t>> factorial_terms(std::size_t count);

/// Runs the ANOVA. `alpha` and `correction` decide each within effect's correction as the
/// one-factor repeated-measures ANOVA does (SphericityCorrection).
FactorialAnova factorial_anova(const FactorialData& data, double alpha,
                               SphericityCorrection correction);

} // namespace hrcsim::stats
