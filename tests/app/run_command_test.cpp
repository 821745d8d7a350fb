#include "../support/cli.hpp"
#include "../support/scenarios.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

using hrcsim::testing::cli;
using hrcsim::testing::fresh_dir;
using hrcsim::testing::slurp;
using hrcsim::testing::paper_file;
using hrcsim::testing::source_path;

namespace {

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}
} // namespace

TEST(RunCommand, DefaultScenarioWrites240TidyRows) {
  const std::string dir = fresh_dir("run_default");
  const auto r = cli({"run", "--scenario", paper_file, "--out", dir + "/r.csv", "--cycles-out",
                      dir + "/c.csv", "--trace-out", dir + "/t.csv"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string rows = slurp(dir + "/r.csv");
  EXPECT_EQ(lines(rows), 241u);
  EXPECT_EQ(rows.substr(0, rows.find('\n')),
            "subject,round,model,speed_factor,assembly_time,human_idle,robot_idle,total_idle,"
            "robot_hold,robot_wait,secondary_chunks,h_idle,r_idle,c_act,f_del");
  EXPECT_EQ(lines(slurp(dir + "/c.csv")), 1u + 240u * 5u);
  EXPECT_GT(lines(slurp(dir + "/t.csv")), 240u * 200u);
  EXPECT_NE(r.out.find("adaptive"), std::string::npos);
}

TEST(RunCommand, SameSeedIsByteIdenticalAndAnotherSeedDiffers) {
  const auto a = cli({"run", "--scenario", paper_file, "--seed", "5"});
  const auto b = cli({"run", "--scenario", paper_file, "--seed", "5"});
  const auto c = cli({"run", "--scenario", paper_file, "--seed", "6"});
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
  EXPECT_EQ(lines(a.out), 241u);
}

TEST(RunCommand, SubjectsAndSetOverrideTheScenario) {
  const auto r = cli({"run", "--scenario", paper_file, "--subjects", "4", "--set",
                      "study.models=[\"sensor\"]"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lines(r.out), 5u);
  EXPECT_EQ(r.out.find("timing"), std::string::npos);
}

TEST(RunCommand, UnwritableOutputFailsBeforeSimulating) {
  const auto r = cli({"run", "--scenario", paper_file, "--out", "/nonexistent/dir/r.csv"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "hrcsim: /nonexistent/dir/r.csv: cannot write: directory /nonexistent/dir does "
                   "not exist\n");
}

TEST(RunCommand, AFailedRunLeavesThePreviousOutputIntact) {
  const std::string dir = fresh_dir("run_keep");
  const std::string out = dir + "/r.csv";
  std::ofstream(out) << "previous\n";
  // The event limit stops the first round mid-simulation, after the output path was accepted
  // and 240 rounds' worth of output was planned.
  const auto r = cli({"run", "--scenario", paper_file, "--set", "limits.max_events_per_round=100", "--out", out});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("limits.max_events_per_round: round stopped after 100 events"),
            std::string::npos) << r.err;
  EXPECT_EQ(slurp(out), "previous\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1) << "no temp file left";
}

TEST(Cli, MisspeltCommandSuggestsTheNearest) {
  const auto r = cli({"replcate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "hrcsim: unknown command 'replcate' (did you mean 'replicate'?); commands: run, "
                   "analyze, srange, replicate, calibrate, posterior, validate, plan, sweep, sensitivity, scenario, "
                   "merge, bench\n");
  EXPECT_EQ(cli({"--help"}).code, 0);
}

// Every subcommand's --help ends with an example whose options all exist, and names no CLI11 type
// strings ("UINT:UINT", "INT:INT in [1 - 1024]").
TEST(Cli, EveryHelpHasAnExampleOfRealOptionsAndReadableTypes) {
  for (const char* command : {"run", "analyze", "srange", "replicate", "calibrate", "posterior",
                              "sweep", "sensitivity", "scenario", "merge", "bench"}) {
    const auto r = cli({command, "--help"});
    ASSERT_EQ(r.code, 0) << command;
    const auto example = r.out.find("Example");
    ASSERT_NE(example, std::string::npos) << command << " --help has no example";
    const std::string options = r.out.substr(0, example);
    std::istringstream lines(r.out.substr(example));
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("  hrcsim ", 0) != 0)
        continue; // an example line; the rest of the footer names outputs
      std::istringstream words(line);
      for (std::string word; words >> word;)
        if (word.rfind("--", 0) == 0) {
          EXPECT_NE(options.find(word.substr(0, word.find('='))), std::string::npos)
              << command << ": example uses " << word;
        }
    }
    for (const char* cli11 : {"UINT", "INT:", "FLOAT", "[1 - "})
      EXPECT_EQ(options.find(cli11), std::string::npos) << command << ": " << cli11;
  }
}
