// `analyze --tables DIR`: the analysis as tidy CSV tables a paper's tables are made from.
#pragma once

#include "jobs/analyze_job.hpp"

#include <string>

namespace hrcsim::lab {

/// Writes into `dir` (created if missing):
///   descriptives.csv  measure, level, n, mean, sd, se, ci_low, ci_high (t interval at conf_level)
///   anova.csv         measure, analysis, term, df, df_residual, ss, ms, F, p: every ANOVA table
///                     (block, oneway, repeated_measures and its gg / hf rows, welch)
///   pairwise.csv      measure, test, a, b, estimate, lwr, upr, statistic, df, p, p_adj,
///                     significant: Tukey, paired t (Holm), Wilcoxon (Holm), Games-Howell
/// With declared factors (--within / --between) instead:
///   descriptives.csv  measure, one column per factor, n, mean, sd, se, ci_low, ci_high
///   anova.csv         measure, effect, correction (none / gg / hf), df1, df2, F, p, ges, pes,
///                     reported (TRUE on the row the correction rule chose)
///   pairwise.csv      measure, effect, contrast, estimate, se, df, ci_low, ci_high (unadjusted),
///                     t, p, p_holm, d, significant
///   simple_effects.csv measure, by, level, effect, df1, df2, F, p, significant
/// Numbers in shortest round-trip form, NA where a value does not apply; `significant` is
/// TRUE / FALSE for p_adj < alpha. Every table is built before any is written, and each file is
/// written atomically. OutputError if `dir` cannot be created or written.
void write_analysis_tables(const AnalyzeReport& report, const std::string& dir);

} // namespace hrcsim::lab
