#include "stats/analysis.hpp"

#include "common/format.hpp"
#include "stats/error.hpp"

#include <algorithm>

namespace hrcsim::stats {

namespace {

// "F(79,158)=3.21, p<0.001", the way SPSS and APA style report a test.
std::string test_text(const AnovaRow& effect, const AnovaRow& residual) {
  return "F(" + format_printf("%g", effect.df) + "," + format_printf("%g", residual.df) +
         ")=" + format_printf("%.3g", effect.F) + ", " +
         (effect.p < 0.001 ? "p<0.001" : "p=" + format_p_value(effect.p));
}

// The first level, in level order, for which `subject` has no value.
std::string first_missing_level(const LongTable& t, const std::string& subject) {
  std::vector<bool> seen(t.levels.size(), false);
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t.subjects[t.subject_of[i]] == subject)
      seen[t.level_of[i]] = true;
  for (std::size_t l = 0; l < seen.size(); ++l)
    if (!seen[l])
      return t.levels[l];
  return "";
}

// Values that differ only by round-off (1.0 and 1.0000000000000002) carry no information; an
// F on them would be a number made of rounding. Treated as the constant they are.
void flatten_round_off(LongTable& table, std::vector<std::string>& notes) {
  if (table.values.empty())
    return;
  const auto [lo, hi] = std::minmax_element(table.values.begin(), table.values.end());
  const double largest = std::max(std::abs(*lo), std::abs(*hi));
  if (*hi > *lo && *hi - *lo <= 1e-9 * largest) {
    notes.push_back("no variation: the values differ only by round-off (range " +
                    format_printf("%.2g", *hi - *lo) + " at size " + format_printf("%.4g", largest) +
                    "); treated as constant");
    std::fill(table.values.begin(), table.values.end(), *lo);
  }
}

// Which model the analysis uses (a.design) and why (a.design_reason), from the option and the
// data's block structure.
void choose_design(MeasureAnalysis& a, const LongTable& table, const AnalysisOptions& options, bool has_blocks) {
  switch (options.design) {
  case DesignChoice::oneway:
    a.design = "oneway";
    a.design_reason = "one-way ANOVA forced (--design oneway)";
    return;
  case DesignChoice::block:
    if (!has_blocks)
      throw DataError(table.source + ": " + table.measure +
                      ": --design block needs every subject to have every treatment, but each "
                      "subject has one observation");
    a.design = "block";
    a.design_reason = "randomized block design forced (--design block); block term " +
                      test_text(*a.block_anova->block(), a.block_anova->residual());
    return;
  case DesignChoice::automatic:
    if (!has_blocks) {
      a.design = "oneway";
      a.design_reason = "each subject has one observation: between-subject one-way ANOVA";
      return;
    }
    a.design = "block";
    a.design_reason = "every subject has every level: within-subject (block) model; the block "
                      "term (" + test_text(*a.block_anova->block(), a.block_anova->residual()) +
                      ") does not decide it (--design paper applies the paper's keep-if-significant "
                      "rule)";
    return;
  case DesignChoice::paper:
    break;
  }
  if (!has_blocks) {
    a.design = "oneway";
    a.design_reason = "no complete block structure (each subject has one observation): "
                      "one-way ANOVA";
    return;
  }
  const AnovaRow& block = *a.block_anova->block();
  const std::string test = test_text(block, a.block_anova->residual());
  if (block.p < options.alpha) {
    a.design = "block";
    a.design_reason = "paper's procedure: block term kept: " + test + ", below alpha = " +
                      format_printf("%g", options.alpha);
  } else {
    a.design = "oneway";
    a.design_reason = "paper's procedure: block term dropped: " + test + ", not below alpha = " +
                      format_printf("%g", options.alpha) + "; one-way ANOVA used";
  }
}

// The full report's parts: the within-subject (sphericity) analysis, the between-subject
// alternatives and two-group tests, and the residuals' normality.
void add_full_report(MeasureAnalysis& a, const LongTable& table, const AnalysisOptions& options,
                     bool has_blocks, const AnovaRow& residual) {
  if (has_blocks)
    a.within = within_subject_analysis(table, options.alpha, options.correction);
  if (a.design == "oneway") {
    a.between = between_subject_analysis(table, options.conf_level);
    a.notes.insert(a.notes.end(), a.between->notes.begin(), a.between->notes.end());
    if (table.levels.size() == 2) {
      std::vector<double> x, y;
      for (std::size_t i = 0; i < table.size(); ++i)
        (table.level_of[i] == 0 ? x : y).push_back(table.values[i]);
      if (x.size() >= 2 && y.size() >= 2)
        a.two_group = two_group_tests(table.levels[0], x, table.levels[1], y, options.conf_level);
    }
  }
  const std::vector<double> residuals = a.design == "block" ? block_residuals(table) : one_way_residuals(table);
  // Residuals at round-off level (no variation left by the model) are not data to test.
  if (!(residual.ss > 0))
    a.residual_normality_note = "Shapiro-Wilk not run: the model leaves no residual variation";
  else
    a.residual_normality = shapiro_wilk(residuals, &a.residual_normality_note);
  if (!a.residual_normality)
    a.notes.push_back(a.residual_normality_note);
}

} // namespace

