#include "stats/anova.hpp"
#include "stats/error.hpp"
#include "stats/long_table.hpp"

#include <gtest/gtest.h>

using namespace hrcsim::stats;

namespace {
std::string error_of(const std::string& text, const std::string& measure = "y") {
  try {
    const CsvFile csv = parse_csv(text, "d.csv");
    const LongTable t = long_table(csv, "subject", "model", measure);
    one_way_anova(t);
  } catch (const DataError& e) {
    return e.what();
  }
  return "(no error)";
}
} // namespace

TEST(Csv, QuotesEscapesCrlfAndBom) {
  const CsvFile csv =
      parse_csv("\xEF\xBB\xBFsubject,model,y\r\n\"s,1\",\"say \"\"hi\"\"\",1.5\r\n\r\ns2,b,2\n", "x");
  ASSERT_EQ(csv.rows.size(), 2u);
  EXPECT_EQ(csv.header[0], "subject");
  EXPECT_EQ(csv.rows[0][0], "s,1");
  EXPECT_EQ(csv.rows[0][1], "say \"hi\"");
  EXPECT_EQ(csv.lines[1], 4u) << "blank line skipped, numbering kept";
}

TEST(Csv, NumericColumnsAreTheDefaultMeasures) {
  const CsvFile csv = parse_csv("subject,model,a,label,b\ns1,x,1,foo,2e3\n", "x");
  EXPECT_EQ(numeric_columns(csv, {"subject", "model"}), (std::vector<std::string>{"a", "b"}));
}

TEST(Csv, BadInputNamesFileLineAndColumn) {
  const std::string head = "subject,model,y\n";
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      {"", "d.csv: empty file (expected a header line and data rows)"},
      {head, "d.csv: no data rows after the header"},
      {head + "s1,a,1\ns1,b\n", "d.csv:3: expected 3 fields as in the header, got 2 (separator ',', detected from the header; --sep , | ; | tab sets it)"},
      {head + "s1,a,1\ns1,b,x1\n", "d.csv:3: column 'y': expected a number, got 'x1'"},
      {head + "s1,a,1\ns1,b,inf\n", "d.csv:3: column 'y': expected a finite number, got 'inf' (infinite)"},
      {head + "s1,a,1\ns1,b,1e999\n", "d.csv:3: column 'y': expected a finite number, got '1e999' (infinite)"},
      {head + "s1,a,1\ns1,a,2\n", "d.csv:3: subject 's1' already has a row for model 'a' (line 2): repeated trials? --aggregate mean|median combines them per subject and level"},
      {head + "s1,a,1\ns1,b,1,5\n", "d.csv:3: expected 3 fields as in the header, got 4 (separator ',', detected from the header; --sep , | ; | tab sets it)"},
      {head + "s1,a,1\ns1,b,2\ns2,A,3\ns2,b,4\n", "d.csv:4: column 'model': level 'A' differs only in case from 'a' (line 2); levels are case-sensitive: correct the spelling"},
      {head + "s1,a,NA\ns2,a,\n", "d.csv: column 'y': every value is missing"},
      {head + "s1,a,1\ns2,a,2\n", "d.csv: column 'model': expected at least 2 levels, got 1 (a)"},
      {head + "s1,a,1\ns2,b,2\ns3,b,3\n", "d.csv: y: level 'a' has 1 observation; a one-way ANOVA needs at least 2 per level to estimate its variance"},
      {head + "s1,a,\"1\n", "d.csv:2: unterminated quoted field"},
      // A missing subject or level is a missing row (as R drops it), never a level "NA".
      {head + ",a,1\nNA,b,2\n", "d.csv: column 'y': no row with a subject, a level of 'model' and a value"},
      {head + "s1,NA,1\ns1,b,2\ns2,b,3\n", "d.csv: column 'model': expected at least 2 levels, got 1 (b)"},
      // A thousands separator is an error naming the line, never a re-reading.
      {head + "s1,a,1\ns1,b,\"1,234\"\n", "d.csv:3: column 'y': expected a number, got '1,234' (a thousands separator? write numbers without grouping, e.g. 1234.5)"},
      {"subject,model,y,y\ns1,a,1,2\n", "d.csv:1: column 'y' appears twice in the header"},
  };
  for (const auto& c : cases)
    EXPECT_EQ(error_of(c.text), c.message) << c.text;
  EXPECT_EQ(error_of(head + "s1,a,1\n", "yy"),
            "d.csv: no column 'yy' (did you mean 'y'?); columns are: subject model y");
}

TEST(Csv, MissingFile) {
  EXPECT_THROW(read_csv("/nonexistent.csv"), DataError);
}
