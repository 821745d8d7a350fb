#include "lab/paper_claims.hpp"
#include "common/format.hpp"
#include "common/numbers.hpp"

#include "sim/error.hpp"
#include "sim/json_text.hpp"
#include "stats/studentized_range.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace hrcsim::lab {

namespace {

template <class T>
T field(const nlohmann::json& j, const char* key, const std::string& where, const std::string& file) {
  if (!j.contains(key))
    throw ScenarioError(file + ": " + where + "." + key + ": missing");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw ScenarioError(file + ": " + where + "." + key + ": wrong type, got " + j.at(key).dump());
  }
}

std::optional<double> optional_number(const nlohmann::json& j, const char* key) {
  if (!j.contains(key) || j.at(key).is_null())
    return std::nullopt;
  return j.at(key).get<double>();
}

const stats::MeasureAnalysis& analysis_of(const std::map<std::string, stats::MeasureAnalysis>& m,
                                          const std::string& measure) {
  const auto it = m.find(measure);
  if (it == m.end())
    throw std::invalid_argument("no analysis of measure " + measure);
  return it->second;
}

// The Tukey pair for (a, b) in either order, and the sign that turns its diff into a - b.
const stats::TukeyPair& pair_of(const stats::MeasureAnalysis& m, const std::string& a,
                                const std::string& b) {
  for (const auto& p : m.tukey.pairs)
    if ((p.a == a && p.b == b) || (p.a == b && p.b == a))
      return p;
  throw std::invalid_argument("no Tukey pair " + a + " vs " + b + " for " + m.measure);
}

// The Holm-adjusted paired t p-value of the pair, from the analysis's within-subject part.
double paired_holm_p(const stats::MeasureAnalysis& m, const std::string& a, const std::string& b) {
  if (!m.within)
    throw std::invalid_argument("no within-subject analysis of " + m.measure + " to judge " + a + " vs " + b);
  for (const auto& p : m.within->pairwise)
    if ((p.a == a && p.b == b) || (p.a == b && p.b == a))
      return p.p_holm;
  throw std::invalid_argument("no paired comparison " + a + " vs " + b + " for " + m.measure);
}

double group_mean(const stats::MeasureAnalysis& m, const std::string& level) {
  for (const auto& g : m.groups)
    if (g.level == level)
      return g.mean;
  throw std::invalid_argument("no group " + level + " in " + m.measure);
}

// Mean ratio mean_a / mean_b as an interval, from a percent rounded to a whole number.
struct Ratio {
  std::string a, b;
  double lo, hi, mid;
  bool implied;
};

} // namespace

PaperTargets load_targets(const std::string& path) {
  const nlohmann::json j = sim::read_json_file(path, "targets file");
  PaperTargets t;
  t.document = j;
  t.source = j.value("source", "");
  t.alpha = field<double>(j, "alpha", "", path);
  t.mean_total_time_s = field<double>(j, "mean_total_time_s", "", path);
  t.mean_total_time_tolerance_s = field<double>(j, "mean_total_time_tolerance_s", "", path);
  t.percent_tolerance_pp = field<double>(j, "percent_tolerance_pp", "", path);
  for (std::size_t i = 0; i < j.at("differences").size(); ++i) {
    const auto& d = j["differences"][i];
    const std::string where = "differences[" + std::to_string(i) + "]";
    t.differences.push_back({field<std::string>(d, "measure", where, path),
                             field<std::string>(d, "a", where, path),
                             field<std::string>(d, "b", where, path), optional_number(d, "percent"),
                             field<bool>(d, "significant", where, path), optional_number(d, "p"),
                             d.value("quote", "")});
  }
  for (std::size_t i = 0; i < j.at("blocks").size(); ++i) {
    const auto& b = j["blocks"][i];
    const std::string where = "blocks[" + std::to_string(i) + "]";
    t.blocks.push_back({field<std::string>(b, "measure", where, path),
                        field<bool>(b, "significant", where, path), optional_number(b, "p"),
                        b.value("quote", "")});
  }
  return t;
}

