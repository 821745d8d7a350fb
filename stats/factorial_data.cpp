#include "stats/factorial_data.hpp"

#include "common/format.hpp"
#include "common/suggest.hpp"
#include "stats/descriptive.hpp"
#include "stats/detail/data_messages.hpp"
#include "stats/error.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <unordered_map>

namespace hrcsim::stats {

namespace {

using detail::fail_at;
using detail::quote_name;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// One factor as read: its levels in first-seen order and the first line of each.
struct FactorReading {
  std::string name;
  std::size_t column = 0;
  std::vector<std::string> levels;
  std::vector<std::size_t> first_line;
  std::unordered_map<std::string, std::size_t> index;

  std::size_t intern(const std::string& level, std::size_t line) {
    const auto [it, added] = index.try_emplace(level, levels.size());
    if (added) {
      levels.push_back(level);
      first_line.push_back(line);
    }
    return it->second;
  }
};

// The final level order of a factor, and the new index of each level as read. DataError for
// levels that differ only in case, a factor with one level, a --levels list that is not a
// permutation of the levels.
std::vector<std::size_t> order_levels(const std::string& source, const FactorReading& f,
                                      const FactorialOptions& options, Factor& out) {
  std::map<std::string, std::size_t> by_lower;
  for (std::size_t l = 0; l < f.levels.size(); ++l) {
    const auto [it, fresh] = by_lower.try_emplace(lower(f.levels[l]), l);
    if (!fresh)
      fail_at(source, f.first_line[l],
              "column " + quote_name(f.name) + ": level " + quote_name(f.levels[l]) +
                  " differs only in case from " + quote_name(f.levels[it->second]) + " (line " +
                  std::to_string(f.first_line[it->second]) +
                  "); levels are case-sensitive: correct the spelling");
  }
  if (f.levels.size() < 2)
    throw DataError(source + ": column " + quote_name(f.name) + ": a factor needs at least 2 levels, got " +
                    std::to_string(f.levels.size()) +
                    (f.levels.empty() ? std::string() : " (" + f.levels.front() + ")"));
  out.name = f.name;
  const auto given = options.level_order.find(f.name);
  if (given == options.level_order.end()) {
    out.levels = level_order_for(f.levels, options.preferred);
  } else {
    const std::vector<std::string>& wanted = given->second;
    for (const auto& w : wanted)
      if (f.index.count(w) == 0) {
        std::string msg = source + ": levels of " + quote_name(f.name) + ": no level " + quote_name(w);
        if (auto best = nearest(w, f.levels))
          msg += " (did you mean " + quote_name(*best) + "?)";
        throw DataError(msg + "; levels are: " + join_names(f.levels));
      }
    const std::set<std::string> listed(wanted.begin(), wanted.end());
    if (listed.size() != wanted.size() || listed.size() != f.levels.size()) {
      std::vector<std::string> unlisted;
      for (const auto& level : f.levels)
        if (listed.count(level) == 0)
          unlisted.push_back(level);
      throw DataError(source + ": levels of " + quote_name(f.name) + ": expected every level once" +
                      (unlisted.empty() ? " (a level is listed twice)"
                                        : "; missing: " + join_names(unlisted)));
    }
    out.levels = wanted;
  }
  std::vector<std::size_t> new_index(f.levels.size());
  for (std::size_t l = 0; l < out.levels.size(); ++l)
    new_index[f.index.at(out.levels[l])] = l;
  return new_index;
}

// Cell index with the first factor varying slowest.
std::size_t flat_index(const std::vector<std::size_t>& levels, const std::vector<Factor>& factors,
                       std::size_t offset) {
  std::size_t index = 0;
  for (std::size_t f = 0; f < factors.size(); ++f)
    index = index * factors[f].size() + levels[offset + f];
  return index;
}

std::string cell_text(const std::vector<Factor>& factors, const std::vector<std::size_t>& levels) {
  std::string text;
  for (std::size_t f = 0; f < factors.size(); ++f)
    text += (f ? ", " : "") + factors[f].name + "=" + factors[f].levels[levels[f]];
  return text;
}

} // namespace

std::vector<std::size_t> unflatten(std::size_t index, const std::vector<Factor>& factors) {
  std::vector<std::size_t> levels(factors.size());
  for (std::size_t f = factors.size(); f-- > 0;) {
    levels[f] = index % factors[f].size();
    index /= factors[f].size();
  }
  return levels;
}

std::size_t FactorialData::between_cells() const {
  std::size_t cells = 1;
  for (const auto& f : between)
    cells *= f.size();
  return cells;
}

std::vector<std::size_t> FactorialData::group_sizes() const {
  std::vector<std::size_t> sizes(between_cells(), 0);
  for (std::size_t g : group_of)
    ++sizes[g];
  return sizes;
}

std::vector<std::size_t> FactorialData::cell_levels(std::size_t g, std::size_t w) const {
  std::vector<std::size_t> levels = unflatten(w, within);
  const std::vector<std::size_t> b = unflatten(g, between);
  levels.insert(levels.end(), b.begin(), b.end());
  return levels;
}

std::string FactorialData::cell_name(std::size_t g, std::size_t w) const {
  std::vector<Factor> factors = within;
  factors.insert(factors.end(), between.begin(), between.end());
  return cell_text(factors, cell_levels(g, w));
}

std::vector<double> cell_values(const FactorialData& data, std::size_t g, std::size_t w) {
  std::vector<double> values;
  for (std::size_t s = 0; s < data.subjects.size(); ++s)
    if (data.group_of[s] == g)
      values.push_back(data.y(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(w)));
  return values;
}

FactorialData factorial_data(const CsvFile& csv, const FactorialDesign& design,
                             const std::string& measure, const FactorialOptions& options) {
  if (design.within.empty() && design.between.empty())
    throw DataError(csv.source + ": no factor: name within-subject factors (--within) or "
                                 "between-subject factors (--between)");
  if (!design.within.empty() && design.subject.empty())
    throw DataError(csv.source + ": within-subject factors (" + join_names(design.within) +
                    ") need the subject column (--subject)");
  // Each column has one role.
  std::map<std::string, std::string> role;
  auto claim = [&](const std::string& column, const std::string& as) {
    const auto [it, fresh] = role.try_emplace(column, as);
    if (!fresh)
      throw DataError(csv.source + ": column " + quote_name(column) + " is named as " + it->second +
                      " and as " + as + ": each column has one role");
  };
  if (!design.subject.empty())
    claim(design.subject, "the subject");
  for (const auto& w : design.within)
    claim(w, "a within factor");
  for (const auto& b : design.between)
    claim(b, "a between factor");
  claim(measure, "the measure");

  const bool has_subject = !design.subject.empty();
  const std::size_t s_col = has_subject ? column_index(csv, design.subject) : 0;
  const std::size_t m_col = column_index(csv, measure);
  std::vector<FactorReading> factors;
  for (const auto& names : {design.within, design.between})
    for (const auto& name : names)
      factors.push_back({name, column_index(csv, name), {}, {}, {}});
  const std::size_t n_within = design.within.size();
  const std::size_t n_factors = factors.size();

  // Pass 1: the rows that carry a value, with their subject and level indices as read.
  struct Row {
    std::size_t subject, line;
    double value;
  };
  std::vector<Row> rows;
  std::vector<std::size_t> levels_read; // n_factors per row
  std::vector<std::string> subjects;
  std::vector<std::size_t> subject_line;
  std::unordered_map<std::string, std::size_t> subject_index;
  std::size_t missing_factor = 0, missing_value = 0;
  const double bound =
      std::sqrt(std::numeric_limits<double>::max() / (4.0 * static_cast<double>(csv.rows.size())));
  std::vector<std::size_t> levels(n_factors);
  std::string key;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& row = csv.rows[r];
    const std::size_t line = csv.lines[r];
    bool missing = has_subject && is_missing(row[s_col]);
    for (std::size_t f = 0; f < n_factors && !missing; ++f)
      missing = is_missing(row[factors[f].column]);
    if (missing) {
      ++missing_factor;
      continue;
    }
    const std::optional<double> value = number_cell(csv, r, m_col);
    if (!value) {
      ++missing_value;
      continue;
    }
    if (std::abs(*value) > bound)
      fail_at(csv.source, line,
              "column " + quote_name(measure) + ": " + quote_name(trimmed(row[m_col])) +
                  " is too large to analyse: sums of squares overflow beyond |value| = " +
                  format_printf("%.3g", bound) + " (rescale the column)");
    for (std::size_t f = 0; f < n_factors; ++f)
      levels[f] = factors[f].intern(trimmed(row[factors[f].column]), line);
    if (!has_subject) {
      key = "row" + std::to_string(line);
    } else {
      key = trimmed(row[s_col]);
      if (options.ids_restart)
        for (std::size_t f = n_within; f < n_factors; ++f)
          key += (f == n_within ? " (" : ", ") + factors[f].name + "=" +
                 factors[f].levels[levels[f]] + (f + 1 == n_factors ? ")" : "");
    }
    const auto [it, added] = subject_index.try_emplace(key, subjects.size());
    if (added) {
      subjects.push_back(key);
      subject_line.push_back(line);
    }
    rows.push_back({it->second, line, *value});
    levels_read.insert(levels_read.end(), levels.begin(), levels.end());
  }
  if (rows.empty())
    throw DataError(csv.source + ": column " + quote_name(measure) +
                    ": no row with a value and every factor given");

