#include "stats/long_table.hpp"

#include "common/format.hpp"
#include "common/suggest.hpp"
#include "common/text_file.hpp"
#include "common/utf8.hpp"
#include "stats/descriptive.hpp"
#include "stats/detail/data_messages.hpp"
#include "stats/error.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <stdexcept>
#include <unordered_map>

namespace hrcsim::stats {

namespace {

using detail::fail_at;
using detail::quote_name;

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos)
    return "";
  return std::string(s.substr(first, s.find_last_not_of(" \t") - first + 1));
}

enum class NumberKind { finite, non_finite, not_a_number, missing };

NumberKind parse_number(std::string_view text, double& value, char decimal = '.') {
  if (is_missing(text))
    return NumberKind::missing;
  std::string t = trim(text);
  if (decimal == ',') {
    if (t.find('.') != std::string::npos)
      return NumberKind::not_a_number; // a point in a decimal-comma file is not a decimal mark
    std::replace(t.begin(), t.end(), ',', '.');
  }
  const char* begin = t.data();
  if (*begin == '+')
    ++begin;
  const auto [ptr, ec] = std::from_chars(begin, t.data() + t.size(), value);
  if (ec == std::errc::result_out_of_range)
    return NumberKind::non_finite;
  if (ec != std::errc() || ptr != t.data() + t.size())
    return NumberKind::not_a_number;
  return std::isfinite(value) ? NumberKind::finite : NumberKind::non_finite;
}

// The index of `name` in `names`, appending it if new (levels and subjects in first-seen order).
std::size_t intern(std::unordered_map<std::string, std::size_t>& index,
                   std::vector<std::string>& names, const std::string& name) {
  const auto [it, added] = index.try_emplace(name, names.size());
  if (added)
    names.push_back(name);
  return it->second;
}

// Fields of one line split at `separator` outside quotes (for detection only).
std::size_t count_fields(std::string_view line, char separator) {
  std::size_t fields = 1;
  bool quoted_now = false;
  for (char c : line) {
    if (c == '"')
      quoted_now = !quoted_now;
    else if (c == separator && !quoted_now)
      ++fields;
  }
  return fields;
}

// Every field of the line is a quoted string ("a","b").
bool all_fields_quoted(std::string_view line, char separator) {
  std::size_t start = 0;
  bool quoted_now = false;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i < line.size() && line[i] == '"')
      quoted_now = !quoted_now;
    if (i == line.size() || (line[i] == separator && !quoted_now)) {
      std::string_view f = line.substr(start, i - start);
      while (!f.empty() && (f.front() == ' ' || f.front() == '\t'))
        f.remove_prefix(1);
      while (!f.empty() && (f.back() == ' ' || f.back() == '\t'))
        f.remove_suffix(1);
      if (f.size() < 2 || f.front() != '"' || f.back() != '"')
        return false;
      start = i + 1;
    }
  }
  return true;
}

std::string separator_name(char c) { return c == '\t' ? "tab" : std::string("'") + c + "'"; }

// The first two non-blank lines of the text.
std::vector<std::string_view> first_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start < text.size() && lines.size() < 2) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos)
      end = text.size();
    std::string_view line(text.data() + start, end - start);
    if (!line.empty() && line.back() == '\r')
      line.remove_suffix(1);
    if (line.find_first_not_of(" \t") != std::string_view::npos)
      lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

bool decimal_comma_number(std::string_view cell) {
  const std::string t = trim(cell);
  const auto comma = t.find(',');
  if (comma == std::string::npos || t.find(',', comma + 1) != std::string::npos ||
      t.find('.') != std::string::npos)
    return false;
  std::string dotted = t;
  dotted[comma] = '.';
  double v = 0;
  return parse_number(dotted, v) == NumberKind::finite;
}

