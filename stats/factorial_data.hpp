// A measure of a factorial design read from a long table: any number of within-subject factors
// (every subject sees every combination) and between-subject factors (each subject belongs to one
// combination), full factorial. The data become one row per subject and one column per within
// cell, the layout of afex's aov_ez and of car's multivariate linear model.
#pragma once

#include "stats/long_table.hpp"

#include <Eigen/Dense>

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace hrcsim::stats {

/// The factors as the user declared them.
struct FactorialDesign {
  std::string subject;              ///< empty: every row is its own subject (between factors only)
  std::vector<std::string> within;  ///< within-subject factor columns, in the user's order
  std::vector<std::string> between; ///< between-subject factor columns, in the user's order
};

struct FactorialOptions {
  Aggregate aggregate = Aggregate::none;
  bool drop_incomplete = false; ///< drop subjects missing a within cell instead of failing
  /// Subject ids restart in each between group (P1..Pn per group): a subject is its id and its
  /// between levels together.
  bool ids_restart = false;
  /// The level order of a factor, every level once; a factor not listed is ordered by
  /// level_order_for(its levels, preferred).
  std::map<std::string, std::vector<std::string>> level_order;
  std::vector<std::string> preferred;
};


/// One factor and its levels.
struct Factor {
  std::string name;
  std::vector<std::string> levels;
  std::size_t size() const { return levels.size(); }
};

/// The level of each factor in cell `index` of their combinations, the first factor varying
/// slowest (the layout of FactorialData's cells).
std::vector<std::size_t> unflatten(std::size_t index, const std::vector<Factor>& factors);

struct FactorialData {
  std::string source, measure;
  std::vector<Factor> within, between;
  std::vector<std::string> subjects;
  /// The between cell of each subject: an index into the between cells, enumerated with the first
  /// between factor varying slowest (0 with no between factor).
  std::vector<std::size_t> group_of;
  /// Subjects x within cells, the first within factor varying slowest (one column with no within
  /// factor).
  Eigen::MatrixXd y;
  std::vector<std::string> notes; ///< rows dropped as missing, trials combined, subjects dropped
  std::size_t rows_used = 0;      ///< rows that gave a value

  std::size_t within_cells() const { return static_cast<std::size_t>(y.cols()); }
  std::size_t between_cells() const;
  /// Subjects per between cell.
  std::vector<std::size_t> group_sizes() const;
  /// The level index of each factor (within first, then between) for within cell `w` and
  /// between cell `g`.
  std::vector<std::size_t> cell_levels(std::size_t g, std::size_t w) const;
  /// "A=a1, B=b2" for the within cell `w` (and the between cell `g`).
  std::string cell_name(std::size_t g, std::size_t w) const;
};

/// Reads `measure` under `design`. Rows with a missing subject, factor level or measure (empty,
/// NA) are dropped and counted in `notes`; factor levels keep their text. DataError (one line,
/// naming the file and line, the subject or the cell) for: no factor, a within factor without a
/// subject column, a column named twice, a factor with one level, a subject whose between level
/// changes (with ids_restart as the option that settles restarting ids), a repeated cell without
/// aggregate, a subject missing a within cell (unless drop_incomplete, which names the dropped),
/// an empty between cell (not full factorial), no error degrees of freedom.
FactorialData factorial_data(const CsvFile& csv, const FactorialDesign& design,
                             const std::string& measure, const FactorialOptions& options = {});

/// The values of one between cell's subjects in one within cell, for the descriptives.
std::vector<double> cell_values(const FactorialData& data, std::size_t g, std::size_t w);

} // namespace hrcsim::stats
