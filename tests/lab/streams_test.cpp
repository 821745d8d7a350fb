// The table of random-stream ranges (lab/streams.hpp): every two ranges at one round are apart
// unless both declare the overlap; side rounds lie above every study's rounds; and the jobs'
// replications fall inside the ranges the table gives them.
#include "lab/streams.hpp"

#include "jobs/posterior_job.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

using namespace hrcsim::lab::streams;

namespace {

bool declares(const Range& r, std::string_view other) {
  return r.shares_with.find(std::string(other) + ":") != std::string_view::npos;
}

bool inside(std::uint64_t x, std::string_view name) {
  for (const auto& r : table)
    if (r.name == name)
      return r.first <= x && x <= r.last;
  ADD_FAILURE() << "no range " << name;
  return false;
}

TEST(Streams, RangesAtOneRoundAreApartUnlessBothDeclareTheOverlap) {
  std::set<std::string_view> names;
  int overlaps = 0;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const Range& a = table[i];
    EXPECT_TRUE(names.insert(a.name).second) << "two ranges named " << a.name;
    EXPECT_LE(a.first, a.last) << a.name;
    EXPECT_FALSE(a.bound.empty()) << a.name;
    for (std::size_t j = i + 1; j < table.size(); ++j) {
      const Range& b = table[j];
      if (a.round != b.round || a.last < b.first || b.last < a.first)
        continue;
      ++overlaps;
      EXPECT_TRUE(declares(a, b.name) && declares(b, a.name))
          << a.name << " and " << b.name << " overlap at round " << a.round << " and do not both say so";
    }
  }
  // The overlaps the table declares (so that a declaration nothing needs is noticed too).
  EXPECT_EQ(overlaps, 3);
  for (const auto& a : table)
    for (const auto& b : table)
      if (&a != &b && declares(a, b.name)) {
        EXPECT_TRUE(a.round == b.round && a.first <= b.last && b.first <= a.last)
            << a.name << " declares an overlap with " << b.name << " that is not there";
      }
}

TEST(Streams, SideRoundsLieAboveEveryStudysRounds) {
  for (const auto& r : table)
    if (r.round != 0) {
      EXPECT_GE(r.round, two_to(62)) << r.name; // a study has R + 1 rounds, R far below 2^62
    }
}

// The jobs' own formulas, at their extremes, inside their ranges (the constants they use are
// the table's; these are the indices they build from them).
TEST(Streams, EveryJobsReplicationsLieInItsRange) {
  EXPECT_TRUE(inside(0, "abc proposals"));
  EXPECT_TRUE(inside((max_generations - 1) * abc_generation_stride + (two_to(32) - 1), "abc proposals"));
  EXPECT_TRUE(inside(predictive_first + max_draws - 1, "posterior predictive"));
  EXPECT_FALSE(inside(predictive_first + max_draws - 1, "certificate truths"));
  EXPECT_TRUE(inside(certificate_truth_first + max_truths - 1, "certificate truths"));
  EXPECT_TRUE(inside(validate_predictive_first + validate_target_stride * 1, "validate predictive"));
  EXPECT_TRUE(inside(validate_predictive_first + validate_target_stride * max_targets + max_draws - 1,
                     "validate predictive"));
  EXPECT_TRUE(inside(hrcsim::lab::truth_replication, "make-targets truth"));
  EXPECT_EQ(hrcsim::lab::truth_replication, hrcsim::lab::streams::truth_replication);
}

} // namespace
