// Runs the hrcsim command line in-process and captures what it prints.
#pragma once

#include "app/cli.hpp"

#include "scenarios.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hrcsim::testing {

struct CliResult {
  int code;
  std::string out;
  std::string err;
};

inline CliResult cli(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = app::run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

/// `hrcsim replicate ARGS` for a test of shapes and words rather than of the posterior's numbers
/// (golden_cli checks those): under the sanitizers with 20 posterior-predictive draws instead of
/// the default 400, which took 7 s a run there and run the same code.
inline std::vector<std::string> replicate_args(std::vector<std::string> args) {
  args.insert(args.begin(), "replicate");
  if (sanitized_build()) {
    args.push_back("--posterior-draws");
    args.push_back("20");
  }
  return args;
}

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `hrcsim analyze ARGS --json`, parsed (a failed expectation and {} when it does not exit 0).
inline nlohmann::json analyze_json(const std::vector<std::string>& args) {
  std::vector<std::string> all{"analyze"};
  all.insert(all.end(), args.begin(), args.end());
  all.push_back("--json");
  const auto r = cli(all);
  EXPECT_EQ(r.code, 0) << r.err;
  return nlohmann::json::parse(r.out.empty() ? "{}" : r.out);
}

/// Writes `text` to dir/name and returns that path.
inline std::string write_file(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

/// A fresh, empty directory under the test temp dir.
inline std::string fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("hrcsim_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

} // namespace hrcsim::testing
