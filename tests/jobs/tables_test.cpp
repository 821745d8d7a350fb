#include "jobs/tables.hpp"

#include "sim/scenario.hpp"

#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>

using namespace hrcsim::lab;
using hrcsim::sim::Model;

namespace {
std::string csv(const Table& t) {
  std::ostringstream s;
  t.write_csv(s);
  return s.str();
}
} // namespace

TEST(Table, WritesEachTypeAndCodesTextByFirstAppearance) {
  Table t({{"id", Table::Type::integer}, {"x", Table::Type::real}, {"who", Table::Type::text}});
  t.add(0, std::int64_t{-3});
  t.add(1, 0.1);
  t.add(2, "robot");
  t.add(0, std::int64_t{7});
  t.add(1, std::numeric_limits<double>::quiet_NaN());
  t.add(2, "human");
  t.add(0, std::int64_t{8});
  t.add(1, 317.5);
  t.add(2, "robot");
  EXPECT_EQ(t.rows(), 3u);
  EXPECT_EQ(csv(t), "id,x,who\n-3,0.1,robot\n7,NA,human\n8,317.5,robot\n");
  const auto& who = t.columns()[2];
  EXPECT_EQ(who.categories, (std::vector<std::string>{"robot", "human"}));
  EXPECT_EQ(who.codes, (std::vector<std::uint32_t>{0, 1, 0}));
  std::ostringstream prefixed;
  t.write_rows(prefixed, 1, "60,");
  EXPECT_EQ(prefixed.str(), "60,7,NA,human\n60,8,317.5,robot\n");
}

TEST(Table, AppendRecodesTheOtherTablesCategories) {
  Table a({{"who", Table::Type::text}}), b({{"who", Table::Type::text}});
  a.add(0, "robot");
  b.add(0, "human");
  b.add(0, "robot");
  a.append(b);
  EXPECT_EQ(csv(a), "who\nrobot\nhuman\nrobot\n");
  EXPECT_EQ(a.columns()[0].codes, (std::vector<std::uint32_t>{0, 1, 0}));
}

TEST(StudyTables, SameCellsForAnyThreadCount) {
  const auto scenario = hrcsim::sim::load_scenario(hrcsim::testing::source_path("scenarios/paper.json"),
                                                   {"study.subjects=9"});
  StudyTablesRequest request;
  request.cycles = request.trace = request.timeline = true;
  const StudyTables one = simulate_study_tables(scenario, request);
  EXPECT_EQ(one.rounds.rows(), 27u);
  for (int threads : {2, 3, 16}) {
    request.threads = threads;
    const StudyTables many = simulate_study_tables(scenario, request);
    EXPECT_EQ(csv(many.rounds), csv(one.rounds)) << threads;
    EXPECT_EQ(csv(many.cycles), csv(one.cycles)) << threads;
    EXPECT_EQ(csv(many.trace), csv(one.trace)) << threads;
    EXPECT_EQ(csv(many.timeline), csv(one.timeline)) << threads;
  }
}

TEST(StudyTables, UnrequestedTablesStayEmpty) {
  const auto scenario = hrcsim::testing::deterministic();
  const StudyTables t = simulate_study_tables(scenario, {});
  EXPECT_EQ(t.rounds.rows(), 3u);
  EXPECT_TRUE(t.trace.columns().empty());
  EXPECT_TRUE(t.cycles.columns().empty());
}
