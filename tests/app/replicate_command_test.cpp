#include "../support/cli.hpp"
#include "../support/scenarios.hpp"
#include "stats/long_table.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

using hrcsim::testing::cli;
using hrcsim::testing::fresh_dir;
using hrcsim::testing::replicate_args;
using hrcsim::testing::slurp;
using hrcsim::testing::source_path;

TEST(ReplicateCommand, OutDirWritesEveryFileTheyParseAndSameSeedIsIdentical) {
  const std::string a = fresh_dir("replicate_a"), b = fresh_dir("replicate_b");
  const std::string paper = source_path("scenarios/paper.json");
  ASSERT_EQ(cli(replicate_args({"--scenario", paper, "--out-dir", a})).code, 0);
  const auto second = cli(replicate_args({"--scenario", paper, "--out-dir", b, "--json"}));
  ASSERT_EQ(second.code, 0) << second.err;
  for (const char* file : {"results.csv", "cycles.csv", "analysis.json", "replication.json"}) {
    const std::string text = slurp(a + "/" + file);
    EXPECT_FALSE(text.empty()) << file;
    EXPECT_EQ(text, slurp(b + "/" + file)) << file << " differs between identical runs";
  }
  const std::string results = slurp(a + "/results.csv");
  EXPECT_EQ(std::count(results.begin(), results.end(), '\n'), 241);
  const auto analysis = nlohmann::json::parse(slurp(a + "/analysis.json"));
  EXPECT_TRUE(analysis["measures"].contains("assembly_time"));
  EXPECT_TRUE(analysis["measures"].contains("total_idle"));
  const auto replication = nlohmann::json::parse(slurp(a + "/replication.json"));
  EXPECT_EQ(replication, nlohmann::json::parse(second.out)) << "--json prints replication.json";
  ASSERT_EQ(replication["claims"].size(), 14u);
  for (const auto& c : replication["claims"])
    for (const char* key : {"claim", "paper", "simulated", "reproduced", "satisfiable"})
      EXPECT_TRUE(c.contains(key)) << key;
  EXPECT_EQ(replication["seed"], 20161);
  EXPECT_TRUE(replication["scenario"].contains("timing"));

  // The fluency metrics get the paper's analysis too, and their means are those of results.csv.
  const auto csv = hrcsim::stats::read_csv(a + "/results.csv");
  const std::size_t model_col = hrcsim::stats::column_index(csv, "model");
  for (const std::string metric : {"h_idle", "r_idle", "c_act", "f_del"}) {
    ASSERT_TRUE(analysis["measures"].contains(metric)) << metric;
    EXPECT_EQ(analysis["measures"][metric]["tukey"]["pairs"].size(), 3u) << metric;
    const std::size_t col = hrcsim::stats::column_index(csv, metric);
    for (const std::string model : {"timing", "sensor", "adaptive"}) {
      double sum = 0;
      int n = 0;
      for (const auto& row : csv.rows)
        if (row[model_col] == model) {
          sum += std::stod(std::string(row[col]));
          ++n;
        }
      EXPECT_NEAR(replication["fluency"][metric][model].get<double>(), sum / n, 1e-12)
          << metric << " " << model;
    }
  }
}

TEST(ReplicateCommand, HumanReportHasTheSideBySideTableAndAudit) {
  const auto r = cli(replicate_args({"--scenario", source_path("scenarios/paper.json")}));
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* part : {"Paper vs simulation", "assembly_time: adaptive vs sensor = -7%",
                           "Consistency audit of the paper's own claims", "cannot hold together",
                           "Design: paper's procedure: block term kept", "Fluency (Hoffman 2019",
                           "f_del"})
    EXPECT_NE(r.out.find(part), std::string::npos) << part;
}

