// Tidy long data for the analyses: a CSV reader with line-numbered errors, and LongTable, one
// measure as (subject, treatment, value) rows with the levels in order of first appearance.
#pragma once

#include <cstddef>
#include <optional>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace hrcsim::stats {

/// How a CSV file is written. 0 means "detect": the separator from the header line (the most
/// frequent of , ; tab outside quotes); the decimal mark is ',' when the separator is ';' and the
/// numbers are written with commas (Excel in most of Europe), '.' otherwise.
struct CsvDialect {
  char separator = 0; ///< ',', ';', '\t' or 0
  char decimal = 0;   ///< '.', ',' or 0
};

/// The data rows of a CSV file, every field in one buffer (a million rows of six fields take
/// 8 bytes a field beside the text, where a string each took 40 and a vector per row 40 more).
/// A row is a view: its fields are string_views valid while the table lives and is not changed.
class CsvCells {
public:
  class Row {
  public:
    Row(const CsvCells& cells, std::size_t r) : cells_(&cells), r_(r) {}
    std::string_view operator[](std::size_t c) const { return cells_->field(r_, c); }
    std::size_t size() const { return cells_->width_; }

  private:
    const CsvCells* cells_;
    std::size_t r_;
  };
  class const_iterator {
  public:
    const_iterator(const CsvCells& cells, std::size_t r) : cells_(&cells), r_(r) {}
    Row operator*() const { return Row(*cells_, r_); }
    const_iterator& operator++() {
      ++r_;
      return *this;
    }
    bool operator!=(const const_iterator& o) const { return r_ != o.r_; }
    bool operator==(const const_iterator& o) const { return r_ == o.r_; }

  private:
    const CsvCells* cells_;
    std::size_t r_;
  };

  std::size_t size() const { return width_ == 0 ? 0 : ends_.size() / width_; }
  bool empty() const { return ends_.empty(); }
  Row operator[](std::size_t r) const { return Row(*this, r); }
  const_iterator begin() const { return {*this, 0}; }
  const_iterator end() const { return {*this, size()}; }
  /// Appends a row; every row has the first row's width (std::invalid_argument otherwise).
  template <class Fields> void add_row(const Fields& fields) {
    start_row(fields.size());
    for (const auto& f : fields)
      add_field(f);
  }
  void add_row(std::initializer_list<std::string_view> fields) {
    start_row(fields.size());
    for (const auto& f : fields)
      add_field(f);
  }
  /// Removes row r (for tests and small edits: moves the rows after it).
  void erase_row(std::size_t r);
  void reserve(std::size_t rows, std::size_t bytes);

private:
  std::string_view field(std::size_t r, std::size_t c) const {
    const std::size_t i = r * width_ + c;
    const std::size_t start = i == 0 ? 0 : ends_[i - 1];
    return std::string_view(text_).substr(start, ends_[i] - start);
  }
  void start_row(std::size_t width);
  void add_field(std::string_view f) {
    text_.append(f);
    ends_.push_back(text_.size());
  }
  std::string text_;
  std::vector<std::size_t> ends_; ///< end offset of each field, row-major
  std::size_t width_ = 0;
};

/// A parsed CSV file: header and rows of text fields, with each row's line number.
struct CsvFile {
  std::string source;
  std::vector<std::string> header;
  CsvCells rows;
  std::vector<std::size_t> lines; ///< 1-based line of each row in the file
  char separator = ',';
  char decimal = '.';
  std::vector<std::string> notes; ///< what was detected or skipped (separator, a title line)
};

/// Reads RFC 4180 CSV (quoted fields, "" escapes, CRLF, a UTF-8 BOM). Blank lines are skipped,
/// and so is a title line above the header (a first line with fewer fields than the next).
/// Throws DataError "file:line: ..." for a missing or empty file, a ragged row, an open quote.
CsvFile read_csv(const std::string& path, const CsvDialect& dialect = {});

/// The same from text in memory (`source` names it in messages).
CsvFile parse_csv(const std::string& text, const std::string& source, const CsvDialect& dialect = {});

/// True for the cells read as a missing value: empty, NA, NaN, na, nan, N/A.
bool is_missing(std::string_view cell);

/// The cell without leading and trailing blanks and tabs.
std::string trimmed(std::string_view cell);

