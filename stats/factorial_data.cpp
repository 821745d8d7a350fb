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
    check_level_permutation(given->second, f.levels, source + ": levels of " + quote_name(f.name), "", "");
    out.levels = given->second;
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

namespace {

// Each column has one role: the subject, a within factor, a between factor or the measure.
void check_roles(const CsvFile& csv, const FactorialDesign& design, const std::string& measure) {
  if (design.within.empty() && design.between.empty())
    throw DataError(csv.source + ": no factor: name within-subject factors (--within) or "
                                 "between-subject factors (--between)");
  if (!design.within.empty() && design.subject.empty())
    throw DataError(csv.source + ": within-subject factors (" + join_names(design.within) +
                    ") need the subject column (--subject)");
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
}

// The rows that carry a value, with their subject and level indices as read (first-seen order).
struct RowsRead {
  struct Row {
    std::size_t subject, line;
    double value;
  };
  std::vector<FactorReading> factors; // the within factors, then the between ones
  std::size_t n_within = 0;
  std::vector<Row> rows;
  std::vector<std::size_t> levels; // factors.size() per row
  std::vector<std::string> subjects;
  std::vector<std::size_t> subject_line;
  std::size_t missing_factor = 0, missing_value = 0;

  // Row i's level indices from factor `from` to factor `to` (exclusive).
  std::vector<std::size_t> row_levels(std::size_t i, std::size_t from, std::size_t to) const {
    const auto row = levels.begin() + static_cast<std::ptrdiff_t>(i * factors.size());
    return {row + static_cast<std::ptrdiff_t>(from), row + static_cast<std::ptrdiff_t>(to)};
  }
};

RowsRead read_rows(const CsvFile& csv, const FactorialDesign& design, const std::string& measure,
                   const FactorialOptions& options) {
  RowsRead read;
  const bool has_subject = !design.subject.empty();
  const std::size_t s_col = has_subject ? column_index(csv, design.subject) : 0;
  const std::size_t m_col = column_index(csv, measure);
  for (const auto& names : {design.within, design.between})
    for (const auto& name : names)
      read.factors.push_back({name, column_index(csv, name), {}, {}, {}});
  read.n_within = design.within.size();
  auto& factors = read.factors;
  const std::size_t n_factors = factors.size();
  std::unordered_map<std::string, std::size_t> subject_index;
  // Sums of squares of values beyond this overflow a double.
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
      ++read.missing_factor;
      continue;
    }
    const std::optional<double> value = number_cell(csv, r, m_col);
    if (!value) {
      ++read.missing_value;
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
        for (std::size_t f = read.n_within; f < n_factors; ++f)
          key += (f == read.n_within ? " (" : ", ") + factors[f].name + "=" +
                 factors[f].levels[levels[f]] + (f + 1 == n_factors ? ")" : "");
    }
    const auto [it, added] = subject_index.try_emplace(key, read.subjects.size());
    if (added) {
      read.subjects.push_back(key);
      read.subject_line.push_back(line);
    }
    read.rows.push_back({it->second, line, *value});
    read.levels.insert(read.levels.end(), levels.begin(), levels.end());
  }
  if (read.rows.empty())
    throw DataError(csv.source + ": column " + quote_name(measure) +
                    ": no row with a value and every factor given");
  return read;
}

// Puts each factor's levels in their final order (into d) and renumbers the rows' levels to it.
void order_factors(const std::string& source, const FactorialOptions& options, RowsRead& read,
                   FactorialData& d) {
  const std::size_t n_factors = read.factors.size();
  std::vector<std::vector<std::size_t>> new_index(n_factors);
  for (std::size_t f = 0; f < n_factors; ++f) {
    Factor out;
    new_index[f] = order_levels(source, read.factors[f], options, out);
    (f < read.n_within ? d.within : d.between).push_back(std::move(out));
  }
  for (std::size_t i = 0; i < read.rows.size(); ++i)
    for (std::size_t f = 0; f < n_factors; ++f)
      read.levels[i * n_factors + f] = new_index[f][read.levels[i * n_factors + f]];
}