// Digits grouped in threes by `group` (1,234 or 1.234.567), with an optional fraction after
// `decimal`: a number written with a thousands separator.
bool thousands_grouped(std::string_view cell, char group, char decimal) {
  std::string t = trim(cell);
  if (!t.empty() && (t[0] == '+' || t[0] == '-'))
    t.erase(0, 1);
  const auto point = t.find(decimal);
  const std::string whole = t.substr(0, point);
  if (point != std::string::npos) {
    const std::string fraction = t.substr(point + 1);
    if (!std::all_of(fraction.begin(), fraction.end(), [](unsigned char c) { return std::isdigit(c); }))
      return false;
  }
  const auto first = whole.find(group);
  if (first == std::string::npos || first == 0 || first > 3)
    return false;
  for (std::size_t i = 0; i < whole.size(); ++i) {
    const bool at_group = i >= first && (i - first) % 4 == 0;
    if (at_group ? whole[i] != group : !std::isdigit(static_cast<unsigned char>(whole[i])))
      return false;
  }
  return (whole.size() - first) % 4 == 0;
}

} // namespace

void CsvCells::start_row(std::size_t width) {
  if (width_ == 0 && ends_.empty())
    width_ = width;
  else if (width != width_)
    throw std::invalid_argument("CsvCells: a row of " + std::to_string(width) + " fields in a table of " +
                                std::to_string(width_));
}

void CsvCells::erase_row(std::size_t r) {
  CsvCells kept;
  for (std::size_t i = 0; i < size(); ++i)
    if (i != r) {
      kept.start_row(width_);
      for (std::size_t c = 0; c < width_; ++c)
        kept.add_field(field(i, c));
    }
  kept.width_ = width_;
  *this = std::move(kept);
}

void CsvCells::reserve(std::size_t rows, std::size_t bytes) {
  ends_.reserve(rows * std::max<std::size_t>(width_, 1));
  text_.reserve(bytes);
}

std::optional<double> number_cell(const CsvFile& csv, std::size_t r, std::size_t column) {
  const std::string_view cell = csv.rows[r][column];
  const std::string& name = csv.header[column];
  double value = 0;
  switch (parse_number(cell, value, csv.decimal)) {
  case NumberKind::finite:
    return value;
  case NumberKind::missing:
    return std::nullopt;
  case NumberKind::non_finite:
    fail_at(csv.source, csv.lines[r], "column " + quote_name(name) + ": expected a finite number, got " +
                                          quote_name(trim(cell)) + " (infinite)");
  case NumberKind::not_a_number:
    break;
  }
  const char group = csv.decimal == ',' ? '.' : ',';
  std::string hint;
  if (thousands_grouped(cell, group, csv.decimal))
    hint = std::string(" (a thousands separator? write numbers without grouping, e.g. ") +
           (csv.decimal == ',' ? "1234,5" : "1234.5") + ")";
  else if (csv.decimal == '.' && decimal_comma_number(cell))
    hint = " (a decimal comma? --decimal , reads them)";
  fail_at(csv.source, csv.lines[r],
          "column " + quote_name(name) + ": expected a number, got " + quote_name(trim(cell)) + hint);
}

std::vector<std::string> default_level_order(std::vector<std::string> levels) {
  std::vector<double> numbers(levels.size());
  bool numeric = true;
  for (std::size_t i = 0; i < levels.size() && numeric; ++i)
    numeric = parse_number(levels[i], numbers[i]) == NumberKind::finite;
  if (numeric) {
    std::vector<std::size_t> order(levels.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return numbers[a] != numbers[b] ? numbers[a] < numbers[b] : levels[a] < levels[b];
    });
    std::vector<std::string> sorted;
    for (std::size_t i : order)
      sorted.push_back(levels[i]);
    return sorted;
  }
  std::sort(levels.begin(), levels.end(), [](const std::string& a, const std::string& b) {
    std::string la = a, lb = b;
    for (auto* s : {&la, &lb})
      std::transform(s->begin(), s->end(), s->begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return la != lb ? la < lb : a > b; // R puts "a" before "A"
  });
  return levels;
}