std::vector<ClaimRow> claim_rows(const PaperTargets& t) {
  std::vector<ClaimRow> rows;
  for (std::size_t i = 0; i < t.differences.size(); ++i) {
    const auto& d = t.differences[i];
    const std::string pair = d.measure + ": " + d.a + " vs " + d.b;
    if (d.percent)
      rows.push_back({ClaimRow::Kind::percent, pair + " = " + format_printf("%+g%%", *d.percent), *d.percent,
                      d.significant, i});
    std::string sig = pair + (d.significant ? " significant" : " not significant");
    if (d.p)
      sig += " (p = " + format_printf("%g", *d.p) + ")";
    rows.push_back({ClaimRow::Kind::significance, sig, d.p ? *d.p : nan, d.significant, i});
  }
  for (std::size_t i = 0; i < t.blocks.size(); ++i) {
    const auto& b = t.blocks[i];
    std::string text = b.measure + ": block (subject) effect " +
                       (b.significant ? "significant" : "not significant");
    if (b.p)
      text += " (p = " + format_printf("%g", *b.p) + ")";
    rows.push_back({ClaimRow::Kind::block, text, b.p ? *b.p : nan, b.significant, i});
  }
  rows.push_back({ClaimRow::Kind::mean_time,
                  "mean total assembly time = " + format_printf("%g", t.mean_total_time_s) + " s",
                  t.mean_total_time_s, false, 0});
  return rows;
}

double percent_difference(const stats::MeasureAnalysis& m, const std::string& a,
                          const std::string& b) {
  return stats::percent_difference(group_mean(m, a), group_mean(m, b), m.both_signs);
}

