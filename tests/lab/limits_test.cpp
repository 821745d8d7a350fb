// lab/limits.hpp: one row per whole-number option and per word option, and the library and the
// CLI both hold to it (the Python module's side is tests/python/test_robustness.py's
// test_the_limits_are_the_librarys and test_the_choices_are_the_librarys).
#include "lab/limits.hpp"

#include "lab/job.hpp"
#include "stats/repeated_measures.hpp"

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

TEST(Choices, EveryRowListsDistinctChoicesUnderAKeyNoOtherRowHas) {
  std::set<std::string_view> keys;
  for (const auto& l : limits::all)
    keys.insert(l.key);
  for (const auto& l : limits::all_choices) {
    EXPECT_TRUE(keys.insert(l.key).second) << l.key << " twice";
    EXPECT_NE(l.option.substr(0, 1), "-") << l.key;
    ASSERT_FALSE(l.choices.empty()) << l.key;
    const std::set<std::string_view> distinct(l.choices.begin(), l.choices.end());
    EXPECT_EQ(distinct.size(), l.choices.size()) << l.key;
  }
}

TEST(Choices, TheLibraryAcceptsEachChoiceAndNamesThemAllOtherwise) {
  for (const auto& l : limits::all_choices) {
    for (const auto choice : l.choices)
      EXPECT_NO_THROW(check_choice(l, choice)) << l.key << " " << choice;
    for (const std::string_view outside : {"", "bogus", "AUTO"}) {
      try {
        check_choice(l, outside);
        ADD_FAILURE() << l.key << " accepted '" << outside << "'";
      } catch (const OptionError& e) {
        EXPECT_EQ(std::string(e.what()), "--" + std::string(l.option) + ": expected " + choice_list(l) + ", got '" +
                                             std::string(outside) + "'");
      }
    }
  }
  EXPECT_EQ(choice_list(limits::method), "sobol, morris or shapley");
  EXPECT_EQ(choice_list(limits::separator), "auto, ',', ';' or tab");
  EXPECT_EQ(choice_list(limits::plan_function), "paired-t");
}

// stats reads the correction into its enum itself (it cannot see lab): every row's choice parses.
TEST(Choices, StatsParsesEveryCorrectionTheTableOffers) {
  for (const auto choice : limits::correction.choices)
    EXPECT_NO_THROW(stats::parse_sphericity_correction(std::string(choice))) << choice;
}

// The CLI's checks and help are the table's: a word outside it is refused with the library's
// message, and the help lists the choices.
TEST(Choices, TheCliRefusesWhatTheTableRefusesAndItsHelpListsTheChoices) {
  const std::string csv = hrcsim::testing::source_path("data/examples/pilot_study.csv");
  struct Case {
    std::vector<std::string> command;
    const ChoiceLimit& limit;
  };
  const std::vector<Case> cases = {
      {{"analyze", csv}, limits::design},          {{"analyze", csv}, limits::correction},
      {{"analyze", csv}, limits::aggregate},       {{"analyze", csv}, limits::separator},
      {{"analyze", csv}, limits::decimal_mark},    {{"plan", "--subjects", "10"}, limits::plan_analysis},
      {{"plan", "--subjects", "10"}, limits::plan_function}, {{"sensitivity"}, limits::method},
      {{"sensitivity"}, limits::test_function},
  };
  for (const auto& c : cases) {
    auto args = c.command;
    args.push_back("--" + std::string(c.limit.option));
    args.push_back("bogus");
    const auto r = hrcsim::testing::cli(args);
    EXPECT_EQ(r.code, 2) << args[0] << " --" << c.limit.option;
    EXPECT_EQ(r.err, "hrcsim: --" + std::string(c.limit.option) + ": " + choice_error(c.limit, "bogus") + "\n")
        << args[0];
    std::string listed = "{";
    for (const auto choice : c.limit.choices)
      listed += (listed.size() > 1 ? "," : "") + std::string(choice);
    const auto help = hrcsim::testing::cli({args[0], "--help"});
    EXPECT_NE(help.out.find(listed + "}"), std::string::npos) << args[0] << " --help lacks " << listed << "}";
  }
}

} // namespace
} // namespace hrcsim::lab