/// The number in row `r`, column `column` (in the file's decimal mark), or nullopt for a missing
/// cell (is_missing). DataError "file:line: column 'x': expected a number, got 'abc'", with a hint
/// for a thousands separator (1,234 in a '.'-decimal file, 1.234,5 in a ','-decimal one) or a
/// decimal comma, and for an infinite value: never a silent re-reading.
std::optional<double> number_cell(const CsvFile& csv, std::size_t r, std::size_t column);

/// Index of column `name`; DataError naming the file, the column and the nearest match if absent.
std::size_t column_index(const CsvFile& csv, const std::string& name);

/// Columns other than `exclude` whose cells are all numbers or missing, with at least one
/// number: the candidate measures.
std::vector<std::string> numeric_columns(const CsvFile& csv, const std::vector<std::string>& exclude);


/// One measure in long form.
struct LongTable {
  std::string source;
  std::string measure;
  std::vector<std::string> levels;   ///< treatment levels, first appearance first
  std::vector<std::string> subjects; ///< subjects (blocks), first appearance first
  std::vector<std::size_t> level_of;
  std::vector<std::size_t> subject_of;
  std::vector<double> values;
  std::vector<std::size_t> lines; ///< source line of each value, for messages
  std::vector<std::string> notes; ///< rows dropped as missing, trials combined

  std::size_t size() const { return values.size(); }
};

/// How several rows of one subject x level cell are combined: not at all (an error), by their
/// mean or by their median.
enum class Aggregate { none, mean, median };

struct LongTableOptions {
  Aggregate aggregate = Aggregate::none;
  std::vector<std::string> level_order; ///< every level, in the order wanted; empty: see below
  /// Without level_order: the levels in R's order (default_level_order), or, when every level
  /// is one of `preferred`, in its order (hrcsim's own model column keeps the paper's order).
  /// false keeps the order of first appearance.
  bool sort_levels = false;
  std::vector<std::string> preferred;
};

/// R's factor() order: numeric order when every level reads as a number (2 before 10), else
/// sorted alphabetically ignoring case, lower case first (R's collation in an English locale
/// for ASCII names: "a" < "A" < "b").
std::vector<std::string> default_level_order(std::vector<std::string> levels);

/// DataError unless `wanted` lists every one of `levels` exactly once. Each message starts with
/// `context` ("data.csv: --levels"); a level not read is "no level 'x'" + `in_column`, with the
/// nearest level read as a suggestion; a level left out or listed twice is "expected every
/// level" + `of_column` + " once". The one rule for a user's level order, of the one factor and
/// of each declared factor.
void check_level_permutation(const std::vector<std::string>& wanted, const std::vector<std::string>& levels,
                             const std::string& context, const std::string& in_column,
                             const std::string& of_column);

/// `preferred` restricted to `levels` when it lists every one of them, else
/// default_level_order(levels).
std::vector<std::string> level_order_for(const std::vector<std::string>& levels,
                                         const std::vector<std::string>& preferred);

/// Extracts a measure. An empty `subject` means the file has no subject column: every row is its
/// own subject (a between-subject design). Rows whose subject, treatment or measure is missing
/// (is_missing) are dropped and counted in `notes`, as R's model frame drops them. DataError for
/// a non-numeric or infinite value ("file:line: column 'x': expected a number, got 'abc'"), a
/// repeated subject x level cell without options.aggregate, fewer than 2 levels, two levels that
/// differ only in case, a level_order that does not list the levels, or a value so large that a
/// sum of squares would overflow (|value| > sqrt(DBL_MAX / 4n) for n rows).
LongTable long_table(const CsvFile& csv, const std::string& subject, const std::string& treatment,
                     const std::string& measure, const LongTableOptions& options = {});

/// How the subjects cover the treatments.
struct BlockStructure {
  bool complete = false;              ///< every subject has every treatment exactly once
  bool repeated = false;              ///< at least one subject has more than one observation
  std::vector<std::string> incomplete; ///< subjects with some but not all treatments
  std::vector<std::string> single;     ///< subjects with exactly one observation
};
BlockStructure block_structure(const LongTable& table);

/// The table without the rows of `subjects` (levels and subjects re-indexed).
LongTable without_subjects(const LongTable& table, const std::vector<std::string>& subjects);

} // namespace hrcsim::stats
