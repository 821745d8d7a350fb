// Study: the paper's experiment on the work cell. Each virtual subject is drawn from the
// population, does one round per model in a random order, and every round is simulated.
#pragma once

#include "sim/pacing_policy.hpp"
#include "sim/random.hpp"
#include "sim/scenario.hpp"
#include "sim/work_cell.hpp"

#include <functional>
#include <memory>
#include <vector>

namespace hrcsim::sim {

/// A virtual subject: speed factor (log-normal, median 1) and the order of models in its rounds.
struct SubjectProfile {
  int subject = 0; ///< 1-based
  double speed_factor = 1;
  std::vector<Model> order;
};

/// One simulated round, as handed to a StudyRunner sink.
struct SubjectRound {
  const SubjectProfile& profile;
  int round; ///< 1-based position in the subject's session
  Model model;
  const RoundResult& result;
};

/// Draws subject `subject` (1-based) of `replication` from its own stream.
SubjectProfile draw_subject(const Scenario& scenario, std::uint64_t replication, int subject);

/// Draws the B cube times of one round: each is speed x learning x log-normal(median, cv), where
/// learning = (1 + cycles done before this one in the session)^-learning_exponent.
void draw_cube_times(const Scenario& scenario, const SubjectProfile& profile,
                     std::uint64_t replication, int round, std::vector<double>& out);

/// Runs studies on one reusable work cell (one StudyRunner per thread).
class StudyRunner {
public:
  using Sink = std::function<void(const SubjectRound&)>;

  explicit StudyRunner(const Scenario& scenario);

  /// Runs every subject of replication `replication`; calls `sink` per round in (subject, round)
  /// order. Replication r of a seed is the same whatever else runs.
  void run(std::uint64_t replication, const Sink& sink);

  /// Runs one subject's rounds.
  void run_subject(std::uint64_t replication, int subject, const Sink& sink);

  /// A trace sink for the following runs (nullptr: none).
  void set_trace(TraceSink* trace) { trace_ = trace; }

private:
  const Scenario& scenario_;
  WorkCell cell_;
  std::vector<std::unique_ptr<PacingPolicy>> policies_; // indexed by Model
  std::vector<double> cube_times_;
  TraceSink* trace_ = nullptr;
};

} // namespace hrcsim::sim
