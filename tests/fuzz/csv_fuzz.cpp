// Fuzz target for analyze's input path: the CSV reader, the long-table extraction and the
// ANOVA fits. Any bytes must either give tables that satisfy the ANOVA identities or fail with
// DataError. Tukey's critical values are left out: each new (k, df) costs a quantile,
// which would slow fuzzing a hundredfold, and the studentized range is tested against references.

#include "stats/anova.hpp"
#include "stats/descriptive.hpp"
#include "stats/error.hpp"
#include "stats/long_table.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace {

void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "invariant broken: %s\n", what);
    std::abort();
  }
}

// The rows' df add up to n - 1 and their SS to the total SS about the grand mean (computed here
// independently), wherever the sums are finite; p-values are probabilities.
void check_table(const hrcsim::stats::AnovaTable& t, const hrcsim::stats::LongTable& table) {
  double mean = 0, total = 0, squares = 0;
  for (double y : table.values)
    mean += y / static_cast<double>(table.size());
  for (double y : table.values) {
    total += (y - mean) * (y - mean);
    squares += y * y;
  }
  double df = 0, ss = 0;
  for (const auto& row : t.rows) {
    df += row.df;
    ss += row.ss;
    require(!(row.ss < 0), "sums of squares are not negative");
    if (&row != &t.residual() && !std::isnan(row.p))
      require(row.p >= 0 && row.p <= 1, "p in [0, 1]");
  }
  require(df == static_cast<double>(table.size()) - 1, "degrees of freedom add up to n - 1");
  if (std::isfinite(squares) && std::isfinite(ss))
    require(std::abs(ss - total) <= 1e-8 * (total + squares) + 1e-300, "SS add up to the total");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hrcsim::stats;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const CsvFile csv = parse_csv(text, "fuzz.csv");
    for (std::size_t r = 0; r < csv.rows.size(); ++r)
      require(csv.rows[r].size() == csv.header.size(), "every row has the header's width");
    if (csv.header.size() < 3)
      return 0;
    const LongTable table = long_table(csv, csv.header[0], csv.header[1], csv.header[2]);
    // One value per row whose subject, level and measure are all present: a row with any of
    // them missing (NA, empty, ...) is dropped, as R's model frame drops it. An empty subject
    // name means no subject column (every row its own subject), so then no row lacks one.
    const bool subject_column = !csv.header[0].empty();
    std::size_t present = 0;
    for (const auto& row : csv.rows)
      present += (subject_column && is_missing(row[0])) || is_missing(row[1]) || is_missing(row[2]) ? 0 : 1;
    require(table.values.size() == present, "one value per row with a measure");
    const BlockStructure blocks = block_structure(table);
    summarize_groups(table);
    check_table(one_way_anova(table), table);
    if (blocks.complete)
      check_table(randomized_block_anova(table), table);
    else if (!blocks.incomplete.empty())
      without_subjects(table, blocks.incomplete);
  } catch (const DataError&) {
  }
  return 0;
}
