// Hoffman's objective fluency metrics (G. Hoffman, "Evaluating Fluency in Human-Robot
// Collaboration", IEEE Trans. Human-Machine Systems 49(3), 2019), as shares of the round's time.
//
// Which intervals count as active in this cell (docs/fluency.md has the reasoning):
//   human active: taking cube A, attaching it, picking and placing B cubes; idle: waiting for A.
//   robot active: delivering, handing over, returning, secondary (refill) chunks; idle: holding
//                 A at the handover point, waiting with nothing that fits.
// F-DEL's dependency is the handover: the human's next step needs the robot's delivery. Per
// handover the delay is (cube arrival - human ready); negative when the delivery overlapped the
// human's work and the cube waited.
#pragma once

#include "sim/work_cell.hpp"

#include <string>
#include <vector>

namespace hrcsim::sim {

struct Fluency {
  double h_idle = 0; ///< human idle / total
  double r_idle = 0; ///< robot idle / total
  double c_act = 0;  ///< both active at once / total
  double f_del = 0;  ///< sum of handover delays / total (signed)
};

/// From the totals the work cell accumulates while it runs.
Fluency fluency_of(const RoundResult& round);

/// One agent in one state over [start, end).
struct Interval {
  std::string actor; ///< "human" or "robot"
  std::string state; ///< human: waiting, taking, attaching, cubes, cubes_slowed; robot: delivering, holding,
                     ///< handover, returning, secondary, waiting
  double start = 0, end = 0;
  int cycle = 0;     ///< the cube A the interval belongs to (1-based)
};

/// Whether `state` of `actor` counts as activity (the table above).
bool is_active(const std::string& actor, const std::string& state);

/// From a round's timeline, independently of the work cell's accounting: the check that the
/// definitions above are what the simulator computes, and the metrics for any hand-built or
/// observed timeline. The total time is the latest interval end; the handover delays pair the
/// end of the robot's k-th delivery with the end of the human's (k-1)-th cubes interval (0 for
/// the first).
Fluency fluency_of(const std::vector<Interval>& timeline);

} // namespace hrcsim::sim
