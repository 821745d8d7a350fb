// `analyze --tables DIR`: the analysis as tidy CSV tables a paper's tables are made from.
#pragma once

#include "lab/analyze_job.hpp"

#include <string>

namespace hrcsim::lab {

/// Writes into `dir` (created if missing):
///   descriptives.csv  measure, level, n, mean, sd, se, ci_low, ci_high (t interval at conf_level)
///   anova.csv         measure, analysis, term, df, df_residual, ss, ms, F, p: every ANOVA table
///                     (block, oneway, repeated_measures and its gg / hf rows, welch)
///   pairwise.csv      measure, test, a, b, estimate, lwr, upr, statistic, df, p, p_adj,
///                     significant: Tukey, paired t (Holm), Wilcoxon (Holm), Games-Howell
/// Numbers in shortest round-trip form, NA where a value does not apply; `significant` is
/// TRUE / FALSE for p_adj < alpha. Every table is built before any is written, and each file is
/// written atomically. OutputError if `dir` cannot be created or written.
void write_analysis_tables(const AnalyzeReport& report, const std::string& dir);

} // namespace hrcsim::lab