std::vector<std::string> level_order_for(const std::vector<std::string>& levels,
                                         const std::vector<std::string>& preferred) {
  std::vector<std::string> ordered;
  for (const auto& p : preferred)
    if (std::find(levels.begin(), levels.end(), p) != levels.end())
      ordered.push_back(p);
  return ordered.size() == levels.size() && !levels.empty() ? ordered : default_level_order(levels);
}

void check_level_permutation(const std::vector<std::string>& wanted, const std::vector<std::string>& levels,
                             const std::string& context, const std::string& in_column,
                             const std::string& of_column) {
  const std::set<std::string> read(levels.begin(), levels.end());
  for (const auto& w : wanted)
    if (read.count(w) == 0) {
      std::string msg = context + ": no level " + quote_name(w) + in_column;
      if (auto best = nearest(w, levels))
        msg += " (did you mean " + quote_name(*best) + "?)";
      throw DataError(msg + "; levels are: " + join_names(levels));
    }
  const std::set<std::string> listed(wanted.begin(), wanted.end());
  if (listed.size() != wanted.size() || listed.size() != levels.size()) {
    std::vector<std::string> unlisted;
    for (const auto& level : levels)
      if (listed.count(level) == 0)
        unlisted.push_back(level);
    throw DataError(context + ": expected every level" + of_column + " once" +
                    (unlisted.empty() ? " (a level is listed twice)" : "; missing: " + join_names(unlisted)));
  }
}

std::string trimmed(std::string_view cell) { return trim(cell); }

bool is_missing(std::string_view cell) {
  const std::string t = trim(cell);
  return t.empty() || t == "NA" || t == "NaN" || t == "na" || t == "nan" || t == "N/A";
}