  FactorialData d;
  d.source = csv.source;
  d.measure = measure;
  d.rows_used = rows.size();
  std::vector<std::vector<std::size_t>> new_index(n_factors);
  for (std::size_t f = 0; f < n_factors; ++f) {
    Factor out;
    new_index[f] = order_levels(csv.source, factors[f], options, out);
    (f < n_within ? d.within : d.between).push_back(std::move(out));
  }
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t f = 0; f < n_factors; ++f)
      levels_read[i * n_factors + f] = new_index[f][levels_read[i * n_factors + f]];

  // Each subject's between cell, and the same for all its rows.
  constexpr std::size_t unset = std::numeric_limits<std::size_t>::max();
  const std::size_t n = subjects.size();
  std::vector<std::size_t> group(n, unset), group_line(n, 0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t s = rows[i].subject;
    const std::vector<std::size_t> row_levels(levels_read.begin() + static_cast<std::ptrdiff_t>(i * n_factors),
                                              levels_read.begin() + static_cast<std::ptrdiff_t>((i + 1) * n_factors));
    const std::size_t g = flat_index(row_levels, d.between, n_within);
    if (group[s] == unset) {
      group[s] = g;
      group_line[s] = rows[i].line;
    } else if (group[s] != g) {
      const std::vector<std::size_t> was = unflatten(group[s], d.between);
      std::size_t f = 0;
      while (was[f] == row_levels[n_within + f])
        ++f;
      fail_at(csv.source, rows[i].line,
              "subject " + quote_name(subjects[s]) + " has " + d.between[f].name + " " +
                  quote_name(d.between[f].levels[row_levels[n_within + f]]) + " here but " +
                  quote_name(d.between[f].levels[was[f]]) + " on line " + std::to_string(group_line[s]) +
                  ": a subject belongs to one level of a between factor; ids that restart in each "
                  "group? --ids-restart reads a subject as its id within its group (or declare " +
                  d.between[f].name + " with --within)");
    }
  }

  // Cells: sums and counts (or the values, for medians) per subject x within cell.
  std::size_t cells = 1;
  for (const auto& f : d.within)
    cells *= f.size();
  std::vector<double> sum(n * cells, 0.0);
  std::vector<std::size_t> count(n * cells, 0), first_line(n * cells, 0);
  std::vector<std::vector<double>> held(options.aggregate == Aggregate::median ? n * cells : 0);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::vector<std::size_t> row_levels(levels_read.begin() + static_cast<std::ptrdiff_t>(i * n_factors),
                                              levels_read.begin() + static_cast<std::ptrdiff_t>(i * n_factors + n_within));
    const std::size_t c = rows[i].subject * cells + flat_index(row_levels, d.within, 0);
    if (count[c] > 0 && options.aggregate == Aggregate::none)
      fail_at(csv.source, rows[i].line,
              "subject " + quote_name(subjects[rows[i].subject]) + " already has a row for " +
                  (n_within ? cell_text(d.within, row_levels) : std::string("its group")) +
                  " (line " + std::to_string(first_line[c]) +
                  "): repeated trials? --aggregate mean|median combines them per subject and cell" +
                  (n_within ? "" : "; or a within factor not declared (--within)"));
    if (count[c] == 0)
      first_line[c] = rows[i].line;
    ++count[c];
    sum[c] += rows[i].value;
    if (!held.empty())
      held[c].push_back(rows[i].value);
  }

  // Subjects missing a within cell: an error naming the first, or dropped.
  std::vector<std::string> incomplete;
  std::vector<bool> keep(n, true);
  for (std::size_t s = 0; s < n; ++s)
    for (std::size_t c = 0; c < cells; ++c)
      if (count[s * cells + c] == 0) {
        if (!options.drop_incomplete)
          fail_at(csv.source, subject_line[s],
                  "subject " + quote_name(subjects[s]) + " has no value for " +
                      cell_text(d.within, unflatten(c, d.within)) +
                      "; a within-subject analysis needs every subject in every cell "
                      "(--drop-incomplete drops such subjects)");
        keep[s] = false;
        incomplete.push_back(subjects[s]);
        break;
      }
  std::size_t kept = 0, combined = 0;
  for (std::size_t s = 0; s < n; ++s)
    kept += keep[s] ? 1 : 0;
  d.y.resize(static_cast<Eigen::Index>(kept), static_cast<Eigen::Index>(cells));
  for (std::size_t s = 0, row = 0; s < n; ++s) {
    if (!keep[s])
      continue;
    d.subjects.push_back(subjects[s]);
    d.group_of.push_back(group[s]);
    for (std::size_t c = 0; c < cells; ++c) {
      const std::size_t i = s * cells + c;
      double value = sum[i] / static_cast<double>(count[i]);
      if (count[i] > 1) {
        ++combined;
        if (options.aggregate == Aggregate::median) {
          std::sort(held[i].begin(), held[i].end());
          value = sorted_quantile(held[i], 0.5);
        }
      }
      d.y(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(c)) = value;
    }
    ++row;
  }

  if (missing_factor > 0)
    d.notes.push_back(std::to_string(missing_factor) + (missing_factor == 1 ? " row" : " rows") +
                      " with a missing subject or factor level dropped");
  if (missing_value > 0)
    d.notes.push_back(std::to_string(missing_value) + (missing_value == 1 ? " row" : " rows") +
                      " with a missing " + measure + " dropped");
  if (options.aggregate != Aggregate::none)
    d.notes.push_back(std::string("repeated trials combined by their ") +
                      (options.aggregate == Aggregate::mean ? "mean" : "median") +
                      " per subject and cell (--aggregate): " + std::to_string(rows.size()) +
                      " rows into " + std::to_string(kept * cells) + " cells, " +
                      std::to_string(combined) + " of them from several rows");
  if (!incomplete.empty())
    d.notes.push_back("dropped " + std::to_string(incomplete.size()) +
                      " subject(s) missing a within cell: " + join_names(incomplete) + "; " +
                      std::to_string(kept) + " of " + std::to_string(n) + " subjects remain");
  if (options.ids_restart)
    d.notes.push_back("subject ids restart in each group (--ids-restart): " +
                      std::to_string(kept) + " subjects, each an id within its between levels");

  // Full factorial: every between cell has subjects, and some error df remain.
  const std::vector<std::size_t> sizes = d.group_sizes();
  for (std::size_t g = 0; g < sizes.size(); ++g)
    if (sizes[g] == 0)
      throw DataError(csv.source + ": " + measure + ": no subject in the between cell " +
                      cell_text(d.between, unflatten(g, d.between)) +
                      ": the design is not full factorial (every combination of the between "
                      "factors needs subjects)");
  if (kept <= sizes.size())
    throw DataError(csv.source + ": " + measure + ": " + std::to_string(kept) + " subjects in " +
                    std::to_string(sizes.size()) +
                    " between cells leave no error degrees of freedom (need more subjects than "
                    "cells)");
  return d;
}

} // namespace hrcsim::stats
