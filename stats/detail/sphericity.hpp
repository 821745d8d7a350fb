// The sphericity machinery shared by the one-factor and the factorial repeated-measures ANOVA:
// Mauchly's test, the Greenhouse-Geisser and Huynh-Feldt epsilons, the corrected tests and the
// rule that picks the correction a report reads. One definition, so both analyses agree.
#pragma once

#include "stats/repeated_measures.hpp"

#include <Eigen/Dense>

#include <cstddef>

namespace hrcsim::stats::detail {

/// P(F > f) on (df1, df2); 0 for f = +inf, NaN for NaN.
double f_upper(double F, double df1, double df2);

/// An orthonormal basis of the contrasts among k levels (columns orthogonal to the ones vector):
/// normalised Helmert contrasts. Mauchly's W and the epsilons do not depend on the basis.
Eigen::MatrixXd orthonormal_contrasts(Eigen::Index k);

/// Mauchly's test as car's summary.Anova.mlm computes it (what afex and JASP print): W =
/// det(T) / (tr(T) / p)^p on the p x p contrast covariance (or SSP) matrix T, and P(chi2 > z)
/// with z = -n rho log W, n the error df, plus the second-order term, in which car writes the
/// number of response columns (`cells`: every within cell of the design, not only the effect's
/// levels). Sets mauchly_* of `r`; leaves them unset when n < p (the matrix is singular).
void mauchly(const Eigen::MatrixXd& t, double n, double cells, RmAnova& r);

/// The Greenhouse-Geisser epsilon tr(T)^2 / (p tr(T^2)), car's Huynh-Feldt epsilon ((n + 1) p
/// gg - 2) / (p (n - p gg)) (unclipped) and Mauchly's test, on the contrast matrix T with n error
/// df and `cells` within cells (see mauchly). Both epsilons NaN when T has no variation.
void sphericity(const Eigen::MatrixXd& t, double error_df, double cells, RmAnova& r);

/// r.gg and r.hf from r.F, r.df1, r.df2 and the epsilons (each clipped at 1).
void apply_corrections(RmAnova& r);

/// Sets r.correction and its reason: `choice`, or with automatic none for one contrast (2
/// levels) or when Mauchly's p >= alpha, else GG when its epsilon < 0.75, else HF.
void choose_correction(RmAnova& r, double alpha, SphericityCorrection choice, std::size_t levels);

} // namespace hrcsim::stats::detail
