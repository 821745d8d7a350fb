// lab/limits.hpp: one row per whole-number option, and the library and the CLI both hold to it
// (the Python module's side is tests/python/test_robustness.py::test_the_limits_are_the_librarys).
#include "lab/limits.hpp"

#include "lab/job.hpp"

#include "../support/cli.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace hrcsim::lab {
namespace {

std::string range_text(const CountLimit& l) {
  return "[" + std::to_string(l.lo) + ", " + std::to_string(l.hi) + "]";
}

TEST(Limits, EveryRowIsARangeWithAUniqueKey) {
  std::set<std::string_view> keys;
  for (const auto& l : limits::all) {
    EXPECT_TRUE(keys.insert(l.key).second) << l.key << " twice";
    EXPECT_LE(l.lo, l.hi) << l.key;
    EXPECT_FALSE(l.option.empty()) << l.key;
    EXPECT_NE(l.option.substr(0, 1), "-") << l.key << ": the option is named without its dashes";
  }
}

TEST(Limits, TheLibraryChecksEachRowAtItsEnds) {
  for (const auto& l : limits::all) {
    EXPECT_NO_THROW(check_count(l, l.lo)) << l.key;
    EXPECT_NO_THROW(check_count(l, l.hi)) << l.key;
    for (const long long outside : {l.lo - 1, l.hi + 1}) {
      try {
        check_count(l, outside);
        ADD_FAILURE() << l.key << " accepted " << outside;
      } catch (const OptionError& e) {
        EXPECT_EQ(std::string(e.what()), "--" + std::string(l.option) + ": expected an integer in " +
                                             range_text(l) + ", got " + std::to_string(outside));
      }
    }
  }
}

// The CLI's checks print the table's range: one value past each end is refused with it.
TEST(Limits, TheCliRefusesWhatTheTableRefuses) {
  struct Case {
    std::vector<std::string> command;
    const CountLimit& limit;
  };
  const std::vector<Case> cases = {
      {{"run"}, limits::threads},          {{"run"}, limits::subjects},
      {{"replicate"}, limits::seeds},      {{"replicate"}, limits::posterior_draws},
      {{"sweep", "--vary", "timing.interval=60"}, limits::study_reps},
      {{"plan", "--subjects", "10"}, limits::study_reps},
      {{"validate", "--leave-one-out"}, limits::particles},
      {{"validate", "--leave-one-out"}, limits::validate_draws},
      {{"posterior"}, limits::certify},    {{"calibrate"}, limits::starts},
      {{"calibrate"}, limits::holdout},    {{"calibrate"}, limits::profile_points},
  };
  for (const auto& c : cases)
    for (const long long outside : {c.limit.lo - 1, c.limit.hi + 1}) {
      auto args = c.command;
      args.push_back("--" + std::string(c.limit.option));
      args.push_back(std::to_string(outside));
      const auto r = hrcsim::testing::cli(args);
      EXPECT_EQ(r.code, 2) << args[0] << " --" << c.limit.option << " " << outside;
      EXPECT_NE(r.err.find("expected a whole number in " + range_text(c.limit)), std::string::npos)
          << args[0] << " --" << c.limit.option << " " << outside << ": " << r.err;
    }
}

} // namespace
} // namespace hrcsim::lab
