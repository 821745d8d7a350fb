// Engine benchmarks: the classic hold model and the study workload, on hrcsim's engine and on a
// minimal reference (a plain binary heap), run side by side in one process. Figures, not tests.
#pragma once

#include "sim/scenario.hpp"

#include <cstddef>
#include <vector>

namespace hrcsim::sim {

struct HoldFigure {
  std::size_t pending = 0;
  double events_per_s = 0;
  double reference_events_per_s = 0;
};

/// Hold model: `pending` events; each, when it runs, reschedules itself at now + Exp(1). Both
/// engines draw the same Exp(1) sequence; best of `repeats` timings of `events` events.
std::vector<HoldFigure> bench_hold(const std::vector<std::size_t>& sizes, std::size_t events,
                                   int repeats);

struct StudyFigure {
  int replications = 0;
  double events_per_s = 0;           ///< single thread
  double subject_rounds_per_s = 0;   ///< single thread
  int threads = 1;
  double threaded_events_per_s = 0;  ///< all threads
  double threaded_subject_rounds_per_s = 0;
  double reference_events_per_s = 0; ///< the same workload on the reference heap, single thread
  double events_per_round = 0;
};

/// The study workload (the scenario's subjects x models, `replications` times).
StudyFigure bench_study(const Scenario& scenario, int replications, int threads, int repeats);

/// One timed run of the study workload on `threads` threads: wall seconds, subject-rounds run
/// and engine events (an event is one callback the engine runs: an arrival, a handover or attach
/// ending, a B pick in Sensor rounds, a B placement, a return, a chunk ending, a wake-up).
struct StudyTiming {
  double seconds = 0;
  double subject_rounds = 0;
  double events = 0;
};
StudyTiming time_study(const Scenario& scenario, int replications, int threads);

} // namespace hrcsim::sim
