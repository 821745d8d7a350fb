// The hrcsim command line: every subcommand registered on one CLI11 app, and run_cli(), which
// parses, runs, and maps every error type to its exit code in one place (lab::exit_code_of).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace hrcsim::app {

/// Runs `hrcsim` with `args` (without the program name), writing to `out` and `err`. Never
/// throws; returns the exit code. The whole CLI is testable in-process through this function.
int run_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

} // namespace hrcsim::app
