#include "sim/error.hpp"
#include "lab/sweep.hpp"
#include "jobs/parts.hpp"
#include "jobs/sweep_job.hpp"

#include "../support/cli.hpp"
#include "../support/scenarios.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

using namespace hrcsim::sim;
using namespace hrcsim::lab;

namespace {
std::string error_of(const std::string& spec) {
  try {
    parse_axis(spec);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "(no error)";
}
} // namespace

TEST(SweepAxis, RangesAreInclusiveAndLabelledCanonically) {
  const SweepAxis a = parse_axis("timing.interval=40:120:1");
  ASSERT_EQ(a.values.size(), 81u);
  EXPECT_EQ(a.labels.front(), "40");
  EXPECT_EQ(a.labels.back(), "120");
  const SweepAxis b = parse_axis("population.cube_cv=0:1:0.1");
  ASSERT_EQ(b.values.size(), 11u);
  EXPECT_EQ(b.labels[3], "0.3") << "not 0.30000000000000004";
  const SweepAxis c = parse_axis("timing.anchor=task_start,handover");
  EXPECT_EQ(c.labels, (std::vector<std::string>{"task_start", "handover"}));
  const SweepAxis d = parse_axis("sensor.trigger_pick=8,10,13,16");
  EXPECT_EQ(d.values[2], 13);
  EXPECT_EQ(parse_axis("timing.interval=120:40:-40").labels,
            (std::vector<std::string>{"120", "80", "40"}));
}

TEST(SweepAxis, BadSpecsAreOneLineErrors) {
  EXPECT_EQ(error_of("timing.intervall=40:120:1"),
            "--vary timing.intervall: unknown scenario path (did you mean 'timing.interval'?)");
  EXPECT_EQ(error_of("timing.interval=120:40:1"),
            "--vary timing.interval=120:40:1: the range from 120 to 40 is reversed for step 1");
  EXPECT_EQ(error_of("timing.interval=40:120:0"), "--vary timing.interval=40:120:0: step must not be 0");
  EXPECT_EQ(error_of("timing.interval=40,,50"), "--vary timing.interval=40,,50: empty value in the list");
  EXPECT_EQ(error_of("timing.interval"), "--vary timing.interval: expected key.path=from:to:step or key.path=a,b,c");
  EXPECT_EQ(error_of("timing.interval=a:b:c"), "--vary timing.interval=a:b:c: expected numbers from:to:step");
}

TEST(SweepGrid, FullGridLastAxisFastest) {
  const std::vector<SweepAxis> axes = {parse_axis("timing.interval=60,70"),
                                       parse_axis("sensor.trigger_pick=8:16:4")};
  const auto grid = expand_grid(axes);
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(grid[0], (std::vector<std::size_t>{0, 0}));
  EXPECT_EQ(grid[1], (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(grid[5], (std::vector<std::size_t>{1, 2}));
}

TEST(Sweep, DeterministicTimingSweepMatchesHandComputedIdleAtEveryPoint) {
  // The deterministic cell (human cycle 10 s, deliver 3, return 2, chunk 4), Timing only.
  // Cube 2 arrives at I + 3; the human is ready at 13. Human idle = 3 + max(0, I - 10);
  // robot hold = max(0, 10 - I); from 6 the robot fits 4 s chunks before I, waiting the rest:
  // I - 6 for I < 10, I - 10 for 10 <= I < 14, 0 at 14; assembly = max(13, I + 3) + 10.
  SweepProblem p;
  p.scenario = hrcsim::testing::deterministic_document();
  p.source = "test.json";
  p.overrides = {"study.models=[\"timing\"]"};
  p.axes = {parse_axis("timing.interval=9:14:1")};
  p.reps = 2;
  struct Expected {
    double human, robot, assembly;
  };
  const std::vector<Expected> expected = {{3, 3 + 1, 23}, {3, 0, 23}, {4, 1, 24},
                                          {5, 2, 25},     {6, 3, 26}, {7, 0, 27}};
  std::size_t seen = 0;
  const SweepGrid grid(p, {});
  ASSERT_EQ(grid.points().size(), expected.size());
  for (std::size_t point : grid.points()) {
    const PointResult r = grid.summarize(point, {grid.replicate(point, 0, false), grid.replicate(point, 1, false)});
    ASSERT_EQ(r.index, point);
    const Expected& e = expected[r.index];
    const double hold = r.index == 0 ? 1 : 0; // max(0, 10 - I)
    for (const ModelStats& m : r.models) {
      if (m.measure == "c_act")
        continue; // worked by hand in fluency_test.cpp
      const double want = m.measure == "human_idle"   ? e.human
                          : m.measure == "robot_idle" ? e.robot
                          : m.measure == "total_idle" ? e.human + e.robot
                          : m.measure == "h_idle"     ? e.human / e.assembly
                          : m.measure == "r_idle"     ? e.robot / e.assembly
                          : m.measure == "f_del"      ? (e.human - hold) / e.assembly
                                                      : e.assembly;
      EXPECT_DOUBLE_EQ(m.mean, want) << "interval " << r.labels[0] << " " << m.measure;
      EXPECT_EQ(m.sd, 0.0);
      EXPECT_EQ(m.n, 2);
    }
    EXPECT_TRUE(r.comparisons.empty());
    ++seen;
  }
  EXPECT_EQ(seen, 6u);
}

TEST(Sweep, AReplicationsTextReadsBackBitForBit) {
  SweepProblem p;
  p.scenario = hrcsim::testing::deterministic_document();
  p.source = "test.json";
  p.overrides = {"population.cube_cv=0.2", "study.subjects=4"};
  p.axes = {parse_axis("timing.interval=10:20:5")};
  p.reps = 2;
  const SweepGrid grid(p, {});
  const SweepReplication r = grid.replicate(1, 1, true);
  EXPECT_FALSE(r.rows.empty());
  const SweepReplication back = grid.read(grid.text_of(r));
  EXPECT_EQ(back.model_means, r.model_means); // exact: the hexadecimal text is the bits
  EXPECT_EQ(back.percent, r.percent);
  EXPECT_EQ(back.significant, r.significant);
  EXPECT_FALSE(r.percent.empty());
  EXPECT_TRUE(grid.replicate(1, 1, false).rows.empty());
}

TEST(Sweep, StopKeepsOnlyFinishedPointsInOrder) {
  // On one thread, units (point x replication) finish in order: stopped at the 7th unit, mid-way
  // through point 2 (units 6, 7, 8), the journal keeps points 0 and 1 and nothing else.
  const std::string dir = hrcsim::testing::fresh_dir("sweep_stop");
  SweepJobOptions o;
  o.scenario_file = hrcsim::testing::source_path("scenarios/paper.json");
  o.overrides = {"study.subjects=4"};
  o.vary = {"timing.interval=10:20:2"};
  o.reps = 3;
  o.threads = 1;
  o.point = true;
  o.out = dir + "/sweep.csv";
  std::atomic<bool> stop{false};
  std::vector<std::size_t> progress;
  JobControl control;
  control.cancel = &stop;
  control.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 18u);
    progress.push_back(done);
    if (done == 7)
      stop = true;
  };
  EXPECT_THROW(run_sweep_job(o, control, {}), Interrupted);
  EXPECT_EQ(progress, (std::vector<std::size_t>{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_FALSE(std::filesystem::exists(o.out));
  std::vector<std::size_t> points;
  for (const auto& [point, rows] : read_part(o.out + ".journal").rows)
    points.push_back(point);
  EXPECT_EQ(points, (std::vector<std::size_t>{0, 1}));
}

namespace {
// A sweep job over the shipped scenario at 12 subjects, optionally integrated over `posterior`.
std::string small_sweep(const std::string& posterior, std::vector<std::string> overrides, int threads = 2) {
  SweepJobOptions o;
  o.scenario_file = hrcsim::testing::source_path("scenarios/paper.json");
  overrides.insert(overrides.begin(), "study.subjects=12");
  o.overrides = overrides;
  o.vary = {"timing.interval=50,90"};
  o.reps = 4;
  o.threads = threads;
  o.posterior = posterior;
  o.point = posterior.empty(); // else the shipped scenario answers over the shipped posterior
  o.allow_unconverged = true; // one or two particles: never a converged posterior
  std::string csv;
  run_sweep_job(o, {}, [&csv](const std::string& text) { csv += text; });
  return csv;
}

// The rows without the provenance line and the three posterior columns (the last three of every
// row and the header).
std::string without_posterior_columns(const std::string& csv) {
  std::string out, line;
  std::istringstream in(csv);
  std::getline(in, line);
  EXPECT_EQ(line.rfind("# posterior: ", 0), 0u) << line;
  while (std::getline(in, line)) {
    for (int k = 0; k < 3; ++k)
      line.erase(line.rfind(','));
    out += line + '\n';
  }
  return out;
}
} // namespace

TEST(SweepPosterior, OneParticleIsTheSameAsSettingItsValuesAndTheAxisWins) {
  const std::string dir = hrcsim::testing::fresh_dir("sweep_posterior");
  // One particle; its timing.interval (the swept path) must lose to the grid's values.
  std::ofstream(dir + "/one.csv") << "human.proximity_slowdown,robot.deliver_s,timing.interval,weight,distance\n"
                                     "0.3,4.5,999,1,0.5\n";
  const std::string drawn = small_sweep(dir + "/one.csv", {});
  const std::string set = small_sweep("", {"human.proximity_slowdown=0.3", "robot.deliver_s=4.5"});
  const std::string first = drawn.substr(0, drawn.find('\n'));
  const auto provenance = nlohmann::json::parse(first.substr(first.find('{')));
  // What the draws rest on: the file's SHA-256 (as sha256sum printed it), its verdict, the
  // held axis.
  EXPECT_EQ(provenance["sha256"], "4b15da82cc3aa3bfc9a881d3bc615b25f8ae91cb1e79999eb33954ec8be0526c");
  EXPECT_EQ(provenance["particles"], 1);
  EXPECT_EQ(provenance["converged"], false);
  EXPECT_EQ(provenance["judged_from"], "weights only");
  EXPECT_EQ(provenance["draws"], 4);
  EXPECT_EQ(provenance["held_at_grid_value"], nlohmann::json::array({"timing.interval"}));
  const std::string second = drawn.substr(first.size() + 1, drawn.find('\n', first.size() + 1) - first.size() - 1);
  EXPECT_EQ(second,
            "timing.interval,kind,level,measure,n,mean,sd,ci_low,ci_high,significant_share,q05,q95,prob_less");
  // A point sweep says what its intervals are in its first line.
  ASSERT_EQ(set.rfind(point_preamble, 0), 0u);
  EXPECT_EQ(without_posterior_columns(drawn), set.substr(std::string(point_preamble).size()));
  EXPECT_NE(set, small_sweep("", {})) << "the particle's values matter";
}

// Without --posterior or --point, the shipped scenario answers over the shipped posterior, and a
// --set of a path it draws holds that path at the value set (said in the provenance); an
// explicit --posterior refuses the same --set, and --point with --posterior is refused.
TEST(SweepPosterior, TheShippedScenarioAnswersOverTheShippedPosteriorByDefault) {
  SweepJobOptions o;
  o.scenario_file = hrcsim::testing::source_path("scenarios/paper.json");
  o.overrides = {"study.subjects=6", "robot.deliver_s=4.5"};
  o.vary = {"timing.interval=60,70"};
  o.reps = 3;
  o.threads = 2;
  std::string csv;
  run_sweep_job(o, {}, [&csv](const std::string& text) { csv += text; });
  ASSERT_EQ(csv.rfind("# posterior: ", 0), 0u) << csv.substr(0, 200);
  const auto provenance = nlohmann::json::parse(csv.substr(13, csv.find('\n') - 13));
  EXPECT_NE(provenance["file"].get<std::string>().find("data/posterior/particles.csv"), std::string::npos);
  EXPECT_EQ(provenance["converged"], true);
  EXPECT_EQ(provenance["held_at_set_value"], nlohmann::json::array({"robot.deliver_s=4.5"}));
  o.posterior = hrcsim::testing::source_path("data/posterior/particles.csv");
  EXPECT_THROW(run_sweep_job(o, {}, [](const std::string&) {}), OptionError);
  o.overrides = {"study.subjects=6"};
  o.point = true;
  EXPECT_THROW(run_sweep_job(o, {}, [](const std::string&) {}), OptionError);
}

TEST(SweepPosterior, SameBytesForAnyThreadCountAndProbabilitiesAreShares) {
  const std::string dir = hrcsim::testing::fresh_dir("sweep_posterior_threads");
  std::ofstream(dir + "/two.csv") << "human.proximity_slowdown,robot.deliver_s,model,weight,distance\n"
                                     "0.1,3,free,0.5,1\n0.7,9,null,0.5,1\n";
  const std::string two = small_sweep(dir + "/two.csv", {}, 2);
  EXPECT_EQ(two, small_sweep(dir + "/two.csv", {}, 1));
  std::istringstream in(two);
  std::string line;
  std::getline(in, line); // the provenance
  std::getline(in, line); // the header
  int comparisons = 0;
  while (std::getline(in, line)) {
    const double prob_less = std::stod(line.substr(line.rfind(',') + 1) == "NA" ? "-1" : line.substr(line.rfind(',') + 1));
    if (line.find(",comparison,") == std::string::npos) {
      EXPECT_EQ(prob_less, -1) << line;
      continue;
    }
    ++comparisons;
    // Four replications: a share in steps of 1/4.
    EXPECT_EQ(prob_less * 4, std::round(prob_less * 4)) << line;
    EXPECT_GE(prob_less, 0);
    EXPECT_LE(prob_less, 1);
  }
  EXPECT_EQ(comparisons, 2 * 3 * 2); // 2 points x 3 pairs x 2 measures
}

// The typed table the Python module turns into a DataFrame holds the CSV's cells: written as CSV
// it is the job's CSV (after its first line), and each axis column has the type its labels read
// as (integer labels, a label with a decimal point, words).
TEST(SweepTable, HoldsTheCsvCellsWithEachAxisTypedAsItsLabelsRead) {
  SweepJobOptions o;
  o.scenario_file = hrcsim::testing::source_path("scenarios/paper.json");
  o.overrides = {"study.subjects=6"};
  o.vary = {"sensor.trigger_pick=10,12", "timing.interval=60,60.5", "timing.anchor=task_start,handover"};
  o.reps = 2;
  o.threads = 2;
  o.point = true;
  std::string csv;
  run_sweep_job(o, {}, [&csv](const std::string& text) { csv += text; });
  o.table = true;
  const SweepJobResult typed = run_sweep_job(o, {}, [](const std::string&) {});
  std::ostringstream written;
  typed.table.write_csv(written);
  EXPECT_EQ(written.str(), csv.substr(csv.find('\n') + 1));
  EXPECT_EQ("# " + typed.preamble + "\n", std::string(point_preamble));
  const auto& columns = typed.table.columns();
  ASSERT_GE(columns.size(), 4u);
  EXPECT_EQ(columns[0].type, Table::Type::integer);
  EXPECT_EQ(columns[1].type, Table::Type::real);
  EXPECT_EQ(columns[2].type, Table::Type::text);
  EXPECT_EQ(columns[3].name, "kind");
  EXPECT_EQ(typed.table.rows(), static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n') - 2));
  // Not with an output file: a sweep there is the file's, and the table would hold only the
  // points this run computed.
  o.out = hrcsim::testing::fresh_dir("sweep_table") + "/s.csv";
  EXPECT_THROW(run_sweep_job(o, {}, [](const std::string&) {}), std::logic_error);
}