namespace {

// Names end up in JSON output, which must be UTF-8: refuse bad bytes here, where they are.
void check_utf8(std::string_view text, const std::string& source) {
  const auto bad = first_invalid_utf8(text);
  if (!bad)
    return;
  const std::string_view before(text.data(), *bad);
  const auto last_newline = before.rfind('\n');
  const std::size_t line_start = last_newline == std::string_view::npos ? 0 : last_newline + 1;
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02X", static_cast<unsigned char>(text[*bad]));
  fail_at(source, 1 + static_cast<std::size_t>(std::count(before.begin(), before.end(), '\n')),
          "byte " + std::to_string(*bad - line_start + 1) + " of the line (" + hex +
              ") is not UTF-8; expected UTF-8 text (re-save the file as UTF-8)");
}

// How the records are laid out, read from the first lines.
struct CsvLayout {
  char separator = ',';
  bool skip_title = false; // a first line above the header
  bool r_header = false;   // R's write.table(row.names = TRUE): the header one field short
};

CsvLayout detect_layout(std::string_view text, const CsvDialect& dialect, CsvFile& csv) {
  CsvLayout layout;
  // The separator: given, or the candidate that splits the first lines into the most fields. A
  // first line with fewer fields than the next is a title (a spreadsheet's export often has one).
  const std::vector<std::string_view> head = first_lines(text);
  layout.separator = dialect.separator;
  if (layout.separator == 0) {
    layout.separator = ',';
    std::size_t best = 1;
    for (char candidate : {',', ';', '\t'})
      for (const auto& line : head) {
        const std::size_t n = count_fields(line, candidate);
        if (n > best) {
          best = n;
          layout.separator = candidate;
        }
      }
    if (layout.separator != ',')
      csv.notes.push_back("separator " + separator_name(layout.separator) + " detected from the header");
  }
  // R's write.table(row.names = TRUE) writes a header one field short, every name quoted, and a
  // row name first on each row: read as R's read.table reads it (the row names an unnamed first
  // column). An unquoted shorter first line is a title, as before.
  const char sep = layout.separator;
  if (head.size() == 2 && count_fields(head[0], sep) + 1 == count_fields(head[1], sep) &&
      all_fields_quoted(head[0], sep)) {
    layout.r_header = true;
    csv.notes.push_back("header one field short with quoted names (R's write.table): the first "
                        "column is R's row names");
  } else if (head.size() == 2 && count_fields(head[0], sep) < count_fields(head[1], sep)) {
    layout.skip_title = true;
    csv.notes.push_back("first line " + quote_name(trim(std::string(head[0]))) +
                        " skipped as a title above the header");
  }
  return layout;
}

// Splits the text into the header and the rows (RFC 4180 quoting; blank lines skipped), with
// each row's first line. The header's line is csv.lines' first entry.
void split_records(std::string_view text, CsvLayout layout, const CsvDialect& dialect, CsvFile& csv) {
  const std::string& source = csv.source;
  const char separator = layout.separator;
  std::vector<std::string> fields;
  std::string field;
  bool in_quotes = false, row_has_content = false;
  std::size_t line = 1, row_line = 1;
  auto end_row = [&] {
    fields.push_back(field);
    field.clear();
    if (layout.skip_title && (row_has_content || fields.size() > 1)) {
      layout.skip_title = false;
    } else if (row_has_content || fields.size() > 1) {
      if (csv.header.empty() && csv.rows.empty() && csv.lines.empty()) {
        csv.header = fields;
        for (auto& h : csv.header)
          h = trim(h);
        if (layout.r_header)
          csv.header.insert(csv.header.begin(), "");
        csv.lines.push_back(row_line); // header line, popped by the caller
      } else {
        if (fields.size() != csv.header.size())
          fail_at(source, row_line,
                  "expected " + std::to_string(csv.header.size()) + " fields as in the header, got " +
                      std::to_string(fields.size()) + " (separator " + separator_name(separator) +
                      (dialect.separator ? ", from --sep" : ", detected from the header") +
                      "; --sep , | ; | tab sets it)");
        csv.rows.add_row(fields);
        csv.lines.push_back(row_line);
      }
    }
    fields.clear();
    row_has_content = false;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_quotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          in_quotes = false;
        }
      } else {
        if (c == '\n')
          ++line;
        field += c;
      }
      continue;
    }
    switch (c) {
    case '"':
      in_quotes = true;
      row_has_content = true;
      break;
    case '\r':
      break;
    case '\n':
      end_row();
      ++line;
      row_line = line;
      break;
    default:
      if (c == separator) {
        fields.push_back(field);
        field.clear();
        row_has_content = true;
        break;
      }
      field += c;
      if (c != ' ' && c != '\t')
        row_has_content = true;
    }
  }
  if (in_quotes)
    fail_at(source, row_line, "unterminated quoted field");
  if (row_has_content || !field.empty() || !fields.empty())
    end_row();
}

// Decimal commas only where the separator leaves commas free and the numbers use them.
char detect_decimal(const CsvFile& csv) {
  bool commas = false, points = false;
  if (csv.separator != ',')
    for (const auto& row : csv.rows)
      for (std::size_t c = 0; c < row.size(); ++c) {
        const std::string_view cell = row[c];
        commas = commas || decimal_comma_number(cell);
        double v = 0;
        points = points || (cell.find('.') != std::string::npos && parse_number(cell, v) == NumberKind::finite);
      }
  return commas && !points ? ',' : '.';
}

} // namespace