MeasureAnalysis analyze_measure(const LongTable& input, const AnalysisOptions& options) {
  MeasureAnalysis a;
  a.measure = input.measure;
  a.notes = input.notes;
  LongTable table = input;
  flatten_round_off(table, a.notes);
  BlockStructure structure = block_structure(table);

  // Subjects with some but not all treatments: blocks are ambiguous. Fail, or drop them.
  const bool wants_blocks = options.design != DesignChoice::oneway;
  if (structure.repeated && !structure.complete && wants_blocks) {
    if (!options.drop_incomplete)
      throw DataError(table.source + ": " + table.measure + ": subject '" +
                      structure.incomplete.front() + "' has no value for level '" +
                      first_missing_level(table, structure.incomplete.front()) +
                      "'; subjects missing a treatment: " + join_names(structure.incomplete) +
                      " (--drop-incomplete drops them)");
    a.notes.push_back("dropped " + std::to_string(structure.incomplete.size()) +
                      " subject(s) missing a treatment: " + join_names(structure.incomplete) +
                      "; " + std::to_string(table.subjects.size() - structure.incomplete.size()) +
                      " of " + std::to_string(table.subjects.size()) + " subjects remain");
    table = without_subjects(table, structure.incomplete);
    structure = block_structure(table);
  }

  a.groups = summarize_groups(table);
  a.both_signs = std::any_of(table.values.begin(), table.values.end(), [](double v) { return v < 0; }) &&
                 std::any_of(table.values.begin(), table.values.end(), [](double v) { return v > 0; });
  a.oneway_anova = one_way_anova(table);
  const bool has_blocks = structure.repeated && structure.complete && table.subjects.size() >= 2;
  if (has_blocks)
    a.block_anova = randomized_block_anova(table);
  choose_design(a, table, options, has_blocks);

  const AnovaRow& residual = a.design == "block" ? a.block_anova->residual() : a.oneway_anova.residual();
  a.tukey = tukey_hsd(a.groups, residual.ms, residual.df, options.conf_level, a.design, options.tukey_p_values);
  for (const TukeyPair& p : a.tukey.pairs) {
    double mean_a = 0, mean_b = 0;
    for (const auto& g : a.groups) {
      if (g.level == p.a)
        mean_a = g.mean;
      if (g.level == p.b)
        mean_b = g.mean;
    }
    a.percent_differences.push_back({p.a, p.b, percent_difference(mean_a, mean_b, a.both_signs)});
  }
  if (options.full_report)
    add_full_report(a, table, options, has_blocks, residual);
  return a;
}

} // namespace hrcsim::stats
