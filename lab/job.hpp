// What every long-running job of the experiment layer shares with its callers, the CLI and the
// Python module alike: progress and cancellation as callbacks (no terminal, no signals), the
// thread-count rule, shipped files, and the one mapping from error types to exit codes.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <stdexcept>
#include <string>

namespace hrcsim::lab {

/// A job stopped through JobControl::cancel after saving what it had finished.
class Interrupted : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// An option value out of its range (a thread count, a replication count, a level), named as
/// the CLI's option is: the library checks what CLI11 checks for the CLI, for other callers.
class OptionError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// A part file, a journal or a set of parts that cannot be used (malformed, foreign, missing,
/// duplicated). Declared here, where the errors of the jobs' layer start, so the exit-code map
/// below needs nothing from the jobs above it (jobs/parts.hpp reads and writes the files).
class PartError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

/// OptionError "--NAME: expected an integer in [lo, hi], got V" unless lo <= value <= hi.
void check_option_range(const std::string& name, long long value, long long lo, long long hi);

/// How a caller watches and stops a job. Every member is optional.
struct JobControl {
  /// Work units done of the total (a sweep: point x replication), from the job's thread.
  std::function<void(std::size_t done, std::size_t total)> progress;
  /// A scenario warning, once each.
  std::function<void(const std::string&)> warning;
  /// Set (from any thread) to stop: the job keeps what is finished and throws Interrupted.
  const std::atomic<bool>* cancel = nullptr;
};

/// Exit codes (documented in README.md).
enum ExitCode : int { ok = 0, internal_error = 1, bad_input = 2, interrupted = 130 };

/// The exit code an error maps to: the one place where error types meet exit codes. Bad input
/// (scenario, data, part, output errors) is 2; anything unexpected is 1.
int exit_code_of(const std::exception& error);

/// The thread count a `threads` option asks for: `requested` if positive, else all cores;
/// OptionError beyond 1024 or below 0.
int thread_count(int requested);

/// A file shipped with hrcsim (e.g. "scenarios/paper.json"): relative to the working directory
/// if it exists there; else under $HRCSIM_DATA_DIR when set; else where `cmake --install` put it
/// (<prefix>/share/hrcsim, found from the program's own path); else in the source tree hrcsim
/// was built from.
std::string shipped_file(const std::string& relative);

/// The scenario file a job reads: `scenario_file`, or the shipped scenarios/paper.json when it is
/// empty (every face's default: no --scenario, Python's scenario=None).
std::string scenario_file_or_shipped(const std::string& scenario_file);

/// Whether `scenario_file` is the shipped scenarios/paper.json (empty counts as it): the
/// scenario the shipped posterior describes.
bool is_shipped_paper_scenario(const std::string& scenario_file);

/// The scenario a user's file without "include" layers over: the shipped, calibrated
/// scenarios/paper.json (sim::load_scenario's default_base).
std::string default_scenario_base();

/// {"version": "0.1.0", "commit": "..."}: which hrcsim made a JSON output (common/version.hpp).
nlohmann::json provenance();

} // namespace hrcsim::lab
