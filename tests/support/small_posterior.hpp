// The small posterior problem the validate and certificate tests share: 12-subject studies of the
// shipped scenario, two unknowns the figures inform (the slowdown weakly, the cube median well).
#pragma once

#include "jobs/posterior_job.hpp"

#include "scenarios.hpp"

namespace hrcsim::testing {

inline lab::PosteriorOptions small_posterior(int threads) {
  lab::PosteriorOptions o;
  o.scenario_file = source_path("scenarios/paper.json");
  o.overrides = {"study.subjects=12"};
  o.free = {"human.proximity_slowdown=0:1", "population.cube_median_s=1.5:4"};
  o.abc.threads = threads;
  return o;
}

} // namespace hrcsim::testing