TEST(ReplicateCommand, SeedsJsonHasOneObjectPerClaim) {
  const auto r = cli({"replicate", "--scenario", source_path("scenarios/paper.json"), "--seeds", "3",
                      "--subjects", "20", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["claims"].size(), 14u);
  for (const auto& c : j["claims"])
    for (const char* key : {"claim", "paper", "satisfiable", "mean_simulated", "simulated_95",
                            "fraction_reproduced"})
      EXPECT_TRUE(c.contains(key)) << key;
}

TEST(BenchCommand, QuickJsonHasEveryFigure) {
  if (hrcsim::testing::sanitized_build())
    GTEST_SKIP() << "a speed measurement, which the sanitizers distort; run in the plain build";
  const auto r = cli({"bench", "--quick", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["hold"].size(), 4u);
  for (const auto& h : j["hold"]) {
    EXPECT_GT(h["events_per_s"].get<double>(), 0);
    EXPECT_GT(h["reference_events_per_s"].get<double>(), 0);
  }
  for (const char* key : {"events_per_s", "subject_rounds_per_s", "threads", "reference_events_per_s"})
    EXPECT_TRUE(j["study"].contains(key)) << key;
  // SimPy 2.3 (Debian's) and SimPy 4 (only where HRCSIM_SIMPY4 names it): each measured with the
  // spread of its per-run ratios, or skipped with the reason.
  for (const char* api : {"simpy", "simpy4"}) {
    const auto& s = j[api];
    ASSERT_TRUE(s.contains("events_per_s") || s.contains("skipped")) << api << ": " << s.dump();
    if (s.contains("skipped"))
      continue;
    EXPECT_EQ(s["api"], api == std::string("simpy") ? 2 : 4);
    const auto& per = s["ratio_per_run"];
    ASSERT_EQ(per["all"].size(), s["runs"].get<std::size_t>());
    EXPECT_LE(per["min"].get<double>(), per["median"].get<double>());
    EXPECT_LE(per["median"].get<double>(), per["max"].get<double>());
    EXPECT_GT(s["ratio"].get<double>(), 0);
  }
  // Figures to read, not to assert: only that they were measured.
  EXPECT_GT(j["srange"]["cdf_ms"].get<double>(), 0);
  EXPECT_GT(j["srange"]["quantile_ms"].get<double>(), 0);
}

TEST(ReplicateCommand, SeedShardsMergedEqualTheUnshardedReportByteForByte) {
  const std::string dir = fresh_dir("replicate_shards");
  const std::vector<std::string> base = {"replicate", "--scenario", source_path("scenarios/paper.json"),
                                         "--seeds", "7", "--subjects", "12"};
  auto with = [&](const std::vector<std::string>& more) {
    auto args = base;
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  const auto whole = cli(with({"--json"}));
  ASSERT_EQ(whole.code, 0) << whole.err;
  std::vector<std::string> parts;
  for (const char* k : {"1/2", "2/2"}) {
    parts.push_back(dir + "/seeds" + std::string(1, k[0]) + ".jsonl");
    const auto r = cli(with({"--shard", k, "--out", parts.back()}));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << "a shard writes its part file only";
  }
  const auto merged = cli({"merge", parts[1], parts[0]});
  ASSERT_EQ(merged.code, 0) << merged.err;
  EXPECT_EQ(merged.out, whole.out);
  // A shard of another seed count is another run.
  const std::string other = dir + "/other.jsonl";
  ASSERT_EQ(cli({"replicate", "--scenario", source_path("scenarios/paper.json"), "--seeds", "8",
                 "--subjects", "12", "--shard", "2/2", "--out", other}).code, 0);
  const auto refused = cli({"merge", parts[0], other});
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("belongs to a different run than"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("(seeds differs)"), std::string::npos) << refused.err;
  // --shard needs --out, and --out is only for --shard.
  EXPECT_EQ(cli(with({"--shard", "1/2"})).code, 2);
  EXPECT_EQ(cli(with({"--out", dir + "/x.jsonl"})).code, 2);
}

// replicate --posterior: each claim's posterior predictive probability, the same for any thread
// count; a posterior concentrated on one point equals a seed study at that point (same claims,
// fractions within Monte Carlo error), and the point answer beside it is unchanged.
TEST(ReplicateCommand, PosteriorPredictiveProbabilities) {
  const std::string d = fresh_dir("replicate_posterior");
  const std::string paper = source_path("scenarios/paper.json");
  {
    std::ofstream p(d + "/particles.csv");
    p << "human.proximity_slowdown,sensor.trigger_pick,weight,distance\n"
      << "0.5,13,0.75,3\n0,13,0.25,9\n"; // the slowdown on, mostly
  }
  // Two particles are no converged posterior: refused without --allow-unconverged.
  const auto refused = cli({"replicate", "--scenario", paper, "--posterior", d + "/particles.csv",
                            "--posterior-draws", "24", "--json"});
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("the posterior did not converge"), std::string::npos) << refused.err;
  EXPECT_TRUE(refused.out.empty());
  const auto one = cli({"replicate", "--scenario", paper, "--posterior", d + "/particles.csv",
                        "--posterior-draws", "24", "--threads", "1", "--json", "--allow-unconverged"});
  ASSERT_EQ(one.code, 0) << one.err;
  EXPECT_NE(one.err.find("warning: using a posterior that did not converge"), std::string::npos) << one.err;
  const auto two = cli({"replicate", "--scenario", paper, "--posterior", d + "/particles.csv",
                        "--posterior-draws", "24", "--threads", "2", "--json", "--allow-unconverged"});
  EXPECT_EQ(one.out, two.out);
  const auto with = nlohmann::json::parse(one.out);
  const auto without = nlohmann::json::parse(cli(replicate_args({"--scenario", paper, "--json"})).out);
  ASSERT_EQ(with["claims"].size(), without["claims"].size());
  for (std::size_t i = 0; i < with["claims"].size(); ++i) {
    const auto& c = with["claims"][i];
    EXPECT_EQ(c["reproduced"], without["claims"][i]["reproduced"]) << "the point answer stays";
    const double p = c["posterior_probability"].get<double>();
    EXPECT_GE(p, 0.0);
    EXPECT_LE(p, 1.0);
    // 24 draws: a multiple of 1/24, inside its Wilson interval.
    EXPECT_NEAR(p * 24, std::round(p * 24), 1e-9);
    EXPECT_LE(c["posterior_probability_95"][0].get<double>(), p);
    EXPECT_GE(c["posterior_probability_95"][1].get<double>(), p);
  }
  // The significance of adaptive vs timing assembly time holds in every draw (power ~100 %).
  EXPECT_EQ(with["claims"][3]["claim"], "assembly_time: adaptive vs timing significant");
  EXPECT_EQ(with["claims"][3]["posterior_probability"].get<double>(), 1.0);
  // What the answer rests on, and the joint probability: no more than any one claim's.
  const auto& post = with["posterior"];
  EXPECT_EQ(post["draws"], 24);
  EXPECT_EQ(post["provenance"]["file"], d + "/particles.csv");
  EXPECT_EQ(post["provenance"]["sha256"].get<std::string>().size(), 64u);
  EXPECT_EQ(post["provenance"]["particles"], 2);
  EXPECT_NEAR(post["provenance"]["ess"].get<double>(), 1.6, 1e-12); // 1 / (0.75^2 + 0.25^2)
  EXPECT_EQ(post["provenance"]["converged"], false);
  const double all = post["all_claims_reproduced"].get<double>();
  EXPECT_NEAR(all * 24, std::round(all * 24), 1e-9);
  for (const auto& c : with["claims"])
    EXPECT_LE(all, c["posterior_probability"].get<double>());
  EXPECT_LE(post["all_claims_reproduced_95"][0].get<double>(), all);
  EXPECT_GE(post["all_claims_reproduced_95"][1].get<double>(), all);
  // Leaving out the claims that cannot hold together can only raise it.
  EXPECT_GE(post["all_satisfiable_claims_reproduced"].get<double>(), all);
  for (std::size_t i = 0; i < with["claims"].size(); ++i) {
    if (with["claims"][i]["satisfiable"].get<bool>()) {
      EXPECT_LE(post["all_satisfiable_claims_reproduced"].get<double>(),
                with["claims"][i]["posterior_probability"].get<double>());
    }
  }
}

// The posterior.json beside particles.csv gives the verdict: a converged one is used without
// --allow-unconverged, and its verdict and final tolerance travel into the output.
TEST(ReplicateCommand, APosteriorJsonBesideTheParticlesGivesTheVerdict) {
  const std::string d = fresh_dir("replicate_posterior_json");
  const std::string paper = source_path("scenarios/paper.json");
  std::ofstream(d + "/particles.csv") << "human.proximity_slowdown,sensor.trigger_pick,weight,distance\n"
                                      << "0.5,13,0.75,3\n0,13,0.25,9\n";
  std::ofstream(d + "/posterior.json")
      << R"({"diagnostics": {"particles": 2, "ess": 1.6, "converged": true, "reasons": [], "final_tolerance": 2.5}})";
  const auto r = cli({"replicate", "--scenario", paper, "--posterior", d + "/particles.csv",
                      "--posterior-draws", "8", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  const auto p = nlohmann::json::parse(r.out)["posterior"]["provenance"];
  EXPECT_EQ(p["judged_from"], "posterior.json");
  EXPECT_EQ(p["converged"], true);
  EXPECT_EQ(p["final_tolerance"], 2.5);
  // In words, in the text output.
  const auto text = cli({"replicate", "--scenario", paper, "--posterior", d + "/particles.csv",
                         "--posterior-draws", "8"});
  EXPECT_NE(text.out.find("posterior " + d + "/particles.csv (sha256 "), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("2 particles, ESS 1.6, final tolerance 2.5, converged; 8 draws"), std::string::npos)
      << text.out;
  EXPECT_NE(text.out.find("every claim in one study: posterior P = "), std::string::npos) << text.out;
}

namespace {
std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}
} // namespace

// The HTML report holds what replication.json holds: one claim row per claim, the audit, both
// figures as inline SVG, and nothing fetched from elsewhere. (The browser test renders it.)
TEST(ReplicateCommand, ReportIsOneSelfContainedFileWithEveryClaim) {
  const std::string dir = fresh_dir("replicate_report");
  const auto args = replicate_args({"--subjects", "10", "--report", dir + "/report.html", "--out-dir", dir});
  const auto r = cli(args);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string html = slurp(dir + "/report.html");
  const auto replication = nlohmann::json::parse(slurp(dir + "/replication.json"));
  const std::string claims = html.substr(html.find("<table id=\"claims\">"));
  EXPECT_EQ(occurrences(claims.substr(0, claims.find("</table>")), "<tr"),
            replication["claims"].size() + 1); // + the header row
  for (const auto& c : replication["claims"])
    EXPECT_NE(html.find(c["claim"].get<std::string>().substr(0, 20)), std::string::npos);
  EXPECT_EQ(occurrences(html, "<svg class=\"figure\""), 2u);
  EXPECT_NE(html.find("within-subject"), std::string::npos);
  EXPECT_NE(html.find(replication["scenario_base"].get<std::string>().substr(0, 7)), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  // It says what made it, defines its terms, and reads the paper's side as the CLI does.
  std::string made_by = "Made by <code>hrcsim";
  for (const auto& a : args)
    made_by += " " + a;
  EXPECT_NE(html.find(made_by + "</code>"), std::string::npos) << made_by;
  for (const char* term : {"<dt>reproduced</dt>", "<dt>satisfiable</dt>", "<dt>alpha</dt>", "&plusmn;2 pp",
                           "&plusmn;10 s"})
    EXPECT_NE(html.find(term), std::string::npos) << term;
  EXPECT_NE(claims.find("<td>n.s. (p = 0.103)</td>"), std::string::npos);
  EXPECT_NE(claims.find("<td>sig</td>"), std::string::npos);
  EXPECT_EQ(claims.substr(0, claims.find("</table>")).find("<td>NA</td><td>"), claims.find("<td>NA</td><td>"))
      << "NA only where the simulated p is undefined (the mean time row)";
  // The same seed gives the same report, byte for byte, apart from the command line.
  const std::string again = fresh_dir("replicate_report_again");
  ASSERT_EQ(cli(replicate_args({"--subjects", "10", "--report", again + "/report.html", "--out-dir", dir})).code, 0);
  std::string second = slurp(again + "/report.html");
  const auto at = second.find(again + "/report.html");
  ASSERT_NE(at, std::string::npos);
  second.replace(at, (again + "/report.html").size(), dir + "/report.html");
  EXPECT_EQ(second, html);
}
