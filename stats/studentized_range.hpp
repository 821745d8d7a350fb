// The studentized range distribution: the law of Q = (max - min of k independent N(0,1)) / S,
// with S^2 ~ chi^2_df / df independent. It is the reference distribution of Tukey's HSD test.
// Reference: Hartley (1942); Copenhaver & Holland (1988), "Computation of the distribution of the
// maximum studentized range statistic", J. Stat. Comput. Simul. 30:1-15.
#pragma once

#include <boost/math/distributions/complement.hpp>

#include <limits>
#include <vector>

namespace hrcsim::stats {

/// Whether (groups, df) are parameters of the distribution: groups a finite number >= 2, df > 0
/// (+infinity, the known-variance limit, included). The one statement of the domain: the
/// constructor throws outside it, the Python module's array functions give NaN there.
bool in_domain(double groups, double df);

/// Parameters of the distribution, checked on construction (Boost.Math style: std::domain_error
/// outside in_domain). df = +infinity is the known-variance limit.
class StudentizedRange {
public:
  StudentizedRange(double groups, double df);
  double groups() const { return groups_; }
  double df() const { return df_; }

private:
  double groups_;
  double df_;
};

/// P(Q <= q). q <= 0 gives 0, q = +inf gives 1; NaN throws std::domain_error.
double cdf(const StudentizedRange& dist, double q);

/// P(Q > q), computed directly (never as 1 - cdf), so small p-values keep their digits.
double sf(const StudentizedRange& dist, double q);

/// Boost-style upper tail: cdf(boost::math::complement(dist, q)) == sf(dist, q).
inline double cdf(const boost::math::complemented2_type<StudentizedRange, double>& c) {
  return sf(c.dist, c.param);
}

/// The q with P(Q <= q) = p, for p in [0, 1].
double quantile(const StudentizedRange& dist, double p);

/// The q with P(Q > q) = alpha: quantile(complement(dist, alpha)), accurate for tiny alpha.
double quantile(const boost::math::complemented2_type<StudentizedRange, double>& c);

/// The critical values of a printed Tukey table: q(1 - alpha; k, df) for every k in [k_min, k_max]
/// (outer index) and every df (inner), computed in parallel, the same whatever the core count.
std::vector<std::vector<double>> critical_values(double alpha, int k_min, int k_max,
                                                 const std::vector<double>& dfs);

/// The df rows of the classic tables: 1..20, 24, 30, 40, 60, 120 and infinity.
std::vector<double> classic_table_dfs();

} // namespace hrcsim::stats
