#include "../support/cli.hpp"
#include "../support/scenarios.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

using hrcsim::testing::cli;
using hrcsim::testing::fresh_dir;
using hrcsim::testing::slurp;
using hrcsim::testing::paper_file;
using hrcsim::testing::source_path;

namespace {

std::vector<std::string> lines_starting(const std::string& text, const std::string& prefix) {
  std::vector<std::string> out;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(prefix, 0) == 0)
      out.push_back(line);
  return out;
}
} // namespace

TEST(SweepCommand, OneAndTwoThreadsAreByteIdenticalIncludingRaw) {
  const std::string dir = fresh_dir("sweep_threads");
  for (const char* threads : {"1", "2"}) {
    const auto r = cli({"sweep", "--scenario", paper_file, "--vary", "timing.interval=60:80:10", "--vary",
                        "sensor.trigger_pick=10,13", "--reps", "3", "--subjects", "12", "--threads",
                        threads, "--out", dir + "/s" + threads + ".csv", "--raw",
                        dir + "/r" + threads + ".csv", "--quiet", "--point"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  const std::string one = slurp(dir + "/s1.csv");
  EXPECT_EQ(one, slurp(dir + "/s2.csv"));
  EXPECT_EQ(slurp(dir + "/r1.csv"), slurp(dir + "/r2.csv"));
  // The point line, 6 points x (3 models x 8 measures + 3 comparisons x 2 measures) rows, header.
  EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 2 + 6 * (24 + 6));
  const std::string raw = slurp(dir + "/r1.csv");
  EXPECT_EQ(std::count(raw.begin(), raw.end(), '\n'), 1 + 6 * 3 * 12 * 3);
  EXPECT_EQ(one.substr(0, one.find('\n')), "# point: Monte Carlo precision at one parameter point (the "
            "scenario's values); the unknowns' uncertainty is not in these intervals (sweep without --point "
            "answers over the posterior)");
  const std::string second = one.substr(one.find('\n') + 1);
  EXPECT_EQ(second.substr(0, second.find('\n')),
            "timing.interval,sensor.trigger_pick,kind,level,measure,n,mean,sd,ci_low,ci_high,"
            "significant_share");
}

TEST(SweepCommand, APointsRowsDoNotDependOnTheRestOfTheGrid) {
  const auto a = cli({"sweep", "--scenario", paper_file, "--vary", "timing.interval=60,70", "--reps", "2",
                      "--subjects", "10", "--quiet"});
  const auto b = cli({"sweep", "--scenario", paper_file, "--vary", "timing.interval=50:90:20", "--reps", "2",
                      "--subjects", "10", "--quiet"});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  const auto rows_a = lines_starting(a.out, "70,");
  ASSERT_EQ(rows_a.size(), 30u);
  EXPECT_EQ(rows_a, lines_starting(b.out, "70,"));
}

TEST(SweepCommand, CommonRandomNumbersMakeModelsThatIgnoreTheAxisIdenticalAtEveryPoint) {
  // Sensor and Adaptive do not read timing.interval: with common random numbers their rounds,
  // and so their summary rows, are the same bytes at every point; Timing's are not.
  const std::string dir = fresh_dir("sweep_crn");
  const auto r = cli({"sweep", "--scenario", paper_file, "--vary", "timing.interval=40:120:40", "--reps",
                      "3", "--subjects", "8", "--out", dir + "/s.csv", "--raw", dir + "/r.csv",
                      "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto without_axis = [](const std::vector<std::string>& lines) {
    std::vector<std::string> rest;
    for (const auto& l : lines)
      rest.push_back(l.substr(l.find(',')));
    return rest;
  };
  const std::string raw = slurp(dir + "/r.csv"), summary = slurp(dir + "/s.csv");
  for (const std::string model : {"sensor", "adaptive", "timing"}) {
    std::vector<std::vector<std::string>> per_point;
    for (const char* point : {"40,", "80,", "120,"}) {
      std::vector<std::string> rows;
      for (const auto& l : lines_starting(raw, point))
        if (l.find("," + model + ",") != std::string::npos)
          rows.push_back(l);
      ASSERT_EQ(rows.size(), 3u * 8u) << model << " at " << point;
      per_point.push_back(without_axis(rows));
    }
    if (model == "timing") {
      EXPECT_NE(per_point[0], per_point[1]);
      EXPECT_NE(per_point[1], per_point[2]);
    } else {
      EXPECT_EQ(per_point[0], per_point[1]) << model;
      EXPECT_EQ(per_point[0], per_point[2]) << model;
      std::vector<std::vector<std::string>> rows;
      for (const char* point : {"40,", "80,", "120,"})
        rows.push_back(without_axis(lines_starting(summary, std::string(point) + "model," + model + ",")));
      ASSERT_FALSE(rows[0].empty());
      EXPECT_EQ(rows[0], rows[1]) << model;
      EXPECT_EQ(rows[0], rows[2]) << model;
    }
  }
}

TEST(SweepCommand, ARangeWhoseStepMissesItsEndSaysSoOnce) {
  const auto r = cli({"sweep", "--scenario", paper_file, "--vary", "timing.interval=40:70:7", "--reps", "1",
                      "--subjects", "2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string warning = "--vary timing.interval=40:70:7: the last point is 68, not 70";
  const auto at = r.err.find(warning);
  EXPECT_NE(at, std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(warning, at + 1), std::string::npos) << "said more than once: " << r.err;
  EXPECT_EQ(lines_starting(r.out, "68,").size(), 30u);
}

TEST(SweepCommand, InterruptKeepsTheFinishedPointsInTheJournalNotAtOutAndExits130) {
  const std::string dir = fresh_dir("sweep_interrupt");
  const std::string out = dir + "/s.csv";
  const auto r = cli({"sweep", "--scenario", paper_file, "--vary", "timing.interval=60:100:10", "--reps",
                      "2", "--subjects", "8", "--threads", "1", "--out", out, "--quiet",
                      "--stop-after-units", "5"});
  EXPECT_EQ(r.code, 130) << r.err;
  EXPECT_NE(r.err.find("interrupted: kept the 2 of 5 points finished in " + out + ".journal (" + out +
                       " is not written); --resume continues"),
            std::string::npos)
      << r.err;
  // Nothing at --out can be taken for a finished sweep.
  EXPECT_FALSE(std::filesystem::exists(out));
  const std::string journal = slurp(out + ".journal");
  std::set<std::size_t> points;
  for (const auto& line : lines_starting(journal, "{\"point\""))
    points.insert(nlohmann::json::parse(line)["point"].get<std::size_t>());
  EXPECT_EQ(points, (std::set<std::size_t>{0, 1}));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1)
      << "the journal of finished points alone, no temp file";
}

namespace {
const std::vector<std::string> small_grid = {
    "sweep", "--scenario", paper_file, "--vary", "timing.interval=50:90:10", "--vary",
    "sensor.trigger_pick=10,13", "--reps", "2", "--subjects", "8", "--quiet"};

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}
} // namespace

TEST(SweepCommand, ResumeAfterAnInterruptGivesTheUninterruptedBytes) {
  const std::string dir = fresh_dir("sweep_resume");
  ASSERT_EQ(cli(with(small_grid, {"--out", dir + "/full.csv"})).code, 0);
  const std::string out = dir + "/r.csv";
  ASSERT_EQ(cli(with(small_grid, {"--out", out, "--threads", "1", "--stop-after-units", "7"})).code, 130);
  const auto resumed = cli(with(small_grid, {"--out", out, "--resume"}));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(slurp(out), slurp(dir + "/full.csv"));
  EXPECT_FALSE(std::filesystem::exists(out + ".journal")) << "a finished sweep removes its journal";
  // Resuming a finished sweep has nothing left to run and writes the same bytes again.
  ASSERT_EQ(cli(with(small_grid, {"--out", out, "--resume"})).code, 0);
  EXPECT_EQ(slurp(out), slurp(dir + "/full.csv"));
}

TEST(SweepCommand, ResumeAfterAKillIgnoresTheLineItCut) {
  const std::string dir = fresh_dir("sweep_kill");
  ASSERT_EQ(cli(with(small_grid, {"--out", dir + "/full.csv"})).code, 0);
  const std::string out = dir + "/r.csv";
  ASSERT_EQ(cli(with(small_grid, {"--out", out, "--threads", "1", "--stop-after-units", "9"})).code, 130);
  // A kill -9 mid-write leaves the journal's last line cut short and no CSV at all.
  std::string journal = slurp(out + ".journal");
  ASSERT_GT(std::count(journal.begin(), journal.end(), '\n'), 2);
  journal.resize(journal.size() - 40);
  std::ofstream(out + ".journal", std::ios::binary | std::ios::trunc) << journal;
  std::filesystem::remove(out);
  const auto resumed = cli(with(small_grid, {"--out", out, "--resume"}));
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  EXPECT_EQ(slurp(out), slurp(dir + "/full.csv"));
}

TEST(SweepCommand, ResumeRefusesTheJournalOfAnotherSweep) {
  const std::string dir = fresh_dir("sweep_foreign_journal");
  const std::string out = dir + "/r.csv";
  ASSERT_EQ(cli(with(small_grid, {"--out", out, "--threads", "1", "--stop-after-units", "3"})).code, 130);
  const auto r = cli(with(small_grid, {"--out", out, "--resume", "--alpha", "0.01"}));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("r.csv.journal: the journal belongs to a different sweep or shard"),
            std::string::npos) << r.err;
}

TEST(SweepCommand, ThreeShardsMergedEqualTheUnshardedRunByteForByte) {
  const std::string dir = fresh_dir("sweep_shards");
  ASSERT_EQ(cli(with(small_grid, {"--out", dir + "/full.csv"})).code, 0);
  std::vector<std::string> parts;
  for (const char* k : {"1/3", "2/3", "3/3"}) {
    parts.push_back(dir + "/part" + std::string(1, k[0]) + ".jsonl");
    const auto r = cli(with(small_grid, {"--shard", k, "--out", parts.back()}));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  // Given in any order.
  const auto merged = cli({"merge", parts[2], parts[0], parts[1], "--out", dir + "/merged.csv"});
  ASSERT_EQ(merged.code, 0) << merged.err;
  EXPECT_EQ(slurp(dir + "/merged.csv"), slurp(dir + "/full.csv"));
  EXPECT_EQ(cli({"merge", parts[0], parts[1], parts[2]}).out, slurp(dir + "/full.csv"));
}

TEST(SweepCommand, MergeRefusesAMissingDuplicatedOrForeignPart) {
  const std::string dir = fresh_dir("sweep_bad_merge");
  std::vector<std::string> parts;
  for (const char* k : {"1/3", "2/3", "3/3"}) {
    parts.push_back(dir + "/part" + std::string(1, k[0]) + ".jsonl");
    ASSERT_EQ(cli(with(small_grid, {"--shard", k, "--out", parts.back()})).code, 0);
  }
  const std::string foreign = dir + "/foreign.jsonl";
  ASSERT_EQ(cli(with(small_grid, {"--shard", "2/3", "--seed", "7", "--out", foreign})).code, 0);
  const std::string out = dir + "/merged.csv";
  struct Case {
    std::vector<std::string> parts;
    std::string fragment;
  };
  for (const Case& c : std::vector<Case>{
           {{parts[0], parts[2]}, "merge: missing shard(s) 2/3"},
           {{parts[0], parts[1], parts[1], parts[2]}, "merge: shard 2/3 given twice"},
           {{parts[0], foreign, parts[2]}, "foreign.jsonl: belongs to a different run than"},
           {{parts[0], dir + "/none.jsonl"}, "none.jsonl: cannot open part file"},
           {{parts[0], dir}, ": is a directory, not a part file"},
           {{parts[0], paper_file}, "paper.json:1: expected a JSON object"}}) {
    std::vector<std::string> args = {"merge"};
    args.insert(args.end(), c.parts.begin(), c.parts.end());
    args.insert(args.end(), {"--out", out});
    const auto r = cli(args);
    EXPECT_EQ(r.code, 2) << c.fragment;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.fragment;
  }
  // The foreign part differs in its seed, and the message says so.
  EXPECT_NE(cli({"merge", parts[0], foreign, parts[2]}).err.find("(seed differs)"), std::string::npos);
}


// A swept path the posterior draws is held at the grid value, said on stderr and in the CSV's
// provenance line; an unconverged posterior is used only when allowed, and said so.
TEST(SweepCommand, ASweptPathThePosteriorDrawsIsHeldAndSaid) {
  const std::string dir = fresh_dir("sweep_held");
  std::ofstream(dir + "/p.csv") << "human.proximity_slowdown,robot.deliver_s,weight,distance\n0.3,4.5,1,0.5\n";
  const auto r = cli({"sweep", "--scenario", paper_file, "--vary", "human.proximity_slowdown=0,0.5", "--reps", "2",
                      "--subjects", "4", "--quiet", "--posterior", dir + "/p.csv", "--allow-unconverged"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: --vary human.proximity_slowdown is a path --posterior draws: it is held at "
                       "the grid value at each point"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("warning: using a posterior that did not converge (--allow-unconverged): posterior " +
                       dir + "/p.csv (sha256 "),
            std::string::npos)
      << r.err;
  ASSERT_EQ(r.out.rfind("# posterior: {", 0), 0u) << r.out.substr(0, 200);
  const std::string first = r.out.substr(0, r.out.find('\n'));
  const auto provenance = nlohmann::json::parse(first.substr(first.find('{')));
  EXPECT_EQ(provenance["held_at_grid_value"], nlohmann::json::array({"human.proximity_slowdown"}));
  EXPECT_EQ(provenance["converged"], false);
}
