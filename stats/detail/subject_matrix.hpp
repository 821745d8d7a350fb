// The subjects x levels matrix of a complete one-factor design, for the analyses that work on it
// (the repeated-measures ANOVA, the block ANOVA). Kept out of repeated_measures.hpp so that the
// public analysis headers, which every experiment and CLI file includes, do not pull in Eigen.
#pragma once

#include "stats/long_table.hpp"

#include <Eigen/Dense>

namespace hrcsim::stats {

/// Every subject has every level once; DataError otherwise, naming the first subject and level
/// that are missing.
Eigen::MatrixXd subject_level_matrix(const LongTable& table);

} // namespace hrcsim::stats