CsvFile parse_csv(const std::string& input, const std::string& source, const CsvDialect& dialect) {
  CsvFile csv;
  csv.source = source;
  std::string_view text = input; // a view: the file is not copied
  if (text.substr(0, 3) == "\xEF\xBB\xBF")
    text.remove_prefix(3);
  check_utf8(text, source);
  const CsvLayout layout = detect_layout(text, dialect, csv);
  csv.separator = layout.separator;
  split_records(text, layout, dialect, csv);
  if (csv.header.empty())
    throw DataError(source + ": empty file (expected a header line and data rows)");
  csv.lines.erase(csv.lines.begin());
  if (csv.rows.empty())
    throw DataError(source + ": no data rows after the header");
  std::set<std::string> seen;
  for (const auto& h : csv.header)
    if (!seen.insert(h).second)
      fail_at(source, 1, "column " + quote_name(h) + " appears twice in the header");
  csv.decimal = dialect.decimal;
  if (csv.decimal == 0) {
    csv.decimal = detect_decimal(csv);
    if (csv.decimal == ',')
      csv.notes.push_back("decimal commas detected (--decimal . reads them otherwise)");
  }
  return csv;
}

CsvFile read_csv(const std::string& path, const CsvDialect& dialect) {
  std::string problem;
  const auto text = read_text_file(path, "CSV file", problem);
  if (!text)
    throw DataError(path + ": " + problem);
  return parse_csv(*text, path, dialect);
}

std::size_t column_index(const CsvFile& csv, const std::string& name) {
  for (std::size_t i = 0; i < csv.header.size(); ++i)
    if (csv.header[i] == name)
      return i;
  std::string msg = csv.source + ": no column " + quote_name(name);
  if (auto best = nearest(name, csv.header))
    msg += " (did you mean " + quote_name(*best) + "?)";
  msg += "; columns are:";
  for (const auto& h : csv.header)
    msg += " " + h;
  if (csv.header.size() == 1 && csv.header.front().find_first_of(",;\t") != std::string::npos)
    msg += " (the header is a single field: another separator? --sep , | ; | tab, or leave it to "
           "detection)";
  throw DataError(msg);
}

std::vector<std::string> numeric_columns(const CsvFile& csv,
                                         const std::vector<std::string>& exclude) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < csv.header.size(); ++i) {
    if (std::find(exclude.begin(), exclude.end(), csv.header[i]) != exclude.end())
      continue;
    bool any = false, all = true;
    for (const auto& row : csv.rows) {
      double v = 0;
      const NumberKind kind = parse_number(row[i], v, csv.decimal);
      any = any || kind == NumberKind::finite;
      // A number with a thousands separator keeps its column a measure, so that reading it
      // stops at its line instead of the column silently vanishing from the analysis.
      all = all && (kind != NumberKind::not_a_number ||
                    thousands_grouped(row[i], csv.decimal == ',' ? '.' : ',', csv.decimal));
    }
    if (any && all)
      names.push_back(csv.header[i]);
  }
  return names;
}

