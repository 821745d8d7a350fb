// posterior --certify on a small problem (12-subject studies, two unknowns): every unknown's
// ranks, band and four coverage rows; truths covered at about their level (a certificate that
// mixed up truths and posteriors would cover them about as often as the intervals' width says);
// regression adjustment sharper; the same bytes on one and two threads; and the options it refuses.
#include "jobs/certificate.hpp"
#include "jobs/parts.hpp"

#include "../support/cli.hpp"
#include "../support/jobs.hpp"
#include "../support/scenarios.hpp"
#include "../support/small_posterior.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

namespace hrcsim::lab {
namespace {

CertifyOptions small_certificate(int threads) {
  CertifyOptions o;
  o.posterior = hrcsim::testing::small_posterior(threads);
  // Under the sanitizers half the studies: the same code paths.
  o.truths = hrcsim::testing::sanitized_build() ? 40 : 80;
  o.table = hrcsim::testing::sanitized_build() ? 2000 : 4000;
  o.accept = 40;
  return o;
}

TEST(Certificate, EveryUnknownHasRanksABandAndFourCoverageRows) {
  const std::string dir = hrcsim::testing::fresh_dir("certificate");
  CertifyOptions o = small_certificate(2);
  o.posterior.out_dir = dir + "/cert";
  const CertifyRun run = run_certificate(o);
  const auto& r = run.report;
  ASSERT_EQ(r["unknowns"].size(), 2u);
  EXPECT_EQ(r["truths"], o.truths);
  EXPECT_DOUBLE_EQ(r["acceptance_rate"].get<double>(), 40.0 / static_cast<double>(o.table));
  EXPECT_LE(r["tolerance"]["q10"].get<double>(), r["tolerance"]["median"].get<double>());
  EXPECT_LE(r["tolerance"]["median"].get<double>(), r["tolerance"]["q90"].get<double>());
  for (const auto& u : r["unknowns"]) {
    ASSERT_EQ(u["coverage"].size(), 4u);
    double previous = 0;
    for (const auto& c : u["coverage"]) {
      EXPECT_EQ(c["of"], o.truths);
      EXPECT_LE(c["low"].get<double>(), c["share"].get<double>());
      EXPECT_LE(c["share"].get<double>(), c["high"].get<double>());
      EXPECT_GE(c["share"].get<double>(), previous) << "a wider interval holds at least as many truths";
      previous = c["share"];
    }
    // The 90 % interval holds most truths: rejection ABC is calibrated or, at a finite
    // tolerance, conservative; truths paired with other truths' posteriors would fall to about
    // the interval's share of the prior (well under half for the cube median here).
    EXPECT_GE(u["coverage"][2]["share"].get<double>(), 0.75) << u.dump();
    EXPECT_FALSE(u["verdict"].get<std::string>().empty());
    EXPECT_GT(u["width_share_90"].get<double>(), 0);
  }
  EXPECT_LT(r["unknowns"][1]["width_share_90"].get<double>(), 0.6) << "the figures inform the cube median";
  for (const char* f : {"certificate.json", "ranks.csv", "ecdf.csv", "coverage.csv"})
    EXPECT_TRUE(std::filesystem::exists(o.posterior.out_dir + "/" + f)) << f;
  // One row per truth and unknown, plus the header; ECDF rows: accept points per unknown.
  EXPECT_EQ(std::count(run.ranks_csv.begin(), run.ranks_csv.end(), '\n'), 1 + 2 * o.truths);
  EXPECT_EQ(std::count(run.ecdf_csv.begin(), run.ecdf_csv.end(), '\n'), 1 + 2 * o.accept);
}

TEST(Certificate, TheSameBytesOnOneAndTwoThreads) {
  CertifyOptions two = small_certificate(2), one = small_certificate(1);
  for (CertifyOptions* o : {&two, &one}) {
    o->truths = 20;
    o->table = 600;
    o->accept = 20;
  }
  const CertifyRun a = run_certificate(two), b = run_certificate(one);
  EXPECT_EQ(a.ranks_csv, b.ranks_csv);
  EXPECT_EQ(a.ecdf_csv, b.ecdf_csv);
  EXPECT_EQ(a.coverage_csv, b.coverage_csv);
}

// Regression adjustment sharpens the posterior the figures inform (the cube median). Its
// coverage is the certificate's finding, not a property to assert (at 40 draws it runs a little
// under its level); a wrong-signed or misapplied slope would widen the draws and lose the truths.
TEST(Certificate, RegressionAdjustmentIsSharperAndStillCovers) {
  CertifyOptions o = small_certificate(2);
  o.adjust = true;
  if (hrcsim::testing::sanitized_build()) {
    // The adjustment's code paths on a small table; the comparison runs in the plain build.
    o.truths = 20;
    o.table = 600;
    o.accept = 20;
    EXPECT_EQ(run_certificate(o).report["regression_adjusted"], true);
    return;
  }
  const CertifyRun plain = run_certificate(small_certificate(2));
  const CertifyRun adjusted = run_certificate(o);
  EXPECT_EQ(adjusted.report["regression_adjusted"], true);
  EXPECT_EQ(plain.report["regression_adjusted"], false);
  const auto& a = adjusted.report["unknowns"][1];
  const auto& p = plain.report["unknowns"][1];
  EXPECT_LT(a["width_share_90"].get<double>(), p["width_share_90"].get<double>());
  EXPECT_GE(a["coverage"][2]["share"].get<double>(), 0.6) << a.dump();
  EXPECT_NE(adjusted.ranks_csv, plain.ranks_csv);
}

// Stopped (as Ctrl-C would) once the table is simulated: Interrupted, and the --out folder it
// made is gone again; a folder that was there before stays.
TEST(Certificate, AnInterruptedRunLeavesNoFolderItMade) {
  const std::string dir = hrcsim::testing::fresh_dir("certificate_interrupted");
  CertifyOptions o = small_certificate(1);
  o.truths = 20;
  o.table = 600;
  o.accept = 20;
  o.posterior.out_dir = dir + "/made/cert";
  hrcsim::testing::StopAfter table(600, 620);
  EXPECT_THROW(run_certificate(o, table.control), Interrupted);
  EXPECT_FALSE(std::filesystem::exists(o.posterior.out_dir));
  o.posterior.out_dir = dir;
  hrcsim::testing::StopAfter again(600, 620);
  EXPECT_THROW(run_certificate(o, again.control), Interrupted);
  EXPECT_TRUE(std::filesystem::is_directory(dir));
}

// The studies are farmed in blocks of 1024, each journalled once whole: a run stopped inside the
// second block keeps the first, and resumed writes the uninterrupted run's four files. Studies
// of 6 subjects, so the two blocks cost little under the sanitizers too.
CertifyOptions two_blocks() {
  CertifyOptions o = small_certificate(1);
  o.posterior.overrides = {"study.subjects=6"};
  o.truths = 20;
  o.table = 1030; // with the truths, two blocks: 1024 and 26 studies
  o.accept = 20;
  return o;
}

TEST(Certificate, AStoppedRunResumesFromItsJournalToTheSameBytes) {
  const std::string dir = hrcsim::testing::fresh_dir("certificate_resume");
  CertifyOptions o = two_blocks();
  o.posterior.out_dir = dir + "/whole";
  run_certificate(o);
  o.posterior.out_dir = dir + "/stopped";
  hrcsim::testing::StopAfter stop(1030, 1050); // one thread: block 0 whole, block 1 begun
  EXPECT_THROW(run_certificate(o, stop.control), Interrupted);
  EXPECT_FALSE(std::filesystem::exists(o.posterior.out_dir));
  const std::string journal = o.posterior.out_dir + ".certificate.journal";
  ASSERT_TRUE(std::filesystem::exists(journal));
  EXPECT_EQ(read_part(journal).rows.size(), 1u);
  o.posterior.resume = true;
  run_certificate(o);
  EXPECT_FALSE(std::filesystem::exists(journal)); // removed once the files are written
  for (const char* file : {"certificate.json", "ranks.csv", "ecdf.csv", "coverage.csv"})
    EXPECT_EQ(hrcsim::testing::slurp(dir + "/stopped/" + file), hrcsim::testing::slurp(dir + "/whole/" + file))
        << file;
}

// Shards of the table's blocks, merged: the unsharded run's four files; parts whose priors file
// changed since are refused.
TEST(Certificate, ShardsMergedAreTheUnshardedFolder) {
  const std::string dir = hrcsim::testing::fresh_dir("certificate_shards");
  CertifyOptions o = two_blocks();
  o.posterior.abc.threads = 2;
  const CertifyRun whole = run_certificate(o);
  std::vector<std::string> paths;
  for (const char* shard : {"1/2", "2/2"}) {
    CertifyOptions part = o;
    part.shard = shard;
    part.posterior.out_dir = dir + "/part" + std::string(1, shard[0]) + ".jsonl";
    const CertifyRun run = run_certificate(part);
    EXPECT_TRUE(run.part);
    EXPECT_TRUE(run.ranks_csv.empty());
    paths.push_back(part.posterior.out_dir);
  }
  EXPECT_EQ(read_part(paths[0]).rows.count(0), 1u); // every second block from the first
  EXPECT_EQ(read_part(paths[1]).rows.count(1), 1u);
  std::vector<Part> parts;
  for (const auto& path : {paths[1], paths[0]}) // in any order
    parts.push_back(read_part(path));
  const CertifyRun merged = merge_certificate_parts(parts);
  EXPECT_EQ(certificate_files(merged), certificate_files(whole));
  CertifyOptions missing = o;
  missing.shard = "1/2";
  EXPECT_THROW(run_certificate(missing), PartError); // a shard needs the part file's path

  // Shards of a scenario file that changes before the merge: refused, not mixed in.
  const std::string scenario = dir + "/scenario.json";
  nlohmann::json document = {{"include", {o.posterior.scenario_file}}, {"study", {{"seed", 20161}}}};
  std::ofstream(scenario) << document.dump();
  CertifyOptions moved = o;
  moved.table = 200; // one block is enough to be refused
  moved.posterior.scenario_file = scenario;
  moved.shard = "1/1";
  moved.posterior.out_dir = dir + "/all.jsonl";
  run_certificate(moved);
  document["study"]["seed"] = 7;
  std::ofstream(scenario) << document.dump();
  try {
    merge_certificate_parts({read_part(moved.posterior.out_dir)});
    ADD_FAILURE() << "parts of another scenario were merged";
  } catch (const PartError& e) {
    EXPECT_NE(std::string(e.what()).find("is no longer the one the shards read"), std::string::npos) << e.what();
  }
}

TEST(Certificate, RefusesOptionsOutOfRange) {
  CertifyOptions o = small_certificate(1);
  o.truths = 10;
  EXPECT_THROW(run_certificate(o), OptionError);
  o = small_certificate(1);
  o.accept = 5;
  EXPECT_THROW(run_certificate(o), OptionError);
  o = small_certificate(1);
  o.table = 100; // under 10 x accept
  EXPECT_THROW(run_certificate(o), OptionError);
  o = small_certificate(1);
  o.posterior.null_model = "human.proximity_slowdown=0";
  EXPECT_THROW(run_certificate(o), OptionError);
}

TEST(Certificate, CliNeedsCertifyForItsOptionsAndAnOutFolder) {
  using hrcsim::testing::cli;
  EXPECT_EQ(cli({"posterior", "--table", "1000", "--out", "x"}).code, 2);
  EXPECT_EQ(cli({"posterior", "--certify", "30"}).code, 2);
  EXPECT_EQ(cli({"posterior", "--certify", "5", "--out", "x"}).code, 2);
}

} // namespace
} // namespace hrcsim::lab
