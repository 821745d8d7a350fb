// The hrcsim command line: every subcommand registered on one CLI11 app, and run_cli(), which
// parses, runs, and maps every error type to its exit code in one place.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace hrcsim::app {

/// Exit codes (documented in README.md).
enum ExitCode : int { ok = 0, internal_error = 1, bad_input = 2, interrupted = 130 };

/// Runs `hrcsim` with `args` (without the program name), writing to `out` and `err`. Never
/// throws; returns the exit code. The whole CLI is testable in-process through this function.
int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// Where the default scenario is looked up when it is not in the working directory.
std::string default_scenario_path();

} // namespace hrcsim::app