// Each subject's between cell: DataError where a subject's rows name two.
std::vector<std::size_t> subject_groups(const std::string& source, const RowsRead& read,
                                        const FactorialData& d) {
  constexpr std::size_t unset = std::numeric_limits<std::size_t>::max();
  const std::size_t n = read.subjects.size(), n_within = read.n_within;
  std::vector<std::size_t> group(n, unset), group_line(n, 0);
  for (std::size_t i = 0; i < read.rows.size(); ++i) {
    const std::size_t s = read.rows[i].subject;
    const std::vector<std::size_t> row_levels = read.row_levels(i, 0, read.factors.size());
    const std::size_t g = flat_index(row_levels, d.between, n_within);
    if (group[s] == unset) {
      group[s] = g;
      group_line[s] = read.rows[i].line;
    } else if (group[s] != g) {
      const std::vector<std::size_t> was = unflatten(group[s], d.between);
      std::size_t f = 0;
      while (was[f] == row_levels[n_within + f])
        ++f;
      fail_at(source, read.rows[i].line,
              "subject " + quote_name(read.subjects[s]) + " has " + d.between[f].name + " " +
                  quote_name(d.between[f].levels[row_levels[n_within + f]]) + " here but " +
                  quote_name(d.between[f].levels[was[f]]) + " on line " + std::to_string(group_line[s]) +
                  ": a subject belongs to one level of a between factor; ids that restart in each "
                  "group? --ids-restart reads a subject as its id within its group (or declare " +
                  d.between[f].name + " with --within)");
    }
  }
  return group;
}

// Per subject x within cell: the sum and count of its values (and the values, for medians).
struct CellValues {
  std::size_t cells = 1;
  std::vector<double> sum;
  std::vector<std::size_t> count, first_line;
  std::vector<std::vector<double>> held;

  // The value a cell stands for (its mean, or its median), and whether rows were combined.
  double value(std::size_t i, Aggregate aggregate) {
    if (count[i] > 1 && aggregate == Aggregate::median) {
      std::sort(held[i].begin(), held[i].end());
      return sorted_quantile(held[i], 0.5);
    }
    return sum[i] / static_cast<double>(count[i]);
  }
};

CellValues gather_cells(const std::string& source, const RowsRead& read, const FactorialData& d,
                        Aggregate aggregate) {
  CellValues c;
  for (const auto& f : d.within)
    c.cells *= f.size();
  const std::size_t n = read.subjects.size(), n_within = read.n_within;
  c.sum.assign(n * c.cells, 0.0);
  c.count.assign(n * c.cells, 0);
  c.first_line.assign(n * c.cells, 0);
  c.held.resize(aggregate == Aggregate::median ? n * c.cells : 0);
  for (std::size_t i = 0; i < read.rows.size(); ++i) {
    const std::vector<std::size_t> row_levels = read.row_levels(i, 0, n_within);
    const std::size_t subject = read.rows[i].subject;
    const std::size_t k = subject * c.cells + flat_index(row_levels, d.within, 0);
    if (c.count[k] > 0 && aggregate == Aggregate::none)
      fail_at(source, read.rows[i].line,
              "subject " + quote_name(read.subjects[subject]) + " already has a row for " +
                  (n_within ? cell_text(d.within, row_levels) : std::string("its group")) +
                  " (line " + std::to_string(c.first_line[k]) +
                  "): repeated trials? --aggregate mean|median combines them per subject and cell" +
                  (n_within ? "" : "; or a within factor not declared (--within)"));
    if (c.count[k] == 0)
      c.first_line[k] = read.rows[i].line;
    ++c.count[k];
    c.sum[k] += read.rows[i].value;
    if (!c.held.empty())
      c.held[k].push_back(read.rows[i].value);
  }
  return c;
}

// The subjects with a value in every within cell; DataError naming the first that lacks one,
// unless such subjects are dropped.
std::vector<bool> complete_subjects(const std::string& source, const RowsRead& read,
                                    const FactorialData& d, const CellValues& c, bool drop_incomplete) {
  std::vector<bool> keep(read.subjects.size(), true);
  for (std::size_t s = 0; s < keep.size(); ++s)
    for (std::size_t k = 0; k < c.cells; ++k)
      if (c.count[s * c.cells + k] == 0) {
        if (!drop_incomplete)
          fail_at(source, read.subject_line[s],
                  "subject " + quote_name(read.subjects[s]) + " has no value for " +
                      cell_text(d.within, unflatten(k, d.within)) +
                      "; a within-subject analysis needs every subject in every cell "
                      "(--drop-incomplete drops such subjects)");
        keep[s] = false;
        break;
      }
  return keep;
}