namespace {

// 1. Ratios between means from the stated percentages, and the ones they imply (two stated
// ratios that chain, p/q and q/s, imply p/s): each implied ratio checked against a stated one,
// or reported as the percentage the paper does not give. Returns the stated and implied ratios.
std::vector<Ratio> audit_ratio_chains(const PaperTargets& t, const std::vector<ClaimRow>& rows,
                                      const std::string& measure, Audit& audit) {
  std::vector<Ratio> ratios;
  for (const auto& d : t.differences)
    if (d.measure == measure && d.percent)
      ratios.push_back({d.a, d.b, 1 + (*d.percent - 0.5) / 100, 1 + (*d.percent + 0.5) / 100,
                        1 + *d.percent / 100, false});
  const std::size_t stated = ratios.size();
  // Each stated ratio read both ways; two that chain (p/q and q/s) imply p/s.
  std::vector<Ratio> oriented;
  for (std::size_t i = 0; i < stated; ++i) {
    const Ratio& r = ratios[i];
    oriented.push_back(r);
    oriented.push_back({r.b, r.a, 1 / r.hi, 1 / r.lo, 1 / r.mid, false});
  }
  auto stated_as = [&](const std::string& a, const std::string& b) -> const Ratio* {
    for (std::size_t k = 0; k < stated; ++k)
      if (ratios[k].a == a && ratios[k].b == b)
        return &ratios[k];
    return nullptr;
  };
  std::vector<std::array<std::string, 3>> triangles;
  for (std::size_t i = 0; i < oriented.size(); ++i)
    for (std::size_t j = 0; j < oriented.size(); ++j) {
      const Ratio &x = oriented[i], &y = oriented[j];
      if (x.b != y.a || x.a == y.b || (i ^ 1) == j)
        continue;
      const Ratio implied{x.a, y.b, x.lo * y.lo, x.hi * y.hi, x.mid * y.mid, true};
      // Name the identity in the orientation a claim uses, if one does.
      Ratio shown = implied;
      if (stated_as(implied.b, implied.a) || (!stated_as(implied.a, implied.b) &&
                                               std::any_of(t.differences.begin(), t.differences.end(),
                                                           [&](const DifferenceClaim& d) {
                                                             return d.measure == measure &&
                                                                    d.a == implied.b &&
                                                                    d.b == implied.a;
                                                           })))
        shown = {implied.b, implied.a, 1 / implied.hi, 1 / implied.lo, 1 / implied.mid, true};
      // One identity per triangle of levels: the other two readings say the same.
      std::array<std::string, 3> triangle{x.a, x.b, y.b};
      std::sort(triangle.begin(), triangle.end());
      if (std::find(triangles.begin(), triangles.end(), triangle) != triangles.end())
        continue;
      triangles.push_back(triangle);
      const bool inverted = shown.a != implied.a;
      const std::string product = "(" + x.a + "/" + x.b + ") x (" + y.a + "/" + y.b + ")";
      const std::string values = format_printf("%.4f", x.mid) + " x " + format_printf("%.4f", y.mid);
      const std::string chain = inverted ? "1 / " + product + " = 1 / (" + values + ")"
                                         : product + " = " + values;
      if (const Ratio* z = stated_as(shown.a, shown.b)) {
        const bool overlap = z->lo <= shown.hi && shown.lo <= z->hi;
        audit.findings.push_back(
            measure + ": " + shown.a + "/" + shown.b + " = " + chain + " = " +
            format_printf("%.4f", shown.mid) + ", stated " + format_printf("%.4f", z->mid) +
            (overlap ? ": consistent within the rounding of whole percentages"
                     : ": inconsistent even allowing for rounding"));
        if (!overlap)
          for (std::size_t r = 0; r < rows.size(); ++r)
            if (rows[r].kind == ClaimRow::Kind::percent &&
                t.differences[rows[r].source].measure == measure)
              audit.satisfiable[r] = false;
      } else {
        ratios.push_back(shown);
        audit.findings.push_back(measure + ": implied " + shown.a + " vs " + shown.b + " = " +
                                 chain + " -> " +
                                 format_printf("%+.1f%%", (shown.mid - 1) * 100) + " (" +
                                 format_printf("%+.1f", (shown.lo - 1) * 100) + " to " +
                                 format_printf("%+.1f", (shown.hi - 1) * 100) +
                                 " allowing for rounding); the paper gives no percentage");
      }
    }
  return ratios;
}

// 2. Every difference as a fraction of one reference mean (the first claim's b): a pair stated
// not significant cannot differ more than a pair stated significant (Tukey's one standard
// error for every pair with equal group sizes).
void audit_significance_order(const PaperTargets& t, const std::vector<ClaimRow>& rows,
                              const std::string& measure, const std::vector<Ratio>& ratios,
                              const std::map<std::string, double>& df, double groups, Audit& audit) {
  auto ratio_to = [&](const std::string& level, const std::string& ref) -> std::optional<double> {
    if (level == ref)
      return 1.0;
    for (const auto& r : ratios) {
      if (r.a == level && r.b == ref)
        return r.mid;
      if (r.b == level && r.a == ref)
        return 1 / r.mid;
    }
    return std::nullopt;
  };
  std::string ref;
  for (const auto& d : t.differences)
    if (d.measure == measure && d.percent) {
      ref = d.b;
      break;
    }
  if (ref.empty())
    return;
  struct Gap {
    std::size_t row;
    const DifferenceClaim* claim;
    double size; // |mean_a - mean_b| / mean_ref
  };
  std::vector<Gap> gaps;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].kind != ClaimRow::Kind::significance)
      continue;
    const DifferenceClaim& d = t.differences[rows[r].source];
    if (d.measure != measure)
      continue;
    const auto ra = ratio_to(d.a, ref), rb = ratio_to(d.b, ref);
    if (ra && rb)
      gaps.push_back({r, &d, std::abs(*ra - *rb)});
  }
  for (const Gap& quiet : gaps) {
    if (quiet.claim->significant)
      continue;
    for (const Gap& loud : gaps) {
      if (!loud.claim->significant || quiet.size < loud.size)
        continue;
      audit.satisfiable[quiet.row] = false;
      std::string text =
          measure + ": " + quiet.claim->a + " vs " + quiet.claim->b + " differs by " +
          format_printf("%.1f%%", quiet.size * 100) + " of the " + ref + " mean, more than " +
          loud.claim->a + " vs " + loud.claim->b + " (" + format_printf("%.1f%%", loud.size * 100) +
          "); Tukey HSD with equal group sizes uses one standard error for every pair, so the "
          "larger difference cannot be the less significant one: '" + quiet.claim->a + " vs " +
          quiet.claim->b + " not significant' cannot hold together with '" + loud.claim->a +
          " vs " + loud.claim->b + " significant'";
      const auto it = df.find(measure);
      if (quiet.claim->p && it != df.end()) {
        const stats::StudentizedRange dist(groups, it->second);
        const double q_quiet = stats::quantile(boost::math::complement(dist, *quiet.claim->p));
        const double q_loud = q_quiet * loud.size / quiet.size;
        text += ". With p = " + format_printf("%g", *quiet.claim->p) + " (q = " + format_printf("%.2f", q_quiet) +
                " for k = " + format_printf("%g", groups) + ", df = " + format_printf("%g", it->second) + "), " +
                loud.claim->a + " vs " + loud.claim->b + " would have q = " +
                format_printf("%.2f", q_quiet) + " x " + format_printf("%.1f", loud.size * 100) + " / " +
                format_printf("%.1f", quiet.size * 100) + " = " + format_printf("%.2f", q_loud) + ", p = " +
                format_printf("%.3f", stats::sf(dist, q_loud)) + ", not the reported p < 0.001";
      }
      audit.findings.push_back(text);
      break;
    }
  }
}

} // namespace