namespace {

// One (subject, level) cell as read: its values (several where trials repeat) and first line.
struct ReadCell {
  std::size_t subject, level, line;
  std::vector<double> values;
};

// The rows read into cells: levels and subjects in first-seen order.
struct CellsRead {
  std::vector<ReadCell> cells;
  std::unordered_map<std::string, std::size_t> level_index;
  std::unordered_map<std::string, std::size_t> level_line; // first line of each level
  std::size_t missing = 0, missing_factor = 0;
};

CellsRead read_cells(const CsvFile& csv, const std::string& subject, const std::string& treatment,
                     const std::string& measure, const LongTableOptions& options, LongTable& t) {
  const bool has_subject = !subject.empty();
  const std::size_t s_col = has_subject ? column_index(csv, subject) : 0;
  const std::size_t t_col = column_index(csv, treatment);
  const std::size_t m_col = column_index(csv, measure);
  CellsRead read;
  std::unordered_map<std::string, std::size_t> subject_index;
  std::map<std::pair<std::size_t, std::size_t>, std::size_t> cell_of;
  // Every row gives at most one value, so n is known up front. Squared deviations are at most
  // (2 max|v|)^2 and n of them are summed: beyond this bound a sum of squares overflows to
  // infinity and every F and p turns into NaN (found by fuzzing).
  const double rows = static_cast<double>(csv.rows.size());
  const double bound = std::sqrt(std::numeric_limits<double>::max() / (4.0 * rows));
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    const auto& row = csv.rows[r];
    const std::size_t line = csv.lines[r];
    const std::string s = has_subject ? trim(row[s_col]) : "row" + std::to_string(line);
    const std::string g = trim(row[t_col]);
    // A missing subject or level (empty, NA) is a missing row, as R's model frame drops it; never
    // a level called "NA".
    if ((has_subject && is_missing(s)) || is_missing(g)) {
      ++read.missing_factor;
      continue;
    }
    const std::optional<double> cell_value = number_cell(csv, r, m_col);
    if (!cell_value) {
      ++read.missing;
      continue;
    }
    const double value = *cell_value;
    if (std::abs(value) > bound)
      fail_at(csv.source, line,
              "column " + quote_name(measure) + ": " + quote_name(trim(row[m_col])) +
                  " is too large to analyse: with " + std::to_string(csv.rows.size()) +
                  " rows, sums of squares overflow beyond |value| = " + format_printf("%.3g", bound) +
                  " (rescale the column)");
    const std::size_t level = intern(read.level_index, t.levels, g);
    read.level_line.try_emplace(g, line);
    const std::size_t subject_id = intern(subject_index, t.subjects, s);
    const auto [it, fresh] = cell_of.try_emplace({subject_id, level}, read.cells.size());
    if (fresh) {
      read.cells.push_back({subject_id, level, line, {value}});
      continue;
    }
    ReadCell& cell = read.cells[it->second];
    if (options.aggregate == Aggregate::none)
      fail_at(csv.source, line,
              "subject " + quote_name(s) + " already has a row for " + treatment + " " + quote_name(g) +
                  " (line " + std::to_string(cell.line) +
                  "): repeated trials? --aggregate mean|median combines them per subject and level");
    cell.values.push_back(value);
  }
  return read;
}

// At least two levels, none differing from another only in case (almost always one level
// misspelt).
void check_levels(const CsvFile& csv, const std::string& treatment, const std::string& measure,
                  const CellsRead& read, const LongTable& t) {
  if (t.levels.empty())
    throw DataError(csv.source + ": column " + quote_name(measure) +
                    (read.missing_factor > 0 ? ": no row with a subject, a level of " + quote_name(treatment) +
                                                   " and a value"
                                             : std::string(": every value is missing")));
  if (t.levels.size() < 2)
    throw DataError(csv.source + ": column " + quote_name(treatment) + ": expected at least 2 levels, got " +
                    std::to_string(t.levels.size()) + " (" + t.levels.front() + ")");
  std::map<std::string, std::string> by_lower;
  for (const auto& level : t.levels) {
    std::string lower = level;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    const auto [it, fresh] = by_lower.try_emplace(lower, level);
    if (!fresh)
      fail_at(csv.source, read.level_line.at(level),
              "column " + quote_name(treatment) + ": level " + quote_name(level) +
                  " differs only in case from " + quote_name(it->second) +
                  " (line " + std::to_string(read.level_line.at(it->second)) +
                  "); levels are case-sensitive: correct the spelling");
  }
}

// The levels in their final order (into t.levels), and the new index of each level as read:
// --levels (a permutation of the levels read), the preferred order, or as read.
std::vector<std::size_t> order_levels(const CsvFile& csv, const std::string& treatment,
                                      const LongTableOptions& options, const CellsRead& read, LongTable& t) {
  std::vector<std::size_t> new_index(t.levels.size());
  std::iota(new_index.begin(), new_index.end(), 0);
  if (options.level_order.empty() && options.sort_levels) {
    const std::vector<std::string> order = level_order_for(t.levels, options.preferred);
    for (std::size_t l = 0; l < order.size(); ++l)
      new_index[read.level_index.at(order[l])] = l;
    t.levels = order;
  } else if (!options.level_order.empty()) {
    check_level_permutation(options.level_order, t.levels, csv.source + ": --levels",
                            " in column " + quote_name(treatment), " of " + quote_name(treatment));
    for (std::size_t l = 0; l < options.level_order.size(); ++l)
      new_index[read.level_index.at(options.level_order[l])] = l;
    t.levels = options.level_order;
  }
  return new_index;
}

} // namespace