// What was dropped or combined, in words, for the report.
void add_notes(const RowsRead& read, const std::vector<bool>& keep, std::size_t cells,
               std::size_t combined, const std::string& measure, const FactorialOptions& options,
               FactorialData& d) {
  const std::size_t n = keep.size();
  const std::size_t kept = d.subjects.size();
  std::vector<std::string> incomplete;
  for (std::size_t s = 0; s < n; ++s)
    if (!keep[s])
      incomplete.push_back(read.subjects[s]);
  if (read.missing_factor > 0)
    d.notes.push_back(std::to_string(read.missing_factor) + (read.missing_factor == 1 ? " row" : " rows") +
                      " with a missing subject or factor level dropped");
  if (read.missing_value > 0)
    d.notes.push_back(std::to_string(read.missing_value) + (read.missing_value == 1 ? " row" : " rows") +
                      " with a missing " + measure + " dropped");
  if (options.aggregate != Aggregate::none)
    d.notes.push_back(std::string("repeated trials combined by their ") +
                      (options.aggregate == Aggregate::mean ? "mean" : "median") +
                      " per subject and cell (--aggregate): " + std::to_string(read.rows.size()) +
                      " rows into " + std::to_string(kept * cells) + " cells, " +
                      std::to_string(combined) + " of them from several rows");
  if (!incomplete.empty())
    d.notes.push_back("dropped " + std::to_string(incomplete.size()) +
                      " subject(s) missing a within cell: " + join_names(incomplete) + "; " +
                      std::to_string(kept) + " of " + std::to_string(n) + " subjects remain");
  if (options.ids_restart)
    d.notes.push_back("subject ids restart in each group (--ids-restart): " +
                      std::to_string(kept) + " subjects, each an id within its between levels");
}

// Full factorial: every between cell has subjects, and some error df remain.
void check_full_factorial(const std::string& source, const std::string& measure, const FactorialData& d) {
  const std::vector<std::size_t> sizes = d.group_sizes();
  for (std::size_t g = 0; g < sizes.size(); ++g)
    if (sizes[g] == 0)
      throw DataError(source + ": " + measure + ": no subject in the between cell " +
                      cell_text(d.between, unflatten(g, d.between)) +
                      ": the design is not full factorial (every combination of the between "
                      "factors needs subjects)");
  if (d.subjects.size() <= sizes.size())
    throw DataError(source + ": " + measure + ": " + std::to_string(d.subjects.size()) + " subjects in " +
                    std::to_string(sizes.size()) +
                    " between cells leave no error degrees of freedom (need more subjects than "
                    "cells)");
}

} // namespace

FactorialData factorial_data(const CsvFile& csv, const FactorialDesign& design,
                             const std::string& measure, const FactorialOptions& options) {
  check_roles(csv, design, measure);
  RowsRead read = read_rows(csv, design, measure, options);
  FactorialData d;
  d.source = csv.source;
  d.measure = measure;
  d.rows_used = read.rows.size();
  order_factors(csv.source, options, read, d);
  const std::vector<std::size_t> group = subject_groups(csv.source, read, d);
  CellValues c = gather_cells(csv.source, read, d, options.aggregate);
  const std::vector<bool> keep = complete_subjects(csv.source, read, d, c, options.drop_incomplete);

  // The subjects x within cells matrix of the complete subjects.
  const auto kept = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), true));
  d.y.resize(static_cast<Eigen::Index>(kept), static_cast<Eigen::Index>(c.cells));
  std::size_t combined = 0;
  for (std::size_t s = 0, row = 0; s < keep.size(); ++s) {
    if (!keep[s])
      continue;
    d.subjects.push_back(read.subjects[s]);
    d.group_of.push_back(group[s]);
    for (std::size_t k = 0; k < c.cells; ++k) {
      const std::size_t i = s * c.cells + k;
      combined += c.count[i] > 1 ? 1 : 0;
      d.y(static_cast<Eigen::Index>(row), static_cast<Eigen::Index>(k)) = c.value(i, options.aggregate);
    }
    ++row;
  }
  add_notes(read, keep, c.cells, combined, measure, options, d);
  check_full_factorial(csv.source, measure, d);
  return d;
}

} // namespace hrcsim::stats