Audit audit_claims(const PaperTargets& t, const std::vector<ClaimRow>& rows,
                   const std::map<std::string, double>& df, double groups) {
  Audit audit;
  audit.satisfiable.assign(rows.size(), true);
  std::vector<std::string> measures;
  for (const auto& d : t.differences)
    if (std::find(measures.begin(), measures.end(), d.measure) == measures.end())
      measures.push_back(d.measure);
  for (const auto& measure : measures) {
    const std::vector<Ratio> ratios = audit_ratio_chains(t, rows, measure, audit);
    audit_significance_order(t, rows, measure, ratios, df, groups, audit);
  }
  if (audit.findings.empty())
    audit.findings.push_back("no two claims contradict each other");
  return audit;
}

std::vector<ClaimCheck> check_claims(const PaperTargets& t, const std::vector<ClaimRow>& rows,
                                     const std::map<std::string, stats::MeasureAnalysis>& analyses,
                                     double mean_total_time_s, ClaimJudge judge) {
  const auto pair_p = [judge](const stats::MeasureAnalysis& m, const std::string& a, const std::string& b) {
    return judge == ClaimJudge::rm ? paired_holm_p(m, a, b) : pair_of(m, a, b).p_adj;
  };
  std::vector<ClaimCheck> checks;
  for (const ClaimRow& row : rows) {
    ClaimCheck c;
    switch (row.kind) {
    case ClaimRow::Kind::percent: {
      const DifferenceClaim& d = t.differences[row.source];
      const auto& m = analysis_of(analyses, d.measure);
      c.simulated = percent_difference(m, d.a, d.b);
      c.simulated_p = pair_p(m, d.a, d.b);
      c.reproduced = std::abs(c.simulated - row.paper) <= t.percent_tolerance_pp;
      break;
    }
    case ClaimRow::Kind::significance: {
      const DifferenceClaim& d = t.differences[row.source];
      const auto& m = analysis_of(analyses, d.measure);
      c.simulated_p = pair_p(m, d.a, d.b);
      c.simulated = c.simulated_p;
      const bool significant = c.simulated_p < t.alpha;
      c.reproduced = significant == d.significant;
      if (c.reproduced && significant && d.percent)
        c.reproduced = (percent_difference(m, d.a, d.b) < 0) == (*d.percent < 0);
      break;
    }
    case ClaimRow::Kind::block: {
      if (judge == ClaimJudge::rm) {
        c.simulated = c.simulated_p = nan;
        break;
      }
      const BlockClaim& b = t.blocks[row.source];
      const auto& m = analysis_of(analyses, b.measure);
      c.simulated_p = m.block_anova ? m.block_anova->block()->p : nan;
      c.simulated = c.simulated_p;
      c.reproduced = m.block_anova && (c.simulated_p < t.alpha) == b.significant;
      break;
    }
    case ClaimRow::Kind::mean_time:
      c.simulated = mean_total_time_s;
      c.simulated_p = nan;
      c.reproduced = std::abs(mean_total_time_s - t.mean_total_time_s) <=
                     t.mean_total_time_tolerance_s;
      break;
    }
    checks.push_back(c);
  }
  return checks;
}

} // namespace hrcsim::lab