LongTable long_table(const CsvFile& csv, const std::string& subject, const std::string& treatment,
                     const std::string& measure, const LongTableOptions& options) {
  LongTable t;
  t.source = csv.source;
  t.measure = measure;
  CellsRead read = read_cells(csv, subject, treatment, measure, options, t);
  check_levels(csv, treatment, measure, read, t);
  const std::vector<std::size_t> new_index = order_levels(csv, treatment, options, read, t);
  // One value per cell: the repeated trials' mean or median.
  std::size_t combined = 0;
  for (ReadCell& cell : read.cells) {
    double value = cell.values.front();
    if (cell.values.size() > 1) {
      ++combined;
      if (options.aggregate == Aggregate::median) {
        std::sort(cell.values.begin(), cell.values.end());
        value = sorted_quantile(cell.values, 0.5);
      } else {
        value = summarize("", cell.values).mean;
      }
    }
    t.level_of.push_back(new_index[cell.level]);
    t.subject_of.push_back(cell.subject);
    t.values.push_back(value);
    t.lines.push_back(cell.line);
  }
  if (read.missing_factor > 0)
    t.notes.push_back(std::to_string(read.missing_factor) + (read.missing_factor == 1 ? " row" : " rows") +
                      " with a missing " + (subject.empty() ? std::string() : subject + " or ") +
                      treatment + " dropped");
  if (read.missing > 0)
    t.notes.push_back(std::to_string(read.missing) + (read.missing == 1 ? " row" : " rows") +
                      " with a missing " + measure + " dropped");
  if (options.aggregate != Aggregate::none)
    t.notes.push_back(std::string("repeated trials combined by their ") +
                      (options.aggregate == Aggregate::mean ? "mean" : "median") +
                      " per subject and level (--aggregate): " +
                      std::to_string(csv.rows.size() - read.missing - read.missing_factor) + " rows into " +
                      std::to_string(read.cells.size()) + " cells, " + std::to_string(combined) +
                      " of them from several rows");
  return t;
}

BlockStructure block_structure(const LongTable& t) {
  std::vector<std::size_t> count(t.subjects.size(), 0);
  for (std::size_t s : t.subject_of)
    ++count[s];
  BlockStructure b;
  for (std::size_t s = 0; s < count.size(); ++s) {
    if (count[s] > 1)
      b.repeated = true;
    if (count[s] == 1)
      b.single.push_back(t.subjects[s]);
    if (count[s] < t.levels.size())
      b.incomplete.push_back(t.subjects[s]);
  }
  // Duplicated cells are rejected on reading, so a full count means every treatment once.
  b.complete = b.incomplete.empty();
  return b;
}

LongTable without_subjects(const LongTable& t, const std::vector<std::string>& drop) {
  LongTable out;
  out.source = t.source;
  out.measure = t.measure;
  out.notes = t.notes;
  out.levels = t.levels; // keeps the level order (--levels) and indices
  std::unordered_map<std::string, std::size_t> subject_index;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::string& s = t.subjects[t.subject_of[i]];
    if (std::find(drop.begin(), drop.end(), s) != drop.end())
      continue;
    out.level_of.push_back(t.level_of[i]);
    out.subject_of.push_back(intern(subject_index, out.subjects, s));
    out.values.push_back(t.values[i]);
    out.lines.push_back(t.lines[i]);
  }
  return out;
}

} // namespace hrcsim::stats
